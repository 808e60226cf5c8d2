"""Huber regression + L2: ℓ(z, y) = h_δ(z − y), the Huber function of cvxpy's ``huber(r, δ)``."""

from __future__ import annotations

import numpy as np

from ..._validate import as_finite_array
from ...errors import InputError
from .data_loss import DataTerm, SmoothConvexDataLoss


class HuberLoss(SmoothConvexDataLoss):
    """Huber regression + L2: f(θ) = Σ_t c_t h_δ(s_tᵀθ − y_t) + (α/2)‖θ‖², h_δ(r) = r² (|r| ≤ δ), 2δ|r| − δ² else.

    h_δ is cvxpy's ``huber(r, δ)`` = 2·``scipy.special.huber(δ, r)``: it equals the ridge loss's r² near
    the data (δ → ∞ recovers :class:`~regretlab.losses.ridge.RidgeLoss`) and grows linearly beyond δ
    (robust to outlying supervisor labels). h_δ′ = 2 clip(r, −δ, δ) is 2-Lipschitz and h_δ″ ∈ {0, 2}, so
    αI ≼ ∇²f ≼ (2λ_max(SᵀWS) + α)I: Assumption 1 with α_f = α, Assumption 2 with γ_f = 2λ_max(SᵀWS) + α.
    Single-output θ ∈ R^m.

    Parameters
    ----------
    states : array_like, shape (n, m)
        The states s_t, one per row (S).
    labels : array_like, shape (n,)
        The labels y_t.
    alpha : float
        The regularization weight α > 0.
    weight : float, default 1.0
        The weight c > 0 of every sample.
    delta : float, default 1.0
        The threshold δ > 0 between the quadratic and the linear part.
    weights : array_like, shape (n,), optional
        Per-sample weights c_t ≥ 0 instead of ``weight``.
    """

    def __init__(self, states, labels, alpha: float, weight: float = 1.0, *, delta: float = 1.0, weights=None):
        d = float(as_finite_array(delta, "delta", ndim=0))
        if d <= 0:
            raise InputError(f"Huber delta must be > 0, got {d}")
        self.delta = d
        super().__init__(states, labels, alpha, weight, weights=weights)

    def _same_kind(self, other):
        return type(other) is type(self) and other.delta == self.delta

    def _replace(self, states, labels, weights, alpha):
        return type(self)(states, labels, alpha, weights=weights, delta=self.delta)

    def __add__(self, other):
        if isinstance(other, HuberLoss) and other.delta != self.delta:
            raise InputError(f"cannot add Huber losses with different delta ({self.delta} and {other.delta})")
        return super().__add__(other)

    def ell(self, z):
        """h_δ(z_t − y_t) = 2·scipy.special.huber(δ, z_t − y_t)."""
        from scipy.special import huber  # imported here: scipy.special costs ~60 ms, and `run` never needs it

        return 2.0 * huber(self.delta, z - self.labels)

    def dell(self, z):
        """2 clip(z_t − y_t, −δ, δ)."""
        return 2.0 * np.clip(z - self.labels, -self.delta, self.delta)

    def d2ell(self, z):
        """2 inside |z_t − y_t| ≤ δ, 0 outside (the generalized Hessian's upper choice at |r| = δ)."""
        return np.where(np.abs(z - self.labels) <= self.delta, 2.0, 0.0)

    @property
    def smoothness(self) -> float:
        """γ_f = 2λ_max(SᵀWS) + α (Assumption 2)."""
        return 2.0 * self.weighted_gram_max + self.alpha

    @classmethod
    def cvxpy_data_term(cls, theta, n_rows):
        """Σ_t c_t h_δ(r_t) = min_u Σ_t c_t u_t² + 2δc_t|r_t − u_t|, r = Sθ − y.

        This is cvxpy's own canonicalization of ``huber(r, δ)`` (r = n + s, n² + 2δ|s|), written out so
        that c and δ are parameters: ``w @ huber(r, δ)`` with both as parameters is not DPP, and folding
        δ into the data (c δ² h_1(r/δ)) makes Clarabel fail for large δ. One problem serves every δ.
        """
        import cvxpy as cp

        S = cp.Parameter((n_rows, theta.size), name="S")
        y = cp.Parameter(n_rows, name="y")
        w = cp.Parameter(n_rows, nonneg=True, name="weights")
        w2d = cp.Parameter(n_rows, nonneg=True, name="weights_2delta")
        r = cp.Variable(n_rows, name="residual")
        u = cp.Variable(n_rows, name="quadratic_part")
        return DataTerm(w @ cp.square(u) + w2d @ cp.abs(r - u), {"S": S, "y": y, "weights": w, "weights_2delta": w2d},
                        (r == S @ theta - y,))

    def cvxpy_values(self, states, labels, weights):
        """The data as they are, c_t and 2δc_t."""
        return {"S": states, "y": labels, "weights": weights, "weights_2delta": 2.0 * self.delta * weights}

    def __repr__(self):
        return f"HuberLoss(m={self.dim}, n_samples={self.n_samples}, alpha={self.alpha}, delta={self.delta})"
