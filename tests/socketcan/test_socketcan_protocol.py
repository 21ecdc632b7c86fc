"""The protocol layer through a real kernel CAN stack on vcan0: frames, filters, the broadcast
manager behind ``send_periodic``, and candump logs."""
import socket
import statistics
import struct
import subprocess
import sys
import threading
import time

import can
import pytest

from wheelchair_sim.nodes.base import RunContext
from wheelchair_sim.nodes.manual_drive import ManualDrive
from wheelchair_sim.protocol import Receiver, Transmitter, dbc
from wheelchair_sim.protocol import messages as m
from wheelchair_sim.resources import config_path
from wheelchair_sim.runtime.realtime import WallClock, can_filters

pytestmark = pytest.mark.socketcan

ONE_OF_EACH = [  # (sending node id, message)
    (2, m.Joystick(600, -150, 1)),
    (1, m.WheelCommand(6.0, -2.25)),
    (3, m.WheelOdometry(123456, 16_000_000)),
    (3, m.Imu(0.5, 1.25, -0.75)),
    (4, m.Pose(3.25, -1.5)),
    (1, m.EmergencyStop(m.StopReason.BUTTON)),
    (3, m.Heartbeat(m.NodeType.PLANT, m.NodeState.OPERATIONAL, m.Health.OK, 12.5)),
]


def receive_all(bus: can.BusABC, count: int, timeout: float = 10.0) -> list[can.Message]:
    frames, deadline = [], time.monotonic() + timeout
    while len(frames) < count and time.monotonic() < deadline:
        frame = bus.recv(timeout=0.2)
        if frame is not None:
            frames.append(frame)
    return frames


def test_every_kind_of_frame_round_trips_through_the_kernel(vcan0):
    sender, listener = vcan0(), vcan0()
    transmitters = {node_id: Transmitter(node_id) for node_id in {n for n, _ in ONE_OF_EACH}}
    sent = [transmitters[node_id].encode(message) for node_id, message in ONE_OF_EACH]
    for frame in sent:
        sender.send(frame)
    got = receive_all(listener, len(sent))
    assert [(f.arbitration_id, bytes(f.data), f.is_extended_id, f.dlc) for f in got] == \
        [(f.arbitration_id, bytes(f.data), False, 8) for f in sent]
    assert all(f.channel == "vcan0" and f.timestamp > 0 for f in got)  # kernel receive time
    receiver = Receiver(time.monotonic)
    decoded = [receiver.receive(frame) for frame in got]
    assert [(r.node_id, r.message) for r in decoded] == ONE_OF_EACH
    assert receiver.rejections == {}


def test_the_kernel_filter_delivers_exactly_what_the_node_accepts(vcan0):
    """Read the filtered socket itself, so nothing is filtered again in Python."""
    drive = ManualDrive("drive", 1, RunContext(WallClock()))
    sender, filtered = vcan0(), vcan0()
    filtered.set_filters(can_filters(drive))
    transmitters = {node_id: Transmitter(node_id) for node_id in range(1, 5)}
    sent = [transmitters[node_id].encode(message) for node_id, message in ONE_OF_EACH]
    sent.append(can.Message(arbitration_id=0x18FF0102, data=bytes(8), is_extended_id=True))  # a J1939 frame
    for frame in sent:
        sender.send(frame)
    raw = filtered.socket
    raw.settimeout(1.0)
    delivered = []
    try:
        while True:
            can_id, _length, _data = struct.unpack("=IB3x8s", raw.recv(16))
            delivered.append(can_id)
    except socket.timeout:
        pass
    accepted = {dbc.default_catalog().by_name[name].function_code for name in drive.accepts()}
    expected = [f.arbitration_id for f in sent if not f.is_extended_id and f.arbitration_id >> 7 in accepted]
    assert delivered == expected
    assert 0x182 in delivered and 0x203 not in delivered  # JOYSTICK in, WHEEL_ODOM (not for the drive) out


class TimerLatency:
    """How late this machine serves a timer while it runs: a thread sleeping 1 ms at a time
    records each oversleep. A guest that its host starves serves every timer late by as much,
    the kernel's BCM timer too, so the period's tolerances grow by what this one measures."""

    def __init__(self) -> None:
        self.oversleeps: list[float] = []
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._probe, daemon=True)

    def _probe(self) -> None:
        while not self._stop.is_set():
            start = time.monotonic()
            time.sleep(0.001)
            self.oversleeps.append(time.monotonic() - start - 0.001)

    def __enter__(self) -> "TimerLatency":
        self._thread.start()
        return self

    def __exit__(self, *_exc) -> None:
        self._stop.set()
        self._thread.join()


