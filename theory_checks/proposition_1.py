"""Proposition 1: ‖F(θ) − F(θ̂)‖ ≤ λ‖θ − θ̂‖ with λ = β/α (certified constants), random pairs in Θ."""

from regretlab.theory.theorems import proposition_1

CLAIM = "Proposition 1 (best responses move at most lambda times)"


def check(ctx):
    c = ctx.constants
    if c is None:
        return []
    P = ctx.points(12)
    return [proposition_1(ctx.system, P[i], P[i + 1], c) for i in range(0, len(P) - 1, 2)]
