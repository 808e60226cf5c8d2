"""Corollary 1: if λ < 1 there is exactly one fixed point θ* = F(θ*) in Θ (multistart deflated Newton)."""

from regretlab.theory.fixedpoint import find_fixed_points
from regretlab.theory.theorems import TheoremCheck, contraction_condition

CLAIM = "Corollary 1 (unique fixed point when lambda < 1)"


def check(ctx):
    c = ctx.constants
    if c is None or not contraction_condition(c):
        return []
    pts = find_fixed_points(ctx.system, n_starts=4 if ctx.mode == "quick" else 12)
    return [TheoremCheck("Corollary 1 (at most one)", float(len(pts)), 1.0, True),
            TheoremCheck("Corollary 1 (exists)", float(len(pts)), 1.0, True, kind="lower")]
