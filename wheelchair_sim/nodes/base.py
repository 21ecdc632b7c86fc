"""The node contract: what every node on the wheelchair bus is and does.

A node is one unit of the chair's software (the plant standing in for the motors, a joystick
module, the navigation controller, ...). Like a python-can interface under ``BusABC``, every
node is a small subclass of :class:`Node` in a module of its own, chosen by name from a
scenario file (see ``nodes.registry``). A node

- has a ``name`` and a ``node_id`` (1..127, carried in every identifier it sends);
- **receives** frames through :meth:`Node.handle`: the protocol layer's one decode path checks
  each frame; good ones reach :meth:`Node.on_message` as typed messages, heartbeats update the
  node table, and bad ones are counted per link and dropped;
- runs **periodic tasks** registered with :meth:`Node.every`, each on its own grid of the
  node's clock (``start + k·period``, so a task never drifts);
- **sends** typed messages with :meth:`Node.send`; frames wait in the node's outbox until the
  runtime takes them (:meth:`Node.take_outbox`), so a node never touches a bus; they are light
  ``protocol.frame.Frame`` records (a real-time runner makes ``can.Message`` of them);
- gets its time only from the **injected clock** it was built with (seconds, a callable): the
  lockstep runner's simulated clock or the wall clock, the node cannot tell which;
- beats its HEARTBEAT, keeps its peers' node table, sends SecOC freshness syncs when it has a
  key, and reports link statistics, all here, so no node re-implements them;
- notices a link under attack (a burst of BAD_MAC rejections, see ``LinkMonitor.under_attack``):
  it notes it once per burst and its HEARTBEAT health is at least WARNING while it lasts;
- **summarises** itself (:meth:`Node.summary`: its counters, rejections, links and events),
  the same in both runtimes, which add only what is theirs; a node type adds its own part
  by overriding it (the plant node where the chair ended).

A node never raises out of :meth:`handle` or :meth:`run_due`: a frame that fails the checks is
counted and dropped, a message its handler cannot take (a bug, a NaN) is counted in
``handler_errors`` and logged once per kind, and the node carries on.
"""
from __future__ import annotations

import dataclasses
import heapq
import logging
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import ClassVar

import can

from ..protocol import EncodeError, Received, Receiver, Rejected, Transmitter
from ..protocol import dbc, secoc
from ..protocol.frame import Frame
from ..protocol.heartbeat import HeartbeatSender, NodeTable, PeerState
from ..protocol.messages import Health, Heartbeat, NodeState, NodeType
from ..protocol.settings import ProtocolSettings
from ..plant.chair import ChairSpec, DriveGeometry
from ..plant.range_sensors import RangeSensorsConfig
from ..plant.world import World

Clock = Callable[[], float]
log = logging.getLogger(__name__)
_NODE_MASK = dbc.NODE_MASK


@dataclass(frozen=True)
class RunContext:
    """What the runtime gives every node it builds: the clock and the run's shared settings.

    ``seed`` seeds the node's own random generator (each node derives its stream from it and
    its node id); ``world`` is the scenario's world, for nodes that need one (the plant);
    ``chair`` is the drive geometry of the scenario's chair (wheel radius, track, limits), for
    every node that turns speeds into wheel speeds or wheel counts into distance;
    ``range_sensors`` the range sensors its plant carries (None: none), for a node that reads
    them; ``links`` the run's in-process links by name, which a node that owns one puts there
    (the plant's ``"lidar"``) and a node built later in the same process may take: a lockstep run
    has them, separate processes do not.
    """

    clock: Clock
    seed: int = 0
    world: World | None = None
    settings: ProtocolSettings = field(default_factory=ProtocolSettings)
    key: secoc.SecretKey | None = None
    freshness_start: int = 0
    chair: DriveGeometry = field(default_factory=lambda: DriveGeometry.of(ChairSpec()))
    range_sensors: RangeSensorsConfig | None = None
    links: dict = field(default_factory=dict)


@dataclass
class Task:
    """A periodic task: ``action`` runs at ``start + k·period`` on the node's clock.

    A node that falls behind (a stalled process, a slow machine) skips the runs it missed, or,
    up to ``catch_up`` seconds of them, makes them up in a burst: a physics step must not be
    skipped, a stale heartbeat or command should be.
    """

    name: str
    period: float
    action: Callable[[], None]
    start: float
    catch_up: float = 0.0
    runs: int = 0

    @property
    def next_due(self) -> float:
        return self.start + self.runs * self.period


@dataclass
class NodeEvent:
    """Something a node noticed that a person should hear of (a peer offline, a failsafe)."""

    time: float
    node: str
    text: str


@dataclass
class NodeStats:
    """Counts a node keeps besides its links' own."""

    sent: int = 0
    echoes: int = 0  # frames bearing this node's own id (a bus that loops frames back)
    encode_errors: int = 0
    handler_errors: int = 0
    task_errors: int = 0
    missed_deadlines: int = 0  # task runs skipped because the node fell a period behind
    #: the same, per task name: what a slow host cost each (a plant's world time is its
    #: ``physics`` runs missed times the physics step)
    missed_by_task: dict[str, int] = field(default_factory=dict)
    max_lateness: float = 0.0  # s, the latest a task ran after its due time
    events: list[NodeEvent] = field(default_factory=list)


