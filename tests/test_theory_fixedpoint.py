"""F(θ') = argmin_Θ f_θ', its implicit-function Jacobian, fixed-point solvers and the search for all θ*."""

import itertools

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from regretlab.config import load_system
from regretlab.demo import bundled_system_path
from regretlab.errors import InputError
from regretlab.problems.linear import LinearSystem
from regretlab.sets import Ball, Box
from regretlab.testing.strategies import linear_systems, points_in
from regretlab.theory.certified import certified_constants
from regretlab.theory.fixedpoint import (anderson, banach, best_response, best_response_jacobian,
                                         contraction_modulus, describe_fixed_point, find_fixed_points,
                                         gradient_jacobian, newton, search_fixed_points)
from budgets import FAST_BOXES



def three_fixed_points():
    """A scalar system with λ ≥ 1 and three fixed points (one repelling) in Θ = [−3, 3]."""
    return LinearSystem([[0.35]], [[0.87]], [[-1.75]], [1.0], 14, k=[0.09], alpha=0.2257,
                        theta_set=Box([-3.0], [3.0]))


def two_copies(scalar: LinearSystem) -> LinearSystem:
    """Two decoupled copies of a scalar system: diagonal A, B, K and a box that pins θ's off-diagonal
    entries at 0, so F acts on (θ[0, 0], θ[1, 1]) as the scalar F on each entry."""
    a, b, K, k = scalar.A[0, 0], scalar.B[0, 0], scalar.K[0, 0], scalar.k[0]
    lo, hi = scalar.theta_set.lower[0], scalar.theta_set.upper[0]
    return LinearSystem(np.diag([a, a]), np.diag([b, b]), np.diag([K, K]), [scalar.s1[0]] * 2, scalar.steps,
                        k=[k, k], alpha=scalar.alpha, theta_set=Box([lo, 0, 0, lo], [hi, 0, 0, hi]),
                        theta1=[0.0, 0.0, 0.0, 0.0])


class Wrapped:
    """A problem that is not a LinearSystem (only the Problem protocol): J_F takes the generic route."""

    def __init__(self, system):
        self.system, self.dim, self.theta_set = system, system.dim, system.theta_set
        self.alpha, self.theta1 = system.alpha, system.theta1

    def loss_at(self, theta_gen, alpha=None):
        return self.system.loss_at(theta_gen, alpha)


def fd_jacobian(system, th, h=1e-6):
    return np.stack([(best_response(system, th + h * e) - best_response(system, th - h * e)) / (2 * h)
                     for e in np.eye(system.dim)], axis=1)


def test_implicit_jacobian_matches_finite_differences_interior_active_and_ball():
    box = LinearSystem([[1.0, 0.1], [0.0, 1.0]], [[0.0], [0.1]], [[-3.0, -2.5]], [1.0, 0.0], 60, k=[0.1],
                       alpha=0.1, theta_set=Box([-5.0, -5.0], [-0.5, -0.5]), theta1=[-1.0, -1.0])
    th = np.array([-2.0, -1.5])
    np.testing.assert_allclose(best_response_jacobian(box, th), fd_jacobian(box, th), rtol=1e-5, atol=1e-7)
    tight = LinearSystem(box.A, box.B, box.K, box.s1, 60, k=box.k, alpha=0.1,
                         theta_set=Box([-5.0, -5.0], [-1.7, -0.5]), theta1=[-2.0, -1.0])
    x = best_response(tight, th)
    assert x[0] == pytest.approx(-1.7)  # an active coordinate: its row of J_F is zero
    J = best_response_jacobian(tight, th)
    np.testing.assert_allclose(J, fd_jacobian(tight, th), rtol=1e-5, atol=1e-7)
    assert np.all(J[0] == 0)
    ball = LinearSystem(box.A, box.B, box.K, box.s1, 60, k=box.k, alpha=0.1,
                        theta_set=Ball([-3.0, -2.5], 0.3), theta1=[-3.0, -2.5])
    th = np.array([-3.2, -2.4])
    assert np.linalg.norm(best_response(ball, th) - ball.theta_set.center) == pytest.approx(0.3)
    np.testing.assert_allclose(best_response_jacobian(ball, th), fd_jacobian(ball, th), rtol=1e-5, atol=1e-7)


