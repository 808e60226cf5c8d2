"""Tests of the cvxpy-backed convex losses (logistic, Huber, hinge + (α/2)‖θ‖²) of regretlab.losses.convex.

Everything is checked against independent computations: finite differences for value / gradient /
Hessian, sampled secants for the declared α (Assumption 1) and γ (Assumption 2), scipy.optimize and
the exact ridge solver for the argmin, weak duality for the hinge certificate.
"""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from scipy.optimize import minimize

from regretlab.errors import InputError, NotStronglyConvexError, SolverFailure
from regretlab.losses import HingeLoss, HuberLoss, LogisticLoss, RidgeLoss
from regretlab.losses import convex as convex_mod
from regretlab.sets import Ball, Box, Free

FAST = settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
SOLVES = settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.too_slow])
KINDS = ("logistic", "huber", "hinge")


# ------------------------------------------------------------------------------------------------
# strategies
# ------------------------------------------------------------------------------------------------
def make_loss(kind, seed, n, m, alpha, weight=None, delta=0.7):
    rng = np.random.default_rng(seed)
    S = rng.normal(size=(n, m)) * rng.uniform(0.3, 2.0)
    truth = rng.normal(size=m) * 2
    c = 1.0 / n if weight is None else weight
    if kind == "huber":
        y = S @ truth + rng.standard_t(2.0, size=n)
        return HuberLoss(S, y, alpha, c, delta=delta)
    y = np.where(S @ truth + 0.7 * rng.normal(size=n) >= 0, 1.0, -1.0)
    return (LogisticLoss if kind == "logistic" else HingeLoss)(S, y, alpha, c)


@st.composite
def instances(draw, kinds=KINDS, max_n=14, max_m=4):
    kind = draw(st.sampled_from(kinds))
    seed = draw(st.integers(0, 2**31 - 1))
    n = draw(st.integers(1, max_n))
    m = draw(st.integers(1, max_m))
    alpha = draw(st.floats(0.02, 5.0))
    weight = draw(st.sampled_from([None, 1.0, 0.3]))
    delta = draw(st.floats(0.2, 3.0))
    return make_loss(kind, seed, n, m, alpha, weight, delta)


@st.composite
def theta_sets(draw, m):
    kind = draw(st.sampled_from(["free", "box", "ball"]))
    seed = draw(st.integers(0, 2**31 - 1))
    rng = np.random.default_rng(seed)
    if kind == "free":
        return Free(m)
    if kind == "box":
        lower = rng.uniform(-1.5, 0.2, size=m)
        return Box(lower, lower + rng.uniform(0.1, 1.5, size=m))
    return Ball(rng.uniform(-0.5, 0.5, size=m), float(rng.uniform(0.1, 1.5)))


def fd_grad(f, x, h=1e-6):
    g = np.zeros_like(x)
    for i in range(x.size):
        e = np.zeros_like(x)
        e[i] = h
        g[i] = (f(x + e) - f(x - e)) / (2 * h)
    return g


def off_kinks(loss, x, margin=1e-3):
    """Whether x is away from the loss's non-differentiable points (the FD stencils do not cross them)."""
    z = loss.states @ x
    if isinstance(loss, HuberLoss):
        return bool(np.all(np.abs(np.abs(z - loss.labels) - loss.delta) > margin))
    if isinstance(loss, HingeLoss):
        return bool(np.all(np.abs(1 - loss.labels * z) > margin))
    return True


# ------------------------------------------------------------------------------------------------
# value, gradient, Hessian
# ------------------------------------------------------------------------------------------------
@FAST
@given(instances(), st.integers(0, 2**31 - 1))
def test_value_matches_definition_and_grad_matches_finite_differences(loss, seed):
    x = np.random.default_rng(seed).normal(size=loss.dim)
    z = loss.states @ x
    y, c = loss.labels, loss.weights
    if isinstance(loss, LogisticLoss):
        ell = np.log1p(np.exp(-y * z))
    elif isinstance(loss, HuberLoss):
        r = z - y
        ell = np.array([ri**2 if abs(ri) <= loss.delta else 2 * loss.delta * abs(ri) - loss.delta**2 for ri in r])
    else:
        ell = np.maximum(0, 1 - y * z)
    assert loss.value(x) == pytest.approx(c @ ell + loss.alpha / 2 * x @ x, rel=1e-12, abs=1e-12)
    assume(off_kinks(loss, x))
    g = loss.grad(x)
    np.testing.assert_allclose(g, fd_grad(loss.value, x), rtol=1e-5, atol=1e-6 * (1 + np.abs(g).max()))


