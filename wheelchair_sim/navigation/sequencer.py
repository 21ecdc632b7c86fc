"""Sequencer layer: optimal-control collaborative planning (Kelouwani 2013, §2.2, eq. 1–19).

The human and the autonomous navigation module (ANM) both push the chair; the sequencer picks
the ANM's control ``U_a`` so that the team follows the DL's reference path while the human's
control signal ``U_h`` (known, exogenous) is taken as given.

Model (eq. 1–2), stages ``k = 0 … M-1``, state ``X`` of size ``n``::

    X(k+1) = A(k) X(k) + U(k),      U(k) = B_a(k) U_a(k) + B_h(k) U_h(k)

Cost (eq. 6–8; the paper's ``U_h^T R_h U_h`` term is a constant here and drops out)::

    J = 1/2 Σ_{k<M} [ (X(k) - X^r(k))^T Q_a(k) (X(k) - X^r(k)) + U_a(k)^T R_a(k) U_a(k) ]
      + 1/2 (X(M) - X^r(M))^T Q_a(M) (X(M) - X^r(M))

Solution: finite-horizon LQ tracking with a known exogenous input. Write ``w(k) = B_h U_h``,
``B = B_a``, ``R = R_a``, ``Q = Q_a``. The value function is ``1/2 X^T S(k) X - v(k)^T X + c``
and, sweeping backwards from ``S(M) = Q(M)``, ``v(M) = Q(M) X^r(M)`` (eq. 12)::

    G(k)   = R(k) + B(k)^T S(k+1) B(k)                         (m_a × m_a, positive definite)
    K(k)   = G(k)^{-1} B(k)^T S(k+1) A(k)                      feedback gain, = -F_a (eq. 14)
    Φ(k)   = A(k) - B(k) K(k)                                  closed loop
    S(k)   = Q(k) + Φ(k)^T S(k+1) Φ(k) + K(k)^T R(k) K(k)      Riccati, = eq. 18 (Joseph form)
    z(k)   = v(k+1) - S(k+1) w(k)
    v(k)   = Q(k) X^r(k) + Φ(k)^T z(k)                         affine sweep, eq. 19 corrected
    U_a*(k) = -K(k) X(k) + G(k)^{-1} B(k)^T z(k)                optimal law, eq. 13

then forwards from ``X(0) = x0``: ``X(k+1) = A X + B U_a* + w``. The full derivation, its
cross-references to eq. 9–19 and what the printed eq. 13–19 get wrong (eq. 15 lacks an inverse
and a ``B_a^T``; the second term of eq. 19 has the wrong sign) are in ``docs/sequencer.md``.
It is proven in ``tests/test_sequencer.py`` against the same cost stacked over the whole horizon
as one KKT system.

Cost of a plan: the Riccati sweep depends only on ``(A, B_a, Q_a, R_a, M)``, not on the reference,
the human signal or the pose. ``Sequencer`` does that sweep once; ``Sequencer.plan`` then costs
two banded triangular solves, so a node can re-plan every ΔT on the latest pose and joystick.
``solve`` is the one-shot form.

Units: whatever the caller's model uses; with ``kinematic_model(ΔT)`` (the paper's eq. 3–5)
``X = [x, y, θ]`` in m, m, rad (world frame) and ``U_a``, ``U_h`` are world-frame rates in m/s,
m/s, rad/s; ``U = B_a U_a + B_h U_h`` is then the configuration change over one stage.

The mode knob (paper §2.1, §3.3): ``R_a`` presets per ``Mode``; the DL's confidence mapped to
``R_a``, and the share of the human's push a law lets through, are the authority curve's
(:mod:`~wheelchair_sim.navigation.authority`).
"""
from __future__ import annotations

import enum
from typing import NamedTuple

import numpy as np
from scipy.linalg import lapack

