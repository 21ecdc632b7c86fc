"""The whole stack on vcan0: ``wheelchair-sim launch`` starts every node as a process, the
scripted joystick drives the chair ahead, then the joystick process is killed and the drive
brakes the chair to a stop. The bus is recorded the way a user would (a candump log) and the
test reads its story from that log.

The nodes run at a quarter of real time (``--time-scale 0.25``), as an emulated guest is
about 15 times slower than this machine: every 10 ms period of the nodes takes 40 ms. Each
node's clock starts when its process does, and in the guest their imports end many seconds
apart, so the stick holds neutral for its first 6 s (a chair's drive arms only on a neutral
stick) before it pushes ahead."""
import collections
import json
import math
import os
import queue
import re
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import can
import pytest

from wheelchair_sim.protocol import Receiver
from wheelchair_sim.protocol import messages as m

pytestmark = pytest.mark.socketcan

PROJECT = Path(__file__).resolve().parents[2]
SCALE = 0.25  # node seconds per wall second
TICKS_PER_RAD = 4096 / (2 * math.pi)
# joystick clock, s: stick ahead, process killed; each node's run. Three seconds ahead leave
# the drive's 1 m/s² ramp (1.2 s with its jerk limit) done well before the kill even when the
# slow guest makes it miss deadlines (each missed run delays the ramp).
PUSH, KILL, DURATION = 6.0, 9.0, 13.0
SCENARIO = f"""
description: joystick_drive's chair and hallway, a neutral lead-in for slow starts, then ahead
seed: 1
duration: {DURATION}
world: worlds/demo.yaml
nodes:
  - {{name: plant, type: plant, node_id: 3}}
  - {{name: drive, type: manual_drive, node_id: 1}}
  - name: joystick
    type: scripted_joystick
    node_id: 2
    params:
      script:
        - {{t: 0.0, forward: 0, turn: 0}}
        - {{t: {PUSH}, forward: 600, turn: 0}}  # 1.0 m/s ahead
"""
WHEEL_RADIUS = 0.17  # m
PHYSICS_STEP = 1 / 240  # s, the plant's physics period: the world time one skipped step costs


def lines_of(stream, into: queue.Queue) -> None:
    for line in stream:
        into.put(line)
    into.put(None)


