"""A footprint-aware planner in SE(2): Hybrid A*.

Hybrid A* (Dolgov, Thrun, Montemerlo and Diebel 2008, "Practical search techniques in path
planning for autonomous driving") in the manner of Nav2's Smac Hybrid-A* planner (Macenski,
Booker and Wallace 2024, "Open-source, cost-aware kinematically feasible planning for mobile and
surface robotics"): an A* search over cells of ``(x, y, heading bin)`` whose nodes hold
continuous poses, grown by short arcs forward and backward and by turns on the spot; each arc
is checked with the chair's footprint rectangle at its heading
(:mod:`~wheelchair_sim.navigation.footprint`), and costs its length, more reversing, more for a
change of direction, and more near obstacles (a soft clearance cost that keeps the plan to the
middle of a passage). The heuristic is the larger of the Reeds-Shepp distance without obstacles
(OMPL's ``ReedsSheppStateSpace``) and a 2D Dijkstra distance with them; every few expansions a
Reeds-Shepp shot to the goal is tried (the analytic expansion). ``docs/planner.md`` has the
derivations, the defaults' reasons and the measured figures.

*Why written here*: no well-kept Python Hybrid A* checks a footprint; OMPL's planners are
sampling-based (their answers depend on time limits and random seeds) and its Python validity
callbacks are slow. This one is deterministic: the search stops on an expansion count, never on
the clock; one input gives one output.

Frames: the world frame of the :class:`~wheelchair_sim.navigation.occupancy.OccupancyGrid`
(x, y in m, REP 103); poses ``[x, y, θ]`` of ``base_link``, θ in rad wrapped to (−π, π].
"""
from __future__ import annotations

import enum
import heapq
import math
from dataclasses import dataclass, field
from typing import Optional

import numpy as np
import pydantic
from scipy import ndimage

from ..config import ConfigError, StrictConfig
from ..drive.profile import DriveProfile
from ..plant.chair import DriveGeometry
from . import footprint as fp
from .cost_to_go import FreeSpace
from .footprint import Footprint
from .occupancy import OccupancyGrid
from .waypoints import WaypointPath

TWO_PI = 2.0 * math.pi
_NEAR_GOAL = 2.0  # m within which a Reeds-Shepp shot is tried at every expansion
_NARROW_FACTOR = 10.0  # the heuristic's cost factor through passages most likely too narrow
_TURN_SHOT = math.pi / 4  # rad: the least turn a turn-on-the-spot shot starts with
_TURN_SHOT_REACH = 2.0  # m a turn-on-the-spot shot may drive straight on before it turns
_TURN_SHOT_NEAR = 0.1  # m either side of abreast of the goal it also tries turning at
_SHOT_DETOUR = 1.1  # far shots only where the Dijkstra cost is within this of a straight one
_SMOOTH_SPACING = 0.2  # m between the smoother's control points
_SMOOTH_BEND = 0.25  # the smoother's step on its smoothness term (of the discrete Laplacian)
_SMOOTH_RAMP = 4  # control points over which the smoother's displacement fades in and out
_START_FLOOR = 0.004  # m: a start's footprint nearer an obstacle than this is not planned from
_FLOOR_GIVE = 0.002  # m a way out of a tight start may come closer than the start (the sweep's step)
_SMOOTH_PUSH = 0.3  # the smoother's first step on its clearance term (m per m of deficit)


def wrap(theta):
    """Angles wrapped to (−π, π], rad."""
    wrapped = np.pi - np.mod(np.pi - np.asarray(theta, dtype=float), TWO_PI)
    return float(wrapped) if np.ndim(wrapped) == 0 else wrapped


class HybridAStarConfig(StrictConfig):
    """The SE(2) planner's settings (lengths in m, angles in rad, costs in m of driving)."""

    heading_bins: pydantic.conint(ge=8, le=720) = pydantic.Field(
        72, description="heading bins of the search's cells (72: 5° each)")
    search_cell: pydantic.PositiveFloat = pydantic.Field(
        0.1, description="m, the side of the search's (x, y) cells (a node per cell and heading bin)")
    primitive_length: pydantic.PositiveFloat = pydantic.Field(
        0.25, description="m of arc driven by one motion primitive (forward or reverse)")
    nominal_pace: pydantic.PositiveFloat = pydantic.Field(
        0.8, description="m/s at which the profile's turn-rate limit sets the least turn radius")
    min_turning_radius: Optional[pydantic.PositiveFloat] = pydantic.Field(
        None, description="m, the tightest arc (None: nominal_pace / the profile's max_turn_rate)")
    arcs_per_side: pydantic.conint(ge=1, le=4) = pydantic.Field(
        4, description="curvatures each way: k/arcs_per_side of the largest, k = 1..arcs_per_side "
                       "(the gentlest, 1.6 m, shifts the chair a few centimetres across a "
                       "corridor: what lines it up with a gap beside a crate without backing)")
    allow_reverse: bool = pydantic.Field(True, description="whether the plan may drive backwards")
    reverse_penalty: pydantic.confloat(ge=1.0) = pydantic.Field(
        3.0, description="cost factor on the length driven backwards (≥ 1)")
    turn_in_place: bool = pydantic.Field(True, description="whether the plan may turn on the spot")
    turn_in_place_step: pydantic.confloat(gt=0.0, le=math.pi / 2) = pydantic.Field(
        math.pi / 8, description="rad turned by one turn-on-the-spot primitive")
    turn_in_place_cost: pydantic.confloat(ge=0.0) = pydantic.Field(
        0.5, description="m of cost per rad turned on the spot")
    direction_change_penalty: pydantic.confloat(ge=0.0) = pydantic.Field(
        1.0, description="m of cost for each change between forward and reverse")
    curvature_penalty: pydantic.confloat(ge=0.0) = pydantic.Field(
        0.05, description="cost factor added on the length of a curved primitive (straight preferred)")
    margin: pydantic.confloat(ge=0.0) = pydantic.Field(
        0.03, description="m, the least gap the footprint keeps from any obstacle (hard)")
    preferred_clearance: pydantic.PositiveFloat = pydantic.Field(
        0.4, description="m of gap beyond which the soft clearance cost is nil")
    clearance_weight: pydantic.confloat(ge=0.0) = pydantic.Field(
        1.0, description="cost factor on the length driven with the gap at the margin (falls "
                         "quadratically to 0 at the preferred clearance)")
    sweep_step: pydantic.PositiveFloat = pydantic.Field(
        0.05, description="m the footprint's farthest corner moves between checked poses")
    goal_tolerance: pydantic.PositiveFloat = pydantic.Field(
        0.1, description="m from the goal at which a node counts as arrived")
    goal_heading_tolerance: pydantic.PositiveFloat = pydantic.Field(
        math.radians(5.0), description="rad from the goal heading at which a node counts as arrived")
    max_expansions: pydantic.conint(ge=1) = pydantic.Field(
        20000, description="nodes expanded before the search gives up (deterministic, no clock)")
    analytic_interval: pydantic.conint(ge=1) = pydantic.Field(
        4, description="expansions between Reeds-Shepp shots to the goal (every one within 2 m)")
    analytic_max_penalty: pydantic.confloat(ge=0.0, le=1.0) = pydantic.Field(
        0.5, description="the largest mean clearance penalty (0 … 1) of a shot accepted farther "
                          "than 2 m from the goal (a shot is not steered off the middle of a passage)")
    smooth: bool = pydantic.Field(True, description="relax the path toward the middle of passages "
                                                    "(each pose then re-checked; a run that fails stays)")
    smooth_iterations: pydantic.conint(ge=0, le=500) = pydantic.Field(
        30, description="gradient steps of the smoother")
    heuristic_cell: pydantic.PositiveFloat = pydantic.Field(
        0.1, description="m, the cell of the 2D Dijkstra heuristic (a multiple of the grid's)")
    heuristic_weight: pydantic.confloat(ge=1.0, le=5.0) = pydantic.Field(
        1.5, description="factor on the heuristic (> 1: fewer expansions, longer paths)")

    @pydantic.model_validator(mode="after")
    def _consistent(self):
        if self.preferred_clearance <= self.margin:
            raise ValueError(f"preferred_clearance ({self.preferred_clearance} m) must exceed the "
                             f"margin ({self.margin} m)")
        return self