@FAST
@given(instances(), st.integers(0, 2**31 - 1))
def test_hessian_matches_finite_differences_of_the_gradient(loss, seed):
    x = np.random.default_rng(seed).normal(size=loss.dim)
    assume(off_kinks(loss, x))
    H = loss.hessian(x)
    np.testing.assert_allclose(H, H.T, atol=1e-14)
    h = 1e-6
    fd = np.column_stack([(loss.grad(x + h * e) - loss.grad(x - h * e)) / (2 * h) for e in np.eye(loss.dim)])
    np.testing.assert_allclose(H, fd, rtol=1e-5, atol=1e-6 * (1 + np.abs(H).max()))


@FAST
@given(instances(), st.integers(0, 2**31 - 1))
def test_declared_strong_convexity_and_smoothness_hold_on_secants_and_hessians(loss, seed):
    rng = np.random.default_rng(seed)
    alpha, gamma = loss.strong_convexity, loss.smoothness
    assert alpha == loss.alpha > 0
    for _ in range(20):
        scale = 10 ** rng.uniform(-3, 1)
        x1 = rng.normal(size=loss.dim) * 3
        x2 = x1 + scale * rng.normal(size=loss.dim)
        d = x1 - x2
        dg = loss.grad(x1) - loss.grad(x2)
        # Assumption 1 (monotonicity form, valid for subgradients too): ⟨g1 − g2, d⟩ ≥ α‖d‖²
        assert dg @ d >= alpha * (d @ d) * (1 - 1e-9) - 1e-13
        # and the function form: f(x2) ≥ f(x1) + ⟨g1, x2 − x1⟩ + α/2‖x2 − x1‖²
        assert loss.value(x2) >= loss.value(x1) - loss.grad(x1) @ d + alpha / 2 * (d @ d) - 1e-10 * (1 + abs(loss.value(x2)))
        eig = np.linalg.eigvalsh(loss.hessian(x1))
        assert eig[0] >= alpha * (1 - 1e-12)
        if gamma is not None:
            # Assumption 2: ‖g1 − g2‖ ≤ γ‖d‖, and the Hessian's top eigenvalue ≤ γ
            assert np.linalg.norm(dg) <= gamma * np.linalg.norm(d) * (1 + 1e-9) + 1e-13
            assert eig[-1] <= gamma * (1 + 1e-12)


def test_declared_gamma_is_attained_for_logistic_and_huber():
    """γ is tight: logistic's ℓ'' = 1/4 at z = 0, Huber's = 2 inside |r| ≤ δ."""
    rng = np.random.default_rng(1)
    S = rng.normal(size=(10, 3))
    log = LogisticLoss(S, np.ones(10), 0.3)
    assert np.linalg.eigvalsh(log.hessian(np.zeros(3)))[-1] == pytest.approx(log.smoothness, rel=1e-12)
    hub = HuberLoss(S, np.zeros(10), 0.3, delta=10.0)
    assert np.linalg.eigvalsh(hub.hessian(np.zeros(3)))[-1] == pytest.approx(hub.smoothness, rel=1e-12)


