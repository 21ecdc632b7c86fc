"""Pairing the two frames of a pose: POSE (x, y) and POSE_HEADING (θ and standard deviations).

A pose does not fit one classic frame at the DBC's resolution, so a sender puts POSE and
POSE_HEADING on the bus in the same tick; their rolling counters advance together, so a
receiver pairs them by counter (see docs/protocol.md). The two frames need not arrive
together: a gateway or a lossy link may delay one of them by a period or more. So each
sender's halves wait, by counter, in a small window (``window`` counters, default 4: 80 ms of
a 20 ms pose); a half whose partner never comes (lost or rejected) is dropped when it falls
out of the window, or when a newer pair completes (a pose older than the one in use is of no
use). The 4-bit counter repeats every 16 frames, so the window stays well below that.
"""
from __future__ import annotations

from collections import OrderedDict
from dataclasses import dataclass

from ..protocol import Received
from ..protocol.messages import Pose, PoseHeading

COUNTER_VALUES = 16  # the rolling counter of the E2E profile (docs/protocol.md)


@dataclass(frozen=True)
class PairedPose:
    """A whole pose from one sender: world frame m, m, rad; standard deviations m, m, rad."""

    node_id: int
    x: float
    y: float
    theta: float
    std_x: float
    std_y: float
    std_theta: float


class PosePairing:
    """Feed it every POSE and POSE_HEADING received; it returns a :class:`PairedPose` when a
    pair with matching counters from one sender is complete."""

    def __init__(self, window: int = 4) -> None:
        if not 1 <= window <= COUNTER_VALUES // 2:
            raise ValueError(f"pose pairing window must be 1..{COUNTER_VALUES // 2} counters, got {window}")
        self.window = window
        # per sender, oldest first: counter -> [POSE or None, POSE_HEADING or None]
        self._pending: dict[int, OrderedDict[int, list]] = {}
        self.unpaired = 0  # halves dropped because their partner never came
        self.paired = 0  # whole poses returned

    def add(self, received: Received) -> PairedPose | None:
        message = received.message
        if not isinstance(message, (Pose, PoseHeading)):
            return None
        pending = self._pending.setdefault(received.node_id, OrderedDict())
        halves = pending.get(received.counter)
        slot = 0 if isinstance(message, Pose) else 1
        if halves is not None and halves[slot] is not None:
            # the same half again: the counter came round without its partner; start afresh
            del pending[received.counter]
            self.unpaired += 1
            halves = None
        if halves is None:
            halves = pending[received.counter] = [None, None]
            while len(pending) > self.window:  # the oldest half's partner is not coming
                pending.popitem(last=False)
                self.unpaired += 1
        halves[slot] = message
        pose, heading = halves
        if pose is None or heading is None:
            return None
        # complete: this pair and every older half are done with
        while True:
            counter, _ = pending.popitem(last=False)
            if counter == received.counter:
                break
            self.unpaired += 1
        self.paired += 1
        return PairedPose(received.node_id, pose.x, pose.y, heading.theta,
                          heading.std_x, heading.std_y, heading.std_theta)
