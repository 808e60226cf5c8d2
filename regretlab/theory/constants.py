"""Numeric constants of Assumptions 1–4 over Θ for a :class:`LinearSystem` (Section 8.1) — witnesses.

Each constant is an extremum over Θ (docs/cli-json.md):

* α = inf_{θ'∈Θ} λ_min(∇²f_{θ'})                       (Assumption 1, strong convexity),
* γ = sup_{θ'∈Θ} λ_max(∇²f_{θ'})                       (Assumption 2, smoothness),
* G = sup_{θ,θ'∈Θ} ‖∇f_{θ'}(θ)‖                        (Assumption 2, bounded gradient),
* β = sup_{θ,θ'∈Θ} ‖∂_{θ'}∇f_{θ'}(θ)‖₂                 (Assumption 4 by the mean value theorem).

This module finds *witnesses*: values attained at explicit points (so α's is an upper bound of the
true α, the others lower bounds of the true sups), by sampling Θ (its vertices, centre and random
points) and polishing the best samples by local optimization. All derivatives are exact
(:mod:`regretlab.theory.rollout`). For fixed θ' the gradient and the Jacobian are affine in θ, so the
sup over θ of their norms (convex) is attained at a vertex of a box; on a ball the gradient's sup is
computed exactly (a trust-region problem), the Jacobian's by local optimization on the sphere.
Rigorous bounds on the other side come from :mod:`regretlab.theory.certified`.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..problems.linear import LinearSystem
from ..sets import Ball, Box, Free, ThetaSet
from .rollout import rollout_derivatives, spectral_radii

#: the number of vertices beyond which a box's vertices are sampled instead of enumerated
MAX_VERTICES = 256


@dataclass
class Witness:
    """An attained value of a constant: ``value`` at θ' = ``theta_gen`` (and θ = ``theta`` if relevant)."""

    value: float
    theta_gen: np.ndarray
    theta: np.ndarray | None = None
    how: str = "sampling + local optimization"

    def to_dict(self) -> dict:
        """The witness as a JSON-ready dict."""
        return {"value": self.value, "theta_gen": self.theta_gen.tolist(),
                "theta": None if self.theta is None else self.theta.tolist(), "how": self.how}


@dataclass
class NumericConstants:
    """Witnesses of α (an upper bound of inf), γ, β, G (lower bounds of sups), D and ρ(A + Bθ'ᵀ) range."""

    alpha: Witness
    gamma: Witness
    beta: Witness
    G: Witness
    D: float
    spectral_radius: tuple[float, float]
    n_evaluations: int = 0
    notes: list[str] = field(default_factory=list)


# -- sampling Θ ----------------------------------------------------------------------------------
def box_vertices(box: Box, rng=None, limit: int = MAX_VERTICES) -> np.ndarray:
    """The vertices of a box (all of them when 2^d ≤ ``limit``, else ``limit`` random ones)."""
    if 2 ** box.dim <= limit:
        return box.vertices()
    rng = np.random.default_rng(0) if rng is None else rng
    pick = rng.integers(0, 2, size=(limit, box.dim)).astype(bool)
    return np.where(pick, box.upper, box.lower)