def test_launch_on_vcan0_drives_as_commanded_and_stops_when_the_joystick_dies(vcan0, tmp_path, report):
    log_path = tmp_path / "vcan0.log"
    recorder = vcan0()
    logger = can.Logger(str(log_path))
    notifier = can.Notifier(recorder, [logger])
    scenario = tmp_path / "lead_in_drive.yaml"
    scenario.write_text(SCENARIO)
    process = subprocess.Popen(
        [sys.executable, "-m", "wheelchair_sim.cli", "launch", str(scenario), "--bus", "vcan0",
         "--time-scale", str(SCALE), "--duration", str(DURATION), "--restart", "never", "--keep-going"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=PROJECT,
        env=dict(os.environ, PYTHONUNBUFFERED="1"))
    errors: queue.Queue = queue.Queue()
    threading.Thread(target=lines_of, args=(process.stderr, errors), daemon=True).start()
    stderr, joystick_pid, ready, stick_clock, killed_at = [], None, set(), None, None
    deadline = time.monotonic() + 600  # the guest's slow imports come first
    while killed_at is None and time.monotonic() < deadline:
        try:
            line = errors.get(timeout=0.2)
        except queue.Empty:
            line = ""
        if line is None:
            break
        stderr.append(line)
        if match := re.search(r"launch: joystick started, pid (\d+)", line):
            joystick_pid = int(match.group(1))
        if match := re.search(r"joystick at ([\d.]+) s: peer", line):  # the stick's clock, now
            stick_clock = (float(match.group(1)), time.monotonic())
        if re.search(r"drive at [\d.]+ s: ready: joystick at neutral", line):
            ready.add("drive")
        if re.search(r"plant at [\d.]+ s: peer 1 \(navigation\) alive", line):
            ready.add("plant")
        if stick_clock and time.monotonic() >= stick_clock[1] + (KILL - stick_clock[0]) / SCALE:
            assert ready == {"drive", "plant"}, "".join(stderr[-30:])  # both up before the push
            os.kill(joystick_pid, signal.SIGKILL)
            killed_at = recorder_time = time.time()
    assert killed_at is not None, "the nodes never all came up:\n" + "".join(stderr[-30:])
    stdout, _ = process.communicate(timeout=300)
    while (line := errors.get(timeout=10)) is not None:
        stderr.append(line)
    notifier.stop()
    logger.stop()
    summaries = {s["node"]: s for s in (json.loads(l) for l in stdout.splitlines() if l.startswith("{"))}

    assert process.returncode == 1, "".join(stderr[-30:])  # the joystick died; --keep-going ran on
    assert set(summaries) == {"plant", "drive"}
    assert any("failsafe: JOYSTICK link stale; braking" in event for event in summaries["drive"]["events"])
    report(f"launch on vcan0 at time scale {SCALE}: missed deadlines "
           + ", ".join(f"{name} {s['missed_deadlines']} (worst {1000 * s['max_lateness_s']:.0f} ms late)"
                       for name, s in sorted(summaries.items())))

    # the log, read back through the protocol's one decode path
    receiver = Receiver(time.monotonic)
    commands, odometry = [], []  # (wall time, message)
    recorded = collections.Counter()  # frames by sending node id
    for frame in can.LogReader(str(log_path)):
        recorded[frame.arbitration_id & 0x7F] += 1
        result = receiver.receive(frame)
        assert result.accepted, result
        if isinstance(result.message, m.WheelCommand):
            commands.append((frame.timestamp, result.message))
        elif isinstance(result.message, m.WheelOdometry):
            odometry.append((frame.timestamp, result.message))
    # what the two nodes sent is in the recording (whatever the host's speed made them skip);
    # the recorder's socket may drop a few if the guest starves the test's own thread
    plant, drive = summaries["plant"], summaries["drive"]
    for summary in (plant, drive):
        sent = summary["sent"] - summary["send_errors"]
        assert 0.95 * sent <= recorded[summary["node_id"]] <= sent, (recorded, summary)

    # as commanded: just before the kill the stick held forward 600 (1.0 m/s straight ahead)
    # and the drive asked for that (its 1 m/s² ramp done)
    before = [c for t, c in commands if recorder_time - 0.5 / SCALE < t < recorder_time]
    assert before and all(c.left == pytest.approx(1.0 / WHEEL_RADIUS, rel=0.05) and
                          c.right == pytest.approx(c.left, rel=0.02) for c in before)

    # stopped: the drive brakes to zero, and once the motors have ramped down no wheel turns
    end = commands[-1][0]
    assert all(abs(c.left) < 0.01 and abs(c.right) < 0.01 for t, c in commands if t > end - 1.0 / SCALE)
    # (judged in the plant's world: a starved plant's physics runs up to its worst lateness
    # behind the bus, so its odometry just after the last command may still show the braking)
    assert abs(plant["chair"]["v"]) < 0.01, plant["chair"]
    (_, second_last), (_, last) = odometry[-2], odometry[-1]
    assert abs(last.left_ticks - second_last.left_ticks) < 20 and \
        abs(last.right_ticks - second_last.right_ticks) < 20, (second_last, last)

    # and the wheels carried the chair: the encoders' distance is the ground truth's (both in
    # the plant's own world, whatever the host's speed) ...
    chair = plant["chair"]
    wheels = (last.left_ticks + last.right_ticks) / 2 / TICKS_PER_RAD * WHEEL_RADIUS
    assert wheels == pytest.approx(chair["x"], rel=0.03, abs=0.02), (wheels, chair)
    # ... and as far as 3 s at 1 m/s then a stop take it (about 2.6 m in lockstep), less the
    # world time the plant's skipped physics steps and the drive's skipped commands cost
    lost_time = (plant["missed_by_task"].get("physics", 0) * PHYSICS_STEP
                 + drive["missed_by_task"].get("wheel command", 0) * 0.01)
    assert 1.8 - 1.0 * lost_time < chair["x"] < 4.0 and abs(chair["y"]) < 0.2, (chair, lost_time)
    report(f"launch on vcan0: joystick killed, chair stopped at x {chair['x']} m, y {chair['y']} m "
           f"after {KILL - PUSH:.1f} s at 1 m/s; encoders {wheels:.3f} m; world time lost "
           f"{lost_time:.2f} s")