class Outcome(enum.Enum):
    """How a request for an SE(2) plan ended."""

    FOUND = "found"
    START_BLOCKED = "start blocked"  # off the map, or the footprint within the margin of an obstacle
    GOAL_BLOCKED = "goal blocked"  # off the map, inside an obstacle, or no heading fits
    UNREACHABLE = "unreachable"  # no kinematically feasible path (the search ran out of nodes)
    EXPANSION_LIMIT = "expansion limit"  # max_expansions reached first
    INVALID_INPUT = "invalid input"  # NaN, infinity or a wrong shape


@dataclass(frozen=True)
class SE2Plan:
    """The planner's answer.

    ``poses`` (K, 3) ``[x, y, θ]`` of ``base_link`` (m, m, rad, world frame) from the start to
    the goal, no more than ``sweep_step`` of corner travel apart; ``directions`` (K−1,) the motion
    from each pose to the next: +1 forward, −1 reverse, 0 turning on the spot; ``clearance`` (m)
    the least footprint gap over the poses; ``expansions`` the nodes expanded; ``cost`` (m) the
    search's cost of the path. Empty arrays and nan unless FOUND."""

    outcome: Outcome
    message: str
    poses: np.ndarray = field(default_factory=lambda: np.empty((0, 3)))
    directions: np.ndarray = field(default_factory=lambda: np.empty(0, dtype=np.int8))
    clearance: float = math.nan
    expansions: int = 0
    cost: float = math.nan

    @property
    def found(self) -> bool:
        return self.outcome is Outcome.FOUND

    def stretches(self) -> list[tuple[int, np.ndarray]]:
        """The path cut where its motion changes: ``(direction, poses)`` runs, each run's poses
        (n, 3) from the pose it starts at to the one it ends at (shared with the next run)."""
        runs, start = [], 0
        for k in range(1, len(self.directions) + 1):
            if k == len(self.directions) or self.directions[k] != self.directions[start]:
                runs.append((int(self.directions[start]), self.poses[start:k + 1]))
                start = k
        return runs


@dataclass(frozen=True)
class _Primitive:
    samples: np.ndarray  # (n, 3) body-frame poses after the start, the last the end
    direction: int  # +1, -1, 0 (turn on the spot)
    cost: float  # m, before the clearance cost and the change of direction


