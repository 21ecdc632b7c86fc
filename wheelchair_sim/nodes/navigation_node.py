"""The navigation controller: Kelouwani 2013's three layers in one node, and the chair's safety.

Every ``ΔT`` (0.1 s) the **sequencer layer** plans: the human control signal ``U_h`` (the
latest JOYSTICK through the drive profile, body-frame ``(v, ω)`` turned into world-frame rates
``[v cos θ, v sin θ, ω]``), a window of reference configurations from the **deliberative
layer** (:mod:`~wheelchair_sim.navigation.deliberative`: the human's own path in free driving,
a detour round an obstacle to the human's line beyond it, or the scenario's route, at the
human's pace) and the latest POSE from the estimator go into the finite-horizon LQ law
(:class:`~wheelchair_sim.navigation.sequencer.Sequencer`, horizon ``M``, weights ``Q_a = I`` and
``R_a``), whose planned configurations ``X(1) … X(M)``, cut short by the layer's guard before an
obstacle or a mover's way (the lidar's tracks, :mod:`~wheelchair_sim.navigation.tracks`) and brought to rest at the goal (``docs/deliberative.md``, "The goal"), go to the **execution layer** (:mod:`~wheelchair_sim.navigation.execution`), which
every 10 ms tracks them (Kanayama 1990) within the drive profile and sends WHEEL_CMD. STATUS
(every 100 ms) says the mode, the recognised maneuver and the confidence in it, ``R_a`` and
the failsafe state with its cause.

``R_a`` (paper §2.1): in ``shared`` mode the deliberative layer's confidence sets it
(``docs/shared_control.md``); ``autonomous`` 0.01 I, ``manual`` 1e6 I, or any fixed value.

``arbitration: blend`` replaces the LQ plan by the baseline it is compared with, linear policy
blending (:mod:`~wheelchair_sim.navigation.blending`, Dragan & Srinivasa 2013): the robot's own
policy along the same reference window (the sequencer at the autonomous level, no human)
blended with ``U_h`` by a share ``α`` from the DL's confidence, rolled out on the paper's model
into the configurations the same guard cuts and the same execution layer tracks; the human
alone (``α = 0``) in manual mode and where the DL lays no path. All that follows holds for both.
The chair's pose is the estimator's: POSE + POSE_HEADING from ``pose_node_id``.

**The human bounds the team** (every mode, the plan whatever it is): the speed the execution
layer commands lies between zero and the human's demanded speed (the latest stick through the
drive profile, :func:`~wheelchair_sim.drive.profile.stick_to_velocity`): never faster than the
human asked, never backwards when the human asks forward or stop (nor forwards when the human
asks to reverse). A released stick (within the neutral band) is a demand of zero in both
channels, so the chair stops within the profile's deceleration (and jerk) limit whatever the
plan still says; the autonomous mode, too, drives only while the human holds the stick (the
dead-man's handle of a real chair), at the plan's pace but no faster than the stick's. The
plan may still steer (``ω``): avoiding an obstacle is the autonomous module's share.

**Failsafes** (each on the node's clock, each reported on STATUS with its cause, each noted and
kept in ``failsafe_events``, which go to ``metrics.json``), judged by the chair's one
human-command path, :class:`~wheelchair_sim.drive.command.HumanCommand`, which also says whose
JOYSTICK the node obeys (``joystick_node_id``); the node hands it the causes of its own (the
POSE and WHEEL_ODOM links, BLOCKED, the required peers):

- no motion before the first good pose (reported at start-up as ``POSE_LINK``, "no pose yet",
  and when it clears; POSE frames that arrive but never pair with POSE_HEADING are reported
  as such);
- the JOYSTICK link not ``ok`` (stale after a few periods, ``configs/protocol.yaml``)
  → brake to a stop at the profile's deceleration;
- the POSE link not ``ok``, or no complete pose of late (a stopped estimator) → brake to a stop;
- the WHEEL_ODOM link from the plant not ``ok`` (``ODOM_LINK``) → brake to a stop. The node
  watches the plant's odometry itself rather than the estimator's health: the estimator keeps
  sending POSE while it coasts, its HEARTBEAT says WARNING only every 100 ms and for any stale
  sensor (the 2 Hz fixes, too), whereas a stale WHEEL_ODOM link shows within a few 10 ms
  periods that the measured motion is gone: a dead plant, a cut encoder cable, a dead gateway.
  The same frames give the measured wheel speeds for the next failsafe;
- ``BLOCKED``: a wheel commanded to turn (at least ``blocked.min_wheel_speed``) turns at less
  than ``blocked.ratio`` of its command for ``blocked.after`` seconds (wheel speeds measured
  from WHEEL_ODOM's encoder counts) → brake to a stop. It latches: the chair stands and the
  stick must come back to neutral, after which the human may drive again (backing away from
  the obstacle; pushing into it again trips it again);
- a required peer (by default the plant and the estimator) offline → brake to a stop;
- ``NO_PATH``: the deliberative layer finds no way for the chair (its pose inside an obstacle
  of the map, the ``goal`` inside one or unreachable) → the chair stands (not in manual mode);
- ESTOP from any node → stop at the emergency deceleration;
- after any failsafe the chair moves again only when the cause is gone, the chair stands,
  and the joystick has come back to neutral (as real chairs require).

**The human's stick serves twice**, through two objects that share no state: the human
control signal ``U_h`` is the stick through a motion limiter of its own (the drive profile,
as the chair could carry it out); where a chair driven by the stick alone would be (for
``metrics.json``'s deviation from the human's path) is a :class:`HumanOnlyChair`, dead-reckoned
from the same stick through another. Each sequencer step that finds the chair held by a
failsafe restarts both from rest: nobody's stick drives a chair in failsafe.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np
import pydantic

from ..config import ConfigError, StrictConfig
from ..drive.command import HumanCommand
from ..drive.profile import DriveProfile, MotionLimiter
from ..estimation.motion_model import tick_delta
from ..navigation.blending import Arbitration, BlendedPlan, blended_plan
from ..navigation.collision_monitor import Action, CollisionMonitor, MonitorConfig
from ..navigation.deliberative import DeliberativeConfig, DeliberativeLayer
from ..navigation.navigator import Navigator
from ..navigation.waypoints import WaypointPath, human_only_window, on_branch
from ..navigation.execution import ExecutionLayer, TimedPlan
from ..navigation.human import human_control_signal
from ..navigation.sequencer import MODE_LEVELS, Mode, Sequencer, kinematic_model
from ..navigation.tracking import TrackingGains
from ..protocol import LinkState, dbc
from ..protocol.heartbeat import PeerState
from ..protocol.messages import (DriveMode, Failsafe, FailsafeCause, Maneuver, NodeType, Range,
                                 Status, WheelCommand, WheelMode, WheelOdometry)
from ..navigation.sensed import SensedMap
from ..navigation.tracks import MoverTracker
from ..plant.chair import ChairSpec, sensor_beams
from .base import Node, RunContext
from .pose_pairing import PosePairing

Point = tuple[float, float]


class BlockedDetection(StrictConfig):
    """When commanded wheels that do not turn count as a blocked chair (failsafe ``BLOCKED``).

    The defaults: a wheel commanded at 1 rad/s or more (0.17 m/s at the rim) that turns at less
    than a quarter of that for half a second. The motors follow a command within the profile's
    acceleration in well under 0.1 s, so only a stall lasts that long. The wheels' speeds come
    from WHEEL_ODOM's counts at the chair's encoder resolution (``RunContext.chair``)."""

    min_wheel_speed: pydantic.PositiveFloat = pydantic.Field(1.0, description="rad/s commanded")
    ratio: pydantic.confloat(gt=0.0, lt=1.0) = pydantic.Field(
        0.25, description="measured / commanded below which a wheel counts as stalled")
    after: pydantic.PositiveFloat = pydantic.Field(0.5, description="s of stall before the failsafe")


class NavigationConfig(StrictConfig):
    mode: Literal["autonomous", "shared", "manual"] = "shared"
    r_a: pydantic.PositiveFloat | None = pydantic.Field(
        None, description="R_a level (R_a = level · I); overrides mode")
    arbitration: Literal["collaborative", "blend"] = pydantic.Field(
        "collaborative", description="collaborative: Kelouwani's LQ plan with the human's signal "
                                     "as its input; blend: the baseline, linear policy blending "
                                     "(docs/shared_control.md)")
    blending: Arbitration = pydantic.Field(
        Arbitration(), description="blend: α from the DL's confidence (a clipped linear ramp)")
    waypoints: tuple[Point, ...] = pydantic.Field(
        (), description="the route the human intends, world frame m (a hint; the deliberative "
                        "layer detours round what blocks it); none: the human's own path")
    goal: Point | None = pydantic.Field(
        None, description="where the human is going, world frame m (default: the route's end); "
                          "checked reachable at the start")
    deliberative: DeliberativeConfig = DeliberativeConfig()
    reference_speed: pydantic.PositiveFloat | None = pydantic.Field(
        None, description="m/s along the path; None: the human's commanded speed sets the pace")
    sequencer_period: pydantic.PositiveFloat = pydantic.Field(0.1, description="ΔT, s")
    horizon: pydantic.conint(ge=1, le=2000) = pydantic.Field(
        10, description="M, stages (docs/shared_control.md: what it leaves the human)")
    profile: DriveProfile = DriveProfile()
    tracking: TrackingGains = TrackingGains()
    pose_node_id: pydantic.conint(ge=1, le=127) = 4
    odometry_node_id: pydantic.conint(ge=1, le=127) | None = pydantic.Field(
        3, description="the node whose WHEEL_ODOM shows the wheels turn (the plant); None: no "
                       "ODOM_LINK and BLOCKED failsafes")
    blocked: BlockedDetection = BlockedDetection()
    collision_monitor: MonitorConfig = pydantic.Field(
        MonitorConfig(), description="the footprint swept along every command, every mode but "
                                     "manual (docs/collision_monitor.md)")
    joystick_node_id: pydantic.conint(ge=1, le=127) | None = pydantic.Field(
        None, description="listen to this joystick only; unset in a scenario: its one "
                          "scripted_joystick; else the first one heard (noted)")
    required_nodes: tuple[pydantic.conint(ge=1, le=127), ...] = pydantic.Field(
        (3, 4), description="peers without which the chair must not move (plant, estimator)")
    resync_distance: pydantic.PositiveFloat = pydantic.Field(
        1.0, description="m; a chair this far from its plan is planned for afresh from its pose")
    resync_heading: pydantic.PositiveFloat = pydantic.Field(1.2, description="rad; likewise")

    @pydantic.field_validator("waypoints")
    @classmethod
    def _a_path_or_none(cls, points: tuple[Point, ...]) -> tuple[Point, ...]:
        if len(points) == 1:
            raise ValueError("a path needs at least two way-points (or none)")
        if points:
            WaypointPath(points)  # coinciding way-points, a cusp: refused with the scenario
        return points

    @pydantic.model_validator(mode="after")
    def _blend_has_no_r_a(self) -> "NavigationConfig":
        if self.arbitration == "blend" and self.r_a is not None:
            raise ValueError("r_a weighs the collaborative plan; arbitration: blend takes its "
                             "share α from the DL's confidence (navigation.blending)")
        return self

    @property
    def r_a_level(self) -> float:
        return self.r_a if self.r_a is not None else MODE_LEVELS[Mode(self.mode)]

    @property
    def fixed_level(self) -> float | None:
        """The R_a level when it does not follow the DL's confidence (shared mode: None)."""
        return None if self.r_a is None and self.mode == "shared" else self.r_a_level

    @property
    def destination(self) -> Point | None:
        """The goal, or the route's end."""
        return self.goal if self.goal is not None else (self.waypoints[-1] if self.waypoints else None)