def test_hinge_is_declared_non_smooth_and_really_is():
    loss = make_loss("hinge", 3, 12, 3, 0.5)
    assert loss.smoothness is None and not loss.is_smooth
    # a gradient jump across a kink: ‖Δ∇f‖/‖Δθ‖ is unbounded, so no γ exists
    s, y = loss.states[0], loss.labels[0]
    x_kink = y * s / (s @ s)  # y s ᵀθ = 1
    for eps in (1e-3, 1e-6, 1e-9):
        d = eps * y * s / np.linalg.norm(s)
        ratio = np.linalg.norm(loss.grad(x_kink + d) - loss.grad(x_kink - d)) / np.linalg.norm(2 * d)
        assert ratio >= 0.5 * loss.weights[0] * np.linalg.norm(s) / eps
    np.testing.assert_array_equal(loss.hessian(x_kink), loss.alpha * np.eye(3))


# ------------------------------------------------------------------------------------------------
# argmin against independent methods
# ------------------------------------------------------------------------------------------------
def scipy_argmin(loss, theta_set):
    """Independent minimizer with scipy.optimize (no cvxpy): L-BFGS-B / SLSQP / trust-constr, tight tolerances."""
    m = loss.dim
    if isinstance(loss, HingeLoss):
        # the QP in (θ, u): min c·u + α/2‖θ‖² s.t. u ≥ 0, u ≥ 1 − Aθ, θ ∈ Θ
        A, c, n = loss.labels[:, None] * loss.states, loss.weights, loss.n_samples
        fun = lambda v: c @ v[m:] + loss.alpha / 2 * v[:m] @ v[:m]
        jac = lambda v: np.concatenate([loss.alpha * v[:m], c])
        cons = [{"type": "ineq", "fun": lambda v: A @ v[:m] + v[m:] - 1,
                 "jac": lambda v: np.hstack([A, np.eye(n)])}]
        bounds = [(None, None)] * m + [(0, None)] * n
        if isinstance(theta_set, Box):
            bounds[:m] = list(zip(theta_set.lower, theta_set.upper))
        if isinstance(theta_set, Ball):
            cons.append({"type": "ineq", "fun": lambda v: theta_set.radius**2 - np.sum((v[:m] - theta_set.center) ** 2),
                         "jac": lambda v: np.concatenate([-2 * (v[:m] - theta_set.center), np.zeros(n)])})
        x0 = np.concatenate([theta_set.project(np.zeros(m)), np.ones(n)])
        res = minimize(fun, x0, jac=jac, bounds=bounds, constraints=cons, method="SLSQP",
                       options={"ftol": 1e-15, "maxiter": 2000})
        return theta_set.project(res.x[:m])
    x0 = theta_set.project(np.zeros(m))
    if isinstance(theta_set, Ball):
        cons = [{"type": "ineq", "fun": lambda x: theta_set.radius**2 - np.sum((x - theta_set.center) ** 2),
                 "jac": lambda x: -2 * (x - theta_set.center)}]
        res = minimize(loss.value, x0, jac=loss.grad, constraints=cons, method="SLSQP",
                       options={"ftol": 1e-15, "maxiter": 2000})
    else:
        bounds = list(zip(theta_set.lower, theta_set.upper)) if isinstance(theta_set, Box) else None
        res = minimize(loss.value, x0, jac=loss.grad, bounds=bounds, method="L-BFGS-B",
                       options={"ftol": 1e-16, "gtol": 1e-13, "maxiter": 10000, "maxcor": 30})
    return theta_set.project(res.x)


