"""The ridge loss: value/gradient/Hessian against finite differences and a direct evaluation, the
row-major multi-output convention, declared constants, and the sufficient-statistics algebra."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from regretlab.errors import InputError
from regretlab.losses import RidgeLoss, RidgeStats
from regretlab.testing.strategies import regression_data


def data(seed, n, m, p):
    rng = np.random.default_rng(seed)
    return rng.standard_normal((n, m)), rng.standard_normal((n, p)), rng


def direct_value(S, U, theta_matrix, alpha, c):
    """c Σ_t ‖θᵀ s_t − u_t‖² + α/2 ‖θ‖²_F, evaluated from the raw data."""
    return c * sum(np.sum((theta_matrix.T @ s - u) ** 2) for s, u in zip(S, U)) + 0.5 * alpha * np.sum(theta_matrix**2)


@settings(max_examples=30, deadline=None)
@given(sux=regression_data(), alpha=st.floats(0.01, 5.0), c=st.sampled_from([1.0, 0.1]))
def test_value_grad_hessian(sux, alpha, c):
    S, U, X = sux
    m, p = S.shape[1], U.shape[1]
    loss = RidgeLoss.from_data(S, U, alpha, weight=c)
    x = X[0]
    theta = x.reshape(m, p)  # row-major: x[i*p + j] = θ[i, j]
    assert loss.value(x) == pytest.approx(direct_value(S, U, theta, alpha, c), rel=1e-10, abs=1e-10)
    eps = 1e-6
    fd = np.array([(loss.value(x + eps * e) - loss.value(x - eps * e)) / (2 * eps) for e in np.eye(m * p)])
    assert np.allclose(loss.grad(x), fd, rtol=1e-5, atol=1e-5)
    fd_h = np.array([(loss.grad(x + eps * e) - loss.grad(x - eps * e)) / (2 * eps) for e in np.eye(m * p)])
    assert np.allclose(loss.hessian(x), fd_h, rtol=1e-5, atol=1e-5)
    eig = np.linalg.eigvalsh(loss.hessian(x))
    assert loss.strong_convexity == pytest.approx(eig[0], rel=1e-9, abs=1e-9)
    assert loss.smoothness == pytest.approx(eig[-1], rel=1e-9)


@settings(max_examples=30, deadline=None)
@given(regression_data(min_samples=2, points=10))
def test_declared_constants_bound_secants(sux):
    """Assumptions 1–2 for the declared α_f, γ_f: α_f‖Δ‖² ≤ ⟨∇f(x)−∇f(y), Δ⟩ ≤ γ_f‖Δ‖²."""
    S, U, X = sux
    loss = RidgeLoss.from_data(S, U, 0.3, weight=1.0 / len(S))
    for x, y in zip(X[::2], X[1::2]):
        delta = x - y
        inner = (loss.grad(x) - loss.grad(y)) @ delta
        assert loss.strong_convexity * (delta @ delta) <= inner * (1 + 1e-10) + 1e-12
        assert inner <= loss.smoothness * (delta @ delta) * (1 + 1e-10) + 1e-12


def test_sum_of_losses_equals_pooled_data():
    S1, U1, _ = data(1, 20, 3, 2)
    S2, U2, _ = data(2, 15, 3, 2)
    pooled = RidgeLoss.from_data(np.vstack([S1, S2]), np.vstack([U1, U2]), 0.4)
    summed = RidgeLoss.from_data(S1, U1, 0.1) + RidgeLoss.from_data(S2, U2, 0.3)
    x = np.linspace(-1, 1, 6)
    assert summed.value(x) == pytest.approx(pooled.value(x), rel=1e-12)
    assert summed.stats.n_samples == 35
    assert sum([RidgeLoss.from_data(S1, U1, 0.1), RidgeLoss.from_data(S2, U2, 0.3)]).value(x) == pytest.approx(pooled.value(x))


def test_argmin_and_excess_against_an_independent_solver():
    """θ* against scipy's BVLS on the raw least-squares problem; f(θ*) and the excess f(x) − f(θ*) against
    :func:`direct_value` of the raw data, not against the value the solver stored."""
    from scipy.optimize import lsq_linear

    from regretlab.sets import Box

    S, U, rng = data(5, 40, 3, 1)
    c, alpha = 1 / 40, 0.2
    loss = RidgeLoss.from_data(S, U, alpha, weight=c)
    box = Box(-0.1 * np.ones(3), 0.1 * np.ones(3))
    sol = loss.argmin(box)
    M = np.vstack([np.sqrt(c) * S, np.sqrt(alpha / 2) * np.eye(3)])
    ref = lsq_linear(M, np.concatenate([np.sqrt(c) * U[:, 0], np.zeros(3)]), bounds=(box.lower, box.upper),
                     method="bvls", tol=1e-14).x
    np.testing.assert_allclose(sol.theta, ref, rtol=0, atol=1e-12)
    assert np.any(np.isclose(np.abs(ref), 0.1))  # a constraint is active: not the unconstrained solution
    f_star = direct_value(S, U, ref.reshape(3, 1), alpha, c)
    assert sol.value == pytest.approx(f_star, rel=1e-12)
    for _ in range(10):
        x = box.project(rng.standard_normal(3))
        excess = direct_value(S, U, x.reshape(3, 1), alpha, c) - f_star
        assert loss.excess(x, sol) == pytest.approx(excess, rel=1e-8, abs=1e-13)
        assert loss.excess(x, sol) >= 0.0


def test_bad_inputs():
    with pytest.raises(InputError, match="same n rows"):
        RidgeStats.from_data(np.ones((3, 2)), np.ones((4, 1)))
    with pytest.raises(InputError, match="finite"):
        RidgeStats.from_data(np.array([[np.nan, 1.0]]), np.ones((1, 1)))
    with pytest.raises(InputError, match="alpha"):
        RidgeLoss.from_data(np.ones((3, 2)), np.ones((3, 1)), -1.0)
    loss = RidgeLoss.from_data(np.ones((3, 2)), np.ones((3, 1)), 1.0)
    with pytest.raises(InputError, match="length"):
        loss.value(np.ones(3))


def test_ridge_hessian_of_a_stack_is_the_entrywise_second_derivative_of_each_loss():
    """H = 2(G ⊗ I_p) + αI for a stack of Gram matrices and weights, entry by entry from its definition
    ∂²f/∂θ_ij∂θ_kl = 2 G_ik δ_jl + α δ_ik δ_jl (row-major index i·p + j), and the loss's own H."""
    from regretlab.losses.ridge import ridge_hessian

    rng = np.random.default_rng(2)
    m, p = 3, 2
    S = rng.standard_normal((4, 10, m))
    grams = np.einsum("kna,knb->kab", S, S)
    alphas = np.array([0.0, 0.5, 1.0, 7.0])
    H = ridge_hessian(grams, p, alphas)
    assert H.shape == (4, m * p, m * p)
    for G, a, Hk in zip(grams, alphas, H):
        expected = np.array([[2 * G[i, k] * (j == l) + a * (i == k and j == l) for k in range(m) for l in range(p)]
                             for i in range(m) for j in range(p)])
        np.testing.assert_array_equal(Hk, expected)
    loss = RidgeLoss.from_data(S[1], rng.standard_normal((10, p)), alpha=0.5)
    np.testing.assert_array_equal(loss.H, ridge_hessian(loss.stats.gram, p, 0.5))