@dataclass(frozen=True)
class Trace:
    """What the controller did at one execution step, for metrics and the run's trajectory
    (never on the bus). Positions in m and headings in rad in the world frame; the control
    signals are the sequencer's of the plan in force (world-frame rates ``[ẋ, ẏ, θ̇]``, m/s and
    rad/s: the human's ``u_h``, the ANM's ``u_a``, the team's ``u = B_a u_a + B_h u_h`` over one
    sequencer period; under ``arbitration: blend`` see :class:`Signals`), None while no plan runs (holding, the stick at neutral)."""

    time: float
    reference: tuple[float, float] | None  # the plan's reference position, m
    human: tuple[float, float]  # where the human's signal alone would have the chair, m
    failsafe: Failsafe
    planned: tuple[float, float, float] | None = None  # the plan's configuration now (x, y, θ)
    estimate: tuple[float, float, float] | None = None  # the pose the controller holds (POSE)
    signals: "Signals | None" = None


@dataclass(frozen=True)
class Signals:
    """The control signals of one sequencer plan (see :class:`Trace`) with the deliberative
    layer's maneuver (its name; None before it has one) and the ``R_a`` level it planned at.

    Under ``arbitration: blend`` ``anm`` is the robot's own policy ``u_robot``, ``team`` the
    blend ``α u_robot + (1 − α) u_h``, ``r_a`` the level the robot's policy is planned at (the
    autonomous preset, 0.01) and ``alpha`` the robot's share; ``alpha`` is None for the
    collaborative plan, which has no such share."""

    human: tuple[float, float, float]
    anm: tuple[float, float, float]
    team: tuple[float, float, float]
    maneuver: str | None
    r_a: float
    alpha: float | None = None