# An asymmetry below this fraction of a weight's largest entry is round-off, not a mistake.
_SYMMETRY_RTOL = 1e-10
# A PSD weight may have eigenvalues down to -this fraction of its largest one (round-off).
_PSD_RTOL = 1e-10
# A PD weight needs its smallest eigenvalue above this fraction of its largest one.
_PD_RTOL = 1e-14


class Plan(NamedTuple):
    """A collaborative plan over ``M`` stages.

    ``U_a`` (M, m_a): the ANM's optimal control ``U_a*(k)``; ``U`` (M, n): the collaborative
    signal ``B_a U_a* + B_h U_h`` (eq. 2); ``X`` (M+1, n): the planned configurations
    ``X(0) = x0 … X(M)`` handed to the execution layer.
    """

    U_a: np.ndarray
    U: np.ndarray
    X: np.ndarray


# --------------------------------------------------------------------------- input checks


def _real_array(name: str, value) -> np.ndarray:
    if np.iscomplexobj(value):
        raise ValueError(f"{name} must be real, got complex values")
    try:
        array = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as error:
        raise ValueError(f"{name} must be a real numeric array: {error}") from None
    if not np.all(np.isfinite(array)):
        first = tuple(int(i) for i in np.argwhere(~np.isfinite(array))[0])
        raise ValueError(f"{name} contains NaN or infinity (first at index {first})")
    return array


def _matrix(name: str, value, shape: tuple[int, int] | None, stage_counts: tuple[int, ...]) -> np.ndarray:
    """``value`` as a stack ``(stages, rows, cols)``: one matrix (stages = 1) or one per stage.

    ``shape`` None accepts any 2-D shape (used for the argument that fixes the dimensions).
    """
    array = _real_array(name, value)
    if array.ndim == 2:
        array = array[np.newaxis]
    elif array.ndim != 3 or array.shape[0] not in stage_counts:
        one = f"one matrix{'' if shape is None else f' of shape {shape}'}"
        counts = " or ".join(str(c) for c in stage_counts)
        stack = f" or a stack of {counts} with a leading stage axis" if stage_counts else ""
        raise ValueError(f"{name} must be {one}{stack}; got shape {array.shape}")
    if shape is not None and array.shape[1:] != shape:
        raise ValueError(f"{name} must have matrices of shape {shape}, got shape {array.shape}")
    return array


def _at(stack: np.ndarray, k: int) -> str:
    return "" if stack.shape[0] == 1 else f"[{k}]"


def _symmetric_weight(name: str, stack: np.ndarray, definite: bool) -> np.ndarray:
    """Check a stack of weights is symmetric PSD (``definite``: PD); return it symmetrised."""
    transpose = stack.transpose(0, 2, 1)
    scale = np.max(np.abs(stack), axis=(1, 2))
    asymmetry = np.max(np.abs(stack - transpose), axis=(1, 2))
    bad = asymmetry > _SYMMETRY_RTOL * scale
    if bad.any():
        k = int(np.argmax(bad))
        raise ValueError(
            f"{name}{_at(stack, k)} must be symmetric; largest |W - W^T| is {asymmetry[k]:.3g} "
            f"against entries up to {scale[k]:.3g}"
        )
    symmetric = 0.5 * (stack + transpose)
    eigenvalues = np.linalg.eigvalsh(symmetric)
    smallest, largest = eigenvalues[:, 0], np.max(np.abs(eigenvalues), axis=1)
    if definite:
        bad = ~(smallest > _PD_RTOL * largest)
        kind = "positive definite"
    else:
        bad = smallest < -_PSD_RTOL * largest
        kind = "positive semidefinite"
    if bad.any():
        k = int(np.argmax(bad))
        raise ValueError(
            f"{name}{_at(stack, k)} must be symmetric {kind}; its smallest eigenvalue is "
            f"{smallest[k]:.3g} (largest magnitude {largest[k]:.3g})"
        )
    return symmetric


