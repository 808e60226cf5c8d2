"""Logistic regression + L2: ℓ(z, y) = log(1 + e^{−yz}), y ∈ {−1, +1} (cvxpy's ``logistic``)."""

from __future__ import annotations

import numpy as np

from ...errors import InputError
from .data_loss import DataTerm, SmoothConvexDataLoss


class LogisticLoss(SmoothConvexDataLoss):
    """Logistic regression + L2: f(θ) = Σ_t c_t log(1 + exp(−y_t s_tᵀθ)) + (α/2)‖θ‖², labels y_t ∈ {−1, +1}.

    ℓ″ = σ(z)σ(−z) ∈ (0, 1/4] (y² = 1), so αI ≼ ∇²f ≼ (λ_max(SᵀWS)/4 + α)I: Assumption 1 with α_f = α,
    Assumption 2 with γ_f = λ_max(SᵀWS)/4 + α (attained where s_tᵀθ = 0). Single-output θ ∈ R^m.

    Parameters
    ----------
    states : array_like, shape (n, m)
        The states s_t, one per row (S).
    labels : array_like, shape (n,)
        The labels y_t ∈ {−1, +1}.
    alpha : float
        The regularization weight α > 0.
    weight : float, default 1.0
        The weight c > 0 of every sample.
    weights : array_like, shape (n,), optional
        Per-sample weights c_t ≥ 0 instead of ``weight``.
    """

    def _check_labels(self, y):
        if not np.all(np.abs(y) == 1):
            raise InputError("LogisticLoss labels must be −1 or +1")

    def ell(self, z):
        """log(1 + e^{−y_t z_t})."""
        from scipy.special import log_expit  # imported here: scipy.special costs ~60 ms, and `run` never needs it

        return -log_expit(self.labels * z)

    def dell(self, z):
        """−y_t σ(−y_t z_t)."""
        from scipy.special import expit

        return -self.labels * expit(-self.labels * z)

    def d2ell(self, z):
        """σ(z_t)σ(−z_t) ≤ 1/4."""
        from scipy.special import expit

        return expit(z) * expit(-z)

    @property
    def smoothness(self) -> float:
        """γ_f = λ_max(SᵀWS)/4 + α (Assumption 2)."""
        return 0.25 * self.weighted_gram_max + self.alpha

    @classmethod
    def cvxpy_data_term(cls, theta, n_rows):
        """Σ_t w_t logistic(−z_t) with z = (YS)θ (parameters ``YS``, the rows y_t s_t, and ``weights``)."""
        import cvxpy as cp

        ys = cp.Parameter((n_rows, theta.size), name="YS")
        w = cp.Parameter(n_rows, nonneg=True, name="weights")
        z = cp.Variable(n_rows, name="margin")
        return DataTerm(w @ cp.logistic(-z), {"YS": ys, "weights": w}, (z == ys @ theta,))

    def cvxpy_values(self, states, labels, weights):
        """``YS`` = rows y_t s_t, ``weights`` = c_t."""
        return {"YS": labels[:, None] * states, "weights": weights}
