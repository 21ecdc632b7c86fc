"""Every node its own process on a real bus (python-can's udp_multicast, in a network namespace
of the test's own so no traffic leaves the machine), supervised by ``wheelchair-sim launch``."""
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

HERE = Path(__file__).resolve().parent
IN_NAMESPACE = ["unshare", "-n", "sh", str(HERE / "launch_in_namespace.sh")]


def namespaces_work() -> bool:
    if shutil.which("unshare") is None or shutil.which("ip") is None:
        return False
    return subprocess.run(["unshare", "-n", "true"], capture_output=True).returncode == 0


pytestmark = pytest.mark.skipif(not namespaces_work(), reason="needs unshare -n and ip (root)")


def launch(*options: str) -> subprocess.Popen:
    command = [*IN_NAMESPACE, sys.executable, "-m", "wheelchair_sim.cli", "launch", "joystick_drive",
               "--bus", "udp_multicast", *options]
    return subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            cwd=HERE.parent, env=dict(os.environ, PYTHONUNBUFFERED="1"))


def summaries(stdout: str) -> dict[str, dict]:
    return {s["node"]: s for s in (json.loads(line) for line in stdout.splitlines() if line.startswith("{"))}


def test_launch_drives_the_chair_as_commanded_and_ends_cleanly():
    process = launch("--duration", "8")
    stdout, stderr = process.communicate(timeout=90)
    assert process.returncode == 0, stderr
    nodes = summaries(stdout)
    assert set(nodes) == {"plant", "drive", "joystick"}
    for summary in nodes.values():
        assert summary["rejected"] == {} and summary["reception_errors"] == 0
        assert set(summary["peers"]) >= {"1", "2", "3"} - {str(summary["node_id"])}
    # the scripted stick drives the chair down the hallway and lets it stop, as in lockstep
    # (x 5.81 m, y 0.38 m there); wall-clock scheduling shifts it by a few centimetres
    chair = nodes["plant"]["chair"]
    assert chair["x"] == pytest.approx(5.81, abs=0.15) and chair["y"] == pytest.approx(0.38, abs=0.1)
    assert nodes["plant"]["links"]["WHEEL_CMD from 1"]["received"] > 600


def test_killing_a_node_makes_its_peers_mark_it_offline_within_the_configured_time():
    process = launch("--duration", "9", "--restart", "never", "--keep-going")
    joystick_pid, killed_at, offline_after = None, None, 3.0  # DroneCAN default, protocol.yaml
    heard, seen = set(), {}
    for line in process.stderr:
        if match := re.search(r"launch: joystick started, pid (\d+)", line):
            joystick_pid = int(match.group(1))
        if match := re.search(r"(drive|plant) at [\d.]+ s: peer 2 \(joystick\) alive", line):
            heard.add(match.group(1))
        if heard == {"drive", "plant"} and killed_at is None:  # both know the joystick: kill it
            os.kill(joystick_pid, signal.SIGKILL)
            killed_at = time.monotonic()
        if killed_at is not None:
            for node in ("drive", "plant"):
                if f"{node} at" in line and "peer 2 (joystick) offline" in line and node not in seen:
                    seen[node] = time.monotonic() - killed_at
            if "failsafe: JOYSTICK link stale" in line:
                seen.setdefault("failsafe", time.monotonic() - killed_at)
        if len(seen) == 3:
            break
    stdout, stderr = process.communicate(timeout=60)
    assert set(seen) == {"drive", "plant", "failsafe"}, seen
    for node in ("drive", "plant"):  # offline after 3 s of silence, checked every 0.1 s
        assert offline_after - 0.3 < seen[node] < offline_after + 0.5, seen
    assert seen["failsafe"] < 0.3  # the drive brakes long before: the joystick link is stale
    assert process.returncode == 1  # a node failed for good (--keep-going let the others run)
    assert summaries(stdout)["drive"]["peers"]["2"] == "offline"
