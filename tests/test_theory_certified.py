"""Certified route: interval enclosures contain exact values; certified bounds ≥ every sampled witness."""


import mpmath
import numpy as np
import pytest
from hypothesis import given, settings

from regretlab.problems.linear import LinearSystem
from regretlab.sets import Ball, Box, Free
from regretlab.testing.strategies import linear_systems
from regretlab.theory.certified import certify_constant, certified_constants, enclose_statistics
from regretlab.theory.constants import gradient_sup_at, hessian_extremes, jacobian_sup_at, sample_theta_set
from regretlab.theory.intervals import MR, einsum, norm2_upper, sym_eig_bounds
from regretlab.theory.rollout import rollout_derivatives
from reference import loss_grad, loss_hessian

FAST = {"alpha": 0.3, "gamma": 0.5, "beta": 1.0, "G": 0.5}


def design_example():
    return LinearSystem([[1.0, 0.1], [0.0, 1.0]], [[0.0], [0.1]], [[-3.0, -2.5]], [1.0, 0.0], 60, k=[0.1],
                        alpha=0.1, theta_set=Box([-5.0, -5.0], [-0.5, -0.5]), theta1=[-1.0, -1.0])


def test_interval_products_enclose_high_precision_values():
    rng = np.random.default_rng(0)
    a = MR(rng.normal(size=(3, 4)), np.abs(rng.normal(size=(3, 4))) * 1e-3)
    b = MR(rng.normal(size=(4, 2)), np.abs(rng.normal(size=(4, 2))) * 1e-3)
    c = einsum("ij,jk->ik", a, b, 4)
    mpmath.mp.dps = 40
    for _ in range(50):
        x = a.mid + a.rad * rng.uniform(-1, 1, size=a.shape)
        y = b.mid + b.rad * rng.uniform(-1, 1, size=b.shape)
        exact = [[mpmath.fsum(mpmath.mpf(x[i, j]) * mpmath.mpf(y[j, k]) for j in range(4)) for k in range(2)]
                 for i in range(3)]
        for i in range(3):
            for k in range(2):
                assert mpmath.mpf(c.lo[i, k]) <= exact[i][k] <= mpmath.mpf(c.hi[i, k])


def test_point_enclosure_contains_mpmath_statistics():
    s = design_example()
    th = np.array([-2.0, -1.0])
    E = enclose_statistics(s, MR(th[None]), order=1)
    mpmath.mp.dps = 50
    A = mpmath.matrix(s.A.tolist())
    M = A + mpmath.matrix(s.B.tolist()) * mpmath.matrix([th.tolist()])
    st = mpmath.matrix(s.s1.tolist())
    G = mpmath.zeros(2, 2)
    for _ in range(s.steps):
        G += st * st.T
        st = M * st
    G = G / s.steps
    for i in range(2):
        for j in range(2):
            assert mpmath.mpf(E.G.lo[0, i, j]) <= G[i, j] <= mpmath.mpf(E.G.hi[0, i, j])


def test_box_enclosures_contain_sampled_values():
    s = design_example()
    lo, hi = np.array([[-3.0, -2.0]]), np.array([[-2.9, -1.9]])
    E = enclose_statistics(s, MR.from_bounds(lo, hi), order=2)
    P = lo + np.random.default_rng(1).random((300, 2)) * (hi - lo)
    R = rollout_derivatives(s, P)
    assert E.G.contains(R.G).all() and E.C.contains(R.C).all()
    assert E.dG.contains(R.dG).all() and E.dC.contains(R.dC).all()


def test_norm_and_eigenvalue_bounds_hold_for_members():
    rng = np.random.default_rng(2)
    mid = rng.normal(size=(4, 4))
    rad = np.abs(rng.normal(size=(4, 4))) * 0.05
    up = norm2_upper(mid, rad)
    sym_mid = mid + mid.T
    lo_ev, hi_ev = sym_eig_bounds(sym_mid, rad + rad.T)
    for _ in range(200):
        E = rad * rng.uniform(-1, 1, size=rad.shape)
        assert np.linalg.norm(mid + E, 2) <= up
        S = sym_mid + E + E.T
        ev = np.linalg.eigvalsh(S)
        assert lo_ev <= ev[0] and ev[-1] <= hi_ev


def test_design_example_certified_tightly():
    """Tight certified bounds on the example of docs/system-format.md (its wall time is measured in make bench)."""
    s = design_example()
    cert = certified_constants(s, rel_tol=0.05)
    for k, b in cert.items():
        assert b.certified, k
        assert b.ratio <= 1.5, (k, b.bound, b.witness)
    assert cert["beta"].bound >= cert["beta"].witness


