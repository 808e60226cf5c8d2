"""Corollary 2 (DAgger): R_D ≤ r_1 + Σ_{n≥2}(λe^{1−λ}G)²/(2αn^{2(1−λ)}) = O(max(1, N^{2λ−1})) when λ < 1."""

from regretlab.algorithms import DAgger
from regretlab.theory.theorems import contraction_condition, dagger_corollary

CLAIM = "DAgger corollary (dynamic regret rate)"


def check(ctx):
    c = ctx.constants
    if c is None or not contraction_condition(c):
        return []
    return [dagger_corollary(ctx.run("dagger", DAgger(), ctx.iterations), c)]
