"""The sequencer's LQ tracking law against an independent batch solution, and its limits.

The batch solvers (``sequencer_batch.py``) stack the whole horizon into one KKT system or one
least-squares problem; the sequencer runs a Riccati recursion. Agreeing to 1e-8 relative on
random problems — unstable and time-varying ``A``, non-square ``B``s, rank-deficient ``Q``,
horizons up to 500 — is the proof that the derivation in ``docs/sequencer.md`` is right.
"""
from __future__ import annotations

import zlib

import numpy as np
import pytest

from sequencer_batch import batch_kkt, batch_least_squares, cost
from wheelchair_sim.navigation.sequencer import Sequencer, kinematic_model, solve


def relative_error(value, reference):
    return float(np.max(np.abs(value - reference)) / np.max(np.abs(reference)))


def random_weight(rng, size, rank=None, floor=0.0):
    W = rng.standard_normal((size, size if rank is None else rank))
    return W @ W.T + floor * np.eye(size)


def random_transition(rng, n, spectral_radius):
    A = rng.standard_normal((n, n))
    return A * (spectral_radius / np.max(np.abs(np.linalg.eigvals(A))))


def random_problem(seed, M, n, m_a, m_h, spectral_radius=1.15, time_varying=False, r_scale=1.0):
    """A random instance; with ``time_varying`` every matrix is a stack over the stages."""
    rng = np.random.default_rng(seed)
    if time_varying:
        A0 = random_transition(rng, n, spectral_radius)
        A = A0 + 0.05 * rng.standard_normal((M, n, n))
        B_a = rng.standard_normal((n, m_a)) + 0.1 * rng.standard_normal((M, n, m_a))
        B_h = rng.standard_normal((M, n, m_h))
        Q_a = np.array([random_weight(rng, n, rank=n - 1) for _ in range(M + 1)])
        R_a = np.array([r_scale * random_weight(rng, m_a, floor=0.1) for _ in range(M)])
    else:
        A = random_transition(rng, n, spectral_radius)
        B_a = rng.standard_normal((n, m_a))
        B_h = rng.standard_normal((n, m_h))
        Q_a = random_weight(rng, n, rank=n - 1)  # PSD, singular
        R_a = r_scale * random_weight(rng, m_a, floor=0.1)
    X_ref = np.cumsum(rng.standard_normal((M + 1, n)), axis=0) * 0.3
    U_h = rng.standard_normal((M, m_h))
    x0 = rng.standard_normal(n)
    return dict(A=A, B_a=B_a, B_h=B_h, Q_a=Q_a, R_a=R_a, X_ref=X_ref, U_h=U_h, x0=x0)


CASES = {
    # name: (n, m_a, m_h, spectral radius of A, time-varying, R_a scale)
    "unstable, fewer ANM inputs than states": (4, 2, 3, 1.15, False, 1.0),
    "unstable, more ANM inputs than states": (3, 5, 2, 1.3, False, 1.0),
    "stable, square": (3, 3, 3, 0.8, False, 1.0),
    "time-varying, unstable, m_a != n": (4, 3, 2, 1.1, True, 1.0),
    "unstable, cheap ANM (R_a ~ 0.01)": (3, 2, 3, 1.2, False, 0.01),
    "unstable, expensive ANM (R_a ~ 1e6)": (3, 2, 3, 1.05, False, 1e6),
}


@pytest.mark.parametrize("M", [1, 5, 50, 500])
@pytest.mark.parametrize("case", list(CASES))
def test_riccati_solution_equals_the_batch_kkt_solution(case, M):
    n, m_a, m_h, radius, time_varying, r_scale = CASES[case]
    problem = random_problem(zlib.crc32(f"{case} M={M}".encode()), M, n, m_a, m_h, radius, time_varying, r_scale)

    plan = solve(**problem)
    U_a, U, X = batch_kkt(**problem)

    assert plan.U_a.shape == (M, m_a) and plan.U.shape == (M, n) and plan.X.shape == (M + 1, n)
    assert relative_error(plan.U_a, U_a) < 1e-8
    assert relative_error(plan.U, U) < 1e-8
    assert relative_error(plan.X, X) < 1e-8


