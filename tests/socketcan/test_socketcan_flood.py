"""A flood that fills vcan0's transmit queue: the node's sends fail with ENOBUFS, it backs off,
says so, and is back on the bus as soon as the flood ends."""
import logging
import os
import shutil
import subprocess
import sys
import threading
import time

import can
import pytest

from wheelchair_sim.nodes.base import RunContext
from wheelchair_sim.nodes.joystick_node import ScriptedJoystick, ScriptedJoystickConfig
from wheelchair_sim.protocol import Receiver
from wheelchair_sim.protocol.bus import open_bus
from wheelchair_sim.runtime.realtime import RealTimeRunner, WallClock

pytestmark = pytest.mark.socketcan

TC = shutil.which("tc") or next((p for p in ("/usr/sbin/tc", "/sbin/tc") if os.path.exists(p)), None)

# Raw frames as fast as Python goes, for SECONDS; prints how many the kernel refused with ENOBUFS.
FLOOD = """
import errno, socket, struct, sys, time
s = socket.socket(socket.AF_CAN, socket.SOCK_RAW, socket.CAN_RAW)
s.bind(("vcan0",)); s.setblocking(False)
frame, sent, refused, end = struct.pack("=IB3x8s", 0x7F0, 8, bytes(8)), 0, 0, time.monotonic() + float(sys.argv[1])
while time.monotonic() < end:
    try:
        s.send(frame); sent += 1
    except OSError as error:
        if error.errno != errno.ENOBUFS: raise
        refused += 1
print(sent, refused)
"""


@pytest.fixture
def vcan0_at_500_kbit():
    """vcan0 shaped like a real 500 kbit/s bus with a 100-frame queue (vcan itself never queues:
    it hands each frame on at once, so no flood could fill it). A token bucket at 500 kbit/s of
    16-byte kernel CAN frames drains about 3900 frames/s, a real bus's rate for 8-byte frames."""
    if TC is None or os.geteuid() != 0:
        pytest.skip("needs tc and root to shape vcan0 (the guest has both)")
    subprocess.run([TC, "qdisc", "replace", "dev", "vcan0", "root", "tbf", "rate", "500kbit",
                    "burst", "160", "limit", "1600"], check=True)
    yield
    subprocess.run([TC, "qdisc", "del", "dev", "vcan0", "root"], check=True)


def test_a_full_transmit_queue_gives_enobufs_and_the_node_backs_off_and_carries_on(
        vcan0_at_500_kbit, vcan0, caplog, report):
    listener = vcan0()
    listener.set_filters([{"can_id": 0x182, "can_mask": 0x7FF}])  # JOYSTICK from node 2 only
    heard: list[tuple[float, can.Message]] = []
    notifier = can.Notifier(listener, [lambda frame: heard.append((time.monotonic(), frame))])
    stick = ScriptedJoystick("joystick", 2, RunContext(WallClock(0.5)),
                             ScriptedJoystickConfig(script=({"t": 0.0, "forward": 300},)))
    runner = RealTimeRunner(stick, lambda: open_bus("vcan0"), duration=7.0)  # 14 s of wall time
    summaries = []
    caplog.set_level(logging.WARNING, logger="wheelchair_sim.runtime.realtime")
    node = threading.Thread(target=lambda: summaries.append(runner.run()))
    node.start()
    time.sleep(2.5)
    flood = subprocess.run([sys.executable, "-S", "-c", FLOOD, "3.0"], capture_output=True, text=True,
                           check=True)
    flood_ended = time.monotonic()
    node.join(timeout=60)
    notifier.stop()

    assert not node.is_alive() and len(summaries) == 1  # the node ran its time out, not lost
    summary = summaries[0]
    flood_sent, flood_refused = map(int, flood.stdout.split())
    report(f"flood on vcan0 (500 kbit/s, 100-frame queue): {flood_sent} frames sent, {flood_refused} "
           f"refused with ENOBUFS; the node dropped {summary['send_errors']} frames in "
           f"{summary['send_backoffs']} back-offs")
    assert flood_refused > 0  # the queue was full
    assert summary["send_errors"] > 0 and 0 < summary["send_backoffs"] <= summary["send_errors"]
    assert any("No buffer space available" in r.getMessage() and "backing off" in r.getMessage()
               for r in caplog.records)
    receiver = Receiver(time.monotonic)
    after = [frame for when, frame in heard if when > flood_ended + 0.2]
    assert len(after) > 50  # its frames flow again once the queue drains
    assert all(receiver.receive(frame).accepted for frame in after)
    assert summary["reception_errors"] == 0 and summary["bus_reopens"] == 0
