"""Each rejection reason comes from a frame that should cause it, and is counted where it belongs."""
import can
import pytest

from wheelchair_sim.protocol import Reason, Receiver, Transmitter, secoc
from wheelchair_sim.protocol import messages as m
from protocol_support import ManualClock, craft

KEY = secoc.SecretKey(bytes(range(32)))
OTHER_KEY = secoc.SecretKey(bytes(range(1, 33)))


def good_joystick():
    return Transmitter(2).encode(m.Joystick(10, 20))


def frame(can_id, data, **flags):
    return can.Message(arbitration_id=can_id, data=data, is_extended_id=flags.pop("is_extended_id", False), **flags)


CASES = {
    Reason.UNKNOWN_ID: [
        frame(0x781, bytes(8)),  # function code 15: no such message
        frame(0x500, bytes(8)),  # function code 10: no such message
        frame(0x100, bytes(8)),  # node id 0 is nobody
        frame(0x101, bytes(8), is_extended_id=True),  # 29-bit identifiers are not this bus
    ],
    Reason.NOT_DATA_FRAME: [
        frame(0x181, b"", is_remote_frame=True, dlc=8),
        frame(0x181, bytes(8), is_error_frame=True),
        frame(0x181, bytes(12), is_fd=True),
    ],
    Reason.WRONG_LENGTH: [
        frame(0x181, bytes(good_joystick().data[:7])),
        frame(0x181, b""),
    ],
    Reason.BAD_CRC: [
        frame(0x181, bytes([good_joystick().data[0] ^ 0xFF]) + bytes(good_joystick().data[1:])),
    ],
    Reason.OUT_OF_RANGE: [
        craft("JOYSTICK", 2, {"forward": 1023, "turn": 0}),  # 11 bits hold 1023, the DBC says 1000
        craft("WHEEL_CMD", 1, {"left": 0.0, "right": -16.384, "mode": 0}),
        craft("WHEEL_CMD", 1, {"left": 0.0, "right": 0.0, "mode": 3}),  # mode 3 means nothing
        craft("STATUS", 1, {"mode": 0, "maneuver": 0, "failsafe": 0, "failsafe_cause": 0, "r_a": -1.0}),
        craft("STATUS", 1, {"mode": 0, "maneuver": 0, "failsafe": 0, "failsafe_cause": 0, "r_a": float("inf")}),
        craft("HEARTBEAT", 9, {"node_type": 15, "state": 0, "health": 0, "uptime": 1.0}),
    ],
    Reason.NAN: [
        craft("STATUS", 1, {"mode": 0, "maneuver": 0, "failsafe": 0, "failsafe_cause": 0, "r_a": float("nan")}),
    ],
}


@pytest.mark.parametrize("reason, bad", [(reason, bad) for reason, frames in CASES.items() for bad in frames])
def test_each_reason_is_produced_and_counted(reason, bad):
    receiver = Receiver(ManualClock())
    result = receiver.receive(bad)
    assert not result.accepted and result.reason is reason, result
    assert receiver.rejections[reason] == 1 and sum(receiver.rejections.values()) == 1
    assert receiver.received == 0
    if result.node_id is not None:  # the identifier named a link: the link counts it too
        link = receiver.link(result.node_id, result.message)
        assert link.rejected[reason] == 1 and link.received == 0


def test_replayed_stale_and_bad_mac_are_counted_on_their_link():
    clock = ManualClock()
    receiver = Receiver(clock, key=KEY)
    sender = Transmitter(1, key=KEY, sends=("WHEEL_CMD",))
    forger = Transmitter(1, key=OTHER_KEY, sends=("WHEEL_CMD",))
    for sync in sender.sync_frames():
        assert receiver.receive(sync).accepted
    first = sender.encode(m.WheelCommand(1.0, 1.0))
    assert receiver.receive(first).accepted
    assert receiver.receive(first).reason is Reason.REPLAYED
    for _ in range(6):
        skipped = sender.encode(m.WheelCommand(1.0, 1.0))
    after_loss = receiver.receive(skipped)  # step 6: with a key the MAC over the freshness decides
    assert after_loss.accepted and after_loss.lost_before == 5
    for _ in range(7):
        forger.encode(m.WheelCommand(0.0, 0.0))  # the forger's counter lines up with the receiver's next
    assert receiver.receive(forger.encode(m.WheelCommand(9.0, -9.0))).reason is Reason.BAD_MAC
    clock.advance(2.0)  # two seconds, 200 frames lost: past the link's lost_after, wait for a sync
    for _ in range(200):
        late = sender.encode(m.WheelCommand(1.0, 1.0))
    assert receiver.receive(late).reason is Reason.STALE
    link = receiver.link(1, "WHEEL_CMD")
    assert link.received == 2
    assert {reason: link.rejected[reason] for reason in (Reason.REPLAYED, Reason.STALE, Reason.BAD_MAC)} == {
        Reason.REPLAYED: 1, Reason.STALE: 1, Reason.BAD_MAC: 1}


def test_nothing_rejected_is_handed_on_and_garbage_never_raises():
    receiver = Receiver(ManualClock())
    weird = [frame(0x181, bytes(8), dlc=3), frame(0x7FF, b"\xff" * 8), frame(0x181, bytearray(8))]
    for bad in weird:
        assert not receiver.receive(bad).accepted
    assert receiver.received == 0 and sum(receiver.rejections.values()) == len(weird)