@pytest.mark.parametrize("M", [1, 5, 20])
def test_the_two_batch_solvers_agree(M):
    # The KKT reference is itself checked against the condensed least-squares formulation.
    problem = random_problem(7 + M, M, 4, 2, 3, spectral_radius=1.05, time_varying=True)
    for mine, theirs in zip(batch_kkt(**problem), batch_least_squares(**problem)):
        assert relative_error(mine, theirs) < 1e-8


def test_the_paper_model_agrees_with_the_batch_solution():
    A, B_a, B_h = kinematic_model(0.1)
    rng = np.random.default_rng(3)
    X_ref = np.cumsum(rng.standard_normal((501, 3)), axis=0) * 0.05
    for r in (0.01, 1.0, 1e6):
        problem = dict(A=A, B_a=B_a, B_h=B_h, Q_a=np.eye(3), R_a=r * np.eye(3), X_ref=X_ref,
                       U_h=rng.standard_normal((500, 3)), x0=X_ref[0] + 0.1)
        plan = solve(**problem)
        for mine, theirs in zip(plan, batch_kkt(**problem)):
            assert relative_error(mine, theirs) < 1e-8


def test_no_other_control_sequence_costs_less():
    problem = random_problem(11, 30, 3, 2, 2, spectral_radius=1.1)
    plan = solve(**problem)
    best = cost(**problem, U_a=plan.U_a)
    rng = np.random.default_rng(12)
    for _ in range(20):
        nudged = plan.U_a + 1e-3 * rng.standard_normal(plan.U_a.shape)
        assert cost(**problem, U_a=nudged) > best


def test_plan_is_consistent_with_the_model():
    problem = random_problem(5, 40, 4, 3, 2, time_varying=True)
    U_a, U, X = solve(**problem)
    A, B_a, B_h, U_h = problem["A"], problem["B_a"], problem["B_h"], problem["U_h"]
    np.testing.assert_allclose(X[0], problem["x0"], rtol=0, atol=0)
    for k in range(40):
        np.testing.assert_allclose(U[k], B_a[k] @ U_a[k] + B_h[k] @ U_h[k], rtol=1e-12, atol=1e-12)  # eq. 2
        np.testing.assert_allclose(X[k + 1], A[k] @ X[k] + U[k], rtol=1e-10, atol=1e-10)  # eq. 1


def test_terminal_weight_can_be_given_three_ways():
    problem = random_problem(21, 8, 3, 2, 3)
    Q, Q_end = problem["Q_a"], 5.0 * np.eye(3)
    by_argument = solve(**{**problem, "Q_final": Q_end})
    by_stack = solve(**{**problem, "Q_a": np.array([Q] * 8 + [Q_end])})
    assert relative_error(by_stack.X, by_argument.X) < 1e-12
    # A stack of M weights: the terminal weight defaults to the last of them.
    default = solve(**{**problem, "Q_a": np.array([Q] * 8)})
    assert relative_error(default.X, solve(**problem).X) < 1e-12
    # ... and the terminal weight matters.
    assert relative_error(by_argument.X, default.X) > 1e-6
    reference = batch_kkt(**{**problem, "Q_final": Q_end})
    assert relative_error(by_argument.U_a, reference[0]) < 1e-8


def test_a_constant_human_signal_can_be_given_once():
    problem = random_problem(2, 10, 3, 3, 3)
    held = problem["U_h"][0]
    once = solve(**{**problem, "U_h": held})
    every_stage = solve(**{**problem, "U_h": np.tile(held, (10, 1))})
    np.testing.assert_array_equal(once.U_a, every_stage.U_a)


