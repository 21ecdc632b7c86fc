"""Pose tracking for a differential drive: Kanayama, Kimura, Miyazaki, Noguchi (1990).

Y. Kanayama, Y. Kimura, F. Miyazaki, T. Noguchi, "A stable tracking control method for an
autonomous mobile robot", Proc. IEEE ICRA 1990, pp. 384–389.

Given a reference configuration ``p_r = (x_r, y_r, θ_r)`` moving with reference speed ``v_r``
(m/s) and yaw rate ``ω_r`` (rad/s), and the measured configuration ``p = (x, y, θ)``, the
error in the chair's own frame is

    e_x =  cos θ (x_r − x) + sin θ (y_r − y)        (ahead, m)
    e_y = −sin θ (x_r − x) + cos θ (y_r − y)        (to the left, m)
    e_θ =  θ_r − θ                                   (rad, wrapped)

and the control law (Kanayama eq. 9) is

    v = v_r cos e_θ + K_x e_x
    ω = ω_r + v_r (K_y e_y + K_θ sin e_θ)

with ``K_x`` (1/s), ``K_y`` (1/m²), ``K_θ`` (1/m) positive.

**Stability** (the paper's Proposition). The error dynamics of a unicycle under this law are

    ė_x = ω e_y − v + v_r cos e_θ,   ė_y = −ω e_x + v_r sin e_θ,   ė_θ = ω_r − ω.

Take ``V = (e_x² + e_y²)/2 + (1 − cos e_θ)/K_y ≥ 0``. Then

    V̇ = e_x (ω e_y − v + v_r cos e_θ) + e_y (−ω e_x + v_r sin e_θ) + sin e_θ (ω_r − ω)/K_y
       = −K_x e_x² + v_r e_y sin e_θ − sin e_θ v_r (K_y e_y + K_θ sin e_θ)/K_y
       = −K_x e_x² − (v_r K_θ / K_y) sin² e_θ  ≤ 0        for v_r ≥ 0.

So ``V`` never grows, and (Kanayama show, for ``v_r`` and ``ω_r`` bounded and ``v_r`` bounded
away from zero) the error converges to zero. Linearised about zero error at constant ``v_r``,
the lateral loop is ``ë_y + v_r K_θ ė_y + v_r² K_y e_y = 0``: critically damped when
``K_θ = 2 √K_y``; the defaults are damped more (see :class:`TrackingGains`). A reference at rest (``v_r = 0``) makes the lateral
and heading gains vanish; ``heading_gain_at_rest`` (1/s) then turns the chair towards the
reference heading on the spot, so a plan that only turns is still followed.

Driving backwards (``v_r < 0``) the law is applied to the mirrored problem (the chair's rear as
its front), which keeps ``V̇ ≤ 0``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import pydantic

from ..config import StrictConfig


class TrackingGains(StrictConfig):
    """Kanayama's gains. The defaults give the lateral loop a natural frequency of √2 rad/s
    at 1 m/s and a damping ratio ``k_θ / 2√k_y`` of 1.4 (overdamped): fast enough to hold a
    path to a few centimetres, slow enough for the drive profile's turn acceleration
    (3 rad/s²). Twice ``k_y``, critically damped (2 rad/s), overshoots against it: off a path
    by 0.15 m the law asks ±2.8 rad/s, the turn rate takes a second to reverse, and the chair
    weaves ±1 rad about a straight plan (``docs/navigator.md``)."""

    k_x: pydantic.PositiveFloat = pydantic.Field(3.0, description="1/s, along-track")
    k_y: pydantic.PositiveFloat = pydantic.Field(2.0, description="1/m², lateral")
    k_theta: pydantic.PositiveFloat = pydantic.Field(3.4, description="1/m, heading (2√k_y: critical)")
    heading_gain_at_rest: pydantic.PositiveFloat = pydantic.Field(
        3.0, description="1/s, heading correction when the reference does not move")


@dataclass(frozen=True)
class TrackingError:
    """The reference's offset in the chair's frame: ahead and to the left (m), heading (rad)."""

    along: float
    lateral: float
    heading: float


def tracking_error(x: float, y: float, theta: float,
                   x_r: float, y_r: float, theta_r: float) -> TrackingError:
    """Kanayama's error of the reference ``(x_r, y_r, θ_r)`` seen from ``(x, y, θ)``."""
    dx, dy = x_r - x, y_r - y
    c, s = math.cos(theta), math.sin(theta)
    return TrackingError(c * dx + s * dy, -s * dx + c * dy,
                         math.remainder(theta_r - theta, 2 * math.pi))


def track(x: float, y: float, theta: float, x_r: float, y_r: float, theta_r: float,
          v_r: float, omega_r: float, gains: TrackingGains) -> tuple[float, float]:
    """Body-frame demand ``(v, ω)`` (m/s, rad/s) that brings the chair onto the reference."""
    e = tracking_error(x, y, theta, x_r, y_r, theta_r)
    if v_r < 0:  # mirror: track with the rear as the front
        v, omega = track(x, y, theta + math.pi, x_r, y_r, theta_r + math.pi, -v_r, omega_r, gains)
        return -v, omega
    v = v_r * math.cos(e.heading) + gains.k_x * e.along
    omega = omega_r + v_r * (gains.k_y * e.lateral + gains.k_theta * math.sin(e.heading))
    if v_r < 1e-3:
        omega += gains.heading_gain_at_rest * math.sin(e.heading)
    return v, omega


def lyapunov(e: TrackingError, gains: TrackingGains) -> float:
    """Kanayama's Lyapunov function ``V = (e_x² + e_y²)/2 + (1 − cos e_θ)/K_y``."""
    return (e.along ** 2 + e.lateral ** 2) / 2 + (1 - math.cos(e.heading)) / gains.k_y
