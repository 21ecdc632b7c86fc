"""The collision monitor: the chair's footprint swept along the command it is about to get.

After Nav2's collision monitor (``nav2_collision_monitor``, its *approach* model): whatever the
layers above planned, every execution step the command ``(v, ω)`` that is about to go to the
wheels is projected forward (the drive profile's limiter, stepped ahead from its state,
carries it out for ``reaction_time``, then brings it to rest) and the footprint rectangle
swept along that motion is checked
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
from ..drive.profile import DriveProfile, MotionLimiter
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
                 config: MonitorConfig | None = None, period: float = 0.01) -> None:
        self.grid, self.chair, self.profile = grid, chair, profile
        self.config = c = config or MonitorConfig()
        self.period = period  # s between the execution layer's commands (the limiter's step)
        self._hold = max(1, int(round(c.reaction_time / period)))
        # the most steps any stop within the profile takes, from top speed and turn rate
        rest = max(profile.max_forward_speed / profile.deceleration + profile.deceleration / profile.jerk,
                   profile.max_turn_rate / profile.turn_acceleration
                   + profile.turn_acceleration / profile.turn_jerk)
        self._brake_steps = int(math.ceil(2.0 * rest / period)) + 10
        self._outline = footprint_outline(chair, c.outline_spacing)
        self._reach = chair.circumscribed_radius
        self.counts = {action: 0 for action in Action}  # commands by what was done to them

    def sweep(self, pose, v: float, omega: float,
              current: "MotionLimiter | tuple[float, float]" = (0.0, 0.0)) -> np.ndarray:
        """The poses ``[x, y, θ]`` (m, rad; world frame) the chair at ``pose`` passes through if
        the drive profile's limiter, from ``current``, follows ``(v, ω)`` for ``reaction_time``
        and then brings it to rest (jerk-limited, as a stop asked of it does): the limiter's
        own steps, every ``period``, so the chair's speed and turn rate change only as fast as
        they can. ``current``: the execution layer's limiter (its state untouched), or
        velocities ``(v, ω)`` (m/s, rad/s) that are not changing. Poses ``_STEP``
        apart (arc, and turn at the footprint's reach), the first and last kept."""
        limiter = (current if isinstance(current, MotionLimiter)
                   else MotionLimiter.moving(self.profile, *current))
        velocities = limiter.course(v, omega, self.period, self._hold, self._brake_steps)
        dt = self.period
        rates = np.asarray(velocities, dtype=float).reshape(-1, 2) * dt  # m, rad per step
        x0, y0, theta0 = (float(value) for value in pose)
        theta = theta0 + np.concatenate(([0.0], np.cumsum(rates[:, 1])))
        middle = 0.5 * (theta[1:] + theta[:-1])  # each step an arc: its chord at the mean heading
        x = x0 + np.concatenate(([0.0], np.cumsum(rates[:, 0] * np.cos(middle))))
        y = y0 + np.concatenate(([0.0], np.cumsum(rates[:, 0] * np.sin(middle))))
        travel = np.concatenate(([0.0], np.cumsum(np.abs(rates[:, 0]) + self._reach * np.abs(rates[:, 1]))))
        keep = np.flatnonzero(np.diff(np.floor(travel / _STEP), prepend=-1.0) > 0)
        if keep[-1] != len(travel) - 1:
            keep = np.append(keep, len(travel) - 1)
        return np.column_stack([x[keep], y[keep], theta[keep]])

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

    def check(self, pose, v: float, omega: float,
              current: "MotionLimiter | tuple[float, float]" = (0.0, 0.0)) -> Verdict:
        """The command ``(v, ω)`` (m/s, rad/s) for the chair at ``pose`` ``[x, y, θ]`` whose
        limiter is ``current`` (or which moves at ``current`` velocities, see :meth:`sweep`),
        as it may go to the wheels (see the module)."""
        c = self.config
        v0, omega0 = current.velocity if isinstance(current, MotionLimiter) else current
        if not all(math.isfinite(float(value)) for value in (*pose[:3], v, omega, v0, omega0)):
            return self._count(Verdict(0.0, 0.0, Action.STOP, math.nan))  # never moves on a NaN
        if v == 0.0 and omega == 0.0 and v0 == 0.0 and omega0 == 0.0:
            return self._count(Verdict(0.0, 0.0, Action.PASS, math.inf))
        x, y = float(pose[0]), float(pose[1])
        p = self.profile
        # no faster than the command or the speed now, and what a rising speed overshoots
        # while its acceleration is brought to zero within the jerk limit
        fastest = max(abs(v), abs(v0) + p.acceleration ** 2 / (2 * p.jerk))
        reach = fastest * c.reaction_time + stopping_distance(fastest, p.deceleration, p.jerk)
        room = self.grid.clearance_at_least(x, y, math.inf)
        if room >= reach + self._reach + c.slowdown_margin:
            return self._count(Verdict(v, omega, Action.PASS, room - self._reach))  # nothing near
        asked = self._gap(pose, v, omega, current)
        if asked >= c.slowdown_margin:
            return self._count(Verdict(v, omega, Action.PASS, asked))
        now = float(self.clearance(np.asarray(pose, dtype=float)[None, :3])[0])
        if asked >= now - _SAME:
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

    def _gap(self, pose, v: float, omega: float, current) -> float:
        return float(np.min(self.clearance(self.sweep(pose, v, omega, current))))

    def _count(self, verdict: Verdict) -> Verdict:
        self.counts[verdict.action] += 1
        return verdict
