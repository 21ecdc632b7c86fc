"""A wheelchair drive profile: how the joystick maps to motion, and the limits on that motion.

Power-chair controllers (R-Net, VR2, LiNX) carry a drive profile per user: maximum forward and
reverse speed, maximum turn rate, acceleration and deceleration, smoothed so the occupant is
not jerked. This module is that profile as plain math:

- :func:`stick_to_velocity`: a joystick deflection (−1000…1000 each axis, MAVLink
  MANUAL_CONTROL convention) to a body-frame demand ``(v, ω)``: ``v`` in m/s (forward
  positive), ``ω`` in rad/s (counter-clockwise positive, REP 103), proportional to deflection
  and scaled to the profile's maxima (reverse to the reverse maximum);
- :class:`MotionLimiter`: follows a demand ``(v, ω)`` step by step so that speed, acceleration
  (speeding up), deceleration (slowing down) and jerk never exceed the profile, for each of the
  two channels; what leaves it is what the chair may do;
- :func:`wheel_speeds`: ``(v, ω)`` to left and right wheel angular speeds of a differential
  drive, ``ω_L = (v − ω·b/2)/r``, ``ω_R = (v + ω·b/2)/r`` (b the track, r the wheel radius).
"""
from __future__ import annotations

import functools
import math

import pydantic

from ..config import StrictConfig

Positive = pydantic.PositiveFloat


class DriveProfile(StrictConfig):
    """Limits of one drive profile (defaults: an indoor power chair's, 6 km/h forward).

    A profile asks for no more than the chair can do: a scenario whose profile's maximum
    forward or reverse speed is beyond the chair's wheels at their speed limit, or whose turn
    rate is beyond the chair's turn on the spot, is refused at load (:meth:`beyond`), not
    capped, so the speeds a user sets are the speeds the chair drives."""

    max_forward_speed: Positive = pydantic.Field(1.67, description="m/s (6 km/h)")
    max_reverse_speed: Positive = pydantic.Field(0.6, description="m/s")
    max_turn_rate: Positive = pydantic.Field(2.0, description="rad/s")
    acceleration: Positive = pydantic.Field(1.0, description="m/s², speeding up")
    deceleration: Positive = pydantic.Field(
        2.2, description="m/s², slowing down (from 1.67 m/s the chair stands within 0.7 m)")
    emergency_deceleration: Positive = pydantic.Field(
        2.5, description="m/s², failsafe and ESTOP stops (no jerk limit)")
    jerk: Positive = pydantic.Field(6.0, description="m/s³")
    turn_acceleration: Positive = pydantic.Field(3.0, description="rad/s²")
    turn_jerk: Positive = pydantic.Field(15.0, description="rad/s³")

    def beyond(self, top_speed: float, top_turn_rate: float) -> dict[str, str]:
        """The maxima of this profile a chair cannot reach whose wheels at their speed limit
        drive it at ``top_speed`` (m/s) straight or turn it at ``top_turn_rate`` (rad/s) on
        the spot: field name → why."""
        problems = {}
        for name in ("max_forward_speed", "max_reverse_speed"):
            if getattr(self, name) > top_speed:
                problems[name] = (f"{getattr(self, name):g} m/s is beyond the chair's top speed "
                                  f"{top_speed:.3g} m/s (its wheel speed limit × wheel radius)")
        if self.max_turn_rate > top_turn_rate:
            problems["max_turn_rate"] = (
                f"{self.max_turn_rate:g} rad/s is beyond the chair's turn on the spot "
                f"{top_turn_rate:.3g} rad/s (2 × wheel speed limit × wheel radius / track)")
        return problems


NEUTRAL_BAND = 50  # thousandths of full scale: a stick this close to centre counts as released


def stick_is_neutral(forward: int, turn: int) -> bool:
    """Whether a joystick deflection is the released stick (as chairs require after a stop)."""
    return abs(forward) <= NEUTRAL_BAND and abs(turn) <= NEUTRAL_BAND


