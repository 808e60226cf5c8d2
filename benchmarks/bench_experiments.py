"""Benchmark: analysis (exact solves, regret, λ̂, AOR) against environment rollouts, per experiment.

For every experiment of :mod:`regretlab.experiments.definitions` with the paper's settings, a sample of
its runs (one per algorithm × AOR combination, ``iterations`` iterations each, full T = 200) is run
in this process. Time spent rolling out the env and labelling the visited states with the supervisor
is measured inside :class:`~regretlab.problems.gym.GymProblem`; the rest of the runner's time is the
analysis: the exact argmin of each f_n over Θ, the certificate, the regret, λ̂_n and β̂_n (which
re-solves f_{n−1} when AOR changed α), DAgger's aggregate solve, AOR's Estimate/Tune, and static regret.
The issue asks for analysis ≤ rollouts: ``ratio`` = analysis / rollouts must stay ≤ 1.

``main()`` prints a table and returns its rows.
"""

from __future__ import annotations

import time


def bench_experiment(name, iterations=30):
    from regretlab.experiments.core import compute_run
    from regretlab.experiments.definitions import EXPERIMENTS, Options

    specs = EXPERIMENTS[name].specs(Options())
    seen, sample = set(), []
    for s in specs:
        key = (s.algorithm, s.aor is not None, s.env)
        if key not in seen:
            seen.add(key)
            sample.append(s.to_dict() | {"iterations": min(s.iterations, iterations)})
    rollout = label = analysis = 0.0
    start = time.perf_counter()
    for doc in sample:
        t = compute_run(doc)["timing"]
        rollout += t["rollout_seconds"]
        label += t["label_seconds"]
        analysis += t["analysis_seconds"]
    data = rollout + label
    return {"experiment": name, "runs": len(sample), "iterations": iterations, "rollout_s": rollout,
            "label_s": label, "analysis_s": analysis, "ratio": analysis / data if data > 0 else float("nan"),
            "wall_s": time.perf_counter() - start}


def main(iterations=30):
    from regretlab.experiments.definitions import EXPERIMENTS

    rows = [bench_experiment(name, iterations) for name in EXPERIMENTS]
    print(f"experiments: analysis (exact solves, regret, λ̂, AOR) vs data collection (env rollout + supervisor labels), "
          f"{iterations} iterations per sampled run")
    print(f"{'experiment':16s} {'runs':>4s} {'rollout s':>10s} {'labels s':>9s} {'analysis s':>11s} {'ratio':>7s}")
    for r in rows:
        print(f"{r['experiment']:16s} {r['runs']:4d} {r['rollout_s']:10.3f} {r['label_s']:9.3f} {r['analysis_s']:11.3f} "
              f"{r['ratio']:7.3f}{'' if r['ratio'] <= 1 else '  > 1: analysis dominates'}")
    return rows


if __name__ == "__main__":
    main()
