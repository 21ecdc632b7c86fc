"""Replaying a recorded bus log into a new lockstep run.

``replay(log, only=["JOYSTICK"])`` reads those frames from the log, removes from the scenario
the node(s) that sent them and runs the scenario with a :class:`ReplayNode` in their place, so
a recorded human drives a new run (a changed controller, another world, other impairments).
The scenario is the one named, or the ``scenario.yaml`` a run left beside its log.
"""
from __future__ import annotations

from pathlib import Path

from ..config import ConfigError
from ..nodes import registry
from ..nodes.replay_node import ReplayNode, read_frames
from ..protocol import dbc
from .lockstep import LockstepRun, RunResult
from .scenario import LoadedScenario, load_scenario


def replay(log: str | Path, only: list[str], scenario: str | Path | None = None,
           out_dir: str | Path | None = None, progress: bool = False) -> RunResult:
    log = Path(log)
    if not log.is_file():
        raise ConfigError(f"{log}: log file not found")
    if scenario is None:
        scenario = log.parent / "scenario.yaml"
        if not scenario.is_file():
            raise ConfigError(f"{log}: no scenario.yaml beside the log; name one with --scenario")
    loaded = load_scenario(scenario)
    frames = read_frames(log, only)
    if not frames:
        raise ConfigError(f"{log}: no {', '.join(only)} frames in the log")
    senders = sorted({frame.arbitration_id & dbc.NODE_MASK for frame in frames})
    replaced = [entry for entry in loaded.scenario.nodes if entry.node_id in senders]
    kept = tuple(entry for entry in loaded.scenario.nodes if entry.node_id not in senders)
    new = LoadedScenario(loaded.scenario.model_copy(update={"nodes": kept}),
                         loaded.source, loaded.folder)
    run = LockstepRun(new, out_dir, progress=progress)
    for node_id in senders:
        entry = next((e for e in replaced if e.node_id == node_id), None)
        node_type = registry.node_class(entry.type).node_type if entry else ReplayNode.node_type
        name = f"replay_{entry.name}" if entry else f"replay_{node_id}"
        mine = [frame for frame in frames if frame.arbitration_id & dbc.NODE_MASK == node_id]
        node = ReplayNode(name, node_id, run.context, mine, node_type)
        run.add_node(node)
    try:
        return run.run()
    finally:
        run.close()