def stick_to_velocity(forward: int, turn: int, profile: DriveProfile) -> tuple[float, float]:
    """Body-frame demand (m/s, rad/s) of a joystick deflection (thousandths of full scale).

    Each axis within ``NEUTRAL_BAND`` of centre asks for nothing: the dead band of a chair's
    joystick, and the same band that counts as a released stick, so a stick that clears a
    failsafe never creeps the chair."""
    f = max(-1000, min(1000, forward)) / 1000 if abs(forward) > NEUTRAL_BAND else 0.0
    t = max(-1000, min(1000, turn)) / 1000 if abs(turn) > NEUTRAL_BAND else 0.0
    v = f * (profile.max_forward_speed if f >= 0 else profile.max_reverse_speed)
    return v, t * profile.max_turn_rate


def wheel_speeds(v: float, omega: float, wheel_radius: float, track: float) -> tuple[float, float]:
    """Left and right wheel angular speeds (rad/s) for body speed ``v`` and yaw rate ``omega``."""
    return (v - omega * track / 2) / wheel_radius, (v + omega * track / 2) / wheel_radius


SETTLED = 1e-12  # of a channel's unit (m/s, rad/s): a gap this small to its target is closed


def _follow(value: float, rate: float, target: float, dt: float, up: float, down: float,
            jerk: float, low: float, high: float, braking: float | None) -> tuple[float, float]:
    """One step of a jerk-limited channel at ``value`` changing at ``rate`` towards ``target``
    (see :meth:`_Channel.follow`): its new value and rate."""
    target = min(high, max(low, target))
    error = target - value
    # speeding up = moving away from zero; the profile allows less of that than braking
    away = error * value > 0 or (value == 0 and error != 0)
    if braking is not None and not away:
        rate = math.copysign(min(braking, abs(error) / dt), error)
    else:
        limit = up if away else down
        # the largest rate from which the jerk limit can still bring the rate to zero on
        # target, one step's lag included: r²/(2J) + r·dt = |error|
        reachable = jerk * (math.sqrt(dt * dt + 2 * abs(error) / jerk) - dt)
        wanted = math.copysign(min(limit, reachable), error)
        step = jerk * dt
        rate += max(-step, min(step, wanted - rate))
    new = value + rate * dt
    on_target = (target - new) * error <= 0 or abs(target - new) <= SETTLED
    if on_target and (braking is not None or abs(rate) <= 2 * jerk * dt):
        # on target, and slow enough to stop changing within the jerk limit: settle there
        # (a target that jumped towards the value is overshot and come back to instead; a
        # gap below SETTLED is one the jerk-limited rate cannot close in floating point:
        # √(dt² + 2|e|/J) rounds to dt, the rate to 0, and the value would stay there)
        new, rate = target, 0.0
    if not low <= new <= high:
        new, rate = min(high, max(low, new)), 0.0
    return new, rate


class _Channel:
    """One jerk-limited channel: value, its rate, and how it may change."""

    def __init__(self, maximum_up: float, maximum_down: float, jerk: float,
                 low: float, high: float) -> None:
        self.value = 0.0
        self.rate = 0.0
        self.up, self.down, self.jerk = maximum_up, maximum_down, jerk
        self.low, self.high = low, high

    def follow(self, target: float, dt: float, braking: float | None = None) -> float:
        """Move towards ``target``; ``braking`` (a deceleration) brakes without a jerk limit."""
        self.value, self.rate = _follow(self.value, self.rate, target, dt, self.up, self.down,
                                        self.jerk, self.low, self.high, braking)
        return self.value

    def course(self, target: float, dt: float, hold: int, most: int) -> tuple[float, ...]:
        """The values a copy of this channel steps through following ``target`` for ``hold``
        steps, then ``0`` until it is at rest (value and rate 0) or ``most`` steps more; this
        one untouched."""
        return _course(self.value, self.rate, target, dt, hold, most,
                       self.up, self.down, self.jerk, self.low, self.high)


