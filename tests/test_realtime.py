"""The real-time runner: a node on a python-can bus on the wall clock, reception supervised."""
import can
import pytest

from wheelchair_sim.nodes.base import RunContext
from wheelchair_sim.nodes.joystick_node import ScriptedJoystick, ScriptedJoystickConfig
from wheelchair_sim.nodes.manual_drive import ManualDrive
from wheelchair_sim.protocol import Transmitter
from wheelchair_sim.protocol.messages import Joystick
from wheelchair_sim.runtime.realtime import BusFailure, RealTimeRunner, WallClock, can_filters


class BrokenBus(can.BusABC):
    """A bus whose reception fails: always, or for its first ``failing`` opens."""

    opened = 0

    def __init__(self, failing: int | None = None, channel="broken", **kwargs):
        super().__init__(channel=channel, **kwargs)
        BrokenBus.opened += 1
        self.failing = failing is None or BrokenBus.opened <= failing
        self.sent = []
        self.channel_info = "broken"
        stick = Transmitter(2)
        self._frames = [stick.encode(Joystick(0, 0)) for _ in range(1000)]

    def _recv_internal(self, timeout):
        if self.failing:
            raise can.CanOperationError("the adapter was unplugged")
        return (self._frames.pop(0) if self._frames else None), False

    def send(self, msg, timeout=None):
        self.sent.append(msg)


@pytest.fixture(autouse=True)
def fresh_count():
    BrokenBus.opened = 0


def drive_node():
    return ManualDrive("drive", 1, RunContext(WallClock()))


def test_a_bus_that_fails_for_good_is_reopened_then_reported_loudly():
    runner = RealTimeRunner(drive_node(), lambda: BrokenBus(), duration=30, max_reopens=2)
    with pytest.raises(BusFailure, match=r"drive: the bus keeps failing .* the adapter was unplugged.* 2 reopens"):
        runner.run()
    assert BrokenBus.opened == 3 and runner.stats.errors >= 3 * runner.max_bus_errors


def test_reception_recovers_after_a_reopen():
    buses = []

    def open_bus():
        buses.append(BrokenBus(failing=1))
        return buses[-1]

    node = drive_node()
    summary = RealTimeRunner(node, open_bus, duration=1.0).run()
    assert summary["bus_reopens"] == 1 and summary["reception_errors"] > 0
    assert node.receiver.link(2, "JOYSTICK").received > 0  # frames flowed again after the reopen
    assert any(frame.arbitration_id == 0x101 for frame in buses[-1].sent)  # and WHEEL_CMD left


def test_the_acceptance_filter_is_the_nodes_subscriptions():
    filters = can_filters(drive_node())
    ids = {f["can_id"] for f in filters}
    assert {0x180, 0x700, 0x080} <= ids  # JOYSTICK, HEARTBEAT, ESTOP from any node
    assert 0x200 not in ids  # not WHEEL_ODOM
    assert all(f["can_mask"] == 0x780 for f in filters)


def run_together(nodes, channel: str, duration: float) -> list[RealTimeRunner]:
    """Each node in a runner of its own, in threads, on one python-can virtual bus."""
    import threading

    runners = [RealTimeRunner(node, lambda: can.Bus(interface="virtual", channel=channel),
                              duration=duration) for node in nodes]
    threads = [threading.Thread(target=runner.run) for runner in runners]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join(timeout=30)
    return runners


def neutral_stick(clock) -> ScriptedJoystick:
    return ScriptedJoystick("joystick", 2, RunContext(clock),
                            ScriptedJoystickConfig(script=({"t": 0.0, "forward": 0},)))


def test_a_node_on_the_virtual_bus_talks_to_another_process_worth_of_node():
    """Two runners on python-can's virtual bus (threads here, processes in test_launch)."""
    drive = drive_node()
    run_together([neutral_stick(WallClock()), drive], "test_realtime_virtual", 1.5)
    link = drive.receiver.link(2, "JOYSTICK")
    assert link.received > 100 and link.lost == 0
    assert "ready: joystick at neutral" in [event.text for event in drive.stats.events]


def test_a_time_scale_runs_the_node_in_its_own_seconds():
    """At scale 4 a node lives four of its seconds per wall second; its periods hold in its time."""
    listener = ManualDrive("drive", 1, RunContext(WallClock(4.0)))
    runners = run_together([listener, neutral_stick(WallClock(4.0))], "test_realtime_scaled", 4.0)
    summary = runners[1].summary()
    assert summary["uptime_s"] >= 4.0
    # 100 Hz of node time (about 400 frames), not of wall time (100); a loaded machine may add
    # or drop a frame at either end of the run
    assert 380 <= listener.receiver.link(2, "JOYSTICK").received <= 410
    with pytest.raises(ValueError, match="time scale must be a positive number"):
        WallClock(0.0)


def test_a_node_that_falls_behind_counts_its_missed_deadlines():
    clock = [0.0]
    node = ManualDrive("drive", 1, RunContext(lambda: clock[0]))
    node.start()
    node.run_due()
    clock[0] = 1.0  # a stall of one second: the 10 ms wheel command missed about 99 runs
    node.run_due()
    assert 95 <= node.stats.missed_deadlines <= 120
    assert node.stats.max_lateness == pytest.approx(0.99, abs=0.01)


def test_a_task_that_catches_up_makes_up_its_missed_runs_within_its_limit():
    clock = [0.0]
    node = ManualDrive("drive", 1, RunContext(lambda: clock[0]))
    steps = []
    node.every(0.01, lambda: steps.append(clock[0]), "physics", catch_up=0.5)
    node.start()
    node.run_due()
    clock[0] = 0.3  # 30 runs late: all made up
    node.run_due()
    assert len(steps) == 31
    clock[0] = 2.0  # 170 runs late: the last half second (50) made up, the rest skipped
    node.run_due()
    assert 50 <= len(steps) - 31 <= 52
