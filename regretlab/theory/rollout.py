"""Exact statistics of the bifunction f_{θ'} and their θ'-derivatives (Section 8.1) — what the theory consumes.

The theory of Sections 5–8 needs, for a distribution-generating parameter θ', only the ridge statistics
of f_{θ'}(θ) = tr(θᵀΓθ) − 2tr(θᵀC) + κ + (α/2)‖θ‖²_F: the Gram matrix Γ(θ') (m × m; the code calls it
``gram``, never ``G``, which is the gradient bound of Assumption 2) and the cross term C(θ') (m × p).
From them follow the Hessian H(θ') = 2(Γ ⊗ I_p) + αI, the gradient ∇f_{θ'}(θ) = H(θ')θ − b(θ') with
b = 2 vec C, and the Jacobian ∂_{θ'}∇f_{θ'}(θ) whose operator norm bounds β (Assumption 4).

**The interface.** A system is anything with the attributes of :class:`~regretlab.problems.linear.LinearSystem`
(``A, B, K, k, s1, steps, alpha, weight, theta_set, theta1, m, p, dim``): the closed loop is
M(θ') = A + Bθ'ᵀ and the statistics are sums over the rollout steps t = 1..steps.
:func:`rollout_derivatives` — the one place the theory gets Γ, C and their derivatives from — computes
them for a batch of θ' by forward-mode differentiation of the state recursion (no finite differences)

    s_{t+1} = M s_t,   ∂_j s_{t+1} = E_j s_t + M ∂_j s_t,   ∂_jk s_{t+1} = E_j ∂_k s_t + E_k ∂_j s_t + M ∂_jk s_t,

with ∂_j M = E_j = B[:, q] e_iᵀ (j = i·p + q), O(d·m²) per step. For a system with noise (``[noise]``,
docs/system-format.md) the bifunction is the expected loss, and the same derivatives come from the
recursion of the moments μ_t = E s_t, P_t = E[s_t s_tᵀ] instead (:mod:`.moments`, O(d·m³) per step).
A custom ``loss=`` is refused (:func:`refuse_custom_loss`): the statistics are the ridge loss's.

Memory: the derivatives of the states take steps·m·d (first order) and steps·m·d² (second order)
numbers per θ'; :func:`rollout_bytes` estimates them so that callers split batches
(:func:`chunks`) or refuse a second-order computation that would not fit.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from ..losses.ridge import ridge_hessian
from ..problems.linear import STATE_LIMIT

#: default memory (bytes) one batch of rollout derivatives may take; larger batches are chunked
CHUNK_BYTES = 64 * 2 ** 20
#: below this many bytes per row, :func:`jacobian_form_gradient` takes the full second-order recursion
#: (its d² directions in a few large products beat the 2d + 1 directions in many small ones at small d)
SECOND_ORDER_DIRECT_BYTES = 2 ** 20


def refuse_custom_loss(system) -> None:
    """The statistics here are those of the ridge loss: refuse a LinearSystem with a custom ``loss=``."""
    if getattr(system, "loss", None) is not None:
        raise InputError("the certified constants α, γ, β, G are those of the ridge loss; this LinearSystem has a "
                         "custom loss= (use the empirical check of any problem instead)")


def check_batch(system, thetas) -> np.ndarray:
    """θ' as an (n, d) float array (a single flat θ' becomes a batch of one)."""
    P = np.asarray(thetas, dtype=float)
    if P.ndim == 1:
        P = P[None, :]
    if P.ndim != 2 or P.shape[1] != system.dim:
        raise InputError(f"θ' must have d = m·p = {system.dim} entries per row, got shape {np.shape(thetas)}")
    if not np.all(np.isfinite(P)):
        raise InputError("θ' must be finite")
    return P


def closed_loops(system, P: np.ndarray) -> np.ndarray:
    """M(θ') = A + Bθ'ᵀ for each row of P, shape (n, m, m)."""
    T = P.reshape(-1, system.m, system.p)
    return system.A[None] + system.B[None] @ T.transpose(0, 2, 1)


def spectral_radii(system, thetas) -> np.ndarray:
    """ρ(A + Bθ'ᵀ) for each θ' (a closed loop near or beyond 1 explains large γ and β)."""
    return np.max(np.abs(np.linalg.eigvals(closed_loops(system, check_batch(system, thetas)))), axis=-1)


def spectral_radius_gradient(system, theta) -> tuple[float, np.ndarray]:
    """ρ(M(θ')) and its gradient in θ' (simple dominant eigenvalue λ: ∂_jρ = Re(λ̄ wᴴE_j v)/(ρ wᴴv))."""
    M = closed_loops(system, check_batch(system, theta))[0]
    lam, V = np.linalg.eig(M)
    i = int(np.argmax(np.abs(lam)))
    lw, W = np.linalg.eig(M.T)
    w = W[:, int(np.argmin(np.abs(lw - lam[i])))]
    v = V[:, i]
    rho = float(abs(lam[i]))
    # ∂_j λ = (wᵀ E_j v)/(wᵀ v) with E_j = B[:, q] e_iᵀ: (wᵀB)_q v_i (w is a left eigenvector of M: Mᵀw = λw)
    dlam = np.outer(v, w @ system.B).ravel() / (w @ v)
    if rho == 0.0:
        return rho, np.zeros(system.dim)
    return rho, np.real(np.conj(lam[i]) * dlam) / rho


def rollout_bytes(system, n: int = 1, order: int = 1) -> int:
    """Bytes the derivatives of order ≤ ``order`` take for a batch of ``n`` parameters θ'."""
    m, p, d, N = system.m, system.p, system.dim, system.steps
    # the states over time; with noise the moments (μ_t, P_t), their running sums and the step's temporaries
    per_dir = 6 * (m * m + m) if getattr(system, "noisy", False) else N * m
    dirs = 1 + (d if order >= 1 else 0) + (d * d if order >= 2 else 0)
    stats = dirs * (m * m + m * p)
    return int(8 * n * (dirs * per_dir + 2 * stats))


def chunks(system, n: int, order: int = 1, budget: int = CHUNK_BYTES):
    """Slices of range(n) whose rollout derivatives fit in ``budget`` bytes (at least one row each)."""
    step = max(1, int(budget // max(rollout_bytes(system, 1, order), 1)))
    return [slice(i, min(i + step, n)) for i in range(0, n, step)]


@dataclass
class RolloutDerivatives:
    """Γ (``gram``), C (``cross``) of f_{θ'} and their θ'-derivatives for a batch of θ' (rows of ``P``).

    ``dgram[:, j]`` = ∂Γ/∂θ'_j (n, d, m, m), ``dcross`` likewise (n, d, m, p); with ``order=2`` also
    ``d2gram[:, j, k]`` = ∂²Γ/∂θ'_j∂θ'_k and ``d2cross``. ``finite[i]`` is False where the rollout of
    θ'_i passed the state limit (an unstable closed loop): those rows hold NaN. ``peak[i]`` is the
    largest |state| reached, for diagnostics.
    """

    system: object
    P: np.ndarray
    gram: np.ndarray
    cross: np.ndarray
    dgram: np.ndarray | None
    dcross: np.ndarray | None
    finite: np.ndarray
    peak: np.ndarray
    d2gram: np.ndarray | None = None
    d2cross: np.ndarray | None = None

    # -- the loss in the evaluation parameter θ ------------------------------------------------
    def hessian(self) -> np.ndarray:
        """H(θ') = 2(Γ ⊗ I_p) + αI, shape (n, d, d) (:func:`regretlab.losses.ridge.ridge_hessian`)."""
        return ridge_hessian(self.gram, self.system.p, self.system.alpha)

    def hessian_eigenvalues(self) -> np.ndarray:
        """Eigenvalues of H(θ') = 2 eig(Γ) + α (ascending), shape (n, m) — p-fold repeated in H."""
        return 2.0 * np.linalg.eigvalsh(self.gram) + self.system.alpha

    def grad(self, theta) -> np.ndarray:
        """∇f_{θ'}(θ) = vec(2(Γθ − C) + αθ) for one θ (flat) or one θ per row, shape (n, d)."""
        X = self._eval_points(theta)
        g = 2.0 * (self.gram @ X - self.cross) + self.system.alpha * X
        return g.reshape(len(self.P), -1)

    def jacobian(self, theta) -> np.ndarray:
        """∂_{θ'}∇f_{θ'}(θ): (n, d, d) with [k, j] = ∂∇_k/∂θ'_j = vec(2(∂_jΓ θ − ∂_jC))_k."""
        X = self._eval_points(theta)
        cols = 2.0 * (np.einsum("njab,nbq->njaq", self.dgram, X) - self.dcross)
        return cols.reshape(len(self.P), self.system.dim, -1).transpose(0, 2, 1)

    def jacobian_derivative(self, theta) -> np.ndarray:
        """∂_{θ'_k} of the Jacobian at θ (needs ``order=2``): (n, k, d, d), [.., k, l, j] = ∂²∇_l/∂θ'_j∂θ'_k."""
        if self.d2gram is None:
            raise ValueError("jacobian_derivative needs rollout_derivatives(..., order=2)")
        X = self._eval_points(theta)
        d = self.system.dim
        cols = 2.0 * (np.einsum("njkab,nbq->nkjaq", self.d2gram, X) - self.d2cross.transpose(0, 2, 1, 3, 4))
        return cols.reshape(len(self.P), d, d, d).transpose(0, 1, 3, 2)

    def jacobian_affine(self) -> tuple[np.ndarray, np.ndarray]:
        """J(θ', θ) = J₀(θ') + Σ_i θ_i J_i(θ'): returns (J₀ (n,d,d), Js (n,d,d,d) with Js[:, i] = J_i)."""
        d, m, p = self.system.dim, self.system.m, self.system.p
        J0 = self.jacobian(np.zeros(d))
        # J_i[:, j] = vec(2 ∂_jΓ E_i), E_i = e_a e_qᵀ for i = a·p + q
        cols = 2.0 * np.einsum("njba,qr->naqjbr", self.dgram, np.eye(p))  # [n, a, q, j, b, r]
        Js = cols.reshape(len(self.P), d, d, m * p).transpose(0, 1, 3, 2)
        return J0, Js

    def row(self, i: int) -> "RolloutDerivatives":
        """The derivatives of row ``i`` alone (views, as if computed for P[i:i + 1])."""
        sl = slice(i, i + 1)

        def cut(x):
            return None if x is None else x[sl]

        return RolloutDerivatives(self.system, self.P[sl], self.gram[sl], self.cross[sl], cut(self.dgram),
                                  cut(self.dcross), self.finite[sl], self.peak[sl], cut(self.d2gram),
                                  cut(self.d2cross))

    def _eval_points(self, theta) -> np.ndarray:
        x = np.asarray(theta, dtype=float)
        m, p, d = self.system.m, self.system.p, self.system.dim
        if x.shape == (d,):
            return np.broadcast_to(x.reshape(m, p), (len(self.P), m, p))
        if x.shape == (len(self.P), d):
            return x.reshape(-1, m, p)
        raise InputError(f"θ must be a flat vector of length {d} or one per θ' row, got shape {x.shape}")


def rollout_derivatives(system, thetas, order: int = 1) -> RolloutDerivatives:
    """Γ, C and their θ'-derivatives up to ``order`` (0, 1 or 2) for each θ' (rows of ``thetas``).

    Exact forward-mode derivatives of the state recursion, or of the moment recursion of the expected loss
    for a system with noise (:func:`regretlab.theory.moments.moment_recursion`).
    """
    if order not in (0, 1, 2):
        raise ValueError(f"order must be 0, 1 or 2, got {order}")
    refuse_custom_loss(system)
    P = check_batch(system, thetas)
    if getattr(system, "noisy", False):
        from .moments import moment_recursion

        return RolloutDerivatives(system, P, *moment_recursion(system, P, order))
    with np.errstate(over="ignore", invalid="ignore"):
        return _state_recursion(system, P, order)


def second_order_direct(system) -> bool:
    """Whether :func:`jacobian_form_gradient` takes ``order=2`` (noise, or :data:`SECOND_ORDER_DIRECT_BYTES`)."""
    return getattr(system, "noisy", False) or rollout_bytes(system, 1, order=2) <= SECOND_ORDER_DIRECT_BYTES


def jacobian_form_gradient(system, thetas, theta, u, v) -> tuple[np.ndarray, np.ndarray]:
    """φ = uᵀJ(θ', θ)v and its gradient ∂φ/∂θ'_k = uᵀ(∂_kJ)v for each θ' (rows; θ, u, v one per row or shared).

    J = ∂_{θ'}∇f_{θ'}(θ) (:meth:`RolloutDerivatives.jacobian`) and uᵀJv = 2 tr(Uᵀ(∂_vΓ θ − ∂_vC)) with
    ∂_v = Σ_j v_j ∂_j, so only the derivatives along v and their first derivatives are needed: forward mode
    with the 2d + 1 directions ∂_k s, w = ∂_v s and ∂_k w (w_{t+1} = M w_t + E_v s_t, E_v = BVᵀ;
    ∂_k w_{t+1} = M ∂_k w_t + E_k w_t + E_v ∂_k s_t) instead of the d² of ``order=2`` — the θ'-gradient of
    ‖J‖₂ = uᵀJv (top singular pair) at the cost of two first-order rollouts, in O(d·m) memory per row.
    A system with noise (the moment recursion) and a small one (:data:`SECOND_ORDER_DIRECT_BYTES`) take
    ``order=2`` and contract ∂_kJ instead (tested equal). Rows that pass the state limit are NaN.
    """
    P = check_batch(system, thetas)
    n, m, p, d = len(P), system.m, system.p, system.dim
    X, Uf, Vf = (np.broadcast_to(np.asarray(a, dtype=float).reshape(-1, d), (n, d)) for a in (theta, u, v))
    if second_order_direct(system):
        R = rollout_derivatives(system, P, order=2)
        return (np.einsum("nl,nlj,nj->n", Uf, R.jacobian(X), Vf),
                np.einsum("nl,nklj,nj->nk", Uf, R.jacobian_derivative(X), Vf))
    U, V = Uf.reshape(n, m, p), Vf.reshape(n, m, p)
    M = closed_loops(system, P)
    MT = M.transpose(0, 2, 1)
    B, K = system.B, system.K
    Q = X.reshape(n, m, p) @ U.transpose(0, 2, 1)
    Qs = Q + Q.transpose(0, 2, 1)  # the Γ terms: yᵀ(θUᵀ)x + xᵀ(θUᵀ)y for the pairs (x, y) of Σ x yᵀ
    UK = U @ K  # the C terms: xᵀU(Kz) for the pairs (x, z) of Σ x (Kz)ᵀ
    s = np.broadcast_to(system.s1, (n, m)).copy()
    ds, w, dw = np.zeros((n, d, m)), np.zeros((n, m)), np.zeros((n, d, m))
    phi, grad = np.zeros(n), np.zeros((n, d))
    finite = np.ones(n, dtype=bool)
    with np.errstate(over="ignore", invalid="ignore"):
        for t in range(system.steps):
            ustar = s @ K.T + system.k
            a_s = np.einsum("nab,nb->na", Qs, s) - np.einsum("naq,nq->na", U, ustar) \
                - np.einsum("nba,nb->na", UK, s)  # multiplies w and ∂_k w
            a_w = np.einsum("nab,nb->na", Qs, w) - np.einsum("nba,nb->na", UK, w) \
                - np.einsum("nab,nb->na", UK, w)  # multiplies ∂_k s
            phi += np.einsum("na,na->n", w, a_s)
            grad += np.einsum("nka,na->nk", dw, a_s) + np.einsum("nka,na->nk", ds, a_w)
            finite &= np.all(np.abs(s) < STATE_LIMIT, axis=1) & np.all(np.abs(w) < STATE_LIMIT, axis=1)
            if t + 1 == system.steps:
                break
            Ev_ds = np.einsum("nki,niq->nkq", ds, V) @ B.T  # E_v ∂_k s = B Vᵀ ∂_k s
            dw = dw @ MT + np.einsum("ni,aq->niqa", w, B).reshape(n, d, m) + Ev_ds
            w = np.einsum("nab,nb->na", M, w) + np.einsum("ni,niq->nq", s, V) @ B.T
            ds = ds @ MT + np.einsum("ni,aq->niqa", s, B).reshape(n, d, m)
            s = np.einsum("nab,nb->na", M, s)
    c = 2.0 * system.weight
    phi, grad = c * phi, c * grad
    finite &= np.isfinite(phi) & np.all(np.isfinite(grad), axis=1)
    phi[~finite], grad[~finite] = np.nan, np.nan
    return phi, grad


def _finite_rows(*arrays) -> np.ndarray:
    ok = np.ones(len(arrays[0]), dtype=bool)
    for a in arrays:
        if a is not None:
            ok &= np.all(np.abs(a.reshape(len(a), -1)) < STATE_LIMIT, axis=1)
    return ok


def _nan_rows(ok: np.ndarray, *arrays) -> None:
    for a in arrays:
        if a is not None:
            a[~ok] = np.nan


def _state_recursion(system, P: np.ndarray, order: int) -> RolloutDerivatives:
    """States and their forward-mode derivatives, then Γ = c Σ_t s_t s_tᵀ, C = c Σ_t s_t u*_tᵀ and theirs."""
    n, m, d, N = len(P), system.m, system.dim, system.steps
    M = closed_loops(system, P)
    MT = M.transpose(0, 2, 1)
    B = system.B
    S = np.empty((n, N, m))
    dS = np.empty((n, d, N, m)) if order >= 1 else None
    d2S = np.empty((n, d, d, N, m)) if order >= 2 else None
    s = np.broadcast_to(system.s1, (n, m)).copy()
    ds = np.zeros((n, d, m)) if order >= 1 else None
    d2s = np.zeros((n, d, d, m)) if order >= 2 else None
    for t in range(N):
        S[:, t] = s
        if order >= 1:
            dS[:, :, t] = ds
        if order >= 2:
            d2S[:, :, :, t] = d2s
        if t + 1 == N:
            break
        if order >= 2:
            # E_j ∂_k s with j = i·p + q: B[:, q] (∂_k s)_i, symmetrized over (j, k)
            Eds = np.einsum("nki,aq->nkiqa", ds, B).reshape(n, d, d, m)  # [k, j]
            d2s = d2s @ MT[:, None] + Eds + Eds.transpose(0, 2, 1, 3)
        if order >= 1:
            ds = ds @ MT + np.einsum("ni,aq->niqa", s, B).reshape(n, d, m)
        s = np.einsum("nab,nb->na", M, s)
    finite = _finite_rows(S, dS, d2S)
    peak = np.max(np.abs(np.nan_to_num(S, nan=np.inf)), axis=(1, 2))
    _nan_rows(finite, S, dS, d2S)
    c = system.weight
    U = S @ system.K.T + system.k  # supervisor labels u*_t, (n, N, p)
    gram = c * np.einsum("nta,ntb->nab", S, S)
    cross = c * np.einsum("nta,ntq->naq", S, U)
    dgram = dcross = d2gram = d2cross = None
    if order >= 1:
        dU = dS @ system.K.T
        X = c * np.einsum("njta,ntb->njab", dS, S)
        dgram = X + X.transpose(0, 1, 3, 2)
        dcross = c * (np.einsum("njta,ntq->njaq", dS, U) + np.einsum("nta,njtq->njaq", S, dU))
    if order >= 2:
        d2U = d2S @ system.K.T
        X2 = c * np.einsum("njkta,ntb->njkab", d2S, S)
        Y2 = c * np.einsum("njta,nktb->njkab", dS, dS)
        d2gram = X2 + X2.transpose(0, 1, 2, 4, 3) + Y2 + Y2.transpose(0, 2, 1, 3, 4)
        d2cross = c * (np.einsum("njkta,ntq->njkaq", d2S, U) + np.einsum("njta,nktq->njkaq", dS, dU)
                       + np.einsum("nkta,njtq->njkaq", dS, dU) + np.einsum("nta,njktq->njkaq", S, d2U))
    return RolloutDerivatives(system, P, gram, cross, dgram, dcross, finite, peak, d2gram, d2cross)
