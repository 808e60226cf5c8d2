"""Lemma 4 (path-variation bound): for Imitation Gradient, V(θ*_{1:N}) ≤ η(βγ/α)Σ‖θ_n − θ*_n‖.
Uses Assumption 3 (interior optima): applicable only when every θ*_n of the run is interior."""

from regretlab.algorithms import ImitationGradient
from regretlab.theory.theorems import path_variation_lemma

from ._common import interior

CLAIM = "Path-variation lemma (IG)"


def check(ctx):
    c = ctx.constants
    if c is None:
        return []
    eta = 0.5 / c.gamma
    result = ctx.run("ig-half", ImitationGradient(eta), ctx.iterations)
    chk = path_variation_lemma(result, c, eta)
    chk.applicable = interior(ctx.system, result.theta_stars)
    return [chk]