def test_a_sequencer_plans_again_without_a_new_riccati_sweep():
    problem = random_problem(4, 60, 3, 2, 3)
    matrices = {key: problem[key] for key in ("A", "B_a", "B_h", "Q_a", "R_a")}
    sequencer = Sequencer(**matrices, M=60)
    rng = np.random.default_rng(0)
    for _ in range(3):
        X_ref, U_h, x0 = rng.standard_normal((61, 3)), rng.standard_normal((60, 3)), rng.standard_normal(3)
        plan = sequencer.plan(X_ref, U_h, x0)
        U_a, _, X = batch_kkt(**matrices, X_ref=X_ref, U_h=U_h, x0=x0)
        assert relative_error(plan.U_a, U_a) < 1e-8 and relative_error(plan.X, X) < 1e-8


def test_expensive_anm_leaves_the_human_alone():
    # R_a -> infinity: U_a* -> 0 (as 1/R_a) and U -> B_h U_h (paper §2.2.2, last paragraph).
    problem = random_problem(8, 50, 3, 2, 3, spectral_radius=0.95)
    B_h, U_h = problem["B_h"], problem["U_h"]
    sizes, gaps = [], []
    for r in (1e6, 1e8, 1e10):
        plan = solve(**{**problem, "R_a": r * np.eye(2)})
        sizes.append(np.max(np.abs(plan.U_a)))
        gaps.append(np.max(np.abs(plan.U - U_h @ B_h.T)))
    assert sizes[2] < 1e-7 and gaps[2] < 1e-7
    assert sizes[1] / sizes[0] == pytest.approx(1e-2, rel=1e-3)
    assert sizes[2] / sizes[1] == pytest.approx(1e-2, rel=1e-3)
    assert gaps[1] / gaps[0] == pytest.approx(1e-2, rel=1e-3)


def test_cheap_anm_tracks_the_reference():
    # R_a -> 0 with a B_a that can reach any state in one stage: X(k) -> X^r(k) for k >= 1.
    problem = random_problem(9, 50, 3, 3, 3, spectral_radius=1.2)
    deviations = []
    for r in (1e-4, 1e-6, 1e-8):
        plan = solve(**{**problem, "Q_a": np.eye(3), "R_a": r * np.eye(3)})
        deviations.append(np.max(np.abs(plan.X[1:] - problem["X_ref"][1:])))
    assert deviations[2] < 1e-5
    assert deviations[0] > deviations[1] > deviations[2]


def test_paper_model_is_the_integrator_of_eq_3_to_5():
    A, B_a, B_h = kinematic_model(0.1)
    np.testing.assert_array_equal(A, np.eye(3))
    np.testing.assert_array_equal(B_a, 0.1 * np.eye(3))
    np.testing.assert_array_equal(B_h, B_a)
    with pytest.raises(ValueError, match="dt"):
        kinematic_model(0.0)


