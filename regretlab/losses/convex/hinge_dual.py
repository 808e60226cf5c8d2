"""The hinge loss's certificate: a dual-recovered subgradient and a rigorous Lagrangian duality gap.

For multipliers λ_t ∈ [0, c_t] of the margin constraints, with rows a_t = y_t s_t of A,

* g = αθ − Aᵀλ̂ ∈ ∂f(θ) once λ̂ is clipped to the subdifferential of max(0, ·) at θ
  (:func:`subgradient_from_duals`); its KKT residual ‖θ − P_Θ(θ − g/L)‖/max(1, ‖θ‖) with
  L = λ_max(SᵀWS) + α is zero at the minimizer;
* q(λ) = min_{θ∈Θ} Σ_t λ_t(1 − a_tᵀθ) + (α/2)‖θ‖² ≤ min_Θ f (weak duality), in closed form through
  θ_λ = P_Θ(Aᵀλ/α) (:func:`dual_bound`), so f(θ) − q(λ) ≥ f(θ) − f(θ*) ≥ (α/2)‖θ − θ*‖².

:func:`certified_argmin` polishes each conic point by the exact active set
(:func:`~regretlab.losses.convex.active_set.polish_hinge`) and returns θ* with both parts.
"""

from __future__ import annotations

import numpy as np

from ...qp import projected_gradient_residual
from ...sets import ThetaSet
from ..base import Certificate, Solution
from .active_set import polish_hinge
from .solvers import Candidate, fallback_note, first_accepted


def dual_bound(A: np.ndarray, c: np.ndarray, alpha: float, lam, theta_set: ThetaSet) -> float:
    """q(λ) = min_{θ∈Θ} Σ_t λ_t(1 − a_tᵀθ) + (α/2)‖θ‖² for λ clipped to [0, c]: a lower bound on min_Θ f.

    Parameters
    ----------
    A : numpy.ndarray, shape (n, m)
        The rows a_t = y_t s_t.
    c : numpy.ndarray, shape (n,)
        The weights c_t.
    alpha : float
        α > 0.
    lam : array_like, shape (n,)
        The multipliers λ.
    theta_set : ThetaSet
        Θ (exact for a Box, Ball or R^m: θ_λ = P_Θ(Aᵀλ/α)).

    Returns
    -------
    float
        q(λ).
    """
    lam = np.clip(np.asarray(lam, dtype=float), 0.0, c)
    v = A.T @ lam
    th = theta_set.project(v / alpha)
    return float(lam.sum() - v @ th + 0.5 * alpha * (th @ th))


def subgradient_from_duals(A: np.ndarray, c: np.ndarray, alpha: float, x: np.ndarray, lam,
                           tol: float = 1e-9) -> tuple[np.ndarray, np.ndarray]:
    """(g, λ̂): λ clipped to ∂ max(0, ·) at x, and g = αx − Aᵀλ̂ ∈ ∂f(x) (up to the kink tolerance).

    λ̂_t = c_t where the margin 1 − a_tᵀx > tol, 0 where < −tol, and λ_t clipped to [0, c_t] on the kink.

    Parameters
    ----------
    A : numpy.ndarray, shape (n, m)
        The rows a_t = y_t s_t.
    c : numpy.ndarray, shape (n,)
        The weights c_t.
    alpha : float
        α > 0.
    x : numpy.ndarray, shape (m,)
        The point θ.
    lam : array_like, shape (n,)
        The multipliers λ (e.g. a solver's duals).
    tol : float, default 1e-9
        The relative width of the kink.

    Returns
    -------
    tuple of numpy.ndarray
        The subgradient g and the multipliers λ̂.
    """
    margins = 1.0 - A @ x
    scale = tol * (1.0 + np.abs(A).sum(axis=1) * np.abs(x).max(initial=0.0))
    lam = np.clip(np.asarray(lam, dtype=float), 0.0, c)
    lam = np.where(margins > scale, c, np.where(margins < -scale, 0.0, lam))
    return alpha * x - A.T @ lam, lam


def kkt_residual(A, c, alpha, x, lam, theta_set: ThetaSet, lipschitz: float, tol: float = 1e-7) -> float:
    """‖x − P_Θ(x − g/L)‖/max(1, ‖x‖) for the dual-recovered subgradient g (:func:`subgradient_from_duals`).

    Parameters
    ----------
    A : numpy.ndarray, shape (n, m)
        The rows a_t = y_t s_t.
    c : numpy.ndarray, shape (n,)
        The weights c_t.
    alpha : float
        α > 0.
    x : numpy.ndarray, shape (m,)
        The point θ.
    lam : array_like, shape (n,)
        The multipliers λ.
    theta_set : ThetaSet
        Θ.
    lipschitz : float
        The step scale L = λ_max(SᵀWS) + α.
    tol : float, default 1e-7
        The relative width of the kink.

    Returns
    -------
    float
        The residual.
    """
    g, _ = subgradient_from_duals(A, c, alpha, x, lam, tol)
    return projected_gradient_residual(x, g, theta_set, lipschitz)


def certified_argmin(loss, theta_set: ThetaSet, solvers) -> Solution:
    """θ* = argmin_Θ f for a :class:`~regretlab.losses.convex.HingeLoss`, with λ as ``Solution.multipliers``.

    A solver's point is accepted when the active-set polish makes it exact, or when its status is
    optimal and its duality gap is ≤ 1e-7·(1 + |f|); otherwise the next solver is tried.

    Parameters
    ----------
    loss : HingeLoss
        The loss.
    theta_set : ThetaSet
        Θ.
    solvers : sequence of str or cvxpy Solver
        The conic solvers, in order.

    Returns
    -------
    Solution
        θ*, f(θ*), a certificate with the KKT residual and the duality gap, and ``multipliers`` λ ∈ [0, c].
    """
    A, c, alpha = loss.margin_rows, loss.weights, loss.alpha

    def accept(candidate: Candidate, tried: list):
        x = theta_set.project(candidate.theta)
        lam = np.zeros(loss.n_samples) if candidate.duals is None else candidate.duals[: loss.n_samples]
        _, lam = subgradient_from_duals(A, c, alpha, x, lam, tol=1e-7)
        gap = loss.duality_gap(x, lam, theta_set)
        method = candidate.solver
        polished = polish_hinge(A, c, alpha, theta_set, x)
        if polished is not None:
            xp, lamp = polished
            gap_p = loss.duality_gap(xp, lamp, theta_set)
            # the polished point satisfies the KKT conditions exactly; the gap, quadratic in the error,
            # cannot rank points closer than ~1e-8, so keep it unless its gap is clearly worse
            if gap_p <= gap + 1e-12 * (1.0 + abs(loss.value(xp))):
                x, lam, gap, method = xp, lamp, gap_p, candidate.solver + "+active-set"
        value = loss.value(x)
        if polished is None and not (candidate.status == "optimal" and gap <= 1e-7 * (1.0 + abs(value))):
            tried.append(f"{candidate.solver}: status {candidate.status}, duality gap {gap:.2g}, "
                         "active-set polish failed")
            return None
        note = fallback_note(tried, candidate, "polished to an exact active-set solution")
        cert = Certificate(loss.kkt_residual(x, lam, theta_set), method, candidate.iterations, max(gap, 0.0), note)
        solution = Solution(x, value, cert)
        solution.multipliers = lam  # the certifying λ ∈ [0, c]: check with kkt_residual / duality_gap
        return solution

    return first_accepted(loss, theta_set, solvers, accept)