def _horizon(M) -> int:
    if isinstance(M, bool) or not isinstance(M, (int, np.integer)):
        raise ValueError(f"M must be an integer number of stages >= 1, got {M!r}")
    if M < 1:
        raise ValueError(f"M must be >= 1 stage, got {M}")
    return int(M)


def _stages(stack: np.ndarray, count: int) -> np.ndarray:
    """A read-only view with exactly ``count`` stages (a single matrix is broadcast)."""
    return np.broadcast_to(stack, (count,) + stack.shape[1:]) if stack.shape[0] == 1 else stack


def _apply(matrices: np.ndarray, vectors: np.ndarray) -> np.ndarray:
    """``matrices[k] @ vectors[k]`` for every stage; one matrix is shared by all stages."""
    if matrices.shape[0] == 1:
        return vectors @ matrices[0].T
    return np.einsum("kij,kj->ki", matrices, vectors)


# --------------------------------------------------------------------------- the sequencer


class Sequencer:
    """The sequencer's LQ tracking law for one model, weights and horizon ``M``.

    Construction runs the backward Riccati sweep (eq. 14, 15, 18), which does not depend on the
    reference, the human signal or the pose; ``plan`` then solves for any of those cheaply.

    Arguments (each matrix is one matrix for every stage, or a stack with a leading stage axis):

    - ``A`` (M, n, n): state transition, any (also unstable) matrix (eq. 1, 3).
    - ``B_a`` (M, n, m_a), ``B_h`` (M, n, m_h): input matrices of the ANM and the human (eq. 2,
      4, 5); need not be square.
    - ``Q_a`` (M or M+1, n, n): symmetric PSD tracking weight (eq. 7). With M+1 stages the last
      is the terminal weight ``Q_a(M)`` (eq. 8).
    - ``R_a`` (M, m_a, m_a): symmetric positive definite ANM weight (eq. 7) — the mode knob.
    - ``M``: horizon, stages ``k = 0 … M-1``, integer >= 1.
    - ``Q_final`` (n, n): terminal weight ``Q_a(M)``; default ``Q_a[M]`` for an M+1 stack, else
      the last given ``Q_a`` (the paper uses ``Q_a(M) = Q_a``).

    Bad input raises ``ValueError`` naming the argument (and the stage, for stacks).
    """

    def __init__(self, A, B_a, B_h, Q_a, R_a, M, Q_final=None):
        M = _horizon(M)
        A = _matrix("A", A, None, (M,))
        n = A.shape[1]
        if A.shape[2] != n:
            raise ValueError(f"A must be square (n × n), got matrices of shape {A.shape[1:]}")
        B_a = _matrix("B_a", B_a, None, (M,))
        if B_a.shape[1] != n:
            raise ValueError(f"B_a must have n = {n} rows like A, got matrices of shape {B_a.shape[1:]}")
        m_a = B_a.shape[2]
        B_h = _matrix("B_h", B_h, None, (M,))
        if B_h.shape[1] != n:
            raise ValueError(f"B_h must have n = {n} rows like A, got matrices of shape {B_h.shape[1:]}")
        Q_a = _symmetric_weight("Q_a", _matrix("Q_a", Q_a, (n, n), (M, M + 1)), definite=False)
        R_a = _symmetric_weight("R_a", _matrix("R_a", R_a, (m_a, m_a), (M,)), definite=True)
        if Q_final is not None:
            Q_M = _symmetric_weight("Q_final", _matrix("Q_final", Q_final, (n, n), ()), definite=False)[0]
        else:
            Q_M = Q_a[-1]
        # Q over stages 0 … M; the weight on X(0) never changes the optimum, only S(0).
        Q = np.concatenate([_stages(Q_a[:M] if Q_a.shape[0] > 1 else Q_a, M), Q_M[np.newaxis]])
        self._Q_stationary = Q_a.shape[0] == 1

        self.M, self.n, self.m_a, self.m_h = M, n, m_a, B_h.shape[2]
        self.A, self.B_a, self.B_h, self.Q, self.R_a = A, B_a, B_h, Q, R_a
        self._riccati_sweep()
        self._band_matrices()

    def _riccati_sweep(self) -> None:
        M, n, m = self.M, self.n, self.m_a
        A, B, R = _stages(self.A, M), _stages(self.B_a, M), _stages(self.R_a, M)
        S = np.empty((M + 1, n, n))
        K = np.empty((M, m, n))
        L = np.empty((M, m, n))
        Phi = np.empty((M, n, n))
        S[M] = self.Q[M]  # eq. 12: λ(M) = Q_a(M) (X(M) - X^r(M))
        rhs = np.empty((m, 2 * n))
        overflow = False
        # With the same matrices at every stage, once S(k) = S(k+1) bit for bit every earlier
        # stage repeats stage k exactly; the paper's model gets there in tens of stages.
        stationary = all(x.shape[0] == 1 for x in (self.A, self.B_a, self.R_a)) and self._Q_stationary
        with np.errstate(over="ignore", invalid="ignore"):
            for k in range(M - 1, -1, -1):
                S_next, A_k, B_k, R_k = S[k + 1], A[k], B[k], R[k]
                SB = S_next @ B_k
                G = R_k + B_k.T @ SB
                # K = G^{-1} B^T S A (feedback) and L = G^{-1} B^T (feed-forward) in one
                # Cholesky solve; G is symmetric positive definite because R_a is.
                np.matmul(SB.T, A_k, out=rhs[:, :n])
                rhs[:, n:] = B_k.T
                _, gains, info = lapack.dposv(G, rhs)
                if info != 0 and not np.all(np.isfinite(G)):
                    overflow = True  # reported below
                    break
                if info != 0:
                    raise ValueError(
                        f"R_a: R_a + B_a^T S B_a lost positive definiteness at stage {k} "
                        "(weights too ill-conditioned)"
                    )
                K[k], L[k] = gains[:, :n], gains[:, n:]
                Phi[k] = A_k - B_k @ K[k]
                # Joseph form of eq. 18: a sum of PSD terms, so S stays PSD under round-off.
                S_k = self.Q[k] + Phi[k].T @ (S_next @ Phi[k]) + K[k].T @ (R_k @ K[k])
                S[k] = 0.5 * (S_k + S_k.T)
                if stationary and np.array_equal(S[k], S[k + 1]):
                    S[:k], K[:k], L[:k], Phi[:k] = S[k], K[k], L[k], Phi[k]
                    break
        if overflow or not np.all(np.isfinite(S)):
            raise ValueError(
                "A, B_a: the Riccati recursion overflowed over the horizon; the unstable part of A "
                "cannot be steered by B_a (not stabilisable) or the weights are too extreme"
            )
        for array in (S, K, L, Phi):
            array.setflags(write=False)
        #: S(k), k = 0 … M: the value function's Hessian (eq. 18).
        self.S = S
        #: K(k): the optimal feedback, U_a*(k) = -K(k) X(k) + feed-forward (K = -F_a, eq. 14).
        self.K = K
        self._L, self._Phi = L, Phi
        # Φ(k)^T S(k+1), used by the affine sweep.
        self._PhiT_S = np.matmul(Phi.transpose(0, 2, 1), S[1:])

    def _band_matrices(self) -> None:
        """LAPACK band storage of the two block-bidiagonal recurrences ``plan`` solves.

        Backward: v(k) - Φ(k)^T v(k+1) = c(k) for k = 1 … M-1, v(M) given: upper triangular.
        Forward:  X(k+1) - Φ(k) X(k) = e(k) for k = 0 … M-1, X(0) given: lower triangular.
        Solving these with one banded triangular solve each is the same back/forward
        substitution as a Python loop over k, without the per-stage interpreter overhead.
        """
        M, n = self.M, self.n
        kd = 2 * n - 1
        p, q = np.meshgrid(np.arange(n), np.arange(n), indexing="ij")
        upper = np.zeros((kd + 1, M * n))
        upper[kd] = 1.0
        blocks = np.arange(M - 1)[:, None, None]  # row block b holds v(b+1)
        # entry (b n + p, (b+1) n + q) = -Φ(b+1)[q, p]  ->  ab[kd + i - j, j]
        upper[n - 1 + p - q, (blocks + 1) * n + q] = -self._Phi[1:].transpose(0, 2, 1)
        lower = np.zeros((kd + 1, M * n))
        lower[0] = 1.0
        # row block b holds X(b+1); entry (b n + p, (b-1) n + q) = -Φ(b)[p, q]  ->  ab[i - j, j]
        lower[n + p - q, blocks * n + q] = -self._Phi[1:]
        self._upper, self._lower = upper, lower

    def plan(self, X_ref, U_h, x0) -> Plan:
        """The optimal collaborative plan from ``x0`` along ``X_ref`` with the human's ``U_h``.

        ``X_ref`` (M+1, n): reference configurations ``X^r(0) … X^r(M)``. ``U_h`` (M, m_h): the
        human control signal ``U_h(0) … U_h(M-1)``, or one (m_h,) vector held over the horizon
        (the paper's assumption 2). ``x0`` (n,): the current configuration ``X(0)``.
        """
        M, n = self.M, self.n
        X_ref = _real_array("X_ref", X_ref)
        if X_ref.shape != (M + 1, n):
            raise ValueError(f"X_ref must have shape (M+1, n) = {(M + 1, n)}, got {X_ref.shape}")
        U_h = _real_array("U_h", U_h)
        if U_h.shape == (self.m_h,):
            U_h = np.broadcast_to(U_h, (M, self.m_h))
        if U_h.shape != (M, self.m_h):
            raise ValueError(
                f"U_h must have shape (M, m_h) = {(M, self.m_h)} or ({self.m_h},), got {U_h.shape}"
            )
        x0 = _real_array("x0", x0)
        if x0.shape != (n,):
            raise ValueError(f"x0 must have shape (n,) = ({n},), got {x0.shape}")

        w = _apply(self.B_h, U_h)  # the human's push B_h U_h, (M, n)
        Qr = _apply(self.Q, X_ref)  # Q_a(k) X^r(k), (M+1, n)

        # Affine sweep (corrected eq. 19), unknowns v(1) … v(M).
        c = np.empty((M, n))
        c[: M - 1] = Qr[1:M] - np.einsum("kij,kj->ki", self._PhiT_S[1:], w[1:])
        c[M - 1] = Qr[M]
        v = _banded_solve(self._upper, c, "U", "v")

        # Feed-forward and closed-loop rollout, X(1) … X(M).
        z = v - np.einsum("kij,kj->ki", self.S[1:], w)
        d = np.einsum("kij,kj->ki", self._L, z)  # G^{-1} B_a^T z, (M, m_a)
        e = _apply(self.B_a, d) + w
        e[0] += self._Phi[0] @ x0
        X = np.empty((M + 1, n))
        X[0] = x0
        X[1:] = _banded_solve(self._lower, e, "L", "X")

        U_a = d - np.einsum("kij,kj->ki", self.K, X[:M])  # eq. 13
        U = _apply(self.B_a, U_a) + w  # eq. 2
        return Plan(U_a=U_a, U=U, X=X)


