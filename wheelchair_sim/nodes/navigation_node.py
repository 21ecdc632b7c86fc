"""The navigation controller: Kelouwani 2013's three layers in one node, and the chair's safety.

Every ``ΔT`` (0.1 s) the **sequencer layer** plans: the human control signal ``U_h`` (the
latest JOYSTICK through the drive profile, body-frame ``(v, ω)`` turned into world-frame rates
``[v cos θ, v sin θ, ω]``), a window of reference configurations from the **deliberative
layer** (the scenario's way-points, at the human's pace; see
:mod:`~wheelchair_sim.navigation.deliberative`) and the latest POSE from the estimator go into
the finite-horizon LQ law (:class:`~wheelchair_sim.navigation.sequencer.Sequencer`, horizon
``M``, weights ``Q_a = I`` and ``R_a``), whose planned configurations ``X(1) … X(M)`` go to the
**execution layer** (:mod:`~wheelchair_sim.navigation.execution`), which every 10 ms tracks
them (Kanayama 1990) within the drive profile and sends WHEEL_CMD. STATUS (every 100 ms) says
the mode, the maneuver, ``R_a`` and the failsafe state with its cause.

``R_a`` is the mode knob (paper §2.1): ``autonomous`` 0.01 I, ``shared`` I, ``manual`` 1e6 I,
or any value. The chair's pose is the estimator's: POSE + POSE_HEADING from ``pose_node_id``.

**Failsafes** (each on the node's clock, each reported on STATUS with its cause, each noted):

- no motion before the first good pose;
- the JOYSTICK link not ``ok`` (stale after 50 ms by default, ``configs/protocol.yaml``)
  → brake to a stop at the profile's deceleration;
- the POSE link not ``ok`` (a stopped estimator) → brake to a stop;
- a required peer (by default the plant and the estimator) offline → brake to a stop;
- ESTOP from any node → stop at the emergency deceleration;
- after any failsafe the chair moves again only when the cause is gone, the chair stands,
  and the joystick has come back to neutral (as real chairs require).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np
import pydantic

from ..config import Strict
from ..drive_profile import DriveProfile, MotionLimiter, stick_is_neutral, stick_to_velocity
from ..navigation.deliberative import WaypointPath, human_only_window, on_branch
from ..navigation.execution import ExecutionLayer, TimedPlan
from ..navigation.human import human_control_signal
from ..navigation.sequencer import MODE_LEVELS, Mode, Sequencer, kinematic_model
from ..navigation.tracking import TrackingGains
from ..protocol import LinkState, dbc
from ..protocol.heartbeat import PeerState
from ..protocol.messages import (DriveMode, EmergencyStop, Failsafe, FailsafeCause, Joystick,
                                 Maneuver, NodeType, Status, WheelCommand, WheelMode)
from .base import Node, RunContext
from .pose_pairing import PosePairing

Point = tuple[float, float]


class NavigationConfig(Strict):
    mode: Literal["autonomous", "shared", "manual"] = "shared"
    r_a: pydantic.PositiveFloat | None = pydantic.Field(
        None, description="R_a level (R_a = level · I); overrides mode")
    waypoints: tuple[Point, ...] = pydantic.Field(
        (), description="the deliberative layer's path, world frame m; none: follow the human")
    maneuver: Literal[tuple(m.name for m in Maneuver)] = "NONE"
    reference_speed: pydantic.PositiveFloat | None = pydantic.Field(
        None, description="m/s along the path; None: the human's commanded speed sets the pace")
    sequencer_period: pydantic.PositiveFloat = pydantic.Field(0.1, description="ΔT, s")
    horizon: pydantic.conint(ge=1, le=2000) = pydantic.Field(30, description="M, stages")
    profile: DriveProfile = DriveProfile()
    tracking: TrackingGains = TrackingGains()
    pose_node_id: pydantic.conint(ge=1, le=127) = 4
    joystick_node_id: pydantic.conint(ge=1, le=127) | None = None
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
        return points

    @property
    def r_a_level(self) -> float:
        return self.r_a if self.r_a is not None else MODE_LEVELS[Mode(self.mode)]


@dataclass(frozen=True)
class Trace:
    """What the controller did at one execution step, for metrics (never on the bus)."""

    time: float
    reference: tuple[float, float] | None  # the plan's reference position, m
    human: tuple[float, float]  # where the human's signal alone would have the chair, m
    failsafe: Failsafe


class NavigationNode(Node):
    node_type = NodeType.NAVIGATION
    subscribes = ("JOYSTICK", "POSE", "POSE_HEADING")
    sends_commands = ("WHEEL_CMD",)
    Config = NavigationConfig

    def __init__(self, name: str, node_id: int, context: RunContext,
                 config: NavigationConfig | None = None) -> None:
        super().__init__(name, node_id, context)
        self.config = c = config or NavigationConfig()
        catalog = dbc.default_catalog()
        self.period = catalog.by_name["WHEEL_CMD"].cycle_time
        A, B_a, B_h = kinematic_model(c.sequencer_period)
        self.sequencer = Sequencer(A, B_a, B_h, np.eye(3), c.r_a_level * np.eye(3), c.horizon)
        self.path = WaypointPath(c.waypoints) if c.waypoints else None
        self.execution = ExecutionLayer(c.profile, c.tracking, self.period)
        self.poses = PosePairing()
        self.pose: np.ndarray | None = None
        self.stick: Joystick | None = None
        self.joystick_id = c.joystick_node_id
        self.cause = FailsafeCause.POSE_LINK  # no motion before the first good pose
        self.estop = False
        self.failsafe_events: list[tuple[float, str, str]] = []  # (time, cause, what happened)
        self.trace: list[Trace] = []
        start = context.world.start if context.world is not None else None
        self._human = np.array([start.x, start.y, start.theta] if start else [0.0, 0.0, 0.0])
        self._human_limiter = MotionLimiter(c.profile)
        self._pace = MotionLimiter(c.profile)  # the reference's speed, as the chair can follow it
        self.resyncs = 0
        self.every(c.sequencer_period, self._sequence, "sequencer")
        self.every(self.period, self._execute, "execution")
        self.every(catalog.by_name["STATUS"].cycle_time, self._status, "status")

    # -- input -------------------------------------------------------------------------------

    def on_message(self, received) -> None:
        message = received.message
        if isinstance(message, EmergencyStop):
            if not self.estop:
                self.note(f"ESTOP ({message.reason.name}) from node {received.node_id}")
            self.estop = True
        elif isinstance(message, Joystick):
            if self.joystick_id is None:
                self.joystick_id = received.node_id
            if received.node_id == self.joystick_id:
                self.stick = message
        elif received.node_id == self.config.pose_node_id:
            pose = self.poses.add(received)
            if pose is not None:
                self.pose = np.array([pose.x, pose.y, pose.theta])

    def _human_demand(self) -> tuple[float, float]:
        if self.stick is None:
            return 0.0, 0.0
        return stick_to_velocity(self.stick.forward, self.stick.turn, self.config.profile)

    # -- the failsafes -----------------------------------------------------------------------

    def _link_ok(self, node_id: int | None, message: str) -> bool:
        return node_id is not None and self.receiver.link(node_id, message).state is LinkState.OK

    def _hazard(self) -> FailsafeCause:
        """What forbids motion now (NONE if nothing)."""
        if self.estop:
            return FailsafeCause.ESTOP
        if not self._link_ok(self.config.pose_node_id, "POSE") or self.pose is None:
            return FailsafeCause.POSE_LINK
        if not self._link_ok(self.joystick_id, "JOYSTICK"):
            return FailsafeCause.JOYSTICK_LINK
        for node_id in self.config.required_nodes:
            if self.peers.state(node_id) is PeerState.OFFLINE:
                return FailsafeCause.NODE_OFFLINE
        return FailsafeCause.NONE

    def _neutral(self) -> bool:
        return self.stick is not None and stick_is_neutral(self.stick.forward, self.stick.turn)

    def _update_failsafe(self) -> None:
        if self.estop and self.execution.stopped and self._neutral():
            self.estop = False  # an ESTOP holds until the chair stands and the stick is released
        hazard = self._hazard()
        now = self.clock()
        if hazard is not FailsafeCause.NONE and hazard is not self.cause:
            if self.cause is FailsafeCause.NONE:
                self.note(f"failsafe: {hazard.name}; braking")
                self.failsafe_events.append((now, hazard.name, "braking"))
            self.cause = hazard
        elif (hazard is FailsafeCause.NONE and self.cause is not FailsafeCause.NONE
              and self.execution.stopped and self._neutral()):
            self.note(f"failsafe {self.cause.name} cleared: stick at neutral")
            self.failsafe_events.append((now, self.cause.name, "cleared"))
            self.cause = FailsafeCause.NONE

    @property
    def failsafe(self) -> Failsafe:
        if self.cause is FailsafeCause.NONE:
            return Failsafe.NONE
        if self.cause is FailsafeCause.ESTOP:
            return Failsafe.ESTOP
        return Failsafe.STOPPED if self.execution.stopped else Failsafe.BRAKING

    # -- the layers --------------------------------------------------------------------------

    def _sequence(self) -> None:
        """The sequencer layer: one collaborative plan from the stick, the path and the pose.

        The plan starts where the previous plan says the chair is now, so the plans join into
        one smooth reference that the execution layer closes the loop on with the measured pose;
        a chair further than ``resync_distance`` or ``resync_heading`` from it (after a stop, a
        push, a slip) is planned for afresh from its measured pose.
        """
        if self.cause is not FailsafeCause.NONE or self.pose is None:
            self._pace = MotionLimiter(self.config.profile)
            self._human_limiter = MotionLimiter(self.config.profile)
            return
        c = self.config
        now = self.clock()
        x0 = self._plan_state(now)
        # the human's signal as the drive profile lets the chair carry it out (DESIGN.md)
        v_h, omega_h = self._human_limiter.velocity
        u_h = human_control_signal(v_h, omega_h, x0[2])
        if self.path is not None:
            pace = v_h
            if c.reference_speed is not None:
                pace, _ = self._pace.step(c.reference_speed, 0.0, c.sequencer_period)
            reference = self.path.window(x0[0], x0[1], pace, c.sequencer_period, c.horizon)
        else:
            reference = human_only_window(x0, u_h, c.sequencer_period, c.horizon)
        plan = self.sequencer.plan(reference, u_h, on_branch(x0, reference))
        self.execution.follow(TimedPlan(now, c.sequencer_period, plan.X))

    def _plan_state(self, now: float) -> np.ndarray:
        """Where the current plan has the chair now, or the measured pose to start afresh."""
        plan = self.execution.plan
        if plan is not None:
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
        if self.cause is FailsafeCause.NONE and self.execution.plan is not None:
            left, right = self.execution.step(now, tuple(self.pose))
            reference = self.execution.plan.reference(now)[:2]
        else:
            left, right = self.execution.brake(emergency=self.cause is FailsafeCause.ESTOP)
            reference = None
        self.send(WheelCommand(left, right, WheelMode.DRIVE))
        self._advance_human()
        self.trace.append(Trace(now, reference, (float(self._human[0]), float(self._human[1])),
                                self.failsafe))

    def _advance_human(self) -> None:
        """Where a chair driven by the human's stick alone, within the profile, would be."""
        v, omega = self._human_limiter.step(*self._human_demand(), self.period)
        theta = self._human[2]
        self._human += self.period * np.array([v * np.cos(theta), v * np.sin(theta), omega])

    def _status(self) -> None:
        level = self.config.r_a_level
        mode = (DriveMode.AUTONOMOUS if level <= MODE_LEVELS[Mode.AUTONOMOUS]
                else DriveMode.HUMAN if level >= MODE_LEVELS[Mode.MANUAL] else DriveMode.SHARED)
        self.send(Status(mode, Maneuver[self.config.maneuver], self.failsafe, self.cause, level))
