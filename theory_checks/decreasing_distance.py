"""Lemma 6 (decreasing distance): for η < 1/γ a projected gradient step on f_n contracts the squared
distance to θ*_n by (1 − 2α/(1/η + α)). Random θ', θ'' ∈ Θ and η ∈ (0, 1/γ)."""

from regretlab.theory.theorems import decreasing_distance_lemma

CLAIM = "Decreasing-distance lemma (projected gradient step)"


def check(ctx):
    c = ctx.constants
    if c is None:
        return []
    P = ctx.points(8)
    return [decreasing_distance_lemma(ctx.system, P[i], P[i + 1], ctx.rng.uniform(0.05, 0.99) / c.gamma, c)
            for i in range(0, len(P) - 1, 2)]
