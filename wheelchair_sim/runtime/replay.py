"""Replaying a recorded bus log into a new lockstep run.

``replay(log, only=["JOYSTICK"])`` reads those frames from the log, removes from the scenario
the node(s) that sent them and runs the scenario with a :class:`ReplayNode` in their place, so
a recorded human drives a new run (a changed controller, another world, other impairments).
The scenario is the one named, or the ``scenario.yaml`` a run left beside its log.

With a key (a log of a keyed run), each replaced sender's SECOC_SYNC frames are replayed with
its messages, so that the receivers learn the recorded links' freshness and check the recorded
MACs as they were; a log without them cannot be replayed under a key.
"""
from __future__ import annotations

from pathlib import Path

from ..config import ConfigError
from ..nodes import registry
from ..nodes.replay_node import ReplayNode, read_frames
from ..protocol import dbc, secoc
from .lockstep import LockstepRun, RunResult
from .scenario import LoadedScenario, load_scenario


def replay(log: str | Path, only: list[str], scenario: str | Path | None = None,
           out_dir: str | Path | None = None, progress: bool = False,
           key: secoc.SecretKey | None = None) -> RunResult:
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
    if key is not None:
        syncs = [f for f in read_frames(log, ["SECOC_SYNC"]) if f.arbitration_id & dbc.NODE_MASK in senders]
        unsynced = sorted(set(senders) - {f.arbitration_id & dbc.NODE_MASK for f in syncs})
        if unsynced:
            raise ConfigError(f"{log}: no SECOC_SYNC from node(s) {', '.join(map(str, unsynced))}: "
                              "the log was recorded without a key; replay it without one")
        frames += syncs
    replaced = [entry for entry in loaded.scenario.nodes if entry.node_id in senders]
    # the nodes kept obey the senders they had (a plant its commander, a controller its
    # joystick), now that a replay node stands in for them with the same node id
    kept = tuple(loaded.resolved_entry(entry.name) for entry in loaded.scenario.nodes
                 if entry.node_id not in senders)
    new = LoadedScenario(loaded.scenario.model_copy(update={"nodes": kept}),
                         loaded.source, loaded.folder)
    run = LockstepRun(new, out_dir, key=key, progress=progress)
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
