"""Multiple Imitation Gradient theorem (Theorem 4): λ < 1, λ log 4 < ψ^{3/2}, η < η_max,
K = ⌈(1/η + α) log 4/(2α)⌉ ⇒ R_D ≤ γD²/(1 − 4β²η²γ³K²/α³). Run with η = η_max/2 and that K."""

from regretlab.theory import theorems as T

from .registry import claim

MAX_K = 2000


@claim("Multiple Imitation Gradient theorem (R_D bound with its eta, K)", ref="6.4")
def multiple_imitation_gradient(ctx):
    c = ctx.constants
    if c is None or not T.multiple_imitation_gradient_condition(c):
        return []
    eta = T.MIG_ETA_FRACTION * T.multiple_imitation_gradient_eta_max(c)
    if T.multiple_imitation_gradient_K(c, eta) > MAX_K:
        return []
    return [T.multiple_imitation_gradient_theorem(ctx.system, c, iterations=ctx.iterations, eta=eta)]