def _banded_solve(band: np.ndarray, rhs: np.ndarray, uplo: str, what: str) -> np.ndarray:
    solution, info = lapack.dtbtrs(band, rhs.reshape(-1, 1), uplo=uplo)
    if info != 0 or not np.all(np.isfinite(solution)):
        raise FloatingPointError(f"the {what} recurrence of the sequencer failed (LAPACK info {info})")
    return solution.reshape(rhs.shape)


def solve(A, B_a, B_h, Q_a, R_a, X_ref, U_h, x0, Q_final=None) -> Plan:
    """Optimal collaborative plan over the horizon ``M = len(X_ref) - 1`` (paper §2.2.2).

    Minimises eq. 6–8 subject to eq. 1–2 and returns ``Plan(U_a, U, X)``: ``U_a`` (M, m_a) the
    ANM's optimal control, ``U`` (M, n) the collaborative signal ``B_a U_a + B_h U_h``, ``X``
    (M+1, n) the planned configurations from ``X(0) = x0``.

    Each of ``A`` (n, n), ``B_a`` (n, m_a), ``B_h`` (n, m_h), ``Q_a`` (n, n; symmetric PSD),
    ``R_a`` (m_a, m_a; symmetric PD) is one matrix for every stage or a stack with a leading
    stage axis of ``M`` (``Q_a``: ``M`` or ``M+1``, the last being the terminal weight).
    ``X_ref`` (M+1, n), ``U_h`` (M, m_h) or (m_h,) held constant, ``x0`` (n,), ``Q_final``
    (n, n) the terminal weight (default: ``Q_a`` at stage M). See ``Sequencer`` to plan many
    times with the same matrices.
    """
    X_ref_array = _real_array("X_ref", X_ref)
    if X_ref_array.ndim != 2 or X_ref_array.shape[0] < 2:
        raise ValueError(
            f"X_ref must have shape (M+1, n) with M >= 1 stage, got shape {X_ref_array.shape}"
        )
    M = X_ref_array.shape[0] - 1
    return Sequencer(A, B_a, B_h, Q_a, R_a, M, Q_final).plan(X_ref_array, U_h, x0)


