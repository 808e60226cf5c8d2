"""The rates in N: the fitted growth exponent of R_D(N) over N/2..N is at most each theorem's — DAgger
max(0, 2λ − 1) (Corollary 2: R_D = O(max(1, N^{2λ−1}))), Imitation Gradient and Multiple Imitation
Gradient 0 (Theorems 3, 4: R_D = O(1)) — plus a finite-N slack of 0.05, each with its hypotheses."""

from regretlab.algorithms import DAgger, ImitationGradient, MultipleImitationGradient
from regretlab.theory import theorems as T

from .registry import claim

MAX_K = 2000


@claim("Rates in N (fitted growth exponent of R_D vs each theorem's)", ref="6")
def regret_rates(ctx):
    c = ctx.constants
    if c is None or not T.contraction_condition(c):
        return []
    N = ctx.iterations * 2
    out = [T.dynamic_regret_rate(ctx.system, ctx.run("dagger-rate", DAgger(), N), c)]
    if T.imitation_gradient_condition(c):
        run = ctx.run("ig-theorem", ImitationGradient(T.imitation_gradient_eta(c)), N)
        out.append(T.dynamic_regret_rate(ctx.system, run, c))
    if T.multiple_imitation_gradient_condition(c):
        eta = T.MIG_ETA_FRACTION * T.multiple_imitation_gradient_eta_max(c)
        K = T.multiple_imitation_gradient_K(c, eta)
        if K <= MAX_K:
            out.append(T.dynamic_regret_rate(ctx.system, ctx.run("mig-theorem", MultipleImitationGradient(eta, K), N), c))
    return out