def test_the_statistics_route_without_a_root_gives_the_same_values():
    """Without the data's square root R (``root=None``: statistics summed by hand) values come from
    ½xᵀHx − bᵀx + κ: the same f and f(θ*) as the raw data, also for a sum of losses (the κ's add)."""
    from regretlab.sets import Box

    def rootless(S, U):
        s = RidgeStats.from_data(S, U, 0.1)
        return RidgeStats(s.gram, s.cross, s.const, s.n_samples)

    S1, U1, rng = data(3, 12, 3, 1)
    S2, U2, _ = data(4, 9, 3, 1)
    one = RidgeLoss(rootless(S1, U1), 0.2)
    both = one + RidgeLoss(rootless(S2, U2), 0.0)
    box = Box(-0.2 * np.ones(3), 0.2 * np.ones(3))
    for loss, (S, U) in ((one, (S1, U1)), (both, (np.vstack([S1, S2]), np.vstack([U1, U2])))):
        assert loss.stats.root is None
        for x in rng.standard_normal((4, 3)):
            assert loss.value(x) == pytest.approx(direct_value(S, U, x.reshape(3, 1), 0.2, 0.1), rel=1e-10)
        sol = loss.argmin(box)
        np.testing.assert_allclose(sol.theta, RidgeLoss.from_data(S, U, 0.2, weight=0.1).argmin(box).theta,
                                   rtol=0, atol=1e-12)
        assert sol.value == pytest.approx(direct_value(S, U, sol.theta.reshape(3, 1), 0.2, 0.1), rel=1e-10)
