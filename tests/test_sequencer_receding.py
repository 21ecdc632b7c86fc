"""Receding-horizon use of the sequencer (paper §4): re-plan every stage, apply the first control."""
from __future__ import annotations

import numpy as np
import pytest

from wheelchair_sim.navigation import receding_horizon, solve


def random_run(seed, K, n=3, m_a=2, m_h=3, time_varying=False):
    rng = np.random.default_rng(seed)
    shape = (K,) if time_varying else ()
    A = np.eye(n) + 0.2 * rng.standard_normal(shape + (n, n))
    B_a = rng.standard_normal(shape + (n, m_a))
    B_h = rng.standard_normal(shape + (n, m_h))
    W = rng.standard_normal(((K + 1,) if time_varying else ()) + (n, n))
    Q_a = W @ np.swapaxes(W, -1, -2) + 0.1 * np.eye(n)
    V = rng.standard_normal(shape + (m_a, m_a))
    R_a = V @ np.swapaxes(V, -1, -2) + 0.5 * np.eye(m_a)
    return dict(A=A, B_a=B_a, B_h=B_h, Q_a=Q_a, R_a=R_a,
                X_ref=np.cumsum(rng.standard_normal((K + 1, n)), axis=0),
                U_h=rng.standard_normal((K, m_h)), x0=rng.standard_normal(n))


def one_step_law(A, B_a, B_h, Q_next, R, x, u_h, r_next):
    """The M = 1 problem in closed form: min over u of |A x + B_a u + B_h u_h - r|²_Q + |u|²_R."""
    return -np.linalg.solve(R + B_a.T @ Q_next @ B_a, B_a.T @ Q_next @ (A @ x + B_h @ u_h - r_next))


@pytest.mark.parametrize("time_varying", [False, True])
def test_horizon_one_is_the_one_step_law_applied_every_stage(time_varying):
    K = 30
    run = random_run(1, K, time_varying=time_varying)
    plan = receding_horizon(**run, M=1)

    def at(name, k):
        value = run[name]
        return value if value.ndim == 2 else value[k]

    x = run["x0"]
    for k in range(K):
        u = one_step_law(at("A", k), at("B_a", k), at("B_h", k), at("Q_a", k + 1), at("R_a", k),
                         x, run["U_h"][k], run["X_ref"][k + 1])
        np.testing.assert_allclose(plan.U_a[k], u, rtol=1e-9, atol=1e-12)
        x = at("A", k) @ x + at("B_a", k) @ u + at("B_h", k) @ run["U_h"][k]
        np.testing.assert_allclose(plan.X[k + 1], x, rtol=1e-9, atol=1e-12)


def test_the_first_receding_step_is_the_first_step_of_the_full_plan():
    run = random_run(2, 20)
    full = solve(**run)
    receding = receding_horizon(**run, M=20)
    np.testing.assert_allclose(receding.U_a[0], full.U_a[0], rtol=1e-12)
    np.testing.assert_allclose(receding.X[1], full.X[1], rtol=1e-12)


def test_windows_past_the_end_hold_the_last_reference_and_human_signal():
    # Past the run's end the reference stays at its goal; a long horizon then settles there.
    run = random_run(3, 10)
    run["A"] = np.eye(3)
    run["B_a"] = np.eye(3)
    run["R_a"] = 1e-3 * np.eye(3)
    run["U_h"] = np.zeros((10, 3))
    plan = receding_horizon(**run, M=50)
    np.testing.assert_allclose(plan.X[-1], run["X_ref"][-1], atol=1e-2)


def test_plan_shapes_and_the_model():
    run = random_run(4, 12)
    U_a, U, X = receding_horizon(**run, M=3)
    assert U_a.shape == (12, 2) and U.shape == (12, 3) and X.shape == (13, 3)
    for k in range(12):
        np.testing.assert_allclose(X[k + 1], run["A"] @ X[k] + U[k], atol=1e-12)
        np.testing.assert_allclose(U[k], run["B_a"] @ U_a[k] + run["B_h"] @ run["U_h"][k], atol=1e-12)


def test_bad_horizon_and_human_signal_are_refused():
    run = random_run(5, 6)
    for M in (0, -1, 1.5, True):
        with pytest.raises(ValueError, match="^M must"):
            receding_horizon(**run, M=M)
    with pytest.raises(ValueError, match="^U_h must"):
        receding_horizon(**{**run, "U_h": np.zeros((5, 3))}, M=2)
    with pytest.raises(ValueError, match="^A must"):
        receding_horizon(**{**run, "A": np.zeros((4, 3, 3))}, M=2)
