"""Differential-drive odometry motion model: state, increments, Jacobians and process noise.

State (world frame, REP 103/105)::

    s = [x, y, θ, v, ω]

``x``, ``y`` (m) the drive-axle midpoint (``base_link``), ``θ`` (rad, counter-clockwise from x,
wrapped to (−π, π]); ``v`` (m/s, forward) and ``ω`` (rad/s, counter-clockwise) the chair's *mean*
speed and yaw rate over the last prediction interval — the very quantity an integrate-and-dump
gyro sample reports, which is why a gyro update of ``ω`` corrects ``θ`` (through the ``θ``–``ω``
covariance the prediction builds).

One prediction covers an interval ``Δt`` with the increment ``u = [Δd, Δψ]`` (m, rad)::

    θ̄  = θ + Δψ/2                          (midpoint heading, exact for a constant-curvature arc
    x' = x + Δd cos θ̄                        to second order)
    y' = y + Δd sin θ̄
    θ' = θ + Δψ
    v' = Δd / Δt
    ω' = Δψ / Δt

``F = ∂s'/∂s`` and ``G = ∂s'/∂u`` are :func:`jacobians`. The increment comes either

- from the wheel encoders (:func:`wheel_increment`): ``d_L``, ``d_R`` the wheel travels, ``b`` the
  track, ``Δd = (d_L + d_R)/2``, ``Δψ = (d_R − d_L)/b``; it does not depend on ``s``, so ``v``
  and ``ω`` are replaced, not propagated; or
- from the state itself when odometry is stale (:func:`coast_increment`): ``Δd = (v + n_v) Δt``,
  ``Δψ = (ω + n_ω) Δt`` with ``n_v``, ``n_ω`` an unknown speed change (acceleration times
  ``Δt``), so ``F`` gains ``G ∂u/∂s``.

Process noise ``Q = G Σ_u Gᵀ + Q_lateral + Q_heading`` (:func:`odometry_noise`,
:func:`coast_noise`):

- each wheel's travel error has variance ``σ_w² |d|`` (``σ_w`` in m/√m: a random walk in
  distance, so the figure does not depend on the sample rate);
- the wheels' turn ``Δψ`` also carries their tick quantisation (``tick²/3 / b²``: two floors of
  one tick each) and a turn-rate error ``(σ_turn Δt)²`` (``σ_turn`` in rad/s: caster scrub, tyre
  deflection, small slips), some fifty times the gyro's noise, so that the gyro, not the
  wheels, decides the heading;
- a lateral (side-slip, caster scrub) displacement of variance ``σ_lat² (|d_L| + |d_R|)/2``
  across the chair, at the midpoint heading;
- the mean speed ``v`` its tick quantisation ``tick²/12 / Δt²``, which does not accumulate
  into the position (the count itself is exact, so consecutive errors cancel);
- a heading random walk ``q_θ² Δt`` (rad²) for what the gyro update does not model: its bias
  (a few °/h on a consumer MEMS part) wandering over minutes.

The wheel travel noise and the lateral noise are sized on the plant of ``wheelchair_sim``
(pybullet, rigid tyres): millimetres per metre. A real chair's pneumatic tyres and casters want
several times more; see :class:`~wheelchair_sim.estimation.pose_filter.OdometryNoise`.
"""
from __future__ import annotations

import math

import numpy as np

X, Y, THETA, V, OMEGA = range(5)
STATE_SIZE = 5
POSE = slice(0, 3)


def wrap_angle(angle: float) -> float:
    """``angle`` (rad) wrapped to (−π, π]."""
    return angle - 2.0 * math.pi * math.ceil((angle - math.pi) / (2.0 * math.pi))


def tick_delta(new: int, old: int, modulus: int | None = None) -> int:
    """Encoder counts from ``old`` to ``new``; with ``modulus`` (counters that wrap, as
    WHEEL_ODOM's 24-bit ones) the nearest difference either way."""
    delta = new - old
    if modulus:
        half = modulus // 2
        delta = (delta + half) % modulus - half
    return delta


def wheel_increment(d_left: float, d_right: float, track: float) -> tuple[float, float]:
    """``(Δd, Δψ)`` (m, rad) from the left and right wheel travels (m) and the track (m)."""
    return 0.5 * (d_left + d_right), (d_right - d_left) / track


def coast_increment(state: np.ndarray, dt: float) -> tuple[float, float]:
    """``(Δd, Δψ)`` if the chair keeps the speed and yaw rate of its state for ``dt`` s."""
    return state[V] * dt, state[OMEGA] * dt


