"""CRC-8 SAE J1850 against published values; counters wrap, gaps count as lost, repeats are refused."""
import random

import pytest
from crccheck.crc import Crc8SaeJ1850

from wheelchair_sim.protocol import ProtocolSettings, Reason, Receiver, Transmitter, e2e
from wheelchair_sim.protocol import messages as m
from protocol_support import ManualClock, craft


def test_check_value_of_123456789():
    assert e2e.crc8_sae_j1850(b"123456789") == 0x4B == e2e.CHECK_VALUE


@pytest.mark.parametrize("data, crc", [  # AUTOSAR SWS CRC Library, CRC8 (SAE J1850) examples
    ("00000000", 0x59), ("F20183", 0x37), ("0FAA0055", 0x79), ("00FF5511", 0xB8),
    ("332255AABBCCDDEEFF", 0xCB), ("926B55", 0x8C), ("FFFFFFFF", 0x74),
])
def test_autosar_crc_library_examples(data, crc):
    assert e2e.crc8_sae_j1850(bytes.fromhex(data)) == crc


def test_matches_an_independent_implementation_on_random_data():
    rng = random.Random(3)
    for _ in range(500):
        data = bytes(rng.randrange(256) for _ in range(rng.randrange(0, 12)))
        assert e2e.crc8_sae_j1850(data) == Crc8SaeJ1850.calc(data)


def test_frame_crc_folds_the_data_id_in_low_byte_first():
    payload = bytes(range(1, 8))
    assert e2e.frame_crc(0x1234, payload) == e2e.crc8_sae_j1850(b"\x34\x12" + payload)
    assert e2e.frame_crc(0x1234, payload) != e2e.frame_crc(0x1235, payload)


def test_the_same_payload_from_another_node_fails_its_crc():
    frame = Transmitter(2).encode(m.Joystick(100, 0))
    moved = frame.__class__(arbitration_id=frame.arbitration_id + 1, data=frame.data, is_extended_id=False)
    assert Receiver(ManualClock()).receive(moved).reason is Reason.BAD_CRC


def stream(count, node=3):
    sender = Transmitter(node)
    return [sender.encode(m.Imu(0.01 * i, 0.0, 0.0)) for i in range(count)]


def test_counters_wrap_from_15_to_0_without_loss():
    clock = ManualClock()
    receiver = Receiver(clock)
    frames = stream(40)
    assert [frame.data[1] & 0x0F for frame in frames[14:18]] == [14, 15, 0, 1]
    for frame in frames:
        clock.advance(0.01)
        assert receiver.receive(frame).accepted
    link = receiver.link(3, "IMU")
    assert (link.received, link.lost, sum(link.rejected.values())) == (40, 0, 0)


@pytest.mark.parametrize("dropped", [1, 2, 5, 14])
@pytest.mark.parametrize("first", [0, 13])  # 13: the gap spans the wrap from 15 to 0
def test_n_dropped_frames_are_counted_as_n_lost(dropped, first):
    clock = ManualClock()
    receiver = Receiver(clock, settings=ProtocolSettings(max_counter_jump=15))
    frames = stream(first + dropped + 3)
    kept = frames[:first + 1] + frames[first + 1 + dropped:]
    results = []
    for frame in kept:
        clock.advance(0.01)
        results.append(receiver.receive(frame))
    assert all(result.accepted for result in results)
    assert results[first + 1].lost_before == dropped
    assert receiver.link(3, "IMU").lost == dropped


def test_a_duplicated_frame_is_rejected_as_replayed():
    receiver = Receiver(ManualClock())
    frame = stream(1)[0]
    assert receiver.receive(frame).accepted
    again = receiver.receive(frame)
    assert not again.accepted and again.reason is Reason.REPLAYED
    assert receiver.link(3, "IMU").rejected[Reason.REPLAYED] == 1 and receiver.link(3, "IMU").received == 1


