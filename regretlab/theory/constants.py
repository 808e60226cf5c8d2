"""Numeric constants of Assumptions 1–4 over Θ (Section 8.1) — attained values (witnesses).

Each constant is an extremum over Θ (docs/cli-json.md):

* α = inf_{θ'∈Θ} λ_min(∇²f_{θ'})                       (Assumption 1, strong convexity),
* γ = sup_{θ'∈Θ} λ_max(∇²f_{θ'})                       (Assumption 2, smoothness),
* G = sup_{θ,θ'∈Θ} ‖∇f_{θ'}(θ)‖                        (Assumption 2, bounded gradient),
* β = sup_{θ,θ'∈Θ} ‖∂_{θ'}∇f_{θ'}(θ)‖₂                 (Assumption 4 by the mean value theorem).

This module finds *witnesses*: values attained at explicit points, so α's is an upper bound of the
true α and the others lower bounds of the true sups. Θ is sampled (centre, vertices or axis points,
random points) and the best samples are polished by gradient ascent with exact derivatives
(:mod:`regretlab.theory.rollout`): ∂λ_max(∇²f_{θ'})/∂θ'_j = 2uᵀ(∂_jΓ)u, ∂‖J‖₂/∂θ'_k = uᵀ(∂_kJ)v, and
the eigenvalue gradient of ρ(A + Bθ'ᵀ). For fixed θ' the gradient and the Jacobian are affine in θ,
so their norms are convex in θ: their sup over a box is at a vertex — all vertices when there are at
most :data:`MAX_VERTICES`, otherwise the vertex reached by the ascent "maximize the linearization over
Θ" (each step solves max_{θ∈Θ} gᵀθ exactly and never decreases the norm); on a ball the gradient's
sup is exact (a trust-region problem) and the Jacobian's comes from the same ascent on the sphere.
Batches are chunked (:func:`regretlab.theory.rollout.chunks`) so memory stays bounded for any d.
Rigorous bounds on the other side come from :mod:`regretlab.theory.bounds`.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import brentq, minimize

from ..losses.ridge import ridge_hessian
from ..sets import Ball, Box, Free, ThetaSet
from .rollout import chunks, rollout_bytes, rollout_derivatives, spectral_radii, spectral_radius_gradient

#: the number of vertices beyond which a box's vertices are not enumerated (ascent instead)
MAX_VERTICES = 256
#: memory (bytes) beyond which the θ'-ascent of β (second derivatives of the rollout) is skipped
SECOND_ORDER_BYTES = 256 * 2 ** 20


@dataclass
class Witness:
    """An attained value of a constant: ``value`` at θ' = ``theta_gen`` (and θ = ``theta`` if relevant)."""

    value: float
    theta_gen: np.ndarray
    theta: np.ndarray | None = None
    how: str = "sampling + gradient ascent"

    def to_dict(self) -> dict:
        """The witness as a JSON-ready dict."""
        def clean(x):
            return None if x is None else [float(v) if np.isfinite(v) else None for v in np.ravel(x)]

        v = float(self.value)
        return {"value": v if np.isfinite(v) else None, "theta_gen": clean(self.theta_gen),
                "theta": clean(self.theta), "how": self.how}


@dataclass
class NumericConstants:
    """Witnesses of α (an upper bound of inf), γ, β, G (lower bounds of sups), D and the ρ(A + Bθ'ᵀ) range."""

    alpha: Witness
    gamma: Witness
    beta: Witness
    G: Witness
    D: float
    spectral_radius: tuple[float, float]
    spectral_radius_at: tuple[np.ndarray, np.ndarray] = (None, None)
    n_evaluations: int = 0
    seconds: float = 0.0
    notes: list[str] = field(default_factory=list)


# -- sampling Θ ----------------------------------------------------------------------------------
def box_vertices(box: Box, rng=None, limit: int = MAX_VERTICES) -> np.ndarray:
    """The vertices of a box (all of them when 2^d ≤ ``limit``, else ``limit`` random ones)."""
    if box.dim < 63 and 2 ** box.dim <= limit:
        return box.vertices()
    rng = np.random.default_rng(0) if rng is None else rng
    pick = rng.integers(0, 2, size=(limit, box.dim)).astype(bool)
    return np.where(pick, box.upper, box.lower)


def enumerable(theta_set: ThetaSet, limit: int = MAX_VERTICES) -> bool:
    """Whether Θ is a box whose 2^d vertices can all be visited."""
    return isinstance(theta_set, Box) and theta_set.dim < 63 and 2 ** theta_set.dim <= limit


