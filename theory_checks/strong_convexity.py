"""Lemma 3 (strong convexity): f(θ) − f(θ*) ≥ (α/2)‖θ − θ*‖² for every f_θ' and θ ∈ Θ."""

from regretlab.theory.theorems import strong_convexity_lemma

CLAIM = "Strong-convexity lemma"


def check(ctx):
    c = ctx.constants
    if c is None:
        return []
    P = ctx.points(8)
    return [strong_convexity_lemma(ctx.system, P[i], P[i + 1], c) for i in range(0, len(P) - 1, 2)]