def advance(state: np.ndarray, distance: float, turn: float, dt: float) -> np.ndarray:
    """The state after the increment ``(Δd, Δψ)`` over ``dt`` s (the model above)."""
    heading = state[THETA] + 0.5 * turn
    return np.array([
        state[X] + distance * math.cos(heading),
        state[Y] + distance * math.sin(heading),
        wrap_angle(state[THETA] + turn),
        distance / dt,
        turn / dt,
    ])


def jacobians(state: np.ndarray, distance: float, turn: float, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """``F = ∂s'/∂s`` (5×5, with ``u`` held) and ``G = ∂s'/∂u`` (5×2) of :func:`advance`."""
    heading = state[THETA] + 0.5 * turn
    c, s = math.cos(heading), math.sin(heading)
    F = np.zeros((STATE_SIZE, STATE_SIZE))
    F[X, X] = F[Y, Y] = F[THETA, THETA] = 1.0
    F[X, THETA] = -distance * s
    F[Y, THETA] = distance * c
    G = np.array([
        [c, -0.5 * distance * s],
        [s, 0.5 * distance * c],
        [0.0, 1.0],
        [1.0 / dt, 0.0],
        [0.0, 1.0 / dt],
    ])
    return F, G


def _lateral(state: np.ndarray, turn: float, variance: float) -> np.ndarray:
    """``variance`` (m²) of a displacement across the chair at the midpoint heading, as a 5×5 Q."""
    heading = state[THETA] + 0.5 * turn
    n = np.array([-math.sin(heading), math.cos(heading)])
    Q = np.zeros((STATE_SIZE, STATE_SIZE))
    Q[:2, :2] = variance * np.outer(n, n)
    return Q


def odometry_noise(state: np.ndarray, d_left: float, d_right: float, dt: float, *, track: float,
                   tick: float, wheel_sigma: float, lateral_sigma: float, turn_rate_sigma: float,
                   heading_walk: float, G: np.ndarray) -> np.ndarray:
    """Process noise ``Q`` (5×5) of one encoder prediction (units and terms as above).

    ``d_left``, ``d_right`` wheel travels (m); ``tick`` one encoder count's travel (m);
    ``wheel_sigma``, ``lateral_sigma`` m/√m; ``turn_rate_sigma`` rad/s; ``heading_walk`` rad/√s;
    ``G`` from :func:`jacobians`.
    """
    var_left = wheel_sigma ** 2 * abs(d_left)
    var_right = wheel_sigma ** 2 * abs(d_right)
    # u = J [d_L, d_R] with J = [[1/2, 1/2], [-1/b, 1/b]]
    var_d = 0.25 * (var_left + var_right)
    cov_d_psi = 0.5 * (var_right - var_left) / track
    var_psi = ((var_left + var_right) + tick ** 2 / 3.0) / track ** 2 + (turn_rate_sigma * dt) ** 2
    sigma_u = np.array([[var_d, cov_d_psi], [cov_d_psi, var_psi]])
    Q = G @ sigma_u @ G.T
    Q += _lateral(state, (d_right - d_left) / track,
                  lateral_sigma ** 2 * 0.5 * (abs(d_left) + abs(d_right)))
    Q[THETA, THETA] += heading_walk ** 2 * dt
    # The interval's mean speed carries the ticks' quantisation (two floors averaged); the
    # position does not, as consecutive quantisation errors cancel (the count is exact).
    Q[V, V] += tick ** 2 / 12.0 / dt ** 2
    return Q


def coast_noise(state: np.ndarray, dt: float, *, acceleration: float, angular_acceleration: float,
                heading_walk: float, G: np.ndarray) -> np.ndarray:
    """Process noise ``Q`` (5×5) of one prediction without odometry: an unknown speed change
    of ``acceleration·Δt`` (m/s² · s) and yaw-rate change of ``angular_acceleration·Δt``."""
    sigma_u = np.diag([(acceleration * dt * dt) ** 2, (angular_acceleration * dt * dt) ** 2])
    Q = G @ sigma_u @ G.T
    Q[THETA, THETA] += heading_walk ** 2 * dt
    return Q


def coast_jacobian(F: np.ndarray, G: np.ndarray, dt: float) -> np.ndarray:
    """``F + G ∂u/∂s`` for the coasting increment ``u = [v Δt, ω Δt]``."""
    F = F.copy()
    F[:, V] += G[:, 0] * dt
    F[:, OMEGA] += G[:, 1] * dt
    return F