def sample_theta_set(theta_set: ThetaSet, n: int, rng, around=None) -> np.ndarray:
    """Points of Θ: its centre, vertices (box) or axis points (ball), then uniform random points.

    Θ = R^d has no uniform distribution: points are drawn from N(``around``, I).
    """
    d = theta_set.dim
    if isinstance(theta_set, Box):
        centre = (theta_set.lower + theta_set.upper) / 2
        fixed = np.vstack([centre, box_vertices(theta_set, rng, limit=max(MAX_VERTICES, n))[:max(n, 1)]])
        rand = theta_set.lower + rng.random((n, d)) * (theta_set.upper - theta_set.lower)
    elif isinstance(theta_set, Ball):
        c, r = theta_set.center, theta_set.radius
        eye = np.eye(d)
        fixed = np.vstack([c, c + r * eye, c - r * eye])[: 2 * n + 1]
        u = rng.normal(size=(n, d))
        u /= np.linalg.norm(u, axis=1, keepdims=True)
        rand = c + r * u * rng.random((n, 1)) ** (1.0 / d)
        rand[: n // 4] = c + r * u[: n // 4]  # a quarter on the sphere, where convex maxima live
    else:
        centre = np.zeros(d) if around is None else np.asarray(around, dtype=float)
        fixed = centre[None]
        rand = centre + rng.normal(size=(n, d))
    return np.vstack([fixed, rand])


def _linear_max(theta_set: ThetaSet, g: np.ndarray, fallback: np.ndarray) -> np.ndarray:
    """argmax_{θ∈Θ} gᵀθ (a vertex of a box, the boundary point of a ball); ``fallback`` where g = 0."""
    if isinstance(theta_set, Box):
        return np.where(g > 0, theta_set.upper, np.where(g < 0, theta_set.lower, fallback))
    if isinstance(theta_set, Ball):
        n = float(np.linalg.norm(g))
        return fallback if n == 0 else theta_set.center + theta_set.radius * g / n
    return fallback


# -- the exact per-θ' functions ------------------------------------------------------------------
def hessian_extremes(system, thetas) -> tuple[np.ndarray, np.ndarray]:
    """(λ_min, λ_max) of ∇²f_{θ'} = 2(Γ(θ') ⊗ I) + αI for each θ'; NaN where the rollout overflows."""
    P = np.atleast_2d(np.asarray(thetas, dtype=float))
    lo, hi = np.empty(len(P)), np.empty(len(P))
    for sl in chunks(system, len(P), order=0):
        ev = rollout_derivatives(system, P[sl], order=0).hessian_eigenvalues()
        lo[sl], hi[sl] = ev[:, 0], ev[:, -1]
    return lo, hi


def max_affine_norm_ball(H: np.ndarray, g: np.ndarray, radius: float) -> tuple[float, np.ndarray]:
    """max_{‖y‖≤r} ‖Hy + g‖ for symmetric H, exactly (a trust-region problem), with the maximizer y.

    With H = QΛQᵀ and ĝ = Qᵀg, stationarity gives ŷ_i = λ_i ĝ_i/(μ − λ_i²) for μ > λ_max², where
    ‖ŷ(μ)‖ = r (the secular equation, decreasing in μ, solved by ``scipy.optimize.brentq``); in the
    "hard case" ‖ŷ(λ_max² +)‖ ≤ r the remainder of the radius goes along a top eigenvector.
    """
    lam, Q = np.linalg.eigh(H)
    gh = Q.T @ g
    lam2 = lam ** 2
    top = lam2.max()
    num = lam * gh
    in_top = np.isclose(lam2, top, rtol=1e-12, atol=0)

    def excess(mu):  # ‖ŷ(μ)‖ − r
        return float(np.linalg.norm(num / (mu - lam2))) - radius

    lo = np.nextafter(top, np.inf)
    if excess(lo) > 0:
        hi = top + float(np.linalg.norm(num)) / radius + np.finfo(float).tiny  # ‖ŷ(μ)‖ ≤ ‖num‖/(μ − top)
        mu = brentq(excess, lo, hi, xtol=4 * np.finfo(float).eps * hi, rtol=4 * np.finfo(float).eps) \
            if excess(hi) < 0 else hi
        yh = num / (mu - lam2)
        yh *= radius / max(float(np.linalg.norm(yh)), np.finfo(float).tiny)
        return float(np.linalg.norm(lam * yh + gh)), Q @ yh
    # hard case: ŷ on the other eigenvectors at μ = top, the rest of the radius along the top eigenspace
    y = np.zeros_like(gh)
    rest = ~in_top
    y[rest] = num[rest] / (top - lam2[rest])
    j = int(np.flatnonzero(in_top)[0])
    slack = max(radius ** 2 - float(y @ y), 0.0)
    best = None
    for sign in (1.0, -1.0):
        yy = y.copy()
        yy[j] = sign * np.sqrt(slack)
        val = float(np.linalg.norm(lam * yy + gh))
        if best is None or val > best[0]:
            best = (val, Q @ yy)
    return best


def _vertex_ascent(value_grad, theta_set: ThetaSet, starts, max_steps: int = 50):
    """Local max of a convex function over Θ by θ ← argmax_Θ ∇ᵀθ (monotone; ends at a vertex of a box)."""
    best = (-np.inf, None)
    for x in starts:
        val, g = value_grad(x)
        for _ in range(max_steps):
            new = _linear_max(theta_set, g, x)
            if np.array_equal(new, x):
                break
            new_val, new_g = value_grad(new)
            if not new_val > val:
                break
            x, val, g = new, new_val, new_g
        if val > best[0]:
            best = (val, x)
    return best


def _grad_sup_one(system, R, i, theta_set, rng, starts: int = 4, steps: int = 50):
    """sup_{θ∈Θ} ‖∇f_{θ'}(θ)‖ for row i of R: exact on an enumerable box and on a ball, ascent otherwise."""
    d = system.dim
    if isinstance(theta_set, Ball):
        H = ridge_hessian(R.gram[i], system.p, system.alpha)
        g = H @ theta_set.center - 2.0 * R.cross[i].ravel()
        val, y = max_affine_norm_ball(H, g, theta_set.radius)
        return val, theta_set.center + y
    H = ridge_hessian(R.gram[i], system.p, system.alpha)
    b = 2.0 * R.cross[i].ravel()
    if enumerable(theta_set):
        V = theta_set.vertices()
        norms = np.linalg.norm(V @ H.T - b, axis=1)
        j = int(np.argmax(norms))
        return float(norms[j]), V[j]

    def vg(x):
        r = H @ x - b
        n = float(np.linalg.norm(r))
        return n, (H @ r) / n if n > 0 else np.zeros(d)

    c = _centre(theta_set)
    x0s = [_linear_max(theta_set, vg(c)[1], c)] + [_linear_max(theta_set, rng.normal(size=d), c)
                                                    for _ in range(starts - 1)]
    return _vertex_ascent(vg, theta_set, x0s, max_steps=steps)


def _jac_sup_one(system, R, i, theta_set, rng, x0=None, starts: int = 4, steps: int = 50):
    """sup_{θ∈Θ} ‖∂_{θ'}∇f_{θ'}(θ)‖₂ for row i of R (all vertices of an enumerable box; else ascent)."""
    d, m, p = system.dim, system.m, system.p
    dG = R.dgram[i]
    dC = R.dcross[i]

    def J_at(x):
        X = x.reshape(m, p)
        return (2.0 * (dG @ X - dC)).reshape(d, -1).T

    if enumerable(theta_set):
        V = theta_set.vertices()
        Jv = (2.0 * (np.einsum("jab,vbq->vjaq", dG, V.reshape(-1, m, p)) - dC[None])).reshape(len(V), d, d)
        norms = np.linalg.norm(Jv, ord=2, axis=(1, 2))
        j = int(np.argmax(norms))
        return float(norms[j]), V[j]

    def vg(x):
        sigma, u, v = top_singular(J_at(x))
        # ∂/∂θ of uᵀJ(θ)v = 2 vec(Σ_j v_j ∂_jΓ U), U = u as an m × p matrix
        return sigma, 2.0 * np.einsum("j,jab,bq->aq", v, dG, u.reshape(m, p)).ravel()

    c = _centre(theta_set)
    x0s = [c if x0 is None else x0] + [_linear_max(theta_set, rng.normal(size=d), c) for _ in range(starts - 1)]
    return _vertex_ascent(vg, theta_set, x0s, max_steps=steps)


def top_singular(J: np.ndarray) -> tuple[float, np.ndarray, np.ndarray]:
    """(σ_max, u, v) of J = Σ σ u vᵀ from the top eigenpair of JᵀJ (cheaper than a full SVD)."""
    lam, V = np.linalg.eigh(J.T @ J)
    v = V[:, -1]
    Jv = J @ v
    sigma = float(np.linalg.norm(Jv))
    u = Jv / sigma if sigma > 0 else np.zeros(J.shape[0])
    return sigma, u, v


def _centre(theta_set: ThetaSet) -> np.ndarray:
    if isinstance(theta_set, Box):
        return 0.5 * (theta_set.lower + theta_set.upper)
    if isinstance(theta_set, Ball):
        return theta_set.center.copy()
    return np.zeros(theta_set.dim)


#: one exact first derivative of the rollout beyond this many bytes makes a system "heavy": its searches shrink
HEAVY_EVALUATION = 16 * 2 ** 20


def _ascent_effort(system) -> dict:
    """Starts and steps of the vertex ascent over θ: 4 × 50, one start of 4 steps on a heavy system."""
    return {"starts": 4, "steps": 50} if rollout_bytes(system, 1, order=1) <= HEAVY_EVALUATION else \
        {"starts": 1, "steps": 4}


def _sup_over_theta(system, thetas, which: str, theta_set=None, rng=None):
    theta_set = system.theta_set if theta_set is None else theta_set
    rng = np.random.default_rng(0) if rng is None else rng
    P = np.atleast_2d(np.asarray(thetas, dtype=float))
    n, d = len(P), system.dim
    vals, args = np.full(n, np.nan), np.full((n, d), np.nan)
    if isinstance(theta_set, Free):
        return np.full(n, np.inf), args
    one = _grad_sup_one if which == "G" else _jac_sup_one
    batched = not enumerable(theta_set) and not (which == "G" and isinstance(theta_set, Ball))
    for sl in chunks(system, n, order=1):
        R = rollout_derivatives(system, P[sl], order=1)
        rows = np.flatnonzero(R.finite)
        if batched:  # the same ascents as ``one`` row by row (same starts, same draws), all rows at once
            v, a = _sup_ascent_batch(system, R, rows, which, theta_set, rng, **_ascent_effort(system))
            vals[sl.start + rows], args[sl.start + rows] = v, a
            continue
        if enumerable(theta_set):  # ``one``'s enumeration of the vertices, for blocks of rows at once
            vals[sl.start + rows], args[sl.start + rows] = _sup_vertices_batch(system, R, rows, which, theta_set)
            continue
        for i in range(len(R.P)):
            if R.finite[i]:
                vals[sl.start + i], args[sl.start + i] = one(system, R, i, theta_set, rng, **_ascent_effort(system))
    return vals, args


def _linear_max_rows(theta_set: ThetaSet, g: np.ndarray, fallback: np.ndarray) -> np.ndarray:
    """:func:`_linear_max` for each row of g (and of ``fallback``)."""
    if isinstance(theta_set, Box):
        return np.where(g > 0, theta_set.upper, np.where(g < 0, theta_set.lower, fallback))
    if isinstance(theta_set, Ball):
        n = np.linalg.norm(g, axis=-1, keepdims=True)
        return np.where(n == 0, fallback, theta_set.center + theta_set.radius * g / np.where(n == 0, 1.0, n))
    return fallback


def _sup_vertices_batch(system, R, rows, which: str, theta_set, block_bytes: int = 32 * 2 ** 20):
    """The enumeration branch of :func:`_jac_sup_one` (``which`` = "beta") or :func:`_grad_sup_one` ("G") for
    the rows ``rows`` of R: the same norms at every vertex, rows taken in blocks of ``block_bytes``."""
    d, m, p = system.dim, system.m, system.p
    V = theta_set.vertices()
    vals, args = np.empty(len(rows)), np.empty((len(rows), d))
    step = max(1, block_bytes // (8 * len(V) * d * d))
    for start in range(0, len(rows), step):
        blk = rows[start:start + step]
        if which == "beta":
            Jv = 2.0 * (np.einsum("njab,vbq->nvjaq", R.dgram[blk], V.reshape(-1, m, p)) - R.dcross[blk][:, None])
            Jv = Jv.reshape(len(blk), len(V), d, d)  # σ_max from the top eigenvalue of JᵀJ, as top_singular
            norms = np.sqrt(np.maximum(np.linalg.eigvalsh(np.swapaxes(Jv, 2, 3) @ Jv)[..., -1], 0.0))
        else:
            H = np.stack([ridge_hessian(R.gram[i], p, system.alpha) for i in blk])
            b = 2.0 * R.cross[blk].reshape(len(blk), 1, -1)
            norms = np.linalg.norm(np.einsum("vj,nij->nvi", V, H) - b, axis=2)
        j = np.argmax(norms, axis=1)
        vals[start:start + len(blk)], args[start:start + len(blk)] = norms[np.arange(len(blk)), j], V[j]
    return vals, args


def _sup_ascent_batch(system, R, rows, which: str, theta_set, rng, starts: int = 4, steps: int = 50):
    """:func:`_jac_sup_one` (``which`` = "beta") or :func:`_grad_sup_one` ("G") by their vertex ascent for the
    rows ``rows`` of R, vectorized over rows and starts: every (row, start) pair takes the steps
    :func:`_vertex_ascent` takes (the same starts, drawn from ``rng`` in the same order), the best start
    per row wins (the first on ties). Returns (values, maximizing θ) per row."""
    d, m, p = system.dim, system.m, system.p
    k = len(rows)
    if k == 0:
        return np.empty(0), np.empty((0, d))
    c = _centre(theta_set)
    draws = rng.normal(size=(k, starts - 1, d))  # row i's starts-1 draws, as the row-by-row loop takes them
    if which == "beta":
        dG = np.repeat(R.dgram[rows], starts, axis=0)  # (k·starts, d, m, m)
        dC = np.repeat(R.dcross[rows], starts, axis=0)

        def vg(x, idx):
            J = (2.0 * (dG[idx] @ x.reshape(-1, 1, m, p) - dC[idx])).reshape(len(idx), d, -1).transpose(0, 2, 1)
            _, V = np.linalg.eigh(np.swapaxes(J, 1, 2) @ J)
            v = V[:, :, -1]
            Jv = np.einsum("nij,nj->ni", J, v)
            sigma = np.linalg.norm(Jv, axis=1)
            u = np.where(sigma[:, None] > 0, Jv / np.where(sigma > 0, sigma, 1.0)[:, None], 0.0)
            grad = np.einsum("nj,njab,nbq->naq", v, dG[idx], u.reshape(-1, m, p), optimize=True)
            return sigma, 2.0 * grad.reshape(len(idx), d)

        first = np.broadcast_to(c, (k, d))
    else:
        H = np.repeat(np.stack([ridge_hessian(R.gram[i], p, system.alpha) for i in rows]), starts, axis=0)
        b = np.repeat(2.0 * R.cross[rows].reshape(k, -1), starts, axis=0)

        def vg(x, idx):
            r = np.einsum("nij,nj->ni", H[idx], x) - b[idx]
            nr = np.linalg.norm(r, axis=1)
            g = np.einsum("nij,nj->ni", H[idx], r)
            return nr, np.where(nr[:, None] > 0, g / np.where(nr > 0, nr, 1.0)[:, None], 0.0)

        every = np.arange(k) * starts
        first = _linear_max_rows(theta_set, vg(np.broadcast_to(c, (k, d)).copy(), every)[1], c)
    x = np.concatenate([first[:, None], _linear_max_rows(theta_set, draws, c)], axis=1).reshape(-1, d)
    idx = np.arange(len(x))
    val, g = vg(x, idx)
    active = idx
    for _ in range(steps):
        if not len(active):
            break
        new = _linear_max_rows(theta_set, g[active], x[active])
        moved = ~np.all(new == x[active], axis=1)
        active, new = active[moved], new[moved]
        if not len(active):
            break
        new_val, new_g = vg(new, active)
        up = new_val > val[active]
        active, new, new_val, new_g = active[up], new[up], new_val[up], new_g[up]
        x[active], val[active], g[active] = new, new_val, new_g
    val = val.reshape(k, starts)
    best = np.argmax(np.where(np.isnan(val), -np.inf, val), axis=1)  # argmax: the first of equal values
    return val[np.arange(k), best], x.reshape(k, starts, d)[np.arange(k), best]


def gradient_sup_at(system, thetas, theta_set: ThetaSet | None = None):
    """sup_{θ∈Θ} ‖∇f_{θ'}(θ)‖ for each θ' (exact on a ball and on a box with ≤ MAX_VERTICES vertices).

    Returns (values, maximizing θ per row); beyond MAX_VERTICES the value is a local maximum (attained).
    """
    return _sup_over_theta(system, thetas, "G", theta_set)


def jacobian_sup_at(system, thetas, theta_set: ThetaSet | None = None, rng=None):
    """sup_{θ∈Θ} ‖∂_{θ'}∇f_{θ'}(θ)‖₂ for each θ' (exact on a box with ≤ MAX_VERTICES vertices).

    Returns (values, maximizing θ per row); otherwise the value is a local maximum (attained).
    """
    return _sup_over_theta(system, thetas, "beta", theta_set, rng)


# -- extremes over Θ ------------------------------------------------------------------------------
class _OutOfEvaluations(Exception):
    """The evaluation budget of one local ascent is spent."""


def _ascend(fun_grad, x0, theta_set: ThetaSet, maxiter: int = 40, max_evals: int = 60):
    """Maximize f over Θ locally from x0 with its exact gradient: L-BFGS-B on a box, SLSQP on a ball.

    ``fun_grad(x) -> (value, gradient)``; NaN values (overflowing rollouts) are treated as −∞. Stops
    after ``maxiter`` iterations or ``max_evals`` evaluations (work, not seconds: the result is a
    function of the inputs). Returns the best (x, value) evaluated, never worse than x0.
    """
    best = [x0, fun_grad(x0)[0]]
    count = [1]

    def neg(x):
        if count[0] >= max_evals:
            raise _OutOfEvaluations
        count[0] += 1
        x = theta_set.project(x)
        v, g = fun_grad(x)
        if not np.isfinite(v):
            return 1e300, np.zeros_like(x)
        if not np.isfinite(best[1]) or v > best[1]:
            best[0], best[1] = x, v
        return -v, -np.nan_to_num(g)

    try:
        if isinstance(theta_set, Box):
            minimize(neg, x0, jac=True, method="L-BFGS-B", bounds=list(zip(theta_set.lower, theta_set.upper)),
                     options={"maxiter": maxiter})
        elif isinstance(theta_set, Ball):
            c, r = theta_set.center, theta_set.radius
            cons = [{"type": "ineq", "fun": lambda x: r * r - float((x - c) @ (x - c)), "jac": lambda x: -2 * (x - c)}]
            minimize(neg, x0, jac=True, method="SLSQP", constraints=cons, options={"maxiter": maxiter})
        else:
            minimize(neg, x0, jac=True, method="L-BFGS-B", options={"maxiter": maxiter})
    except (_OutOfEvaluations, ValueError, np.linalg.LinAlgError, FloatingPointError):
        pass
    return best[0], best[1]


#: function evaluations of one local search of :func:`extremize`
EXTREMIZE_EVALUATIONS = 200


def extremize(fun_batch, theta_set: ThetaSet, samples: np.ndarray, maximize: bool = True, n_local: int = 3):
    """The best of ``fun_batch`` over the samples, polished locally (derivative-free) from the ``n_local`` best.

    ``fun_batch`` maps an (n, d) array to n values (NaN = undefined). Returns (value, argument).
    For functions with known gradients use :func:`numeric_constants`' gradient ascent instead.
    """
    vals = np.asarray(fun_batch(samples), dtype=float)
    sign = 1.0 if maximize else -1.0
    score = np.where(np.isfinite(vals), sign * vals, -np.inf)
    order = np.argsort(-score)
    best_val, best_x = vals[order[0]], samples[order[0]]
    if not np.isfinite(score[order[0]]):
        return float("nan"), best_x
    bounds = list(zip(theta_set.lower, theta_set.upper)) if isinstance(theta_set, Box) else None

    def scalar(x):
        v = float(fun_batch(theta_set.project(x)[None])[0])
        return -sign * v if np.isfinite(v) else 1e300

    gradient_free = not (bounds or isinstance(theta_set, Free))
    for idx in order[:n_local]:
        if not np.isfinite(score[idx]):
            continue
        try:
            # at most EXTREMIZE_EVALUATIONS evaluations per start (finite-difference gradients cost d + 1 each):
            # work, not seconds, and bounded at large d
            res = minimize(scalar, samples[idx].copy(), method="Powell" if gradient_free else "L-BFGS-B",
                           bounds=bounds, options={"maxiter": 60, ("maxfev" if gradient_free else "maxfun"):
                                                   EXTREMIZE_EVALUATIONS})
        except (ValueError, np.linalg.LinAlgError, FloatingPointError):
            continue
        x = theta_set.project(res.x)
        v = float(fun_batch(x[None])[0])
        if np.isfinite(v) and sign * v > sign * best_val:
            best_val, best_x = v, x
    return float(best_val), np.asarray(best_x, dtype=float)


# -- gradients of the constants in θ' --------------------------------------------------------------
def _eig_value_grad(system, which: str):
    """θ' ↦ (λ_min or λ_max of ∇²f_{θ'}, its gradient 2uᵀ∂_jΓu) — maximized as ±value."""
    sign = -1.0 if which == "min" else 1.0

    def vg(x):
        R = rollout_derivatives(system, x, order=1)
        if not R.finite[0]:
            return np.nan, np.zeros(system.dim)
        lam, V = np.linalg.eigh(R.gram[0])
        u = V[:, 0] if which == "min" else V[:, -1]
        value = 2.0 * (lam[0] if which == "min" else lam[-1]) + system.alpha
        return sign * value, sign * 2.0 * np.einsum("a,jab,b->j", u, R.dgram[0], u)

    return vg


def _rho_value_grad(system, sign: float):
    def vg(x):
        rho, g = spectral_radius_gradient(system, x)
        return sign * rho, sign * g

    return vg


def _beta_value_grad(system, state: dict):
    """θ' ↦ (sup_θ ‖J(θ', θ)‖₂ at the current inner maximizer, uᵀ∂_kJ v) with the inner θ re-optimized."""
    rng = np.random.default_rng(1)

    def vg(x):
        R = rollout_derivatives(system, x, order=2)
        if not R.finite[0]:
            return np.nan, np.zeros(system.dim)
        val, th = _jac_sup_one(system, R, 0, system.theta_set, rng, x0=state.get("theta"))
        state["theta"] = th
        if val > state.get("best", (-np.inf,))[0]:
            state["best"] = (val, np.array(x, dtype=float), th)
        sigma, u, v = top_singular(R.jacobian(th)[0])
        dJ = R.jacobian_derivative(th)[0]  # [k, l, j]
        return sigma, np.einsum("l,klj,j->k", u, dJ, v)

    return vg


def _grad_value_grad(system, state: dict):
    """θ' ↦ (sup_θ ‖∇f_{θ'}(θ)‖, rᵀJ/‖r‖ at the inner maximizer)."""
    rng = np.random.default_rng(2)

    def vg(x):
        R = rollout_derivatives(system, x, order=1)
        if not R.finite[0]:
            return np.nan, np.zeros(system.dim)
        val, th = _grad_sup_one(system, R, 0, system.theta_set, rng)
        if val > state.get("best", (-np.inf,))[0]:
            state["best"] = (val, np.array(x, dtype=float), th)
        r = R.grad(th)[0]
        n = float(np.linalg.norm(r))
        return n, (R.jacobian(th)[0].T @ r) / n if n > 0 else np.zeros(system.dim)

    return vg


def _polish(vg, samples, values, theta_set, n_local, maximize=True, max_evals: int = 60):
    """Gradient ascent from the ``n_local`` best samples, ``max_evals`` evaluations each; returns (value, θ')."""
    sign = 1.0 if maximize else -1.0
    score = np.where(np.isfinite(values), sign * values, -np.inf)
    order = np.argsort(-score)
    best_v, best_x = values[order[0]], samples[order[0]]
    for idx in order[:n_local]:
        if not np.isfinite(score[idx]):
            continue
        x, v = _ascend(vg, samples[idx].copy(), theta_set, max_evals=max_evals)
        v = sign * v if maximize else -v  # vg returns sign·value already for minimizations
        if np.isfinite(v) and sign * v > sign * best_v:
            best_v, best_x = v, x
    return float(best_v), np.asarray(best_x, dtype=float)


def default_samples(system) -> int:
    """Random points of Θ for the witnesses: 200 for small systems, fewer as a rollout costs more."""
    cost = rollout_bytes(system, 1, order=1)
    return int(np.clip(2e8 / max(cost, 1), 16, 200))


def _with_evaluation_point(value, theta_gen, state, samples, maximizers):
    """(value, θ', θ) of a β or G witness: the best polished evaluation, else the best sample's maximizer."""
    best = state.get("best")
    if best is not None and (not np.isfinite(value) or best[0] >= value):
        return float(best[0]), best[1], best[2]
    rows = np.flatnonzero(np.all(samples == theta_gen, axis=1))
    if not np.isfinite(value) or not len(rows):
        return value, theta_gen, None
    return value, theta_gen, maximizers[rows[0]]


def default_evaluations(system, order: int = 1) -> int:
    """Evaluations per polishing start: 60, fewer when one evaluation (rollout derivatives of ``order``)
    is large — at least 2. Counted in work, so the witnesses do not depend on the machine's load."""
    return int(np.clip(60 * 2e6 / max(rollout_bytes(system, 1, order=order), 1), 2, 60))


def numeric_constants(system, n_samples: int | None = None, n_local: int = 3, seed: int = 0) -> NumericConstants:
    """Witnesses of α, γ, β, G over Θ and the attained range of the closed-loop spectral radius.

    ``n_samples`` random points (default :func:`default_samples`) plus the centre and vertices; the
    ``n_local`` best of each are polished by gradient ascent with :func:`default_evaluations` each.
    """
    t0 = time.perf_counter()
    rng = np.random.default_rng(seed)
    theta_set = system.theta_set
    n_samples = default_samples(system) if n_samples is None else n_samples
    samples = sample_theta_set(theta_set, n_samples, rng, around=system.theta1)
    notes = []
    if isinstance(theta_set, Free):
        notes.append("Θ = R^d: the sups over Θ are infinite when N ≥ 2 and B ≠ 0 (polynomials in θ'); "
                     "witnesses are from points near θ₁ only")
    # the eigenvalue and spectral-radius ascents evaluate first derivatives, β's second derivatives
    evals, evals2 = default_evaluations(system, 1), default_evaluations(system, 2)
    lmin, lmax = hessian_extremes(system, samples)
    a_val, a_x = _polish(_eig_value_grad(system, "min"), samples, lmin, theta_set, n_local, maximize=False,
                         max_evals=evals)
    g_val, g_x = _polish(_eig_value_grad(system, "max"), samples, lmax, theta_set, n_local, max_evals=evals)
    if a_val < system.alpha * (1 - 1e-9):
        # impossible in exact arithmetic (Γ ⪰ 0): eigvalsh's error, up to ~m·ε·λ_max, when Γ is huge; the
        # witness (an upper end of α) is raised by that error so that it stays valid (a few ulps below α
        # are left to the report, which then takes α itself)
        a_val = float(a_val + 8 * system.m * np.finfo(float).eps * abs(hessian_extremes(system, a_x)[1][0]))
        notes.append("λ_min(∇²f) came out below α from rounding: the α witness includes the rounding error")
    rho = spectral_radii(system, samples)
    r_lo, r_lo_x = _polish(_rho_value_grad(system, -1.0), samples, rho, theta_set, 1, maximize=False,
                           max_evals=evals)
    r_hi, r_hi_x = _polish(_rho_value_grad(system, 1.0), samples, rho, theta_set, n_local, max_evals=evals)
    # β and G need a sup over θ per sample: fewer samples (the centre, vertices first, then random)
    few = samples[: max(8, min(len(samples), int(np.ceil(len(samples) / 4))))]
    if rollout_bytes(system, 1, order=1) > HEAVY_EVALUATION:
        few = samples[:4]  # the centre and three vertices
        notes.append("a heavy system: the sups over θ come from 4 samples of θ' and short vertex ascents")
    bvals, bth = _sup_over_theta(system, few, "beta", rng=rng)
    state = {}
    b_val, b_x = (float(np.nanmax(bvals)), few[int(np.nanargmax(bvals))]) if np.any(np.isfinite(bvals)) \
        else (np.nan, few[0])
    if rollout_bytes(system, 1, order=2) <= SECOND_ORDER_BYTES:
        b_val, b_x = _polish(_beta_value_grad(system, state), few, bvals, theta_set, n_local, max_evals=evals2)
    else:
        notes.append(f"β witness not polished in θ': second derivatives of the rollout would take "
                     f"{rollout_bytes(system, 1, 2) / 2**30:.1f} GiB")
    Gvals, Gth = _sup_over_theta(system, few, "G")
    G_state = {}
    G_val, G_x = _polish(_grad_value_grad(system, G_state), few, Gvals, theta_set, n_local, max_evals=evals)
    b_val, b_x, b_theta = _with_evaluation_point(b_val, b_x, state, few, bth)
    G_val, G_x, G_theta = _with_evaluation_point(G_val, G_x, G_state, few, Gth)
    lo_r = float(min(r_lo, np.nanmin(rho))) if np.any(np.isfinite(rho)) else float("nan")
    hi_r = float(max(r_hi, np.nanmax(rho))) if np.any(np.isfinite(rho)) else float("nan")
    return NumericConstants(
        alpha=Witness(a_val, a_x), gamma=Witness(g_val, g_x), beta=Witness(b_val, b_x, b_theta),
        G=Witness(G_val, G_x, G_theta), D=theta_set.diameter, spectral_radius=(lo_r, hi_r),
        spectral_radius_at=(r_lo_x, r_hi_x), n_evaluations=len(samples), seconds=time.perf_counter() - t0,
        notes=notes)