def paper_law(A, B_a, B_h, Q, R, X_ref, U_h, x0, corrected=True):
    """Eq. 13–19 in the paper's own notation (time-invariant), corrected or as printed.

    Corrected: F(k) = [I + B_a R_a^{-1} B_a^T S(k+1)]^{-1} (eq. 15) and a minus sign before the
    second term of eq. 19. As printed: F(k) = I + B_a R_a^{-1} S(k+1) and a plus sign.
    """
    M, n = len(X_ref) - 1, len(x0)
    I, R_inv = np.eye(n), np.linalg.inv(R)
    S, V = [None] * (M + 1), [None] * (M + 1)
    S[M], V[M] = Q, Q @ X_ref[M]  # eq. 12
    F = [None] * M
    for k in range(M - 1, -1, -1):
        if corrected:
            F[k] = np.linalg.inv(I + B_a @ R_inv @ B_a.T @ S[k + 1])  # eq. 15
            sign = -1.0
        else:
            F[k] = I + B_a @ R_inv @ S[k + 1]
            sign = +1.0
        S[k] = A.T @ S[k + 1] @ F[k] @ A + Q  # eq. 18
        V[k] = (Q @ X_ref[k] + A.T @ V[k + 1]
                + sign * A.T @ S[k + 1] @ F[k] @ B_a @ R_inv @ B_a.T @ V[k + 1]
                - A.T @ S[k + 1] @ F[k] @ B_h @ U_h[k])  # eq. 19
    X, U_a = [np.asarray(x0, dtype=float)], []
    for k in range(M):
        F_a = -R_inv @ B_a.T @ S[k + 1] @ F[k] @ A  # eq. 14
        F_h = -R_inv @ B_a.T @ S[k + 1] @ F[k] @ B_h  # eq. 16
        F_v = R_inv @ B_a.T @ (I - S[k + 1] @ F[k] @ B_a @ R_inv @ B_a.T)  # eq. 17
        U_a.append(F_a @ X[k] + F_h @ U_h[k] + F_v @ V[k + 1])  # eq. 13
        X.append(A @ X[k] + B_a @ U_a[k] + B_h @ U_h[k])  # eq. 1, 2
    return np.array(U_a), np.array(X)


def test_corrected_paper_equations_give_the_same_plan_and_the_printed_ones_do_not():
    A, B_a, B_h = kinematic_model(0.1)
    rng = np.random.default_rng(13)
    X_ref = np.cumsum(rng.standard_normal((101, 3)), axis=0) * 0.05
    U_h = rng.standard_normal((100, 3)) * 0.3
    for r in (0.01, 1.0):
        problem = dict(A=A, B_a=B_a, B_h=B_h, Q_a=np.eye(3), R_a=r * np.eye(3), X_ref=X_ref, U_h=U_h,
                       x0=X_ref[0] + 0.2)
        plan = solve(**problem)
        U_a, X = paper_law(A, B_a, B_h, np.eye(3), r * np.eye(3), X_ref, U_h, problem["x0"])
        assert relative_error(plan.U_a, U_a) < 1e-8 and relative_error(plan.X, X) < 1e-8
        with np.errstate(all="ignore"):  # as printed, S(k) grows without bound
            U_a_printed, X_printed = paper_law(A, B_a, B_h, np.eye(3), r * np.eye(3), X_ref, U_h,
                                               problem["x0"], corrected=False)
        assert not np.all(np.isfinite(X_printed)) or relative_error(X_printed, X) > 1e-2
    # Non-identity, non-square matrices: the corrected equations still hold.
    problem = random_problem(14, 40, 4, 2, 3, spectral_radius=1.1)
    U_a, X = paper_law(problem["A"], problem["B_a"], problem["B_h"], problem["Q_a"], problem["R_a"],
                       problem["X_ref"], problem["U_h"], problem["x0"])
    plan = solve(**problem)
    assert relative_error(plan.U_a, U_a) < 1e-8 and relative_error(plan.X, X) < 1e-8


@pytest.mark.parametrize("r", [0.01, 1.0, 1e6])
def test_riccati_matrices_are_those_of_eq_18_at_every_stage(r):
    # The sweep may stop early once S(k) is a fixed point; every stage must still be eq. 18.
    A, B_a, B_h = kinematic_model(0.1)
    R, M = r * np.eye(3), 500
    sequencer = Sequencer(A, B_a, B_h, np.eye(3), R, M)
    S = np.eye(3)
    for k in range(M - 1, -1, -1):
        F = np.linalg.inv(np.eye(3) + B_a @ np.linalg.inv(R) @ B_a.T @ S)  # eq. 15
        K = np.linalg.inv(R) @ B_a.T @ S @ F @ A  # -F_a, eq. 14
        S = A.T @ S @ F @ A + np.eye(3)  # eq. 18
        assert relative_error(sequencer.S[k], S) < 1e-12
        assert relative_error(sequencer.K[k], K) < 1e-12
