"""The deliberative layer (paper §2.1): what the human is doing, the way round, and how sure.

Once per sequencer period (the recognition every ``recognition_period``: the recursive estimate
is tempered by the time between updates, so its rate changes its cost, not its answer) the
layer reads the human's demand (``hear``: body-frame ``v``, ``ω``
through the drive profile, every execution step) and the chair's pose, and decides three things
the sequencer needs (:class:`Decision`):

1. **The maneuver** and the confidence in it, from the recursive Bayesian recognizer
   (:mod:`~wheelchair_sim.navigation.recognition`). It looks along the *human's line*: the
   route the scenario says the human intends (its way-points, optional), or else the path the
   human's demand alone would drive (constant turn rate and speed from the chair's pose).
   Its collision look-ahead follows the front of the chair's footprint (the front disc's
   centre), whose clearance is the grid's less the disc radius and the margin (off the map:
   nothing known, so nothing in the way).
2. **The way-points.** On AVOID_LEFT or AVOID_RIGHT the layer lays a detour: a plan
   (:mod:`~wheelchair_sim.navigation.planner`, A* with a clearance cost on the inflated grid,
   checked with the footprint along the B-spline) from the chair to a **sub-goal on the
   human's line beyond the obstacle**, ``rejoin_after`` m past where the line is free again,
   then ``rejoin_run`` m straight on along the line (so the detour ends on the line's
   heading, at the run's end, with the chair settled on the line). Blocked stretches closer
   together than that are passed in one detour. The side is the maneuver's: the plan passes
   through a point beside the first blocked stretch of the line, on that side, clear of the
   inflation by ``via_slack``. On PASS_DOOR through a marked doorway the way is a passage, not
   a search: square to the door ``door_approach`` m before it, through its centre,
   ``door_exit`` m on, checked with the footprint against ``door_margin`` (a doorway too
   narrow for that is noted, not forced). The detour is kept to its end, then the layer
   follows the human (or the route) again: once the chair has left the line, the
   recognizer's view from the chair's new heading is the detour's doing, not the human's, so
   only the human drops a detour early: by slowing toward the obstacle on purpose
   (APPROACH_OBSTACLE), or by steering at ``override_turn`` or more for ``override_time`` (their
   line is then a new one; a new detour, if the recognizer calls for one, starts from it). It is
   replanned when the grid changes (its ``version``) under it (the rest of the detour no
   longer keeps ``margin`` from the grid as it is now); a failed plan is retried; both at most
   once per ``replan_period`` s. FREE_DRIVE, APPROACH_OBSTACLE and STOP lay no detour: the
   reference is the human's own path (or the route), so in free driving the team goes where
   the human alone would (``U = B_h U_h``, whatever ``R_a``).
3. **``R_a``**: the shared mode's level comes from the confidence through the configured
   monotone curve (:class:`~wheelchair_sim.navigation.authority.ConfidenceCurve`, documented in
   ``docs/shared_control.md``): while a detour is driven, the highest confidence the
   recognizer gave its maneuver since it was laid (its later view from the detour's heading
   is the detour's doing; the way back to the line is not handed to the human half way), else
   the recognizer's; for AVOID_LEFT and AVOID_RIGHT the belief in both (the human means to get
   round; which side is the layer's choice). The presets ``autonomous`` and ``manual``, and an
   explicit ``r_a``, are fixed levels. The confidence falls no faster than ``confidence_fall``
   per second (it rises at once): the ANM hands the chair back to the human over seconds, so
   a belief that flickers for a recognition or two does not swing ``R_a`` from one end to the
   other (a chair whose human turns into a wall swung ±0.8 rad for ten seconds so). Confidences are rounded to ``confidence_step`` so the
   sequencer's gains are computed for a few levels only.

**The guard** (:mod:`~wheelchair_sim.navigation.guard`, every mode but manual) cuts the
sequencer's plan short of obstacles and of movers' ways. This is what stops the chair short of a wall across the corridor (STOP). It keeps only
``dock_margin`` while the human approaches on purpose (APPROACH_OBSTACLE), so docking at a
table is not refused (also when the creeping chair is then judged STOP: the approach holds
until another maneuver), and ``door_margin`` while passing a doorway. A marked dock on the
human's line defers a detour until the time to collision is below ``dock_commit_time``: at
cruising speed toward a table, avoiding and docking look alike until the human slows (the
failure Qiang et al. report is a chair that swerves from the table its user docks at).

**The goal** (the scenario's ``goal``, else its route's end; every mode but manual; held by a
:class:`~wheelchair_sim.navigation.goal.GoalKeeper`, :mod:`~wheelchair_sim.navigation.goal`): within
``goal_approach`` of it, with no detour in force, a human whose line (the route, or the path
their demand drives) passes within ``goal_radius`` of the goal is coming in to it. Without a
route the layer lays the **way in** (:attr:`DeliberativeLayer.approach`: a B-spline from the
chair, along its heading, to the goal, if its footprint keeps ``margin``; no new detour is laid
while it is driven: what lies beyond the goal is not in the way), and the decision's ``stop`` is
the goal: the plan is held where it passes the goal and the execution layer brakes to it
(:meth:`~wheelchair_sim.navigation.goal.GoalKeeper.rest`), so the chair stands at the goal whatever the stick
does. Within ``goal_radius`` the chair has **arrived** (:attr:`DeliberativeLayer.arrived`);
once the stick is let go there, the next push counts the goal as reached (:attr:`reached`)
and drops it: the human drives on, as after a failsafe (neutral, then push). Steering away
(``override_turn`` for ``override_time``) before that drops the way in, as it drops a detour.

**Problems** (:attr:`DeliberativeLayer.problem`, a one-line message): until the chair first
drives, every pose is checked (a footprint inside an obstacle), and at the first pose, if the
scenario names a ``goal``, the layer plans to it once: a goal inside an obstacle, or no way to
it, is a problem too. The navigation node holds the chair while there is one (failsafe cause ``NO_PATH``).

Obstacle knowledge is one :class:`~wheelchair_sim.navigation.occupancy.OccupancyGrid`, built
from the world's map and inflated for the chair's footprint (``discs`` discs along its centre
line) plus ``margin``; range sensors may write the same grid.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pydantic
from scipy import ndimage

from ..config import ConfigError, StrictConfig
from ..plant.chair import DriveGeometry
from ..plant.world import Obstacle, World
from .occupancy import DEFAULT_RESOLUTION, OccupancyGrid, inflation_for, obstacle_bounds
from .hybrid_astar import HybridAStarConfig
from .intent import IntentConfig
from .planner import DEFAULT_MARGIN, WaypointPlanner, footprint_clearance
from .recognition import ManeuverRecognizer, Maneuver, RecognitionConfig, ctrv_path
from .wayfinding import WayfindingConfig
from .authority import Authority, ConfidenceCurve
from .tracks import TrackerConfig
from .goal import GoalKeeper
from .guard import Guard
from .waypoints import WaypointPath

Point = tuple[float, float]
_DETOURS = (Maneuver.AVOID_LEFT, Maneuver.AVOID_RIGHT, Maneuver.PASS_DOOR)
_SIDE = {Maneuver.AVOID_LEFT: 1.0, Maneuver.AVOID_RIGHT: -1.0, Maneuver.PASS_DOOR: 0.0}
MAX_MAP_CELLS = 4e7  # the largest map the layer builds (a square of 316 m at 5 cm; 160 MB a layer)


class LayerRecognition(RecognitionConfig):
    """The recognizer's settings as the layer runs it: its own defaults where these do not
    differ (a scenario that sets one of its fields keeps the others as here, not as the
    recognizer alone has them)."""

    horizon: pydantic.PositiveFloat = pydantic.Field(6.0, description="s the human-only path is rolled out")
    threat_time: pydantic.PositiveFloat = pydantic.Field(
        4.5, description="s to collision at which a threat is even odds")
    threat_spread: pydantic.PositiveFloat = pydantic.Field(0.75, description="s, softness of the threat")


class LayerPlanner(HybridAStarConfig):
    """The SE(2) planner's settings as the navigator runs it (likewise)."""

    preferred_clearance: pydantic.PositiveFloat = pydantic.Field(
        0.9, description="m of gap beyond which the soft clearance cost is nil (on open floor "
                         "the way keeps this where it can)")
    max_expansions: pydantic.conint(ge=1) = pydantic.Field(
        4000, description="nodes a plan in the loop expands at most, its budget")
    reverse_penalty: pydantic.confloat(ge=1.0) = pydantic.Field(
        10.0, description="cost factor on the length driven backwards: a human pushing forward "
                          "does not back, so a way forward is worth a long way round")
    direction_change_penalty: pydantic.confloat(ge=0.0) = pydantic.Field(
        3.0, description="m of cost for each change between forward and reverse")


