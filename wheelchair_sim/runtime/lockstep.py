"""The lockstep runner: every node in one process, on one simulated clock, with the physics.

Time is simulated and advances from event to event, so a run goes as fast as the computer
can, and one scenario with one seed gives one bus log, frame for frame:

- each node's tasks run at their due times on the shared :class:`SimClock` (the plant node's
  240 Hz physics is one of them);
- frames a node sends go through its link impairment (if the scenario has one), then onto
  the simulated bus: a single wire at the scenario's bitrate, where the waiting frame with
  the lowest identifier wins arbitration and holds the wire for its bit-stuffed wire time
  (:mod:`~wheelchair_sim.runtime.wire`); when it has been sent, every other node whose
  acceptance filter takes it receives it;
- everything that happens at one instant is ordered by a fixed rule (frames ending before
  tasks due, then the scenario's node order, then the order things were queued), never by
  chance;
- every frame on the wire, stamped with the simulated time it finished, goes to the run's
  :class:`~.recorder.RunRecorder` (the bus log, ``scenario.yaml``, ``summary.json``, the
  chair's ``trajectory.csv``); frames still waiting for the wire, on it, or delayed in an
  impairment when the run ends are counted in ``summary.json`` (``unsent_at_end``);
- with a key, every link's SecOC freshness starts at :data:`FRESHNESS_START`, so a keyed run
  repeats frame for frame too; every random stream is drawn as :mod:`.seeds` says.

The progress line on stderr is :mod:`.progress`'s; what the run achieved, :mod:`.metrics`.
"""
from __future__ import annotations

import sys

import heapq
import itertools
import math
import time
from dataclasses import dataclass, field
from pathlib import Path

import can

from ..nodes import registry
from ..nodes.base import Node
from ..protocol import dbc, secoc
from .impairments import ImpairedLink
from .. import seeds
from .progress import RunProgress
from .recorder import RunRecorder
from .scenario import LoadedScenario
from .wire import wire_time

_FRAME_DONE, _TASK = 0, 1  # event kinds, in the order they run at one instant
# The events are a heap of (time, kind, node index or -1, sequence, payload). Two are kept
# out of it, in the place the heap would give them: the frame on the wire (one at a time,
# its end an event of kind _FRAME_DONE beside the heap), and the wire's arbitration (a flag,
# acted on once nothing else is due at the instant, where its event would have come last).
#: every link's first SecOC freshness value in a keyed lockstep run: fixed, so that a keyed run
#: repeats frame for frame too (a real-time node starts from the wall clock instead, see
#: docs/protocol.md, "Restarts")
FRESHNESS_START = 0


class SimClock:
    """The simulated clock: seconds since the run started, set by the runner."""

    __slots__ = ("now",)

    def __init__(self) -> None:
        self.now = 0.0

    def __call__(self) -> float:
        return self.now


@dataclass
class BusStats:
    frames: int = 0
    bits: int = 0
    busy_time: float = 0.0
    queued_max: int = 0
    by_message: dict[str, int] = field(default_factory=dict)
    #: frames sent but not on the bus log when the run ended: waiting for the wire, on the
    #: wire (begun, not finished), delayed in a link impairment
    unsent_at_end: dict[str, int] = field(default_factory=dict)

    def load(self, duration: float) -> float:
        """Share of the time the wire was busy."""
        return self.busy_time / duration if duration > 0 else 0.0


@dataclass
class RunResult:
    """What a lockstep run leaves behind."""

    scenario: LoadedScenario
    nodes: dict[str, Node]
    duration: float
    bus: BusStats
    links: dict[str, ImpairedLink]
    log_path: Path | None
    wall_time: float
    key_fingerprint: str | None = None  # of the SecOC key, if the run was keyed (never the key)
    recorder: RunRecorder | None = None  # the run's files, if it had an output folder

    def node(self, name: str) -> Node:
        return self.nodes[name]

    def first(self, cls: type) -> Node | None:
        """The run's first node of type ``cls`` (None: none)."""
        return next((node for node in self.nodes.values() if isinstance(node, cls)), None)

    @property
    def navigation(self):
        """The run's navigation controller, or None; found without importing its module, since
        a run imports a node type only when its scenario names it (the planner's scipy is not
        small)."""
        module = sys.modules.get("wheelchair_sim.nodes.navigation_node")
        return None if module is None else self.first(module.NavigationNode)

    def summary(self) -> dict:
        return {
            "scenario": self.scenario.source,
            "seed": self.scenario.scenario.seed,
            "simulated_s": round(self.duration, 6),
            "wall_s": round(self.wall_time, 3),
            "keyed": self.key_fingerprint is not None,
            "key_fingerprint": self.key_fingerprint,
            "bus": {"frames": self.bus.frames, "load": round(self.bus.load(self.duration), 4),
                    "by_message": dict(sorted(self.bus.by_message.items())),
                    "unsent_at_end": dict(self.bus.unsent_at_end)},
            "impairments": {name: {"offered": link.counts.offered, "lost": link.counts.lost,
                                   "corrupted": link.counts.corrupted,
                                   "duplicated": link.counts.duplicated}
                            for name, link in self.links.items()},
            "nodes": {name: node.summary() for name, node in self.nodes.items()},
        }


