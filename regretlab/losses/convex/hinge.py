"""Soft-margin SVM: ℓ(z, y) = max(0, 1 − yz), y ∈ {−1, +1} — strongly convex, not smooth."""

from __future__ import annotations

from functools import cached_property

import numpy as np

from ...errors import InputError
from ...sets import ThetaSet
from . import hinge_dual
from .data_loss import ConvexDataLoss, DataTerm


class HingeLoss(ConvexDataLoss):
    """Soft-margin SVM: f(θ) = Σ_t c_t max(0, 1 − y_t s_tᵀθ) + (α/2)‖θ‖², labels y_t ∈ {−1, +1}.

    Assumption 1 holds with α_f = α; Assumption 2 does **not** (``smoothness`` is ``None``): ∇f jumps
    across the kinks y_t s_tᵀθ = 1, so the γ-based results (the IG / MIG step-size conditions) are
    inapplicable. ``grad`` is the subgradient with ℓ′ = 0 on the kinks; ``hessian`` is αI, the Hessian
    wherever it exists. :meth:`argmin` is certified by the KKT residual of a dual-recovered subgradient
    (step 1/(λ_max(SᵀWS) + α)) and a Lagrangian duality gap (:mod:`~regretlab.losses.convex.hinge_dual`).
    Single-output θ ∈ R^m.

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

    solver_overrides = {"SCS": {"eps_abs": 1e-8, "eps_rel": 1e-8, "max_iters": 100_000}}

    def _check_labels(self, y):
        if not np.all(np.abs(y) == 1):
            raise InputError("HingeLoss labels must be −1 or +1")

    def ell(self, z):
        """max(0, 1 − y_t z_t)."""
        return np.maximum(0.0, 1.0 - self.labels * z)

    def dell(self, z):
        """−y_t where the margin 1 − y_t z_t > 0, else 0."""
        return np.where(1.0 - self.labels * z > 0, -self.labels, 0.0)

    def d2ell(self, z):
        """0 (off the kinks)."""
        return np.zeros_like(z)

    @property
    def smoothness(self) -> None:
        """``None``: the hinge loss is not smooth (Assumption 2 fails), γ-based theorems do not apply."""
        return None

    @classmethod
    def cvxpy_data_term(cls, theta, n_rows):
        """Σ_t w_t u_t with slacks u ≥ 0, u ≥ 1 − (YS)θ, whose duals are the multipliers λ."""
        import cvxpy as cp

        ys = cp.Parameter((n_rows, theta.size), name="YS")
        w = cp.Parameter(n_rows, nonneg=True, name="weights")
        u = cp.Variable(n_rows, name="slack")
        margin = ys @ theta + u >= 1
        return DataTerm(w @ u, {"YS": ys, "weights": w}, (margin, u >= 0), margin)

    def cvxpy_values(self, states, labels, weights):
        """``YS`` = rows y_t s_t, ``weights`` = c_t."""
        return {"YS": labels[:, None] * states, "weights": weights}

    # -- the certificate (hinge_dual) -------------------------------------------------------
    @cached_property
    def margin_rows(self) -> np.ndarray:
        """A, the rows a_t = y_t s_t (margins 1 − Aθ)."""
        return self.labels[:, None] * self.states

    def dual_bound(self, lam, theta_set: ThetaSet) -> float:
        """q(λ) = min_{θ∈Θ} Σ_t λ_t(1 − y_t s_tᵀθ) + (α/2)‖θ‖² for λ ∈ [0, c]: a lower bound on min_Θ f.

        Parameters
        ----------
        lam : array_like, shape (n,)
            The multipliers λ (clipped to [0, c]).
        theta_set : ThetaSet
            Θ.

        Returns
        -------
        float
            q(λ).
        """
        return hinge_dual.dual_bound(self.margin_rows, self.weights, self.alpha, lam, theta_set)

    def duality_gap(self, theta, lam, theta_set: ThetaSet) -> float:
        """f(θ) − q(λ) ≥ f(θ) − min_Θ f ≥ (α/2)‖θ − θ*‖² for θ ∈ Θ and any λ ∈ [0, c] (weak duality).

        Parameters
        ----------
        theta : array_like, shape (m,)
            A point θ ∈ Θ.
        lam : array_like, shape (n,)
            The multipliers λ.
        theta_set : ThetaSet
            Θ.

        Returns
        -------
        float
            The gap.
        """
        return self.value(theta) - self.dual_bound(lam, theta_set)

    def subgradient_from_duals(self, theta, lam, tol: float = 1e-9) -> tuple[np.ndarray, np.ndarray]:
        """(g, λ̂): λ clipped to ∂ max(0, ·) at θ and g = αθ − Σ_t λ̂_t y_t s_t ∈ ∂f(θ) (up to the kink tol).

        Parameters
        ----------
        theta : array_like, shape (m,)
            The point θ.
        lam : array_like, shape (n,)
            The multipliers λ.
        tol : float, default 1e-9
            The relative width of the kink.

        Returns
        -------
        tuple of numpy.ndarray
            The subgradient g and the multipliers λ̂.
        """
        return hinge_dual.subgradient_from_duals(self.margin_rows, self.weights, self.alpha, self._theta(theta),
                                                 lam, tol)

    def kkt_residual(self, theta, lam, theta_set: ThetaSet, tol: float = 1e-7) -> float:
        """‖θ − P_Θ(θ − g/L)‖/max(1, ‖θ‖) for the dual-recovered subgradient g, L = λ_max(SᵀWS) + α.

        Parameters
        ----------
        theta : array_like, shape (m,)
            The point θ.
        lam : array_like, shape (n,)
            The multipliers λ.
        theta_set : ThetaSet
            Θ.
        tol : float, default 1e-7
            The relative width of the kink.

        Returns
        -------
        float
            The residual.
        """
        return hinge_dual.kkt_residual(self.margin_rows, self.weights, self.alpha, self._theta(theta), lam,
                                       theta_set, self.weighted_gram_max + self.alpha, tol)

    def hessian(self, theta) -> np.ndarray:
        """αI: the Hessian of f off the kinks y_t s_tᵀθ = 1 (f is not twice differentiable on them).

        Parameters
        ----------
        theta : array_like, shape (m,)
            The point θ.

        Returns
        -------
        numpy.ndarray, shape (m, m)
            αI.
        """
        self._theta(theta)
        return self.alpha * np.eye(self.dim)

    def _certified_argmin(self, theta_set, solvers):
        return hinge_dual.certified_argmin(self, theta_set, solvers)
