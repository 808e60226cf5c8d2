"""β's θ'-gradient along the top singular pair and the vertex ascent in θ' (pointwise.ascend_beta).

Independent references: the full second-order forward mode (itself checked against finite differences in
test_theory_constants.py), and tests/reference.py's plain-loop rollout with a finite-difference Jacobian.
"""

import numpy as np
import pytest

from regretlab.testing.strategies import random_system
from regretlab.theory import constants, rollout
from regretlab.theory.pointwise import ascend_beta, jacobian_sup_at
from regretlab.theory.rollout import jacobian_form_gradient, rollout_derivatives
from reference import loss_jacobian


@pytest.mark.parametrize("shape, noise", [((3, 2), 0.0), ((2, 2), 0.3)])
def test_form_gradient_equals_the_contracted_second_derivative(monkeypatch, shape, noise):
    """φ = uᵀJv and ∂φ/∂θ'_k from the 2d + 1 directions equal uᵀJv and uᵀ(∂_kJ)v of order=2 (forced past the
    size at which the function itself takes order=2; with noise it takes the moment recursion)."""
    monkeypatch.setattr(rollout, "SECOND_ORDER_DIRECT_BYTES", 0)
    rng = np.random.default_rng(5)
    s = random_system(rng, *shape, kind="stable", steps=9, noise=noise)
    ts = s.theta_set
    P = ts.lower + rng.random((3, s.dim)) * (ts.upper - ts.lower)
    X = ts.lower + rng.random((3, s.dim)) * (ts.upper - ts.lower)
    u, v = rng.normal(size=(3, s.dim)), rng.normal(size=(3, s.dim))
    R = rollout_derivatives(s, P, order=2)
    phi, grad = jacobian_form_gradient(s, P, X, u, v)
    scale = np.abs(grad).max()
    np.testing.assert_allclose(phi, np.einsum("nl,nlj,nj->n", u, R.jacobian(X), v), rtol=1e-11)
    np.testing.assert_allclose(grad, np.einsum("nl,nklj,nj->nk", u, R.jacobian_derivative(X), v),
                               rtol=1e-10, atol=1e-12 * scale)


def _ascent_case():
    # d = 9: the inner sup over θ is the vertex ascent (512 vertices), as at large d
    return random_system(np.random.default_rng(4), 3, 3, kind="stable", steps=6)


def test_ascent_is_monotone_attained_and_deterministic():
    """Never below its start (on a box of 2^4 vertices the inner sup is exact, so the start's value is
    jacobian_sup_at's); each value is ‖J(θ', θ)‖₂ at the returned pair, recomputed by a plain-loop rollout
    with a finite-difference Jacobian; the returned θ' is a vertex; two runs are identical."""
    s = random_system(np.random.default_rng(11), 2, 2, kind="stable", steps=8)
    starts = np.where(np.random.default_rng(0).random((5, s.dim)) < 0.5, s.theta_set.lower, s.theta_set.upper)
    start_vals, _ = jacobian_sup_at(s, starts)
    vals, X, TH = ascend_beta(s, starts)
    assert np.all(vals >= start_vals)
    for v, x, th in zip(vals, X, TH):
        assert v == pytest.approx(np.linalg.norm(loss_jacobian(s, x, th), 2), rel=1e-6)
        assert np.all((x == s.theta_set.lower) | (x == s.theta_set.upper))
    s9 = _ascent_case()
    runs = [ascend_beta(s9, s9.theta_set.vertices()[::97], rng=np.random.default_rng(3)) for _ in range(2)]
    for a, b in zip(*runs):
        np.testing.assert_array_equal(a, b)
    vals9, X9, TH9 = runs[0]
    i = int(np.argmax(vals9))
    assert vals9[i] == pytest.approx(np.linalg.norm(loss_jacobian(s9, X9[i], TH9[i]), 2), rel=1e-6)


def test_ascent_finds_the_enumerated_maximum_over_vertices():
    """On d = 4 (16 vertices θ', each with its exact sup over the 16 vertices θ), the ascent from three
    vertices reaches the largest of the 16 values."""
    s = random_system(np.random.default_rng(2), 2, 2, kind="stable", steps=10)
    V = s.theta_set.vertices()
    best = np.max(jacobian_sup_at(s, V)[0])
    vals, X, _ = ascend_beta(s, V[[0, 7, 12]])
    assert np.max(vals) == pytest.approx(best, rel=1e-12)


def test_numeric_constants_keep_the_ascended_witnesses(monkeypatch):
    """Beyond enumeration the β witness comes out of the θ'-ascent when it beats the sampling and the local
    polish (here 8 samples: 18.6 without the ascent, 544 with it — what 200 samples find): attained at the
    (θ', θ) reported and identical in two runs. The largest ρ(A + Bθ'ᵀ) reported (after its own vertex
    ascent) is the spectral radius of the closed loop at the θ' reported, computed here from the matrix
    itself, and at least every sample's."""
    from regretlab.theory.pointwise import sample_theta_set
    from regretlab.theory.rollout import spectral_radii

    s = _ascent_case()
    a, b = (constants.numeric_constants(s, n_samples=8, n_local=1) for _ in range(2))
    x = a.spectral_radius_at[1]
    M = s.A + s.B @ x.reshape(s.m, s.p).T
    assert a.spectral_radius[1] == pytest.approx(np.max(np.abs(np.linalg.eigvals(M))), rel=1e-12)
    assert s.theta_set.contains(x, tol=1e-12)
    samples = sample_theta_set(s.theta_set, 8, np.random.default_rng(0), around=s.theta1)
    assert a.spectral_radius[1] >= np.max(spectral_radii(s, samples))
    assert a.beta.value == b.beta.value
    np.testing.assert_array_equal(a.beta.theta_gen, b.beta.theta_gen)
    np.testing.assert_array_equal(a.beta.theta, b.beta.theta)
    assert a.beta.value == pytest.approx(np.linalg.norm(loss_jacobian(s, a.beta.theta_gen, a.beta.theta), 2),
                                         rel=1e-6)
    monkeypatch.setattr(constants, "BETA_ASCENT_STEPS", 0)  # the starts are evaluated, none moves
    without = constants.numeric_constants(s, n_samples=8, n_local=1).beta.value
    assert a.beta.value > 2 * without

