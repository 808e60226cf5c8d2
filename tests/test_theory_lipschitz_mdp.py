"""Section 8.2 on finite MDPs: exact distributions and derivatives against independent routes, the two β
formulas, and their bounds against the exact quantities (tight where the derivation is)."""

import numpy as np
import pytest
from scipy.special import expit

from regretlab.errors import InputError
from regretlab.sets import Box
from regretlab.theory.fixedpoint import describe_fixed_point, gradient_jacobian, newton
from regretlab.theory.lipschitz_mdp import FiniteMDP, distribution_continuity_checks, kantorovich_beta, tv_beta


@pytest.fixture(scope="module")
def mdp():
    return FiniteMDP.random(np.random.default_rng(3), n_states=3, dim=2, horizon=4, alpha=0.7)


def test_marginals_and_their_jacobian_match_enumeration_and_finite_differences(mdp):
    th = np.array([0.4, -0.9])
    S, U, p = mdp.trajectories(th)
    assert p.sum() == pytest.approx(1.0) and len(p) == 3 ** 4 * 2 ** 3
    ps, dps = mdp.marginals(th)
    enum = np.array([np.bincount(S[:, t], weights=p, minlength=3) for t in range(mdp.horizon)])
    np.testing.assert_allclose(ps, enum, atol=1e-14)
    h = 1e-6
    fd = np.stack([(mdp.marginals(th + h * e)[0] - mdp.marginals(th - h * e)[0]) / (2 * h) for e in np.eye(2)], -1)
    np.testing.assert_allclose(dps, fd, atol=1e-8)


def test_the_gradient_jacobian_three_ways(mdp):
    """Forward-mode marginals vs central differences of loss_at(θ').grad (the generic Problem route) vs the
    score-function identity ∂_θ' Σ_τ p(τ)∇J_τ = Σ_τ p(τ)∇log p(τ)∇J_τᵀ by enumeration."""
    a, th = np.array([0.3, 0.8]), np.array([-0.5, 0.2])
    exact = mdp.gradient_jacobian(a, th)
    np.testing.assert_allclose(gradient_jacobian(type("P", (), {"dim": 2, "loss_at": mdp.loss_at})(), a, th),
                               exact, atol=1e-8)
    S, U, p = mdp.trajectories(a)
    sig = expit(mdp.features @ a)
    score = np.zeros((len(p), 2))
    for t in range(mdp.horizon - 1):  # ∇log π(u|s) = (1[u = +1] − σ(φᵀθ))φ
        score += (U[:, t] - sig[S[:, t]])[:, None] * mdp.features[S[:, t]]
    gJ = mdp.per_state_gradient(th)[S[:, :-1]].mean(axis=1)  # ∇J_τ's data part (the ridge part integrates to 0)
    np.testing.assert_allclose(np.einsum("m,mi,mj->ij", p, gJ, score), exact, atol=1e-12)


def test_the_tv_lipschitz_constant_is_tight_for_one_step(mdp):
    """T = 2, one reachable state, φ = 1: d_TV(θa, θb) = |σ(θa) − σ(θb)|, whose slope at 0 is 1/4 = L_TV."""
    one = FiniteMDP(np.full((2, 2, 2), 0.5), [1.0, 0.0], [[1.0], [1.0]], [1.0, -1.0], [0.0, 1.0], 2, 0.5,
                    Box([-1.0], [1.0]))
    assert one.L_TV == 0.25
    assert one.tv_distance([1e-5], [-1e-5]) / 2e-5 == pytest.approx(0.25, rel=1e-6)
    assert one.tv_distance([0.7], [-0.2]) == pytest.approx(expit(0.7) - expit(-0.2), rel=1e-12)


def test_the_kantorovich_distance_is_the_optimal_transport_cost():
    """Against the transport LP min Σ π_ij |x_i − x_j| over couplings π of δ_θa and δ_θb (scipy linprog)."""
    from scipy.optimize import linprog

    m = FiniteMDP.random(np.random.default_rng(5), n_states=4, dim=2, horizon=3)
    a, b = np.array([1.2, -0.4]), np.array([-0.9, 0.7])
    da, db = m.state_distribution(a)[0], m.state_distribution(b)[0]
    n = m.n_states
    cost = np.abs(m.positions[:, None] - m.positions[None, :]).ravel()
    rows = np.kron(np.eye(n), np.ones(n))  # Σ_j π_ij = δa_i
    cols = np.kron(np.ones(n), np.eye(n))  # Σ_i π_ij = δb_j
    lp = linprog(cost, A_eq=np.vstack([rows, cols]), b_eq=np.concatenate([da, db]), bounds=(0, None), method="highs")
    assert lp.status == 0 and lp.fun > 1e-3
    assert m.kantorovich_distance(a, b) == pytest.approx(lp.fun, rel=1e-9, abs=1e-12)


def test_distribution_continuity_holds_on_random_mdps():
    for seed in range(4):
        rng = np.random.default_rng(seed)
        m = FiniteMDP.random(rng, n_states=3, dim=2, horizon=4, alpha=float(rng.uniform(0.1, 2)))
        for _ in range(3):
            a, b, th = m.theta_set.lower + rng.random((3, 2)) * (m.theta_set.upper - m.theta_set.lower)
            for chk in distribution_continuity_checks(m, a, b, th):
                assert chk.status == "holds", (chk.name, chk.measured, chk.bound)


def test_beta_formulas_and_their_inputs():
    assert tv_beta(3.0, 0.5) == 3.0 and kantorovich_beta(4, 0.5, 2.0) == 4.0
    for bad in ((-1.0, 1.0), (1.0, -0.1)):
        with pytest.raises(InputError):
            tv_beta(*bad)
    with pytest.raises(InputError):
        kantorovich_beta(0, 1.0, 1.0)
    with pytest.raises(InputError):
        FiniteMDP(np.full((2, 2, 2), 0.4), [1.0, 0.0], [[1.0], [1.0]], [1.0, -1.0], [0.0, 1.0], 2, 0.5,
                  Box([-1.0], [1.0]))  # rows of P do not sum to 1


def test_a_finite_mdp_is_a_problem_with_fixed_points(mdp):
    """The Problem protocol: the fixed-point search works on it unchanged (θ* = F(θ*), optimal on its own
    state distribution)."""
    run = newton(mdp, tol=1e-10)
    assert run.converged
    p = describe_fixed_point(mdp, run.theta)
    assert p.residual < 1e-8 and p.merit < 1e-10
    assert p.spectral_radius <= p.modulus + 1e-12