@settings(max_examples=6, deadline=None)
@given(linear_systems(max_dim=2, max_steps=8, kinds=("stable", "regularized")), st.data())
def test_F_is_a_contraction_wherever_certified_lambda_below_one(system, data):
    cert = certified_constants(system, rel_tol=0.1, boxes=FAST_BOXES)
    assume(cert["alpha"].certified and cert["beta"].certified)
    lam = cert["beta"].bound / cert["alpha"].bound
    assume(lam < 1)
    P = data.draw(points_in(system.theta_set, 10))
    for a, b in zip(P[::2], P[1::2]):
        assert np.linalg.norm(best_response(system, a) - best_response(system, b)) <= lam * np.linalg.norm(a - b) + 1e-12
    ref = newton(system, tol=1e-13)
    run = banach(system, q=lam, tol=1e-11)
    assert run.converged
    assert np.linalg.norm(run.theta - ref.theta) <= run.error_bound + 1e-12  # the a-posteriori bound is valid
    points = find_fixed_points(system, n_starts=3)
    assert len(points) == 1 and points[0].attracting  # Corollary 1 (and ρ ≤ ‖J_F‖ ≤ λ < 1)
    np.testing.assert_allclose(points[0].theta, ref.theta, atol=1e-9)


def test_newton_and_anderson_need_far_fewer_evaluations_than_banach():
    s = LinearSystem([[1.0, 0.1], [0.0, 1.0]], [[0.0], [0.1]], [[-3.0, -2.5]], [1.0, 0.0], 60, k=[0.1],
                     alpha=0.1, theta_set=Box([-5.0, -5.0], [-0.5, -0.5]), theta1=[-1.0, -1.0])
    b, n, a = banach(s, tol=1e-10), newton(s, tol=1e-10), anderson(s, tol=1e-10)
    assert b.converged and n.converged and a.converged
    np.testing.assert_allclose(n.theta, b.theta, atol=1e-8)
    np.testing.assert_allclose(a.theta, b.theta, atol=1e-8)
    assert b.f_evals >= 5 * (n.f_evals + n.jac_evals)
    assert b.f_evals >= 3 * a.f_evals


def test_all_three_fixed_points_are_found_with_and_without_the_scan():
    s = three_fixed_points()
    pts = find_fixed_points(s)
    assert len(pts) == 3
    defl = find_fixed_points(s, scan=False)
    np.testing.assert_allclose(sorted(p.theta[0] for p in defl), sorted(p.theta[0] for p in pts), atol=1e-8)
    for p in pts:
        assert p.residual < 1e-10
        assert p.merit < 1e-12  # f_θ*(θ*) = min_Θ f_θ*
        # in one dimension J_F = F'(θ*): modulus, spectral radius and the central difference agree
        slope = abs(fd_jacobian(s, p.theta)[0, 0])
        assert p.modulus == pytest.approx(slope, rel=1e-5) and p.spectral_radius == pytest.approx(slope, rel=1e-5)
    assert [p.attracting for p in pts] == [True, True, False]  # sorted by ρ: two attract, the middle repels


def test_nine_fixed_points_of_two_decoupled_copies_are_all_found():
    """Each copy has the scalar system's three fixed points, so the pair has their 3 × 3 = 9 products."""
    scalar = three_fixed_points()
    roots = [p.theta[0] for p in find_fixed_points(scalar)]
    search = search_fixed_points(two_copies(scalar))
    assert search.starts == 2 + 8 + 4 * 4 and not search.budget_exhausted
    key = lambda pair: tuple(np.round(pair, 6))  # noqa: E731 - sort pairs equal up to rounding alike
    found = sorted(((p.theta[0], p.theta[3]) for p in search.points), key=key)
    np.testing.assert_allclose(found, sorted(itertools.product(roots, roots), key=key), atol=1e-8)
    slopes = {r: abs(fd_jacobian(scalar, [r])[0, 0]) for r in roots}
    for p in search.points:
        assert p.theta[1] == p.theta[2] == 0.0
        # J_F is diagonal (F'(θ_a), F'(θ_b)): ρ = ‖J_F‖₂ = the larger slope; attracting iff both are < 1
        rho = max(slopes[min(roots, key=lambda r: abs(r - p.theta[i]))] for i in (0, 3))
        assert p.spectral_radius == pytest.approx(rho, rel=1e-5) and p.modulus == pytest.approx(rho, rel=1e-5)
    assert sum(p.attracting for p in search.points) == 4
    assert search.to_dict()["newton_runs"] >= 9


