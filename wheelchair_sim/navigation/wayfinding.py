"""The way to where the human is going: an SE(2) plan to the intended destination, as the
sequencer's reference, labelled with the maneuver it is and how sure the team is of it.

Given the intent (:mod:`~wheelchair_sim.navigation.intent`: the candidate destinations and
their beliefs), the most probable destination that a plan reaches is planned for with the
footprint-aware Hybrid A* (:mod:`~wheelchair_sim.navigation.hybrid_astar`); failing that the
next, up to ``tries``. The plan's first forward stretch becomes the way-points of the DL's own
B-spline (:meth:`Wayfinder._spline`: pruned by line of sight, evenly spaced, the spline checked
with the footprint; the planner's own
:func:`~wheelchair_sim.navigation.hybrid_astar.forward_waypoints` gives fewer way-points, which
the quintic spline overshoots between on open floor, but finds a spline in some tight places
where this does not: ``docs/navigator.md``); a destination whose plan starts backwards is reported, not driven (the
human backs out: the sequencer tracks forward paths). Its **maneuver**: APPROACH_OBSTACLE to a
dock, PASS_DOOR through a marked doorway, else AVOID_LEFT or AVOID_RIGHT by the side on which
it leaves the human's straight line, FREE_DRIVE where it keeps to it. Its **confidence**: the
belief of every candidate the plan serves (a place whose cost-to-go falls along the plan's
first metres by at least ``serve_ratio`` of the way driven; an opening the plan leads
through), so a plan that goes where most of the
likely destinations lie is trusted most (``docs/navigator.md``).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pydantic

from ..config import StrictConfig
from ..plant.world import Doorway
from .footprint import Footprint, clearance as footprint_gap
from .hybrid_astar import HybridAStarPlanner
from .intent import Destination, Intent, IntentEstimator
from .recognition import Maneuver
from .waypoints import SpotTurn, WaypointPath


class WayfindingConfig(StrictConfig):
    """How the way to the destination is laid (lengths in m)."""

    tries: pydantic.conint(ge=1, le=10) = pydantic.Field(
        3, description="destinations tried, most probable first, before there is no way")
    serve_length: pydantic.PositiveFloat = pydantic.Field(
        2.0, description="m of the plan's start that must serve a destination")
    serve_ratio: pydantic.confloat(gt=0.0, le=1.0) = pydantic.Field(
        0.7, description="share of that way its cost-to-go must fall by")
    door_near: pydantic.PositiveFloat = pydantic.Field(
        0.5, description="m: a plan passing this close to a marked doorway's centre passes the door")
    prune_clearance: pydantic.PositiveFloat = pydantic.Field(
        0.9, description="m: a shortcut keeps the plan's own gap to obstacles, up to this (the planner's preferred clearance: what the plan chose to keep, the spline keeps)")
    berth_give: pydantic.confloat(ge=0.0) = pydantic.Field(
        0.1, description="m of the berth its path was laid with (up to prune_clearance) that the "
                         "rest of a way may lose as the map changes before it is laid afresh (a "
                         "sensed obstacle seen whole as the chair comes by)")
    prune_give: pydantic.confloat(ge=0.0) = pydantic.Field(
        0.05, description="m a shortcut may come closer than the plan did")
    prune_share: pydantic.confloat(ge=0.0, lt=1.0) = pydantic.Field(
        0.25, description="share of the plan's gap a spline that cannot follow the plan closer "
                          "may give away where that is more than prune_give (a wide berth "
                          "narrowed a little), never below the planner's margin")
    straighten: pydantic.confloat(ge=0.0) = pydantic.Field(
        0.04, description="m: where the plan drives straight in a narrow place, way-points that "
                          "stray no more than this from the line between their neighbours are "
                          "dropped (the search's wiggles), where the spline still keeps the margin")
    waypoint_spacing: pydantic.PositiveFloat = pydantic.Field(
        0.5, description="m between the way-points along the pruned plan's straight pieces")
    slow_radius: pydantic.PositiveFloat = pydantic.Field(
        0.9, description="m: where the way bends tighter near obstacles, the team slows in "
                         "proportion, to a quarter of the human's pace at the least (Nav2's "
                         "regulated pure pursuit, its default radius)")
    slow_near: pydantic.PositiveFloat = pydantic.Field(
        1.0, description="m: a bend is slowed for only where the footprint passes this close to "
                         "an obstacle (on an open floor the human's pace stands)")
    narrow: pydantic.PositiveFloat = pydantic.Field(
        0.3, description="m: a narrow place, where the footprint passes this close to an "
                         "obstacle: only there is the way straightened")
    spot_turn: pydantic.PositiveFloat = pydantic.Field(
        0.15, description="rad: a plan that starts by turning on the spot this much or more "
                          "turns so first (less: its forward path starts along the turned heading)")
    spot_turn_rate: pydantic.PositiveFloat = pydantic.Field(
        0.8, description="rad/s of a turn on the spot at a full push (in proportion below)")
    line_tolerance: pydantic.confloat(ge=0.0) = pydantic.Field(
        0.5, description="m off the chair's line ahead within which a goal is arrived at along "
                         "the line (the human pushes on along it past the goal)")
    straight_tolerance: pydantic.PositiveFloat = pydantic.Field(
        0.15, description="m off the human's straight line a plan may stray and still keep to it")


@dataclass(frozen=True)
class Way:
    """A plan laid: the ``destination``, the sequencer's ``path`` (its first forward stretch)
    and the ``turn`` on the spot before it (None: none), the full SE(2) ``poses`` (K, 3), its
    ``maneuver`` and ``confidence``, its least footprint ``clearance`` (m), whether it ends at
    the destination (else a reverse stretch or a turn follows, to be planned for when the
    chair gets there) and whether what follows is a turn on the spot (``turns_after``: the
    path is then driven to its end, where the turn must start)."""

    destination: Destination
    path: WaypointPath
    poses: np.ndarray
    maneuver: Maneuver
    confidence: float
    clearance: float
    complete: bool
    turn: SpotTurn | None = None
    turns_after: bool = False
    berth: float = 0.0  # m: the least footprint gap along ``path`` when laid, up to prune_clearance


_ARRIVE_LEADS = (1.0, 0.4)  # m before its end: the plan's poses a spline that must arrive at its heading keeps
_SERVE_LEAST = 0.5  # m: the least way a place served must be come nearer over
_FOLLOW_SPACING = 0.1  # m between the plan's poses a spline that must follow it goes through
_FOLLOW_WINDOW = 0.5  # m of the plan either side of where a spline failed that it follows so


class Wayfinder:
    """Lays the way to the intended destination (see the module)."""

    def __init__(self, planner: HybridAStarPlanner, intent: IntentEstimator,
                 config: WayfindingConfig | None = None, doorways: tuple[Doorway, ...] = ()) -> None:
        self.planner, self.intent = planner, intent
        self.config = config or WayfindingConfig()
        self.doorways = tuple(doorways)
        self.footprint: Footprint = planner.footprint

    def lay(self, pose: np.ndarray, intent: Intent, rolling: float = 0.0) -> tuple[Way | None, list[str]]:
        """The way for the chair at ``pose`` to the most probable destination it reaches, and
        why the more probable ones were not taken (one line each). ``rolling``: m the chair
        rolls on before it could stand (a way that starts by turning on the spot or backing is
        laid from where it stands, braked, if the roll there is clear)."""
        ranked = sorted((pair for pair in intent.beliefs if pair[0].kind != "line"),
                        key=lambda pair: -pair[1])
        failures = []
        for destination, _ in ranked[:self.config.tries]:
            way, problem = self._plan(pose, destination, intent, rolling)
            if way is not None:
                return way, failures
            failures.append(f"{destination.name}: {problem}")
        if not ranked:
            failures.append("no destination: the map shows no way on and no goal is given")
        return None, failures

    def still_clear(self, way: Way, progress: float) -> bool:
        """Whether the rest of ``way``'s path (from ``progress`` m on) keeps, on the grid as it
        stands now, the berth it was laid with less ``berth_give`` (and the planner's margin):
        an obstacle sensed only in part when the way was laid, and seen whole as the chair
        comes by, has the way laid afresh round all of it."""
        margin = min(self.planner.config.margin, way.clearance)  # a way out of a tight start keeps less
        needed = max(margin, way.berth - self.config.berth_give)
        return self._least_gap(way.path, progress, needed) >= needed

    # --- one destination ----------------------------------------------------------------

    def _plan(self, pose: np.ndarray, destination: Destination, intent: Intent,
              rolling: float = 0.0) -> tuple[Way | None, str]:
        heading = destination.heading
        if heading is None and destination.kind in ("goal", "route") and self._on_line(pose, destination):
            # a goal ahead on the chair's line is arrived at along it: the human, pushing on
            # past it, drives on along his line, not at the angle the way round left him at
            plan = self.planner.plan(pose, destination.position, float(pose[2]))
            if plan.found:
                heading = float(pose[2])
            else:
                plan = self.planner.plan(pose, destination.position, None)
        else:
            plan = self.planner.plan(pose, destination.position, heading)
        if not plan.found:
            return None, plan.message
        runs = plan.stretches()
        if rolling > 0.0 and runs and runs[0][0] != 1:
            # it starts with a turn on the spot or backing, which the rolling chair would have
            # passed by the time it stands: the way from where it can stand, if the roll is clear
            stand = self._stand(pose, rolling)
            if stand is not None:
                again = self.planner.plan(stand, destination.position, destination.heading)
                after = again.stretches() if again.found else []
                if after and after[0][0] >= 0:
                    plan, runs = again, after  # (one that backs from there too: the first)
        turn = None
        if runs and runs[0][0] == 0:
            turned = _turned(runs[0][1][:, 2])
            if abs(turned) >= self.config.spot_turn:
                end = runs[0][1][-1]
                turn = SpotTurn(end[:2], float(end[2]), self.config.spot_turn_rate,
                                self.planner.config.nominal_pace)
        stretches = [(direction, poses) for direction, poses in runs if direction != 0]
        if not stretches:
            return None, "already there"
        direction, poses = stretches[0]
        if direction < 0:
            return None, ("it is reachable backwards only: back out first (the plan starts with "
                          f"{np.sum(np.hypot(*np.diff(poses[:, :2], axis=0).T)):.1f} m in reverse)")
        # (a way that ends at a heading arrives at it: the spline keeps the plan's last metre)
        path = self._spline(poses, arrive=heading is not None and len(stretches) == 1)
        if path is None:
            return None, "no smooth path along the plan keeps the margin"
        index = next(k for k, run in enumerate(runs) if run[1] is poses)
        turns_after = index + 1 < len(runs) and runs[index + 1][0] == 0
        complete = len(stretches) == 1
        return Way(destination, path, plan.poses, self._maneuver(pose, destination, path),
                   self._confidence(destination, plan.poses, intent), float(plan.clearance), complete,
                   turn, turns_after, self._berth(path)), ""

    def _berth(self, path: WaypointPath) -> float:
        """The least footprint gap (m) along ``path`` on the grid, up to ``prune_clearance``."""
        cap = self.config.prune_clearance
        least = self._least_gap(path, 0.0, cap)
        return 0.0 if math.isinf(least) else min(cap, least)

    def _least_gap(self, path: WaypointPath, progress: float, needed: float) -> float:
        """The least footprint gap (m) along ``path`` from ``progress`` m on, every grid cell,
        exact up to ``needed`` (inf on an empty stretch)."""
        s = np.arange(progress, path.path.length, self.planner.grid.resolution)
        if s.size == 0:
            return math.inf
        gaps = footprint_gap(self.planner.grid, path.path.configurations(s), 0.0, self.footprint, needed=needed)
        return float(np.min(gaps))

    def _on_line(self, pose: np.ndarray, destination: Destination) -> bool:
        """Whether ``destination`` lies ahead on the chair's line (within ``line_tolerance``)."""
        dx, dy = destination.position[0] - pose[0], destination.position[1] - pose[1]
        c, s = math.cos(pose[2]), math.sin(pose[2])
        return dx * c + dy * s > 0.0 and abs(-dx * s + dy * c) <= self.config.line_tolerance

    def _stand(self, pose: np.ndarray, rolling: float) -> np.ndarray | None:
        """Where the chair at ``pose``, braked now, stands ``rolling`` m on along its heading,
        if the footprint keeps the planner's margin (or no less than it keeps now) on the way."""
        count = max(2, int(math.ceil(rolling / self.planner.config.sweep_step)) + 1)
        s = np.linspace(0.0, rolling, count)
        roll = np.column_stack([pose[0] + s * math.cos(pose[2]), pose[1] + s * math.sin(pose[2]),
                                np.full(count, float(pose[2]))])
        margin = self.planner.config.margin
        gaps = footprint_gap(self.planner.grid, roll, 0.0, self.footprint, needed=margin)
        return roll[-1] if np.min(gaps[1:]) >= min(margin, gaps[0]) else None

    def _spline(self, poses: np.ndarray, arrive: bool = False) -> WaypointPath | None:
        """The DL's B-spline along a forward stretch of the plan: its poses pruned by line of
        sight (from each way-point, the farthest later pose the straight way to which keeps the
        footprint as clear as the plan kept it there, up to ``prune_clearance``: the spline
        straightens the search's wiggles and never comes closer to anything than the plan
        did), way-points every ``waypoint_spacing`` m along the straight pieces between, then
        the spline checked with the footprint every grid cell, the plan's own poses inserted
        where it comes closer than the plan nearby does (less ``prune_give``, at least the
        planner's margin)."""
        grid, margin = self.planner.grid, self.planner.config.margin
        keep = np.concatenate([[True], np.hypot(*np.diff(poses[:, :2], axis=0).T) > 1e-6])
        poses = poses[keep]
        if len(poses) < 2:
            return None
        c = self.config
        plan_gaps = np.minimum(footprint_gap(grid, poses, 0.0, self.footprint, needed=c.prune_clearance),
                               c.prune_clearance)
        kept = self._prune(poses, plan_gaps)
        if arrive:
            arc = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(poses[:, :2], axis=0).T))])
            leads = {int(np.searchsorted(arc, arc[-1] - lead)) for lead in _ARRIVE_LEADS}
            kept = sorted(set(kept) | {k for k in leads if 0 < k < len(poses) - 1})

        def checked(vertices, share=0.0, densify=True):
            """The spline through ``vertices`` (densified), and the plan's poses it comes too
            close to: as clear as the plan is nearby, less the give or this ``share`` of the
            plan's gap if more, never less than the margin."""
            path = WaypointPath(self._densify(vertices) if densify else vertices, start_heading=float(poses[0, 2]))
            samples = path.path.configurations(np.arange(0.0, path.path.length, grid.resolution))
            nearest = np.argmin(np.hypot(samples[:, None, 0] - poses[None, :, 0],
                                         samples[:, None, 1] - poses[None, :, 1]), axis=1)
            plan_gap = plan_gaps[nearest]
            # (where the plan keeps less than the margin, on its way out of a tight start, as
            # much as it keeps)
            needed = np.maximum(plan_gap - np.maximum(c.prune_give, share * plan_gap), np.minimum(margin, plan_gap))
            gaps = footprint_gap(grid, samples, 0.0, self.footprint, needed=float(np.max(needed)))
            return path, nearest[gaps < needed]

        share = 0.0
        for _ in range(30):
            path, failing = checked(poses[kept, :2], share)
            if not failing.size:
                # the way-points the check put in carry the search's centimetre wiggles, which
                # the spline turns into heading swings: straightened where it still passes
                straight = self._straightened(poses, kept, plan_gaps)
                if len(straight) < len(kept):
                    candidate, failing = checked(poses[straight, :2], share)
                    if not failing.size:
                        path = candidate
                return self._regulated(path)
            # the plan's own poses where the spline strays too close become way-points
            fresh = sorted(set(failing.tolist()) - set(kept))
            if not fresh:
                if share > 0.0:
                    break
                # the spline cannot be pinned closer to the plan there (its way-points merge
                # at the spacing): where the plan stays well clear, a share of its gap will do
                share = self.config.prune_share
                continue
            kept = sorted(set(kept) | set(fresh[::max(1, len(fresh) // 8)]))
        # no spline through a few way-points passes (a tight S the search drove, a turn out of
        # a corner): the spline through the plan's own poses, every _FOLLOW_SPACING, follows it
        # where it failed (within _FOLLOW_WINDOW), the pruned way-points elsewhere (the search's
        # centimetre wiggles, followed along a whole corridor, are heading swings the tracker
        # takes up and the chair weaves on); failing that, everywhere
        arc = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(poses[:, :2], axis=0).T))])
        marks = np.unique(np.searchsorted(arc, np.arange(0.0, arc[-1], _FOLLOW_SPACING)))
        dense = np.append(marks[marks < len(poses) - 1], len(poses) - 1)
        if len(dense) < 2:
            return None
        for _ in range(3):
            if not failing.size:
                break
            near = np.min(np.abs(arc[dense][:, None] - arc[failing][None, :]), axis=1) <= _FOLLOW_WINDOW
            local = sorted(set(kept) | set(dense[near].tolist()))
            if len(local) == len(kept):
                break
            kept = local
            path, failing = checked(self._filled(poses[kept, :2]), c.prune_share, densify=False)
            if not failing.size:
                return self._regulated(path)
        path, failing = checked(poses[dense, :2], c.prune_share, densify=False)
        if not failing.size:
            return self._regulated(path)
        return None

    def _regulated(self, path: WaypointPath) -> WaypointPath:
        """``path`` slowed in its bends where the footprint passes within ``slow_near``."""
        c = self.config
        near = footprint_gap(self.planner.grid, path.samples, 0.0, self.footprint, needed=c.slow_near) < c.slow_near
        path.regulate(c.slow_radius, where=near)
        return path

    def _straightened(self, poses: np.ndarray, kept: list[int], gaps: np.ndarray) -> list[int]:
        """``kept`` without the way-points in narrow places (the plan's footprint ``gaps`` below
        ``narrow``) where the plan drives straight (its heading between the neighbours'
        poses changes by less than 0.1 rad) and which lie within ``straighten`` m of the chord
        between the neighbours: the search's wiggles, not a bend."""
        c = self.config
        out = [kept[0]]
        for j in range(1, len(kept) - 1):
            a, k, b = out[-1], kept[j], kept[j + 1]
            if gaps[k] >= c.narrow:
                out.append(k)
                continue
            turned = abs(_turned(poses[a:b + 1, 2]))
            chord = poses[b, :2] - poses[a, :2]
            length = float(np.hypot(*chord))
            off = (abs(chord[0] * (poses[k, 1] - poses[a, 1]) - chord[1] * (poses[k, 0] - poses[a, 0])) / length
                   if length > 1e-9 else math.inf)
            if not (turned < 0.1 and off <= c.straighten):
                out.append(k)
        out.append(kept[-1])
        return out

    def _filled(self, vertices: np.ndarray) -> np.ndarray:
        """``vertices`` with points every ``waypoint_spacing`` m at the most put in along their
        longer pieces, the close ones kept (where :meth:`_densify` would merge them)."""
        spacing = self.config.waypoint_spacing
        points = [vertices[0]]
        for a, b in zip(vertices[:-1], vertices[1:]):
            count = max(1, int(math.ceil(math.dist(a, b) / spacing)))
            points += [a + (b - a) * k / count for k in range(1, count + 1)]
        return np.array(points)

    def _densify(self, vertices: np.ndarray) -> np.ndarray:
        """The polyline through ``vertices`` with points every ``waypoint_spacing`` m at the
        most along its straight pieces: a spline through evenly spaced points follows the
        polyline, where one through far and near points alike overshoots."""
        spacing = self.config.waypoint_spacing
        points = list(self._filled(vertices))
        # no two points much closer than the spacing (a kink): of two, the later stays
        kept = [points[0]]
        for point in points[1:]:
            if math.dist(kept[-1], point) < spacing / 3 and len(kept) > 1:
                kept[-1] = point
            elif math.dist(kept[-1], point) > 1e-6:
                kept.append(point)
        return np.array(kept)

    def _prune(self, poses: np.ndarray, gaps: np.ndarray) -> list[int]:
        """Indices of ``poses`` (their footprint ``gaps``, m, capped) kept as way-points:
        line-of-sight pruning (see :meth:`_spline`)."""
        c, grid = self.config, self.planner.grid
        kept, anchor, last = [0], 0, len(poses) - 1
        step = max(1, len(poses) // 400)  # poses are a few cm apart: try every few
        while anchor < last:
            reach = min(anchor + step, last)
            probe = reach
            while probe < last:
                probe = min(probe + step, last)
                a, b = poses[anchor, :2], poses[probe, :2]
                length = math.dist(a, b)
                heading = math.atan2(b[1] - a[1], b[0] - a[0])
                t = np.linspace(0.0, 1.0, max(2, int(math.ceil(length / 0.1)) + 1))
                line = np.column_stack([a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]), np.full_like(t, heading)])
                needed = float(np.min(gaps[anchor:probe + 1])) - c.prune_give
                if float(np.min(footprint_gap(grid, line, 0.0, self.footprint, needed=needed))) < needed:
                    break
                reach = probe
            kept.append(reach)
            anchor = reach
        return kept

    def _maneuver(self, pose: np.ndarray, destination: Destination, path: WaypointPath) -> Maneuver:
        if destination.kind == "dock":
            return Maneuver.APPROACH_OBSTACLE
        points = path.path.configurations(np.linspace(0.0, path.path.length, 50))
        for door in self.doorways:
            if float(np.min(np.hypot(points[:, 0] - door.x, points[:, 1] - door.y))) <= self.config.door_near:
                return Maneuver.PASS_DOOR
        # the side it leaves the human's straight line on: the largest offset across it
        c, s = math.cos(pose[2]), math.sin(pose[2])
        across = -s * (points[:, 0] - pose[0]) + c * (points[:, 1] - pose[1])
        ahead = c * (points[:, 0] - pose[0]) + s * (points[:, 1] - pose[1])
        across = np.where(ahead > 0.0, across, 0.0)
        widest = float(across[int(np.argmax(np.abs(across)))])
        if abs(widest) <= self.config.straight_tolerance:
            return Maneuver.FREE_DRIVE
        return Maneuver.AVOID_LEFT if widest > 0 else Maneuver.AVOID_RIGHT

    def _confidence(self, destination: Destination, poses: np.ndarray, intent: Intent) -> float:
        """The belief of the destinations the plan (its SE(2) ``poses``) serves: its own, an
        opening it leads through, a place whose cost-to-go falls along its first
        ``serve_length`` m by ``serve_ratio`` of the way at least."""
        c = self.config
        steps = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(poses[:, :2], axis=0).T))])
        within = steps <= c.serve_length
        first, driven = poses[within], steps[within]
        space, served = self.intent.space, 0.0
        for candidate, belief in intent.beliefs:
            if candidate == destination:
                served += belief
            elif candidate.kind == "opening":
                served += belief if self.intent.leads_through(candidate, poses[:, :2]) else 0.0
            elif candidate.kind != "line" and len(first) > 1:
                # up to where the first metres come nearest it (a place they pass by, or reach,
                # serves as well as one they end short of)
                field = self.intent.field(candidate)
                to_go = space.at(field, first[:, 0], first[:, 1])
                if not np.isfinite(to_go[0]):
                    continue
                nearest = int(np.argmin(to_go))  # (off the free ground: inf, never nearest)
                way = max(float(driven[nearest]), _SERVE_LEAST)
                if to_go[0] - to_go[nearest] >= c.serve_ratio * way:
                    served += belief
        return min(1.0, served)


def _turned(headings: np.ndarray) -> float:
    """rad turned along a run of ``headings`` (each step the shorter way, signed)."""
    return float(np.sum(np.remainder(np.diff(headings) + math.pi, 2 * math.pi) - math.pi))
