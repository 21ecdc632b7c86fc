"""Differential-drive odometry motion model: state, increments, Jacobians and process noise.

State (world frame, REP 103/105): ``s = [x, y, θ, v, ω]``, the drive-axle midpoint (m), the
heading (rad, counter-clockwise from x, in (−π, π]), and the chair's *mean* forward speed (m/s)
and yaw rate (rad/s) over the last prediction interval (``X``, ``Y``, ``THETA``, ``V``,
``OMEGA`` index it). One prediction takes the increment ``u = [Δd, Δψ]`` (m, rad) over ``Δt`` at
the midpoint heading ``θ + Δψ/2`` (:func:`advance`).

- :func:`wheel_increment`: ``u`` from the wheel travels; :func:`tick_delta`: encoder counts
  between two frames, wrapping counters included; :func:`coast_increment`: ``u`` from the
  state's own ``v``, ``ω`` when odometry is stale.
- :func:`jacobians` (``F = ∂s'/∂s``, ``G = ∂s'/∂u``), :func:`coast_jacobian` (``F + G ∂u/∂s``).
- :func:`odometry_noise`, :func:`coast_noise`: the process noise ``Q = G Σ_u Gᵀ`` plus lateral
  slip, tick quantisation and a heading random walk.

The equations, the noise terms and why each is there: docs/estimator.md.
"""
from __future__ import annotations

import math

import numpy as np

X, Y, THETA, V, OMEGA = range(5)
STATE_SIZE = 5
POSE = slice(0, 3)

# F of one prediction before its heading terms: x, y and θ held, v and ω not carried over
_F_HELD = np.zeros((STATE_SIZE, STATE_SIZE))
_F_HELD[X, X] = _F_HELD[Y, Y] = _F_HELD[THETA, THETA] = 1.0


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
    """The state after the increment ``(Δd, Δψ)`` over ``dt`` s (docs/estimator.md §2)."""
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
    F = _F_HELD.copy()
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
    """``variance`` (m²) of a displacement across the chair at the midpoint heading: the 2×2
    block of ``Q`` over ``x``, ``y`` (the rest of that Q is zero)."""
    heading = state[THETA] + 0.5 * turn
    a, b = -math.sin(heading), math.cos(heading)  # the unit vector across the chair
    return np.array([[variance * (a * a), variance * (a * b)],
                     [variance * (b * a), variance * (b * b)]])


def odometry_noise(state: np.ndarray, d_left: float, d_right: float, dt: float, *, track: float,
                   tick: float, wheel_sigma: float, lateral_sigma: float, turn_rate_sigma: float,
                   heading_walk: float, G: np.ndarray) -> np.ndarray:
    """Process noise ``Q`` (5×5) of one encoder prediction (terms: docs/estimator.md §4).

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
    Q[:2, :2] += _lateral(state, (d_right - d_left) / track,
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