def test_send_periodic_through_the_broadcast_manager_keeps_period_counter_and_crc(vcan0, report):
    """The kernel's BCM sends on its own timer and cannot call back into Python for the next
    counter and CRC: hand it all 16 counter variants, which it sends in turn, one per period.
    ``modify_data`` swaps the content mid-run without breaking the counter sequence."""
    period, frames_wanted = 0.010, 400
    sender, listener = vcan0(), vcan0()
    stick = Transmitter(2)
    variants = [stick.encode(m.Joystick(600, 0)) for _ in range(16)]  # counter 0..15, each with its CRC
    with TimerLatency() as latency:
        task = sender.send_periodic(variants, period)
        assert isinstance(task, can.interfaces.socketcan.CyclicSendTask)  # the kernel's BCM, not a thread
        first = receive_all(listener, frames_wanted // 2)
        task.modify_data([stick.encode(m.Joystick(-300, 200)) for _ in range(16)])  # counters 16..31 & 15 = 0..15
        second = receive_all(listener, frames_wanted // 2)
        task.stop()
    frames = first + second
    assert len(frames) == frames_wanted

    receiver = Receiver(time.monotonic)
    results = [receiver.receive(frame) for frame in frames]
    assert receiver.rejections == {}  # every CRC right, no counter repeated or skipped
    assert [r.counter for r in results] == [i % 16 for i in range(frames_wanted)]
    assert sum(r.lost_before for r in results) == 0
    sticks = [(r.message.forward, r.message.turn) for r in results]
    switch = sticks.index((-300, 200))
    assert set(sticks[:switch]) == {(600, 0)} and set(sticks[switch:]) == {(-300, 200)}
    assert frames_wanted // 2 <= switch <= frames_wanted // 2 + 20

    gaps = [b.timestamp - a.timestamp for a, b in zip(frames, frames[1:])]
    mean, jitter = statistics.fmean(gaps), statistics.pstdev(gaps)
    worst = max(abs(gap - period) for gap in gaps)
    late_mean, late_worst = statistics.fmean(latency.oversleeps), max(latency.oversleeps)
    report(f"send_periodic on vcan0 (BCM), {len(gaps)} gaps of {1000 * period:.0f} ms: mean "
           f"{1000 * mean:.3f} ms, jitter (std) {1000 * jitter:.3f} ms, worst {1000 * worst:.3f} ms off; "
           f"timers served late by {1000 * late_mean:.3f} ms on average, {1000 * late_worst:.3f} ms at worst")
    # the BCM re-arms its timer from each expiry it serves late, so the mean period stretches
    # by the machine's timer latency (microseconds on real hardware, more in an emulated guest
    # on a busy host), and a gap is off by at most the worst latency either way
    assert abs(mean - period) <= 0.05 * period + late_mean, (mean, late_mean)
    assert jitter < 0.2 * period + late_worst
    assert worst < period + late_worst  # never a frame skipped or doubled, but by a stalled machine


def test_a_candump_log_written_from_vcan0_decodes_with_cantools(vcan0, tmp_path):
    log_path = tmp_path / "vcan0.log"
    sender, listener = vcan0(), vcan0()
    logger = can.Logger(str(log_path))  # .log: candump's own format
    notifier = can.Notifier(listener, [logger])
    navigation, joystick = Transmitter(1), Transmitter(2)
    for _ in range(3):
        sender.send(navigation.encode(m.WheelCommand(0.5, -0.5)))
        sender.send(joystick.encode(m.Joystick(500, -20)))
    sender.send(navigation.encode(m.Heartbeat(m.NodeType.NAVIGATION, m.NodeState.OPERATIONAL, m.Health.OK, 1.0)))
    deadline = time.monotonic() + 10
    while log_path.read_text().count("\n") < 7 and time.monotonic() < deadline:
        time.sleep(0.1)
    notifier.stop()
    logger.stop()
    lines = log_path.read_text().splitlines()
    assert len(lines) == 7 and all(" vcan0 " in line for line in lines)  # candump: (time) vcan0 ID#DATA
    decoded = subprocess.run(
        [sys.executable, "-m", "cantools", "decode", "--single-line", "-m", hex(dbc.FUNCTION_MASK),
         str(config_path("wheelchair.dbc"))],
        input="\n".join(lines) + "\n", capture_output=True, text=True, check=True).stdout.splitlines()
    assert len(decoded) == 7
    assert "WHEEL_CMD(" in decoded[0] and "left: 0.5 rad/s" in decoded[0] and "right: -0.5 rad/s" in decoded[0]
    assert "JOYSTICK(" in decoded[1] and "forward: 500 permille" in decoded[1]
    assert "HEARTBEAT(" in decoded[-1] and "node_type: NAVIGATION" in decoded[-1]
