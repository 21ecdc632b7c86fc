"""Collision-free way-points for the deliberative layer (paper §2.1): a grid search, pruned to a
few way-points, checked along the sequencer's own B-spline.

The DL hands the sequencer "a sequence of non-colliding way-points ``X^w(0) … X^w(N)``" (paper
§2.1, which leaves the method open, citing [22]). Here, on an
:class:`~wheelchair_sim.navigation.occupancy.OccupancyGrid` inflated by the chair's footprint
plus a safety margin:

1. **Search: A*** (Hart, Nilsson and Raphael 1968) over the 8-connected free cells, from the
   cell of the chair's position to the goal's. A step between neighbouring cells costs its length
   times ``1 + w·p``, averaged over its two cells, where the clearance penalty ``p`` falls
   linearly from 1 at the inflation to 0 at the *preferred clearance*: the chair's circumscribed
   radius plus the margin, beyond which any heading is clear. So the path keeps its distance
   where there is room and squeezes past an obstacle only where there is not. The heuristic is
   the octile distance, admissible and consistent as every step costs at least its length.
2. **Pruning to a few way-points: line-of-sight post-smoothing** ("A* PS", Botea, Müller and
   Schaeffer 2004, as compared in Nash, Daniel, Koenig and Felner 2007, *Theta\\*: any-angle
   path planning on grids*, AAAI). From each way-point the path jumps to the farthest later cell
   in sight; a segment is in sight when its least clearance is no less than the smaller of the
   preferred clearance and the least clearance of the cells it replaces, so a shortcut never
   comes closer to an obstacle than the grid path did. *Why not Theta\\* itself*: Theta\\*'s
   paths are shorter than A* PS's (Nash et al.) because post-smoothing cannot change the side
   of an obstacle the grid path passes; here the clearance cost has already chosen the side,
   and the smoothing only straightens. Theta\\* would run a line-of-sight test for every
   neighbour in the search's inner loop (in Python, more than the whole search costs now), and
   the clearance cost, local to a cell in A*, would have to be integrated along every line.
3. **Checked along the spline, not at the way-points.** The way-points become the DL's own
   path (:class:`~wheelchair_sim.navigation.waypoints.WaypointPath`: the B-spline of
   :mod:`~wheelchair_sim.navigation.reference` with its ends along their chords), sampled every
   half cell in arc length. At each pose ``[x, y, θ]`` the discs covering the chair's footprint
   (:meth:`~wheelchair_sim.plant.chair.DriveGeometry.footprint_discs`, along its heading) must
   keep the margin: ``clearance(centre) − radius ≥ margin``. Where the spline cuts a corner,
   the grid path's cell midway between the two way-points round the spot becomes a way-point
   too, and the spline is checked again (a spline through more points of a clear path hugs it).

The grid's clearance is never more than the true distance
(:mod:`~wheelchair_sim.navigation.occupancy`), so a path that passes the check keeps at least
the margin from the obstacles the grid holds.

**Errors are outcomes, not exceptions**: a start or goal off the map or too close to an
obstacle, a goal no path reaches, or a spline that cannot be made clear, is a
:class:`PlannedPath` with its :class:`PlanOutcome` and a one-line message; the chair should
stand. A start within the inflation of an obstacle is refused as a start too (the chair has
driven or been put too close): the DL must not plan from there, but back off or stand.
"""
from __future__ import annotations

import enum
import heapq
import math
from dataclasses import dataclass, field

import numpy as np

from ..config import ConfigError
from ..plant.chair import DriveGeometry
from .waypoints import WaypointPath
from .occupancy import OccupancyGrid

DEFAULT_MARGIN = 0.2  # m kept between the footprint's discs and any obstacle
DEFAULT_CLEARANCE_WEIGHT = 2.0  # the clearance penalty's weight w (dimensionless)
_MAX_INSERTIONS = 50  # way-points the spline check may add before giving up
_PRUNE_GIVE = 2.0  # cells a shortcut may come closer than the grid path it replaces

# The eight neighbours of a cell: (di, dj, step length in cells).
_NEIGHBOURS = tuple((di, dj, math.hypot(di, dj)) for di in (-1, 0, 1) for dj in (-1, 0, 1) if di or dj)


class PlanOutcome(enum.Enum):
    """How a request for way-points ended."""

    FOUND = "found"
    START_BLOCKED = "start blocked"  # off the map, inside an obstacle, or within the inflation
    GOAL_BLOCKED = "goal blocked"
    UNREACHABLE = "unreachable"  # no free path joins them on the grid
    NO_SMOOTH_PATH = "no smooth path"  # a grid path exists, but no clear spline along it


