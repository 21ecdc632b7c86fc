"""The chair's pose estimator: a filterpy EKF fusing wheel odometry, gyro and pose fixes.

State ``s = [x, y, θ, v, ω]`` (m, m, rad, m/s, rad/s; world frame, REP 103/105, ``θ`` in
(−π, π]); ``v``, ``ω`` are the mean forward speed and yaw rate over the last prediction
interval. Motion model, Jacobians and process noise: :mod:`.motion_model`.

``PoseFilter`` (filterpy's EKF, :mod:`.odometry_ekf`, imported when a filter is built)
predicts from the wheel encoders (or coasts on its own ``v``, ``ω`` while they
are stale), then updates from the gyro (``H = [0 0 0 0 1]``) and from a pose fix when one comes
(``H = [I₃ 0]``), with filterpy's Joseph-form update and a wrapped heading residual. Around the
updates: chi-square gating of fixes and gyro samples (and relocalising on a fix after several
gated in a row), extra distance uncertainty while the gyro shows a wheel slipping, odometry
restarts and wrapping counters, per-sensor staleness, late inputs, and no NaN ever (a step that
would leave ``P`` not positive definite is undone). Each outcome is counted (``Outcome``,
``SensorLog``). The configuration models (``PoseFilterConfig`` and its parts) state units and
defaults.

The derivation, every equation and the references (Thrun et al. 2005, §5.4 and §3.3;
Bar-Shalom et al. 2001): docs/estimator.md. The proof against the plant (RMS errors, drift,
NEES) is ``tests/test_estimator_scenarios.py``.
"""
from __future__ import annotations

import enum
import math
import numbers
from dataclasses import dataclass, field

import numpy as np
import pydantic

from ..config import StrictConfig
from . import motion_model as model
from .motion_model import OMEGA, POSE, STATE_SIZE, THETA, V, X, Y, wrap_angle

Positive = pydantic.PositiveFloat
NonNegative = pydantic.NonNegativeFloat

# A restart is a tick delta beyond what the wheel can turn at this multiple of its speed limit
# (plus two ticks of slack for quantisation and a frame's jitter).
_RESTART_SPEED_MARGIN = 1.5
_RESTART_SLACK_TICKS = 2
# A slip episode ends after this long without a gyro/wheel disagreement, s.
_SLIP_EPISODE_GAP = 0.5
# Time stamps closer than this are the same instant (one cycle's frames), s.
_SAME_TIME = 1e-9


class OdometryGeometry(StrictConfig):
    """What the estimator must know of the drive and its encoders.

    A field left None is the chair's: the estimator node fills it in from the run's chair
    (``RunContext.chair``, what the scenario's plant loads); a filter built on its own needs
    every one (:meth:`unset` names those missing). Set one to calibrate the odometry of a real
    chair (an effective track a little wider than the wheels' spacing, say)."""

    wheel_radius: Positive | None = pydantic.Field(None, description="m")
    track: Positive | None = pydantic.Field(
        None, description="m, between the drive wheels' contact points")
    ticks_per_rev: pydantic.PositiveInt | None = pydantic.Field(
        None, description="encoder counts per wheel revolution")
    counter_bits: int | None = pydantic.Field(
        None, ge=2, le=64, description="counts wrap modulo 2**bits; None: unbounded integers")
    max_wheel_speed: Positive | None = pydantic.Field(
        None, description="rad/s; tick deltas far beyond it are taken for a counter restart")

    def unset(self) -> tuple[str, ...]:
        """The fields a filter needs that are still None (counter_bits may stay None)."""
        return tuple(name for name in ("wheel_radius", "track", "ticks_per_rev", "max_wheel_speed")
                     if getattr(self, name) is None)

    def filled(self, **values: float | int) -> "OdometryGeometry":
        """A copy with the fields that are None taken from ``values`` (set ones stay)."""
        return self.model_copy(update={name: value for name, value in values.items()
                                       if getattr(self, name) is None})

    @property
    def tick(self) -> float:
        """Travel of one encoder count, m."""
        return 2.0 * math.pi * self.wheel_radius / self.ticks_per_rev


