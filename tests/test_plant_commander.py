"""The plant obeys WHEEL_CMD from its one commander; another node's WHEEL_CMD never moves it."""
import pytest

from wheelchair_sim.config import ConfigError
from wheelchair_sim.nodes.base import Node
from wheelchair_sim.nodes.replay_node import read_frames
from wheelchair_sim.protocol.messages import WheelCommand, WheelMode
from wheelchair_sim.resources import config_path
from wheelchair_sim.runtime.lockstep import LockstepRun
from wheelchair_sim.runtime.replay import replay
from wheelchair_sim.runtime.scenario import load_scenario, scenario_from_data


class RogueCommander(Node):
    """Sends WHEEL_CMD every 10 ms as if it drove the chair: ``left``, ``right`` rad/s."""

    def __init__(self, name, node_id, context, left, right, mode=WheelMode.DRIVE):
        super().__init__(name, node_id, context)
        self.every(0.01, lambda: self.send(WheelCommand(left, right, mode)), "wheel command")


def run_with_rogue(stick_forward: int, left: float, right: float, mode=WheelMode.DRIVE,
                   seconds: float = 3.0):
    data = {"seed": 1, "duration": seconds, "world": "worlds/demo.yaml", "nodes": [
        {"name": "plant", "type": "plant", "node_id": 3},
        {"name": "drive", "type": "manual_drive", "node_id": 1},
        {"name": "joystick", "type": "scripted_joystick", "node_id": 2, "params": {"script": [
            {"t": 0.0, "forward": 0}, {"t": 0.5, "forward": stick_forward}]}}]}
    run = LockstepRun(scenario_from_data(data))
    run.add_node(RogueCommander("rogue", 7, run.context, left, right, mode))
    try:
        return run.run()
    finally:
        run.close()


def test_another_nodes_wheel_commands_never_move_a_chair_whose_stick_is_neutral():
    result = run_with_rogue(stick_forward=0, left=6.0, right=6.0)
    plant = result.node("plant")
    end = plant.truth[-1].truth
    assert abs(end.x) < 0.01 and abs(end.v) < 0.01
    rogue_frames = result.node("plant").receiver.link(7, "WHEEL_CMD").received
    assert rogue_frames > 250 and plant.ignored_commands == {7: rogue_frames}
    noted = [e.text for e in plant.stats.events if "WHEEL_CMD from node 7 ignored" in e.text]
    assert noted == ["WHEEL_CMD from node 7 ignored: not the commander (node 1); "
                     "further ones counted only"]


def test_the_commander_still_drives_while_another_node_commands_brake():
    result = run_with_rogue(stick_forward=600, left=0.0, right=0.0, mode=WheelMode.BRAKE)
    end = result.node("plant").truth[-1].truth
    assert end.x > 1.5 and end.v > 0.9  # 1.0 m/s ahead from 0.5 s, as without the rogue
    assert result.node("plant").ignored_commands[7] > 250


@pytest.mark.parametrize("name", sorted(p.stem for p in config_path("scenarios").glob("*.yaml")))
def test_every_shipped_scenario_names_its_plants_commander(name):
    loaded = load_scenario(name)
    drivers = {e.node_id for e in loaded.scenario.nodes if e.type in ("navigation", "manual_drive")}
    assert [loaded.params[e.name].commander for e in loaded.scenario.nodes if e.type == "plant"] \
        == sorted(drivers)


def test_two_possible_commanders_must_be_named_and_a_named_one_wins():
    nodes = [{"name": "plant", "type": "plant", "node_id": 3},
             {"name": "drive", "type": "manual_drive", "node_id": 1},
             {"name": "navigation", "type": "navigation", "node_id": 5,
              "params": {"waypoints": [[0, 0], [5, 0]]}}]
    with pytest.raises(ConfigError, match=r"<scenario>: nodes.0.params.commander: the plant node "
                                          r"'plant' obeys one node; name it"):
        scenario_from_data({"duration": 1, "nodes": nodes})
    nodes[0]["params"] = {"commander": 5}
    assert scenario_from_data({"duration": 1, "nodes": nodes}).params["plant"].commander == 5


def test_a_replayed_commander_still_drives_the_plant(tmp_path):
    first = LockstepRun(load_scenario("joystick_drive", duration=3.0), tmp_path / "run")
    try:
        original = first.run()
    finally:
        first.close()
    replayed = replay(original.log_path, ["WHEEL_CMD"], out_dir=tmp_path / "replay")
    assert "drive" not in replayed.nodes and replayed.node("plant").commander == 1
    assert replayed.node("plant").ignored_commands == {}
    end, end_again = original.node("plant").truth[-1].truth, replayed.node("plant").truth[-1].truth
    assert end.x > 1.5 and end_again.x == pytest.approx(end.x, abs=0.02)
    assert len(read_frames(replayed.log_path, ["WHEEL_CMD"])) == \
        len(read_frames(original.log_path, ["WHEEL_CMD"]))