@SOLVES
@given(st.data())
def test_argmin_matches_scipy_and_is_certified(data):
    loss = data.draw(instances())
    theta_set = data.draw(theta_sets(loss.dim))
    sol = loss.argmin(theta_set)
    cert = sol.certificate
    assert theta_set.contains(sol.theta, tol=1e-12)
    assert sol.value == pytest.approx(loss.value(sol.theta), rel=1e-14, abs=1e-14)
    ref = scipy_argmin(loss, theta_set)
    f_ref = loss.value(ref)
    scale = 1 + abs(f_ref)
    # θ* is at least as good as the independent method's point ...
    assert sol.value <= f_ref + 1e-10 * scale
    # ... and the two agree: α-strong convexity gives ‖θ_ref − θ*‖² ≤ 2(f(θ_ref) − f(θ*))/α
    gap = max(f_ref - sol.value, 0.0)
    assert np.linalg.norm(ref - sol.theta) <= np.sqrt(2 * gap / loss.alpha) + 1e-7 * (1 + np.linalg.norm(ref))
    assert np.linalg.norm(ref - sol.theta) <= 1e-4 * (1 + np.linalg.norm(ref))
    assert cert.kkt_residual <= 1e-9
    if loss.is_smooth:
        assert cert.kkt_residual == pytest.approx(loss.kkt_residual(sol.theta, theta_set), abs=1e-15)
        assert "proximal-newton" in cert.method
    else:
        # the duality gap is rigorous: it bounds the suboptimality of θ* against the independent point
        assert cert.duality_gap is not None and 0 <= cert.duality_gap <= 1e-9 * scale
        assert sol.value - f_ref <= cert.duality_gap + 1e-12 * scale


@SOLVES
@given(st.integers(0, 2**31 - 1), st.integers(1, 4), st.floats(0.05, 2.0))
def test_huber_with_all_residuals_quadratic_equals_the_exact_ridge_solution(seed, m, alpha):
    """δ beyond every residual: f is exactly RidgeLoss's quadratic, whose argmin is closed form / active set."""
    rng = np.random.default_rng(seed)
    S = rng.normal(size=(12, m))
    y = S @ rng.normal(size=m) + 0.1 * rng.normal(size=12)
    hub = HuberLoss(S, y, alpha, 1 / 12, delta=1e6)
    ridge = RidgeLoss.from_data(S, y[:, None], alpha, 1 / 12)
    for theta_set in (Free(m), Box(-0.3 * np.ones(m), 0.2 * np.ones(m)), Ball(np.zeros(m), 0.4)):
        a, b = hub.argmin(theta_set), ridge.argmin(theta_set)
        np.testing.assert_allclose(a.theta, b.theta, rtol=1e-10, atol=1e-12)
        assert a.value == pytest.approx(b.value, rel=1e-12)


def test_bigger_logistic_instances_reach_full_precision():
    """n = 200, m = 16: the interior point stops near 1e-8; the Newton polish reaches rounding level."""
    for kind in ("logistic", "huber", "hinge"):
        loss = make_loss(kind, 11, 200, 16, 0.05)
        for theta_set in (Free(16), Box(-0.4 * np.ones(16), 0.4 * np.ones(16)), Ball(np.zeros(16), 0.8)):
            cert = loss.argmin(theta_set).certificate
            assert cert.kkt_residual <= 1e-12, (kind, theta_set, cert)


# ------------------------------------------------------------------------------------------------
# the hinge certificate is a real one
# ------------------------------------------------------------------------------------------------
@SOLVES
@given(st.data())
def test_hinge_certificate_small_at_solution_and_large_when_perturbed(data):
    loss = data.draw(instances(kinds=("hinge",)))
    theta_set = data.draw(theta_sets(loss.dim))
    sol = loss.argmin(theta_set)
    n = loss.n_samples
    lam = sol.multipliers  # the certifying dual variables λ ∈ [0, c]
    assert lam.shape == (n,) and np.all(lam >= 0) and np.all(lam <= loss.weights)
    assert loss.kkt_residual(sol.theta, lam, theta_set) <= 1e-9
    assert loss.duality_gap(sol.theta, lam, theta_set) <= 1e-9 * (1 + abs(sol.value))
    rng = np.random.default_rng(data.draw(st.integers(0, 2**31 - 1)))
    d = rng.normal(size=loss.dim)
    d *= 0.1 / np.linalg.norm(d)
    bad = theta_set.project(sol.theta + d)
    assume(np.linalg.norm(bad - sol.theta) > 1e-3)
    # weak duality: the gap at a perturbed point bounds its suboptimality, ≥ α/2‖θ − θ*‖²
    assert loss.duality_gap(bad, lam, theta_set) >= loss.alpha / 2 * np.sum((bad - sol.theta) ** 2) * (1 - 1e-9)
    # the KKT residual with the subgradient at the perturbed point (λ re-read there) is not small
    _, lam_bad = loss.subgradient_from_duals(bad, lam)
    assert loss.kkt_residual(bad, lam_bad, theta_set) > 1e-6


