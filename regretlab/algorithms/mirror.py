"""Mirror-descent Imitation Gradient (Section 4.2):

    θ_{n+1} = argmin_{θ∈Θ} η⟨∇f_n(θ_n), θ⟩ + D_h(θ, θ_n),

with D_h the Bregman divergence of a strictly convex h. Dropping constants, this is
argmin_Θ h(θ) + ⟨η∇f_n(θ_n) − ∇h(θ_n), θ⟩, built once as a cvxpy problem with a Parameter for the
linear term (DPP) and re-solved each iteration. h = ½‖·‖² recovers Imitation Gradient.
"""

from __future__ import annotations

from typing import Callable

import numpy as np

from ..errors import SolverFailure
from .base import OnPolicyAlgorithm, check_step_size


def _half_squared_norm(var):
    import cvxpy as cp

    return 0.5 * cp.sum_squares(var)


class MirrorDescentIG(OnPolicyAlgorithm):
    """Mirror-descent IG with mirror map h (a cvxpy-expressible strictly convex function).

    ``h(var)`` builds the cvxpy expression of h and ``grad_h(theta)`` evaluates ∇h in numpy. The
    default h = ½‖θ‖², ∇h = θ gives exactly IG's projected step.
    """

    name = "mirror-ig"
    uses_step_size = True

    def __init__(self, eta: float, h: Callable | None = None, grad_h: Callable | None = None):
        self._eta = check_step_size(eta)
        if (h is None) != (grad_h is None):
            raise ValueError("give both h and grad_h, or neither (for h = ½‖θ‖²)")
        self.h = h or _half_squared_norm
        self.grad_h = grad_h or (lambda theta: np.asarray(theta, dtype=float))

    @property
    def eta(self):
        return self._eta

    def init_state(self):
        return {"problem": None}

    def _build(self, theta_set):
        import cvxpy as cp

        var = cp.Variable(theta_set.dim)
        linear = cp.Parameter(theta_set.dim)
        problem = cp.Problem(cp.Minimize(self.h(var) + linear @ var), theta_set.cvxpy_constraints(var))
        return problem, var, linear

    def update(self, state, theta, loss, theta_set, eta, alpha):
        """Solve argmin_Θ h(θ) + ⟨η∇f_n(θ_n) − ∇h(θ_n), θ⟩ (re-using the compiled problem)."""
        import cvxpy as cp

        if state["problem"] is None:
            state["problem"] = self._build(theta_set)
        problem, var, linear = state["problem"]
        step = self._eta if eta is None else eta
        linear.value = step * loss.grad(theta) - self.grad_h(theta)
        try:
            problem.solve(solver=cp.CLARABEL, tol_gap_abs=1e-12, tol_gap_rel=1e-12, tol_feas=1e-12)
        except cp.error.SolverError as exc:
            try:
                problem.solve(solver=cp.SCS, eps=1e-10, max_iters=200_000)
            except cp.error.SolverError as exc2:
                raise SolverFailure(f"mirror step failed with Clarabel ({exc}) and SCS ({exc2})") from exc2
        if problem.status not in ("optimal", "optimal_inaccurate") or var.value is None:
            raise SolverFailure(f"mirror step: solver status {problem.status}")
        return np.asarray(var.value, dtype=float)

    def params(self):
        return {"name": self.name, "eta": self._eta, "h": getattr(self.h, "__name__", "custom")}
