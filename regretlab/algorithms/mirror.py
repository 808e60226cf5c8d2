"""Mirror-descent Imitation Gradient (Section 4.2):

    θ_{n+1} = argmin_{θ∈Θ} η⟨∇f_n(θ_n), θ⟩ + D_h(θ, θ_n),

with D_h the Bregman divergence of a strictly convex h. Dropping constants, this is
argmin_Θ h(θ) + ⟨η∇f_n(θ_n) − ∇h(θ_n), θ⟩, built once as a cvxpy problem with a Parameter for the
linear term (DPP) and re-solved each iteration. h = ½‖·‖² recovers Imitation Gradient.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from ..errors import InputError, SolverFailure
from .base import OnPolicyAlgorithm, check_step_size, register


def half_squared_norm(var):
    """h(θ) = ½‖θ‖² as a cvxpy expression (the default mirror map: mirror descent is then IG)."""
    import cvxpy as cp

    return 0.5 * cp.sum_squares(var)


def identity(theta):
    """∇h(θ) = θ for h = ½‖θ‖²."""
    return np.asarray(theta, dtype=float)


@register
@dataclass(frozen=True)
class MirrorDescentIG(OnPolicyAlgorithm):
    """Mirror-descent IG with mirror map h, a cvxpy-expressible strictly convex function (Section 4.2).

    Parameters
    ----------
    eta : float
        The step size η > 0.
    h : callable, optional
        ``h(var)`` builds the cvxpy expression of h for a cvxpy variable (default ½‖θ‖²).
    grad_h : callable, optional
        ``grad_h(theta)`` evaluates ∇h in numpy (default θ). Give both h and grad_h, or neither; the
        default pair gives exactly IG's projected step.
    """

    name = "mirror-ig"
    label = "mirror-descent IG"
    paper = "Section 4.2"
    uses_step_size = True

    eta: float
    h: Callable | None = None
    grad_h: Callable | None = None

    def __post_init__(self):
        object.__setattr__(self, "eta", check_step_size(self.eta))
        if (self.h is None) != (self.grad_h is None):
            raise InputError("give both h and grad_h, or neither (for h = ½‖θ‖²)")
        if self.h is None:
            object.__setattr__(self, "h", half_squared_norm)
            object.__setattr__(self, "grad_h", identity)

    def init_state(self):
        """The compiled cvxpy problem of the mirror step (built at the first update)."""
        return {"problem": None}

    def state_to_dict(self, state):
        """Nothing: the compiled problem is a cache, built again at the next update."""
        return {}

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
        step = self.eta if eta is None else eta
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
        """Name, η and the mirror map's name, JSON-ready."""
        return {"name": self.name, "eta": self.eta, "h": getattr(self.h, "__name__", "custom")}
