"""Heartbeats and the node table.

Every node sends HEARTBEAT (node type, state, health, uptime) once a period, as CANopen's
0x700+id heartbeat and DroneCAN's NodeStatus do; its node id is in the identifier. Each node
keeps a ``NodeTable`` of its peers: ``alive`` while beats arrive, ``stale`` after
``stale_after_missed`` periods without one, ``offline`` after ``offline_after`` seconds (DroneCAN:
3 missed beats, 3 s). A peer whose uptime went backwards has restarted.

Both take an injected clock (a callable returning seconds), never the wall clock.
"""
from __future__ import annotations

import dataclasses
import enum
from collections.abc import Callable

from . import dbc
from .messages import Health, Heartbeat, NodeState, NodeType
from .settings import HeartbeatSettings

Clock = Callable[[], float]
# A clock stepped 0.01 s ten times reads 0.09999999999999999: a beat due at 0.1 is due then.
TICK_TOLERANCE = 1e-9


def default_period() -> float:
    """The HEARTBEAT cycle time from the DBC [s]."""
    return dbc.default_catalog().by_name[Heartbeat.MESSAGE].cycle_time


class HeartbeatSender:
    """Says when this node's next HEARTBEAT is due, and what it holds."""

    def __init__(self, node_type: NodeType, clock: Clock, period: float | None = None):
        self.node_type = node_type
        self.period = period or default_period()
        self._clock = clock
        self._started = clock()
        self._next_due = self._started
        self.state = NodeState.INITIALIZATION
        self.health = Health.OK

    @property
    def uptime(self) -> float:
        return self._clock() - self._started

    def due(self) -> Heartbeat | None:
        """The heartbeat to send now, or None if the period has not passed yet."""
        now = self._clock()
        if now + TICK_TOLERANCE < self._next_due:
            return None
        # Keep to the period's grid; after a long pause, beat once and carry on from now.
        self._next_due += self.period
        if self._next_due <= now:
            self._next_due = now + self.period
        return Heartbeat(self.node_type, self.state, self.health, round(self.uptime, 2))


class PeerState(enum.Enum):
    ALIVE = "alive"
    STALE = "stale"
    OFFLINE = "offline"


@dataclasses.dataclass
class Peer:
    """What a node knows of one peer."""

    node_id: int
    node_type: NodeType
    state: NodeState
    health: Health
    uptime: float  # s, as last reported
    last_seen: float  # on the observer's clock
    beats: int = 1
    restarts: int = 0


class NodeTable:
    """The peers a node has heard, each alive, stale or offline by the observer's clock."""

    def __init__(self, clock: Clock, settings: HeartbeatSettings | None = None):
        settings = settings or HeartbeatSettings()
        self._clock = clock
        self.period = settings.period or default_period()
        self.stale_after = self.period * settings.stale_after_missed
        self.offline_after = settings.offline_after
        self.peers: dict[int, Peer] = {}
        self.restart_events: list[tuple[int, float]] = []  # (node id, observer time)

    def update(self, node_id: int, heartbeat: Heartbeat) -> bool:
        """Record a heartbeat from ``node_id``; True if it shows the peer restarted."""
        now = self._clock()
        peer = self.peers.get(node_id)
        if peer is None:
            self.peers[node_id] = Peer(node_id, heartbeat.node_type, heartbeat.state, heartbeat.health,
                                       heartbeat.uptime, now)
            return False
        restarted = heartbeat.uptime < peer.uptime
        if restarted:
            peer.restarts += 1
            self.restart_events.append((node_id, now))
        peer.node_type, peer.state, peer.health = heartbeat.node_type, heartbeat.state, heartbeat.health
        peer.uptime, peer.last_seen = heartbeat.uptime, now
        peer.beats += 1
        return restarted

    def state(self, node_id: int) -> PeerState:
        """OFFLINE for a peer never heard."""
        peer = self.peers.get(node_id)
        if peer is None:
            return PeerState.OFFLINE
        silent = self._clock() - peer.last_seen
        if silent >= self.offline_after:
            return PeerState.OFFLINE
        if silent >= self.stale_after:
            return PeerState.STALE
        return PeerState.ALIVE

    def states(self) -> dict[int, PeerState]:
        return {node_id: self.state(node_id) for node_id in sorted(self.peers)}

    def __repr__(self) -> str:
        return f"NodeTable({ {n: s.value for n, s in self.states().items()} })"
