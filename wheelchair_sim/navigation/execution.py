"""The execution layer (paper §2.3): planned configurations to wheel speeds, within limits.

The sequencer hands over a plan every ``ΔT``: configurations ``X(0) … X(M)`` at times
``t₀ + kΔT`` (world frame, ``[x, y, θ]``, θ unwrapped). Every execution period (10 ms) this
layer

1. takes the reference at the current time from the plan, interpolating between stages, with
   its rates: ``v_r`` the stage's displacement along the reference heading per ``ΔT`` (the
   paper's holonomic plan projected onto what a differential drive can do), ``ω_r = Δθ/ΔT``;
2. asks the tracking law (:mod:`.tracking`, Kanayama 1990) for the body-frame demand
   ``(v, ω)`` that brings the measured pose onto that reference;
3. bounds the demand by the human's (see :meth:`ExecutionLayer.step`): the speed between zero
   and the human's demanded speed, and both channels zero when the human demands zero; a plan
   with a ``halt`` (cut short before an obstacle, or brought to rest at the goal) also caps the
   forward speed by the motion limiter's own braking curve to it (jerk included), so the chair
   stands there rather than overshooting into the tracker's lag;
4. hands the demand to the collision monitor, when there is one
   (:mod:`.collision_monitor`: every mode but manual), which lets it go, scales it down or
   brakes the chair, by the footprint swept along it;
5. passes the demand through the drive profile's :class:`~wheelchair_sim.drive.profile.MotionLimiter`
   (speed, acceleration, deceleration, jerk) — what leaves this layer never exceeds the
   profile — and turns it into left and right wheel speeds.

Braking for a failsafe bypasses the plan: :meth:`ExecutionLayer.brake` decelerates to a stop
at the profile's deceleration (or the emergency deceleration for ESTOP), without the jerk
limit, because stopping soon matters more than comfort then.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..drive.profile import DriveProfile, MotionLimiter, wheel_speeds
from ..plant.chair import DriveGeometry
from .collision_monitor import Action, CollisionMonitor, Verdict
from .tracking import TrackingGains, track


@dataclass(frozen=True)
class TimedPlan:
    """Planned configurations ``X`` (M+1, 3) at ``start + k·dt`` seconds; ``halt``: a position
    ``(x, y)`` (m) the chair must stand at (a plan cut short before an obstacle), or None."""

    start: float
    dt: float
    X: np.ndarray
    halt: tuple[float, float] | None = None

    def __post_init__(self) -> None:
        # The stages as Python floats for :meth:`reference`, read every execution period: the
        # same float64 operations as on the array's rows, without numpy's cost per 3-vector.
        object.__setattr__(self, "_stages", self.X.astype(float, copy=False).tolist())

    def reference(self, t: float) -> tuple[float, float, float, float, float]:
        """``(x_r, y_r, θ_r, v_r, ω_r)`` at time ``t`` (held at the last stage beyond the plan)."""
        stages = self._stages
        last = len(stages) - 1
        position = min(max((t - self.start) / self.dt, 0.0), float(last))
        k = min(int(position), last - 1)
        share = position - k
        (x_a, y_a, theta_a), (x_b, y_b, theta_b) = stages[k], stages[k + 1]
        dx, dy, dtheta = x_b - x_a, y_b - y_a, theta_b - theta_a
        theta = theta_a + share * dtheta
        dx, dy, dtheta = dx / self.dt, dy / self.dt, dtheta / self.dt
        v_r = dx * math.cos(theta) + dy * math.sin(theta)
        if t >= self.start + last * self.dt:  # the plan is used up: stand at its end
            v_r, dtheta = 0.0, 0.0
        return x_a + share * (x_b - x_a), y_a + share * (y_b - y_a), theta, v_r, dtheta


class ExecutionLayer:
    def __init__(self, profile: DriveProfile, chair: DriveGeometry,
                 gains: TrackingGains | None = None, period: float = 0.01,
                 monitor: CollisionMonitor | None = None) -> None:
        self.profile = profile
        #: vets every command before the limiter (None: the manual mode, no monitor)
        self.monitor = monitor
        self.verdict: Verdict | None = None  # the monitor's on the last command
        self.chair = chair
        self.gains = gains or TrackingGains()
        self.period = period
        self.limiter = MotionLimiter(profile)
        self.plan: TimedPlan | None = None
        # the reference the last step tracked: (x_r, y_r, θ_r, v_r, ω_r), None after a brake
        self.reference: tuple[float, float, float, float, float] | None = None

    def follow(self, plan: TimedPlan) -> None:
        self.plan = plan

    def step(self, t: float, pose: tuple[float, float, float],
             human: tuple[float, float] | None = None) -> tuple[float, float]:
        """Wheel speeds (rad/s, left and right) for the measured ``pose`` at time ``t``.

        ``human``: the human's demand ``(v, ω)`` (m/s, rad/s), which bounds the tracker's: its
        speed is held between 0 and the human's ``v`` (never faster than asked, never the other
        way), and a demand of ``(0, 0)`` (the stick released) stops the chair within the
        profile whatever the plan says. None: the plan alone (no human in the loop)."""
        if self.plan is None:
            return self.brake()
        self.reference = x_r, y_r, theta_r, v_r, omega_r = self.plan.reference(t)
        v, omega = track(*pose, x_r, y_r, theta_r, v_r, omega_r, self.gains)
        if human is not None:
            v_h, omega_h = human
            if v_h == 0.0 and omega_h == 0.0:
                v, omega = 0.0, 0.0
            else:
                v = min(max(v, min(0.0, v_h)), max(0.0, v_h))
        if self.plan.halt is not None and v > 0.0:
            v = min(v, self._braking_speed(pose, self.plan.halt))
        if self.monitor is not None:
            self.verdict = verdict = self.monitor.check(pose, v, omega, self.limiter)
            if verdict.action is Action.STOP:
                return self._wheels(*self.limiter.stop(self.period))
            v, omega = verdict.v, verdict.omega
        return self._wheels(*self.limiter.step(v, omega, self.period))

    def _braking_speed(self, pose, halt) -> float:
        """The fastest forward speed (m/s) from which the chair still stands at ``halt``, ``d``
        m ahead along its heading: the braking curve of the motion limiter itself, whose
        deceleration ramps at the jerk limit ``J`` up to ``a`` and back to zero at rest (an
        S-curve), so from ``v`` it stands within ``d = v²/2a + v·a/2J``; inverted,

            v = (√(a⁴/J² + 8 a d) - a²/J) / 2

        at half the profile's deceleration (the rest lets the limiter catch up with the curve).
        Near the halt the curve is ``v ≈ 2 J d / a``: the chair comes in exponentially, where
        ``√(2 a d)`` alone asks an infinite jerk at the halt and is overshot by the ramp
        (3 cm from 0.8 m/s at the default profile)."""
        x, y, theta = pose
        ahead = max((halt[0] - x) * math.cos(theta) + (halt[1] - y) * math.sin(theta), 0.0)
        a, jerk = self.profile.deceleration / 2, self.profile.jerk
        ramp = a * a / jerk
        return (math.sqrt(ramp * ramp + 8 * a * ahead) - ramp) / 2


    def brake(self, emergency: bool = False) -> tuple[float, float]:
        """Wheel speeds one period further into a stop (the plan is dropped)."""
        self.plan = self.reference = None
        deceleration = self.profile.emergency_deceleration if emergency else self.profile.deceleration
        return self._wheels(*self.limiter.stop(self.period, deceleration))

    @property
    def stopped(self) -> bool:
        return self.limiter.stopped

    def _wheels(self, v: float, omega: float) -> tuple[float, float]:
        return wheel_speeds(v, omega, self.chair.wheel_radius, self.chair.track)
