"""The navigation node's failsafe checks, handed to the chair's one human-command path
(:class:`~wheelchair_sim.drive.command.HumanCommand`): the POSE and WHEEL_ODOM links, the start
and goal (NO_PATH), the required peers, BLOCKED (``docs/navigation_node.md``, "Failsafes")."""
from __future__ import annotations

import math

from ...protocol import LinkState
from ...protocol.heartbeat import PeerState
from ...protocol.messages import Failsafe, FailsafeCause


class Watchdogs:
    """The failsafe checks (a part of :class:`~.node.NavigationNode`)."""

    def _link_ok(self, node_id: int | None, message: str) -> bool:
        return node_id is not None and self.receiver.link(node_id, message).state is LinkState.OK

    def _pose_lost(self) -> bool:
        """POSE_LINK: the POSE link not ``ok``, or no complete pose of late."""
        return (not self._link_ok(self.config.pose_node_id, "POSE")
                or self.clock() - self._pose_time > self._pose_stale_after)

    def _odometry_lost(self) -> bool:
        """ODOM_LINK: the plant's WHEEL_ODOM link not ``ok`` (if one is watched)."""
        odometry = self.config.odometry_node_id
        return odometry is not None and not self._link_ok(odometry, "WHEEL_ODOM")

    def _check_way(self) -> None:
        """The DL's start check on every pose until the chair first drives, its goal check at
        the first; a problem that appears or clears is noted."""
        dl = self.deliberative
        if self._driven:
            return
        before = dl.problem
        if self.pose_count == 0:
            dl.check_goal(self.pose)
        dl.check_start(self.pose)
        if (dl.problem is None) != (before is None):
            self.note(f"no way for the chair: {dl.problem}" if dl.problem else "a way for the chair")

    def _no_path(self) -> bool:
        """NO_PATH: the deliberative layer's problem (start or goal blocked, no way to the goal)."""
        return self.deliberative.active and self.deliberative.problem is not None

    def _peer_offline(self) -> bool:
        """NODE_OFFLINE: a required peer offline."""
        return any(self.peers.state(node_id) is PeerState.OFFLINE
                   for node_id in self.config.required_nodes)

    def _check_blocked(self, now: float) -> None:
        """Latch BLOCKED when a commanded wheel has not turned for ``blocked.after`` s."""
        b = self.config.blocked
        if self.wheel_speeds is None or self.command.holding:
            self._stalled_since = None
            return
        stalled = any(abs(command) >= b.min_wheel_speed and measured * math.copysign(1, command)
                      < b.ratio * abs(command)
                      for command, measured in zip(self._commanded, self.wheel_speeds))
        if not stalled:
            self._stalled_since = None
        elif self._stalled_since is None:
            self._stalled_since = now
        elif now - self._stalled_since >= b.after:
            self.command.latch(FailsafeCause.BLOCKED)
            self._stalled_since = None
            left, right = self.wheel_speeds
            self.note(f"blocked: wheels commanded {self._commanded[0]:.2f}, {self._commanded[1]:.2f}"
                      f" rad/s turn at {left:.2f}, {right:.2f} rad/s")

    def _report_unpaired(self) -> None:
        """POSE frames that come but never make a pose: say so once (the cause is POSE_LINK)."""
        if (not self._unpaired_reported and self.poses.paired == 0 and self.poses.unpaired >= 10
                and self._link_ok(self.config.pose_node_id, "POSE")):
            self._unpaired_reported = True
            self.note(f"POSE and POSE_HEADING from node {self.config.pose_node_id} arrive but do "
                      f"not pair ({self.poses.unpaired} halves dropped): no pose")
            self.command.record(FailsafeCause.POSE_LINK, "pose frames do not pair")

    def _update_failsafe(self) -> None:
        self._check_blocked(self.clock())
        if self.command.cause is FailsafeCause.POSE_LINK:
            self._report_unpaired()
        self.command.update(stopped=self.execution.stopped)

    @property
    def cause(self) -> FailsafeCause:
        return self.command.cause

    @property
    def failsafe(self) -> Failsafe:
        return self.command.state(self.execution.stopped)