# --------------------------------------------------------------------------- receding horizon


def _window(stack: np.ndarray, start: int, length: int) -> np.ndarray:
    """Rows ``start … start+length-1`` of ``stack``, the last row repeated past its end."""
    rows = np.minimum(np.arange(start, start + length), stack.shape[0] - 1)
    return stack[rows]


def receding_horizon(A, B_a, B_h, Q_a, R_a, X_ref, U_h, x0, M, Q_final=None) -> Plan:
    """Re-plan every stage with horizon ``M`` and apply only the first control (paper §4).

    The run has ``K = len(X_ref) - 1`` stages. At stage ``k`` the sequencer solves the ``M``-stage
    problem from ``X(k)`` on the window ``X_ref[k … k+M]`` and ``U_h[k … k+M-1]``, each padded
    past the end of the run by repeating its last row (the reference holds its goal; the human
    is assumed to hold his last signal, the paper's assumption 2). With ``M = 1`` (Figure 10) only
    ``U_h(k)`` is needed, so the future human signal need not be known.

    At the planning level the model is exact: ``X(k+1) = A X(k) + U(k)``. (A navigation node
    does the same, but takes ``X(k)`` from POSE instead.) Matrices are one matrix for the whole
    run — the Riccati sweep is then done once — or stacks over the run's ``K`` stages (``Q_a``:
    ``K`` or ``K+1``), windowed like the reference. ``Q_final`` is the terminal weight of every
    window. Returns ``Plan(U_a (K, m_a), U (K, n), X (K+1, n))`` of what was applied.
    """
    M = _horizon(M)
    X_ref = _real_array("X_ref", X_ref)
    if X_ref.ndim != 2 or X_ref.shape[0] < 2:
        raise ValueError(f"X_ref must have shape (K+1, n) with K >= 1 stage, got shape {X_ref.shape}")
    K = X_ref.shape[0] - 1
    U_h = _real_array("U_h", U_h)
    if U_h.ndim == 1:
        U_h = np.broadcast_to(U_h, (K, U_h.shape[0]))
    if U_h.ndim != 2 or U_h.shape[0] != K:
        raise ValueError(f"U_h must have K = {K} rows (one per stage of the run), got shape {U_h.shape}")
    stacks = {
        "A": _matrix("A", A, None, (K,)),
        "B_a": _matrix("B_a", B_a, None, (K,)),
        "B_h": _matrix("B_h", B_h, None, (K,)),
        "Q_a": _matrix("Q_a", Q_a, None, (K, K + 1)),
        "R_a": _matrix("R_a", R_a, None, (K,)),
    }
    time_invariant = all(stack.shape[0] == 1 for stack in stacks.values())
    sequencer = Sequencer(*(stacks[name][0] for name in ("A", "B_a", "B_h", "Q_a", "R_a")), M, Q_final) \
        if time_invariant else None

    x = _real_array("x0", x0)
    n = X_ref.shape[1]
    if x.shape != (n,):
        raise ValueError(f"x0 must have shape (n,) = ({n},), got {x.shape}")
    X = np.empty((K + 1, n))
    X[0] = x
    U_a_applied, U_applied = [], []
    for k in range(K):
        if sequencer is None:
            # Q_a gets M+1 stages: the window's last one is its terminal weight.
            windows = {
                name: stack[0] if stack.shape[0] == 1 else _window(stack, k, M + (name == "Q_a"))
                for name, stack in stacks.items()
            }
            stage_sequencer = Sequencer(
                windows["A"], windows["B_a"], windows["B_h"], windows["Q_a"], windows["R_a"], M, Q_final
            )
        else:
            stage_sequencer = sequencer
        plan = stage_sequencer.plan(_window(X_ref, k, M + 1), _window(U_h, k, M), X[k])
        U_a_applied.append(plan.U_a[0])
        U_applied.append(plan.U[0])
        X[k + 1] = plan.X[1]
    return Plan(U_a=np.array(U_a_applied), U=np.array(U_applied), X=X)


