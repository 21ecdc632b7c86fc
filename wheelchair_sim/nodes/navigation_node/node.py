"""The navigation controller: Kelouwani 2013's three layers in one node, and the chair's
safety. One step, as a straight line: the deliberative layer's decision (intent, plan,
authority: ``navigation/deliberative.py`` or ``navigator.py``), the sequencer's plan on it
(``sequencer.py``), the guard's cut (``guard.py``) and the goal's rest (``goal.py``) on that
plan, the execution layer tracking it (``execution.py``, the collision monitor,
``collision_monitor.py``, vetting each command); the failsafes in front of every wheel command. The whole of it, the
human's bounds and the failsafes: ``docs/navigation_node.md``."""
from __future__ import annotations

import math

import numpy as np

from ...config import ConfigError
from ...drive.command import HumanCommand
from ...drive.profile import MotionLimiter
from ...navigation.blending import BlendedPlan, blended_plan
from ...navigation.collision_monitor import Action, CollisionMonitor
from ...navigation.deliberative import DeliberativeLayer
from ...navigation.execution import ExecutionLayer, TimedPlan
from ...navigation.human import human_control_signal
from ...navigation.navigator import Navigator
from ...navigation.sequencer import MODE_LEVELS, Mode, Sequencer, kinematic_model
from ...navigation.tracks import MoverTracker
from ...navigation.waypoints import WaypointPath, human_only_window, on_branch
from ...protocol import dbc
from ...protocol.messages import (DriveMode, FailsafeCause, Maneuver, NodeType, Range, Status,
                                  WheelCommand, WheelMode, WheelOdometry)
from ..base import Node, RunContext
from ..pose_pairing import PosePairing
from .config import NavigationConfig
from .perception import Perception
from .trace import HumanOnlyChair, Signals, Trace, vector
from .watchdogs import Watchdogs


class NavigationNode(Perception, Watchdogs, Node):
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
            monitor = CollisionMonitor(self.deliberative.grid, context.chair, c.profile, c.collision_monitor,
                                       self.period)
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
        self._bend = 1.0  # the share of the human's pace the path allows where the chair is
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
            self.deliberative.plan_guard.movers = self.movers
            # with the lidar's sweeps the sonars' cones add only their arcs: an echo marks the
            # whole arc of the cone at its range (the inverse model cannot tell where in the
            # cone it came from), phantom cells the lidar must keep freeing
            self.sonars = None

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
        # the human's signal as the drive profile lets the chair carry it out; where the path
        # bends near obstacles no faster than the bend allows (the path's pace factor: the
        # team slows there, the human's push with it, as a speed zone)
        v_h, omega_h = self._human_signal.velocity
        self._bend = 1.0
        if decision.path is not None:
            self._bend = decision.path.pace_factor(x0[0], x0[1])
        u_h = human_control_signal(v_h * self._bend, omega_h, x0[2])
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
            self.signals = Signals(vector(u_h), vector(plan.U_robot[0]), vector(plan.U[0]), maneuver,
                                   MODE_LEVELS[Mode.AUTONOMOUS], plan.alpha)
        else:
            plan = self._sequencer(decision.level).plan(reference, u_h, x0)
            self.signals = Signals(vector(u_h), vector(plan.U_a[0]), vector(plan.U[0] / c.sequencer_period),
                                   maneuver, decision.level)
        self._driven = True
        X, halt = self.deliberative.plan_guard.cut(plan.X, decision.guard_margin, now, c.sequencer_period)
        self.guard_cuts += halt is not None
        X, halt = self.deliberative.goals.rest(X, halt, decision.stop)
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
        decision = dl.update(now, self.pose, self.execution.limiter.velocity)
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
            v_h, omega_h = self.command.demand
            bound = (v_h * self._bend if v_h > 0.0 else v_h, omega_h)  # the bend's speed zone
            left, right = self.execution.step(now, tuple(self.pose), human=bound)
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
                                vector(self.pose) if self.pose is not None else None, self.signals))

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
            "guard_cuts": self.guard_cuts, "yields": dl.plan_guard.yields,
            "monitor": ({action.value: count for action, count in self.execution.monitor.counts.items()}
                        if self.execution.monitor is not None else None), "arrived": dl.arrived,
            "goals_reached": [t for t, _ in dl.reached],
            "movers_tracked": len({track for _, track, *_ in self.movers.log}) if self.movers else 0}}
