"""Independent reference solvers for the sequencer's problem (paper eq. 1–8), for the tests.

Written from the problem statement only, sharing no code with
``wheelchair_sim.navigation.sequencer``: the whole horizon is one equality-constrained
quadratic program in the stacked unknowns ``z = [X(0) … X(M), U_a(0) … U_a(M-1)]``::

    minimise   1/2 Σ_{k=0}^{M} (X(k) - X^r(k))^T Q(k) (X(k) - X^r(k)) + 1/2 Σ_{k<M} U_a^T R(k) U_a
    subject to X(0) = x0,  X(k+1) - A(k) X(k) - B_a(k) U_a(k) = B_h(k) U_h(k)

``batch_kkt`` solves its KKT system (sparse LU, with iterative refinement); ``batch_least_squares``
eliminates the states and solves the condensed least-squares problem (fine for short horizons
and tame ``A``; powers of an unstable ``A`` ruin it for long ones).
"""
from __future__ import annotations

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla


def stage_matrices(matrix, count):
    matrix = np.asarray(matrix, dtype=float)
    return [matrix] * count if matrix.ndim == 2 else list(matrix)


def weights_over_stages(Q_a, M, Q_final):
    """Q(0) … Q(M) as the problem statement defines them."""
    Q_a = np.asarray(Q_a, dtype=float)
    if Q_a.ndim == 2:
        Q = [Q_a] * (M + 1)
    elif Q_a.shape[0] == M + 1:
        Q = list(Q_a)
    else:
        Q = list(Q_a) + [Q_a[-1]]
    if Q_final is not None:
        Q[M] = np.asarray(Q_final, dtype=float)
    return Q


def human_push(B_h, U_h, M):
    U_h = np.asarray(U_h, dtype=float)
    if U_h.ndim == 1:
        U_h = np.tile(U_h, (M, 1))
    return [B @ u for B, u in zip(stage_matrices(B_h, M), U_h)]


def batch_kkt(A, B_a, B_h, Q_a, R_a, X_ref, U_h, x0, Q_final=None, refinements=3):
    X_ref = np.asarray(X_ref, dtype=float)
    M, n = X_ref.shape[0] - 1, X_ref.shape[1]
    A_k, B_k, R_k = stage_matrices(A, M), stage_matrices(B_a, M), stage_matrices(R_a, M)
    m = B_k[0].shape[1]
    Q = weights_over_stages(Q_a, M, Q_final)
    w = human_push(B_h, U_h, M)
    nx, nu = n * (M + 1), m * M

    H = sp.block_diag(Q + R_k, format="csc")
    h = np.concatenate([Qk @ r for Qk, r in zip(Q, X_ref)] + [np.zeros(nu)])

    rows, cols, vals = [], [], []

    def put(block, r0, c0):
        r, c = np.nonzero(np.ones_like(block, dtype=bool))
        rows.extend(r0 + r), cols.extend(c0 + c), vals.extend(block[r, c])

    put(np.eye(n), 0, 0)
    for k in range(M):
        r0 = n * (k + 1)
        put(np.eye(n), r0, n * (k + 1))
        put(-A_k[k], r0, n * k)
        put(-B_k[k], r0, nx + m * k)
    C = sp.csc_matrix((vals, (rows, cols)), shape=(nx, nx + nu))
    b = np.concatenate([np.asarray(x0, dtype=float)] + w)

    KKT = sp.bmat([[H, C.T], [C, None]], format="csc")
    rhs = np.concatenate([h, b])
    lu = spla.splu(KKT)
    solution = lu.solve(rhs)
    for _ in range(refinements):
        solution += lu.solve(rhs - KKT @ solution)
    X = solution[:nx].reshape(M + 1, n)
    U_a = solution[nx : nx + nu].reshape(M, m)
    U = np.array([B @ u + wk for B, u, wk in zip(B_k, U_a, w)])
    return U_a, U, X


def batch_least_squares(A, B_a, B_h, Q_a, R_a, X_ref, U_h, x0, Q_final=None):
    X_ref = np.asarray(X_ref, dtype=float)
    M, n = X_ref.shape[0] - 1, X_ref.shape[1]
    A_k, B_k, R_k = stage_matrices(A, M), stage_matrices(B_a, M), stage_matrices(R_a, M)
    m = B_k[0].shape[1]
    Q = weights_over_stages(Q_a, M, Q_final)
    w = human_push(B_h, U_h, M)

    # X(k) = free(k) + Σ_j Gamma[k][j] U_a(j): propagate the response column by column.
    free = [np.asarray(x0, dtype=float)]
    for k in range(M):
        free.append(A_k[k] @ free[-1] + w[k])
    Gamma = np.zeros((n * (M + 1), m * M))
    for j in range(M):
        response = B_k[j]
        for k in range(j + 1, M + 1):
            Gamma[n * k : n * (k + 1), m * j : m * (j + 1)] = response
            if k < M:
                response = A_k[k] @ response

    def root(W):  # W = root(W)^T root(W) for symmetric PSD W
        values, vectors = np.linalg.eigh(0.5 * (W + W.T))
        return (vectors * np.sqrt(np.clip(values, 0.0, None))).T

    Wq = sp.block_diag([root(Qk) for Qk in Q]).toarray()
    Wr = sp.block_diag([root(Rk) for Rk in R_k]).toarray()
    target = (X_ref - np.array(free)).ravel()
    design = np.vstack([Wq @ Gamma, Wr])
    goal = np.concatenate([Wq @ target, np.zeros(m * M)])
    U_a = np.linalg.lstsq(design, goal, rcond=None)[0].reshape(M, m)
    X = (np.array(free).ravel() + Gamma @ U_a.ravel()).reshape(M + 1, n)
    U = np.array([B @ u + wk for B, u, wk in zip(B_k, U_a, w)])
    return U_a, U, X


def cost(A, B_a, B_h, Q_a, R_a, X_ref, U_h, x0, U_a, Q_final=None):
    """The functional J of eq. 6–8 for a given ANM control sequence."""
    X_ref = np.asarray(X_ref, dtype=float)
    M = X_ref.shape[0] - 1
    A_k, B_k, R_k = stage_matrices(A, M), stage_matrices(B_a, M), stage_matrices(R_a, M)
    Q = weights_over_stages(Q_a, M, Q_final)
    w = human_push(B_h, U_h, M)
    x = np.asarray(x0, dtype=float)
    total = 0.0
    for k in range(M):
        e = x - X_ref[k]
        total += e @ Q[k] @ e + U_a[k] @ R_k[k] @ U_a[k]
        x = A_k[k] @ x + B_k[k] @ U_a[k] + w[k]
    e = x - X_ref[M]
    return 0.5 * (total + e @ Q[M] @ e)