class OdometryNoise(StrictConfig):
    """Process noise of the odometry prediction (see :mod:`.motion_model`).

    Defaults are measured on the shipped plant (millimetres per metre); for a real chair on
    pneumatic tyres start from ``wheel_travel = 0.02``, ``lateral = 0.01``.
    """

    wheel_travel: Positive = pydantic.Field(0.003, description="m/√m, each wheel's travel error")
    lateral: NonNegative = pydantic.Field(0.003, description="m/√m of wheel travel, side slip")
    turn_rate: Positive = pydantic.Field(
        0.05, description="rad/s, how far the wheels' mean turn rate over a period may be off "
                          "the chair's (scrub, tyre deflection); keep it well above the gyro's")
    coast_acceleration: Positive = pydantic.Field(
        3.0, description="m/s², speed change allowed while odometry is stale")
    coast_angular_acceleration: Positive = pydantic.Field(
        6.0, description="rad/s², yaw-rate change allowed while odometry is stale")


class GyroNoise(StrictConfig):
    """The yaw-rate gyro as the filter models it (defaults: the plant's consumer MEMS part)."""

    sigma: Positive = pydantic.Field(
        9e-4, description="rad/s on one sample: 8.7e-5 rad/s/√Hz at 100 Hz, with its LSB")
    heading_random_walk: NonNegative = pydantic.Field(
        2e-4, description="rad/√s, the unmodelled bias (≈3 °/h) wandering into the heading")
    range: Positive = pydantic.Field(6.5, description="rad/s; larger readings are rejected")
    yaw_acceleration: Positive = pydantic.Field(
        12.0, description="rad/s², the fastest the chair's yaw rate changes: the gyro's gate")


class Gate(StrictConfig):
    """Mahalanobis innovation gate."""

    probability: float = pydantic.Field(
        0.999, gt=0.5, lt=1.0, description="chi-square quantile an innovation may reach")
    relocalise_after: pydantic.PositiveInt = pydantic.Field(
        5, description="pose fixes gated in a row after which the fix is believed")


class Timeouts(StrictConfig):
    """After how long without a sample a sensor counts as stale, s (None: never)."""

    odometry: Positive = 0.05
    yaw_rate: Positive = 0.05
    pose_fix: Positive | None = None
    late: Positive = pydantic.Field(
        0.025, description="s; a gyro sample or fix this much older than the filter is dropped")


class InitialUncertainty(StrictConfig):
    """Standard deviations of the initial state."""

    position: Positive = pydantic.Field(0.01, description="m")
    heading: Positive = pydantic.Field(0.005, description="rad")
    speed: Positive = pydantic.Field(0.05, description="m/s")
    yaw_rate: Positive = pydantic.Field(0.05, description="rad/s")


class PoseFilterConfig(StrictConfig):
    geometry: OdometryGeometry = OdometryGeometry()
    odometry: OdometryNoise = OdometryNoise()
    gyro: GyroNoise = GyroNoise()
    gate: Gate = Gate()
    timeouts: Timeouts = Timeouts()
    initial: InitialUncertainty = InitialUncertainty()


@dataclass(frozen=True)
class PoseFix:
    """An absolute pose from a localisation source: world frame, m, m, rad; ``time`` in s;
    ``position_sigma`` (m, each axis) and ``heading_sigma`` (rad) its standard deviations."""

    time: float
    x: float
    y: float
    theta: float
    position_sigma: float
    heading_sigma: float


class Outcome(str, enum.Enum):
    """What became of one input."""

    ACCEPTED = "accepted"
    BASELINE = "baseline"          # first odometry frame, or the first after a gap: no motion
    RESTART = "restart"            # odometry counters restarted: re-baselined, coasted
    GATED = "gated"                # innovation outside the gate: not applied
    RELOCALISED = "relocalised"    # a fix believed over the filter after repeated gating
    NOT_FINITE = "not_finite"      # NaN or infinity in the input
    OUT_OF_RANGE = "out_of_range"  # beyond the sensor's range, or a negative sigma
    LATE = "late"                  # older than the filter's time (or not after the last frame)
    NUMERICAL = "numerical"        # the step would have broken P: undone


