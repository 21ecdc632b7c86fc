"""The wire time of a frame: its bits counted as a transmitter sends them."""
import random

from wheelchair_sim.runtime import wire


def stuffed_frame(arbitration_id: int, data: bytes, extended: bool = False) -> str:
    """The frame bit by bit, as ISO 11898-1 lays it out, with its stuff bits inserted."""
    if extended:
        head = f"0{arbitration_id >> 18:011b}11{arbitration_id & 0x3FFFF:018b}000"
    else:
        head = f"0{arbitration_id:011b}000"
    head += f"{len(data):04b}"
    body = head + "".join(f"{byte:08b}" for byte in data)
    crc = 0
    for bit in body:
        feedback = (bit == "1") ^ (crc >> 14)
        crc = (crc << 1) & 0x7FFF
        if feedback:
            crc ^= 0x4599
    sent, run, last = [], 0, None
    for bit in body + f"{crc:015b}":
        sent.append(bit)
        run = run + 1 if bit == last else 1
        last = bit
        if run == 5:  # five equal bits: the complement follows, and starts the next run
            last = "1" if bit == "0" else "0"
            sent.append(last)
            run = 1
    return "".join(sent) + "1" + "11" + "1" * 7 + "111"  # delimiters, ACK, EOF, interframe


def test_frame_bits_counts_every_stuff_bit_as_a_transmitter_inserts_it():
    rng = random.Random(7)
    frames = [(0, b""), (0x7FF, b"\xff" * 8), (0, b"\x00" * 8), (0x555, b"\x55\xaa" * 4),
              (0x1F, b"\x0f\xf0\x83\xe0\x7c\x1f\x07\xc1")]
    frames += [(rng.randrange(0x800), bytes(rng.randrange(256) for _ in range(rng.randrange(9))))
               for _ in range(2000)]
    for arbitration_id, data in frames:
        assert wire.frame_bits(arbitration_id, data) == len(stuffed_frame(arbitration_id, data)), (
            arbitration_id, data)
    for _ in range(300):
        arbitration_id = rng.randrange(1 << 29)
        data = bytes(rng.randrange(256) for _ in range(rng.randrange(9)))
        assert wire.frame_bits(arbitration_id, data, True) == len(
            stuffed_frame(arbitration_id, data, True))


def test_an_empty_frame_of_zeros_takes_its_stuff_bits():
    # SOF, identifier 0 and the control bits: 19 zeros, then a CRC of zero: 34 zeros in a
    # row, a stuff bit (a one) after every five of them, then the 13 unstuffed bits
    assert len(stuffed_frame(0, b"")) == 34 + 6 + 13
    assert wire.frame_bits(0, b"") == 34 + 6 + 13