class LockstepRun:
    """One run of a loaded scenario; :meth:`run` it, then read :class:`RunResult`."""

    def __init__(self, loaded: LoadedScenario, out_dir: str | Path | None = None, *,
                 key: secoc.SecretKey | None = None, progress: bool = False) -> None:
        scenario = loaded.scenario
        self.loaded = loaded
        self.clock = SimClock()
        self.key = key
        self.context = loaded.run_context(self.clock, key=key, freshness_start=FRESHNESS_START)
        self.nodes: list[Node] = []
        self._dies_at: list[float] = []
        for entry in scenario.nodes:
            self.nodes.append(registry.build(loaded.resolved_entry(entry.name), self.context))
            self._dies_at.append(entry.stop_at if entry.stop_at is not None else math.inf)
        self.bitrate = scenario.bitrate
        self.progress = progress
        catalog = dbc.default_catalog()
        function_codes = {spec.name: spec.function_code for spec in catalog}
        # acceptance filters: function codes each node takes
        self._accepts = [frozenset(function_codes[name] for name in node.accepts())
                         for node in self.nodes]
        self._names = {spec.function_code: spec.name for spec in catalog}
        self.links: dict[str, ImpairedLink] = {}
        self._impair: dict[tuple[int, int | None], ImpairedLink] = {}
        ids = {node.name: node.node_id for node in self.nodes}
        for impairment in scenario.impairments:
            sender = ids[impairment.sender]
            link = ImpairedLink(impairment, seeds.generator(
                scenario.seed, sender, seeds.impairment_stream(impairment.message)))
            code = function_codes[impairment.message] if impairment.message else None
            self._impair[(sender, code)] = link
            self.links[f"{impairment.sender}/{impairment.message or '*'}"] = link
        self.bus = BusStats()
        self.out_dir = Path(out_dir) if out_dir is not None else None
        self.recorder = RunRecorder(self.out_dir, loaded) if self.out_dir is not None else None
        self.log_path = self.recorder.log_path if self.recorder is not None else None
        self._record = self.recorder.record if self.recorder is not None else None
        self._events: list = []
        self._sequence = itertools.count()
        self._waiting: list = []  # frames waiting for the wire: (id, seq, frame, sender index)
        self._wire_busy_until = 0.0
        self._wire_idle = True
        #: an arbitration is due at this instant, once every event due at it has run
        self._arbitrate = False
        #: the frame on the wire: the event of its end, (time, _FRAME_DONE, -1, sequence,
        #: frame, sender index), or None
        self._on_wire: tuple | None = None

    def add_node(self, node: Node) -> None:
        """Add a node built on this run's context (before :meth:`run`)."""
        function_codes = {spec.name: spec.function_code for spec in dbc.default_catalog()}
        self.nodes.append(node)
        self._dies_at.append(math.inf)
        self._accepts.append(frozenset(function_codes[name] for name in node.accepts()))

    # -- scheduling --------------------------------------------------------------------------

    def _push(self, when: float, kind: int, index: int, payload=None) -> None:
        heapq.heappush(self._events, (when, kind, index, next(self._sequence), payload))

    def _collect(self, index: int) -> None:
        """Take a node's outbox onto its impaired link and the bus."""
        node = self.nodes[index]
        frames = node.take_outbox()
        if not frames:
            return
        if not self._impair:  # no impairments in this scenario: straight onto the bus
            for frame in frames:
                self._offer(frame, index)
            return
        for frame in frames:
            link = self._impair.get((node.node_id, frame.arbitration_id >> dbc.FUNCTION_SHIFT))
            link = link or self._impair.get((node.node_id, None))
            if link is None:
                self._offer(frame, index)
            else:
                for when, impaired in link.apply(frame, self.clock.now):
                    if when <= self.clock.now:
                        self._offer(impaired, index)
                    else:
                        self._push(when, _FRAME_DONE, -1, ("enter", impaired, index))

    def _offer(self, frame: can.Message, sender: int) -> None:
        waiting = self._waiting
        heapq.heappush(waiting, (frame.arbitration_id, next(self._sequence), frame, sender))
        if len(waiting) > self.bus.queued_max:
            self.bus.queued_max = len(waiting)
        if self._wire_idle:
            # arbitrate once everything due at this instant has queued its frames
            self._wire_idle = False
            self._arbitrate = True

    def _start_transmission(self) -> None:
        """The waiting frame with the lowest identifier takes the wire."""
        if not self._waiting:
            self._wire_idle = True
            return
        _, _, frame, sender = heapq.heappop(self._waiting)
        duration = wire_time(frame, self.bitrate)
        self.bus.busy_time += duration
        self._on_wire = (self.clock.now + duration, _FRAME_DONE, -1, next(self._sequence), frame, sender)

    def _frame_sent(self, frame: can.Message, sender: int) -> None:
        now = self.clock.now
        # the frame as it appears on the wire: stamped with the time it finished (a frame in
        # a node's outbox is the runner's from then on, so it is stamped in place)
        frame.timestamp = now
        code = frame.arbitration_id >> dbc.FUNCTION_SHIFT
        bus = self.bus
        bus.frames += 1
        name = self._names.get(code, "unknown")
        by_message = bus.by_message
        by_message[name] = by_message.get(name, 0) + 1
        if self._record is not None:
            self._record(frame)
        receivers = self._receivers.get(code)
        if receivers is not None:
            nodes, dies_at, collect = self.nodes, self._dies_at, self._collect
            for index in receivers:
                if index != sender and now < dies_at[index]:
                    nodes[index].handle(frame)
                    collect(index)
        self._arbitrate = True  # the next frame: once this instant has queued its own

    # -- running -----------------------------------------------------------------------------

    def run(self, duration: float | None = None) -> RunResult:
        """Run to ``duration`` simulated seconds (default: the scenario's)."""
        until = self.loaded.scenario.duration if duration is None else duration
        wall_start = time.perf_counter()
        # the acceptance filters by function code: which nodes (in order) take a frame
        self._receivers: dict[int, tuple[int, ...]] = {
            code: tuple(index for index, accepts in enumerate(self._accepts) if code in accepts)
            for code in set().union(*self._accepts)}
        for index, node in enumerate(self.nodes):
            node.start()
            self._push(node.next_due(), _TASK, index)
        progress = RunProgress(self.loaded.name, until) if self.progress else None
        events, clock, nodes, dies_at = self._events, self.clock, self.nodes, self._dies_at
        heappop, heappush, sequence, collect = heapq.heappop, heapq.heappush, self._sequence, self._collect
        try:
            while True:
                wire = self._on_wire
                if self._arbitrate and (not events or events[0][0] > clock.now):
                    # nothing else is due at this instant: the wire's arbitration (as an event
                    # it would be the instant's last, so it runs here, and no event is queued)
                    self._arbitrate = False
                    self._start_transmission()
                    when = clock.now
                elif wire is not None and (not events or wire < events[0]) and wire[0] <= until:
                    # the frame on the wire ends before any event of the heap
                    self._on_wire = None
                    clock.now = when = wire[0]
                    self._frame_sent(wire[4], wire[5])
                elif events and events[0][0] <= until:
                    when, kind, index, _, payload = heappop(events)
                    clock.now = when
                    if kind == _TASK:
                        node = nodes[index]
                        if when >= dies_at[index]:
                            node.note("stopped (scenario stop_at)")
                            continue
                        node.run_due()
                        collect(index)
                        heappush(events, (node.next_due(), _TASK, index, next(sequence), None))
                    else:  # a delayed frame leaves its impaired link
                        self._offer(payload[1], payload[2])
                else:
                    break
                if progress is not None and progress.due():
                    progress.show(when, self.bus.frames)
            self.clock.now = until
            self.bus.unsent_at_end = self._unsent()
        finally:
            if progress is not None:
                progress.close(self.clock.now, self.bus.frames)
            if self.recorder is not None:
                self.recorder.close_log()
        result = RunResult(self.loaded, {node.name: node for node in self.nodes}, until,
                           self.bus, self.links, self.log_path, time.perf_counter() - wall_start,
                           self.key.fingerprint if self.key is not None else None, self.recorder)
        if self.recorder is not None:
            self.recorder.write_summary(result.summary())
            self.recorder.write_trajectory(result)
        return result

    def _unsent(self) -> dict[str, int]:
        """Frames still in the runner at the end: counted, so that none vanishes unreported."""
        delayed = sum(1 for event in self._events if event[1] == _FRAME_DONE)
        return {"waiting_for_wire": len(self._waiting), "on_wire": int(self._on_wire is not None),
                "delayed_by_impairment": delayed}

    def close(self) -> None:
        for node in self.nodes:
            node.close()


def run_scenario(loaded: LoadedScenario, out_dir: str | Path | None = None, **options) -> RunResult:
    """Build, run and close a lockstep run (the nodes stay readable in the result)."""
    run = LockstepRun(loaded, out_dir, **options)
    try:
        return run.run()
    finally:
        run.close()
