"""Symbolic (sympy) route vs the numeric forward-mode route and the implicit-function Jacobian."""

import numpy as np
import pytest
from hypothesis import given, settings

from regretlab.errors import InputError
from regretlab.problems.linear import LinearSystem
from regretlab.sets import Box
from regretlab.testing.strategies import scalar_systems
from regretlab.theory.fixedpoint import best_response, best_response_jacobian, find_fixed_points
from regretlab.theory.rollout import rollout_derivatives
from regretlab.theory.symbolic import (describe_symbolic, fixed_point_derivative, lambdified,
                                       symbolic_best_response)


def small():
    return LinearSystem([[0.9, 0.2], [0.0, 0.7]], [[0.0], [1.0]], [[-0.1, -0.4]], [1.0, -0.5], 5, k=[0.2],
                        alpha=0.3, theta_set=Box([-1.0, -1.0], [0.5, 0.5]), theta1=[0.0, 0.0])


def scalar():
    return LinearSystem([[0.9]], [[0.5]], [[-0.4]], [1.0], 8, k=[0.2], alpha=0.5, theta_set=Box([-1.5], [0.5]))


@pytest.mark.parametrize("make", [small, scalar])
def test_symbolic_and_numeric_derivatives_agree(make):
    s = make()
    f = lambdified(s)
    rng = np.random.default_rng(0)
    for _ in range(3):
        gen, th = rng.uniform(-0.8, 0.3, s.dim), rng.uniform(-1, 1, s.dim)
        R = rollout_derivatives(s, gen)
        loss = s.loss_at(gen)
        assert f["loss"](th, gen) == pytest.approx(loss.value(th), rel=1e-10, abs=1e-12)
        np.testing.assert_allclose(f["grad"](th, gen), loss.grad(th), rtol=1e-10, atol=1e-12)
        np.testing.assert_allclose(f["hessian"](gen), loss.H, rtol=1e-10, atol=1e-12)
        np.testing.assert_allclose(f["cross"](th, gen), R.jacobian(th)[0], rtol=1e-9, atol=1e-11)


def test_exact_map_F_and_its_derivative_at_the_fixed_point():
    s = scalar()
    y, F = symbolic_best_response(s)
    for t in (-1.0, -0.2, 0.3):
        x = float(F.subs(y, t))
        assert np.clip(x, -1.5, 0.5) == pytest.approx(best_response(s, [t])[0], rel=1e-12)
    p = find_fixed_points(s)[0]
    assert fixed_point_derivative(s, p.theta[0]) == pytest.approx(best_response_jacobian(s, p.theta)[0, 0], rel=1e-8)


def test_limits_are_enforced_and_reported():
    big = LinearSystem(np.eye(2) * 0.5, [[0.0], [1.0]], [[-0.1, -0.4]], [1.0, 0.0], 40, alpha=0.3)
    with pytest.raises(InputError, match="N ≤ 10"):
        lambdified(big)
    assert "not shown" in describe_symbolic(big)
    assert "∂_θ'∇f_θ'(θ)" in describe_symbolic(small())
    assert "F(θ')" in describe_symbolic(scalar())


def test_three_routes_agree_on_the_constants_of_a_scalar_system():
    """symbolic (exact polynomial extrema) ∈ [numeric witness, certified bound] and close to both."""
    from regretlab.theory.certified import certified_constants
    from regretlab.theory.constants import numeric_constants
    from regretlab.theory.symbolic import symbolic_constants
    from budgets import FAST_BOXES

    s = scalar()
    exact = symbolic_constants(s)
    num = numeric_constants(s, n_samples=100)
    cert = certified_constants(s, rel_tol=1e-3, boxes=FAST_BOXES)
    assert cert["alpha"].bound <= exact["alpha"] * (1 + 1e-12) and exact["alpha"] <= num.alpha.value * (1 + 1e-9)
    assert num.alpha.value == pytest.approx(exact["alpha"], rel=1e-6)
    for k in ("gamma", "beta", "G"):
        w = getattr(num, k).value
        assert w <= exact[k] * (1 + 1e-9) <= cert[k].bound * (1 + 1e-9), k
        assert w == pytest.approx(exact[k], rel=1e-6), k
        assert cert[k].bound <= exact[k] * 1.01, k


@settings(max_examples=4, deadline=None)
@given(scalar_systems(max_steps=6))
def test_symbolic_constants_bound_the_numeric_witnesses_on_random_scalar_systems(system):
    from regretlab.theory.constants import numeric_constants
    from regretlab.theory.symbolic import symbolic_constants

    exact = symbolic_constants(system)
    num = numeric_constants(system, n_samples=60)
    assert exact["alpha"] <= num.alpha.value * (1 + 1e-9)
    assert num.alpha.value == pytest.approx(exact["alpha"], rel=1e-5)
    for k in ("gamma", "beta", "G"):
        assert getattr(num, k).value <= exact[k] * (1 + 1e-9) + 1e-12, k
        assert getattr(num, k).value == pytest.approx(exact[k], rel=1e-5, abs=1e-12), k
