"""Exact derivatives of the LDS rollout in the distribution-generating parameter θ' (Section 8.1).

For a batch of θ' the states s_t = (A + Bθ'ᵀ)^{t−1} s_1 and their derivatives are computed by the
forward-mode recursion (no finite differences)

    s_{t+1} = M s_t,   ∂_j s_{t+1} = (∂_j M) s_t + M ∂_j s_t,   M = A + Bθ'ᵀ,

where θ'_j = θ'[i, q] (row-major, j = i·p + q) and ∂_j M = B[:, q] e_iᵀ is constant. From them follow
the sufficient statistics of the ridge loss f_{θ'} — G(θ') = c Σ s_t s_tᵀ, C(θ') = c Σ s_t u*_tᵀ — the
Hessian H(θ') = 2(G ⊗ I_p) + αI, the gradient ∇f_{θ'}(θ) = H(θ')θ − b(θ') and the Jacobian
∂_{θ'}∇f_{θ'}(θ), the matrix whose operator norm bounds β of Assumption 4 (distribution continuity).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from ..problems.linear import STATE_LIMIT, LinearSystem


def refuse_noise(system: LinearSystem) -> None:
    """The derivative recursions here are those of the deterministic rollout: refuse a noisy system."""
    if getattr(system, "noisy", False):
        raise InputError("the constants α, γ, β, G of a system with [noise] are not implemented yet "
                         "(the derivative recursions cover the deterministic rollout only)")
    if getattr(system, "loss", None) is not None:
        raise InputError("the certified constants α, γ, β, G are those of the ridge loss; this LinearSystem has a "
                         "custom loss= (use the empirical check of any problem instead)")


def check_batch(system: LinearSystem, thetas) -> np.ndarray:
    """θ' as an (n, d) float array (a single flat θ' becomes a batch of one)."""
    P = np.asarray(thetas, dtype=float)
    if P.ndim == 1:
        P = P[None, :]
    if P.ndim != 2 or P.shape[1] != system.dim:
        raise InputError(f"θ' must have d = m·p = {system.dim} entries per row, got shape {np.shape(thetas)}")
    if not np.all(np.isfinite(P)):
        raise InputError("θ' must be finite")
    return P


def closed_loops(system: LinearSystem, P: np.ndarray) -> np.ndarray:
    """M(θ') = A + Bθ'ᵀ for each row of P, shape (n, m, m)."""
    T = P.reshape(-1, system.m, system.p)
    return system.A[None] + system.B[None] @ T.transpose(0, 2, 1)


def spectral_radii(system: LinearSystem, thetas) -> np.ndarray:
    """ρ(A + Bθ'ᵀ) for each θ' (a closed loop near or beyond 1 explains large γ and β)."""
    return np.max(np.abs(np.linalg.eigvals(closed_loops(system, check_batch(system, thetas)))), axis=-1)


@dataclass
class RolloutDerivatives:
    """S (n,N,m), ∂S (n,d,N,m) and the statistics G, C, ∂G, ∂C of f_{θ'} for a batch of θ'.

    ``finite[i]`` is False where the rollout of θ'_i exceeded the state limit (overflow); those rows
    hold NaN.
    """

    system: LinearSystem
    P: np.ndarray
    S: np.ndarray
    dS: np.ndarray
    G: np.ndarray
    C: np.ndarray
    dG: np.ndarray
    dC: np.ndarray
    finite: np.ndarray

    # -- the loss in the evaluation parameter θ ------------------------------------------------
    def hessian(self) -> np.ndarray:
        """H(θ') = 2(G ⊗ I_p) + αI, shape (n, d, d)."""
        p, a = self.system.p, self.system.alpha
        H = 2.0 * np.einsum("nab,qr->naqbr", self.G, np.eye(p)).reshape(len(self.P), self.system.dim, -1)
        return H + a * np.eye(self.system.dim)

    def hessian_eigenvalues(self) -> np.ndarray:
        """Eigenvalues of H(θ') = 2 eig(G) + α (ascending), shape (n, m) — p-fold repeated in H."""
        return 2.0 * np.linalg.eigvalsh(self.G) + self.system.alpha

    def grad(self, theta) -> np.ndarray:
        """∇f_{θ'}(θ) = vec(2(Gθ − C) + αθ) for one θ (flat) or one θ per row, shape (n, d)."""
        X = self._eval_points(theta)
        g = 2.0 * (self.G @ X - self.C) + self.system.alpha * X
        return g.reshape(len(self.P), -1)

    def jacobian(self, theta) -> np.ndarray:
        """∂_{θ'}∇f_{θ'}(θ): (n, d, d) with [k, j] = ∂∇_k/∂θ'_j = vec(2(∂_jG θ − ∂_jC))_k."""
        X = self._eval_points(theta)
        cols = 2.0 * (np.einsum("njab,nbq->njaq", self.dG, X) - self.dC)
        return cols.reshape(len(self.P), self.system.dim, -1).transpose(0, 2, 1)

    def jacobian_affine(self) -> tuple[np.ndarray, np.ndarray]:
        """J(θ', θ) = J₀(θ') + Σ_i θ_i J_i(θ'): returns (J₀ (n,d,d), Js (n,d,d,d) with Js[:, i] = J_i)."""
        d = self.system.dim
        J0 = self.jacobian(np.zeros(d))
        Js = np.stack([self.jacobian(e) - J0 for e in np.eye(d)], axis=1)
        return J0, Js

    def _eval_points(self, theta) -> np.ndarray:
        x = np.asarray(theta, dtype=float)
        m, p, d = self.system.m, self.system.p, self.system.dim
        if x.shape == (d,):
            return np.broadcast_to(x.reshape(m, p), (len(self.P), m, p))
        if x.shape == (len(self.P), d):
            return x.reshape(-1, m, p)
        raise InputError(f"θ must be a flat vector of length {d} or one per θ' row, got shape {x.shape}")


def rollout_derivatives(system: LinearSystem, thetas) -> RolloutDerivatives:
    """Forward-mode derivatives of the rollout and of G, C for each θ' (rows of ``thetas``)."""
    refuse_noise(system)
    P = check_batch(system, thetas)
    n, m, p, d, N = len(P), system.m, system.p, system.dim, system.steps
    M = closed_loops(system, P)
    S = np.empty((n, N, m))
    dS = np.empty((n, d, N, m))
    s = np.broadcast_to(system.s1, (n, m)).copy()
    ds = np.zeros((n, d, m))
    B = system.B
    with np.errstate(over="ignore", invalid="ignore"):
        for t in range(N):
            S[:, t] = s
            dS[:, :, t] = ds
            if t + 1 < N:
                Es = np.einsum("ni,aq->niqa", s, B).reshape(n, d, m)  # (∂_j M) s_t, j = i·p + q
                ds = Es + np.einsum("nab,njb->nja", M, ds)
                s = np.einsum("nab,nb->na", M, s)
        finite = np.all(np.abs(S) < STATE_LIMIT, axis=(1, 2)) & np.all(np.abs(dS) < STATE_LIMIT, axis=(1, 2, 3))
        S[~finite] = np.nan
        dS[~finite] = np.nan
        c = system.weight
        U = S @ system.K.T + system.k  # supervisor labels u*_t, (n, N, p)
        dU = dS @ system.K.T
        G = c * np.einsum("nta,ntb->nab", S, S)
        C = c * np.einsum("nta,ntq->naq", S, U)
        X = c * np.einsum("njta,ntb->njab", dS, S)
        dG = X + X.transpose(0, 1, 3, 2)
        dC = c * (np.einsum("njta,ntq->njaq", dS, U) + np.einsum("nta,njtq->njaq", S, dU))
    return RolloutDerivatives(system, P, S, dS, G, C, dG, dC, finite)
