"""Benchmark: DPP re-solve of the cached cvxpy problem vs rebuilding the Problem each iteration.

For each convex loss of :mod:`regretlab.losses.convex` (logistic, Huber, hinge, each + (α/2)‖θ‖²) at
n = 200 samples and m ∈ {4, 16}, over a box Θ, a sequence of per-iteration losses (fresh data each
iteration, as in an on-policy run) is minimized two ways, both with Clarabel:

* ``rebuild``: a new ``cp.Problem`` per iteration (cvxpy canonicalizes and compiles every time);
* ``dpp``: the cached parametrized problem, only its ``cp.Parameter`` values reset (compiled once; the
  first, compiling solve is excluded and reported separately as ``first_solve_ms``).

Also reported: the full ``argmin`` time (DPP conic solve + Newton polish + certificate) and the worst
KKT residual it reached. ``main()`` prints a table and returns the rows.
"""

from __future__ import annotations

import time

import numpy as np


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


def bench_one(kind, n=200, m=4, iterations=15, seed=0):
    from regretlab.losses.convex import _bucket
    from regretlab.sets import Box

    losses = _instances(kind, n, m, iterations + 1, seed)
    box = Box(-0.5 * np.ones(m), 0.5 * np.ones(m))

    # rebuild: a fresh Problem each iteration
    t = time.perf_counter()
    for loss in losses[1:]:
        problem, _ = loss.build_problem(box)
        problem.solve(solver="CLARABEL")
    rebuild = (time.perf_counter() - t) / iterations

    # DPP: one cached problem, parameters reassigned
    warm = losses[0]
    N = _bucket(n)
    entry = warm._problem(box, N)
    warm._assign_data(entry, N)
    entry.params["alpha"].value = warm.alpha
    from regretlab.losses.convex import _assign_set

    _assign_set(entry, box)
    t = time.perf_counter()
    entry.problem.solve(solver="CLARABEL")
    first = time.perf_counter() - t
    t = time.perf_counter()
    for loss in losses[1:]:
        loss._assign_data(entry, N)
        entry.params["alpha"].value = loss.alpha
        _assign_set(entry, box)
        entry.problem.solve(solver="CLARABEL")
    dpp = (time.perf_counter() - t) / iterations

    # full argmin: DPP solve + polish + certificate
    t = time.perf_counter()
    residuals = []
    for loss in losses[1:]:
        sol = loss.argmin(box)
        residuals.append(sol.certificate.kkt_residual)
    full = (time.perf_counter() - t) / iterations
    return {"loss": kind, "n": n, "m": m, "padded_n": N, "rebuild_ms": 1e3 * rebuild, "dpp_ms": 1e3 * dpp,
            "speedup": rebuild / dpp, "first_solve_ms": 1e3 * first, "argmin_ms": 1e3 * full,
            "max_kkt_residual": float(max(residuals))}


def main(sizes=((200, 4), (200, 16)), iterations=15):
    rows = []
    for kind in ("logistic", "huber", "hinge"):
        for n, m in sizes:
            rows.append(bench_one(kind, n, m, iterations))
    print("cvxpy losses: DPP re-solve vs rebuilding the Problem (Clarabel, box Θ, mean per iteration)")
    print(f"{'loss':9s} {'n':>4s} {'m':>3s} {'rebuild ms':>11s} {'DPP ms':>8s} {'speedup':>8s} "
          f"{'1st DPP ms':>10s} {'argmin ms':>10s} {'max KKT res':>11s}")
    for r in rows:
        print(f"{r['loss']:9s} {r['n']:4d} {r['m']:3d} {r['rebuild_ms']:11.2f} {r['dpp_ms']:8.2f} "
              f"{r['speedup']:7.1f}x {r['first_solve_ms']:10.1f} {r['argmin_ms']:10.2f} {r['max_kkt_residual']:11.1e}")
    return rows


if __name__ == "__main__":
    main()
