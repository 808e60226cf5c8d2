"""Benchmark: DPP re-solve of the cached cvxpy problem vs rebuilding the Problem each iteration.

For each convex loss of :mod:`regretlab.losses.convex` (logistic, Huber, hinge, each + (α/2)‖θ‖²) at
n = 200 samples and m ∈ {4, 16}, over a box Θ, a sequence of per-iteration losses (fresh data each
iteration, as in an on-policy run) is minimized three ways, all with Clarabel at the settings of ``argmin``'s first solve (``lean_options()``: 1e-6 tolerances
for the smooth losses, which are Newton-polished afterwards, defaults for the hinge loss, no iterative
refinement),
interleaved per iteration so that load on the (shared) machine hits all three alike:

* ``rebuild``: the same parametrized ``cp.Problem`` built anew every iteration (cvxpy canonicalizes and
  compiles it every time) — the comparison of the issue ("rebuilding the Problem each iteration");
* ``rebuild_const``: a new Problem written directly with the data as constants (no Parameters), the
  cheapest non-DPP way to write it — a stricter baseline, reported for context;
* ``dpp_lean``: the cached parametrized problem with only its ``cp.Parameter`` values reset, re-solved
  the way ``argmin`` does it: cvxpy's compiled parameter-to-data map applied directly and Clarabel
  called without ``Problem.solve``'s wrapping (``regretlab.losses.convex._LeanClarabel``) — the
  ``speedup`` column is rebuild / this;
* ``dpp``: the same cached problem re-solved through ``Problem.solve`` (cvxpy's own DPP path).

The first, compiling solve is excluded and reported separately as ``first_solve_ms``.

Times are medians over iterations of this process's CPU time (``time.process_time``; the machine is
shared, and wall-clock times swing with other users' load). Also reported: the full ``argmin`` (DPP solve + Newton / active-set
polish + certificate) and the worst KKT residual it reached. ``main()`` prints a table, returns rows.
"""

from __future__ import annotations

import time
import warnings

import numpy as np

#: CPU time of this process: the machine is shared, and wall-clock medians swing 2× with others' load
_clock = time.process_time


def _instances(kind, n, m, count, seed):
    from regretlab.losses.convex import HingeLoss, HuberLoss, LogisticLoss

    rng = np.random.default_rng(seed)
    truth = rng.normal(size=m)
    out = []
    for _ in range(count):
        S = rng.normal(size=(n, m))
        if kind == "huber":
            y = S @ truth + rng.standard_t(2.0, size=n)
            out.append(HuberLoss(S, y, alpha=0.1, weight=1.0 / n, delta=1.0))
        else:
            y = np.where(S @ truth + 0.5 * rng.normal(size=n) >= 0, 1.0, -1.0)
            cls = LogisticLoss if kind == "logistic" else HingeLoss
            out.append(cls(S, y, alpha=0.1, weight=1.0 / n))
    return out


def _constant_problem(loss, theta_set):
    import cvxpy as cp

    th = cp.Variable(loss.dim)
    S, y, w = loss.states, loss.labels, loss.weights
    if loss.kind == "hinge":
        data = w @ cp.pos(1 - cp.multiply(y, S @ th))
    elif loss.kind == "huber":
        data = w @ cp.huber(S @ th - y, loss.delta)
    else:
        data = w @ cp.logistic(-cp.multiply(y, S @ th))
    return cp.Problem(cp.Minimize(data + loss.alpha / 2 * cp.sum_squares(th)), theta_set.cvxpy_constraints(th))


