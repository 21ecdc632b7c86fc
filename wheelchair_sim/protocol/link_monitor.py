"""Per-link statistics and liveness: one LinkMonitor per (sending node, message).

A link is ``ok`` while its last good frame is younger than ``stale_after``, ``stale`` until
``lost_after``, then ``lost`` (also before its first good frame). Ages are measured on the
injected clock, a callable returning seconds, so timeouts hold in sped-up lockstep runs.

A burst of ``BAD_MAC`` rejections (``bad_mac_alarm``: so many within a sliding window) sets
``under_attack``: a genuine sender with the right key never makes one, so a burst is a forger,
a replaying device or a node with the wrong key.

Inter-arrival jitter is the running mean absolute deviation of the gap between good frames
from the message's period, smoothed as RFC 3550 smooths its jitter (gain 1/16). Latency is
recorded when the caller knows the send time on the same clock.
"""
from __future__ import annotations

import collections
import dataclasses
import enum
from collections.abc import Callable

Clock = Callable[[], float]


class LinkState(enum.Enum):
    OK = "ok"
    STALE = "stale"
    LOST = "lost"


@dataclasses.dataclass(frozen=True)
class LinkTimeouts:
    """When a link turns stale and lost [s] after its last good frame."""

    stale_after: float
    lost_after: float

    def __post_init__(self):
        if not 0 < self.stale_after <= self.lost_after:
            raise ValueError(f"need 0 < stale_after <= lost_after, got {self.stale_after}, {self.lost_after}")


class LinkMonitor:
    """What one link has delivered: counts, each rejection reason, timing, and its state."""

    JITTER_GAIN = 1 / 16

    def __init__(self, node_id: int, message: str, clock: Clock, timeouts: LinkTimeouts,
                 period: float | None = None, bad_mac_alarm=None):
        self.node_id = node_id
        self.message = message
        self.timeouts = timeouts
        self.period = period  # s, the DBC cycle time; None for event messages
        self._clock = clock
        self.received = 0  # good frames handed on
        self.lost = 0  # frames missing from counter gaps
        self.resyncs = 0  # times the counter jumped too far and the link started over
        self.rejected: collections.Counter = collections.Counter()  # Reason -> count
        self.last_good: float | None = None  # clock time of the last good frame
        self.jitter = 0.0  # s
        self.max_gap = 0.0  # s, the longest gap between good frames
        self.latency: float | None = None  # s, of the last good frame, when known
        self.max_latency = 0.0
        # BAD_MAC alarm: (count, window s) from the settings; the times of the recent ones
        self._alarm = (bad_mac_alarm.count, bad_mac_alarm.window) if bad_mac_alarm is not None else None
        self._bad_macs: collections.deque[float] = collections.deque()

    def record_good(self, lost: int = 0, sent_at: float | None = None) -> None:
        now = self._clock()
        last_good = self.last_good
        if last_good is not None:
            gap = now - last_good
            if gap > self.max_gap:  # max(), as a comparison (a NaN gap never counts)
                self.max_gap = gap
            period = self.period
            if period is not None:
                jitter = self.jitter
                self.jitter = jitter + (abs(gap - period * (1 + lost)) - jitter) * self.JITTER_GAIN
        if sent_at is not None:
            self.latency = latency = now - sent_at
            if latency > self.max_latency:
                self.max_latency = latency
        self.last_good = now
        self.received += 1
        self.lost += lost

    def record_rejected(self, reason) -> None:
        self.rejected[reason] += 1
        if self._alarm is not None and getattr(reason, "name", None) == "BAD_MAC":
            self._bad_macs.append(self._clock())
            if len(self._bad_macs) > self._alarm[0]:
                self._bad_macs.popleft()

    @property
    def under_attack(self) -> bool:
        """``bad_mac_alarm.count`` BAD_MAC rejections within the last ``bad_mac_alarm.window`` s."""
        if self._alarm is None or len(self._bad_macs) < self._alarm[0]:
            return False
        return self._clock() - self._bad_macs[0] <= self._alarm[1]

    def record_resync(self) -> None:
        self.resyncs += 1

    @property
    def age(self) -> float | None:
        """Seconds since the last good frame, None before the first."""
        return None if self.last_good is None else self._clock() - self.last_good

    @property
    def state(self) -> LinkState:
        age = self.age
        if age is None or age >= self.timeouts.lost_after:
            return LinkState.LOST
        if age >= self.timeouts.stale_after:
            return LinkState.STALE
        return LinkState.OK

    def summary(self) -> dict:
        """Plain data for logs and STATUS displays."""
        return {
            "node_id": self.node_id,
            "message": self.message,
            "state": self.state.value,
            "received": self.received,
            "lost": self.lost,
            "resyncs": self.resyncs,
            "under_attack": self.under_attack,
            "rejected": {getattr(reason, "value", str(reason)): count for reason, count in self.rejected.items()},
            "age": self.age,
            "jitter": self.jitter,
            "max_gap": self.max_gap,
            "latency": self.latency,
            "max_latency": self.max_latency,
        }

    def __repr__(self) -> str:
        return (f"LinkMonitor(node {self.node_id}, {self.message}: {self.state.value}, "
                f"received={self.received}, lost={self.lost}, rejected={dict(self.rejected)})")