# ------------------------------------------------------------------------------------------------
# solver fallbacks
# ------------------------------------------------------------------------------------------------
def _patch_solve(monkeypatch, failing, mode="raise"):
    """Make the solvers in ``failing`` fail: raise SolverError (InsufficientProgress), or (mode "status")
    return a non-optimal status. Both of argmin's Clarabel paths are patched: Problem.solve and the lean
    re-solve. Returns the list of solvers Problem.solve was called with."""
    import cvxpy as cp

    real = cp.Problem.solve
    calls = []

    def fake(self, *args, solver=None, **kwargs):
        calls.append(solver)
        if solver in failing:
            if mode == "raise":
                raise cp.error.SolverError(f"Solver '{solver}' failed. InsufficientProgress (forced by test)")
            out = real(self, *args, solver=solver, **kwargs)
            self._status = cp.INFEASIBLE_INACCURATE
            return out
        return real(self, *args, solver=solver, **kwargs)

    def fake_lean(self, options):
        calls.append("CLARABEL-lean")
        raise cp.error.SolverError("Solver 'CLARABEL' failed (status InsufficientProgress, forced by test)")

    monkeypatch.setattr(cp.Problem, "solve", fake)
    if "CLARABEL" in failing:
        monkeypatch.setattr(convex_mod._LeanClarabel, "solve", fake_lean)
    return calls


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("mode,lean", [("raise", True), ("raise", False), ("status", False)])
def test_clarabel_failure_falls_back_and_says_so(monkeypatch, kind, mode, lean):
    loss = make_loss(kind, 5, 20, 3, 0.2)
    box = Box(-0.5 * np.ones(3), 0.5 * np.ones(3))
    expected = loss.argmin(box)
    monkeypatch.setattr(type(loss), "lean_resolve", lean)
    calls = _patch_solve(monkeypatch, {"CLARABEL"}, mode)
    sol = loss.argmin(box)
    if lean:  # the direct re-solve fails, then Clarabel through Problem.solve, then SCS
        assert calls[:3] == ["CLARABEL-lean", "CLARABEL", "SCS"]
    else:
        assert calls[:2] == ["CLARABEL", "SCS"]
    note = sol.certificate.note
    assert "CLARABEL" in note and ("SolverError" in note if mode == "raise" else "infeasible_inaccurate" in note)
    assert "InsufficientProgress" in note or mode == "status"
    assert "solved by SCS" in note and "SCS" in sol.certificate.method
    np.testing.assert_allclose(sol.theta, expected.theta, atol=1e-9)
    assert sol.certificate.kkt_residual <= 1e-9


@pytest.mark.parametrize("kind", KINDS)
def test_direct_resolve_failure_retries_clarabel_through_problem_solve(monkeypatch, kind):
    import cvxpy as cp

    loss = make_loss(kind, 7, 30, 3, 0.2)
    box = Box(-0.5 * np.ones(3), 0.5 * np.ones(3))
    expected = loss.argmin(box)

    def fail(self, options):
        raise cp.error.SolverError("Solver 'CLARABEL' failed (status InsufficientProgress, forced by test)")

    monkeypatch.setattr(convex_mod._LeanClarabel, "solve", fail)
    sol = loss.argmin(box)
    assert convex_mod.LEAN_LABEL in sol.certificate.note and "solved by CLARABEL" in sol.certificate.note
    assert sol.certificate.method.startswith("CLARABEL")
    np.testing.assert_allclose(sol.theta, expected.theta, atol=1e-10)


@pytest.mark.parametrize("kind", KINDS)
def test_all_solvers_failing_raises_solver_failure_naming_them(monkeypatch, kind):
    import cvxpy as cp

    loss = make_loss(kind, 6, 10, 2, 0.2)
    loss.argmin(Free(2))  # so that the lean re-solve exists and must be failed too
    _patch_solve(monkeypatch, set(cp.installed_solvers()))
    with pytest.raises(SolverFailure) as info:
        loss.argmin(Free(2))
    message = str(info.value)
    assert "CLARABEL" in message and "SCS" in message and "InsufficientProgress" in message