@dataclass
class SensorLog:
    """Per-sensor tally of outcomes and the time of the last accepted sample (s)."""

    counts: dict[str, int] = field(default_factory=lambda: {o.value: 0 for o in Outcome})
    last_time: float | None = None

    def __getitem__(self, outcome: Outcome | str) -> int:
        return self.counts[Outcome(outcome).value]

    def add(self, outcome: Outcome) -> Outcome:
        self.counts[outcome.value] += 1
        return outcome


@dataclass(frozen=True)
class Staleness:
    """Which sensors are stale (not heard from within their timeout)."""

    odometry: bool
    yaw_rate: bool
    pose_fix: bool

    @property
    def any(self) -> bool:
        return self.odometry or self.yaw_rate or self.pose_fix


@dataclass(frozen=True)
class PoseEstimate:
    """The filter's output at ``time`` (s): pose (m, m, rad), speed (m/s), yaw rate (rad/s),
    the 5×5 covariance of ``[x, y, θ, v, ω]`` and which sensors were stale."""

    time: float
    x: float
    y: float
    theta: float
    v: float
    omega: float
    covariance: np.ndarray
    stale: Staleness

    @property
    def std_x(self) -> float:
        return math.sqrt(self.covariance[X, X])

    @property
    def std_y(self) -> float:
        return math.sqrt(self.covariance[Y, Y])

    @property
    def std_theta(self) -> float:
        return math.sqrt(self.covariance[THETA, THETA])


def _gyro_jacobian(state):
    return _H_GYRO


def _gyro_h(state):
    return state[OMEGA:OMEGA + 1]


def _fix_jacobian(state):
    return _H_FIX


def _fix_h(state):
    return state[POSE]


def _pose_residual(a, b):
    y = a - b
    y[2] = wrap_angle(y[2])
    return y


_H_GYRO = np.zeros((1, STATE_SIZE))
_H_GYRO[0, OMEGA] = 1.0
_H_FIX = np.zeros((3, STATE_SIZE))
_H_FIX[0, X] = _H_FIX[1, Y] = _H_FIX[2, THETA] = 1.0


