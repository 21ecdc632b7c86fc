"""With a key, no frame makes the decode path raise: crafted syncs at the ends of the freshness
range, crafted command frames around them, with right and wrong MACs (docs/protocol.md,
"Receiving: one decode path")."""
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from wheelchair_sim.nodes.base import Node, RunContext
from wheelchair_sim.protocol import Reason, Receiver, Rejected, secoc
from protocol_support import ManualClock, craft

KEY = secoc.parse_key("5c" * 32, "test")
NODE = 1
HIGH_LIMIT = 1 << (secoc.FRESHNESS_BITS - secoc.TRUNCATED_BITS)  # SECOC_SYNC.freshness_high range
PROPERTY = settings(max_examples=400, deadline=None, derandomize=True, database=None,
                    suppress_health_check=[HealthCheck.too_slow])
COMMANDS = {"WHEEL_CMD": 2, "JOYSTICK": 3, "ESTOP": 1}


def sync(message: str, high: int):
    return craft("SECOC_SYNC", NODE, {"link": COMMANDS[message], "freshness_high": high},
                 key=KEY, freshness=high << secoc.TRUNCATED_BITS)


def test_a_frame_with_counter_15_after_a_sync_at_freshness_0_is_rejected_not_raised():
    """The sync floor is 0; counter 15 was rebuilt as freshness -1 and the MAC input overflowed;
    the last-resort guard then raised AttributeError itself."""
    receiver = Receiver(ManualClock(), key=KEY)
    assert receiver.receive(sync("WHEEL_CMD", 0)).accepted
    result = receiver.receive(craft("WHEEL_CMD", NODE, {"counter": 15}))
    assert isinstance(result, Rejected) and result.reason is Reason.BAD_MAC
    # and the genuine first frame, freshness 0, still passes
    first = craft("WHEEL_CMD", NODE, {"counter": 0, "left": 1.0, "right": 1.0}, key=KEY, freshness=0)
    assert receiver.receive(first).accepted


def test_a_node_with_a_key_survives_the_crafted_frame():
    node = Node("probe", 9, RunContext(ManualClock(), key=KEY))
    node.handle(sync("WHEEL_CMD", 0))
    assert node.handle(craft("WHEEL_CMD", NODE, {"counter": 15})).reason is Reason.BAD_MAC


floors = st.one_of(st.sampled_from([0, 1, HIGH_LIMIT - 1, HIGH_LIMIT - 2]), st.integers(0, HIGH_LIMIT - 1))


@st.composite
def command_frame(draw, floor_high: int):
    message = draw(st.sampled_from(sorted(COMMANDS)))
    base = floor_high << secoc.TRUNCATED_BITS
    freshness = max(0, base + draw(st.integers(-40, 80)))
    counter = freshness & 0xF if draw(st.booleans()) else draw(st.integers(0, 15))
    values = {"counter": counter, "mac": draw(st.integers(0, (1 << 20) - 1))}
    if message == "WHEEL_CMD":
        values.update(left=draw(st.integers(-16383, 16383)) / 1000, right=draw(st.integers(-16383, 16383)) / 1000,
                      mode=draw(st.integers(0, 3)))
    elif message == "JOYSTICK":
        values.update(forward=draw(st.integers(-1024, 1023)), turn=draw(st.integers(-1024, 1023)))
    else:
        values.update(reason=draw(st.integers(0, 15)))
    signed = draw(st.booleans())
    frame = craft(message, NODE, values, key=KEY if signed else None, freshness=freshness if signed else None)
    return frame, draw(st.sampled_from([0.0, 0.0, 0.01, 0.05, 0.3, 2.0]))


@st.composite
def sessions(draw):
    floor_high = draw(floors)
    steps = []
    for _ in range(draw(st.integers(1, 30))):
        if draw(st.integers(0, 7)) == 0:  # another sync, anywhere in the range, or near the first
            high = draw(st.one_of(floors, st.integers(max(0, floor_high - 2), min(HIGH_LIMIT - 1, floor_high + 2))))
            steps.append((sync(draw(st.sampled_from(sorted(COMMANDS))), high), 0.0))
        else:
            steps.append(draw(command_frame(floor_high)))
    return floor_high, steps


@PROPERTY
@given(sessions())
def test_crafted_keyed_frames_around_any_sync_floor_never_raise(session):
    floor_high, steps = session
    clock = ManualClock()
    receiver = Receiver(clock, key=KEY)
    for message in COMMANDS:
        assert receiver.receive(sync(message, floor_high)).accepted
    for frame, wait in steps:
        clock.advance(wait)
        result = receiver.receive(frame)  # raises nothing
        assert result.accepted or result.reason is not Reason.OUT_OF_RANGE or "undecodable" not in result.detail
    assert receiver.received + sum(receiver.rejections.values()) == len(steps) + len(COMMANDS)
