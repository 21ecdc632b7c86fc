"""The collision monitor: the chair's footprint swept along the command it is about to get.

After Nav2's collision monitor (``nav2_collision_monitor``, its *approach* model): whatever the
layers above planned, every execution step the command ``(v, ω)`` that is about to go to the
wheels is projected forward (the chair carries it out for ``reaction_time``, then brakes to
rest within the drive profile) and the footprint rectangle swept along that motion is checked
against the grid's obstacles. A command whose sweep keeps ``stop_margin`` passes, scaled down
to ``slowdown_ratio`` where the sweep comes within ``slowdown_margin``. One that does not is
slowed with its turn kept (a chair that faces a wall may turn away at once), then scaled down
in both channels alike (its curvature kept), then brought to rest within the profile, until
its sweep keeps the margin; where even that stop does not, the chair brakes at once (the
profile's deceleration, no jerk limit). A command whose sweep gets no closer to anything than
the chair is now always passes, so a chair that stands too close can always back or turn away
(liveness). A pose or command that is not finite stops the chair. Derivation and figures:
``docs/collision_monitor.md``.

Pure: no bus, no physics engine; the navigation node calls :meth:`CollisionMonitor.check`.
"""
from __future__ import annotations

import enum
import math
from dataclasses import dataclass

import numpy as np
import pydantic

from ..config import StrictConfig
from ..drive.profile import DriveProfile
from ..plant.chair import DriveGeometry
from .occupancy import OccupancyGrid
from .planner import footprint_outline

_SCALES = (0.7, 0.5, 0.35, 0.2, 0.1)  # the shares of a failing command tried, in turn
_STEP = 0.04  # m of arc (and its equal in rad at the footprint's reach) between swept poses
_SAME = 1e-6  # m: a sweep whose least gap is the present one to this gets no closer (a creep does)


class MonitorConfig(StrictConfig):
    """The collision monitor's settings (lengths in m, times in s)."""

    enabled: bool = pydantic.Field(True, description="in every mode but manual")
    stop_margin: pydantic.confloat(ge=0.0, le=0.5) = pydantic.Field(
        0.02, description="m the swept footprint keeps from every obstacle (below the planner's 0.03 m)")
    slowdown_margin: pydantic.confloat(ge=0.0, le=1.0) = pydantic.Field(
        0.06, description="m within which the command is scaled by slowdown_ratio (a 0.9 m door reads 0.07 m and more)")
    slowdown_ratio: pydantic.confloat(gt=0.0, le=1.0) = pydantic.Field(
        0.6, description="share of the command kept in the slow-down zone")
    reaction_time: pydantic.confloat(ge=0.0, le=1.0) = pydantic.Field(
        0.1, description="s the command is carried out before the brake is assumed to bite")
    outline_spacing: pydantic.confloat(gt=0.0, le=0.2) = pydantic.Field(
        0.05, description="m between the footprint outline's checked points")

    @pydantic.model_validator(mode="after")
    def _zones(self) -> "MonitorConfig":
        if self.slowdown_margin < self.stop_margin:
            raise ValueError(f"slowdown_margin ({self.slowdown_margin:g} m) must not be less than "
                             f"stop_margin ({self.stop_margin:g} m)")
        return self


class Action(enum.Enum):
    """What the monitor did to a command."""

    PASS = "pass"  # its sweep keeps the slow-down margin (or gets no closer to anything)
    SLOW = "slow"  # scaled by the slow-down ratio
    LIMIT = "limit"  # scaled down further so that its sweep keeps the stop margin
    STOP = "stop"  # no share of it keeps the margin: brake now


@dataclass(frozen=True)
class Verdict:
    """The command as the monitor lets it go: ``v`` (m/s), ``omega`` (rad/s), the ``action``,
    and the least gap (m) of the swept footprint to the obstacles for the command asked."""

    v: float
    omega: float
    action: Action
    clearance: float


def stopping_distance(v: float, deceleration: float, jerk: float) -> float:
    """m a channel at ``v`` (>= 0) covers braking to rest: the deceleration ramps up at
    ``jerk`` to ``deceleration`` (the drive profile's S-curve), ``v²/2a + v·a/2J``."""
    return v * v / (2 * deceleration) + v * deceleration / (2 * jerk)