# --------------------------------------------------------------------------- paper presets


def kinematic_model(dt: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The paper's model (eq. 3–5): ``A = I``, ``B_a = B_h = ΔT I`` for ``X = [x, y, θ]``.

    ``dt`` is the stage spacing ΔT in seconds. With world-frame rate inputs ``U_a``, ``U_h`` (m/s,
    m/s, rad/s) the state integrates: ``X(k+1) = X(k) + ΔT (U_a(k) + U_h(k))``.
    """
    dt = float(dt)
    if not (np.isfinite(dt) and dt > 0.0):
        raise ValueError(f"dt must be a positive number of seconds, got {dt!r}")
    return np.eye(3), dt * np.eye(3), dt * np.eye(3)


class Mode(str, enum.Enum):
    """Operating modes of the team (paper §3.3, §5), set through the ANM weight ``R_a``."""

    AUTONOMOUS = "autonomous"  # ANM full contribution: R_a = 0.01 I (paper §3.3.1)
    SHARED = "shared"  # both contribute
    MANUAL = "manual"  # the human drives alone: R_a = 1e6 I (paper §3.3.2)


#: ``R_a = level · I`` for each mode. ``SHARED`` at 1 gives, with the paper's model and
#: ``Q_a = I``, ``ΔT = 0.1 s``, an ANM that corrects deviations with a time constant of about
#: 1 s — noticeable help that the human can still overrule.
MODE_LEVELS = {Mode.AUTONOMOUS: 0.01, Mode.SHARED: 1.0, Mode.MANUAL: 1e6}


def mode_weight(mode: Mode | str, m_a: int = 3) -> np.ndarray:
    """The preset ``R_a`` (m_a × m_a) of an operating mode."""
    try:
        mode = Mode(mode)
    except ValueError:
        raise ValueError(f"mode must be one of {[m.value for m in Mode]}, got {mode!r}") from None
    return MODE_LEVELS[mode] * np.eye(_dimension("m_a", m_a))


def _dimension(name: str, value) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1:
        raise ValueError(f"{name} must be a positive integer, got {value!r}")
    return int(value)
