"""Kanayama's tracking law: its Lyapunov function never grows, and the chair converges."""
import math

import numpy as np
import pytest

from wheelchair_sim.navigation.execution import TimedPlan
from wheelchair_sim.navigation.tracking import TrackingGains, lyapunov, track, tracking_error

GAINS = TrackingGains()


def unicycle(pose, v, omega, dt):
    x, y, theta = pose
    return np.array([x + v * math.cos(theta) * dt, y + v * math.sin(theta) * dt, theta + omega * dt])


def reference_on_circle(t, radius=2.0, speed=1.0):
    a = speed * t / radius
    return np.array([radius * math.sin(a), radius - radius * math.cos(a), a]), speed, speed / radius


@pytest.mark.parametrize("seed", range(20))
def test_the_lyapunov_function_never_grows_and_the_error_vanishes(seed):
    rng = np.random.default_rng(seed)
    pose = np.array([*rng.uniform(-0.5, 0.5, 2), rng.uniform(-1.2, 1.2)])
    dt, values = 0.001, []
    for k in range(12000):
        reference, v_r, omega_r = reference_on_circle(k * dt)
        v, omega = track(*pose, *reference, v_r, omega_r, GAINS)
        values.append(lyapunov(tracking_error(*pose, *reference), GAINS))
        pose = unicycle(pose, v, omega, dt)
    # V̇ = −K_x e_x² − (v_r K_θ/K_y) sin² e_θ ≤ 0; the Euler steps of this check add O(dt²)
    assert np.all(np.diff(values) <= 0.2 * dt ** 2)
    assert values[-1] < 1e-4 * max(values[0], 1e-3)


def test_a_reference_at_rest_turns_the_chair_on_the_spot():
    v, omega = track(0, 0, 0.0, 0, 0, 1.0, 0.0, 0.0, GAINS)
    assert v == pytest.approx(0.0) and omega > 0


def test_driving_backwards_tracks_too():
    pose = np.array([0.0, 0.2, 0.0])
    for k in range(5000):
        reference = np.array([-0.5 * k * 0.002, 0.0, 0.0])
        v, omega = track(*pose, *reference, -0.5, 0.0, GAINS)
        pose = unicycle(pose, v, omega, 0.002)
    assert abs(pose[1]) < 0.01 and abs(pose[2]) < 0.01 and pose[0] < -4.0


def test_a_plan_gives_its_reference_and_rates_between_stages():
    X = np.array([[0.0, 0.0, 0.0], [0.1, 0.0, 0.1], [0.2, 0.01, 0.2]])
    plan = TimedPlan(start=1.0, dt=0.1, X=X)
    x, y, theta, v_r, omega_r = plan.reference(1.05)
    assert (x, y, theta) == pytest.approx((0.05, 0.0, 0.05))
    assert v_r == pytest.approx(math.cos(0.05), rel=1e-6) and omega_r == pytest.approx(1.0)
    assert plan.reference(9.0)[3:] == (0.0, 0.0)  # beyond its end: stand still at its end
