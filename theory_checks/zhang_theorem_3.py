"""Lemma 7 (Zhang et al. 2017, Theorem 3): with η < 1/γ and K = ⌈(1/η + α) log 4/(2α)⌉, Multiple
Imitation Gradient has R_D ≤ 2γS(θ*_{1:N}) + γ‖θ_1 − θ*_1‖² (interior optima)."""

from regretlab.algorithms import MultipleImitationGradient
from regretlab.theory.theorems import multiple_imitation_gradient_K, zhang_theorem_3

from ._common import interior

CLAIM = "Zhang et al. Theorem 3 (MIG regret vs squared path variation)"
MAX_K = 2000


def check(ctx):
    c = ctx.constants
    if c is None:
        return []
    eta = 0.5 / c.gamma
    K = multiple_imitation_gradient_K(c, eta)
    if K > MAX_K:
        return []
    result = ctx.run("mig-zhang", MultipleImitationGradient(eta, K), ctx.iterations)
    chk = zhang_theorem_3(result, c, eta, K)
    chk.applicable = chk.applicable and interior(ctx.system, result.theta_stars)
    return [chk]