def test_the_held_double_integrator_point_attracts_although_its_jacobian_norm_exceeds_one():
    """ρ(J_F(θ*)) ≈ 0.65 < 1 < ‖J_F(θ*)‖₂ ≈ 1.6: the point attracts (Banach iteration converges to it
    from nearby), although ‖J_F‖₂ ≥ 1 — the norm is only a sufficient criterion."""
    s = load_system(bundled_system_path("double_integrator.toml"))
    (p,) = find_fixed_points(s)
    assert p.spectral_radius == pytest.approx(0.6461, abs=1e-3) and p.modulus == pytest.approx(1.599, abs=1e-3)
    fd = fd_jacobian(s, p.theta)
    assert p.spectral_radius == pytest.approx(max(abs(np.linalg.eigvals(fd))), rel=1e-5)
    assert p.attracting
    run = banach(s, p.theta + np.array([0.05, -0.05]), tol=1e-11, max_iter=500)
    assert run.converged and np.linalg.norm(run.theta - p.theta) < 1e-9


def test_generic_problems_take_the_finite_difference_route_to_the_same_jacobian(example_system):
    s = example_system
    th, x = np.array([-2.0, -1.5]), np.array([-1.0, -0.8])
    np.testing.assert_allclose(gradient_jacobian(Wrapped(s), th, x), gradient_jacobian(s, th, x), rtol=1e-6)
    np.testing.assert_allclose(best_response_jacobian(Wrapped(s), th), best_response_jacobian(s, th),
                               rtol=1e-6, atol=1e-9)
    (p,) = find_fixed_points(Wrapped(s))
    (q,) = find_fixed_points(s)
    np.testing.assert_allclose(p.theta, q.theta, atol=1e-9)
    assert p.spectral_radius == pytest.approx(q.spectral_radius, rel=1e-6)


def test_repelling_fixed_point_is_found_by_newton_not_banach():
    s = three_fixed_points()
    rep = next(p for p in find_fixed_points(s) if not p.attracting)
    run = newton(s, rep.theta + 0.01)
    assert run.converged and abs(run.theta[0] - rep.theta[0]) < 1e-9
    far = banach(s, rep.theta + 0.01, max_iter=200)
    assert abs(far.theta[0] - rep.theta[0]) > 1e-3


def test_contraction_modulus_is_sharper_than_the_fixed_point_modulus_sup():
    s = three_fixed_points()
    mod = contraction_modulus(s, n_samples=40)
    assert mod.value >= max(p.modulus for p in find_fixed_points(s)) * (1 - 1e-6)


def test_describe_rejects_bad_shape():
    with pytest.raises(InputError):
        banach(three_fixed_points(), theta0=[0.0, 1.0])
    p = describe_fixed_point(three_fixed_points(), [-0.67497307])
    assert p.residual < 1e-6


def test_boundary_fixed_point_of_the_projected_map():
    """With the unconstrained θ* cut off by Θ, the fixed point sits on the boundary (an active coordinate)."""
    s = LinearSystem([[1.0, 0.1], [0.0, 1.0]], [[0.0], [0.1]], [[-3.0, -2.5]], [1.0, 0.0], 60, k=[0.1], alpha=0.1,
                     theta_set=Box([-5.0, -5.0], [-1.7, -0.5]), theta1=[-2.0, -1.0])
    pts = find_fixed_points(s, n_starts=4)
    assert len(pts) == 1
    p = pts[0]
    assert p.theta[0] == -1.7 and p.residual < 1e-12 and p.merit < 1e-12
    run = banach(s, tol=1e-12)
    np.testing.assert_allclose(run.theta, p.theta, atol=1e-9)


def test_batched_moduli_are_the_one_point_values_in_one_batch_and_in_chunks(monkeypatch):
    """fixedpoint.moduli (one batched rollout per memory-sized chunk, what contraction_modulus and its
    finite differences evaluate) gives exactly modulus_at's value at every point,
    whether the batch is one chunk or chunks of 3 rows; with unstable loops in Θ and active constraints."""
    import regretlab.theory.fixedpoint as fp
    from regretlab.theory import rollout
    from regretlab.theory.pointwise import sample_theta_set

    s = LinearSystem([[1.05, 0.2], [0.0, 0.7]], [[0.4], [0.3]], [[-0.5, 0.1]], [1.0, -0.5], 12, alpha=0.05,
                     theta_set=Box([-1.5, -1.0], [0.5, 1.0]), theta1=[-0.5, 0.1])
    P = np.vstack([sample_theta_set(s.theta_set, 20, np.random.default_rng(0)), s.theta_set.vertices()])
    one = np.array([fp.modulus_at(s, th) for th in P])
    assert np.array_equal(fp.moduli(s, P), one)
    monkeypatch.setattr(fp, "chunks", lambda system, n, order=1: rollout.chunks(
        system, n, order, budget=3 * rollout.rollout_bytes(system, 1, order)))
    assert np.array_equal(fp.moduli(s, P), one)
