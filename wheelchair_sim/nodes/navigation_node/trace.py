"""What the controller did, step by step, for the metrics and the run's trajectory (never on
the bus), and where the human's stick alone would have taken the chair."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...drive.profile import DriveProfile, MotionLimiter
from ...protocol.messages import Failsafe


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


def vector(values) -> tuple[float, ...]:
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
