"""Forward-mode derivatives of the moments of a noisy rollout (regretlab.theory.moments) against independent
paths: the doubling recursion of LinearSystem.expected_stats and its central differences, and the
deterministic rollout at W = s1_cov = 0."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings

from regretlab.problems.linear import LinearSystem
from regretlab.sets import Box
from regretlab.testing.strategies import linear_systems
from regretlab.theory.moments import gram_floor, moment_recursion
from regretlab.theory.rollout import rollout_derivatives


def noiseless_copy(system):
    return LinearSystem(system.A, system.B, system.K, system.s1, system.steps, k=system.k, alpha=system.alpha,
                        reduction=system.reduction, theta_set=system.theta_set, theta1=system.theta1)


def stats_at(system, theta_gen):
    st = system.expected_stats(theta_gen)
    return st.gram, st.cross


def central(fn, x, h=1e-6):
    """Central differences of an array-valued fn at x: stacked along a new axis 0 (one per coordinate)."""
    return np.stack([(fn(x + h * e) - fn(x - h * e)) / (2 * h) for e in np.eye(len(x))])


@settings(max_examples=8, deadline=None)
@given(linear_systems(max_dim=4, max_steps=12, kinds=("stable", "unstable")))
def test_zero_noise_equals_the_deterministic_rollout(system):
    """W = Σ₁ = 0: the moment recursion gives the rollout's Γ, C, ∂Γ, ∂C to rounding."""
    th = np.vstack([system.theta1, system.theta_set.project(system.theta1 + 0.1)])
    R = rollout_derivatives(system, th)
    S = moment_recursion(system, th, order=1)
    scale = 1.0 + np.abs(R.gram).max()
    for a, b in ((S.gram, R.gram), (S.cross, R.cross), (S.dgram, R.dgram), (S.dcross, R.dcross)):
        np.testing.assert_allclose(a, b, rtol=1e-11, atol=1e-12 * scale)


@settings(max_examples=8, deadline=None)
@given(linear_systems(max_dim=4, max_steps=10, kinds=("stable",), noise=0.05))
def test_noisy_statistics_and_derivatives_match_the_doubling_path(system):
    """Γ, C equal expected_stats (the doubling recursion, an independent path); ∂Γ, ∂C equal its central
    differences; ∂²Γ, ∂²C equal central differences of the exact first derivatives."""
    assert system.noisy
    th = system.theta1
    S = moment_recursion(system, th, order=2)
    G, C = stats_at(system, th)
    np.testing.assert_allclose(S.gram[0], G, rtol=1e-11, atol=1e-13)
    np.testing.assert_allclose(S.cross[0], C, rtol=1e-11, atol=1e-13)
    dG = central(lambda x: stats_at(system, x)[0], th)
    dC = central(lambda x: stats_at(system, x)[1], th)
    tol = 1e-6 * (1 + np.abs(S.dgram).max())
    np.testing.assert_allclose(S.dgram[0], dG, rtol=1e-5, atol=tol)
    np.testing.assert_allclose(S.dcross[0], dC, rtol=1e-5, atol=tol)
    d2G = central(lambda x: moment_recursion(system, x, 1).dgram[0], th).transpose(1, 0, 2, 3)
    d2C = central(lambda x: moment_recursion(system, x, 1).dcross[0], th).transpose(1, 0, 2, 3)
    tol2 = 1e-6 * (1 + np.abs(S.d2gram).max())
    np.testing.assert_allclose(S.d2gram[0], d2G, rtol=1e-5, atol=tol2)
    np.testing.assert_allclose(S.d2cross[0], d2C, rtol=1e-5, atol=tol2)
    np.testing.assert_allclose(S.d2gram[0], S.d2gram[0].transpose(1, 0, 2, 3), rtol=1e-12, atol=1e-14 * tol2)


def test_second_derivatives_at_zero_noise_are_those_of_the_states():
    """W = Σ₁ = 0 and N steps: ∂²Γ = c Σ ∂²(s_t s_tᵀ), built here from the states' second derivatives by
    differencing the exact first-order rollout (an independent path)."""
    system = LinearSystem([[0.9, 0.2], [-0.1, 0.7]], [[0.3, 0.0], [0.1, 0.5]], [[-0.4, 0.1], [0.2, -0.3]],
                          [1.0, -0.5], 7, k=[0.1, -0.2], theta_set=Box(-np.ones(4), np.ones(4)))
    th = np.array([-0.2, 0.1, 0.05, -0.3])
    S = moment_recursion(system, th, order=2)
    d2G = central(lambda x: rollout_derivatives(system, x).dgram[0], th).transpose(1, 0, 2, 3)
    d2C = central(lambda x: rollout_derivatives(system, x).dcross[0], th).transpose(1, 0, 2, 3)
    np.testing.assert_allclose(S.d2gram[0], d2G, rtol=1e-6, atol=1e-8)
    np.testing.assert_allclose(S.d2cross[0], d2C, rtol=1e-6, atol=1e-8)


def test_overflowing_moments_are_flagged():
    system = LinearSystem([[3.0]], [[1.0]], [[-1.0]], [1.0], 400, theta_set=Box([-1.0], [1.0]), W=[[0.1]])
    S = moment_recursion(system, [[0.9], [-2.5]], order=1)
    assert S.finite.tolist() == [False, True]
    assert np.isnan(S.gram[0]).all() and np.isfinite(S.dgram[1]).all()


