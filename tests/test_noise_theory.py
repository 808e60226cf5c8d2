"""The theory of the expected bifunction of a noisy linear system: the symbolic route against the exact
moment recursion, and (below) the constants and checks."""

from __future__ import annotations

import numpy as np
import pytest

from regretlab.problems.linear import LinearSystem
from regretlab.sets import Box

SCALAR = dict(A=[[0.8]], B=[[1.0]], K=[[-0.05]], s1=[1.15], steps=6, k=[0.3], alpha=0.15,
              theta_set=Box([-0.5], [0.4]), W=[[0.05]], s1_cov=[[0.1]])
TWO_STATE = dict(A=[[1.0, 0.1], [0.0, 0.9]], B=[[0.0], [0.5]], K=[[-0.5, -0.6]], s1=[1.0, 0.0], steps=3, k=[0.1],
                 alpha=0.3, theta_set=Box([-1.0, -1.0], [0.0, 0.0]), W=[[0.02, 0.01], [0.01, 0.03]],
                 s1_cov=0.1 * np.eye(2))


def make(spec, **changes):
    spec = {**spec, **changes}
    return LinearSystem(spec.pop("A"), spec.pop("B"), spec.pop("K"), spec.pop("s1"), spec.pop("steps"), **spec)


@pytest.mark.parametrize("spec", [SCALAR, TWO_STATE], ids=["scalar", "two-state"])
def test_symbolic_expected_loss_equals_the_moment_recursion(spec):
    """f, ∇f, ∇²f of the sympy expectation equal the exact numeric loss; ∂_θ'∇f equals central differences."""
    from regretlab.theory.symbolic import lambdified

    system = make(spec)
    fns = lambdified(system)
    rng = np.random.default_rng(0)
    lo, hi = system.theta_set.lower, system.theta_set.upper
    for _ in range(3):
        theta, gen = lo + rng.random(system.dim) * (hi - lo), lo + rng.random(system.dim) * (hi - lo)
        loss = system.loss_at(gen)
        assert fns["loss"](theta, gen) == pytest.approx(loss.value(theta), rel=1e-12, abs=1e-14)
        np.testing.assert_allclose(fns["grad"](theta, gen), loss.grad(theta), rtol=1e-12, atol=1e-13)
        np.testing.assert_allclose(fns["hessian"](gen), loss.hessian(), rtol=1e-12, atol=1e-13)
        h = 1e-6
        diff = np.array([(system.loss_at(gen + h * e).grad(theta) - system.loss_at(gen - h * e).grad(theta)) / (2 * h)
                         for e in np.eye(system.dim)]).T
        np.testing.assert_allclose(fns["cross"](theta, gen), diff, rtol=1e-6, atol=1e-8)


def test_symbolic_noise_terms_vanish_without_noise():
    """With W = s1_cov = 0 the noisy formulas are not used: the expressions are the deterministic ones."""
    import sympy as sp

    from regretlab.theory.symbolic import symbolic_loss

    quiet = make(SCALAR, W=None, s1_cov=None)
    tiny = make(SCALAR, W=[[1e-300]], s1_cov=None)  # noisy branch with a negligible W
    a, b = symbolic_loss(quiet), symbolic_loss(tiny)
    x, y = a.theta[0], a.gen[0]
    for theta, gen in ((0.1, -0.2), (0.3, 0.35)):
        va = float(a.loss.subs({x: theta, y: gen}))
        vb = float(b.loss.subs({b.theta[0]: theta, b.gen[0]: gen}))
        assert va == pytest.approx(vb, rel=1e-12)
    assert isinstance(sp.expand(a.loss), sp.Expr)


def test_describe_symbolic_names_the_noise():
    from regretlab.theory.symbolic import describe_symbolic

    text = describe_symbolic(make(SCALAR, steps=3))
    assert "E s_t²" in text and "w = 1/20" in text and "σ₁² = 1/10" in text
