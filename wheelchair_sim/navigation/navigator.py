"""The navigator: one navigation step as a straight line, intent → plan → goal → authority.

The deliberative layer (paper §2.1) with ``deliberative.navigator: true``
(``docs/navigator.md``); the sequencer, the collision monitor and the execution layer below it
are the same. Every update:

1. **Authority** (:meth:`Navigator.human_path_free`): the path the human's stick alone drives
   (its mean over ``line_window``) is checked with the chair's footprint rectangle along the
   human's line (``intent.line_length`` m). While it keeps ``authority_margin``, the human
   leads: the reference is his own path (or the scenario's route), whatever a planner would
   prefer. Reversing, and driving at a marked dock, are his to lead too.
2. **Intent** (:mod:`~wheelchair_sim.navigation.intent`): the beliefs over the candidate
   destinations (the goal or route's end, the world's docks and doorways, the openings the map
   shows, the human's own line while it is free), from the stick over time.
3. **The plan** (:mod:`~wheelchair_sim.navigation.wayfinding`, over
   :mod:`~wheelchair_sim.navigation.hybrid_astar`): where the human's path is not free, the
   footprint-aware plan to the most probable destination a plan reaches, its maneuver label
   and its confidence (the beliefs of the destinations it serves), which sets ``R_a``. Kept to
   its end; dropped by the human steering hard along a free path, or slowing toward an
   obstacle on purpose; laid afresh when the grid changes under it, when the chair strays from
   it, or when its first stretch is driven, at most once per ``replan_period``; a failed plan
   is not asked again until the chair, the grid or the intent has changed. No plan to any
   plausible destination is STOP: the guard and the collision monitor stop the chair short.
4. **The goal** (unchanged, :class:`~.goal.GoalKeeper`): the plan
   comes to rest at the goal; a release there and a push drive on.
"""
from __future__ import annotations

import math

import numpy as np
from scipy import ndimage

from ..drive.profile import DriveProfile
from .collision_monitor import stopping_distance
from ..plant.chair import DriveGeometry
from ..plant.world import Doorway, World
from .deliberative import DeliberativeConfig, DeliberativeLayer, Detour, Point
from .footprint import Footprint, clearance as footprint_gap
from .hybrid_astar import HybridAStarPlanner
from .intent import IntentEstimator, fixed_destinations, stick_path
from .recognition import Maneuver
from .waypoints import SpotTurn, WaypointPath
from .wayfinding import Wayfinder