def _vector(values) -> tuple[float, ...]:
    return tuple(float(v) for v in values)


class HumanOnlyChair:
    """Where a chair driven by the human's stick alone, within the drive profile, would be.

    Dead reckoning of the demand ``(v, ω)`` (m/s, rad/s) through a motion limiter of its own,
    from the world's start pose (world frame, m and rad); for the metrics only, never on the bus."""

    def __init__(self, profile: DriveProfile, start: tuple[float, float, float]) -> None:
        self.profile = profile
        self.limiter = MotionLimiter(profile)
        self.pose = tuple(float(value) for value in start)  # x, y (m), θ (rad)

    @property
    def position(self) -> tuple[float, float]:
        return self.pose[0], self.pose[1]

    def advance(self, demand: tuple[float, float], dt: float) -> None:
        v, omega = self.limiter.step(*demand, dt)
        x, y, theta = self.pose
        # numpy's cos and sin (not math's: their last bit may differ, and the metrics hold it)
        self.pose = (x + dt * (v * float(np.cos(theta))), y + dt * (v * float(np.sin(theta))),
                     theta + dt * omega)

    def halt(self) -> None:
        """Restart from rest where it is (a failsafe holds the chair)."""
        self.limiter = MotionLimiter(self.profile)


class NavigationNode(Node):
    node_type = NodeType.NAVIGATION
    subscribes = ("JOYSTICK", "POSE", "POSE_HEADING", "WHEEL_ODOM", "RANGE")
    sends_commands = ("WHEEL_CMD",)
    Config = NavigationConfig

    def __init__(self, name: str, node_id: int, context: RunContext,
                 config: NavigationConfig | None = None) -> None:
        super().__init__(name, node_id, context)
        self.config = c = config or NavigationConfig()
        catalog = dbc.default_catalog()
        self.period = catalog.by_name["WHEEL_CMD"].cycle_time
        self._model = kinematic_model(c.sequencer_period)
        self._sequencers: dict[float, Sequencer] = {}  # by R_a level
        self.path = WaypointPath(c.waypoints) if c.waypoints else None
        try:
            layer = dict(world=context.world, chair=context.chair, settings=c.deliberative,
                         level=c.fixed_level, route=self.path, goal=c.destination,
                         active=c.r_a_level < MODE_LEVELS[Mode.MANUAL])
            self.deliberative = (Navigator(**layer, profile=c.profile) if c.deliberative.navigator
                                 else DeliberativeLayer(**layer))
        except ConfigError as error:  # a goal off any map the layer can build
            raise ConfigError(f"{self.name}: {error}") from None
        self.guard_cuts = 0  # sequencer plans the guard cut short
        self._goals_noted = 0  # the DL's goals reached that the node has noted
        self.sonars = self.lidar = None  # the sensed maps (obstacles: sensed or both)
        self.movers: MoverTracker | None = None  # the lidar's tracks of what walks
        self._forgotten: set[int] = set()  # movers whose cells the sensed map has let go of
        if c.deliberative.obstacles in ("sensed", "both"):
            self._build_sensed_maps(context)
        self._reported_maneuver = None
        monitor = None
        if self.deliberative.active and c.collision_monitor.enabled:
            monitor = CollisionMonitor(self.deliberative.grid, context.chair, c.profile, c.collision_monitor)
        self.execution = ExecutionLayer(c.profile, context.chair, c.tracking, self.period, monitor)
        self.poses = PosePairing()
        self.pose_count = 0
        self._driven = False  # the chair has had a plan (the start checks end)
        self.pose: np.ndarray | None = None
        self._pose_time = -math.inf  # node clock of the latest complete pose, s
        self._pose_stale_after = self.receiver.timeouts(catalog.by_name["POSE"]).stale_after
        self._unpaired_reported = False
        self._odometry: tuple[float, int, int] | None = None  # (time s, left, right ticks)
        self.wheel_speeds: tuple[float, float] | None = None  # measured, rad/s (left, right)
        self._commanded = (0.0, 0.0)  # the last WHEEL_CMD sent, rad/s
        self._stalled_since: float | None = None
        self.command = HumanCommand(
            c.profile, self.receiver, self.clock, self.note, c.joystick_node_id,
            hold=(FailsafeCause.POSE_LINK, "no pose yet"),  # no motion before the first good pose
            checks={FailsafeCause.POSE_LINK: self._pose_lost,
                    FailsafeCause.ODOM_LINK: self._odometry_lost,
                    FailsafeCause.NODE_OFFLINE: self._peer_offline,
                    FailsafeCause.NO_PATH: self._no_path},
            peers=self.peers)
        self.failsafe_events = self.command.failsafe_events  # (time s, cause, what happened)
        self.trace: list[Trace] = []
        self.signals: Signals | None = None  # the plan in force's control signals
        start = context.world.start if context.world is not None else None
        self.human_only = HumanOnlyChair(c.profile, (start.x, start.y, start.theta) if start
                                         else (0.0, 0.0, 0.0))
        self._human_signal = MotionLimiter(c.profile)  # U_h: the stick as the chair can carry it out
        self._pace = MotionLimiter(c.profile)  # the reference's speed, as the chair can follow it
        self.resyncs = 0
        self._afresh = True  # the next plan starts from the measured pose
        self.every(c.sequencer_period, self._sequence, "sequencer")
        self.every(self.period, self._execute, "execution")
        self.every(catalog.by_name["STATUS"].cycle_time, self._status, "status")

    def start(self) -> None:
        super().start()
        self.command.start()
        link = self.context.links.get("lidar")
        if self.lidar is not None and link is not None:
            link.subscribe(self._hear_lidar)
            grid = self.deliberative.grid
            self.movers = MoverTracker(grid.map_clearance, self.config.deliberative.tracks)
            self.deliberative.movers = self.movers
            # with the lidar's sweeps the sonars' cones add only their arcs: an echo marks the
            # whole arc of the cone at its range (the inverse model cannot tell where in the
            # cone it came from), phantom cells the lidar must keep freeing
            self.sonars = None

    def _build_sensed_maps(self, context: RunContext) -> None:
        """The sensed maps of the plant's range sensors into the DL's grid: its lidar from the
        lidar's own link when the run has one in this process (a lockstep run), else its sonar
        ring from RANGE (``docs/range_sensors.md``)."""
        sensors = context.range_sensors
        if sensors is None:
            raise ConfigError(f"{self.name}: deliberative.obstacles: "
                              f"{self.config.deliberative.obstacles!r} needs range sensors on the "
                              "plant (plant.range_sensors)")
        sonar_beams, lidar_beams = sensor_beams(ChairSpec(), sensors)
        grid = self.deliberative.grid
        self._sonar_groups = sensors.sonar.groups if sensors.sonar is not None else 1
        self.sonars = SensedMap(grid, sonar_beams) if sonar_beams else None
        self.lidar = SensedMap(grid, lidar_beams) if lidar_beams else None
        self._mapped_at: float | None = None  # when the last sweep went into the sensed map

    def _hear_lidar(self, scan) -> None:
        """A sweep: its echoes the map does not explain to the mover tracker, the rest (and the
        way to every echo) into the sensed map; a mover's echoes and the cells it stood on stay
        out of the grid (the guard keeps the chair out of its way; the planner lays no detour
        round where it was). The map takes a sweep every ``deliberative.map_period`` at the
        most, as a costmap updates at its own rate, slower than its sensors: its log-odds move
        by one reading a sweep, and each write to the grid costs the planner a new clearance
        field, where the tracker needs every sweep to keep its movers' velocities."""
        if self.pose is None:
            return
        pose = tuple(self.pose)
        ranges = np.asarray(scan.ranges, dtype=float)
        lidar = self.lidar.beams[0]
        c, s = math.cos(pose[2]), math.sin(pose[2])
        sensor = (pose[0] + c * lidar.x - s * lidar.y, pose[1] + s * lidar.x + c * lidar.y)
        movers = self.movers.observe(self.clock(), self.lidar.end_points(ranges, pose), sensor)
        for track in self.movers.tracks:
            if track.moving and track.number not in self._forgotten:
                self._forgotten.add(track.number)
                for centre in track.history:
                    self.lidar.forget(centre, track.radius + self.lidar.grid.resolution)
        now = self.clock()
        if self._mapped_at is None or now - self._mapped_at >= self.config.deliberative.map_period - 1e-9:
            self._mapped_at = now
            self.lidar.integrate(np.where(movers, np.nan, ranges), pose)

    # -- input -------------------------------------------------------------------------------

    def on_message(self, received) -> None:
        message = received.message
        if self.command.hear(received):
            return
        if isinstance(message, WheelOdometry):
            if received.node_id == self.config.odometry_node_id:
                self._measure_wheels(message)
        elif isinstance(message, Range):
            if self.sonars is not None and self.pose is not None and received.node_id == self.config.odometry_node_id:
                self.sonars.integrate_range_frame(message, self._sonar_groups, tuple(self.pose))
        elif received.node_id == self.config.pose_node_id:
            pose = self.poses.add(received)
            if pose is not None:
                self.pose = np.array([pose.x, pose.y, pose.theta])
                self._pose_time = self.clock()
                self._check_way()
                self.pose_count += 1

    def _measure_wheels(self, odometry: WheelOdometry) -> None:
        """Wheel speeds (rad/s) from two encoder readings, differences modulo 2**24."""
        now, modulus = self.clock(), WheelOdometry.TICK_MODULUS
        if self._odometry is not None:
            then, left, right = self._odometry
            dt = now - then
            if dt > 0:
                radians = 2 * math.pi / self.context.chair.ticks_per_rev / dt
                self.wheel_speeds = tuple(
                    tick_delta(new, old, modulus) * radians
                    for new, old in ((odometry.left_ticks, left), (odometry.right_ticks, right)))
        self._odometry = (now, odometry.left_ticks, odometry.right_ticks)

    # -- the failsafes -----------------------------------------------------------------------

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

    # -- the layers --------------------------------------------------------------------------

    def _sequence(self) -> None:
        """The sequencer layer: one collaborative plan (or, under ``arbitration: blend``, one
        blended plan) from the stick, the path and the pose.

        The plan starts where the previous plan says the chair is now, so the plans join into
        one smooth reference that the execution layer closes the loop on with the measured pose;
        a chair further than ``resync_distance`` or ``resync_heading`` from it (after a stop, a
        push, a slip) is planned for afresh from its measured pose.
        """
        if self.command.holding or self.pose is None:
            self._pace = MotionLimiter(self.config.profile)
            self._human_signal = MotionLimiter(self.config.profile)
            self.human_only.halt()
            self.signals = None
            return
        if self.command.neutral:
            self.signals = None
            # the human holds the chair: no plan runs on ahead of it (it would wind the tracker
            # up against a chair that stands); the next push is planned from the measured pose
            self._pace = MotionLimiter(self.config.profile)
            self._afresh = True
            return
        c = self.config
        now = self.clock()
        decision = self._deliberate(now)
        x0 = self._plan_state(now)
        # the human's signal as the drive profile lets the chair carry it out
        v_h, omega_h = self._human_signal.velocity
        u_h = human_control_signal(v_h, omega_h, x0[2])
        if decision.path is not None:
            pace = v_h
            if c.reference_speed is not None:
                pace, _ = self._pace.step(c.reference_speed, 0.0, c.sequencer_period)
            reference = decision.path.window(x0[0], x0[1], pace, c.sequencer_period, c.horizon, heading=x0[2])
        else:
            reference = human_only_window(x0, u_h, c.sequencer_period, c.horizon)
        x0 = on_branch(x0, reference)
        maneuver = decision.maneuver.name if decision.maneuver is not None else None
        if c.arbitration == "blend":
            plan = self._blended(decision, reference, u_h, x0)
            self.signals = Signals(_vector(u_h), _vector(plan.U_robot[0]), _vector(plan.U[0]), maneuver,
                                   MODE_LEVELS[Mode.AUTONOMOUS], plan.alpha)
        else:
            plan = self._sequencer(decision.level).plan(reference, u_h, x0)
            self.signals = Signals(_vector(u_h), _vector(plan.U_a[0]), _vector(plan.U[0] / c.sequencer_period),
                                   maneuver, decision.level)
        self._driven = True
        X, halt = self.deliberative.guard(plan.X, decision.guard_margin, now, c.sequencer_period)
        self.guard_cuts += halt is not None
        X, halt = self.deliberative.rest_at_goal(X, halt)
        self.execution.follow(TimedPlan(now, c.sequencer_period, X, halt))

    def _blended(self, decision, reference: np.ndarray, u_h: np.ndarray, x0: np.ndarray) -> BlendedPlan:
        """The blending baseline (:mod:`~wheelchair_sim.navigation.blending`): the robot's own
        policy along the DL's ``reference`` (the sequencer at the autonomous level, no human)
        blended with ``u_h`` by ``α``: from the DL's confidence in shared mode (the
        ``blending`` ramp), 1 in autonomous mode, 0 in manual mode and whenever the DL lays no
        path (the robot then has no way of its own to help toward: the human drives alone)."""
        c = self.config
        robot = self._sequencer(MODE_LEVELS[Mode.AUTONOMOUS])
        if c.mode == "manual" or decision.path is None:
            alpha = 0.0
        elif c.mode == "autonomous":
            alpha = 1.0
        else:
            alpha = c.blending.alpha(decision.confidence)
        return blended_plan(robot.plan(reference, np.zeros(3), x0), robot.K, u_h, alpha,
                            c.sequencer_period)

    def _deliberate(self, now: float):
        """The deliberative layer's decision now; a new maneuver or detour is noted."""
        dl = self.deliberative
        plans, failures, overrides = dl.plans, len(dl.plan_failures), dl.overrides
        arrived, approaches = dl.arrived, len(dl.approaches)
        decision = dl.update(now, self.pose)
        if decision.maneuver is not self._reported_maneuver and decision.maneuver is not None:
            self._reported_maneuver = decision.maneuver
            self.note(f"maneuver {decision.maneuver.name} (confidence {decision.confidence:.2f})")
        if dl.plans > plans and dl.detour is not None:
            way = dl.detour.way
            waypoints = (way.path if way is not None else dl.detour.path).path.waypoints
            turn = (f"a turn on the spot to {math.degrees(way.turn.heading):.0f}°, then "
                    if way is not None and way.turn is not None else "")
            self.note(f"detour for {dl.detour.maneuver.name}: {turn}{len(waypoints)} way-points to "
                      f"({waypoints[-2][0]:.2f}, {waypoints[-2][1]:.2f})")
        if dl.overrides > overrides:
            self.note("the human steers: the detour is dropped")
        for t, goal in dl.reached[self._goals_noted:]:  # reached on the stick (``hear``)
            self.note(f"goal ({goal[0]:.2f}, {goal[1]:.2f}) reached: the human drives on")
        self._goals_noted = len(dl.reached)
        for _, way in dl.approaches[approaches:]:
            start = way.path.waypoints[0]
            self.note(f"the way in to the goal from ({start[0]:.2f}, {start[1]:.2f})")
        if dl.arrived is not None and arrived is None:
            self.note(f"at the goal ({dl.goal[0]:.2f}, {dl.goal[1]:.2f}): the chair comes to rest there")
        for _, message in dl.plan_failures[failures:]:
            self.note(f"no detour: {message}")
        return decision

    def _sequencer(self, level: float) -> Sequencer:
        """The LQ law for ``R_a = level · I`` (its Riccati sweep once per level)."""
        sequencer = self._sequencers.get(level)
        if sequencer is None:
            A, B_a, B_h = self._model
            sequencer = Sequencer(A, B_a, B_h, np.eye(3), level * np.eye(3), self.config.horizon)
            self._sequencers[level] = sequencer
        return sequencer

    def _plan_state(self, now: float) -> np.ndarray:
        """Where the current plan has the chair now, or the measured pose to start afresh."""
        plan = self.execution.plan
        if self._afresh:
            self._afresh = False
        elif plan is not None:
            planned = np.array(plan.reference(now)[:3])
            off = float(np.hypot(*(planned[:2] - self.pose[:2])))
            turned = abs(math.remainder(planned[2] - self.pose[2], 2 * math.pi))
            if off <= self.config.resync_distance and turned <= self.config.resync_heading:
                return planned
            self.resyncs += 1
        return self.pose.copy()

    def _execute(self) -> None:
        """The execution layer, and the failsafes in front of it: one WHEEL_CMD."""
        self._update_failsafe()
        now = self.clock()
        if not self.command.holding and self.execution.plan is not None:
            left, right = self.execution.step(now, tuple(self.pose), human=self.command.demand)
            planned = self.execution.reference[:3]
            verdict = self.execution.verdict
            if verdict is not None and verdict.action in (Action.LIMIT, Action.STOP):
                # the monitor held the chair back: the plan is no longer what it does, and the
                # next one starts from where it is (not from where this one ran on to)
                self._afresh = True
        else:
            left, right = self.execution.brake(emergency=self.command.emergency)
            planned = None
        self.send(WheelCommand(left, right, WheelMode.DRIVE))
        self._commanded = (left, right)
        demand = self.command.demand
        self.deliberative.hear(now, *demand)
        self._human_signal.step(*demand, self.period)
        self.human_only.advance(demand, self.period)
        self.trace.append(Trace(now, planned[:2] if planned is not None else None, self.human_only.position,
                                self.failsafe, planned,
                                _vector(self.pose) if self.pose is not None else None, self.signals))

    def _status(self) -> None:
        c = self.config
        decision = self.deliberative.decision
        level = c.r_a_level
        mode = (DriveMode.AUTONOMOUS if level <= MODE_LEVELS[Mode.AUTONOMOUS]
                else DriveMode.HUMAN if level >= MODE_LEVELS[Mode.MANUAL] else DriveMode.SHARED)
        maneuver = Maneuver[decision.maneuver.name] if decision.maneuver is not None else Maneuver.NONE
        self.send(Status(mode, maneuver, self.failsafe, self.cause, decision.level,
                         round(decision.confidence, 2)))

    def summary(self) -> dict:
        dl = self.deliberative
        return {**super().summary(), "deliberative": {
            "problem": dl.problem, "detours_planned": dl.plans,
            "plan_failures": [f"{t:.3f} {message}" for t, message in dl.plan_failures],
            "maneuver_changes": dl.maneuver_changes, "overrides": dl.overrides,
            "guard_cuts": self.guard_cuts, "yields": dl.yields,
            "monitor": ({action.value: count for action, count in self.execution.monitor.counts.items()}
                        if self.execution.monitor is not None else None), "arrived": dl.arrived,
            "goals_reached": [t for t, _ in dl.reached],
            "movers_tracked": len({track for _, track, *_ in self.movers.log}) if self.movers else 0}}