@dataclass(frozen=True)
class PlannedPath:
    """The planner's answer. ``waypoints`` (N, 2), m, world frame, from the start to the goal
    (empty unless FOUND); ``path`` the DL's B-spline through them (None unless FOUND with two
    way-points or more); ``clearance`` the least gap between the footprint's discs and the
    obstacles along the spline, m (nan unless FOUND); ``grid_path`` the pruned-from cell
    centres, (K, 2), m (empty when the search failed)."""

    outcome: PlanOutcome
    message: str
    waypoints: np.ndarray = field(default_factory=lambda: np.empty((0, 2)))
    path: WaypointPath | None = None
    clearance: float = math.nan
    grid_path: np.ndarray = field(default_factory=lambda: np.empty((0, 2)))

    @property
    def found(self) -> bool:
        return self.outcome is PlanOutcome.FOUND


def footprint_clearance(grid: OccupancyGrid, chair: DriveGeometry, poses, discs: int = 3,
                        outside: float = 0.0) -> np.ndarray:
    """For each pose ``[x, y, θ]`` (m, m, rad; ``base_link`` in the world frame), the least gap
    (m) between the discs covering the chair's footprint and the grid's obstacles (negative:
    overlapping; a disc centre off the map has clearance ``outside``: 0 by default, an obstacle)."""
    poses = np.atleast_2d(np.asarray(poses, dtype=float))
    centres, radius = chair.footprint_discs(discs)
    c, s = np.cos(poses[:, 2]), np.sin(poses[:, 2])
    gaps = [grid.clearance(poses[:, 0] + a * c, poses[:, 1] + a * s, outside) - radius for a in centres]
    return np.min(gaps, axis=0)


def outline_clearance(grid: OccupancyGrid, chair: DriveGeometry, poses, spacing: float | None = None,
                      outside: float = 0.0) -> np.ndarray:
    """For each pose ``[x, y, θ]`` (m, m, rad), the least clearance (m) of the chair's footprint
    rectangle: its outline sampled every ``spacing`` m (default: the grid's resolution). Exact
    up to the grid's own (never optimistic) error for obstacles outside the rectangle, which a
    chair that moves in small steps from a free pose cannot get past: the discs of
    :func:`footprint_clearance` over-reach the rectangle's front and back by up to 0.2 m, too
    cautious for a guard that lets a person dock."""
    poses = np.atleast_2d(np.asarray(poses, dtype=float))
    outline = footprint_outline(chair, spacing or grid.resolution)
    c, s = np.cos(poses[:, 2])[:, None], np.sin(poses[:, 2])[:, None]
    x = poses[:, 0:1] + c * outline[None, :, 0] - s * outline[None, :, 1]
    y = poses[:, 1:2] + s * outline[None, :, 0] + c * outline[None, :, 1]
    return np.min(grid.clearance(x, y, outside), axis=1)


def footprint_outline(chair: DriveGeometry, spacing: float) -> np.ndarray:
    """Points along the footprint rectangle's edges, body frame (x ahead of the axle, y left), m."""
    front, rear, half = chair.footprint_front, -chair.footprint_rear, chair.footprint_half_width
    corners = np.array([[front, half], [rear, half], [rear, -half], [front, -half], [front, half]])
    points = []
    for a, b in zip(corners[:-1], corners[1:]):
        count = max(2, int(math.ceil(math.dist(a, b) / spacing)) + 1)
        points.append(a + np.linspace(0.0, 1.0, count)[:-1, None] * (b - a))
    return np.vstack(points)


