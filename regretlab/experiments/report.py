"""Markdown tables of the numbers behind Section 10's qualitative claims, from experiment directories.

    python -m regretlab.experiments.report runs          # reads runs/NAME and runs/NAME-original

*Chattering* is measured as the mean absolute change of the task metric between consecutive
iterations over the last 50 iterations (``metric_tail_chatter``); *regret convergence* by the mean
instantaneous regret over the last 10 iterations (``regret_last10_mean``) against the first 10.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path


def _table(root: Path):
    import pandas as pd

    path = root / "table.csv"
    return pd.read_csv(path) if path.exists() else None


def _g(x, fmt="{:.3g}"):
    try:
        import math

        return "—" if x is None or (isinstance(x, float) and math.isnan(x)) else fmt.format(x)
    except (TypeError, ValueError):
        return str(x)


def cartpole(root: Path) -> str:
    """Fig. 1's numbers: tail cost, chatter, regret first/last 10, final α per row and algorithm."""
    t = _table(root)
    if t is None:
        return ""
    lines = [f"**{root.name}** — Σ|angle| over the last 50 iterations (mean, chatter = mean |Δ|), regret",
             "", "| row | algorithm | Σ\\|angle\\| tail mean | supervisor | chatter | regret first 10 | regret last 10 | final α | aborted |",
             "|---|---|---|---|---|---|---|---|---|"]
    for _, r in t.iterrows():
        lines.append(f"| {r['tag_row']} | {r['algorithm']} | {_g(r['metric_tail_mean'])} | {_g(r['supervisor_metric'])} | "
                     f"{_g(r['metric_tail_chatter'])} | {_g(r['regret_first10_mean'])} | {_g(r['regret_last10_mean'])} | "
                     f"{_g(r['alpha_final'])} | {'yes' if isinstance(r['error'], str) else 'no'} |")
    return "\n".join(lines)


def trials(root: Path) -> str:
    """Fig. 2's numbers: per algorithm, in how many initial angles AOR reduced chatter."""
    t = _table(root)
    if t is None:
        return ""
    lines = [f"**{root.name}** — per algorithm, over the initial angles: chatter without → with AOR",
             "", "| algorithm | angles where AOR reduced chatter | median chatter plain | median chatter AOR | "
             "median tail Σ\\|angle\\| plain | median tail Σ\\|angle\\| AOR | aborted runs |", "|---|---|---|---|---|---|---|"]
    for alg, g in t.groupby("algorithm", sort=False):
        plain = g[~g["aor"]].set_index("tag_trial")
        aor = g[g["aor"]].set_index("tag_trial")
        common = plain.index.intersection(aor.index)
        less = int((aor.loc[common, "metric_tail_chatter"] < plain.loc[common, "metric_tail_chatter"] - 1e-12).sum())
        same = int((abs(aor.loc[common, "metric_tail_chatter"] - plain.loc[common, "metric_tail_chatter"]) <= 1e-12).sum())
        lines.append(f"| {alg} | {less}/{len(common)} (identical: {same}) | {_g(plain['metric_tail_chatter'].median())} | "
                     f"{_g(aor['metric_tail_chatter'].median())} | {_g(plain['metric_tail_mean'].median())} | "
                     f"{_g(aor['metric_tail_mean'].median())} | {int(g['error'].apply(lambda e: isinstance(e, str)).sum())} |")
    return "\n".join(lines)


def locomotion(root: Path) -> str:
    """Fig. 3/4's numbers: regret, fraction of the supervisor's distance, chatter, final α."""
    t = _table(root)
    if t is None:
        return ""
    lines = [f"**{root.name}** — fraction of the supervisor's distance over the last 50 iterations, regret",
             "", "| algorithm | AOR | R_D/N | regret first 10 | regret last 10 | fraction tail mean | chatter (m) | final α | aborted |",
             "|---|---|---|---|---|---|---|---|---|"]
    for _, r in t.iterrows():
        lines.append(f"| {r['algorithm']} | {'yes' if r['aor'] else 'no'} | {_g(r['average_dynamic_regret'])} | "
                     f"{_g(r['regret_first10_mean'])} | {_g(r['regret_last10_mean'])} | {_g(r.get('fraction_tail_mean'))} | "
                     f"{_g(r['metric_tail_chatter'])} | {_g(r['alpha_final'])} | {'yes' if isinstance(r['error'], str) else 'no'} |")
    sup = t["supervisor_metric"].iloc[0]
    lines.append(f"\nsupervisor distance in this env (T = 200, actions ×5): {sup:.3f} m")
    return "\n".join(lines)


def force(root: Path) -> str:
    """The force sweep's mean (median) λ̂ per algorithm and force."""
    t = _table(root)
    if t is None:
        return ""
    forces = sorted(t["force_mag"].unique())
    lines = [f"**{root.name}** — mean λ̂ over 100 iterations (median in parentheses)", "",
             "| algorithm | " + " | ".join(f"force {f:g}" for f in forces) + " |", "|---|" + "---|" * len(forces)]
    for alg, g in t.groupby("algorithm", sort=False):
        g = g.set_index("force_mag")
        lines.append(f"| {alg} | " + " | ".join(f"{_g(g.loc[f, 'lambda_hat_mean'])} ({_g(g.loc[f, 'lambda_hat_median'])})"
                                                for f in forces) + " |")
    return "\n".join(lines)


def alpha(root: Path) -> str:
    """α̂ after the last iteration under AOR per setting and algorithm."""
    t = _table(root)
    if t is None:
        return ""
    lines = [f"**{root.name}** — α̂ after the last iteration under AOR", "", "| setting | algorithm | α̂_1 | α̂_N | aborted |",
             "|---|---|---|---|---|"]
    for _, r in t.iterrows():
        a1 = 0.1 if r["env"] == "cartpole" else 1.0
        lines.append(f"| {r['tag_setting']} | {r['algorithm']} | {a1:g} | {_g(r['alpha_final'])} | "
                     f"{'yes' if isinstance(r['error'], str) else 'no'} |")
    return "\n".join(lines)


REPORTS = {"cartpole": cartpole, "cartpole-trials": trials, "walker": locomotion, "hopper": locomotion,
           "alpha": alpha, "force-sweep": force}


def walltimes(base: Path) -> str:
    """Compute, rollout and analysis seconds of every experiment directory found under ``base``."""
    lines = ["| experiment | runs | compute time of all runs (s) | rollout + labels (s) | analysis (s) |", "|---|---|---|---|---|"]
    for name in REPORTS:
        for suffix in ("", "-original"):
            p = base / f"{name}{suffix}" / "summary.json"
            if p.exists():
                s = json.loads(p.read_text())
                lines.append(f"| {name}{suffix} | {s['runs']} | {s['compute_seconds_all_runs']:.1f} | "
                             f"{s['rollout_seconds']:.1f} | {s['analysis_seconds']:.2f} |")
    return "\n".join(lines)


def main(argv=None) -> int:
    """Print every table for the experiment directories under ``argv[0]`` (default ``runs``)."""
    argv = sys.argv[1:] if argv is None else argv
    base = Path(argv[0] if argv else "runs")
    for name, fn in REPORTS.items():
        for suffix in ("", "-original"):
            root = base / f"{name}{suffix}"
            if root.exists():
                text = fn(root)
                if text:
                    print(text + "\n")
    print(walltimes(base))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
