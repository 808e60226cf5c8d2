"""The best-response map F(θ') = argmin_{θ∈Θ} f_{θ'}(θ) and its fixed points θ* (Corollary 1, Section 6.1).

* :func:`best_response` — F(θ'), exactly (regretlab.qp);
* :func:`best_response_jacobian` — J_F(θ') by the implicit function theorem on the KKT system:
  −H⁻¹ ∂_{θ'}∇f on the free coordinates of a box (0 on the active ones), the bordered system of the
  sphere constraint on a ball;
* :func:`contraction_modulus` — sup over Θ of ‖J_F‖₂ (a witness: sampling + local search), the true
  Lipschitz constant of F, often far below λ = β/α (Proposition 1 gives only ‖J_F‖ ≤ λ);
* :func:`banach` — θ ← F(θ) with the a-posteriori bound ‖θ_k − θ*‖ ≤ q/(1 − q)‖θ_k − θ_{k−1}‖;
* :func:`newton`, :func:`anderson` — F(θ) − θ = 0 in far fewer F evaluations when q ≈ 1, and
  Newton also converges to repelling fixed points;
* :func:`find_fixed_points` — all fixed points found by multistart deflated Newton (and a bracketing
  scan when d = 1), each with its residual, modulus ‖J_F(θ*)‖₂, whether it attracts, and the check
  f_{θ*}(θ*) = min_Θ f_{θ*} (the merit function v(θ*) of Theorem 1 vanishes).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError, RolloutOverflowError
from ..problems.linear import LinearSystem
from ..sets import Ball, Box, Free
from .constants import extremize, sample_theta_set
from .rollout import rollout_derivatives


class CountingMap:
    """F with a counter of evaluations (``calls``) and of Jacobian evaluations (``jac_calls``)."""

    def __init__(self, system: LinearSystem):
        self.system = system
        self.calls = 0
        self.jac_calls = 0

    def __call__(self, theta) -> np.ndarray:
        self.calls += 1
        return best_response(self.system, theta)

    def jacobian(self, theta) -> np.ndarray:
        """J_F(θ), counted."""
        self.jac_calls += 1
        return best_response_jacobian(self.system, theta)


def best_response(system: LinearSystem, theta_gen) -> np.ndarray:
    """F(θ') = argmin_{θ∈Θ} f_{θ'}(θ), exactly (Cholesky / active set / secular equation)."""
    return system.loss_at(np.asarray(theta_gen, dtype=float)).argmin(system.theta_set).theta


def _active_box(system: LinearSystem, x: np.ndarray, tol: float = 1e-10) -> np.ndarray:
    ts = system.theta_set
    scale = tol * (1.0 + np.abs(ts.upper - ts.lower))
    return (x <= ts.lower + scale) | (x >= ts.upper - scale)


def best_response_jacobian(system: LinearSystem, theta_gen, theta_star=None) -> np.ndarray:
    """J_F(θ') = dF/dθ' by the implicit function theorem (d × d).

    With H = ∇²f_{θ'} and J = ∂_{θ'}∇f_{θ'}(θ*) at θ* = F(θ'): interior or Θ = R^d: −H⁻¹J; box with
    active coordinates A: rows A are 0, the free rows are −H_FF⁻¹J_F·; ball with ‖θ* − c‖ = r: the
    solution of [[H + μI, θ* − c], [(θ* − c)ᵀ, 0]] [dθ; dμ] = [−J; 0] with μ the KKT multiplier.
    At a point of non-strict complementarity F is not differentiable; this is the one-sided
    derivative of the detected active set.
    """
    theta_gen = np.asarray(theta_gen, dtype=float)
    x = best_response(system, theta_gen) if theta_star is None else np.asarray(theta_star, dtype=float)
    R = rollout_derivatives(system, theta_gen)
    if not R.finite[0]:
        raise RolloutOverflowError(f"rollout of θ' = {theta_gen.tolist()} overflows", theta=theta_gen)
    H = R.hessian()[0]
    J = R.jacobian(x)[0]
    d = system.dim
    ts = system.theta_set
    if isinstance(ts, Box):
        free = ~_active_box(system, x)
        out = np.zeros((d, d))
        if free.any():
            out[free] = -np.linalg.solve(H[np.ix_(free, free)], J[free])
        return out
    if isinstance(ts, Ball):
        y = x - ts.center
        if np.linalg.norm(y) < ts.radius * (1 - 1e-10):
            return -np.linalg.solve(H, J)
        g = H @ x - 2.0 * R.C[0].ravel()
        mu = max(0.0, -float(y @ g) / float(y @ y))
        K = np.zeros((d + 1, d + 1))
        K[:d, :d] = H + mu * np.eye(d)
        K[:d, d] = y
        K[d, :d] = y
        rhs = np.vstack([-J, np.zeros((1, d))])
        return np.linalg.solve(K, rhs)[:d]
    return -np.linalg.solve(H, J)


def modulus_at(system: LinearSystem, theta_gen) -> float:
    """‖J_F(θ')‖₂, the local contraction factor of F."""
    return float(np.linalg.norm(best_response_jacobian(system, theta_gen), 2))


@dataclass
class Modulus:
    """The contraction modulus sup_Θ ‖J_F‖₂: a witness ``value`` attained at ``theta``."""

    value: float
    theta: np.ndarray
    samples: int


def contraction_modulus(system: LinearSystem, n_samples: int = 64, n_local: int = 2, seed: int = 0) -> Modulus:
    """The true contraction modulus of F over Θ, sup_{θ'∈Θ} ‖J_F(θ')‖₂ — a witness (lower bound)."""
    rng = np.random.default_rng(seed)
    samples = sample_theta_set(system.theta_set, n_samples, rng, around=system.theta1)

    def batch(P):
        out = np.empty(len(P))
        for i, th in enumerate(P):
            try:
                out[i] = modulus_at(system, th)
            except (RolloutOverflowError, np.linalg.LinAlgError, ValueError, FloatingPointError):
                out[i] = np.nan
        return out

    val, arg = extremize(batch, system.theta_set, samples, maximize=True, n_local=n_local)
    return Modulus(val, arg, len(samples))


# -- solvers ----------------------------------------------------------------------------------------
@dataclass
class FixedPointRun:
    """Result of a fixed-point solver: θ, residual ‖F(θ) − θ‖, F-evaluations, iterations, error bound."""

    theta: np.ndarray
    residual: float
    f_evals: int
    jac_evals: int
    iterations: int
    converged: bool
    method: str
    error_bound: float | None = None
    history: list = field(default_factory=list)


def _check_start(system, theta0):
    x = np.asarray(system.theta1 if theta0 is None else theta0, dtype=float)
    if x.shape != (system.dim,):
        raise InputError(f"θ₀ must have d = {system.dim} entries, got shape {x.shape}")
    return x


def banach(system: LinearSystem, theta0=None, q: float | None = None, tol: float = 1e-10,
           max_iter: int = 10_000) -> FixedPointRun:
    """Fixed-point iteration θ_{k+1} = F(θ_k) (Banach, Corollary 1's proof).

    Stops when ‖F(θ_k) − θ_k‖ ≤ tol. With a certified modulus q < 1 the returned ``error_bound`` is
    the a-posteriori bound ‖θ_k − θ*‖ ≤ q/(1 − q)‖θ_k − θ_{k−1}‖ of the last step.
    """
    F = CountingMap(system)
    x = _check_start(system, theta0)
    fx = F(x)
    hist = []
    for k in range(1, max_iter + 1):
        res = float(np.linalg.norm(fx - x))
        hist.append(res)
        if res <= tol:
            bound = q / (1 - q) * res if q is not None and q < 1 else None
            # fx is the newest iterate θ_k = F(θ_{k−1}); its distance to θ* obeys the bound above
            return FixedPointRun(fx, float(np.linalg.norm(F(fx) - fx)), F.calls, 0, k, True, "banach", bound, hist)
        x, fx = fx, F(fx)
    bound = q / (1 - q) * float(np.linalg.norm(fx - x)) if q is not None and q < 1 else None
    return FixedPointRun(fx, float(np.linalg.norm(F(fx) - fx)), F.calls, 0, max_iter, False, "banach", bound, hist)


def _deflation_grad(x, roots, power=2.0, shift=1.0):
    """∇ log m(θ) for the deflation m(θ) = Π_i (‖θ − θ_i‖^{−p} + σ) (Farrell, Birkisson & Funke 2015)."""
    g = np.zeros_like(x)
    for r in roots:
        diff = x - r
        dist = max(float(np.linalg.norm(diff)), 1e-300)
        a = dist ** (-power)
        g += (-power * dist ** (-power - 2) * diff) / (a + shift)
    return g


def newton(system: LinearSystem, theta0=None, tol: float = 1e-10, max_iter: int = 50,
           deflate: list | None = None) -> FixedPointRun:
    """Damped Newton on R(θ) = F(θ) − θ = 0 with J_R = J_F − I, iterates projected onto Θ.

    ``deflate`` lists known roots to steer away from: the Newton step δ becomes δ/(1 − ∇log m·δ)
    (deflated Newton). Converges to attracting and repelling fixed points alike.
    """
    F = CountingMap(system)
    x = system.theta_set.project(_check_start(system, theta0))
    roots = list(deflate or [])
    hist = []
    fx = F(x)
    r = fx - x
    for k in range(1, max_iter + 1):
        res = float(np.linalg.norm(r))
        hist.append(res)
        if res <= tol:
            return FixedPointRun(x, res, F.calls, F.jac_calls, k, True, "newton", None, hist)
        JR = F.jacobian(x) - np.eye(system.dim)
        try:
            delta = -np.linalg.solve(JR, r)
        except np.linalg.LinAlgError:
            delta = r  # singular: fall back to a Banach step
        if roots:
            denom = 1.0 - float(_deflation_grad(x, roots) @ delta)
            if abs(denom) > 1e-12:
                delta = delta / denom
        step = 1.0
        cand = None
        for _ in range(12):  # backtracking on the plain residual norm
            xn = system.theta_set.project(x + step * delta)
            try:
                rn = F(xn) - xn
            except RolloutOverflowError:
                step *= 0.5
                continue
            cand = (xn, rn)
            if np.linalg.norm(rn) < (1 - 1e-4 * step) * res or (roots and step < 0.26):
                break
            step *= 0.5
        if cand is None:
            break
        x, r = cand
    res = float(np.linalg.norm(r))
    return FixedPointRun(x, res, F.calls, F.jac_calls, max_iter, res <= tol, "newton", None, hist)


def anderson(system: LinearSystem, theta0=None, tol: float = 1e-10, memory: int = 5,
             max_iter: int = 500) -> FixedPointRun:
    """Anderson acceleration (type II) of θ ← F(θ), Jacobian-free; iterates projected onto Θ."""
    F = CountingMap(system)
    x = _check_start(system, theta0)
    X, R = [], []
    hist = []
    for k in range(1, max_iter + 1):
        fx = F(x)
        r = fx - x
        res = float(np.linalg.norm(r))
        hist.append(res)
        if res <= tol:
            return FixedPointRun(x, res, F.calls, 0, k, True, "anderson", None, hist)
        X.append(fx)
        R.append(r)
        if len(R) > memory + 1:
            X.pop(0)
            R.pop(0)
        if len(R) == 1:
            x = fx
            continue
        dR = np.array([R[i + 1] - R[i] for i in range(len(R) - 1)]).T
        dX = np.array([X[i + 1] - X[i] for i in range(len(X) - 1)]).T
        gam, *_ = np.linalg.lstsq(dR, r, rcond=None)
        x = system.theta_set.project(fx - dX @ gam)
    return FixedPointRun(x, res, F.calls, 0, max_iter, False, "anderson", None, hist)


# -- all fixed points ---------------------------------------------------------------------------
@dataclass
class FixedPoint:
    """A fixed point θ* = F(θ*) with residual, modulus ‖J_F(θ*)‖₂, spectral radius and merit v(θ*)."""

    theta: np.ndarray
    residual: float
    modulus: float
    spectral_radius: float
    merit: float
    method: str

    @property
    def attracting(self) -> bool:
        """Attracting iff the modulus ‖J_F(θ*)‖₂ < 1 (sufficient for local convergence; docs/cli-json.md)."""
        return bool(self.modulus < 1.0)

    def to_dict(self) -> dict:
        """The ``fixed_points`` entry of the ``regretlab check`` JSON (docs/cli-json.md)."""
        return {"theta": self.theta.tolist(), "modulus": self.modulus, "residual": self.residual,
                "attracting": self.attracting}


def describe_fixed_point(system: LinearSystem, theta, method: str = "") -> FixedPoint:
    """Residual, modulus, spectral radius of J_F and the optimality gap v(θ*) = f_{θ*}(θ*) − min_Θ f_{θ*}."""
    x = np.asarray(theta, dtype=float)
    loss = system.loss_at(x)
    sol = loss.argmin(system.theta_set)
    JF = best_response_jacobian(system, x, theta_star=sol.theta)
    return FixedPoint(x, float(np.linalg.norm(sol.theta - x)), float(np.linalg.norm(JF, 2)),
                      float(np.max(np.abs(np.linalg.eigvals(JF)))), float(max(loss.excess(x, sol), 0.0)), method)


def _scan_1d(system: LinearSystem, n_grid: int = 400) -> list[np.ndarray]:
    """All sign changes of F(θ) − θ on a scalar box Θ = [a, b], refined by Brent's method."""
    from scipy.optimize import brentq

    ts = system.theta_set
    grid = np.linspace(ts.lower[0], ts.upper[0], n_grid)

    def r(t):
        return float(best_response(system, [t])[0] - t)

    vals = []
    for t in grid:
        try:
            vals.append(r(t))
        except RolloutOverflowError:
            vals.append(np.nan)
    roots = []
    for i in range(n_grid - 1):
        a, b, fa, fb = grid[i], grid[i + 1], vals[i], vals[i + 1]
        if not (np.isfinite(fa) and np.isfinite(fb)):
            continue
        if fa == 0:
            roots.append(np.array([a]))
        elif fa * fb < 0:
            roots.append(np.array([brentq(r, a, b, xtol=1e-15, rtol=1e-15)]))
    if np.isfinite(vals[-1]) and vals[-1] == 0:
        roots.append(np.array([grid[-1]]))
    return roots


def find_fixed_points(system: LinearSystem, n_starts: int = 12, tol: float = 1e-10, seed: int = 0,
                      max_points: int = 10, scan: bool = True) -> list[FixedPoint]:
    """Every fixed point of F found by multistart deflated Newton (plus a bracketing scan if d = 1).

    Starts: θ₁, the centre, vertices/axis points of Θ and random points. Each new root is deflated
    so later starts converge elsewhere; duplicates are merged. Sorted by modulus (attracting first).
    """
    rng = np.random.default_rng(seed)
    ts = system.theta_set
    starts = [system.theta1]
    if not isinstance(ts, Free):
        starts += list(sample_theta_set(ts, n_starts, rng)[: n_starts + 1])
    else:
        starts += list(system.theta1 + rng.normal(size=(n_starts, system.dim)))
    found: list[np.ndarray] = []
    methods: list[str] = []
    scale = 1.0 + (ts.diameter if np.isfinite(ts.diameter) else float(np.linalg.norm(system.theta1)))

    def add(x, how):
        for y in found:
            if np.linalg.norm(x - y) <= 1e-7 * scale:
                return
        found.append(np.asarray(x, dtype=float))
        methods.append(how)

    if scan and isinstance(ts, Box) and system.dim == 1:
        for x in _scan_1d(system):
            add(x, "bracketing scan + Brent")
    for x0 in starts:
        if len(found) >= max_points:
            break
        try:
            run = newton(system, x0, tol=tol, deflate=found)
            if not run.converged:
                run = newton(system, x0, tol=tol)
        except (RolloutOverflowError, np.linalg.LinAlgError):
            continue
        if run.converged:
            add(run.theta, "deflated newton" if found else "newton")
    points = []
    for x, how in zip(found, methods):
        try:
            points.append(describe_fixed_point(system, x, how))
        except (RolloutOverflowError, np.linalg.LinAlgError):
            continue
    points = [p for p in points if p.residual <= max(100 * tol, 1e-8)]
    return sorted(points, key=lambda p: p.modulus)