class WaypointPlanner:
    """Collision-free way-points for ``chair`` on ``grid`` (see the module's docstring).

    ``margin`` (m): the least gap kept between the footprint's ``discs`` and an obstacle; the
    grid must be inflated by at least the discs' radius plus it
    (:func:`~wheelchair_sim.navigation.occupancy.inflation_for`). ``clearance_weight``: the
    clearance penalty's weight ``w`` (0: the shortest path).
    """

    def __init__(self, grid: OccupancyGrid, chair: DriveGeometry, margin: float = DEFAULT_MARGIN,
                 discs: int = 3, clearance_weight: float = DEFAULT_CLEARANCE_WEIGHT):
        if not (math.isfinite(margin) and margin >= 0):
            raise ConfigError(f"margin must be >= 0 m, got {margin!r}")
        if not (math.isfinite(clearance_weight) and clearance_weight >= 0):
            raise ConfigError(f"clearance_weight must be >= 0, got {clearance_weight!r}")
        radius = chair.footprint_discs(discs)[1]
        if grid.inflation < radius + margin - 1e-9:
            raise ConfigError(f"the grid is inflated by {grid.inflation:.3f} m, less than the chair's "
                              f"footprint discs ({radius:.3f} m) plus the margin ({margin:.3f} m)")
        self.grid, self.chair, self.margin, self.discs = grid, chair, float(margin), discs
        self.clearance_weight = float(clearance_weight)
        #: Beyond this clearance (m) the chair is clear at any heading: no penalty.
        self.preferred_clearance = max(chair.circumscribed_radius + margin, grid.inflation)

    def plan(self, start, goal, via=(), tail=(), start_heading: float | None = None) -> PlannedPath:
        """Way-points from ``start`` to ``goal`` ([x, y], m, world frame).

        ``via``: points the grid path passes through, in order (a point beside an obstacle
        chooses the side it is passed on; line-of-sight smoothing may then drop it, never
        change the side). ``tail``: points after the goal, joined straight on and checked
        with the rest (the line a detour rejoins, so the path ends on its heading).
        ``start_heading`` (rad): the spline's tangent at the start (None: the first chord's)."""
        start = np.asarray(start, dtype=float)[:2]
        goal = np.asarray(goal, dtype=float)[:2]
        via = np.asarray(via, dtype=float).reshape(-1, 2)
        tail = np.asarray(tail, dtype=float).reshape(-1, 2)
        checks = [("start", start, PlanOutcome.START_BLOCKED), ("goal", goal, PlanOutcome.GOAL_BLOCKED)]
        checks += [(f"via point {k + 1}", point, PlanOutcome.UNREACHABLE) for k, point in enumerate(via)]
        checks += [(f"tail point {k + 1}", point, PlanOutcome.GOAL_BLOCKED) for k, point in enumerate(tail)]
        for name, point, outcome in checks:
            problem = self.blocked(point)
            if problem:
                return PlannedPath(outcome, f"{name} ({point[0]:.2f}, {point[1]:.2f}) {problem}")
        if math.dist(start, goal) < self.grid.resolution and not len(via) and not len(tail):
            return PlannedPath(PlanOutcome.FOUND, "already at the goal", waypoints=goal[None, :],
                               clearance=float(footprint_clearance(self.grid, self.chair,
                                                                   [[*goal, 0.0]], self.discs)[0]))
        legs = [start, *via, goal]
        cells = []
        for a, b in zip(legs[:-1], legs[1:]):
            leg = self._search(a, b)
            if leg is None:
                return PlannedPath(PlanOutcome.UNREACHABLE,
                                   f"no path from ({a[0]:.2f}, {a[1]:.2f}) to ({b[0]:.2f}, "
                                   f"{b[1]:.2f}) keeps {self.grid.inflation:.2f} m from the obstacles")
            cells.append(leg if not cells else leg[1:])
        cells = np.vstack(cells)
        x, y = self.grid.to_world(cells[:, 0], cells[:, 1])
        points = np.column_stack([x, y])
        points[0], points[-1] = start, goal
        kept = self._prune(points)
        if len(tail):
            kept += list(range(len(points), len(points) + len(tail)))
            points = np.vstack([points, tail])
        return self._smooth(points, kept, start_heading)

    # --- the steps ----------------------------------------------------------------------

    def blocked(self, point: np.ndarray) -> str:
        """Why the chair's reference point may not stand at ``point`` ([x, y], m): off the map,
        inside an obstacle, within the inflation; "" when it may."""
        grid = self.grid
        if not grid.contains(*point):
            return "is off the map (unknown ground)"
        i, j = grid.to_cell(*point)
        if grid.occupied[i, j]:
            return "is inside an obstacle"
        gap = grid.clearance(*point)
        if gap < grid.inflation:
            radius = self.chair.footprint_discs(self.discs)[1]
            return (f"is {gap:.2f} m from an obstacle; the chair needs {grid.inflation:.2f} m "
                    f"(its footprint's discs {radius:.2f} m + margin {self.margin:.2f} m)")
        return ""

    def _search(self, start: np.ndarray, goal: np.ndarray) -> np.ndarray | None:
        """A* over the free cells: the cell path (K, 2) from start's cell to goal's, or None."""
        grid = self.grid
        nx, ny = grid.shape
        blocked = grid.inflated.ravel()
        clearance = grid.clearance_field.ravel()
        band = max(self.preferred_clearance - grid.inflation, 1e-9)
        penalty = np.clip((self.preferred_clearance - clearance) / band, 0.0, 1.0)
        factor = (1.0 + self.clearance_weight * penalty).tolist()
        blocked = blocked.tolist()
        si, sj = (int(v) for v in grid.to_cell(*start))
        gi, gj = (int(v) for v in grid.to_cell(*goal))
        source, target = si * ny + sj, gi * ny + gj
        root2 = math.sqrt(2) - 2.0

        def octile(i: int, j: int) -> float:
            di, dj = abs(i - gi), abs(j - gj)
            return di + dj + root2 * min(di, dj)

        cost = {source: 0.0}
        parent = {source: -1}
        closed = set()
        frontier = [(octile(si, sj), 0.0, source)]
        while frontier:
            _, g, cell = heapq.heappop(frontier)
            if cell in closed:
                continue
            if cell == target:
                break
            closed.add(cell)
            i, j = divmod(cell, ny)
            f_here = factor[cell]
            for di, dj, length in _NEIGHBOURS:
                ni, nj = i + di, j + dj
                if not (0 <= ni < nx and 0 <= nj < ny):
                    continue
                neighbour = ni * ny + nj
                if blocked[neighbour] or neighbour in closed:
                    continue
                step = g + length * 0.5 * (f_here + factor[neighbour])
                if step < cost.get(neighbour, math.inf):
                    cost[neighbour] = step
                    parent[neighbour] = cell
                    heapq.heappush(frontier, (step + octile(ni, nj), step, neighbour))
        else:
            return None
        path = []
        cell = target
        while cell != -1:
            path.append(divmod(cell, ny))
            cell = parent[cell]
        return np.array(path[::-1], dtype=int)

    def _prune(self, points: np.ndarray) -> list[int]:
        """Indices of ``points`` kept as way-points: line-of-sight post-smoothing."""
        grid = self.grid
        along = np.minimum(grid.clearance(points[:, 0], points[:, 1]), self.preferred_clearance)
        kept = [0]
        anchor, last = 0, len(points) - 1
        while anchor < last:
            reach = anchor + 1
            while reach < last:
                needed = max(float(np.min(along[anchor:reach + 2])) - _PRUNE_GIVE * grid.resolution,
                             grid.inflation)
                if grid.segment_clearance(points[anchor], points[reach + 1]) < needed - 1e-9:
                    break
                reach += 1
            kept.append(reach)
            anchor = reach
        return kept

    def _smooth(self, points: np.ndarray, kept: list[int], start_heading: float | None = None) -> PlannedPath:
        """The spline through the kept way-points, made clear by inserting grid-path cells."""
        spacing = self.grid.resolution / 2
        for _ in range(_MAX_INSERTIONS + 1):
            waypoints = points[kept]
            path = WaypointPath(waypoints, start_heading)
            s = np.linspace(0.0, path.path.length, max(2, int(math.ceil(path.path.length / spacing)) + 1))
            gaps = footprint_clearance(self.grid, self.chair, path.path.configurations(s), self.discs)
            failing = s[gaps < self.margin]
            if failing.size == 0:
                return PlannedPath(PlanOutcome.FOUND, f"{len(waypoints)} way-points, clearance "
                                   f"{float(np.min(gaps)):.2f} m", waypoints=waypoints, path=path,
                                   clearance=float(np.min(gaps)), grid_path=points)
            intervals = np.unique(np.clip(np.searchsorted(path.path.waypoint_arc_lengths, failing,
                                                          side="right") - 1, 0, len(kept) - 2))
            inserted = [(kept[k] + kept[k + 1]) // 2 for k in intervals if kept[k + 1] - kept[k] >= 2]
            if not inserted:
                break
            kept = sorted(set(kept) | set(inserted))
        worst = int(np.argmin(gaps))
        where = path.path.configurations(s[worst:worst + 1])[0]
        gap = float(gaps[worst])
        how = f"overlaps an obstacle by {-gap:.2f} m" if gap < 0 else f"comes within {gap:.2f} m of an obstacle"
        return PlannedPath(PlanOutcome.NO_SMOOTH_PATH,
                           f"the chair's footprint along the spline {how} at ({where[0]:.2f}, "
                           f"{where[1]:.2f}) heading {math.degrees(where[2]):.0f}°; the margin is "
                           f"{self.margin:.2f} m", grid_path=points)
