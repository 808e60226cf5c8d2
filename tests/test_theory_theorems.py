"""Each theorem check returns (measured, bound); with valid constants every applicable check holds."""

import math

import numpy as np
import pytest
from hypothesis import given, settings

from regretlab.algorithms import DAgger, ImitationGradient, MultipleImitationGradient
from regretlab.errors import InputError
from regretlab.problems.linear import LinearSystem
from regretlab.sets import Box
from regretlab.testing.strategies import linear_systems, random_system
from regretlab.theory import theorems as T
from regretlab.theory.certified import certified_constants
from regretlab.theory.fixedpoint import newton

FAST = {"alpha": 0.3, "gamma": 0.5, "beta": 1.0, "G": 0.5}


def certified(system):
    c = certified_constants(system, rel_tol=0.05, budget=FAST)
    if not all(b.certified for b in c.values()):
        return None
    return T.TheoryConstants(c["alpha"].bound, c["gamma"].bound, c["beta"].bound, c["G"].bound,
                             system.theta_set.diameter)


def regularized():
    """A system where λ < 1 and both gradient theorems' conditions hold (large ridge weight)."""
    return random_system(np.random.default_rng(7), 2, 1, kind="regularized", steps=8)


@settings(max_examples=8, deadline=None)
@given(linear_systems(max_dim=3, max_steps=8))
def test_proposition_1_on_random_systems(system):
    c = certified(system)
    if c is None:
        return
    rng = np.random.default_rng(1)
    lo, hi = system.theta_set.lower, system.theta_set.upper
    for _ in range(4):
        a, b = lo + rng.random(system.dim) * (hi - lo), lo + rng.random(system.dim) * (hi - lo)
        chk = T.proposition_1(system, a, b, c)
        assert chk.holds, (chk.measured, chk.bound)


def test_closed_form_step_sizes_and_bounds():
    c = T.TheoryConstants(alpha=1.0, gamma=2.0, beta=0.2, G=3.0, D=2.0)
    assert c.lam == pytest.approx(0.2) and c.psi == pytest.approx(0.5)
    assert T.imitation_gradient_condition(c)  # 2λ = 0.4 < ψ = 0.5
    eta = T.imitation_gradient_eta(c)
    assert eta == pytest.approx(1.0 * (1 - 0.8) / (2 * 4 * (1 - 0.04)))
    rho = math.sqrt(1 - eta + 4 * eta ** 2)
    assert T.imitation_gradient_bound(c) == pytest.approx(6.0 / (1 - rho - eta * 0.4))
    c2 = T.TheoryConstants(alpha=1.0, gamma=1.1, beta=0.1, G=1.0, D=1.0)
    assert T.multiple_imitation_gradient_condition(c2)
    emax = T.multiple_imitation_gradient_eta_max(c2)
    second = (1 - 1.1 ** 1.5 * 0.1 * math.log(4)) / (2 * 1.1 ** 1.5 * 0.1 * math.log(4))
    assert emax == pytest.approx(min(1 / 1.1, second))
    K = T.multiple_imitation_gradient_K(c2, 0.5)
    assert K == math.ceil((2 + 1) * math.log(4) / 2)
    assert T.multiple_imitation_gradient_bound(c2, 0.5, K) > 0
    assert T.cheng_boots_bound(c, 4) == pytest.approx((0.2 * math.exp(0.8) * 3) ** 2 / (2 * 4 ** 1.6))
    with pytest.raises(InputError):
        T.TheoryConstants(alpha=0.0, gamma=1, beta=1, G=1, D=1)


def test_gradient_theorems_hold_with_their_eta_and_K():
    s = regularized()
    c = certified(s)
    assert c is not None and T.imitation_gradient_condition(c) and T.multiple_imitation_gradient_condition(c)
    ig = T.imitation_gradient_theorem(s, c, iterations=150)
    assert ig.applicable and ig.holds and 0 < ig.measured <= ig.bound
    mig = T.multiple_imitation_gradient_theorem(s, c, iterations=60)
    assert mig.applicable and mig.holds and 0 < mig.measured <= mig.bound