@settings(max_examples=6, deadline=None)
@given(linear_systems(max_dim=2, max_steps=8))
def test_certified_bounds_dominate_every_sampled_witness(system):
    cert = certified_constants(system, rel_tol=0.1, budget=FAST)
    P = sample_theta_set(system.theta_set, 150, np.random.default_rng(0))
    lmin, lmax = hessian_extremes(system, P)
    if cert["alpha"].certified:
        assert cert["alpha"].bound <= np.nanmin(lmin) * (1 + 1e-12)
    if cert["gamma"].certified:
        assert cert["gamma"].bound >= np.nanmax(lmax) * (1 - 1e-12)
    if cert["beta"].certified:
        assert cert["beta"].bound >= np.nanmax(jacobian_sup_at(system, P)[0]) * (1 - 1e-12)
    if cert["G"].certified:
        assert cert["G"].bound >= np.nanmax(gradient_sup_at(system, P)[0]) * (1 - 1e-12)


def test_bounds_are_tight_where_the_constants_are_known_exactly():
    """With B = 0 the rollout does not depend on θ': ∇²f is one matrix (α, γ its extreme eigenvalues, far
    above the ridge weight 0.01 that floors the α search), β = 0, and G = max over the box's vertices of
    ‖∇f‖ (affine in θ), all computed here from a plain rollout. The bounds are sound and within rel_tol."""
    s = LinearSystem([[0.9, 0.3], [-0.3, 0.9]], [[0.0], [0.0]], [[-0.5, 0.2]], [1.0, 0.5], 12, k=[0.1], alpha=0.01,
                     theta_set=Box([-1.0, -1.0], [1.0, 1.0]), theta1=[0.0, 0.0])
    eig = np.linalg.eigvalsh(loss_hessian(s, s.theta1))
    exact = {"alpha": eig[0], "gamma": eig[-1],
             "G": max(np.linalg.norm(loss_grad(s, s.theta1, v)) for v in s.theta_set.vertices())}
    assert exact["alpha"] > 50 * s.alpha
    for k, value in exact.items():
        b = certify_constant(s, k, rel_tol=0.01, max_boxes=200)
        assert b.certified, k
        if k == "alpha":
            assert value * (1 - 0.01) <= b.bound <= value * (1 + 1e-12)
        else:
            assert value * (1 - 1e-12) <= b.bound <= value * (1 + 0.01), k
    beta = certify_constant(s, "beta", rel_tol=0.01, max_boxes=20)
    assert 0.0 <= beta.bound <= 1e-12


def test_ball_theta_set_is_certified():
    s = LinearSystem([[0.9, 0.1], [0.0, 0.8]], [[0.0], [1.0]], [[-0.2, -0.3]], [1.0, 1.0], 10, alpha=0.5,
                     theta_set=Ball([-0.2, -0.3], 0.2), theta1=[-0.2, -0.3])
    for k in ("gamma", "beta", "G"):
        b = certify_constant(s, k, rel_tol=0.2, time_limit=1.5)
        assert b.certified and b.bound >= b.witness


def test_free_set_is_not_certified_except_alpha():
    s = LinearSystem([[0.9]], [[0.5]], [[-0.4]], [1.0], 5, alpha=0.3, theta_set=Free(1))
    assert certify_constant(s, "alpha").bound == 0.3
    b = certify_constant(s, "beta")
    assert not b.certified and b.bound is None


@pytest.mark.slow
def test_d4_certified_beta_within_1_5_of_witness():
    """Within a 55 s budget (the ≤ 60 s goal itself is measured by benchmarks/bench_theory.py)."""
    rng = np.random.default_rng(3)
    m, p = 2, 2
    A = np.eye(m) * 0.8 + rng.normal(size=(m, m)) * 0.1
    B = rng.normal(size=(m, p)) * 0.3
    K = -0.3 * rng.normal(size=(p, m))
    th = K.T.ravel()
    s = LinearSystem(A, B, K, rng.normal(size=m), 40, k=np.full(p, 0.1), alpha=0.5,
                     theta_set=Box(th - 0.3, th + 0.3), theta1=th)
    b = certify_constant(s, "beta", rel_tol=0.05, time_limit=55)
    assert b.certified and b.ratio <= 1.5


def test_centre_route_for_many_vertices_is_still_an_upper_bound(monkeypatch):
    """For 2^d > MAX_VERTICES the sup over θ uses the triangle inequality around the centre: valid, looser."""
    import regretlab.theory.certified as C
    from regretlab.testing.strategies import random_system

    s = random_system(np.random.default_rng(5), 2, 1, kind="stable", steps=8)
    exact = {k: certify_constant(s, k, rel_tol=0.05, time_limit=1.0) for k in ("beta", "G")}
    monkeypatch.setattr(C, "MAX_VERTICES", 1)
    for k, ref in exact.items():
        loose = certify_constant(s, k, rel_tol=0.05, time_limit=1.0)
        assert loose.certified and loose.bound >= ref.witness * (1 - 1e-12)