def sample_theta_set(theta_set: ThetaSet, n: int, rng, around=None) -> np.ndarray:
    """Points of Θ: its centre, vertices (box) or axis points (ball), then uniform random points.

    Θ = R^d has no uniform distribution: points are drawn from N(``around``, I).
    """
    d = theta_set.dim
    if isinstance(theta_set, Box):
        centre = (theta_set.lower + theta_set.upper) / 2
        fixed = np.vstack([centre, box_vertices(theta_set, rng)])
        rand = theta_set.lower + rng.random((n, d)) * (theta_set.upper - theta_set.lower)
    elif isinstance(theta_set, Ball):
        c, r = theta_set.center, theta_set.radius
        eye = np.eye(d)
        fixed = np.vstack([c, c + r * eye, c - r * eye])
        u = rng.normal(size=(n, d))
        u /= np.linalg.norm(u, axis=1, keepdims=True)
        rand = c + r * u * rng.random((n, 1)) ** (1.0 / d)
        rand[: n // 4] = c + r * u[: n // 4]  # a quarter on the sphere, where convex maxima live
    else:
        centre = np.zeros(d) if around is None else np.asarray(around, dtype=float)
        fixed = centre[None]
        rand = centre + rng.normal(size=(n, d))
    return np.vstack([fixed, rand])


# -- the exact per-θ' functions ------------------------------------------------------------------
def hessian_extremes(system: LinearSystem, thetas) -> tuple[np.ndarray, np.ndarray]:
    """(λ_min, λ_max) of ∇²f_{θ'} = 2(G(θ') ⊗ I) + αI for each θ'; NaN where the rollout overflows."""
    R = rollout_derivatives(system, thetas)
    ev = R.hessian_eigenvalues()
    return ev[:, 0], ev[:, -1]


def max_affine_norm_ball(H: np.ndarray, g: np.ndarray, radius: float) -> tuple[float, np.ndarray]:
    """max_{‖y‖≤r} ‖Hy + g‖ for symmetric H, exactly (a trust-region problem), with the maximizer y.

    With H = QΛQᵀ and ĝ = Qᵀg, stationarity gives ŷ_i = λ_i ĝ_i/(μ − λ_i²) for μ ≥ λ_max², where
    ‖ŷ(μ)‖ = r (secular equation, solved by bisection); in the "hard case" ‖ŷ(λ_max² +)‖ < r the
    remainder of the radius goes along the top eigenvector.
    """
    lam, Q = np.linalg.eigh(H)
    gh = Q.T @ g
    lam2 = lam ** 2
    top = lam2.max()
    num = lam * gh
    in_top = np.isclose(lam2, top, rtol=1e-12, atol=0)
    if np.all(np.abs(num[in_top]) <= 1e-14 * max(1.0, np.abs(num).max())):
        # hard case candidate: ŷ on the other eigenvectors at μ = top, rest along the top eigenspace
        y = np.zeros_like(gh)
        rest = ~in_top
        y[rest] = num[rest] / (top - lam2[rest])
        slack = radius ** 2 - float(y @ y)
        if slack >= 0:
            j = int(np.flatnonzero(in_top)[0])
            best = None
            for sign in (1.0, -1.0):
                yy = y.copy()
                yy[j] = sign * np.sqrt(slack)
                val = float(np.linalg.norm(lam * yy + gh))
                if best is None or val > best[0]:
                    best = (val, Q @ yy)
            return best

    def norm_y(mu):
        return float(np.linalg.norm(num / (mu - lam2)))

    lo = top
    hi = top + max(np.abs(num).max() / radius, 1e-300) * 2 + np.finfo(float).tiny
    while norm_y(hi) > radius:
        hi = top + 2 * (hi - top)
    lo_mu = lo
    for _ in range(200):
        mid = 0.5 * (lo_mu + hi)
        if mid <= lo_mu or mid >= hi:
            break
        if mid == top or norm_y(mid) > radius:
            lo_mu = mid
        else:
            hi = mid
    yh = num / (hi - lam2)
    yh *= radius / max(float(np.linalg.norm(yh)), np.finfo(float).tiny)
    return float(np.linalg.norm(lam * yh + gh)), Q @ yh


def gradient_sup_at(system: LinearSystem, thetas, theta_set: ThetaSet | None = None):
    """sup_{θ∈Θ} ‖∇f_{θ'}(θ)‖ for each θ' (exact: vertices of a box, trust region on a ball).

    Returns (values, maximizing θ per row).
    """
    theta_set = system.theta_set if theta_set is None else theta_set
    R = rollout_derivatives(system, thetas)
    n = len(R.P)
    if isinstance(theta_set, Box):
        V = box_vertices(theta_set)
        norms = np.stack([np.linalg.norm(R.grad(v), axis=1) for v in V], axis=1)
        arg = np.nanargmax(np.where(np.isfinite(norms), norms, -np.inf), axis=1)
        return norms[np.arange(n), arg], V[arg]
    if isinstance(theta_set, Ball):
        H = R.hessian()
        vals, args = np.empty(n), np.empty((n, system.dim))
        for i in range(n):
            if not R.finite[i]:
                vals[i], args[i] = np.nan, theta_set.center
                continue
            g = H[i] @ theta_set.center - 2.0 * R.C[i].ravel()
            vals[i], y = max_affine_norm_ball(H[i], g, theta_set.radius)
            args[i] = theta_set.center + y
        return vals, args
    return np.full(n, np.inf), np.tile(np.full(system.dim, np.nan), (n, 1))


def jacobian_sup_at(system: LinearSystem, thetas, theta_set: ThetaSet | None = None, rng=None):
    """sup_{θ∈Θ} ‖∂_{θ'}∇f_{θ'}(θ)‖₂ for each θ' (vertices of a box; local search on a ball's sphere).

    Returns (values, maximizing θ per row).
    """
    theta_set = system.theta_set if theta_set is None else theta_set
    R = rollout_derivatives(system, thetas)
    n = len(R.P)
    if isinstance(theta_set, Box):
        V = box_vertices(theta_set)
        J0, Js = R.jacobian_affine()
        Jv = J0[:, None] + np.einsum("vi,nikj->nvkj", V, Js)
        with np.errstate(invalid="ignore"):
            norms = np.where(np.isfinite(Jv).all(axis=(2, 3)),
                             np.linalg.norm(np.nan_to_num(Jv), ord=2, axis=(2, 3)), np.nan)
        arg = np.argmax(np.where(np.isfinite(norms), norms, -np.inf), axis=1)
        return norms[np.arange(n), arg], V[arg]
    if isinstance(theta_set, Ball):
        rng = np.random.default_rng(0) if rng is None else rng
        J0, Js = R.jacobian_affine()
        c, r = theta_set.center, theta_set.radius
        vals, args = np.empty(n), np.empty((n, system.dim))
        for i in range(n):
            if not R.finite[i]:
                vals[i], args[i] = np.nan, c
                continue
            vals[i], args[i] = _max_affine_matrix_norm_ball(J0[i], Js[i], c, r, rng)
        return vals, args
    return np.full(n, np.inf), np.tile(np.full(system.dim, np.nan), (n, 1))


def _max_affine_matrix_norm_ball(J0, Js, c, r, rng, starts: int = 6):
    """Local maximization of ‖J₀ + Σ_i θ_i J_i‖₂ over the sphere ‖θ − c‖ = r (a witness)."""
    Jc = J0 + np.einsum("i,ikj->kj", c, Js)
    W = Js.reshape(len(c), -1).T  # columns vec(J_i)

    best = (float(np.linalg.norm(Jc, 2)), c.copy())
    dirs = [rng.normal(size=len(c)) for _ in range(starts)]
    # the direction that maximizes the linear part in Frobenius norm is a good start
    dirs.append(np.linalg.svd(W, full_matrices=False)[2][0])
    for u in dirs:
        u = u / np.linalg.norm(u)
        for _ in range(60):  # projected power-like ascent: y ← r·∇/‖∇‖
            J = Jc + r * np.einsum("i,ikj->kj", u, Js)
            U, s, Vt = np.linalg.svd(J)
            grad = np.einsum("k,ikj,j->i", U[:, 0], Js, Vt[0])
            if np.linalg.norm(grad) == 0:
                break
            new = grad / np.linalg.norm(grad)
            if np.linalg.norm(new - u) < 1e-12:
                u = new
                break
            u = new
        val = float(np.linalg.norm(Jc + r * np.einsum("i,ikj->kj", u, Js), 2))
        if val > best[0]:
            best = (val, c + r * u)
    return best


# -- extremes over Θ ------------------------------------------------------------------------------
def _polish(fun, x0, theta_set: ThetaSet, maxiter: int = 60):
    """Minimize ``fun`` over Θ locally from x0 (L-BFGS-B on a box, SLSQP on a ball)."""
    from scipy.optimize import minimize

    def safe(x):
        v = fun(x)
        return 1e300 if not np.isfinite(v) else v

    try:
        if isinstance(theta_set, Box):
            res = minimize(safe, x0, method="L-BFGS-B", bounds=list(zip(theta_set.lower, theta_set.upper)),
                           options={"maxiter": maxiter})
            x = theta_set.project(res.x)
        elif isinstance(theta_set, Ball):
            c, r = theta_set.center, theta_set.radius
            cons = [{"type": "ineq", "fun": lambda x: r * r - float((x - c) @ (x - c))}]
            res = minimize(safe, x0, method="SLSQP", constraints=cons, options={"maxiter": maxiter})
            x = theta_set.project(res.x)
        else:
            res = minimize(safe, x0, method="Nelder-Mead", options={"maxiter": maxiter * 10})
            x = res.x
    except (ValueError, np.linalg.LinAlgError, FloatingPointError):
        return x0, fun(x0)
    return x, fun(x)


def extremize(fun_batch, theta_set: ThetaSet, samples: np.ndarray, maximize: bool = True, n_local: int = 3):
    """The best of ``fun_batch`` over the samples, polished locally from the ``n_local`` best ones.

    ``fun_batch`` maps an (n, d) array to n values (NaN = undefined). Returns (value, argument).
    """
    vals = np.asarray(fun_batch(samples), dtype=float)
    sign = 1.0 if maximize else -1.0
    score = np.where(np.isfinite(vals), sign * vals, -np.inf)
    order = np.argsort(-score)
    best_val, best_x = vals[order[0]], samples[order[0]]
    if not np.isfinite(score[order[0]]):
        return float("nan"), best_x

    def scalar(x):
        return -sign * float(fun_batch(x[None])[0])

    for idx in order[:n_local]:
        if not np.isfinite(score[idx]):
            continue
        x, v = _polish(scalar, samples[idx].copy(), theta_set)
        v = -sign * v
        if np.isfinite(v) and sign * v > sign * best_val:
            best_val, best_x = v, x
    return float(best_val), np.asarray(best_x, dtype=float)


def numeric_constants(system: LinearSystem, n_samples: int = 200, n_local: int = 3, seed: int = 0) -> NumericConstants:
    """Witnesses of α, γ, β, G over Θ and the sampled range of the closed-loop spectral radius."""
    rng = np.random.default_rng(seed)
    theta_set = system.theta_set
    samples = sample_theta_set(theta_set, n_samples, rng, around=system.theta1)
    notes = []
    if isinstance(theta_set, Free):
        notes.append("Θ = R^d: the sups over Θ are infinite when N ≥ 2 and B ≠ 0 (polynomials in θ'); "
                     "witnesses are from points near θ₁ only")

    def lam_min(P):
        return hessian_extremes(system, P)[0]

    def lam_max(P):
        return hessian_extremes(system, P)[1]

    a_val, a_x = extremize(lam_min, theta_set, samples, maximize=False, n_local=n_local)
    g_val, g_x = extremize(lam_max, theta_set, samples, maximize=True, n_local=n_local)
    b_val, b_x = extremize(lambda P: jacobian_sup_at(system, P)[0], theta_set, samples, True, n_local)
    G_val, G_x = extremize(lambda P: gradient_sup_at(system, P)[0], theta_set, samples, True, n_local)
    b_theta = jacobian_sup_at(system, b_x[None])[1][0]
    G_theta = gradient_sup_at(system, G_x[None])[1][0]
    rho = spectral_radii(system, samples)
    r_min, _ = extremize(lambda P: spectral_radii(system, P), theta_set, samples, False, 1)
    r_max, _ = extremize(lambda P: spectral_radii(system, P), theta_set, samples, True, 1)
    return NumericConstants(
        alpha=Witness(a_val, a_x), gamma=Witness(g_val, g_x), beta=Witness(b_val, b_x, b_theta),
        G=Witness(G_val, G_x, G_theta), D=theta_set.diameter,
        spectral_radius=(float(min(r_min, np.nanmin(rho))), float(max(r_max, np.nanmax(rho)))),
        n_evaluations=len(samples), notes=notes)