class HybridAStarPlanner:
    """Hybrid A* on ``grid`` for the chair ``chair`` (a :class:`DriveGeometry` or a
    :class:`~wheelchair_sim.navigation.footprint.Footprint`) under the drive ``profile``.

    ``config``: a :class:`HybridAStarConfig`, a mapping of its fields, or None (defaults);
    bad values are a :class:`~wheelchair_sim.config.ConfigError`. The grid may change between
    plans (its ``version`` renews the heuristic)."""

    def __init__(self, grid: OccupancyGrid, chair: DriveGeometry | Footprint | None = None,
                 config: HybridAStarConfig | dict | None = None, profile: DriveProfile | None = None):
        if config is None:
            config = HybridAStarConfig()
        elif not isinstance(config, HybridAStarConfig):
            try:
                config = HybridAStarConfig.model_validate(config)
            except pydantic.ValidationError as error:
                raise ConfigError(f"hybrid A* config: {error}") from None
        profile = profile or DriveProfile()
        if chair is None:
            chair = fp._default_chair()
        self.footprint = chair if isinstance(chair, Footprint) else Footprint.of(chair)
        self.grid, self.config = grid, config
        #: m, the tightest arc of the primitives and of the Reeds-Shepp heuristic.
        self.turning_radius = float(config.min_turning_radius or config.nominal_pace / profile.max_turn_rate)
        self._primitives = self._make_primitives()
        from ompl import base as ob  # OMPL loads with the first planner, not with the package
        self._rs = ob.ReedsSheppStateSpace(self.turning_radius)
        self._rs_a, self._rs_b, self._rs_out = (self._rs.allocState() for _ in range(3))
        self._heuristic_key = None
        self._heuristic: np.ndarray | None = None
        self._labels: np.ndarray | None = None

    # --- the motion primitives ------------------------------------------------------------

    def _make_primitives(self) -> list[_Primitive]:
        cfg, reach = self.config, self.footprint.circumscribed_radius
        length, kappa_max = cfg.primitive_length, 1.0 / self.turning_radius
        primitives = []
        for direction in (1, -1) if cfg.allow_reverse else (1,):
            for k in range(-cfg.arcs_per_side, cfg.arcs_per_side + 1):
                kappa = kappa_max * k / cfg.arcs_per_side
                # The farthest corner moves at most (1 + reach·|κ|) times the arc length.
                count = max(1, int(math.ceil(length * (1 + reach * abs(kappa)) / cfg.sweep_step)))
                t = length * np.arange(1, count + 1) / count
                if k == 0:
                    samples = np.column_stack([direction * t, np.zeros(count), np.zeros(count)])
                else:
                    samples = np.column_stack([np.sin(direction * kappa * t) / kappa,
                                               (1 - np.cos(kappa * t)) / kappa, direction * kappa * t])
                cost = length * (cfg.reverse_penalty if direction < 0 else 1.0) * (
                    1.0 + (cfg.curvature_penalty if k else 0.0))
                primitives.append(_Primitive(samples, direction, cost))
        if cfg.turn_in_place:
            step = cfg.turn_in_place_step
            count = max(1, int(math.ceil(reach * step / cfg.sweep_step)))
            for sign in (1, -1):
                theta = sign * step * np.arange(1, count + 1) / count
                primitives.append(_Primitive(np.column_stack([np.zeros(count), np.zeros(count), theta]),
                                             0, cfg.turn_in_place_cost * step))
        return primitives

    # --- checks -----------------------------------------------------------------------------

    def gaps(self, poses, needed: float = math.inf, floor: float = -math.inf) -> np.ndarray:
        """The footprint's gap (m) at poses (N, 3) on the planner's grid (see
        :func:`~wheelchair_sim.navigation.footprint.clearance`)."""
        return fp.clearance(self.grid, poses, 0.0, self.footprint, needed=needed, floor=floor)

    def _soft(self, gaps: np.ndarray) -> float:
        """The mean clearance penalty (0 … 1) over the gaps."""
        cfg = self.config
        p = np.clip((cfg.preferred_clearance - gaps) / (cfg.preferred_clearance - cfg.margin), 0.0, 1.0)
        return float(np.mean(p * p))

    # --- the heuristics ---------------------------------------------------------------------

    def _obstacle_heuristic(self, goal: np.ndarray) -> None:
        """The 2D Dijkstra distance (m) to the goal over the cells where the footprint's
        inscribed disc may be centred, on a grid of ``heuristic_cell``; seeded with the free
        cells round the goal that the disc's centre can take at some heading."""
        grid, cfg, foot = self.grid, self.config, self.footprint
        key = (float(goal[0]), float(goal[1]), grid.version, id(grid))
        if key == self._heuristic_key:
            return
        h = grid.resolution * math.sqrt(2) / 2
        span = cfg.preferred_clearance - cfg.margin

        def factor(pooled: np.ndarray) -> np.ndarray:
            # Cost-aware (as Smac's): a step costs its length times the clearance cost the
            # footprint would pay there, its side gap read as the disc's clearance less half_width.
            gap = pooled - foot.half_width
            cost = 1.0 + cfg.clearance_weight * np.clip((cfg.preferred_clearance - gap) / span, 0.0, 1.0) ** 2
            # Where the disc fits only if the grid reads low by more than its typical error (2h),
            # the passage is most likely too narrow: dear, not shut (the search decides).
            return np.where(pooled >= foot.half_width + cfg.margin - 2 * h, cost, _NARROW_FACTOR * cost)

        # A pose the footprint clears by the margin has its disc centre at least half_width +
        # margin from every obstacle; the grid may read that up to 4h low.
        space = FreeSpace(grid, foot.half_width + cfg.margin - 4 * h, cfg.heuristic_cell, factor)
        k, free = space.k, space.free
        near = np.hypot(space.xs[:, None] - goal[0], space.ys[None, :] - goal[1]) <= foot.centre_offset + space.cell
        distance = space.distances(space.ids[near & free])
        self._heuristic, self._heuristic_k, self._heuristic_free = distance, k, free
        self._heuristic_key = key

    def _h_obstacle(self, x, y, theta):
        """The Dijkstra distance (m) at the disc centres of poses (arrays)."""
        grid, k = self.grid, self._heuristic_k
        off = self.footprint.centre_offset
        cell = grid.resolution * k
        i = np.floor((x + off * np.cos(theta) - grid.origin[0]) / cell).astype(np.intp)
        j = np.floor((y + off * np.sin(theta) - grid.origin[1]) / cell).astype(np.intp)
        cx, cy = self._heuristic.shape
        on = (i >= 0) & (i < cx) & (j >= 0) & (j < cy)
        return np.where(on, self._heuristic[np.clip(i, 0, cx - 1), np.clip(j, 0, cy - 1)], np.inf)

    def _rs_distance(self, x: float, y: float, theta: float, goal: np.ndarray) -> float:
        a, b = self._rs_a, self._rs_b
        a.setX(x); a.setY(y); a.setYaw(theta)  # noqa: E702
        b.setX(goal[0]); b.setY(goal[1]); b.setYaw(goal[2])  # noqa: E702
        return self._rs.distance(a, b)

    # --- the analytic expansion -------------------------------------------------------------

    def _shot(self, pose: np.ndarray, goal: np.ndarray):
        """The Reeds-Shepp path from ``pose`` to ``goal`` ([x, y, θ]) as (poses (n, 3) after
        ``pose``, directions (n,), gaps (n,)) when the footprint keeps the margin along it, else None."""
        cfg = self.config
        a, b = self._rs_a, self._rs_b
        a.setX(pose[0]); a.setY(pose[1]); a.setYaw(pose[2])  # noqa: E702
        b.setX(goal[0]); b.setY(goal[1]); b.setYaw(goal[2])  # noqa: E702
        length = self._rs.distance(a, b)
        if length < 1e-9:
            return None
        reach = self.footprint.circumscribed_radius
        count = max(2, int(math.ceil(length / cfg.sweep_step)))
        t = np.arange(1, count + 1) / count
        # Every 4th sample first (most shots that fail are rejected by it), then the rest.
        first = np.zeros(count, dtype=bool)
        first[3::4] = first[-1] = True
        samples, gaps = [], []
        for part in (t[first], t[~first]):
            if part.size:
                samples.append(self._rs_at(a, b, part))
                gaps.append(self.gaps(samples[-1], cfg.preferred_clearance, cfg.margin))
                if np.min(gaps[-1]) < cfg.margin:
                    return None
        t = np.concatenate([t[first], t[~first]])
        poses, gaps = np.vstack(samples), np.concatenate(gaps)
        # Then more samples where the curves turn the corners by more than the sweep step.
        for _ in range(4):
            order = np.argsort(t)
            t, poses, gaps = t[order], poses[order], gaps[order]
            previous = np.vstack([pose[None, :], poses[:-1]])
            travel = np.hypot(*(poses[:, :2] - previous[:, :2]).T) + reach * np.abs(wrap(poses[:, 2] - previous[:, 2]))
            pieces = np.ceil(travel / cfg.sweep_step - 1e-9).astype(int)
            if np.all(pieces <= 1):
                break
            t0 = np.concatenate([[0.0], t[:-1]])
            extra = np.concatenate([t0[n] + (t[n] - t0[n]) * np.arange(1, pieces[n]) / pieces[n]
                                    for n in np.flatnonzero(pieces > 1)])
            more = self._rs_at(a, b, extra)
            more_gaps = self.gaps(more, cfg.preferred_clearance, cfg.margin)
            if np.min(more_gaps) < cfg.margin:
                return None
            t, poses, gaps = np.concatenate([t, extra]), np.vstack([poses, more]), np.concatenate([gaps, more_gaps])
        count = len(poses)
        previous = np.vstack([pose[None, :], poses[:-1]])
        step = poses[:, :2] - previous[:, :2]
        along = np.cos(previous[:, 2]) * step[:, 0] + np.sin(previous[:, 2]) * step[:, 1]
        directions = np.where(along > 1e-9, 1, np.where(along < -1e-9, -1, 0)).astype(np.int8)
        # A sample at a cusp has no motion: it takes the next one's direction.
        for n in range(count - 2, -1, -1):
            if directions[n] == 0:
                directions[n] = directions[n + 1]
        return poses, directions, gaps

    def _rs_at(self, a, b, fractions: np.ndarray) -> np.ndarray:
        """Poses (n, 3) at ``fractions`` (0 … 1) of the Reeds-Shepp path from state a to b."""
        out, interpolate = self._rs_out, self._rs.interpolate
        poses = np.empty((len(fractions), 3))
        for n, fraction in enumerate(fractions.tolist()):
            interpolate(a, b, fraction, out)
            poses[n] = out.getX(), out.getY(), out.getYaw()
        return poses

    def _shot_cost(self, pose, shot, last_direction: int) -> float:
        cfg = self.config
        poses, directions, gaps = shot
        previous = np.vstack([pose[None, :], poses[:-1]])
        lengths = np.hypot(*(poses[:, :2] - previous[:, :2]).T)
        base = float(np.sum(lengths * np.where(directions < 0, cfg.reverse_penalty, 1.0)))
        changes = int(np.count_nonzero(np.diff(directions[directions != 0]))) + int(
            last_direction != 0 and directions[0] != 0 and directions[0] != last_direction)
        return base * (1 + cfg.clearance_weight * self._soft(gaps)) + changes * cfg.direction_change_penalty

    # --- the plan ---------------------------------------------------------------------------

    def plan(self, start, goal, goal_heading: float | None = None) -> SE2Plan:
        """A path from ``start`` ``[x, y, θ]`` to ``goal`` ``[x, y]`` (m, m, rad, world frame),
        arriving at ``goal_heading`` (rad) or, when None, at any heading within
        ``goal_tolerance`` m of the goal. Never raises on bad input: see :class:`Outcome`."""
        try:
            start = np.asarray(start, dtype=float).reshape(3)
            goal = np.asarray(goal, dtype=float).reshape(2)
            heading = None if goal_heading is None else float(goal_heading)
        except (TypeError, ValueError):
            return SE2Plan(Outcome.INVALID_INPUT, f"start must be [x, y, θ] and goal [x, y], got "
                                                  f"{start!r} and {goal!r}")
        if not (np.all(np.isfinite(start)) and np.all(np.isfinite(goal))
                and (heading is None or math.isfinite(heading))):
            return SE2Plan(Outcome.INVALID_INPUT, "start, goal and goal heading must be finite numbers "
                                                  f"(start {start.tolist()}, goal {goal.tolist()}, "
                                                  f"heading {heading})")
        start[2] = wrap(start[2])
        heading = None if heading is None else wrap(heading)
        problem = self._check_ends(start, goal, heading)
        if problem is not None:
            return problem
        # a start nearer than the margin (the chair pushed or rolled close) is planned out: the
        # way may keep less than the margin where it starts, never less than the start does
        floor = min(self.config.margin, float(self.gaps(start[None, :])[0]) - _FLOOR_GIVE)
        return self._search(start, goal, heading, floor)

    def _check_ends(self, start: np.ndarray, goal: np.ndarray, heading: float | None) -> SE2Plan | None:
        grid, cfg = self.grid, self.config
        where = f"({start[0]:.2f}, {start[1]:.2f})"
        if not grid.contains(start[0], start[1]):
            return SE2Plan(Outcome.START_BLOCKED, f"start {where} is off the map")
        gap = float(self.gaps(start[None, :])[0])
        if gap < _START_FLOOR:
            how = (f"overlaps an obstacle by {-gap:.2f} m" if gap <= 0 else
                   f"is {gap:.3f} m from an obstacle (it must stand {_START_FLOOR:.3f} m clear to "
                   "be planned out)")
            return SE2Plan(Outcome.START_BLOCKED, f"start {where} heading "
                                                  f"{math.degrees(start[2]):.0f}°: the footprint {how}")
        at = f"({goal[0]:.2f}, {goal[1]:.2f})"
        if not grid.contains(goal[0], goal[1]):
            return SE2Plan(Outcome.GOAL_BLOCKED, f"goal {at} is off the map")
        i, j = grid.to_cell(goal[0], goal[1])
        if fp._occupied(grid)[int(i), int(j)] or grid.clearance(goal[0], goal[1]) <= 0:
            return SE2Plan(Outcome.GOAL_BLOCKED, f"goal {at} is inside an obstacle")
        if heading is not None:
            gap = float(self.gaps([[goal[0], goal[1], heading]])[0])
            if gap < cfg.margin:
                how = (f"overlaps an obstacle by {-gap:.2f} m" if gap <= 0 else
                       f"is {gap:.3f} m from an obstacle; the plan keeps {cfg.margin:.3f} m")
                return SE2Plan(Outcome.GOAL_BLOCKED, f"the chair does not fit at the goal {at} heading "
                                                     f"{math.degrees(heading):.0f}°: the footprint {how}")
        elif not self.fits_at(goal[0], goal[1]):
            return SE2Plan(Outcome.GOAL_BLOCKED, f"the chair fits at the goal {at} at no heading "
                                                 f"(the footprint comes within {cfg.margin:.2f} m "
                                                 "of an obstacle at every one)")
        self._obstacle_heuristic(goal)
        if not np.isfinite(self._h_obstacle(start[0], start[1], start[2])):
            return SE2Plan(Outcome.UNREACHABLE, self._walled_in_message(start, goal))
        return None

    def fits_at(self, x: float, y: float) -> bool:
        """Whether the footprint keeps the margin at ``(x, y)`` at some heading (of the
        search's heading bins)."""
        cfg = self.config
        bins = np.arange(cfg.heading_bins) * TWO_PI / cfg.heading_bins
        poses = np.column_stack([np.full_like(bins, x), np.full_like(bins, y), bins])
        return bool(np.max(self.gaps(poses, needed=cfg.margin)) >= cfg.margin)

    def _walled_in_message(self, start: np.ndarray, goal: np.ndarray) -> str:
        """Which end is shut in: the one whose free region (for the inscribed disc) is smaller."""
        free = self._heuristic_free
        labels, _ = ndimage.label(free, structure=np.ones((3, 3)))
        sizes = np.bincount(labels.ravel())
        off = self.footprint.centre_offset
        cell = self.grid.resolution * self._heuristic_k

        def size_at(x, y, theta_list):
            best = 0
            for theta in theta_list:
                i = int((x + off * math.cos(theta) - self.grid.origin[0]) // cell)
                j = int((y + off * math.sin(theta) - self.grid.origin[1]) // cell)
                if 0 <= i < labels.shape[0] and 0 <= j < labels.shape[1] and labels[i, j]:
                    best = max(best, int(sizes[labels[i, j]]))
            return best

        start_size = size_at(start[0], start[1], [start[2]])
        goal_size = size_at(goal[0], goal[1], np.linspace(-math.pi, math.pi, 16, endpoint=False))
        end = "goal" if goal_size <= start_size else "start"
        return f"no path: the {end} is walled in (no passage the chair's width fits joins them)"

    def _search(self, start: np.ndarray, goal: np.ndarray, heading: float | None,
                start_floor: float) -> SE2Plan:
        """The search from ``start``, whose footprint may keep ``start_floor`` m (below the
        margin only where the start stands nearer than that): a primitive must keep its
        node's floor, and a node's floor rises with the least gap of the way to it, up to
        the margin, so the way out of a tight start never closes in on anything."""
        cfg, grid = self.config, self.grid
        prims = self._primitives
        bins, cell = cfg.heading_bins, cfg.search_cell
        bin_width = TWO_PI / bins
        ox, oy = grid.origin
        ncy = int(math.ceil(grid.shape[1] * grid.resolution / cell)) + 1
        weight = cfg.heuristic_weight
        goal3 = np.array([goal[0], goal[1], heading if heading is not None else 0.0])

        def key(x: float, y: float, theta: float) -> int:
            ix, iy = int((x - ox) // cell), int((y - oy) // cell)
            return (ix * ncy + iy) * bins + int(round(theta / bin_width)) % bins

        def heuristic(x: float, y: float, theta: float, h_obstacle: float) -> float:
            if heading is None:
                free_space = math.hypot(goal[0] - x, goal[1] - y)
            else:
                free_space = self._rs_distance(x, y, theta, goal3)
            return weight * max(free_space, h_obstacle)

        def arrived(x: float, y: float, theta: float) -> bool:
            if math.hypot(goal[0] - x, goal[1] - y) > cfg.goal_tolerance:
                return False
            return heading is None or abs(wrap(theta - heading)) <= cfg.goal_heading_tolerance

        # Nodes: pose, cost so far, parent, primitive, last travel direction (+1/−1, 0: none yet),
        # the least gap their primitives must keep.
        poses = [start.copy()]
        floors = [start_floor]
        g_cost = [0.0]
        parent = [-1]
        via = [-1]
        travel = [0]
        closed = {key(*start)}
        best_open: dict[int, float] = {}
        frontier: list = []
        sequence = 0
        shot_found = None
        end_node = 0 if arrived(*start) else -1
        expansions = 0

        def expand(node: int) -> None:
            nonlocal sequence
            x, y, theta = poses[node]
            c, s = math.cos(theta), math.sin(theta)
            ends = np.array([p.samples[-1] for p in prims])
            ex = x + c * ends[:, 0] - s * ends[:, 1]
            ey = y + s * ends[:, 0] + c * ends[:, 1]
            et = wrap(theta + ends[:, 2])
            h_obstacle = self._h_obstacle(ex, ey, et)
            for m, primitive in enumerate(prims):
                if not math.isfinite(h_obstacle[m]):
                    continue
                k = key(ex[m], ey[m], et[m])
                if k in closed:
                    continue
                change = (primitive.direction != 0 and travel[node] != 0
                          and primitive.direction != travel[node])
                g = g_cost[node] + primitive.cost + (cfg.direction_change_penalty if change else 0.0)
                if best_open.get(k, math.inf) <= g:
                    continue
                best_open[k] = g
                sequence += 1
                f = g + heuristic(ex[m], ey[m], et[m], float(h_obstacle[m]))
                # Unchecked: the footprint is checked when it comes off the heap (lazily).
                heapq.heappush(frontier, (f, sequence, None, node, m, g, k, ex[m], ey[m], et[m]))

        if end_node < 0:
            shot = self._try_shots(start, goal, heading, 0) if start_floor >= cfg.margin else None
            if shot is not None:
                shot_found, end_node = shot, 0
            else:
                expand(0)
        while end_node < 0 and frontier:
            f, _, least, node, m, g, k, x, y, theta = heapq.heappop(frontier)
            if k in closed:
                continue
            if least is None:
                primitive = prims[m]
                px, py, pt = poses[node]
                c, s = math.cos(pt), math.sin(pt)
                local = primitive.samples
                world = np.column_stack([px + c * local[:, 0] - s * local[:, 1],
                                         py + s * local[:, 0] + c * local[:, 1], pt + local[:, 2]])
                need = floors[node]
                gaps = self.gaps(world, cfg.preferred_clearance, need)
                least = float(np.min(gaps))
                if least < need:
                    continue
                soft = self._soft(gaps)
                if soft > 0.0:
                    extra = primitive.cost * cfg.clearance_weight * soft
                    sequence += 1
                    heapq.heappush(frontier, (f + extra, sequence, least, node, m, g + extra, k, x, y, theta))
                    continue
            # A node: closed, and grown.
            closed.add(k)
            floors.append(min(cfg.margin, max(floors[node], least)))
            poses.append(np.array([x, y, theta]))
            g_cost.append(g)
            parent.append(node)
            via.append(m)
            direction = prims[m].direction
            travel.append(direction if direction != 0 else travel[node])
            here = len(poses) - 1
            expansions += 1
            if arrived(x, y, theta):
                end_node = here
                break
            distance = math.hypot(goal[0] - x, goal[1] - y)
            if floors[here] < cfg.margin:
                pass  # still on the way out of a tight start: shots keep the margin
            elif distance < _NEAR_GOAL or (expansions % cfg.analytic_interval == 0 and float(
                    self._h_obstacle(np.array([x]), np.array([y]), np.array([theta]))[0])
                    <= _SHOT_DETOUR * (1.0 + cfg.clearance_weight) * distance):
                # (Far off, a shot is tried only where the 2D way round is about straight.)
                shot = self._try_shots(poses[here], goal, heading, travel[here])
                if shot is not None:
                    shot_found, end_node = shot, here
                    break
            if expansions >= cfg.max_expansions:
                break
            expand(here)

        self._expanded = poses  # for diagnosis: the nodes of the last search
        if end_node < 0:
            if expansions >= cfg.max_expansions:
                return SE2Plan(Outcome.EXPANSION_LIMIT, f"no path within {cfg.max_expansions} expansions "
                                                        "(max_expansions)", expansions=expansions)
            return SE2Plan(Outcome.UNREACHABLE, f"no path: no way from the start to the goal keeps the "
                                                f"footprint {cfg.margin:.2f} m from the obstacles "
                                                f"({expansions} expansions)", expansions=expansions)
        return self._assemble(end_node, poses, parent, via, g_cost, shot_found, expansions)

    def _try_shots(self, pose: np.ndarray, goal: np.ndarray, heading: float | None, last: int):
        """The cheapest clear Reeds-Shepp shot from ``pose`` to the goal (at its heading, or,
        with none, along the line to it, facing either way), else a turn on the spot and a
        straight line (:meth:`_turn_shot`), as (shot, cost), or None."""
        if heading is not None:
            candidates = [heading]
        else:
            bearing = math.atan2(goal[1] - pose[1], goal[0] - pose[0])
            if math.hypot(goal[0] - pose[0], goal[1] - pose[1]) < 1e-6:
                bearing = pose[2]
            # Arriving backwards only from near the goal: a long reverse shot is never the best.
            candidates = [bearing]
            if math.hypot(goal[0] - pose[0], goal[1] - pose[1]) < _NEAR_GOAL:
                candidates.append(wrap(bearing + math.pi))
        best = None
        far = math.hypot(goal[0] - pose[0], goal[1] - pose[1]) >= _NEAR_GOAL
        for theta in candidates:
            shot = self._shot(pose, np.array([goal[0], goal[1], theta]))
            if shot is None:
                continue
            if far and self._soft(shot[2]) > self.config.analytic_max_penalty:
                continue  # clear, but off the middle: the search does better
            cost = self._shot_cost(pose, shot, last)
            if best is None or cost < best[1]:
                best = (shot, cost)
        if best is None and self.config.turn_in_place:
            best = self._turn_shot(pose, goal, heading, last)
        return best

    def _turn_shot(self, pose: np.ndarray, goal: np.ndarray, heading: float | None, last: int):
        """Where no Reeds-Shepp curve is clear, the shot of a chair that turns on the spot:
        straight on along its heading (not at all, or to abreast of the goal, ±``_TURN_SHOT_NEAR``),
        turn there to face the goal, drive straight to it (and turn there to its heading, if it
        has one), as (shot, cost), or None. A door off a corridor is entered so: no arc of the
        chair's least radius fits between the corridor's far wall and the door's jambs, a turn
        about the axle does, from a spot abreast of the door (``docs/planner.md``)."""
        cfg = self.config
        c, s = math.cos(pose[2]), math.sin(pose[2])
        if heading is None:
            abreast = (goal[0] - pose[0]) * c + (goal[1] - pose[1]) * s  # the goal's foot on the heading
        else:  # where the heading's line meets the line the goal is entered along
            gc, gs = math.cos(heading), math.sin(heading)
            cross = c * gs - s * gc
            abreast = (((goal[0] - pose[0]) * gs - (goal[1] - pose[1]) * gc) / cross
                       if abs(cross) > 1e-6 else -1.0)
        ons = [0.0] + [d for d in (abreast, abreast - _TURN_SHOT_NEAR, abreast + _TURN_SHOT_NEAR)
                       if _TURN_SHOT_NEAR / 2 <= d <= _TURN_SHOT_REACH]
        run = None
        for on in ons:
            if on > 0.0:
                if run is None:  # the straight run on, as far as it keeps the margin
                    far = max(ons)
                    count = max(1, int(math.ceil(far / cfg.sweep_step)))
                    along = far * np.arange(1, count + 1) / count
                    run = np.column_stack([pose[0] + along * c, pose[1] + along * s, np.full(count, pose[2])])
                    run_gaps = self.gaps(run, cfg.preferred_clearance, cfg.margin)
                    short = np.flatnonzero(run_gaps < cfg.margin)
                    clear_to = along[short[0] - 1] if short.size and short[0] > 0 else (0.0 if short.size else far)
                if on > clear_to + 1e-9:
                    continue
                k = int(np.searchsorted(along, on - 1e-9))
                at = run[k].copy()
                prefix, prefix_gaps = run[:k + 1], run_gaps[:k + 1]
            else:
                at, prefix, prefix_gaps = pose, np.empty((0, 3)), np.empty(0)
            shot = self._turn_and_line(at, goal, heading)
            if shot is None:
                continue
            poses, directions, gaps, turned, length = shot
            poses = np.vstack([prefix, poses])
            directions = np.concatenate([np.ones(len(prefix), dtype=np.int8), directions])
            gaps = np.concatenate([prefix_gaps, gaps])
            driven = length + (float(np.hypot(*(at[:2] - pose[:2]))) if len(prefix) else 0.0)
            # (no penalty cap as on a far Reeds-Shepp shot: every way through a door pays as
            # much; what it pays is in the cost)
            cost = (driven * (1 + cfg.clearance_weight * self._soft(gaps)) + cfg.turn_in_place_cost * turned
                    + (cfg.direction_change_penalty if last < 0 else 0.0))
            return (poses, directions, gaps), cost
        return None

    def _turn_and_line(self, at: np.ndarray, goal: np.ndarray, heading: float | None):
        """Turn on the spot at ``at`` to face the goal, straight to it, turn to ``heading`` (if
        any): (poses, directions, gaps, radians turned, metres driven) if every pose keeps the
        margin and the turn is ``_TURN_SHOT`` at least (a smaller one is an arc's), else None."""
        cfg = self.config
        dx, dy = goal[0] - at[0], goal[1] - at[1]
        length = math.hypot(dx, dy)
        if length < 1e-6:
            return None
        bearing = math.atan2(dy, dx)
        if abs(wrap(bearing - at[2])) < _TURN_SHOT:
            return None  # a small turn is the search's (an arc does it), not a stop to turn
        reach = self.footprint.circumscribed_radius
        pieces, directions, turned = [], [], 0.0

        def turn(where: np.ndarray, start: float, to: float) -> None:
            nonlocal turned
            angle = float(wrap(to - start))
            if abs(angle) < 1e-6:
                return
            count = max(1, int(math.ceil(abs(angle) * reach / cfg.sweep_step)))
            headings = start + angle * np.arange(1, count + 1) / count
            pieces.append(np.column_stack([np.full(count, where[0]), np.full(count, where[1]), headings]))
            directions.append(np.zeros(count, dtype=np.int8))
            turned += abs(angle)

        turn(at, float(at[2]), bearing)
        count = max(2, int(math.ceil(length / cfg.sweep_step)))
        t = np.arange(1, count + 1) / count
        pieces.append(np.column_stack([at[0] + t * dx, at[1] + t * dy, np.full(count, bearing)]))
        directions.append(np.ones(count, dtype=np.int8))
        if heading is not None:
            turn(goal, bearing, heading)
        poses, directions = np.vstack(pieces), np.concatenate(directions)
        poses[:, 2] = wrap(poses[:, 2])
        first = np.zeros(len(poses), dtype=bool)
        first[3::4] = first[-1] = True  # every 4th pose first: most that fail, fail there
        if np.min(self.gaps(poses[first], cfg.margin, cfg.margin)) < cfg.margin:
            return None
        gaps = self.gaps(poses, cfg.preferred_clearance, cfg.margin)
        if np.min(gaps) < cfg.margin:
            return None
        return poses, directions, gaps, turned, length

    def _assemble(self, end: int, poses, parent, via, g_cost, shot, expansions: int) -> SE2Plan:
        chain = []
        node = end
        while node > 0:
            chain.append(node)
            node = parent[node]
        chain.reverse()
        out, directions = [poses[0][None, :]], []
        for node in chain:
            primitive = self._primitives[via[node]]
            px, py, pt = poses[parent[node]]
            c, s = math.cos(pt), math.sin(pt)
            local = primitive.samples
            out.append(np.column_stack([px + c * local[:, 0] - s * local[:, 1],
                                        py + s * local[:, 0] + c * local[:, 1], pt + local[:, 2]]))
            directions.append(np.full(len(local), primitive.direction, dtype=np.int8))
        cost = g_cost[end]
        if shot is not None:
            (shot_poses, shot_directions, _), shot_cost = shot
            out.append(shot_poses)
            directions.append(shot_directions)
            cost += shot_cost
        path = np.vstack(out)
        path[:, 2] = wrap(path[:, 2])
        directions = np.concatenate(directions) if directions else np.empty(0, dtype=np.int8)
        if self.config.smooth:
            path, directions = self._smooth(path, directions)
        least = float(np.min(self.gaps(path)))
        reverse = float(np.sum(np.hypot(*np.diff(path[:, :2], axis=0).T)[directions < 0])) if len(directions) else 0.0
        length = float(np.sum(np.hypot(*np.diff(path[:, :2], axis=0).T)))
        message = (f"{length:.2f} m ({reverse:.2f} m reversing), least footprint gap {least:.3f} m, "
                   f"{expansions} expansions")
        return SE2Plan(Outcome.FOUND, message, poses=path, directions=directions, clearance=least,
                       expansions=expansions, cost=float(cost))


    # --- the smoother -----------------------------------------------------------------------

    def _smooth(self, path: np.ndarray, directions: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Each forward or reverse run of the path, relaxed (the ends fixed) by gradient steps
        on a smoothness term and a clearance term that pushes the footprint's covering discs
        sideways, away from obstacles nearer than the preferred clearance (a light form of
        Dolgov et al.'s smoother, its Voronoi term replaced by the grid's clearance), then
        resampled at the sweep step. A run whose smoothed poses do not all keep the margin
        stays as the search left it."""
        runs, start = [], 0
        for k in range(1, len(directions) + 1):
            if k == len(directions) or directions[k] != directions[start]:
                runs.append((int(directions[start]), start, k))
                start = k
        pieces, piece_directions = [path[:1]], []
        for direction, a, b in runs:
            run = path[a:b + 1]
            smoothed = self._smooth_run(run, direction) if direction != 0 else None
            if smoothed is None:
                smoothed = run
            pieces.append(smoothed[1:])
            piece_directions.append(np.full(len(smoothed) - 1, direction, dtype=np.int8))
        if not piece_directions:
            return path, directions
        return np.vstack(pieces), np.concatenate(piece_directions)

    def _smooth_run(self, run: np.ndarray, direction: int) -> np.ndarray | None:
        cfg, foot, grid = self.config, self.footprint, self.grid
        steps = np.hypot(*np.diff(run[:, :2], axis=0).T)
        length = float(np.sum(steps))
        if length < 4 * _SMOOTH_SPACING:
            return None
        # Control points every ~_SMOOTH_SPACING m along the run; two fixed at each end (with
        # the spline's end tangents) keep the joins with the neighbouring runs.
        arc = np.concatenate([[0.0], np.cumsum(steps)])
        count = max(5, int(round(length / _SMOOTH_SPACING)) + 1)
        where = np.interp(np.linspace(0.0, length, count), arc, np.arange(len(run)))
        ctrl = np.column_stack([np.interp(where, np.arange(len(run)), run[:, 0]),
                                np.interp(where, np.arange(len(run)), run[:, 1])])
        original = ctrl.copy()
        delta = grid.resolution
        wanted = cfg.preferred_clearance + foot.disc_radius
        for iteration in range(cfg.smooth_iterations):
            # A shrinking step settles the push where the two sides' pulls flip about the middle.
            rate = _SMOOTH_PUSH / (1.0 + iteration / 5.0)
            inner = ctrl[2:-2]
            tangent = ctrl[3:-1] - ctrl[1:-3]
            tangent /= np.maximum(np.linalg.norm(tangent, axis=1, keepdims=True), 1e-9)
            normal = np.column_stack([-tangent[:, 1], tangent[:, 0]])
            heading = tangent * direction  # the body's x axis
            discs = inner[:, None, :] + foot.disc_x[None, :, None] * heading[:, None, :]
            plus = discs + delta * normal[:, None, :]
            minus = discs - delta * normal[:, None, :]
            c0 = fp.field_lookup(grid, discs[..., 0], discs[..., 1])
            slope = (fp.field_lookup(grid, plus[..., 0], plus[..., 1])
                     - fp.field_lookup(grid, minus[..., 0], minus[..., 1])) / (2 * delta)
            push = np.mean(np.clip(wanted - c0, 0.0, None) * slope, axis=1)
            bend = ctrl[1:-3] + ctrl[3:-1] - 2 * inner
            ctrl[2:-2] = inner + _SMOOTH_BEND * bend + rate * push[:, None] * normal
        # Each of the run's poses moves by the control points' displacement (interpolated
        # linearly; the headings follow the moved poses' central differences). Where a pose fails the margin (or the sweep step,
        # or would turn back), the control points round it go back to the search's run, which
        # there is reproduced exactly, and the run is checked again.
        index = np.arange(len(run))
        displacement = ctrl - original
        tangent = np.gradient(run[:, :2], axis=0)
        along_run = np.arctan2(tangent[:, 1], tangent[:, 0])
        hard = np.ones(len(ctrl))
        hard[:2] = hard[-2:] = 0.0
        ramp = _SMOOTH_RAMP
        kernel = np.concatenate([np.arange(1, ramp + 1), np.arange(ramp - 1, 0, -1)]).astype(float)
        kernel /= kernel.sum()
        for _ in range(10):
            # The share of the displacement taken: 0 where held, rising smoothly over about
            # 2·ramp control points (the held spots widened by ramp − 1, then blurred by as
            # much, so the share is exactly 0 at them and has no step anywhere).
            widened = np.convolve(1.0 - hard, np.ones(2 * ramp - 1), mode="same") > 0.5
            share = np.convolve(np.where(widened, 0.0, 1.0), kernel, mode="same")
            if not share.any():
                return None
            shifted = share[:, None] * displacement
            moved = np.column_stack([np.interp(index, where, shifted[:, 0]), np.interp(index, where, shifted[:, 1])])
            xy = run[:, :2] + moved
            tangent = np.gradient(xy, axis=0)
            theta = run[:, 2] + wrap(np.arctan2(tangent[:, 1], tangent[:, 0]) - along_run)
            out = np.column_stack([xy, wrap(theta)])
            out[0], out[-1] = run[0], run[-1]
            out, source = _densify(out, foot.circumscribed_radius, cfg.sweep_step)
            step = np.diff(out, axis=0)
            forward = (np.cos(out[:-1, 2]) * step[:, 0] + np.sin(out[:-1, 2]) * step[:, 1]) * direction
            bad = np.zeros(len(out), dtype=bool)
            bad[:-1] |= forward <= 0
            # Only the poses the smoother moved need the check: the others are the search's.
            changed = np.hypot(moved[:, 0], moved[:, 1]) > 1e-12
            changed = changed[np.floor(source).astype(int)] | changed[np.ceil(source).astype(int)]
            bad[changed] |= self.gaps(out[changed], cfg.margin, cfg.margin) < cfg.margin
            if not bad.any():
                return out
            for spot in np.unique(np.searchsorted(where, source[bad])):
                hard[max(0, spot - 2):spot + 2] = 0.0
        return None


def _densify(poses: np.ndarray, reach: float, step: float) -> tuple[np.ndarray, np.ndarray]:
    """``poses`` (K, 3) with poses put in between (straight in x, y and θ) wherever a
    footprint corner ``reach`` m from base_link would move more than ``step`` m, and each
    output pose's (fractional) index in the input."""
    delta = np.diff(poses, axis=0)
    delta[:, 2] = wrap(delta[:, 2])
    travel = np.hypot(delta[:, 0], delta[:, 1]) + reach * np.abs(delta[:, 2])
    pieces = np.maximum(1, np.ceil(travel / step - 1e-9).astype(int))
    if np.all(pieces == 1):
        return poses, np.arange(len(poses), dtype=float)
    fraction = np.concatenate([np.arange(n) / n for n in pieces])
    start = np.repeat(np.arange(len(delta)), pieces)
    out = poses[start] + fraction[:, None] * delta[start]
    out = np.vstack([out, poses[-1:]])
    out[:, 2] = wrap(out[:, 2])
    return out, np.concatenate([start + fraction, [len(poses) - 1.0]])


def forward_waypoints(poses, grid: OccupancyGrid, footprint: Footprint, margin: float,
                      spacing: float | None = None, max_insertions: int = 60) -> np.ndarray | None:
    """A few way-points (N, 2), m, for a forward-only stretch of a plan (``poses`` (K, 3), e.g.
    from :meth:`SE2Plan.stretches`), whose :class:`~wheelchair_sim.navigation.waypoints.WaypointPath`
    (leaving along the stretch's first heading) keeps the footprint ``margin`` m from the grid's
    obstacles, checked every ``spacing`` m (default half the grid's resolution) along the spline.

    Starts from the stretch's ends; where the spline comes closer than the margin, the stretch's
    pose midway between the way-points round the spot becomes a way-point too (a spline through
    more points of a clear path hugs it), as :class:`~wheelchair_sim.navigation.planner.WaypointPlanner`
    does for discs. None when no spline through the stretch's poses keeps the margin."""
    poses = np.asarray(poses, dtype=float)
    # Poses where the chair only turned are one way-point: a spline needs distinct points.
    keep = np.concatenate([[True], np.hypot(*np.diff(poses[:, :2], axis=0).T) > 1e-6])
    poses = poses[keep]
    if len(poses) < 2:
        return poses[:, :2].copy() if len(poses) else None
    step = spacing or grid.resolution / 2
    kept = [0, len(poses) - 1]
    # A first guess: a way-point wherever the heading has turned by 30° since the last.
    anchor = poses[0, 2]
    for n in range(1, len(poses) - 1):
        if abs(wrap(poses[n, 2] - anchor)) > math.radians(30):
            kept.append(n)
            anchor = poses[n, 2]
    kept = sorted(set(kept))
    for _ in range(max_insertions + 1):
        path = WaypointPath(poses[kept, :2], start_heading=float(poses[0, 2]))
        s = np.linspace(0.0, path.path.length, max(2, int(math.ceil(path.path.length / step)) + 1))
        gaps = fp.clearance(grid, path.path.configurations(s), 0.0, footprint, needed=margin)
        failing = s[gaps < margin]
        if failing.size == 0:
            return poses[kept, :2].copy()
        intervals = np.unique(np.clip(np.searchsorted(path.path.waypoint_arc_lengths, failing,
                                                      side="right") - 1, 0, len(kept) - 2))
        inserted = [(kept[k] + kept[k + 1]) // 2 for k in intervals if kept[k + 1] - kept[k] >= 2]
        if not inserted:
            return None
        kept = sorted(set(kept) | set(inserted))
    return None
