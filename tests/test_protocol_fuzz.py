"""Property tests: random frames never make the decode path raise, and nothing with a wrong CRC or
MAC is ever accepted."""
import can
from crccheck.crc import Crc8SaeJ1850
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from wheelchair_sim.protocol import Receiver, Transmitter, dbc, secoc
from wheelchair_sim.protocol import messages as m
from protocol_support import ManualClock

CATALOG = dbc.default_catalog()
KEY = secoc.SecretKey(b"fuzzing key, 32 bytes long......")
PROPERTY = settings(max_examples=300, deadline=None, derandomize=True, database=None,
                    suppress_health_check=[HealthCheck.too_slow])

known_ids = st.builds(lambda spec, node: dbc.frame_id(spec.function_code, node),
                      st.sampled_from(list(CATALOG)), st.integers(0, 127))
identifiers = st.one_of(known_ids, st.integers(0, 0x7FF))


@st.composite
def frames(draw):
    extended = draw(st.booleans()) if draw(st.integers(0, 9)) == 0 else False
    can_id = draw(st.integers(0, (1 << 29) - 1)) if extended else draw(identifiers)
    kind = draw(st.sampled_from(["data"] * 8 + ["remote", "error", "fd"]))
    data = draw(st.binary(min_size=0, max_size=64 if kind == "fd" else 8))
    return can.Message(arbitration_id=can_id, data=data, is_extended_id=extended,
                       is_remote_frame=kind == "remote", is_error_frame=kind == "error", is_fd=kind == "fd",
                       check=False)


def crc_is_right(frame: can.Message) -> bool:
    spec = CATALOG.by_function_code[frame.arbitration_id >> 7]
    if spec.crc is None:
        return True
    node = frame.arbitration_id & 0x7F
    data_id = spec.data_id(node).to_bytes(2, "little")
    return frame.data[0] == Crc8SaeJ1850.calc(data_id + bytes(frame.data[1:]))  # an independent CRC


def in_range(spec, message) -> bool:
    for check in spec.checks:
        value = getattr(message, check.name)
        if not check.minimum - check.tolerance <= value <= check.maximum + check.tolerance:
            return False
    return True


@PROPERTY
@given(st.lists(frames(), max_size=40), st.booleans())
def test_random_frames_never_raise_and_every_one_is_counted(batch, keyed):
    receiver = Receiver(ManualClock(), key=KEY if keyed else None)
    for frame in batch:
        result = receiver.receive(frame)
        assert result.accepted in (True, False)
        if result.accepted:
            assert not frame.is_extended_id and len(frame.data) == 8 and crc_is_right(frame)
            spec = CATALOG.by_class[type(result.message)]
            assert in_range(spec, result.message)
            assert not (keyed and spec.authenticated)  # random bytes never pass a MAC
    assert receiver.received + sum(receiver.rejections.values()) == len(batch)


def flip(frame: can.Message, bits: list[int], fix_crc: bool) -> can.Message:
    value = int.from_bytes(frame.data, "little")
    for bit in bits:
        value ^= 1 << bit
    data = bytearray(value.to_bytes(8, "little"))
    if fix_crc:  # an attacker can always make the CRC right; only the MAC stops them
        spec = CATALOG.by_function_code[frame.arbitration_id >> 7]
        data[0] = Crc8SaeJ1850.calc(spec.data_id(frame.arbitration_id & 0x7F).to_bytes(2, "little") + bytes(data[1:]))
    return can.Message(arbitration_id=frame.arbitration_id, data=bytes(data), is_extended_id=False)


commands = st.one_of(
    st.builds(m.WheelCommand, st.floats(-16.383, 16.383), st.floats(-16.383, 16.383), st.sampled_from(m.WheelMode)),
    st.builds(m.Joystick, st.integers(-1000, 1000), st.integers(-1000, 1000), st.integers(0, 63)),
    st.builds(m.EmergencyStop, st.sampled_from(m.StopReason)),
)


@PROPERTY
@given(st.lists(st.tuples(commands, st.sampled_from(["deliver", "tamper", "tamper+crc", "forge"]),
                          st.sets(st.integers(0, 63), min_size=1, max_size=6)), min_size=1, max_size=30))
def test_with_a_key_only_frames_the_genuine_sender_made_are_accepted(script):
    """Delivered, tampered (with or without the CRC made right) and forged commands, mixed."""
    clock = ManualClock()
    sender = Transmitter(2, key=KEY, sends=("WHEEL_CMD", "JOYSTICK"))
    receiver = Receiver(clock, key=KEY)
    for sync in sender.sync_frames():
        assert receiver.receive(sync).accepted
    genuine = set()
    for message, action, bits in script:
        clock.advance(0.01)
        frame = sender.encode(message)
        genuine.add((frame.arbitration_id, bytes(frame.data)))
        if action == "tamper":
            frame = flip(frame, sorted(bits), fix_crc=False)
        elif action == "tamper+crc":
            frame = flip(frame, sorted(bits - {0, 1, 2, 3, 4, 5, 6, 7}) or [8], fix_crc=True)
        elif action == "forge":
            frame = Transmitter(2, key=secoc.SecretKey(bytes(32))).encode(message)
        result = receiver.receive(frame)
        if result.accepted:
            assert (frame.arbitration_id, bytes(frame.data)) in genuine
            assert crc_is_right(frame)
        assert result.accepted == (action == "deliver")  # genuine frames do get through
        for sync in sender.sync_frames():  # as a sender does once a period; keeps the link in step
            assert receiver.receive(sync).accepted


@PROPERTY
@given(st.sampled_from([spec for spec in CATALOG if spec.crc is not None]), st.integers(1, 127),
       st.binary(min_size=7, max_size=7), st.sets(st.integers(0, 63), min_size=1, max_size=2))
def test_every_one_and_two_bit_error_is_caught_by_the_crc(spec, node, payload, bits):
    data_id = spec.data_id(node)
    good = can.Message(arbitration_id=dbc.frame_id(spec.function_code, node), is_extended_id=False,
                       data=bytes([Crc8SaeJ1850.calc(data_id.to_bytes(2, "little") + payload)]) + payload)
    assert crc_is_right(good)
    assert not crc_is_right(flip(good, sorted(bits), fix_crc=False))
    result = Receiver(ManualClock()).receive(flip(good, sorted(bits), fix_crc=False))
    assert not result.accepted and result.reason.name == "BAD_CRC"
