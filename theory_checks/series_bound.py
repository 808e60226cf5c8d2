"""Lemma 5 (series bound): Σ‖θ_n − θ*_n‖ ≤ ‖θ_1 − θ*_1‖ + ρΣ‖θ_n − θ*_n‖ + V(θ*_{1:N}) for Imitation
Gradient, ρ = (1 − αη + γ²η²)^{1/2}; uses ∇f_n(θ*_n) = 0 (Assumption 3)."""

from regretlab.algorithms import ImitationGradient
from regretlab.theory.theorems import series_bound_lemma

from ._common import interior

CLAIM = "Series-bound lemma (IG)"


def check(ctx):
    c = ctx.constants
    if c is None:
        return []
    eta = 0.5 / c.gamma
    result = ctx.run("ig-half", ImitationGradient(eta), ctx.iterations)
    chk = series_bound_lemma(result, c, eta)
    chk.applicable = interior(ctx.system, result.theta_stars)
    return [chk]