class CollisionMonitor:
    """Vets commands for ``chair`` on ``grid`` within ``profile`` (see the module)."""

    def __init__(self, grid: OccupancyGrid, chair: DriveGeometry, profile: DriveProfile,
                 config: MonitorConfig | None = None) -> None:
        self.grid, self.chair, self.profile = grid, chair, profile
        self.config = c = config or MonitorConfig()
        self._outline = footprint_outline(chair, c.outline_spacing)
        self._reach = chair.circumscribed_radius
        self.counts = {action: 0 for action in Action}  # commands by what was done to them

    def sweep(self, pose, v: float, omega: float, current: tuple[float, float] = (0.0, 0.0)) -> np.ndarray:
        """The poses ``[x, y, θ]`` (m, rad; world frame) the chair at ``pose`` passes through if
        it carries out ``(v, ω)`` for ``reaction_time`` and then brakes to rest, starting from
        the ``current`` velocity (m/s, rad/s): it cannot stop in less than its present speed
        allows. An arc of the command's curvature, long enough for both channels."""
        p, c = self.profile, self.config
        v0, omega0 = current
        # the channel's speed while it brakes: no less than what it has now, in the command's sense
        brake_v = max(abs(v), abs(v0) if v0 * v >= 0.0 else 0.0)
        brake_omega = max(abs(omega), abs(omega0) if omega0 * omega >= 0.0 else 0.0)
        length = abs(v) * c.reaction_time + stopping_distance(brake_v, p.deceleration, p.jerk)
        turn = abs(omega) * c.reaction_time + stopping_distance(brake_omega, p.turn_acceleration, p.turn_jerk)
        if v == 0.0 and v0 != 0.0:  # a stop asked: the chair still rolls on in its own sense
            length = stopping_distance(abs(v0), p.deceleration, p.jerk)
        if omega == 0.0 and omega0 != 0.0:
            turn = stopping_distance(abs(omega0), p.turn_acceleration, p.turn_jerk)
        sense_v = math.copysign(1.0, v if v != 0.0 else v0)
        sense_omega = math.copysign(1.0, omega if omega != 0.0 else omega0)
        count = max(2, int(math.ceil(max(length, turn * self._reach) / _STEP)) + 1)
        u = np.linspace(0.0, 1.0, count)
        x0, y0, theta0 = (float(value) for value in pose)
        s = u * length * sense_v  # m along the arc (negative: reversing)
        dtheta = u * turn * sense_omega
        # the arc of curvature κ = Δθ/L: x = sin(κs)/κ, y = (1 − cos(κs))/κ in the start's frame
        kappa_s = dtheta
        with np.errstate(invalid="ignore", divide="ignore"):
            straight = np.abs(kappa_s) < 1e-9
            ratio = np.where(straight, 1.0, np.sin(kappa_s) / np.where(straight, 1.0, kappa_s))
            bend = np.where(straight, 0.0, (1.0 - np.cos(kappa_s)) / np.where(straight, 1.0, kappa_s))
        ahead, aside = s * ratio, s * bend
        c0, s0 = math.cos(theta0), math.sin(theta0)
        return np.column_stack([x0 + c0 * ahead - s0 * aside, y0 + s0 * ahead + c0 * aside, theta0 + dtheta])

    def clearance(self, poses) -> np.ndarray:
        """The footprint outline's least gap (m) to the grid's obstacles at each pose, below 0
        as deep as it is in one (the grid's signed clearance; off the map: nothing known, so
        nothing in the way)."""
        poses = np.atleast_2d(np.asarray(poses, dtype=float))
        outline = self._outline
        c, s = np.cos(poses[:, 2])[:, None], np.sin(poses[:, 2])[:, None]
        x = poses[:, 0:1] + c * outline[None, :, 0] - s * outline[None, :, 1]
        y = poses[:, 1:2] + s * outline[None, :, 0] + c * outline[None, :, 1]
        return np.min(self.grid.signed_clearance(x, y, math.inf), axis=1)

    def check(self, pose, v: float, omega: float, current: tuple[float, float] = (0.0, 0.0)) -> Verdict:
        """The command ``(v, ω)`` (m/s, rad/s) for the chair at ``pose`` ``[x, y, θ]`` moving
        at ``current``, as it may go to the wheels (see the module)."""
        c = self.config
        if not all(math.isfinite(float(value)) for value in (*pose[:3], v, omega, *current)):
            return self._count(Verdict(0.0, 0.0, Action.STOP, math.nan))  # never moves on a NaN
        if v == 0.0 and omega == 0.0 and current == (0.0, 0.0):
            return self._count(Verdict(0.0, 0.0, Action.PASS, math.inf))
        x, y = float(pose[0]), float(pose[1])
        p = self.profile
        reach = (max(abs(v), abs(current[0])) * c.reaction_time
                 + stopping_distance(max(abs(v), abs(current[0])), p.deceleration, p.jerk))
        room = float(self.grid.clearance(x, y, math.inf))
        if room >= reach + self._reach + c.slowdown_margin:
            return self._count(Verdict(v, omega, Action.PASS, room - self._reach))  # nothing near
        now = float(self.clearance(np.asarray(pose, dtype=float)[None, :3])[0])
        asked = self._gap(pose, v, omega, current)
        if asked >= c.slowdown_margin or asked >= now - _SAME:
            return self._count(Verdict(v, omega, Action.PASS, asked))
        if asked >= c.stop_margin:
            slow = self._gap(pose, v * c.slowdown_ratio, omega * c.slowdown_ratio, current)
            if slow >= c.stop_margin or slow >= now - _SAME:
                return self._count(Verdict(v * c.slowdown_ratio, omega * c.slowdown_ratio, Action.SLOW, asked))
        # slower, still turning as asked (a chair that faces a wall turns away from it at
        # once), then slower in both channels alike (the same curvature)
        # and last a stop within the profile (jerk-limited): braking hard is for when that fails
        for share_v, share_omega in ([(share, 1.0) for share in _SCALES] + [(share, share) for share in _SCALES]
                                     + [(0.0, 0.0)]):
            gap = self._gap(pose, v * share_v, omega * share_omega, current)
            if gap >= c.stop_margin or gap >= now - _SAME:
                return self._count(Verdict(v * share_v, omega * share_omega, Action.LIMIT, asked))
        return self._count(Verdict(0.0, 0.0, Action.STOP, asked))

    def _gap(self, pose, v: float, omega: float, current: tuple[float, float]) -> float:
        gap = float(np.min(self.clearance(self.sweep(pose, v, omega, current))))
        if v * current[0] < 0.0 or omega * current[1] < 0.0:
            # a reversal: the chair rolls on the way it goes before it turns back
            gap = min(gap, float(np.min(self.clearance(self.sweep(pose, 0.0, 0.0, current)))))
        return gap

    def _count(self, verdict: Verdict) -> Verdict:
        self.counts[verdict.action] += 1
        return verdict
