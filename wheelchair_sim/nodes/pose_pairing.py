"""Pairing the two frames of a pose: POSE (x, y) and POSE_HEADING (θ and standard deviations).

A pose does not fit one classic frame at the DBC's resolution, so a sender puts POSE and
POSE_HEADING on the bus in the same tick; their rolling counters advance together, so a
receiver pairs them by counter (see docs/protocol.md). A frame whose partner never comes (lost
or rejected) is dropped when the next pair starts.
"""
from __future__ import annotations

from dataclasses import dataclass

from ..protocol import Received
from ..protocol.messages import Pose, PoseHeading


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

    def __init__(self) -> None:
        self._halves: dict[int, tuple[int | None, Pose | None, PoseHeading | None]] = {}
        self.unpaired = 0  # halves dropped because their partner never came

    def add(self, received: Received) -> PairedPose | None:
        message = received.message
        if not isinstance(message, (Pose, PoseHeading)):
            return None
        counter, pose, heading = self._halves.get(received.node_id, (None, None, None))
        if counter != received.counter:
            if pose is not None or heading is not None:
                self.unpaired += 1
            counter, pose, heading = received.counter, None, None
        if isinstance(message, Pose):
            pose = message
        else:
            heading = message
        if pose is not None and heading is not None:
            self._halves.pop(received.node_id, None)
            return PairedPose(received.node_id, pose.x, pose.y, heading.theta,
                              heading.std_x, heading.std_y, heading.std_theta)
        self._halves[received.node_id] = (counter, pose, heading)
        return None
