"""Bus logs written by python-can are read by `cantools decode` and by python-can's own readers."""
import subprocess
import sys

import can

from wheelchair_sim.protocol import Receiver, Transmitter, dbc
from wheelchair_sim.protocol import messages as m
from wheelchair_sim.resources import config_path
from protocol_support import ManualClock


def write_log(path):
    navigation, joystick = Transmitter(1), Transmitter(2)
    frames = []
    for i in range(5):
        t = 1.0 + 0.01 * i
        frames += [navigation.encode(m.WheelCommand(0.5, -0.5), t), joystick.encode(m.Joystick(500, -20), t)]
    frames.append(navigation.encode(m.Heartbeat(m.NodeType.NAVIGATION, m.NodeState.OPERATIONAL, m.Health.OK, 1.0), 1.05))
    with can.Logger(str(path)) as log:  # the suffix picks python-can's writer: .log is candump's format
        for frame in frames:
            log.on_message_received(frame)
    return frames


def test_cantools_decode_reads_a_candump_log_of_this_bus(tmp_path):
    log = tmp_path / "bus.log"
    write_log(log)
    decoded = subprocess.run(
        [sys.executable, "-m", "cantools", "decode", "--single-line", "-m", hex(dbc.FUNCTION_MASK),
         str(config_path("wheelchair.dbc"))],
        input=log.read_text(), capture_output=True, text=True, check=True).stdout.splitlines()
    assert len(decoded) == 11
    assert "WHEEL_CMD(" in decoded[0] and "left: 0.5 rad/s" in decoded[0] and "right: -0.5 rad/s" in decoded[0]
    assert "JOYSTICK(" in decoded[1] and "forward: 500 permille" in decoded[1]
    assert "HEARTBEAT(" in decoded[-1] and "node_type: NAVIGATION" in decoded[-1]


def test_a_log_read_back_by_python_can_passes_the_decode_path(tmp_path):
    for suffix in (".log", ".asc", ".blf"):
        path = tmp_path / f"bus{suffix}"
        sent = write_log(path)
        receiver = Receiver(ManualClock())
        results = [receiver.receive(frame) for frame in can.LogReader(str(path))]
        assert len(results) == len(sent) and all(result.accepted for result in results), suffix
        assert results[0].message == m.WheelCommand(0.5, -0.5)
