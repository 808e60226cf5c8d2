"""The smooth losses' certificate: a proximal-Newton polish of the conic point to rounding level.

x⁺ = argmin_Θ of the exact second-order model of f at x, solved exactly by
:func:`regretlab.qp.minimize_quadratic`, with an Armijo backtracking line search. From the interior
point's 1e-6-accurate point it converges quadratically to a KKT residual
‖x − P_Θ(x − ∇f(x)/γ)‖/max(1, ‖x‖) at rounding level; :func:`certified_argmin` accepts a solver's point
only when the polished residual is ≤ :data:`KKT_TOLERANCE`, else the next solver is tried.
"""

from __future__ import annotations

import numpy as np

from ...qp import minimize_quadratic, projected_gradient_residual
from ...sets import ThetaSet
from ..base import Certificate, Solution
from .solvers import Candidate, fallback_note, first_accepted

#: the KKT residual every smooth-loss argmin must reach (or SolverFailure is raised)
KKT_TOLERANCE = 1e-9

_EPS = np.finfo(float).eps


def proximal_newton(loss, theta_set: ThetaSet, x: np.ndarray, max_steps: int = 30):
    """Polish x ∈ Θ by proximal Newton: x⁺ = argmin_{y∈Θ} f(x) + ∇f(x)ᵀ(y − x) + ½(y − x)ᵀ∇²f(x)(y − x).

    Parameters
    ----------
    loss : Loss
        A smooth loss (``value``, ``grad``, ``hessian``, ``smoothness`` γ).
    theta_set : ThetaSet
        Θ (a box, a ball or R^m: the model's exact minimizer; other sets keep the start point).
    x : numpy.ndarray, shape (m,)
        The start point, in Θ.
    max_steps : int, default 30
        The most Newton steps taken.

    Returns
    -------
    tuple
        (x, steps, residual): the polished point, the number of Newton steps, and its KKT residual
        ‖x − P_Θ(x − ∇f(x)/γ)‖/max(1, ‖x‖).
    """
    gamma = loss.smoothness
    f, g = loss.value(x), loss.grad(x)
    residual = projected_gradient_residual(x, g, theta_set, gamma)
    steps = 0
    for steps in range(1, max_steps + 1):
        if residual <= 1e-15:
            steps -= 1
            break
        H = loss.hessian(x)
        try:
            y, _, _ = minimize_quadratic(H, H @ x - g, theta_set)
        except TypeError:  # no exact QP solver for this kind of Θ: keep the conic point
            steps -= 1
            break
        d = y - x
        decrease = float(g @ d)  # ≤ 0 (the model's decrease); tiny when converged
        t = 1.0
        for _ in range(40):
            x_new = theta_set.project(x + t * d) if t < 1 else y
            f_new = loss.value(x_new)
            if f_new <= f + 1e-4 * t * decrease + 4 * _EPS * (1 + abs(f)):
                break
            t *= 0.5
        g_new = loss.grad(x_new)
        residual_new = projected_gradient_residual(x_new, g_new, theta_set, gamma)
        if f_new > f + 4 * _EPS * (1 + abs(f)) or (residual_new >= residual and residual <= KKT_TOLERANCE):
            break  # no further progress possible at rounding level
        x, f, g, residual = x_new, f_new, g_new, residual_new
    return x, steps, residual


def certified_argmin(loss, theta_set: ThetaSet, solvers, max_steps: int = 30) -> Solution:
    """θ* = argmin_Θ f: the first conic point that :func:`proximal_newton` polishes to ≤ :data:`KKT_TOLERANCE`.

    Parameters
    ----------
    loss : SmoothConvexDataLoss
        The loss.
    theta_set : ThetaSet
        Θ.
    solvers : sequence of str or cvxpy Solver
        The conic solvers, in order.
    max_steps : int, default 30
        The most Newton steps per candidate.

    Returns
    -------
    Solution
        θ*, f(θ*) and a certificate whose method is "<solver>+proximal-newton".
    """

    def accept(candidate: Candidate, tried: list):
        x, steps, residual = proximal_newton(loss, theta_set, theta_set.project(candidate.theta), max_steps)
        if residual > KKT_TOLERANCE:
            tried.append(f"{candidate.solver}: status {candidate.status}, KKT residual {residual:.2g} after "
                         f"{steps} Newton steps")
            return None
        note = fallback_note(tried, candidate, "polished to full precision")
        cert = Certificate(residual, f"{candidate.solver}+proximal-newton", candidate.iterations + steps, None, note)
        return Solution(x, loss.value(x), cert)

    return first_accepted(loss, theta_set, solvers, accept)