class Navigator(DeliberativeLayer):
    """The intent-driven deliberative layer (see the module); built as the detour layer is."""

    def __init__(self, world: World | None, chair: DriveGeometry, settings: DeliberativeConfig,
                 level: float | None = None, route: WaypointPath | None = None,
                 goal: Point | None = None, active: bool = True,
                 profile: DriveProfile | None = None) -> None:
        c = settings
        world = world if world is not None else World()
        self.footprint = Footprint.of(chair)
        self.no_way: str | None = None  # why no plan reaches any destination (STOP), or None
        self._failed_for = None  # (where, grid version, destination) of the last plan that failed
        self._free = False  # the human's own path was free at the last update
        self._path_gap = math.inf  # m: the least footprint gap along it then
        self._path_contact = math.inf  # s at his speed to its first pose short of the margin
        self._curled = False  # whether that path turns (a curl, not a straight push)
        self._not_free_since: float | None = None  # since when his path has not been free
        self._intended_at = -math.inf  # when the intent was last updated (s)
        self._way_on = False  # a way's first stretch was driven and the way goes on: lay the rest
        super().__init__(world, chair, settings, level, route, goal, active)
        self.profile = profile or DriveProfile()
        self.planner = HybridAStarPlanner(self.grid, self.footprint, c.planner, self.profile)
        route_end = tuple(route.path.waypoints[-1]) if route is not None else None
        self.intent = IntentEstimator(self.grid, chair, c.intent,
                                      fixed_destinations(goal, route_end, world.targets, c.intent,
                                                         fits=self.planner.fits_at))
        self.wayfinder = Wayfinder(self.planner, self.intent, c.wayfinding,
                                   tuple(t for t in world.targets if isinstance(t, Doorway)))

    def check_start(self, pose) -> str | None:
        """Whether the chair at ``pose`` overlaps an obstacle (cheap: call on every pose until
        the chair first drives; the estimate may settle out of it)."""
        pose = np.asarray(pose, dtype=float)
        gap = float(footprint_gap(self.grid, pose[None, :3], math.inf, self.footprint)[0])
        self._start_problem = None if gap > 0.0 else (
            f"the chair at ({pose[0]:.2f}, {pose[1]:.2f}) is inside an obstacle (its footprint "
            f"overlaps one by {-gap:.2f} m)")
        return self.problem

    def _reachable(self, start: np.ndarray, goal: np.ndarray) -> str | None:
        """The detour layer's goal check on the intent's coarse free space (the ground the
        chair's width passes), not on the disc-inflated grid."""
        where = f"goal ({goal[0]:.2f}, {goal[1]:.2f})"
        grid, space = self.grid, self.intent.space
        if not grid.contains(*goal):
            return f"{where} is off the map (unknown ground)"
        gi, gj = grid.to_cell(*goal)
        if grid.occupied[gi, gj]:
            return f"{where} is inside an obstacle"
        room, needed = float(grid.clearance(*goal)), self.footprint.half_width
        if room < needed - 2 * grid.resolution * math.sqrt(2):
            return (f"{where} is {room:.2f} m from an obstacle; the chair, {2 * needed:.2f} m wide, "
                    f"cannot stand there")
        if not grid.contains(*start):
            return None  # the chair off its own map: nothing to say of the way
        labels, _ = ndimage.label(space.free, structure=np.ones((3, 3), dtype=bool))
        (ci, cj, _), (ki, kj, _) = space.to_cell(*start), space.to_cell(*goal)
        ours = int(labels[ci, cj])
        if ours == 0:
            # the chair stands close by a wall: its way starts from the free cells beside it
            near = labels[max(ci - 5, 0):ci + 6, max(cj - 5, 0):cj + 6]
            ours = int(near.max())
            if ours == 0:
                return None
        theirs = int(labels[ki, kj]) or int(labels[max(ki - 2, 0):ki + 3, max(kj - 2, 0):kj + 3].max())
        if theirs != ours:
            return (f"{where}: no way from ({start[0]:.2f}, {start[1]:.2f}) is wide enough for the "
                    f"chair ({2 * needed:.2f} m): the goal is walled in")
        return None

    def _decide(self, t: float, pose: np.ndarray, recognition, confidence: float):
        """Authority, intent, the plan, the goal (see the module): the maneuver shown, the
        confidence, the path and the stop."""
        maneuver = recognition.maneuver
        stop = None
        if self.active:
            before, self._free = self._free, (free := self.human_path_free(pose))
            if t - self._intended_at >= self.config.recognition_period - 1e-9 or free != before:
                self.intent.update(t, pose, self._demand, line_free=free)
                self._intended_at = t
            self._steer(t, pose, maneuver, free)
            stop = self._come_in(t, pose) or self._stretch_end()
        detour = self.detour
        if detour is not None:
            return detour.maneuver, detour.confidence, detour.path, stop
        path = self.approach or self.route
        if self.active and self.no_way is not None:
            return Maneuver.STOP, 1.0, path, stop  # no way to any plausible destination
        if maneuver is Maneuver.APPROACH_OBSTACLE:
            return maneuver, confidence, path, stop
        shown = Maneuver.FREE_DRIVE if maneuver is not None else None
        return shown, (self.intent.intent.confidence if self.active else confidence), path, stop

    def _steer(self, t: float, pose: np.ndarray, maneuver: Maneuver | None, free: bool) -> None:
        """Keep, end, drop or (re)lay the plan to the intended destination.

        The human leads while the path their stick alone drives keeps ``authority_margin``
        along the human's line (:meth:`human_path_free`); where it does not, the plan to
        the intended destination leads (:class:`~.wayfinding.Wayfinder`), kept to its end.
        Only the human drops it early: by slowing toward an obstacle on purpose
        (APPROACH_OBSTACLE) when the plan is not to the destination he is going to, or by
        steering at ``override_turn`` or more for ``override_time``
        along a path that is free. It is laid afresh when the grid changes under it, when the
        chair has strayed from it, when the guard has held the chair on it for
        ``held_replan`` s, or when it was only the first stretch of the way; all at most once
        per ``replan_period`` s."""
        c = self.config
        detour = self.detour
        if detour is not None and isinstance(detour.path, SpotTurn):
            self._turn(t, pose, detour, free)
            return
        steering = self._steering_since is not None and t - self._steering_since >= c.override_time
        if detour is not None:
            progress = detour.path.locate(pose[0], pose[1])
            if progress >= detour.rejoin_progress and not self._standing_to_turn(detour, progress):
                # the first stretch driven: the next one, if the way goes on (a turn on the
                # spot or a reverse stretch follows: the human pushing on, his stick straight,
                # means go on along it, not off along the heading the stretch ended at), or
                # if his own path is not free
                self._way_on = _goes_on(detour)
                self._end_detour()
                detour = None
                if (not free or self._way_on) and t - self._last_plan >= c.replan_period:
                    self._lay(t, pose)
                return
            if (maneuver is Maneuver.APPROACH_OBSTACLE and (detour.way is None or detour.way.destination.kind != "dock")
                    and (detour.way is None or detour.way.destination != self.intent.intent.destination)):
                # the human slows toward it on purpose: no way forced. Not a way to where he
                # is going (a stick let go to clear a failsafe slows it as much)
                self.detour = None
                return
            if steering and free:
                self.detour = None  # the human steers where it is free: theirs is the way now
                self.overrides += 1
                self._last_plan = t
                return
            if detour.way is not None:
                detour.confidence = max(detour.confidence, detour.way.confidence)
            strayed = float(np.min(np.hypot(*(detour.path.path.configurations(
                np.array([progress]))[0, :2] - pose[:2])))) > c.stray_distance
            # held by the guard where the plan, as the sequencer drives it from here, closes in:
            # the way on from where the chair stands (a new plan starts at its pose)
            strayed |= self.plan_guard.held_for(t) >= c.held_replan
            if t - self._last_plan >= c.replan_period and (strayed or detour.version != self.grid.version):
                self._last_plan = t
                if not strayed and (detour.way is None or self.wayfinder.still_clear(detour.way, progress)):
                    detour.version = self.grid.version  # what changed is not in its way
                else:
                    self._lay(t, pose)
            return
        if self.approach is not None or self.arrived is not None:
            return  # the way in to the goal is clear: what lies beyond the goal is not in the way
        if free and self._way_on and steering:
            self._way_on = False  # he steers where it is free: his is the way now
        if free and not self._way_on:
            self.no_way = None
            self._not_free_since = None
            return
        if self._not_free_since is None:
            self._not_free_since = t
        if (self._curled and self._path_contact >= c.curl_urgent
                and t - self._not_free_since < c.curl_patience - 1e-9):
            return  # he is turning: his curl is a guess, and what it runs into is not near
        if t - self._last_plan >= c.replan_period and not self._same_as_failed(pose):
            self._last_plan = t
            self._lay(t, pose)

    def _standing_to_turn(self, detour: Detour, progress: float) -> bool:
        """Whether the chair is still coming to rest at the end of a way's path that a turn on
        the spot or a reverse stretch follows (the way on is laid once it stands there: laid
        from a rolling chair, it would start where the chair stands braked, past the spot)."""
        return (_goes_on(detour) and self.velocity[0] > self.config.recognition.still_speed
                and progress < detour.path.path.length - 0.01)

    def _stretch_end(self) -> tuple[float, float] | None:
        """Where the way's path ends when a turn on the spot or a reverse stretch follows it
        (the chair must stand there, not roll on past the one spot the turn fits), else None."""
        detour = self.detour
        if detour is None or not _goes_on(detour) or isinstance(detour.path, SpotTurn):
            return None
        end = detour.path.goal
        return (float(end[0]), float(end[1]))

    def _turn(self, t: float, pose: np.ndarray, detour: Detour, free: bool) -> None:
        """The turn on the spot before a way's path: done, the path leads; the human steering
        along a free path drops it, as a path; the chair pushed off its centre lays afresh."""
        c, turn = self.config, detour.path
        ahead = ((turn.centre[0] - pose[0]) * math.cos(pose[2]) + (turn.centre[1] - pose[1]) * math.sin(pose[2])
                 > 0.01 and self.velocity[0] > c.recognition.still_speed)
        if turn.deviation(pose[0], pose[1]) > 0.01 and not ahead and self._spot_clear(pose, turn):
            # the chair stands off the turn's centre (it rolled on, or was held short; a centre
            # ahead of a rolling chair is where it stands, braked): where it is does as well,
            # the turn from there keeping the planner's margin
            turn = detour.path = SpotTurn(pose[:2], turn.heading, turn.rate, turn.full_pace, turn.tolerance)
        if turn.done(pose[2]):
            start = detour.way.path.path.configurations(np.array([0.0]))[0]
            if (math.dist(start[:2], pose[:2]) <= 0.03
                    and abs(math.remainder(start[2] - pose[2], 2 * math.pi)) <= turn.tolerance):
                self.detour = Detour(detour.maneuver, detour.way.path, None, detour.version,
                                     detour.confidence, detour.rejoin_progress, None, detour.way)
            else:
                self._last_plan = t
                self._lay(t, pose)  # turned elsewhere than planned: the way on from here
            return
        if free and self._steering_since is not None and t - self._steering_since >= c.override_time:
            self.detour = None
            self.overrides += 1
            self._last_plan = t
            return
        if ((turn.deviation(pose[0], pose[1]) > c.stray_distance or self.plan_guard.held_for(t) >= c.held_replan)
                and t - self._last_plan >= c.replan_period):
            self._last_plan = t
            self._lay(t, pose)

    def _spot_clear(self, pose: np.ndarray, turn: SpotTurn) -> bool:
        """Whether turning on the spot at ``pose`` to ``turn``'s heading keeps the footprint
        the planner's margin from the grid's obstacles."""
        left = turn.remaining(pose[2])
        headings = pose[2] + np.linspace(0.0, left, max(2, int(math.ceil(abs(left) / 0.05)) + 1))
        poses = np.column_stack([np.full_like(headings, pose[0]), np.full_like(headings, pose[1]), headings])
        margin = self.planner.config.margin
        return bool(np.min(footprint_gap(self.grid, poses, math.inf, self.footprint, needed=margin)) >= margin)

    def human_path_free(self, pose: np.ndarray) -> bool:
        """Whether the path the stick alone drives from ``pose`` (the mean demand over
        ``line_window``, a tremor averaged out) keeps the footprint ``authority_margin`` m
        from the grid's obstacles along the human's line (``intent.line_length`` m; off the
        map: nothing known)."""
        c = self.config
        self._path_gap, self._path_contact, self._curled = math.inf, math.inf, False
        v, omega = self.recognizer.intent(c.line_window)
        if v < c.recognition.still_speed:
            # standing, turning on the spot or reversing: the human's to lead (a plan drives
            # forward), the collision monitor his guard
            return True
        if abs(omega) < c.straight_turn:
            omega = 0.0
        path = stick_path(pose, v, omega, c.intent.line_length, self.grid.resolution * 2)
        if self._docking(path) or self._docking_intended(pose):
            return True  # at a marked dock: the human docks, the guard keeps dock_margin
        gaps = footprint_gap(self.grid, path, math.inf, self.footprint, needed=c.guard_margin)
        self._path_gap = float(np.min(gaps))
        short = np.flatnonzero(gaps < c.authority_margin)
        if short.size:
            # its poses are evenly spaced along its length
            self._path_contact = c.intent.line_length * short[0] / (len(path) - 1) / v
        self._curled = omega != 0.0
        return self._path_gap >= c.authority_margin

    def _docking(self, path: np.ndarray) -> bool:
        """Whether the stick's path runs to a marked dock (within the recognizer's
        ``dock_radius`` of its place): docking and avoiding look alike until the human slows."""
        radius = self.config.recognition.dock_radius
        return any(float(np.min(np.hypot(path[:, 0] - d.x, path[:, 1] - d.y))) <= radius
                   for d in self.recognizer.docks)

    def _docking_intended(self, pose: np.ndarray) -> bool:
        """Whether the human is most probably going to a marked dock that lies ahead within
        the human's line (``intent.line_length``, ±60° of the heading): docking is his to
        drive (no way is forced on him), however his stick curves in to it."""
        intent = self.intent.intent
        dock = intent.destination
        if dock is None or dock.kind != "dock" or intent.confidence < 0.5:
            return False
        dx, dy = dock.position[0] - pose[0], dock.position[1] - pose[1]
        bearing = abs(math.remainder(math.atan2(dy, dx) - pose[2], 2 * math.pi))
        return math.hypot(dx, dy) <= self.config.intent.line_length and bearing <= math.pi / 3

    def _lay(self, t: float, pose: np.ndarray) -> None:
        """Lay the plan to the intended destination (or the next that a plan reaches): from a
        chair rolling forward, a way that drives on as far as it takes to stop before it
        turns on the spot or backs (a spot turn laid behind a rolling chair is one it has
        passed when it stands)."""
        v = self.velocity[0]
        p = self.profile
        rolling = stopping_distance(v, p.deceleration, p.jerk) if v > self.config.recognition.still_speed else 0.0
        way, failures = self.wayfinder.lay(pose, self.intent.intent, rolling)
        self.plans += 1
        self._way_on = False
        for message in failures:
            self._failed(t, message)
        if way is None:
            self.detour = None
            self.no_way = "; ".join(failures) or "no way"
            self._failed_for = (pose[:2].copy(), self.grid.version, self._intended(), rolling > 0.0)
            return
        self.no_way, self._failed_for = None, None
        path = way.path
        self.detour = Detour(way.maneuver, way.turn if way.turn is not None else path, None,
                             self.grid.version, way.confidence,
                             path.path.length - (0.1 if way.complete or way.turns_after else 0.5), None, way)
        self.detours.append((round(t, 3), way.maneuver, path))

    def _intended(self):
        intent = self.intent.intent
        return intent.destination.name if intent.destination is not None else None

    def _same_as_failed(self, pose: np.ndarray) -> bool:
        """Whether a plan would be asked for what the last, failed, one was: the chair within
        ``stray_distance`` of where it was, the grid and the intended destination the same
        (the search is deterministic: it would fail again, at the same cost)."""
        failed = self._failed_for
        rolling = self.velocity[0] > self.config.recognition.still_speed
        return (failed is not None and math.dist(failed[0], pose[:2]) < self.config.stray_distance
                and failed[1] == self.grid.version and failed[2] == self._intended()
                and failed[3] == rolling)

    def _clear(self, path: WaypointPath) -> bool:
        """Whether ``path`` keeps the footprint the planner's margin from the grid's obstacles."""
        s = np.arange(0.0, path.path.length, self.grid.resolution)
        margin = self.planner.config.margin
        gaps = footprint_gap(self.grid, path.path.configurations(s), math.inf, self.footprint, needed=margin)
        return bool(np.min(gaps) >= margin)

    def _guard(self, maneuver: Maneuver | None) -> float | None:
        """The guard's margin (m): ``dock_margin`` while the human docks, ``door_margin``
        through a doorway, and no more than the plan in force keeps itself (its least gap, less
        a little: the planner has checked it), what the human's own path keeps while he leads
        on it (at least ``authority_margin``), else ``guard_margin``."""
        if not self.active:
            return None
        if maneuver is Maneuver.APPROACH_OBSTACLE:
            return self.config.dock_margin
        if maneuver is Maneuver.PASS_DOOR:
            return self.config.door_margin
        way = self.detour.way if self.detour is not None else None
        if way is not None and isinstance(self.detour.path, SpotTurn):
            # turning on the spot where the turn keeps the planner's margin (it was checked)
            return max(self.config.door_margin, self.planner.config.margin)
        if way is not None:
            return min(self.config.guard_margin, max(self.config.door_margin, 0.8 * way.clearance))
        if self._free and self.no_way is None:
            # the human leads on a path that keeps authority_margin: the guard keeps what the
            # path keeps (less a little), up to guard_margin
            return min(self.config.guard_margin, max(self.config.authority_margin, self._path_gap - 0.03))
        return self.config.guard_margin


def _goes_on(detour: Detour) -> bool:
    """Whether ``detour`` is a way's first stretch that the way goes on from (a turn on the
    spot or a reverse stretch follows it)."""
    return detour.way is not None and not detour.way.complete
