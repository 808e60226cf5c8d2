"""Numeric route: forward-mode rollout derivatives vs finite differences and vs the loss; witnesses."""

import numpy as np
import pytest
from hypothesis import given, settings

from regretlab.errors import InputError
from regretlab.problems.linear import LinearSystem
from regretlab.sets import Ball, Box
from regretlab.testing.strategies import linear_systems
from regretlab.theory.constants import (gradient_sup_at, jacobian_sup_at, max_affine_norm_ball,
                                        numeric_constants)
from regretlab.theory.rollout import rollout_derivatives, spectral_radii
from reference import grid, loss_grad, loss_hessian, loss_jacobian


def design_example():
    return LinearSystem([[1.0, 0.1], [0.0, 1.0]], [[0.0], [0.1]], [[-3.0, -2.5]], [1.0, 0.0], 60, k=[0.1],
                        alpha=0.1, theta_set=Box([-5.0, -5.0], [-0.5, -0.5]), theta1=[-1.0, -1.0])


@settings(max_examples=15, deadline=None)
@given(linear_systems(max_dim=4, max_steps=12))
def test_rollout_statistics_match_the_loss(system):
    th = system.theta1
    R = rollout_derivatives(system, th)
    loss = system.loss_at(th)
    x = system.theta_set.project(th + 0.1)
    np.testing.assert_allclose(R.hessian()[0], loss.H, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(R.grad(x)[0], loss.grad(x), rtol=1e-10, atol=1e-10)


@settings(max_examples=10, deadline=None)
@given(linear_systems(max_dim=4, max_steps=10, kinds=("stable",)))
def test_forward_mode_jacobian_matches_finite_differences(system):
    th = system.theta1
    x = system.theta_set.project(th - 0.05)
    J = rollout_derivatives(system, th).jacobian(x)[0]
    h = 1e-6
    fd = np.stack([(system.loss_at(th + h * e).grad(x) - system.loss_at(th - h * e).grad(x)) / (2 * h)
                   for e in np.eye(system.dim)], axis=1)
    np.testing.assert_allclose(J, fd, rtol=1e-5, atol=1e-6 * (1 + np.abs(J).max()))


def test_affine_decomposition_of_the_jacobian():
    s = design_example()
    R = rollout_derivatives(s, [[-2.0, -1.0], [-1.0, -3.0]])
    J0, Js = R.jacobian_affine()
    x = np.array([-0.7, -4.2])
    np.testing.assert_allclose(J0 + np.einsum("i,nikj->nkj", x, Js), R.jacobian(x), rtol=1e-12, atol=1e-12)


def test_box_sup_is_attained_at_a_vertex():
    s = design_example()
    P = np.array([[-2.0, -1.0]])
    val, arg = jacobian_sup_at(s, P)
    R = rollout_derivatives(s, P)
    rng = np.random.default_rng(0)
    inner = s.theta_set.lower + rng.random((300, 2)) * (s.theta_set.upper - s.theta_set.lower)
    norms = [np.linalg.norm(R.jacobian(x)[0], 2) for x in inner]
    assert max(norms) <= val[0] * (1 + 1e-12)
    assert any(np.allclose(arg[0], v) for v in s.theta_set.vertices())
    gval, _ = gradient_sup_at(s, P)
    assert max(np.linalg.norm(R.grad(x)[0]) for x in inner) <= gval[0] * (1 + 1e-12)


def test_trust_region_max_is_exact():
    rng = np.random.default_rng(3)
    for _ in range(5):
        H = rng.normal(size=(3, 3))
        H = H + H.T
        g = rng.normal(size=3)
        val, y = max_affine_norm_ball(H, g, 0.8)
        u = rng.normal(size=(20000, 3))
        u /= np.linalg.norm(u, axis=1, keepdims=True)
        sampled = np.linalg.norm(0.8 * u @ H + g, axis=1).max()
        assert sampled <= val * (1 + 1e-10)
        assert val <= sampled * 1.01
        assert np.linalg.norm(y) == pytest.approx(0.8)


def test_numeric_constants_on_the_design_example():
    """Each witness is attained where it says (value recomputed from a plain rollout: Hessian eigenvalues,
    gradient norm, a finite-difference Jacobian) and is at least as extreme as a 9 × 9 grid over Θ."""
    s = design_example()
    nc = numeric_constants(s, n_samples=100)
    assert nc.alpha.value == pytest.approx(np.linalg.eigvalsh(loss_hessian(s, nc.alpha.theta_gen))[0], rel=1e-12)
    assert nc.gamma.value == pytest.approx(np.linalg.eigvalsh(loss_hessian(s, nc.gamma.theta_gen))[-1], rel=1e-12)
    assert nc.G.value == pytest.approx(np.linalg.norm(loss_grad(s, nc.G.theta_gen, nc.G.theta)), rel=1e-12)
    J = loss_jacobian(s, nc.beta.theta_gen, nc.beta.theta)
    assert nc.beta.value == pytest.approx(np.linalg.norm(J, 2), rel=1e-8)
    P, vertices = grid(s.theta_set, 9), s.theta_set.vertices()
    eig = np.array([np.linalg.eigvalsh(loss_hessian(s, t))[[0, -1]] for t in P])
    assert nc.alpha.value <= eig[:, 0].min() * (1 + 1e-12)
    assert nc.gamma.value >= eig[:, 1].max() * (1 - 1e-12)
    # for fixed θ' the gradient and the Jacobian are affine in θ: their sups over the box are at vertices
    assert nc.G.value >= max(np.linalg.norm(loss_grad(s, t, v)) for t in P for v in vertices) * (1 - 1e-12)
    assert nc.beta.value >= max(np.linalg.norm(loss_jacobian(s, t, v), 2)
                                for t in grid(s.theta_set, 5) for v in vertices) * (1 - 1e-8)
    rho = [np.max(np.abs(np.linalg.eigvals(s.A + s.B @ t[None, :]))) for t in P]
    lo, hi = nc.spectral_radius
    assert lo <= min(rho) * (1 + 1e-12) and hi >= max(rho) * (1 - 1e-12)
    assert nc.D == pytest.approx(np.hypot(4.5, 4.5))


def test_ball_witnesses_and_spectral_radius():
    s = LinearSystem([[0.9, 0.1], [0.0, 0.8]], [[0.0], [1.0]], [[-0.2, -0.3]], [1.0, 1.0], 10, alpha=0.5,
                     theta_set=Ball([-0.2, -0.3], 0.2), theta1=[-0.2, -0.3])
    nc = numeric_constants(s, n_samples=50)
    assert np.isfinite(nc.beta.value) and np.isfinite(nc.G.value)
    assert np.linalg.norm(nc.beta.theta - s.theta_set.center) <= 0.2 * (1 + 1e-9)
    rho = spectral_radii(s, [[-0.2, -0.3]])[0]
    assert rho == pytest.approx(np.max(np.abs(np.linalg.eigvals(s.closed_loop([-0.2, -0.3])))))


def test_bad_batch_shape_is_rejected():
    with pytest.raises(InputError, match="d = m·p = 2"):
        rollout_derivatives(design_example(), np.zeros(3))
