"""Link monitors: ok -> stale -> lost on the injected clock, jitter, latency, configured timeouts."""
import pytest

from wheelchair_sim.protocol import LinkState, LinkTimeouts, ProtocolSettings, Receiver, Transmitter
from wheelchair_sim.protocol import messages as m
from wheelchair_sim.protocol import settings as protocol_settings
from wheelchair_sim.config import ConfigError
from protocol_support import ManualClock

ODOM = m.WheelOdometry(1, 2)


def test_a_link_goes_ok_stale_lost_by_its_clock_alone():
    clock = ManualClock(100.0)
    receiver = Receiver(clock, settings=ProtocolSettings(stale_after_periods=3, lost_after=1.0))
    link = receiver.link(3, "WHEEL_ODOM")
    assert link.state is LinkState.LOST and link.age is None  # never heard
    assert receiver.receive(Transmitter(3).encode(ODOM)).accepted
    assert link.state is LinkState.OK and link.age == 0
    clock.advance(0.029)
    assert link.state is LinkState.OK
    clock.advance(0.002)  # 3 periods of 10 ms
    assert link.state is LinkState.STALE
    clock.advance(0.97)
    assert link.state is LinkState.LOST and link.age == pytest.approx(1.001)


def test_timeouts_hold_in_sped_up_simulation_where_the_clock_runs_ahead_of_the_wall():
    clock = ManualClock()
    receiver = Receiver(clock)
    sender = Transmitter(3)
    for _ in range(1000):  # ten simulated seconds, done in no wall time at all
        clock.advance(0.01)
        assert receiver.receive(sender.encode(ODOM)).accepted
    link = receiver.link(3, "WHEEL_ODOM")
    assert link.state is LinkState.OK and link.received == 1000
    clock.advance(5.0)
    assert link.state is LinkState.LOST


def test_perfectly_periodic_frames_have_no_jitter_and_irregular_ones_do():
    clock = ManualClock()
    receiver = Receiver(clock)
    sender = Transmitter(3)
    for _ in range(50):
        clock.advance(0.01)
        receiver.receive(sender.encode(ODOM))
    link = receiver.link(3, "WHEEL_ODOM")
    assert link.jitter == pytest.approx(0.0, abs=1e-12) and link.max_gap == pytest.approx(0.01)
    for i in range(50):
        clock.advance(0.008 if i % 2 else 0.012)
        receiver.receive(sender.encode(ODOM))
    assert link.jitter == pytest.approx(0.002, rel=0.05) and link.max_gap == pytest.approx(0.012)


def test_a_counted_gap_is_not_jitter():
    clock = ManualClock()
    receiver = Receiver(clock)
    sender = Transmitter(3)
    receiver.receive(sender.encode(ODOM))
    sender.encode(ODOM)  # lost
    clock.advance(0.02)
    receiver.receive(sender.encode(ODOM))
    link = receiver.link(3, "WHEEL_ODOM")
    assert link.lost == 1 and link.jitter == 0.0


def test_latency_is_measured_when_timestamps_share_the_clock():
    clock = ManualClock(10.0)
    receiver = Receiver(clock, settings=ProtocolSettings(latency_from_timestamps=True))
    frame = Transmitter(3).encode(ODOM, timestamp=9.9975)
    receiver.receive(frame)
    link = receiver.link(3, "WHEEL_ODOM")
    assert link.latency == pytest.approx(0.0025) and link.max_latency == pytest.approx(0.0025)
    assert Receiver(clock).link(3, "WHEEL_ODOM").latency is None  # not measured unless asked


def test_each_link_is_one_node_and_one_message():
    clock = ManualClock()
    receiver = Receiver(clock)
    receiver.receive(Transmitter(3).encode(ODOM))
    receiver.receive(Transmitter(5).encode(ODOM))
    receiver.receive(Transmitter(3).encode(m.Imu(0.0, 0.0, 0.0)))
    assert set(receiver.links) == {(3, "WHEEL_ODOM"), (5, "WHEEL_ODOM"), (3, "IMU")}
    assert all(link.received == 1 for link in receiver.links.values())
    summary = receiver.link(3, "IMU").summary()
    assert summary["state"] == "ok" and summary["received"] == 1 and summary["rejected"] == {}


def test_the_shipped_settings_load_and_set_the_command_watchdogs():
    shipped = protocol_settings.load()
    receiver = Receiver(ManualClock(), settings=shipped)
    joystick = receiver.link(2, "JOYSTICK").timeouts
    assert joystick == LinkTimeouts(stale_after=0.075, lost_after=0.5)  # 7 frames lost in a row
    assert receiver.link(4, "POSE").timeouts == LinkTimeouts(0.085, shipped.lost_after)  # 4 lost poses
    assert receiver.link(1, "STATUS").timeouts == LinkTimeouts(0.1 * shipped.stale_after_periods, shipped.lost_after)
    assert receiver.link(1, "ESTOP").timeouts == LinkTimeouts(shipped.lost_after, shipped.lost_after)


@pytest.mark.parametrize("text, complaint", [
    ("max_counter_jump: 16\n", r"max_counter_jump: Input should be less than or equal to 15"),
    ("links:\n  JOYSTIK: {stale_after: 0.1}\n", r"links: .*unknown message\(s\) JOYSTIK"),
    ("links:\n  JOYSTICK: {stale_after: -1}\n", r"links\.JOYSTICK\.stale_after: Input should be greater than 0"),
    ("lost_after: .nan\n", r"lost_after"),
    ("heartbeat: {period: 1.0, offline_after: 2.0}\n", r"heartbeat: .*offline_after must be longer"),
])
def test_bad_settings_are_refused_naming_file_and_field(tmp_path, text, complaint):
    path = tmp_path / "protocol.yaml"
    path.write_text(text)
    with pytest.raises(ConfigError, match=complaint) as raised:
        protocol_settings.load(path)
    assert str(path) in str(raised.value)
