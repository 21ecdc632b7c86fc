"""A node type added by one module (tests/beat_counter.py) and one registry line: its params are
validated with the scenario, it keeps the node contract, and it runs in both runtimes, the
lockstep runner and the real-time runner on python-can's virtual bus."""
import importlib.metadata
import json
import threading

import can
import pytest

from beat_counter import BeatCounter
from wheelchair_sim.config import ConfigError
from wheelchair_sim.nodes import registry
from wheelchair_sim.nodes.base import RunContext
from wheelchair_sim.nodes.checker import check_node
from wheelchair_sim.nodes.joystick_node import ScriptedJoystick, ScriptedJoystickConfig
from wheelchair_sim.protocol import dbc
from wheelchair_sim.runtime.lockstep import LockstepRun
from wheelchair_sim.runtime.realtime import RealTimeRunner, WallClock, run_node
from wheelchair_sim.runtime.scenario import node_entry, scenario_from_data

STICK = {"name": "joystick", "type": "scripted_joystick", "node_id": 2,
         "params": {"script": [{"t": 0.0, "forward": 0}]}}
COUNTER = {"name": "counter", "type": "beat_counter", "node_id": 30}


@pytest.fixture(autouse=True)
def beat_counter_registered(monkeypatch):
    monkeypatch.setitem(registry.NODE_TYPES, "beat_counter", BeatCounter)  # its registry line


def counter_pushes(frames: list[can.Message]) -> list[int]:
    """The stick positions the counter (node 30) sent, in order."""
    spec = dbc.default_catalog().by_name["JOYSTICK"]
    return [spec.dbc.decode(frame.data, decode_choices=False)["forward"] for frame in frames
            if frame.arbitration_id >> dbc.FUNCTION_SHIFT == spec.function_code
            and frame.arbitration_id & dbc.NODE_MASK == 30]


def test_the_new_type_keeps_the_node_contract():
    entry = node_entry("beat_counter", "counter", 30)
    check_node(lambda context: registry.build(entry, context))


def test_its_params_are_validated_with_the_scenario_and_it_is_a_known_type():
    with pytest.raises(ConfigError, match=r"^<scenario>: nodes\.1\.params\.period: Input should be "
                                          r"greater than 0"):
        scenario_from_data({"duration": 1, "nodes": [STICK, dict(COUNTER, params={"period": -1})]})
    with pytest.raises(ConfigError, match=r"nodes\.1\.type: unknown node type 'beat_countr'; known: "
                                          r"beat_counter, estimator, "):
        scenario_from_data({"duration": 1, "nodes": [STICK, dict(COUNTER, type="beat_countr")]})


def test_it_runs_in_lockstep_hearing_its_peer_and_sending():
    run = LockstepRun(scenario_from_data({"seed": 1, "duration": 1.0, "nodes": [STICK, COUNTER]}))
    try:
        result = run.run()
    finally:
        run.close()
    counter = next(node for node in run.nodes if node.name == "counter")
    assert isinstance(counter, BeatCounter)
    assert 9 <= counter.heard <= 11  # the stick's 10 Hz HEARTBEAT for 1 s
    assert counter.stats.sent >= 10 and result.bus.by_message["JOYSTICK"] > 100  # the stick's 100 Hz too


def test_it_runs_on_the_real_time_runner_on_the_virtual_bus(capsys):
    loaded = scenario_from_data({"duration": 1.0, "nodes": [STICK, COUNTER]})
    listener = can.Bus(interface="virtual", channel="wheelchair")
    stick = ScriptedJoystick("joystick", 2, RunContext(WallClock()),
                             ScriptedJoystickConfig(script=({"t": 0.0, "forward": 0},)))
    peer = RealTimeRunner(stick, lambda: can.Bus(interface="virtual", channel="wheelchair"), duration=1.5)
    thread = threading.Thread(target=peer.run)
    thread.start()
    try:
        status = run_node(loaded, "counter", "virtual", duration=1.0)
    finally:
        thread.join(timeout=30)
    frames = []
    while (frame := listener.recv(timeout=0)) is not None:
        frames.append(frame)
    listener.shutdown()
    assert status == 0
    summary = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert summary["node"] == "counter" and summary["peers"] == {"2": "alive"}
    pushes = counter_pushes(frames)
    assert len(pushes) >= 5 and pushes == sorted(pushes) and pushes[-1] >= 5  # it heard beats


def test_a_package_adds_a_node_type_as_an_entry_point(monkeypatch):
    """What a node process of ``launch`` finds with no registry line: the type another
    package declares in the group ``wheelchair_sim.node_types``."""
    monkeypatch.setattr(registry, "NODE_TYPES", {"plant": registry.NODE_TYPES["plant"]})
    monkeypatch.setattr(registry, "_plugins", None)
    point = importlib.metadata.EntryPoint("beat_counter", "beat_counter:BeatCounter", registry.ENTRY_POINT_GROUP)
    monkeypatch.setattr(importlib.metadata, "entry_points",
                        lambda group: [point] if group == registry.ENTRY_POINT_GROUP else [])
    assert registry.node_class("beat_counter") is BeatCounter
    entry = scenario_from_data({"duration": 1, "nodes": [COUNTER]}).scenario.nodes[0]
    assert entry.params == BeatCounter.Config()