@settings(max_examples=6, deadline=None)
@given(linear_systems(max_dim=4, max_steps=12, noise=0.1))
def test_gram_floor_is_below_every_gram_matrix(system):
    """λ_min(Γ(θ')) ≥ c λ_min(Σ₁ + (N − 1)W) at random θ' of Θ (and far outside it)."""
    rng = np.random.default_rng(0)
    lo, hi = system.theta_set.lower, system.theta_set.upper
    th = lo + rng.random((20, system.dim)) * (hi - lo)
    th = np.vstack([th, 3 * th])
    S = moment_recursion(system, th, order=0)
    floor = gram_floor(system)
    assert floor > 0
    lam = np.linalg.eigvalsh(S.gram[S.finite])[:, 0]
    assert np.all(lam >= floor)


def test_noise_makes_the_loss_strongly_convex_without_ridge():
    """α = 0 and s₁ an eigenvector of every closed loop: the states span one line, Γ is singular and f_{θ'}
    is not strongly convex; noise makes λ_min(Γ) ≥ c λ_min(Σ₁ + (N − 1)W) > 0 for every θ'."""
    spec = dict(A=[[0.5, 0.0], [0.0, 0.8]], B=[[1.0], [0.0]], K=[[-0.3, 0.0]], s1=[1.0, 0.0], steps=10,
                alpha=0.0, theta_set=Box([-0.4, -0.4], [0.4, 0.4]))
    quiet = LinearSystem(**spec)
    noisy = LinearSystem(**spec, W=0.01 * np.eye(2))
    th = np.array([[0.1, -0.2], [-0.3, 0.3]])
    assert np.linalg.eigvalsh(moment_recursion(quiet, th, 0).gram)[:, 0] == pytest.approx([0, 0], abs=1e-15)
    lam = np.linalg.eigvalsh(moment_recursion(noisy, th, 0).gram)[:, 0]
    assert gram_floor(noisy) == pytest.approx(0.1 * 9 * 0.01, rel=1e-12)
    assert np.all(lam >= gram_floor(noisy))


# -- fixed points of the expected bifunction -------------------------------------------------------
NOISY = dict(A=[[1.0, 0.1], [0.0, 1.0]], B=[[0.0], [0.1]], K=[[-3.0, -2.5]], s1=[1.0, 0.0], steps=20, alpha=0.1,
             theta1=[-1.0, -1.0], theta_set=Box([-5.0, -5.0], [-0.5, -0.5]))


@settings(max_examples=5, deadline=None)
@given(linear_systems(max_dim=3, max_steps=10, kinds=("stable",), noise=0.05))
def test_exact_jacobians_of_a_noisy_system_match_central_differences(system):
    """∂_θ'∇f_θ'(θ) (moment derivatives) against differences of expected_stats; J_F against differences of F."""
    from regretlab.theory.fixedpoint import best_response, best_response_jacobian, gradient_jacobian

    th = system.theta1
    x = system.theta_set.project(th - 0.05)
    fd = central(lambda y: system.loss_at(y).grad(x), th).T
    J = gradient_jacobian(system, th, x)
    np.testing.assert_allclose(J, fd, rtol=1e-5, atol=1e-6 * (1 + np.abs(J).max()))
    JF = best_response_jacobian(system, th)
    fdF = central(lambda y: best_response(system, y), th, h=1e-7).T
    np.testing.assert_allclose(JF, fdF, rtol=1e-4, atol=1e-5 * (1 + np.abs(JF).max()))


def test_noise_moves_the_fixed_point_and_its_modulus():
    """The fixed point of F(θ') = argmin_Θ f_θ' with noise is not the noiseless one, and each is a fixed point
    of its own map only (docs/concepts.md, "Noise")."""
    from regretlab.theory.fixedpoint import best_response, describe_fixed_point, newton

    quiet = LinearSystem(**NOISY)
    noisy = LinearSystem(**NOISY, W=0.02 * np.eye(2), s1_cov=0.1 * np.eye(2))
    a, b = (describe_fixed_point(s, newton(s).theta) for s in (quiet, noisy))
    assert a.residual < 1e-9 and b.residual < 1e-9
    assert np.linalg.norm(a.theta - b.theta) > 0.3
    assert np.linalg.norm(best_response(noisy, a.theta) - a.theta) > 0.1
    assert a.modulus > 1.0 > b.modulus  # ‖J_F(θ*)‖₂: 1.05 without noise, 0.55 with it
    assert a.attracting and b.attracting


@settings(max_examples=6, deadline=None)
@given(linear_systems(max_dim=4, max_steps=10, noise=0.1))
def test_moment_sources_are_an_exact_decomposition(system):
    """Σ over the weighted deterministic rollouts of moment_sources equals Γ, C of the moment recursion."""
    from regretlab.theory.moments import moment_sources

    th = system.theta1
    M = system.closed_loop(th)
    G = np.zeros((system.m, system.m))
    C = np.zeros((system.m, system.p))
    for src in moment_sources(system):
        x = src.start.copy()
        for w in src.time_weights:
            G += src.coeff * system.weight * w * np.outer(x, x)
            C += src.coeff * system.weight * w * (np.outer(x, system.K @ x) + (np.outer(x, system.k) if src.mean else 0))
            x = M @ x
    S = moment_recursion(system, th, order=0)
    np.testing.assert_allclose(G, S.gram[0], rtol=1e-11, atol=1e-13)
    np.testing.assert_allclose(C, S.cross[0], rtol=1e-11, atol=1e-13)