@pytest.mark.parametrize("kind", KINDS)
def test_lean_resolve_agrees_with_problem_solve_and_degrades_safely(monkeypatch, kind):
    """The lean DPP re-solve is verified against cvxpy at build time; if it cannot be built, Problem.solve is used."""
    losses = [make_loss(kind, s, 40, 3, 0.2) for s in range(3)]
    ball = Ball(np.array([0.1, 0.0, -0.2]), 0.6)
    convex_mod.clear_problem_cache()
    with_lean = [loss.argmin(ball) for loss in losses]
    (entry,) = convex_mod._PROBLEMS.values()
    assert isinstance(entry.lean, convex_mod._LeanClarabel)
    monkeypatch.setattr(type(losses[0]), "lean_resolve", False)
    without = [loss.argmin(ball) for loss in losses]
    for a, b in zip(with_lean, without):
        np.testing.assert_allclose(a.theta, b.theta, atol=1e-12)
    monkeypatch.undo()

    def broken(self, *args, **kwargs):
        raise ValueError("cvxpy internals changed (simulated)")

    monkeypatch.setattr(convex_mod._LeanClarabel, "__init__", broken)
    convex_mod.clear_problem_cache()
    again = [loss.argmin(ball) for loss in losses]
    (entry,) = convex_mod._PROBLEMS.values()
    assert entry.lean is False
    for a, b in zip(with_lean, again):
        np.testing.assert_allclose(a.theta, b.theta, atol=1e-12)