def test_a_jump_that_the_links_age_explains_is_loss_not_a_replay():
    """Three frames lost: the fourth comes 40 ms after the last good one, which explains a
    step of 4 (it was "stale counter" with a fixed window of 3)."""
    clock = ManualClock()
    receiver = Receiver(clock, settings=ProtocolSettings(max_counter_jump=3))
    frames = stream(30)
    assert receiver.receive(frames[0]).accepted
    clock.advance(0.04)
    after_three_lost = receiver.receive(frames[4])
    assert after_three_lost.accepted and after_three_lost.lost_before == 3
    clock.advance(0.13)  # twelve more lost: still told apart by the counter
    after_twelve = receiver.receive(frames[17])
    assert after_twelve.accepted and after_twelve.lost_before == 12
    link = receiver.link(3, "IMU")
    assert (link.received, link.lost, link.resyncs, sum(link.rejected.values())) == (3, 15, 0, 0)


def test_past_sixteen_periods_the_loss_is_estimated_from_the_age():
    clock = ManualClock()
    receiver = Receiver(clock)
    frames = stream(60)
    assert receiver.receive(frames[0]).accepted
    clock.advance(0.40)  # 39 lost: the counter alone says 7, the age says 40 periods
    result = receiver.receive(frames[40])
    assert result.accepted and result.lost_before == 39


def test_fifteen_lost_frames_bring_the_counter_round_to_the_same_value_and_are_loss():
    clock = ManualClock()
    receiver = Receiver(clock)
    frames = stream(20)
    assert receiver.receive(frames[0]).accepted
    clock.advance(0.16)
    result = receiver.receive(frames[16])  # counter 0 again, but 160 ms on: not a replay
    assert result.accepted and result.lost_before == 15


def test_a_jump_the_age_does_not_explain_is_stale_and_costs_no_good_frame():
    clock = ManualClock()
    receiver = Receiver(clock, settings=ProtocolSettings(max_counter_jump=3))
    frames = stream(12)
    assert receiver.receive(frames[0]).accepted
    clock.advance(0.01)
    assert receiver.receive(frames[1]).accepted
    stray = receiver.receive(frames[9])  # step 8 after 10 ms: not loss (a forgery, a stray old frame)
    assert stray.reason is Reason.STALE and "its age explains" in stray.detail
    clock.advance(0.01)
    genuine = receiver.receive(frames[2])  # the reference did not move: the next good one passes
    assert genuine.accepted and genuine.lost_before == 0
    link = receiver.link(3, "IMU")
    assert (link.received, link.resyncs, link.rejected[Reason.STALE]) == (3, 0, 1)


def test_two_out_of_window_frames_in_a_row_resynchronise_the_link():
    """A sender restart: its counter starts again elsewhere; the second frame that follows the
    first moves the reference, and the link goes on from there."""
    clock = ManualClock()
    receiver = Receiver(clock, settings=ProtocolSettings(resync_after=2))
    frames = stream(12)
    for frame in frames[:6]:
        clock.advance(0.01)
        assert receiver.receive(frame).accepted
    clock.advance(0.01)
    assert receiver.receive(frames[0]).reason is Reason.STALE  # counter 0 again, 10 ms on
    clock.advance(0.01)
    resync = receiver.receive(frames[1])
    assert resync.accepted and resync.lost_before == 0
    clock.advance(0.01)
    assert receiver.receive(frames[2]).accepted
    link = receiver.link(3, "IMU")
    assert (link.resyncs, link.rejected[Reason.STALE]) == (1, 1)


def test_after_a_lost_link_any_counter_starts_it_again():
    clock = ManualClock()
    settings = ProtocolSettings(max_counter_jump=2)
    receiver = Receiver(clock, settings=settings)
    frames = stream(12)
    assert receiver.receive(frames[0]).accepted
    clock.advance(settings.lost_after)  # silent long enough to be lost
    restarted = receiver.receive(frames[9])
    assert restarted.accepted and restarted.lost_before == 0


def test_a_crafted_frame_with_the_right_crc_passes_and_one_bit_off_does_not():
    receiver = Receiver(ManualClock())
    good = craft("POSE", 4, {"x": 1.0, "y": 2.0, "counter": 5})
    assert receiver.receive(good).accepted
    for bit in range(8, 64):  # any single flipped bit outside the CRC byte
        data = bytearray(good.data)
        data[bit // 8] ^= 1 << (bit % 8)
        flipped = good.__class__(arbitration_id=good.arbitration_id, data=bytes(data), is_extended_id=False)
        assert Receiver(ManualClock()).receive(flipped).reason is Reason.BAD_CRC