class DeliberativeConfig(StrictConfig):
    """The deliberative layer's settings (lengths in m, times in s)."""

    obstacles: str = pydantic.Field(
        "map", pattern="^(map|sensed|both|none)$",
        description="map: the world's mapped obstacles; sensed: what the range sensors see; "
                    "both; none: knows of none")
    stale: tuple[Obstacle, ...] = pydantic.Field(
        (), description="obstacles on the chair's map that the world no longer has (a stale map)")
    navigator: bool = pydantic.Field(
        False, description="the intent-driven navigation (navigation/navigator.py, "
                           "docs/navigator.md): where the human is going, the footprint plan "
                           "there, the human leading while his own path is free; false: the "
                           "detour layer of this module")
    resolution: pydantic.PositiveFloat | None = pydantic.Field(
        None, description="m per grid cell; default 0.05, or 0.025 with the navigator (a 0.85 m "
                          "doorway needs it: docs/planner.md)")
    discs: pydantic.conint(ge=1, le=15) = pydantic.Field(3, description="discs covering the footprint")
    padding: pydantic.PositiveFloat = pydantic.Field(
        6.0, description="m of floor the map covers round the obstacles, the start and the goal")
    margin: pydantic.confloat(ge=0.0) = pydantic.Field(
        DEFAULT_MARGIN, description="m a detour keeps between the footprint and any obstacle")
    guard_margin: pydantic.confloat(ge=0.0) = pydantic.Field(
        0.2, description="m within which the plan is cut (the chair stops short)")
    dock_margin: pydantic.confloat(ge=0.0) = pydantic.Field(
        0.05, description="m the guard keeps while the human approaches an obstacle on purpose")
    dock_commit_time: pydantic.PositiveFloat = pydantic.Field(
        1.0, description="s to collision before a detour is laid when a marked dock lies on the "
                         "human's line (the human may be about to slow down to it)")
    door_margin: pydantic.confloat(ge=0.0) = pydantic.Field(
        0.03, description="m kept from the jambs while passing a doorway (path and guard)")
    door_approach: pydantic.PositiveFloat = pydantic.Field(
        1.2, description="m before a doorway where the chair is square to it")
    door_exit: pydantic.PositiveFloat = pydantic.Field(1.5, description="m beyond it the passage ends")
    rejoin_after: pydantic.PositiveFloat = pydantic.Field(
        2.5, description="m past the blocked stretch of the human's line where a detour rejoins it")
    rejoin_run: pydantic.PositiveFloat = pydantic.Field(
        2.0, description="m the detour then runs along the line, to settle on it")
    via_slack: pydantic.PositiveFloat = pydantic.Field(
        0.1, description="m beyond the inflation the point that fixes a detour's side keeps")
    line_length: pydantic.PositiveFloat = pydantic.Field(
        20.0, description="m of the human's line searched for the way back")
    replan_period: pydantic.PositiveFloat = pydantic.Field(1.0, description="s between plans at the most")
    override_turn: pydantic.PositiveFloat = pydantic.Field(
        0.5, description="rad/s the human steers at to take the chair back from a detour")
    override_time: pydantic.PositiveFloat = pydantic.Field(0.5, description="s of such steering it takes")
    recognition_period: pydantic.PositiveFloat = pydantic.Field(
        0.2, description="s between recognitions (its estimate does not depend on the rate)")
    confidence_fall: pydantic.PositiveFloat = pydantic.Field(
        0.5, description="per s: the fastest the confidence that sets R_a falls (it rises at "
                         "once): the ANM hands the chair back over seconds, not in one "
                         "recognition, so a belief that flickers cannot swing the chair")
    confidence_step: pydantic.confloat(gt=0.0, le=0.5) = pydantic.Field(
        0.05, description="confidences are rounded to this for R_a")
    recognition: LayerRecognition = pydantic.Field(
        LayerRecognition(), description="the recognizer, looking far enough ahead for a detour "
                                        "at walking pace")
    confidence: ConfidenceCurve = ConfidenceCurve()
    tracks: TrackerConfig = pydantic.Field(
        TrackerConfig(), description="the movers tracked from the lidar (obstacles sensed or both)")
    mover_horizon: pydantic.PositiveFloat = pydantic.Field(
        3.0, description="s of a mover's way ahead (constant velocity) that the guard keeps the "
                         "chair out of")
    line_window: pydantic.PositiveFloat = pydantic.Field(
        0.3, description="s of stick demand whose mean lays the human's line (a hand's tremor, "
                         "4-12 Hz, averages out; a turn the human ends is out of it 0.3 s later)")
    straight_turn: pydantic.confloat(ge=0.0) = pydantic.Field(
        0.05, description="rad/s: a mean demanded turn below this lays the human's line straight")
    goal_approach: pydantic.PositiveFloat = pydantic.Field(
        3.0, description="m from the goal where the layer lays the way in to it and the plan comes "
                         "to rest there (beyond the braking distance from top speed on the "
                         "execution layer's curve, 1.3 m at the default profile)")
    goal_radius: pydantic.PositiveFloat = pydantic.Field(
        0.3, description="m: the goal region. A human whose line passes this close to the goal "
                         "is heading for it; a chair this close has arrived (a release there, "
                         "then a push, drives on)")
    intent: IntentConfig = pydantic.Field(
        IntentConfig(), description="navigator: where the human is going, the destinations' beliefs")
    planner: LayerPlanner = pydantic.Field(
        LayerPlanner(),
        description="navigator: the footprint-aware SE(2) planner (Hybrid A*); on open floor it "
                    "keeps 0.9 m where it can (the paper's detour passes its obstacle at 0.6 m "
                    "and more); a plan in the loop expands at most 4000 nodes, its budget")
    wayfinding: WayfindingConfig = pydantic.Field(
        WayfindingConfig(), description="navigator: how the way to the destination is laid")
    authority_margin: pydantic.confloat(ge=0.0) = pydantic.Field(
        0.05, description="navigator: m the footprint keeps along the human's own path for him "
                          "to lead")
    curl_patience: pydantic.confloat(ge=0.0) = pydantic.Field(
        0.6, description="navigator: s the human keeps the lead on a turning line that is not "
                         "free (its curl is a guess: a human ends his turn) before a plan takes over")
    curl_urgent: pydantic.confloat(ge=0.0) = pydantic.Field(
        2.0, description="navigator: s at his speed to the first pose of his turning line that is "
                         "not free, below which the plan takes over at once")
    stray_distance: pydantic.PositiveFloat = pydantic.Field(
        0.5, description="navigator: m from its plan at which the chair is planned for afresh")
    held_replan: pydantic.PositiveFloat = pydantic.Field(
        1.0, description="navigator: s the guard may hold the chair on its plan (every plan cut "
                         "at its first stage) before the way is laid afresh from where it stands")
    map_period: pydantic.PositiveFloat = pydantic.Field(
        0.2, description="s between the lidar sweeps folded into the sensed map at the least (a "
                         "costmap's update rate; the mover tracker reads every sweep)")

    @property
    def grid_resolution(self) -> float:
        """m per grid cell: ``resolution``, or its default for the layer in use."""
        if self.resolution is not None:
            return self.resolution
        return 0.025 if self.navigator else DEFAULT_RESOLUTION

    @pydantic.model_validator(mode="after")
    def _margins(self) -> "DeliberativeConfig":
        for name in ("dock_margin", "door_margin"):
            if getattr(self, name) > self.guard_margin:
                raise ValueError(f"{name} ({getattr(self, name):g} m) must not exceed guard_margin "
                                 f"({self.guard_margin:g} m)")
        return self