class Node:
    """Base of every node; subclasses set ``node_type`` and ``subscribes`` and add tasks."""

    node_type: ClassVar[NodeType] = NodeType.OTHER
    #: message names this node wants besides HEARTBEAT (and SECOC_SYNC with a key); the
    #: runtime filters the rest out before decoding, as a CAN controller's acceptance filter.
    subscribes: ClassVar[tuple[str, ...]] = ()
    #: command messages this node sends (their SecOC freshness is announced from the start)
    sends_commands: ClassVar[tuple[str, ...]] = ()
    #: how often the node table is checked for peers going stale or offline, s
    PEER_CHECK_PERIOD: ClassVar[float] = 0.1
    #: s; a link's attack is noted again only this long after its last note (a flapping alarm
    #: must not flood the log)
    ATTACK_NOTE_INTERVAL: ClassVar[float] = 10.0

    def __init__(self, name: str, node_id: int, context: RunContext) -> None:
        if not 1 <= node_id <= dbc.NODE_MASK:
            raise ValueError(f"node {name!r}: node_id must be 1..{dbc.NODE_MASK}, got {node_id}")
        self.name = name
        self.node_id = node_id
        self.context = context
        self.clock = clock = context.clock
        self.settings = context.settings
        key = context.key
        self.transmitter = Transmitter(node_id, key=key, freshness_start=context.freshness_start,
                                       sync_period=self.settings.sync_period,
                                       sends=self.sends_commands)
        self.receiver = Receiver(clock, key=key, settings=self.settings)
        self.heartbeat = HeartbeatSender(self.node_type, clock, self.settings.heartbeat.period)
        self.peers = NodeTable(clock, self.settings.heartbeat)
        self.stats = NodeStats()
        self._peer_states: dict[int, PeerState] = {}
        self.links_under_attack: set[tuple[int, str]] = set()  # (node id, message) now
        self._attack_noted: dict[tuple[int, str], float] = {}  # when each was last noted
        self._outbox: list[Frame | can.Message] = []
        self._tasks: list[Task] = []
        self._due: list[tuple[float, int, Task]] = []  # heap: (next due, registration, task)
        self._logged_errors: set[str] = set()
        self._has_key = key is not None
        self.every(self.heartbeat.period, self._beat, "heartbeat")
        self.every(self.PEER_CHECK_PERIOD, self._check_peers, "peers")

    # -- what subclasses use -----------------------------------------------------------------

    def every(self, period: float, action: Callable[[], None], name: str | None = None,
              phase: float = 0.0, catch_up: float = 0.0) -> Task:
        """Run ``action`` every ``period`` seconds, first at ``now + phase``; runs missed by
        up to ``catch_up`` seconds are made up (see :class:`Task`), older ones skipped."""
        if not (isinstance(period, (int, float)) and math.isfinite(period) and period > 0):
            raise ValueError(f"node {self.name!r}: task period must be a positive number, not {period!r}")
        task = Task(name or action.__name__, float(period), action, self.clock() + phase, catch_up)
        self._tasks.append(task)
        heapq.heappush(self._due, (task.next_due, len(self._tasks), task))
        return task

    def send(self, message: object) -> bool:
        """Queue ``message`` for the bus; False (counted, logged once) if it cannot be encoded."""
        try:
            frame = self.transmitter.frame(message, self.clock())
        except EncodeError as error:
            self.stats.encode_errors += 1
            self._log_once(f"encode:{type(message).__name__}", f"cannot send {error}")
            return False
        self._outbox.append(frame)
        self.stats.sent += 1
        return True

    def on_message(self, received: Received) -> None:
        """A good message for this node (override). ``received.message`` is typed."""

    def on_peer_change(self, node_id: int, state: PeerState) -> None:
        """A peer went alive, stale or offline (override to react, e.g. a failsafe)."""

    def note(self, text: str) -> None:
        """Record an event a person should hear of (kept in ``stats.events`` and logged)."""
        self.stats.events.append(NodeEvent(self.clock(), self.name, text))
        log.info("%s at %.3f s: %s", self.name, self.clock(), text)

    # -- what the runtime calls --------------------------------------------------------------

    def start(self) -> None:
        """Called once before the first task runs; the node is then operational."""
        self.heartbeat.state = NodeState.OPERATIONAL

    def handle(self, frame: can.Message | Frame) -> Received | Rejected | None:
        """Take one frame off the bus: decode, check, count, dispatch. Never raises.

        A frame with this node's own id is its own, looped back by the bus (udp_multicast
        does that): it is counted in ``stats.echoes`` and not decoded (None)."""
        if frame.arbitration_id & _NODE_MASK == self.node_id and not frame.is_extended_id:
            self.stats.echoes += 1
            return None
        result = self.receiver.receive(frame)
        if isinstance(result, Rejected):
            return result
        message = result.message
        try:
            if isinstance(message, Heartbeat):
                if self.peers.update(result.node_id, message):
                    self.note(f"peer {result.node_id} restarted (uptime went back)")
            self.on_message(result)
        except Exception as error:  # a handler must not take the node down
            self.stats.handler_errors += 1
            self._log_once(f"handler:{type(message).__name__}:{type(error).__name__}",
                           f"handling {type(message).__name__} failed: {error!r}")
        return result

    def next_due(self) -> float:
        """Clock time of the earliest task due."""
        return self._due[0][0]

    def run_due(self) -> None:
        """Run every task due by now, in order of due time then registration. Never raises."""
        now = self.clock()
        due, stats, heappop, heappush = self._due, self.stats, heapq.heappop, heapq.heappush
        until = now + 1e-9
        while due[0][0] <= until:
            due_at, order, task = heappop(due)
            late = now - due_at
            if late > stats.max_lateness:
                stats.max_lateness = late
            task.runs = runs = task.runs + 1
            period = task.period
            next_due = task.start + runs * period  # task.next_due
            if next_due <= now - task.catch_up - period:
                # too far behind to make up: skip to at most ``catch_up`` of backlog
                skip_to = math.floor((now - task.catch_up - task.start) / task.period) + 1
                missed = skip_to - task.runs
                self.stats.missed_deadlines += missed
                self.stats.missed_by_task[task.name] = self.stats.missed_by_task.get(task.name, 0) + missed
                task.runs = skip_to
                next_due = task.next_due
            heappush(due, (next_due, order, task))
            try:
                task.action()
            except Exception as error:
                self.stats.task_errors += 1
                self._log_once(f"task:{task.name}:{type(error).__name__}",
                               f"task {task.name} failed: {error!r}")

    def take_outbox(self) -> list[Frame | can.Message]:
        """The frames sent since the last call, oldest first (``Frame`` records; SecOC syncs
        as ``can.Message``)."""
        frames, self._outbox = self._outbox, []
        return frames

    def accepts(self) -> frozenset[str]:
        """Message names this node's acceptance filter lets through."""
        names = {"HEARTBEAT", "ESTOP", *self.subscribes}
        if self._has_key:
            names.add("SECOC_SYNC")
        return frozenset(names)

    def close(self) -> None:
        """Release what the node holds (override; call super)."""

    # -- summary -----------------------------------------------------------------------------

    def summary(self) -> dict:
        """What the node did, as plain JSON: frames ``sent``, ``encode_errors``,
        ``handler_errors``, ``task_errors``, frames ``rejected`` per reason, its ``links``
        (:meth:`link_summary`) and its ``events`` (``"<time s> <text>"``). A subclass adds its
        own keys (call super)."""
        stats = self.stats
        return {"sent": stats.sent, "encode_errors": stats.encode_errors,
                "handler_errors": stats.handler_errors, "task_errors": stats.task_errors,
                "rejected": {reason.name: n for reason, n in self.receiver.rejections.items()},
                "links": self.link_summary(),
                "events": [f"{event.time:.3f} {event.text}" for event in stats.events]}

    def link_summary(self) -> dict[str, dict]:
        """Per link ``"<message> from <node id>"``: the link monitor's summary."""
        return {f"{message} from {node_id}": monitor.summary()
                for (node_id, message), monitor in sorted(self.receiver.links.items())}

    # -- internals ---------------------------------------------------------------------------

    def _beat(self) -> None:
        beat = self.heartbeat.due()
        if beat is not None:
            if self.links_under_attack and beat.health < Health.WARNING:
                beat = dataclasses.replace(beat, health=Health.WARNING)
            self.send(beat)
        for frame in self.transmitter.due_sync_frames(self.clock()):
            self._outbox.append(frame)
            self.stats.sent += 1

    def _check_peers(self) -> None:
        for node_id, state in self.peers.states().items():
            if self._peer_states.get(node_id) != state:
                peer = self.peers.peers[node_id]
                self.note(f"peer {node_id} ({peer.node_type.name.lower()}) {state.value}")
                self._peer_states[node_id] = state
                self.on_peer_change(node_id, state)
        self._check_attacks()

    def _check_attacks(self) -> None:
        """Links with a burst of BAD_MAC rejections: noted once per burst (at most once per
        ``ATTACK_NOTE_INTERVAL`` per link), and the HEARTBEAT's health WARNING while any lasts."""
        now = self.clock()
        attacked = {link for link, monitor in self.receiver.links.items() if monitor.under_attack}
        alarm = self.settings.bad_mac_alarm
        for node_id, message in sorted(attacked - self.links_under_attack):
            last = self._attack_noted.get((node_id, message))
            if last is None or now - last >= self.ATTACK_NOTE_INTERVAL:
                self._attack_noted[(node_id, message)] = now
                self.note(f"link {message} from node {node_id} under attack or on a wrong key: "
                          f"{alarm.count} or more bad MACs within {alarm.window:g} s")
        self.links_under_attack = attacked

    def _log_once(self, kind: str, text: str) -> None:
        if kind not in self._logged_errors:
            self._logged_errors.add(kind)
            log.warning("%s: %s (further ones counted only)", self.name, text)

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.name!r}, node_id={self.node_id})"