# ------------------------------------------------------------------------------------------------
# algebra: DAgger's Σ f_m, with_alpha
# ------------------------------------------------------------------------------------------------
@SOLVES
@given(st.sampled_from(KINDS), st.integers(0, 2**31 - 1), st.integers(1, 8), st.integers(1, 8), st.integers(1, 3))
def test_sum_of_losses_equals_the_loss_on_pooled_data(kind, seed, n1, n2, m):
    a = make_loss(kind, seed, n1, m, 0.3, weight=1 / n1, delta=0.8)
    b = make_loss(kind, seed + 1, n2, m, 0.7, weight=2.0, delta=0.8)
    total = a + b
    S = np.vstack([a.states, b.states])
    y = np.concatenate([a.labels, b.labels])
    w = np.concatenate([np.full(n1, 1 / n1), np.full(n2, 2.0)])
    kwargs = {"delta": 0.8} if kind == "huber" else {}
    pooled = type(a)(S, y, 1.0, weights=w, **kwargs)
    assert total.alpha == pytest.approx(1.0) and total.n_samples == n1 + n2
    x = np.random.default_rng(seed).normal(size=m)
    assert total.value(x) == pytest.approx(a.value(x) + b.value(x), rel=1e-12)
    assert total.value(x) == pytest.approx(pooled.value(x), rel=1e-12)
    np.testing.assert_allclose(total.grad(x), a.grad(x) + b.grad(x), rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(total.hessian(x), a.hessian(x) + b.hessian(x), rtol=1e-12, atol=1e-12)
    box = Box(-np.ones(m), np.ones(m))
    np.testing.assert_allclose(total.argmin(box).theta, pooled.argmin(box).theta, atol=1e-10)
    assert sum([a, b]).value(x) == pytest.approx(total.value(x), rel=1e-12)


def test_with_alpha_and_addition_rules():
    a = make_loss("logistic", 0, 5, 2, 0.3)
    b = a.with_alpha(2.0)
    assert b.alpha == 2.0 and b.n_samples == 5 and type(b) is LogisticLoss
    x = np.array([0.3, -0.1])
    assert b.value(x) - a.value(x) == pytest.approx((2.0 - 0.3) / 2 * x @ x)
    h = make_loss("huber", 0, 5, 2, 0.3, delta=0.5)
    assert h.with_alpha(1.0).delta == 0.5
    with pytest.raises(TypeError):
        a + make_loss("hinge", 0, 5, 2, 0.3)
    with pytest.raises(InputError, match="delta"):
        h + make_loss("huber", 0, 5, 2, 0.3, delta=0.6)
    with pytest.raises(InputError, match="dimension"):
        a + make_loss("logistic", 0, 5, 3, 0.3)


# ------------------------------------------------------------------------------------------------
# the DPP cache
# ------------------------------------------------------------------------------------------------
def test_problem_is_built_once_per_shape_and_reused():
    convex_mod.clear_problem_cache()
    box = Box(-np.ones(3), np.ones(3))
    losses = [make_loss("huber", s, 50 + s, 3, 0.2) for s in range(4)]  # 50..53 samples share a bucket
    for loss in losses:
        loss.argmin(box)
    assert len(convex_mod._PROBLEMS) == 1
    (entry,) = convex_mod._PROBLEMS.values()
    problem = entry.problem
    losses[0].argmin(Box(-2 * np.ones(3), np.ones(3)))  # another box: same problem, new parameter values
    assert len(convex_mod._PROBLEMS) == 1 and entry.problem is problem and problem.is_dpp()
    losses[0].argmin(Ball(np.zeros(3), 1.0))
    assert len(convex_mod._PROBLEMS) == 2


# ------------------------------------------------------------------------------------------------
# bad input
# ------------------------------------------------------------------------------------------------
@pytest.mark.parametrize("cls", [LogisticLoss, HuberLoss, HingeLoss])
def test_bad_inputs_raise_clear_errors(cls):
    S = np.ones((4, 2))
    y = np.array([1.0, -1.0, 1.0, -1.0])
    with pytest.raises(NotStronglyConvexError, match="Assumption 1"):
        cls(S, y, 0.0)
    with pytest.raises(NotStronglyConvexError):
        cls(S, y, -1.0)
    with pytest.raises(InputError, match="non-finite"):
        cls(S, y, float("nan"))
    with pytest.raises(InputError, match="non-finite"):
        cls(np.array([[1.0, np.inf]] * 4), y, 0.1)
    with pytest.raises(InputError, match="non-finite"):
        cls(S, np.array([1.0, np.nan, 1.0, 1.0]), 0.1)
    with pytest.raises(InputError, match="n × m"):
        cls(np.ones(4), y, 0.1)
    with pytest.raises(InputError, match="labels"):
        cls(S, y[:3], 0.1)
    with pytest.raises(InputError, match="labels"):
        cls(S, np.ones((4, 2)), 0.1)
    with pytest.raises(InputError, match="weight"):
        cls(S, y, 0.1, 0.0)
    with pytest.raises(InputError, match="weights"):
        cls(S, y, 0.1, weights=[1.0, -1.0, 1.0, 1.0])
    loss = cls(S, y, 0.1)
    with pytest.raises(InputError, match="length"):
        loss.value(np.ones(3))
    with pytest.raises(InputError, match="non-finite"):
        loss.grad(np.array([np.nan, 0.0]))
    with pytest.raises(InputError, match="dimension"):
        loss.argmin(Free(3))


def test_label_and_delta_validation():
    S = np.ones((2, 1))
    with pytest.raises(InputError, match="−1 or \\+1"):
        LogisticLoss(S, [0.5, 1.0], 0.1)
    with pytest.raises(InputError, match="−1 or \\+1"):
        HingeLoss(S, [0.0, 1.0], 0.1)
    with pytest.raises(InputError, match="delta"):
        HuberLoss(S, [0.0, 1.0], 0.1, delta=0.0)
    assert HuberLoss(S, [0.3, -2.0], 0.1).value(np.zeros(1)) == pytest.approx(0.09 + (2 * 2.0 - 1.0))


def test_importing_regretlab_does_not_import_cvxpy():
    code = "import sys, regretlab, regretlab.losses; print('cvxpy' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"
