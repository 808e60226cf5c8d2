"""Benchmarks of the theory toolkit (issue 3).

* ``regretlab check SYSTEM.toml --json`` as a whole process (imports included) on d = 4 systems
  (m = 2, p = 2 and m = 4, p = 1) with every constant certified: goal ≤ 60 s, and the certified β
  within 1.5× of the best witness (upper/lower of the reported interval).
* F evaluations to reach ‖F(θ) − θ‖ ≤ 1e-10 at a fixed point of modulus 0.9 (a scalar system tuned by
  bisection on the ridge weight): Banach iteration vs Newton (F + Jacobian evaluations counted) and
  Anderson acceleration: goal ≥ 5× fewer.
"""

from __future__ import annotations

import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from regretlab.problems.linear import LinearSystem
from regretlab.sets import Box
from regretlab.theory.fixedpoint import anderson, banach, describe_fixed_point, newton


def _toml(system: LinearSystem) -> str:
    d = system.to_dict()
    ts = d["learner"]["theta_set"]

    def arr(x):
        return json.dumps(x)

    return (f"[system]\nA = {arr(d['system']['A'])}\nB = {arr(d['system']['B'])}\ns1 = {arr(d['system']['s1'])}\n"
            f"steps = {d['system']['steps']}\n[supervisor]\nK = {arr(d['supervisor']['K'])}\nk = {arr(d['supervisor']['k'])}\n"
            f"[learner]\nalpha = {d['learner']['alpha']}\nreduction = \"{d['learner']['reduction']}\"\n"
            f"theta1 = {arr(d['learner']['theta1'])}\n"
            f"theta_set = {{ kind = \"box\", lower = {arr(ts['lower'])}, upper = {arr(ts['upper'])} }}\n")


def d4_systems():
    """Two d = 4 systems: m = 2, p = 2 (stable) and m = 4, p = 1 (Θ with unstable closed loops)."""
    out = []
    rng = np.random.default_rng(3)
    for m, p in ((4, 1), (2, 2)):
        A = np.eye(m) * 0.8 + rng.normal(size=(m, m)) * 0.1
        B = rng.normal(size=(m, p)) * 0.3
        K = -0.3 * rng.normal(size=(p, m))
        th = K.T.ravel()
        out.append(LinearSystem(A, B, K, rng.normal(size=m), 40, k=np.full(p, 0.1), alpha=0.5,
                                theta_set=Box(th - 0.3, th + 0.3), theta1=th))
    return out


def bench_check() -> list[dict]:
    rows = []
    for system in d4_systems():
        with tempfile.TemporaryDirectory() as tmp:
            path = Path(tmp) / "system.toml"
            path.write_text(_toml(system))
            t0 = time.perf_counter()
            out = subprocess.run([sys.executable, "-m", "regretlab.cli", "check", str(path), "--json"],
                                 capture_output=True, text=True, check=True)
            wall = time.perf_counter() - t0
        doc = json.loads(out.stdout)
        beta = doc["constants"]["beta"]
        ratio = beta["upper"] / beta["lower"] if beta["certified"] else float("inf")
        rows.append({"system": f"m={system.m}, p={system.p}, N={system.steps}", "wall_s": wall,
                     "beta_certified": beta["certified"], "beta_ratio": ratio,
                     "all_certified": all(doc["constants"][k]["certified"] for k in ("alpha", "gamma", "beta", "G"))})
    return rows


def system_with_modulus(target: float = 0.9) -> tuple[LinearSystem, np.ndarray]:
    """A scalar system whose attracting fixed point near θ = −1.7 has |F'(θ*)| = target (bisection on α)."""

    def make(alpha):
        return LinearSystem([[0.35]], [[0.87]], [[-1.75]], [1.0], 14, k=[0.09], alpha=alpha,
                            theta_set=Box([-3.0], [3.0]), theta1=[-2.2])

    def modulus(alpha):
        s = make(alpha)
        run = newton(s, [-1.72], tol=1e-13)
        if not run.converged or run.theta[0] > -1.66:
            return 2.0, None  # the fixed point has merged away (saddle-node): treat as above target
        return describe_fixed_point(s, run.theta).modulus, run.theta

    lo, hi = 0.40, 0.50
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        q, _ = modulus(mid)
        if q < target:
            lo = mid
        else:
            hi = mid
    q, star = modulus(lo)
    return make(lo), star


def bench_fixed_point(target: float = 0.9, tol: float = 1e-10) -> dict:
    s, star = system_with_modulus(target)
    q = describe_fixed_point(s, star).modulus
    b = banach(s, s.theta1, tol=tol)
    n = newton(s, s.theta1, tol=tol)
    a = anderson(s, s.theta1, tol=tol)
    for run in (b, n, a):
        assert run.converged and abs(run.theta[0] - star[0]) < 1e-8, run
    newton_cost = n.f_evals + n.jac_evals
    return {"modulus": q, "banach_F_evals": b.f_evals, "newton_F_evals": n.f_evals, "newton_jacobians": n.jac_evals,
            "anderson_F_evals": a.f_evals, "speedup_newton": b.f_evals / newton_cost,
            "speedup_anderson": b.f_evals / a.f_evals}


def main() -> int:
    print("regretlab check on d = 4 systems (goal: ≤ 60 s, certified β ≤ 1.5× witness)")
    ok = True
    for row in bench_check():
        good = row["wall_s"] <= 60 and row["beta_ratio"] <= 1.5
        ok &= good
        print(f"  {row['system']:<22} wall {row['wall_s']:6.1f} s   β upper/lower = {row['beta_ratio']:.3f}   "
              f"all certified: {row['all_certified']}   {'OK' if good else 'MISSED'}")
    fp = bench_fixed_point()
    good = fp["speedup_newton"] >= 5 and fp["speedup_anderson"] >= 5
    ok &= good
    print(f"fixed point at modulus {fp['modulus']:.3f}, residual 1e-10 (goal: ≥ 5× fewer F evaluations)")
    print(f"  Banach {fp['banach_F_evals']} F   Newton {fp['newton_F_evals']} F + {fp['newton_jacobians']} J_F "
          f"({fp['speedup_newton']:.1f}×)   Anderson {fp['anderson_F_evals']} F ({fp['speedup_anderson']:.1f}×)   "
          f"{'OK' if good else 'MISSED'}")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
