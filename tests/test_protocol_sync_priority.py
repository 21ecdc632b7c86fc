"""SECOC_SYNC has the bus's highest priority, so authentication starts on an overloaded bus
(docs/protocol.md, "Identifiers" and "Authentication")."""
from wheelchair_sim.nodes.base import Node
from wheelchair_sim.protocol import dbc, secoc
from wheelchair_sim.protocol.messages import Imu
from wheelchair_sim.runtime.lockstep import LockstepRun
from wheelchair_sim.runtime.scenario import scenario_from_data

KEY = secoc.parse_key("a7" * 32, "test")
FLOOD_ID, JOYSTICK_ID, DRIVE_ID = 30, 2, 1


class ImuFlood(Node):
    """A babbling sensor: six IMU frames every millisecond, 0x280 + its id, below the command
    frames' priority and above every other sender's; about 140 % of a 500 kbit/s bus."""

    def __init__(self, name, node_id, context):
        super().__init__(name, node_id, context)
        self.every(0.001, self._flood, "flood")

    def _flood(self):
        for _ in range(6):
            self.send(Imu(0.0, 0.0, 0.0))


def test_a_keyed_chair_drives_on_a_bus_loaded_past_100_percent():
    loaded = scenario_from_data({
        "seed": 1, "duration": 3.0,
        "nodes": [{"name": "drive", "type": "manual_drive", "node_id": DRIVE_ID},
                  {"name": "joystick", "type": "scripted_joystick", "node_id": JOYSTICK_ID,
                   "params": {"script": [{"t": 0.0, "forward": 0}, {"t": 0.5, "forward": 500}]}}],
    })
    run = LockstepRun(loaded, key=KEY)
    run.add_node(ImuFlood("flood", FLOOD_ID, run.context))
    result = run.run()
    run.close()
    assert result.bus.load(result.duration) > 0.99  # the wire never idles
    offered = result.node("flood").stats.sent
    assert offered > 1.3 * result.bus.by_message["IMU"]  # a backlog that only grows
    sync = dbc.default_catalog().by_name["SECOC_SYNC"]
    assert result.bus.by_message["SECOC_SYNC"] >= 3 * 2  # every second, both command links
    assert sync.function_code < dbc.default_catalog().by_name["ESTOP"].function_code
    drive = result.node("drive")
    joystick = drive.receiver.link(JOYSTICK_ID, "JOYSTICK")
    assert joystick.received > 200  # authenticated from the first sync on
    assert drive.limiter.velocity[0] > 0.3  # the stick drives the chair