def test_a_wrong_bound_is_caught():
    """The checks can fail: halving β far below its certified value breaks Proposition 1 somewhere."""
    s = LinearSystem([[1.0, 0.1], [0.0, 1.0]], [[0.0], [0.1]], [[-3.0, -2.5]], [1.0, 0.0], 60, k=[0.1],
                     alpha=0.1, theta_set=Box([-5.0, -5.0], [-0.5, -0.5]), theta1=[-1.0, -1.0])
    wrong = T.TheoryConstants(alpha=10.0, gamma=5.0, beta=0.01, G=14.0, D=6.4)
    chk = T.proposition_1(s, [-1.0, -1.0], [-0.6, -0.9], wrong)
    assert not chk.holds and chk.ratio > 1


def test_proposition_2_start_at_fixed_point_stay_there():
    s = regularized()
    star = newton(s, tol=1e-13).theta
    gamma = s.loss_at(star).smoothness
    for alg in (DAgger(), ImitationGradient(0.5 / gamma), MultipleImitationGradient(0.5 / gamma, 4)):
        chk = T.proposition_2(s, alg, star, iterations=6)
        assert chk.holds, (alg.name, chk.measured)
    # and a non-fixed point does move
    moved = T.proposition_2(s, DAgger(), s.theta_set.project(star + 0.05), iterations=3)
    assert not moved.holds


def test_theorem_1_dagger_corollary_and_lemmas_on_a_run():
    s = regularized()
    c = certified(s)
    star = newton(s, tol=1e-13).theta
    run = T._run(s, DAgger(), 30)
    for chk in (T.theorem_1(s, run, star, c), T.theorem_1_converse(s, run, star, c),
                T.cheng_boots_theorem_2(run, c), T.dagger_corollary(run, c)):
        assert chk.applicable and chk.holds, (chk.name, chk.measured, chk.bound)
    eta = 0.5 / c.gamma
    ig = T._run(s, ImitationGradient(eta), 40)
    assert T._all_interior(s, ig.theta_stars)
    for chk in (T.path_variation_lemma(ig, c, eta), T.series_bound_lemma(ig, c, eta)):
        assert chk.holds, (chk.name, chk.measured, chk.bound)
    K = T.multiple_imitation_gradient_K(c, eta)
    mig = T._run(s, MultipleImitationGradient(eta, K), 20)
    z = T.zhang_theorem_3(mig, c, eta, K)
    assert z.applicable and z.holds
    rng = np.random.default_rng(0)
    lo, hi = s.theta_set.lower, s.theta_set.upper
    for _ in range(3):
        a, b = lo + rng.random(2) * (hi - lo), lo + rng.random(2) * (hi - lo)
        for chk in (T.decreasing_distance_lemma(s, a, b, 0.9 / c.gamma, c), T.strong_convexity_lemma(s, a, b, c),
                    T.strong_monotonicity(s, a, b, c)):
            assert chk.holds, (chk.name, chk.measured, chk.bound)
    assert T.corollary_1(s, c, n_starts=3).holds


def test_mig_bound_needs_interior_optima():
    """With θ*_n at a corner of Θ (Assumption 3 violated) the MIG bound fails; the check says not applicable."""
    from theory_checks._common import family

    s = family("full", 0)[37]
    # certified constants of this system (certified_constants with a 3 s budget; recomputing costs ~10 s)
    c = T.TheoryConstants(alpha=25.651617820577663, gamma=25.857044230037314, beta=0.06293552994202022,
                          G=58.41645139073603, D=s.theta_set.diameter)
    assert T.multiple_imitation_gradient_condition(c)
    chk = T.multiple_imitation_gradient_theorem(s, c, iterations=5)
    assert not chk.applicable and "Assumption 3): False" in chk.detail
    assert chk.measured > chk.bound  # the bound indeed fails without Assumption 3