def bench_one(kind, n=200, m=4, iterations=20, seed=0):
    from regretlab.losses.convex import _assign_set, _bucket
    from regretlab.sets import Box

    losses = _instances(kind, n, m, iterations + 1, seed)
    box = Box(-0.5 * np.ones(m), 0.5 * np.ones(m))
    N = _bucket(n)
    warm = losses[0]
    entry = warm._problem(box, N)

    opts = warm.lean_options()  # the settings argmin's first solve uses, for every variant

    def dpp_solve(loss):
        loss._assign_data(entry, N)
        entry.params["alpha"].value = loss.alpha
        _assign_set(entry, box)
        entry.problem.solve(solver="CLARABEL", **opts)

    def lean_solve(loss):
        loss._assign_data(entry, N)
        entry.params["alpha"].value = loss.alpha
        _assign_set(entry, box)
        entry.lean.solve(opts)

    t = _clock()
    dpp_solve(warm)
    first = _clock() - t
    warm.argmin(box)  # builds and verifies the lean re-solve of this cached problem
    if not entry.lean:
        raise RuntimeError(f"the lean Clarabel re-solve is unavailable for {kind}")
    rebuild, const, dpp, lean, full, residuals = [], [], [], [], [], []
    for loss in losses[1:]:
        t = _clock()
        problem, _ = loss.build_problem(box)
        problem.solve(solver="CLARABEL", **opts)
        rebuild.append(_clock() - t)
        t = _clock()
        _constant_problem(loss, box).solve(solver="CLARABEL", **opts)
        const.append(_clock() - t)
        t = _clock()
        dpp_solve(loss)
        dpp.append(_clock() - t)
        t = _clock()
        lean_solve(loss)
        lean.append(_clock() - t)
        t = _clock()
        sol = loss.argmin(box)
        full.append(_clock() - t)
        residuals.append(sol.certificate.kkt_residual)
    med = lambda v: float(np.median(v))
    return {"loss": kind, "n": n, "m": m, "padded_n": N, "rebuild_ms": 1e3 * med(rebuild),
            "rebuild_const_ms": 1e3 * med(const), "dpp_ms": 1e3 * med(dpp),
            "dpp_lean_ms": 1e3 * med(lean),
            "speedup": med(rebuild) / med(lean), "speedup_vs_const": med(const) / med(lean),
            "speedup_problem_solve": med(rebuild) / med(dpp),
            "first_solve_ms": 1e3 * first, "argmin_ms": 1e3 * med(full),
            "max_kkt_residual": float(max(residuals))}


def main(sizes=((200, 4), (200, 16)), iterations=20):
    rows = []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # cvxpy's "solution may be inaccurate" in the baselines
        for kind in ("logistic", "huber", "hinge"):
            for n, m in sizes:
                rows.append(bench_one(kind, n, m, iterations))
    print("cvxpy losses: DPP re-solve vs rebuilding the Problem (Clarabel, box Θ, median CPU ms per iteration)")
    print(f"{'loss':9s} {'n':>4s} {'m':>3s} {'rebuild':>8s} {'DPP':>7s} {'speedup':>8s} | {'const':>7s} "
          f"{'vs const':>8s} | {'P.solve':>7s} {'speedup':>8s} | {'1st DPP':>8s} {'argmin':>7s} {'max KKT':>8s}")
    for r in rows:
        print(f"{r['loss']:9s} {r['n']:4d} {r['m']:3d} {r['rebuild_ms']:8.2f} {r['dpp_lean_ms']:7.2f} "
              f"{r['speedup']:7.1f}x | {r['rebuild_const_ms']:7.2f} {r['speedup_vs_const']:7.1f}x | "
              f"{r['dpp_ms']:7.2f} {r['speedup_problem_solve']:7.1f}x | "
              f"{r['first_solve_ms']:8.1f} {r['argmin_ms']:7.2f} {r['max_kkt_residual']:8.1e}")
    print("times in CPU ms. DPP = the cached problem's re-solve as argmin runs it (parameters applied through\n"
          "cvxpy's compiled map, Clarabel called directly); P.solve = the same cached problem re-solved\n"
          "through cvxpy's Problem.solve; rebuild = a new parametrized Problem per iteration; const = a new\n"
          "Problem with constant data; argmin = DPP solve + polish + certificate.")
    return rows


if __name__ == "__main__":
    main()