class PoseFilter:
    """The pose estimator (see the module docstring). ``time`` in s of the caller's clock."""

    def __init__(self, config: PoseFilterConfig, x: float = 0.0, y: float = 0.0, theta: float = 0.0,
                 time: float = 0.0) -> None:
        unset = config.geometry.unset()
        if unset:
            raise ValueError(f"the pose filter's geometry lacks {', '.join(unset)} (the estimator "
                             "node takes them from the run's chair; a filter of its own needs them)")
        # filterpy (and scipy.stats with it) and scipy.linalg are imported once a filter is
        # built, not with the configuration models a scenario is validated with (.odometry_ekf)
        from scipy.linalg import lapack
        from scipy.stats import chi2

        from .odometry_ekf import OdometryEKF

        self.config = config
        c = config.initial
        self.ekf = OdometryEKF(dim_x=STATE_SIZE, dim_z=3)
        self.ekf.x = np.array([x, y, wrap_angle(theta), 0.0, 0.0], dtype=float)
        self.ekf.P = np.diag([c.position ** 2, c.position ** 2, c.heading ** 2,
                              c.speed ** 2, c.yaw_rate ** 2])
        self.time = float(time)
        self.odometry = SensorLog()
        self.yaw_rate = SensorLog()
        self.pose_fix = SensorLog()
        self.coasted = 0               # predictions made without odometry
        self.slip_samples = 0          # gyro samples that showed a wheel slipping
        self.numerical_faults = 0      # steps undone because P would have broken
        self._ticks: tuple[int, int] | None = None
        self._coasted_since_odometry = False
        self._fixes_gated_in_row = 0
        self._wheel_turn: tuple[float, float, np.ndarray, float] | None = None
        self._omega_before: tuple[float, float, float] | None = None
        self._slip_distance = 0.0
        self._last_slip = -math.inf
        g = config.geometry
        self._gate = {dof: float(chi2.ppf(config.gate.probability, dof)) for dof in (1, 3)}
        self._modulus = 2 ** g.counter_bits if g.counter_bits else None
        self._tick = g.tick  # m of travel per encoder count
        self._gyro_R = np.array([[config.gyro.sigma ** 2]])
        self._cholesky = lapack.dpotrf

    # -- what the node reads ------------------------------------------------------------------

    @property
    def x(self) -> np.ndarray:
        """The state ``[x, y, θ, v, ω]`` (a copy)."""
        return self.ekf.x.copy()

    @property
    def P(self) -> np.ndarray:
        """The state covariance, 5×5 (a copy)."""
        return self.ekf.P.copy()

    def stale(self, now: float | None = None) -> Staleness:
        """Which sensors have been silent longer than their timeout at ``now`` (s; default: the
        filter's time). A sensor never heard from is stale, except an unexpected pose fix."""
        now = self.time if now is None else now
        t = self.config.timeouts

        def silent(log: SensorLog, timeout: float | None) -> bool:
            if timeout is None:
                return False
            return log.last_time is None or now - log.last_time > timeout

        return Staleness(odometry=silent(self.odometry, t.odometry),
                         yaw_rate=silent(self.yaw_rate, t.yaw_rate),
                         pose_fix=silent(self.pose_fix, t.pose_fix))

    def estimate(self, now: float | None = None) -> PoseEstimate:
        """The estimate at the filter's time, with staleness judged at ``now`` (s)."""
        s = self.ekf.x
        return PoseEstimate(time=self.time, x=float(s[X]), y=float(s[Y]), theta=float(s[THETA]),
                            v=float(s[V]), omega=float(s[OMEGA]), covariance=self.ekf.P.copy(),
                            stale=self.stale(now))

    # -- prediction ---------------------------------------------------------------------------

    def predict_odometry(self, time: float, left_ticks: int, right_ticks: int) -> Outcome:
        """Predict to ``time`` (s) from the encoder counts read then (forward positive)."""
        log = self.odometry
        if not _finite(time, left_ticks, right_ticks):
            return log.add(Outcome.NOT_FINITE)
        ticks = (int(left_ticks), int(right_ticks))
        if float(left_ticks) != ticks[0] or float(right_ticks) != ticks[1]:
            return log.add(Outcome.OUT_OF_RANGE)  # encoder counts are whole numbers
        dt = time - self.time
        if self._ticks is None or self._coasted_since_odometry:
            # First frame, or the first after predicting without odometry: the increment would
            # overlap motion already predicted, so counting starts afresh from here.
            if dt < 0:
                return log.add(Outcome.LATE)
            if dt > 0:
                self._coast(time)
            self._rebaseline(ticks, time)
            return log.add(Outcome.BASELINE)
        if dt <= 0:
            return log.add(Outcome.LATE)
        g = self.config.geometry
        self._omega_before = (self.ekf.x[OMEGA], self.ekf.P[OMEGA, OMEGA], dt)
        delta = [self._tick_delta(new, old) for new, old in zip(ticks, self._ticks)]
        limit = (g.max_wheel_speed * _RESTART_SPEED_MARGIN * dt * g.ticks_per_rev / (2 * math.pi)
                 + _RESTART_SLACK_TICKS)
        if max(abs(d) for d in delta) > limit:
            self._coast(time)
            self._rebaseline(ticks, time)
            return log.add(Outcome.RESTART)
        tick = self._tick
        d_left, d_right = delta[0] * tick, delta[1] * tick
        distance, turn = model.wheel_increment(d_left, d_right, g.track)
        state = self.ekf.x
        F, G = model.jacobians(state, distance, turn, dt)
        n = self.config.odometry
        Q = model.odometry_noise(state, d_left, d_right, dt, track=g.track, tick=tick,
                                 wheel_sigma=n.wheel_travel, lateral_sigma=n.lateral,
                                 turn_rate_sigma=n.turn_rate,
                                 heading_walk=self.config.gyro.heading_random_walk, G=G)
        if not self._predict((distance, turn, dt), F, Q, time):
            return log.add(Outcome.NUMERICAL)
        self._ticks, log.last_time = ticks, time
        # What the gyro update needs to tell a slipping wheel from the wheels' usual noise.
        normal_turn_var = ((n.wheel_travel ** 2 * (abs(d_left) + abs(d_right)) + tick ** 2 / 3.0)
                           / g.track ** 2)
        self._wheel_turn = (turn / dt, normal_turn_var / dt ** 2, G[:, 0].copy(), dt)
        return log.add(Outcome.ACCEPTED)

    def predict(self, time: float) -> bool:
        """Predict to ``time`` (s) without odometry: the chair keeps its ``v`` and ``ω``.

        The node calls this when no WHEEL_ODOM frame came for a period (odometry stale);
        the next frame then only re-baselines the counts. False if ``time`` is not finite.
        """
        if not _finite(time):
            return False
        if time > self.time + _SAME_TIME:
            self._coast(time)
        return True

    def _rebaseline(self, ticks: tuple[int, int], time: float) -> None:
        self._ticks, self.odometry.last_time = ticks, time
        self._coasted_since_odometry = False

    def _coast(self, time: float) -> None:
        dt = time - self.time
        self._omega_before = (self.ekf.x[OMEGA], self.ekf.P[OMEGA, OMEGA], dt)
        state = self.ekf.x
        distance, turn = model.coast_increment(state, dt)
        F, G = model.jacobians(state, distance, turn, dt)
        n = self.config.odometry
        Q = model.coast_noise(state, dt, acceleration=n.coast_acceleration,
                              angular_acceleration=n.coast_angular_acceleration,
                              heading_walk=self.config.gyro.heading_random_walk, G=G)
        self.coasted += 1
        self._coasted_since_odometry = True
        self._wheel_turn = None
        self._predict((distance, turn, dt), model.coast_jacobian(F, G, dt), Q, time)

    def _predict(self, u, F, Q, time) -> bool:
        saved = self.ekf.x.copy(), self.ekf.P.copy()
        self.ekf.F, self.ekf.Q = F, Q
        self.ekf.predict(u=u)
        if not self._healthy(saved):
            return False
        self.time = time
        return True

    def _tick_delta(self, new: int, old: int) -> int:
        return model.tick_delta(new, old, self._modulus)

    # -- updates ------------------------------------------------------------------------------

    def update_yaw_rate(self, time: float, yaw_rate: float) -> Outcome:
        """Update from one gyro sample: the mean yaw rate (rad/s, counter-clockwise) over the
        period ending at ``time`` (s), the period the last prediction covered."""
        log = self.yaw_rate
        if not _finite(time, yaw_rate):
            return log.add(Outcome.NOT_FINITE)
        if abs(yaw_rate) > self.config.gyro.range:
            return log.add(Outcome.OUT_OF_RANGE)
        if not self._current(time):
            return log.add(Outcome.LATE)
        gyro = self.config.gyro
        if self._omega_before is not None:
            omega, variance, dt = self._omega_before
            reach = variance + (gyro.yaw_acceleration * dt) ** 2 + gyro.sigma ** 2
            if not (yaw_rate - omega) ** 2 <= self._gate[1] * reach:
                return log.add(Outcome.GATED)
        z = np.array([float(yaw_rate)])
        outcome = self._update(z, _gyro_jacobian, _gyro_h, self._gyro_R, np.subtract, dof=None)
        if outcome is Outcome.ACCEPTED:
            log.last_time = time
            self._omega_before = None
            self._allow_for_slip(time, float(yaw_rate))
        return log.add(outcome)

    def update_pose_fix(self, fix: PoseFix) -> Outcome:
        """Update from an absolute pose fix (world frame)."""
        log = self.pose_fix
        if not _finite(fix.time, fix.x, fix.y, fix.theta, fix.position_sigma, fix.heading_sigma):
            return log.add(Outcome.NOT_FINITE)
        if fix.position_sigma <= 0 or fix.heading_sigma <= 0:
            return log.add(Outcome.OUT_OF_RANGE)
        if not self._current(fix.time):
            return log.add(Outcome.LATE)
        R = np.diag([fix.position_sigma ** 2, fix.position_sigma ** 2, fix.heading_sigma ** 2])
        z = np.array([fix.x, fix.y, wrap_angle(fix.theta)], dtype=float)
        outcome = self._update(z, _fix_jacobian, _fix_h, R, _pose_residual, dof=3)
        if outcome is Outcome.GATED:
            self._fixes_gated_in_row += 1
            if self._fixes_gated_in_row >= self.config.gate.relocalise_after:
                outcome = self._relocalise(z, R)
        if outcome in (Outcome.ACCEPTED, Outcome.RELOCALISED):
            self._fixes_gated_in_row = 0
            log.last_time = fix.time
        return log.add(outcome)

    def _current(self, time: float) -> bool:
        """Bring the filter up to a measurement at ``time`` (coasting if it is ahead); False if
        the measurement is older than the filter by more than the ``late`` timeout."""
        if time > self.time + _SAME_TIME:
            self._coast(time)
        return self.time - time <= self.config.timeouts.late

    def _update(self, z, HJacobian, Hx, R, residual, dof: int | None) -> Outcome:
        """filterpy's update, gated at ``dof`` degrees of freedom (None: gated already).

        filterpy computes the innovation ``y`` and ``S⁻¹`` on its way; the gate reads them
        and undoes an update that falls outside it (rare, so cheaper than computing twice).
        """
        ekf = self.ekf
        saved = ekf.x.copy(), ekf.P.copy()
        try:
            ekf.update(z, HJacobian, Hx, R=R, residual=residual)
        except (np.linalg.LinAlgError, ValueError):  # S singular or not finite
            ekf.x, ekf.P = saved
            self.numerical_faults += 1
            return Outcome.NUMERICAL
        if dof is not None and not float(ekf.y @ ekf.SI @ ekf.y) <= self._gate[dof]:
            ekf.x, ekf.P = saved
            return Outcome.GATED
        ekf.x[THETA] = wrap_angle(ekf.x[THETA])
        return Outcome.ACCEPTED if self._healthy(saved) else Outcome.NUMERICAL

    def _relocalise(self, z, R) -> Outcome:
        saved = self.ekf.x.copy(), self.ekf.P.copy()
        self.ekf.x[POSE] = z
        P = self.ekf.P
        P[POSE, :] = 0.0
        P[:, POSE] = 0.0
        P[POSE, POSE] = R
        return Outcome.RELOCALISED if self._healthy(saved) else Outcome.NUMERICAL

    def _allow_for_slip(self, time: float, yaw_rate: float) -> None:
        """Widen the distance uncertainty when the gyro shows that a wheel slipped."""
        if self._wheel_turn is None:
            return
        wheel_rate, wheel_var, distance_column, dt = self._wheel_turn
        self._wheel_turn = None
        mismatch = yaw_rate - wheel_rate
        if mismatch ** 2 <= self._gate[1] * (wheel_var + self.config.gyro.sigma ** 2):
            if time - self._last_slip > _SLIP_EPISODE_GAP:
                self._slip_distance = 0.0
            return
        self.slip_samples += 1
        self._last_slip = time
        # One slipping wheel turning |mismatch|·b faster than the ground moves the axle midpoint
        # half that; the error of an episode is one error, so its σ grows with its sum.
        slipped = abs(mismatch) * self.config.geometry.track * 0.5 * dt
        before, self._slip_distance = self._slip_distance, self._slip_distance + slipped
        variance = self._slip_distance ** 2 - before ** 2
        saved = self.ekf.x.copy(), self.ekf.P.copy()
        self.ekf.P = self.ekf.P + variance * np.outer(distance_column, distance_column)
        self._healthy(saved)

    def _healthy(self, saved: tuple[np.ndarray, np.ndarray]) -> bool:
        """Symmetrise P; keep the step if x is finite and P positive definite, else undo it."""
        ekf = self.ekf
        P = ekf.P = 0.5 * (ekf.P + ekf.P.T)
        # A sum is finite only if every term is; Cholesky (LAPACK potrf) succeeds only if P is
        # positive definite.
        if math.isfinite(ekf.x.sum() + P.sum()) and self._cholesky(P)[1] == 0:
            return True
        ekf.x, ekf.P = saved
        self.numerical_faults += 1
        return False


def _finite(*values) -> bool:
    """Every value a finite real number (not a string, not a bool, not None)."""
    for v in values:
        kind = type(v)
        if kind is not float and kind is not int and (
                kind is bool or not isinstance(v, numbers.Real)):
            return False
        if not math.isfinite(v):
            return False
    return True
