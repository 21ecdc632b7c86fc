"""How long a classic CAN frame occupies the wire: its bits, stuff bits included.

A base-format data frame is SOF, 11 identifier bits, RTR, IDE, r0, 4 DLC bits, the data, a
15-bit CRC (ISO 11898-1, polynomial 0x4599), then CRC delimiter, ACK slot and delimiter, 7 EOF
bits and 3 bits of interframe space. From SOF to the end of the CRC the transmitter inserts a
complementary stuff bit after every five equal bits; the rest is not stuffed. python-can does
not compute this, so it is done here. It runs for every frame of a lockstep run, so the bits
are one integer and the stuffing is counted a byte at a time from a table of what eight bits
do to the run in progress (:func:`_stuff_table`).
"""
from __future__ import annotations

import functools

import can

_UNSTUFFED_TAIL = 1 + 2 + 7 + 3  # CRC delimiter, ACK slot + delimiter, EOF, interframe space
_POLY = 0x4599


def _crc15_table() -> tuple[int, ...]:
    table = []
    for byte in range(256):
        crc = byte << 7
        for _ in range(8):
            crc = ((crc << 1) ^ _POLY) if crc & 0x4000 else crc << 1
        table.append(crc & 0x7FFF)
    return tuple(table)


_TABLE = _crc15_table()


@functools.lru_cache(maxsize=4096)
def _head_crc(head: str) -> int:
    crc = 0
    for bit in head:
        feedback = (bit == "1") ^ (crc >> 14)
        crc = (crc << 1) & 0x7FFF
        if feedback:
            crc ^= _POLY
    return crc


def _crc15(head: str, data: bytes) -> int:
    """CRC-15/CAN of ``head`` (a string of bits) followed by the bytes of ``data``."""
    crc = _head_crc(head)
    for byte in data:
        crc = ((crc << 8) & 0x7FFF) ^ _TABLE[((crc >> 7) ^ byte) & 0xFF]
    return crc


# The stuffing rule as a state machine: the state is the run in progress, ``(bit, length)``
# with length 1..4 (``2·(length-1) + bit``), or _START before the first bit. A fifth equal bit
# is followed by a stuff bit of the other value, which then counts as the first of the next run.
_START = 8


def _stuff_step(state: int, bit: int) -> tuple[int, int]:
    """The state after ``bit``, and the stuff bits it caused (0 or 1)."""
    if state != _START and state & 1 == bit:
        length = (state >> 1) + 2
        if length == 5:
            return (1 - bit), 1  # the stuff bit: a run of one of the other value
        return 2 * (length - 1) + bit, 0
    return bit, 0


@functools.cache
def _stuff_table() -> tuple[tuple[tuple[int, int], ...], ...]:
    """For each state and byte (its most significant bit first): the state after it and the
    stuff bits it caused."""
    table = []
    for state in range(_START + 1):
        row = []
        for byte in range(256):
            after, stuffed = state, 0
            for shift in range(7, -1, -1):
                after, added = _stuff_step(after, (byte >> shift) & 1)
                stuffed += added
            row.append((after, stuffed))
        table.append(tuple(row))
    return tuple(table)


def _stuff_bits(bits: int, length: int) -> int:
    """Stuff bits a transmitter inserts into the ``length`` bits of ``bits`` (the first bit
    its most significant): one after every five equal bits."""
    table = _stuff_table()
    state, count = _START, 0
    lead = length % 8  # the first bits, one at a time; then whole bytes
    for shift in range(length - 1, length - 1 - lead, -1):
        state, added = _stuff_step(state, (bits >> shift) & 1)
        count += added
    for shift in range(length - lead - 8, -1, -8):
        state, added = table[state][(bits >> shift) & 0xFF]
        count += added
    return count


@functools.lru_cache(maxsize=4096)
def frame_bits(arbitration_id: int, data: bytes, is_extended_id: bool = False) -> int:
    """Bits on the wire for one classic data frame, stuffing and interframe space included."""
    if is_extended_id:
        head = (f"0{arbitration_id >> 18:011b}11{arbitration_id & 0x3FFFF:018b}000")
    else:
        head = f"0{arbitration_id:011b}000"
    head += f"{len(data):04b}"
    # SOF to the CRC's end, the stuffed part, as one integer (SOF its most significant bit)
    length = len(head) + 8 * len(data) + 15
    bits = (((int(head, 2) << 8 * len(data)) | int.from_bytes(data, "big")) << 15) | _crc15(head, data)
    return length + _stuff_bits(bits, length) + _UNSTUFFED_TAIL


def forget() -> None:
    """The frames' bit counts forgotten. A process that runs one scenario after another (a
    sweep's worker) calls it between runs: a run's cached frames, made while it ran, would
    otherwise stay scattered through the heap it leaves, which then cannot shrink."""
    frame_bits.cache_clear()
    _head_crc.cache_clear()


def wire_time(frame: can.Message, bitrate: int) -> float:
    """Seconds ``frame`` holds a bus at ``bitrate`` bit/s."""
    return frame_bits(frame.arbitration_id, bytes(frame.data), frame.is_extended_id) / bitrate