@functools.lru_cache(maxsize=256)
def _course(value: float, rate: float, target: float, dt: float, hold: int, most: int,
            up: float, down: float, jerk: float, low: float, high: float) -> tuple[float, ...]:
    """:meth:`_Channel.course`, a pure function of the channel's state and limits: a chair
    cruising at a settled speed asks the collision monitor for the same course every step."""
    values = []
    for _ in range(hold):
        value, rate = _follow(value, rate, target, dt, up, down, jerk, low, high, None)
        values.append(value)
    for _ in range(most):
        if value == 0.0 and rate == 0.0:
            break
        value, rate = _follow(value, rate, 0.0, dt, up, down, jerk, low, high, None)
        values.append(value)
    return tuple(values)


class MotionLimiter:
    """Follows a demand ``(v, ω)`` within a drive profile; call :meth:`step` every ``dt``."""

    def __init__(self, profile: DriveProfile) -> None:
        self.profile = p = profile
        self._v = _Channel(p.acceleration, p.deceleration, p.jerk,
                           -p.max_reverse_speed, p.max_forward_speed)
        self._omega = _Channel(p.turn_acceleration, p.turn_acceleration, p.turn_jerk,
                               -p.max_turn_rate, p.max_turn_rate)

    @classmethod
    def moving(cls, profile: DriveProfile, v: float, omega: float) -> "MotionLimiter":
        """A limiter at ``(v, ω)`` (m/s, rad/s, within the profile's maxima) and changing neither."""
        limiter = cls(profile)
        limiter._v.value = min(limiter._v.high, max(limiter._v.low, v))
        limiter._omega.value = min(limiter._omega.high, max(limiter._omega.low, omega))
        return limiter

    def copy(self) -> "MotionLimiter":
        """A limiter in this one's state (values and their rates) that goes on by itself."""
        twin = MotionLimiter(self.profile)
        for mine, its in ((self._v, twin._v), (self._omega, twin._omega)):
            its.value, its.rate = mine.value, mine.rate
        return twin

    def course(self, v: float, omega: float, dt: float, hold: int, most: int) -> list[tuple[float, float]]:
        """The velocities a copy of this limiter steps through following ``(v, ω)`` for
        ``hold`` steps of ``dt``, then ``(0, 0)`` until :attr:`stopped` or ``most`` steps more:
        what :meth:`step` on a :meth:`copy` gives, number for number, this one untouched.
        The two channels are independent: each is rolled out by itself (and kept, by its
        state and target, for the next demand that shares them)."""
        if not (math.isfinite(v) and math.isfinite(omega)):
            raise ValueError(f"demand ({v!r}, {omega!r}) is not finite")
        speeds = self._v.course(v, dt, hold, most)
        turns = self._omega.course(omega, dt, hold, most)
        # stepping both goes on while either moves: the one at rest stays at 0 meanwhile
        longest = max(len(speeds), len(turns))
        speeds = speeds + (0.0,) * (longest - len(speeds))
        turns = turns + (0.0,) * (longest - len(turns))
        for n in range(hold, longest + 1):
            if speeds[n - 1] == 0.0 and turns[n - 1] == 0.0:
                return list(zip(speeds[:n], turns[:n]))
        return list(zip(speeds, turns))

    @property
    def velocity(self) -> tuple[float, float]:
        """What the chair is being asked for now: (m/s, rad/s)."""
        return self._v.value, self._omega.value

    def step(self, v: float, omega: float, dt: float) -> tuple[float, float]:
        """One step towards the demand ``(v, ω)`` within every limit of the profile."""
        if not (math.isfinite(v) and math.isfinite(omega)):
            raise ValueError(f"demand ({v!r}, {omega!r}) is not finite")
        return self._v.follow(v, dt), self._omega.follow(omega, dt)

    def stop(self, dt: float, deceleration: float | None = None) -> tuple[float, float]:
        """One step of braking to a stop at ``deceleration`` (m/s², default the profile's),
        without the jerk limit: failsafes and ESTOP stop as soon as the profile allows."""
        p = self.profile
        return (self._v.follow(0.0, dt, deceleration or p.deceleration),
                self._omega.follow(0.0, dt, p.turn_acceleration))

    @property
    def stopped(self) -> bool:
        return self._v.value == 0.0 and self._omega.value == 0.0