@dataclass(frozen=True)
class Decision:
    """What the layer hands the sequencer at one update.

    ``maneuver`` (None before the human has driven), ``confidence`` in [0, 1], ``path``: the
    way-points to follow (a detour or the route; None: the human's own path), ``level``: the
    ``R_a`` level, ``guard_margin`` (m; None: no guard), ``problem``: why the chair must stand,
    ``stop``: where the plan comes to rest (the goal, ``[x, y]`` m, while the chair comes in to
    it; None: nowhere)."""

    maneuver: Maneuver | None
    confidence: float
    path: WaypointPath | None
    level: float
    guard_margin: float | None
    problem: str | None = None
    stop: Point | None = None


@dataclass
class Line:
    """A stretch of the human's line: poses ``[x, y, θ]`` every ``step`` m from ``s[0]``."""

    poses: np.ndarray
    s: np.ndarray

    def at(self, s: float) -> np.ndarray:
        k = int(np.clip(np.searchsorted(self.s, s), 0, len(self.s) - 1))
        return self.poses[k]


@dataclass
class Detour:
    maneuver: Maneuver
    path: WaypointPath
    line: Line | None  # the human's line it rejoins (None: the navigator's way to a destination)
    version: int  # the grid's version it was planned on
    confidence: float
    rejoin_progress: float  # m along the detour where it meets the line
    route_progress: float | None  # m along the route there (a route's detour)
    way: object | None = None  # the navigator's Way (navigation/wayfinding.py), else None


class DeliberativeLayer:
    """The DL of one chair in one world (see the module). ``level`` is the fixed ``R_a`` level
    of a preset or an explicit ``r_a``; None: the shared mode, from the confidence. ``active``
    False (the manual mode): recognition only, no detours, no guard, no hold."""

    def __init__(self, world: World | None, chair: DriveGeometry, settings: DeliberativeConfig,
                 level: float | None = None, route: WaypointPath | None = None,
                 goal: Point | None = None, active: bool = True) -> None:
        self.config = c = settings
        self.chair, self.route, self.level, self.active = chair, route, level, active
        self.velocity = (0.0, 0.0)  # m/s, rad/s: what the wheels were asked at the last update
        self.inflation = inflation_for(chair, c.margin, c.discs)
        covering = [goal] if goal is not None else []
        if route is not None:
            covering += [tuple(p) for p in route.path.waypoints]
        if world is None:
            world = World()
        if c.obstacles in ("none", "sensed"):
            # the map's extent is kept (the grid covers the floor), its obstacles are not known
            covering += [corner for obstacle in world.obstacles for corner in obstacle_bounds(obstacle)]
            world = world.model_copy(update={"obstacles": ()})
        if c.stale:
            world = world.model_copy(update={"obstacles": (*world.obstacles, *c.stale)})
        if goal is not None:
            self._check_goal_on_map(world, goal)
        self.grid = OccupancyGrid.from_world(world, c.grid_resolution, self.inflation, covering=covering,
                                             padding=c.padding)
        self.planner = WaypointPlanner(self.grid, chair, c.margin, c.discs)
        self.recognizer = ManeuverRecognizer(c.recognition, targets=world.targets)
        centres, radius = chair.footprint_discs(c.discs)
        self._front = centres[-1]  # m ahead of the axle: the recognizer looks from there
        self._front_reach = radius + c.margin
        self.detour: Detour | None = None
        self.plan_guard = Guard(self.grid, chair, c.mover_horizon)  # the movers: a node that keeps them sets them
        self._start_problem: str | None = None
        self._goal_problem: str | None = None
        self.detours: list[tuple[float, Maneuver, WaypointPath]] = []  # (time s, for, path) laid
        self.plans = 0  # detours planned
        self.plan_failures: list[tuple[float, str]] = []  # (time s, message)
        self.maneuver_changes = 0
        self._last_plan = -math.inf
        self._steering_since: float | None = None  # the human steers hard since (s)
        self.overrides = 0  # detours the human took the chair back from
        self._recognition = None  # the latest, and when (s)
        self._recognised_at = -math.inf
        self._approaching = False  # APPROACH_OBSTACLE seen, and no other maneuver since but STOP
        self._heard = False
        self._demand = (0.0, 0.0)
        self.goals = GoalKeeper(goal, route, c.goal_radius, c.goal_approach, c.recognition.path_step,
                                c.recognition.still_speed)
        self.authority = Authority(c.confidence, c.confidence_step, c.confidence_fall, level)
        self.decision = Decision(None, 0.0, route, self.authority.level(0.0), self._guard(None))

    def _check_goal_on_map(self, world: World, goal: Point) -> None:
        """A goal the layer's map cannot cover (its cells, at ``resolution``, beyond
        :data:`MAX_MAP_CELLS`) is refused: ``goal`` is then no place in this world."""
        c = self.config
        span = 2 * c.padding + np.abs(np.subtract(goal, (world.start.x, world.start.y)))
        cells = float(np.prod(np.ceil(span / c.grid_resolution)))
        if cells > MAX_MAP_CELLS:
            raise ConfigError(f"goal: ({goal[0]:g}, {goal[1]:g}) is too far from the start "
                              f"({world.start.x:g}, {world.start.y:g}): a map to it at {c.grid_resolution:g} m "
                              f"would need {cells:.2g} cells, more than {MAX_MAP_CELLS:.0e}")

    # --- input --------------------------------------------------------------------------

    def hear(self, t: float, v: float, omega: float) -> None:
        """The human's demand at time ``t`` (s): ``v`` m/s, ``ω`` rad/s (body frame)."""
        self.recognizer.hear(t, v, omega)
        self._demand = (float(v), float(omega))
        self._heard = True
        self.goals.hear(t, v, omega)  # neutral at the goal, then a push: the human drives on
        if abs(omega) < self.config.override_turn:
            self._steering_since = None
        elif self._steering_since is None:
            self._steering_since = float(t)

    @property
    def problem(self) -> str | None:
        """Why the chair must stand (a start in an obstacle, a goal no way reaches), or None."""
        return self._start_problem or self._goal_problem

    def check_start(self, pose) -> str | None:
        """Whether the chair at ``pose`` overlaps an obstacle (cheap: call on every pose until
        the chair first drives; the estimate may settle out of it)."""
        pose = np.asarray(pose, dtype=float)
        gap = float(footprint_clearance(self.grid, self.chair, [pose], self.config.discs, outside=math.inf)[0])
        self._start_problem = None if gap > 0.0 else (
            f"the chair at ({pose[0]:.2f}, {pose[1]:.2f}) is inside an obstacle (its footprint "
            f"overlaps one by {-gap:.2f} m)")
        return self.problem

    def check_goal(self, pose) -> str | None:
        """Whether a way leads from ``pose`` to the goal (at the first pose): the goal is free
        and in the same connected stretch of free cells as the chair (eight neighbours, as the
        planner's A* moves; ``scipy.ndimage.label``, one pass, where an A* over the whole way
        costs a hundred times more)."""
        self._goal_problem = None
        if self.goal is not None:
            self._goal_problem = self._reachable(np.asarray(pose, dtype=float)[:2], np.asarray(self.goal, dtype=float))
        return self.problem

    def _reachable(self, start: np.ndarray, goal: np.ndarray) -> str | None:
        where = f"goal ({goal[0]:.2f}, {goal[1]:.2f})"
        grid = self.grid
        blocked = self.planner.blocked(goal)
        if blocked:
            return f"{where} {blocked}"
        free = ~grid.inflated
        labels, _ = ndimage.label(free, structure=np.ones((3, 3), dtype=bool))
        i, j = grid.to_cell(*start)
        gi, gj = grid.to_cell(*goal)
        if not grid.contains(*start):
            return None  # the chair off its own map: nothing to say of the way
        ours = labels[i, j]
        if ours == 0:
            # the chair stands within the inflation (by a wall): its way starts from the free
            # cells beside it
            near = labels[max(i - 3, 0):i + 4, max(j - 3, 0):j + 4]
            ours = int(near.max())
            if ours == 0:
                return None
        if labels[gi, gj] != ours:
            return (f"{where}: no path from ({start[0]:.2f}, {start[1]:.2f}) keeps "
                    f"{grid.inflation:.2f} m from the obstacles")
        return None

    # --- the decision -------------------------------------------------------------------

    def update(self, t: float, pose, velocity: tuple[float, float] = (0.0, 0.0)) -> Decision:
        """The decision at time ``t`` (s) for the chair at ``pose`` ``[x, y, θ]`` (m, rad),
        moving at ``velocity`` ``(v, ω)`` (m/s, rad/s: what its wheels are being asked)."""
        pose = np.asarray(pose, dtype=float)
        if not np.all(np.isfinite(pose)) or pose.shape != (3,):
            raise ConfigError(f"pose must be three finite numbers, got {pose!r}")
        v, omega = (float(value) for value in velocity)
        self.velocity = (v, omega) if math.isfinite(v) and math.isfinite(omega) else (0.0, 0.0)
        if not self._heard:
            return self.decision
        recognition = self._recognise(t, pose)
        maneuver = recognition.maneuver
        confidence = recognition.confidence
        if maneuver in (Maneuver.AVOID_LEFT, Maneuver.AVOID_RIGHT):
            # the human's intent is to get round; the side is the layer's choice
            confidence = recognition.belief[Maneuver.AVOID_LEFT] + recognition.belief[Maneuver.AVOID_RIGHT]
        shown, confidence, path, stop = self._decide(t, pose, recognition, confidence)
        if maneuver is Maneuver.APPROACH_OBSTACLE:
            self._approaching = True
        elif maneuver is not Maneuver.STOP:
            self._approaching = False
        confidence = self.authority.hold(t, confidence)
        self.decision = Decision(shown, confidence, path, self.authority.level(confidence),
                                 self._guard(Maneuver.APPROACH_OBSTACLE if self._approaching else shown),
                                 self.problem, stop)
        return self.decision

    def _recognise(self, t: float, pose: np.ndarray):
        """The recognizer's estimate, renewed every ``recognition_period`` from the front of
        the footprint."""
        front = pose + np.array([self._front * math.cos(pose[2]), self._front * math.sin(pose[2]), 0.0])
        recognition = self._recognition
        if recognition is None or t - self._recognised_at >= self.config.recognition_period - 1e-9:
            before = self.recognizer.current
            recognition = self.recognizer.recognise(t, front, self._recognition_clearance)
            self._recognition, self._recognised_at = recognition, t
            if recognition.maneuver is not before and before is not None:
                self.maneuver_changes += 1
        return recognition

    def _decide(self, t: float, pose: np.ndarray, recognition, confidence: float):
        """The maneuver shown, the confidence, the path and the stop: the detours (see the
        module). The navigator decides otherwise (``navigation/navigator.py``)."""
        maneuver = recognition.maneuver
        stop = None
        if self.active:
            features = recognition.features
            self._steer(t, pose, maneuver, confidence, features.doorway if features else None,
                        features.time_to_collision if features else math.inf)
            stop = self._come_in(t, pose)
        detour = self.detour
        if detour is None:
            shown, path = maneuver, self.approach or self.route
        else:
            path, confidence = detour.path, detour.confidence
            shown = detour.maneuver if maneuver is Maneuver.FREE_DRIVE else maneuver
        return shown, confidence, path, stop

    # --- the goal -----------------------------------------------------------------------

    def _come_in(self, t: float, pose: np.ndarray) -> Point | None:
        """Where the plan comes to rest now (:meth:`~.goal.GoalKeeper.come_in`)."""
        steering = self._steering_since is not None and t - self._steering_since >= self.config.override_time
        return self.goals.come_in(t, pose, self.detour.path if self.detour is not None else None,
                                  self._demand, steering, self._clear)

    def _clear(self, path: WaypointPath) -> bool:
        """Whether ``path`` keeps the footprint ``margin`` m from the grid's obstacles."""
        s = np.arange(0.0, path.path.length, self.grid.resolution / 2)
        gaps = footprint_clearance(self.grid, self.chair, path.path.configurations(s), self.config.discs,
                                   outside=math.inf)
        return bool(np.min(gaps) >= self.config.margin)

    # the goal's state, read as the layer's own (the node's notes, the metrics, the tests)
    goal = property(lambda self: self.goals.goal)
    approach = property(lambda self: self.goals.approach)
    approaches = property(lambda self: self.goals.approaches)
    arrived = property(lambda self: self.goals.arrived)
    reached = property(lambda self: self.goals.reached)

    def _steer(self, t: float, pose: np.ndarray, maneuver: Maneuver | None, confidence: float,
               doorway: str | None = None, time_to_collision: float = math.inf) -> None:
        """Keep, end, drop or (re)plan the detour for ``maneuver``."""
        detour = self.detour
        if detour is not None:
            progress = detour.path.locate(pose[0], pose[1])
            if progress >= detour.rejoin_progress:
                self._end_detour()
                detour = None
            elif maneuver is Maneuver.APPROACH_OBSTACLE:
                self.detour = None  # the human slows toward it on purpose: no detour forced
                return
            elif self._steering_since is not None and t - self._steering_since >= self.config.override_time:
                self.detour = None  # the human steers: theirs is the line now (the guard stays)
                self.overrides += 1
                self._last_plan = t  # a new detour, if any, from the human's new line
                return
            else:
                if maneuver is detour.maneuver:  # more sure, never less: see the module
                    detour.confidence = max(detour.confidence, confidence)
                if detour.version != self.grid.version and t - self._last_plan >= self.config.replan_period:
                    self._last_plan = t
                    if self._still_clear(detour, progress):
                        detour.version = self.grid.version  # what changed is not in its way
                    else:
                        self._plan_detour(t, pose, detour.maneuver, detour.confidence)
                return
        if self.approach is not None or self.arrived is not None:
            return  # the way in to the goal is clear: what lies beyond the goal is not in the way
        if maneuver in _DETOURS and t - self._last_plan >= self.config.replan_period:
            if maneuver is not Maneuver.PASS_DOOR and self._dock_ahead(pose) and (
                    time_to_collision > self.config.dock_commit_time):
                return  # a dock on the way: wait for the human to show whether they slow to it
            self._last_plan = t
            if maneuver is Maneuver.PASS_DOOR and doorway is not None:
                self._plan_doorway(t, pose, doorway, confidence)
            else:
                self._plan_detour(t, pose, maneuver, confidence)

    def _still_clear(self, detour: Detour, progress: float) -> bool:
        """Whether the rest of ``detour`` (from ``progress`` m on) keeps the footprint's discs
        ``margin`` m from the grid's obstacles as it stands now: the planner's own check."""
        path = detour.path.path
        s = np.arange(progress, path.length, self.grid.resolution / 2)
        if s.size == 0:
            return True
        gaps = footprint_clearance(self.grid, self.chair, path.configurations(s), self.config.discs)
        return bool(np.min(gaps) >= self.config.margin)

    def _plan_doorway(self, t: float, pose: np.ndarray, name: str, confidence: float) -> None:
        """Through the marked doorway ``name``: square to it ``door_approach`` m before its
        centre, through the centre, ``door_exit`` m beyond (crossed the way the chair faces it),
        checked with the footprint along the spline against ``door_margin``."""
        c = self.config
        door = next(d for d in self.recognizer.doorways if d.name == name)
        centre = np.array([door.x, door.y])
        across = np.array([math.cos(door.theta), math.sin(door.theta)])
        if float((centre - pose[:2]) @ across) < 0:
            across = -across
        ahead = float((centre - pose[:2]) @ across)  # m to go to the door line
        waypoints = [pose[:2]]
        if ahead > c.door_approach + 0.3:
            waypoints.append(centre - c.door_approach * across)
        waypoints += [centre, centre + c.door_exit * across]
        path = WaypointPath(waypoints, start_heading=pose[2])
        s = np.linspace(0.0, path.path.length, max(2, int(math.ceil(path.path.length / (self.grid.resolution / 2)))))
        gaps = footprint_clearance(self.grid, self.chair, path.path.configurations(s), c.discs, outside=math.inf)
        self.plans += 1
        if float(np.min(gaps)) < c.door_margin:
            self._failed(t, f"doorway {name} ({door.width:.2f} m): the chair's footprint comes within "
                            f"{float(np.min(gaps)):.2f} m of its jambs, less than door_margin {c.door_margin:.2f} m")
            return
        self.detour = Detour(Maneuver.PASS_DOOR, path, Line(path.path.configurations(s), s),
                             self.grid.version, confidence, path.path.length - 0.1, None)
        self.detours.append((round(t, 3), Maneuver.PASS_DOOR, path))

    def _end_detour(self) -> None:
        detour = self.detour
        if detour is not None and self.route is not None and detour.route_progress is not None:
            self.route.relocate(detour.route_progress)
        self.detour = None

    def _plan_detour(self, t: float, pose: np.ndarray, maneuver: Maneuver, confidence: float) -> None:
        """A detour from ``pose`` to the human's line beyond the obstacle, on ``maneuver``'s side."""
        c = self.config
        line = self.detour.line if self.detour is not None else self._line(pose, anchor=True)
        clear = self.grid.clearance(line.poses[:, 0], line.poses[:, 1], math.inf) >= self.inflation + 1e-9
        start = int(np.argmin(np.sum((line.poses[:, :2] - pose[:2]) ** 2, axis=1)))
        blocked = np.flatnonzero(~clear[start:]) + start
        if blocked.size == 0:
            return  # the line is clear for the reference point: the guard watches the front
        first = int(blocked[0])
        after = np.flatnonzero(clear[first:]) + first
        first_end = int(after[0]) if after.size else len(clear) - 1  # the first blocked stretch's end
        step = line.s[1] - line.s[0]
        need = int(math.ceil((c.rejoin_after + c.rejoin_run) / step))
        exit_ = next((int(k) for k in after if clear[k:k + need + 1].all() and k + need < len(clear)), None)
        if exit_ is None:
            self._failed(t, f"no way back to the human's line within {c.line_length:.0f} m")
            return
        s_exit = line.s[exit_]
        rejoin, tail = line.at(s_exit + c.rejoin_after), line.at(s_exit + c.rejoin_after + c.rejoin_run)
        via = []
        side = _SIDE[maneuver]
        if side:
            middle = line.at(0.5 * (line.s[first] + line.s[first_end]))
            normal = np.array([-math.sin(middle[2]), math.cos(middle[2])])
            point = self._beside(middle, side * normal)
            if point is None:
                self._failed(t, f"no room to pass on the {'left' if side > 0 else 'right'}")
                return
            via = [point]
        planned = self.planner.plan(pose[:2], rejoin[:2], via=via, tail=[tail[:2]], start_heading=pose[2])
        self.plans += 1
        if not planned.found or planned.path is None:
            self._failed(t, planned.message)
            return
        path = planned.path
        rejoin_progress = path.path.length - 0.1
        route_progress = None
        if self.route is not None:
            route_progress = float(line.s[min(int(np.searchsorted(line.s, s_exit + c.rejoin_after)),
                                              len(line.s) - 1)])
        self.detour = Detour(maneuver, path, line, self.grid.version, confidence, rejoin_progress,
                             route_progress)
        self.detours.append((round(t, 3), maneuver, path))

    def _dock_ahead(self, pose: np.ndarray) -> bool:
        """Whether a marked dock lies on the human's line ahead (within the recognizer's
        ``dock_radius`` of it, inside its look-ahead)."""
        docks = self.recognizer.docks
        if not docks:
            return False
        r = self.config.recognition
        v, omega = self._demand
        v = max(v, r.still_speed)
        path = ctrv_path(pose, v, omega, max(v * r.horizon, r.min_lookahead), r.path_step)
        return any(float(np.min(np.hypot(path[:, 0] - d.x, path[:, 1] - d.y))) <= r.dock_radius
                   for d in docks)

    def _beside(self, middle: np.ndarray, outward: np.ndarray) -> np.ndarray | None:
        """The point that fixes a detour's side: walking ``outward`` (unit, m) from the line at
        ``middle``, the first free point with ``via_slack`` to spare, or else the roomiest of
        the first free stretch (never beyond it: behind a wall is not beside the obstacle)."""
        offsets = np.arange(0.05, 4.0, self.grid.resolution / 2)
        points = middle[:2] + offsets[:, None] * outward[None, :]
        room = self.grid.clearance(points[:, 0], points[:, 1])
        free = np.flatnonzero(room >= self.inflation)
        if free.size == 0:
            return None
        start = int(free[0])
        end = start
        while end + 1 < len(room) and room[end + 1] >= self.inflation:
            end += 1
        stretch = np.minimum(room[start:end + 1], self.inflation + self.config.via_slack)
        return points[start + int(np.argmax(stretch))]

    def _failed(self, t: float, message: str) -> None:
        self.plan_failures.append((round(t, 3), message))

    def _line(self, pose: np.ndarray, anchor: bool = False) -> Line | None:
        """The human's line: the detour's (while driven), the route ahead, or (``anchor``) the
        demand's own path from ``pose``, at the mean demand over ``line_window`` (the
        recognizer's :meth:`~wheelchair_sim.navigation.recognition.ManeuverRecognizer.intent`:
        a tremor's turn of the moment would bend a line laid 10 m ahead by metres, a longer
        window would keep a turn the human has ended), straight below ``straight_turn``; None
        when the human's own path is the line."""
        step = self.config.recognition.path_step
        if self.detour is not None and not anchor:
            return self.detour.line
        if self.route is not None:
            here = self.route.progress
            s = np.arange(here, min(here + self.config.line_length, self.route.path.length) + 1e-9, step)
            if s.size < 2:
                s = np.array([here, self.route.path.length])
            return Line(self.route.path.configurations(s), s)
        if not anchor:
            return None
        v, omega = self.recognizer.intent(self.config.line_window)
        v = max(v, self.config.recognition.still_speed)
        if abs(omega) < self.config.straight_turn:
            omega = 0.0  # a mean turn this small, extrapolated 10 m, is a hand's noise, not a bend
        poses = ctrv_path(pose, v, omega, self.config.line_length, step)
        return Line(poses, np.linspace(0.0, self.config.line_length, len(poses)))

    def _recognition_clearance(self, x, y):
        return self.grid.clearance(x, y, math.inf) - self._front_reach

    def _guard(self, maneuver: Maneuver | None) -> float | None:
        if not self.active:
            return None
        if maneuver is Maneuver.APPROACH_OBSTACLE:
            return self.config.dock_margin
        if maneuver is Maneuver.PASS_DOOR:
            return self.config.door_margin
        return self.config.guard_margin
