"""Markdown tables of the numbers behind Section 10's claims, from experiment directories (pandas).

    python -m regretlab.experiments.report runs          # reads runs/NAME and runs/NAME-original

Every cell over seeds is "median [95 % bootstrap interval]" (:mod:`regretlab.experiments.stats`).
*Chatter* is the mean absolute change of the task metric between consecutive iterations over the last
50 iterations (``metric_tail_chatter``); *regret* the mean instantaneous regret over the first / last
10 iterations, at the current α̂_n (``regret_*10_mean``) and at the fixed α₁ (``regret_alpha1_*``).
Paired comparisons (without → with AOR, same seed) give the count of seeds where AOR is lower, and the
one-sided sign-test and Wilcoxon p-values of "lower with AOR".
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

from .stats import format_interval, median_interval, paired_test


class NoRuns(Exception):
    """The directory given holds no experiment results."""


def _table(root: Path):
    import pandas as pd

    path = root / "table.csv"
    return pd.read_csv(path) if path.exists() else None


def _mi(values, fmt="{:.3g}") -> str:
    return format_interval(*median_interval(list(values)), fmt=fmt)


def _aborted(g) -> int:
    return int(g["error"].apply(lambda e: isinstance(e, str)).sum())


def _markdown(frame) -> str:
    return frame.to_markdown(index=False)


def _paired(plain, aor, column) -> dict:
    a = plain.set_index("seed_key")[column]
    b = aor.set_index("seed_key")[column]
    common = a.index.intersection(b.index)
    return paired_test(a.loc[common].to_numpy(float), b.loc[common].to_numpy(float))


def _test_cell(t: dict) -> str:
    if not t["pairs"]:
        return "—"
    if t["pairs"] == 1:
        return f"{t['lower']}/1"
    if t["lower"] + t["higher"] == 0:
        return f"tied in all {t['pairs']}"
    return f"{t['lower']}/{t['pairs']} (p = {t['sign_p']:.2g} / {t['wilcoxon_p']:.2g})"


def _seed_key(t):
    t = t.copy()
    t["seed_key"] = t["tag_trial"] if "tag_trial" in t else t["seed"].fillna(-1)
    return t


def _summary_rows(t, groups):
    import pandas as pd

    rows = []
    for keys, g in t.groupby(groups, sort=False):
        keys = keys if isinstance(keys, tuple) else (keys,)
        row = dict(zip(groups, keys))
        row.update({"runs": len(g), "tail metric": _mi(g["metric_tail_mean"]), "chatter": _mi(g["metric_tail_chatter"]),
                    "regret first 10 (α̂_n)": _mi(g["regret_first10_mean"]), "regret last 10 (α̂_n)": _mi(g["regret_last10_mean"]),
                    "regret last 10 (α₁)": _mi(g["regret_alpha1_last10_mean"]), "final α̂": _mi(g["alpha_final"]),
                    "static regret (authors', final)": _mi(g["static_regret_mean_final"]), "aborted": _aborted(g)})
        rows.append(row)
    return pd.DataFrame(rows)


def _aor_tests(t, plain_mask, aor_mask, by="algorithm"):
    import pandas as pd

    rows = []
    for alg, g in t.groupby(by, sort=False):
        plain, aor = g[plain_mask(g)], g[aor_mask(g)]
        if plain.empty or aor.empty:
            continue
        rows.append({by: alg, "chatter lower with AOR": _test_cell(_paired(plain, aor, "metric_tail_chatter")),
                     "tail metric lower with AOR": _test_cell(_paired(plain, aor, "metric_tail_mean")),
                     "regret last 10 at α₁ lower with AOR": _test_cell(_paired(plain, aor, "regret_alpha1_last10_mean")),
                     "regret last 10 at α̂_n lower with AOR": _test_cell(_paired(plain, aor, "regret_last10_mean"))})
    return pd.DataFrame(rows)


def cartpole(root: Path) -> str:
    """Fig. 1's numbers per row and algorithm, and the hard → hard + AOR paired tests."""
    t = _table(root)
    if t is None:
        return ""
    t = _seed_key(t)
    sup = _mi(t["supervisor_metric"])
    out = [f"**{root.name}** — Σ\\|angle\\| (rad) over the last 50 iterations, chatter, regret; "
           f"supervisor's Σ\\|angle\\| {sup}", "", _markdown(_summary_rows(t.rename(columns={"tag_row": "row"}), ["row", "algorithm"])),
           "", "hard → hard + AOR, paired by seed: seeds where AOR is lower (one-sided sign / Wilcoxon p)", "",
           _markdown(_aor_tests(t, lambda g: g["tag_row"] == "hard", lambda g: g["tag_row"] == "hard-aor"))]
    return "\n".join(out)


def trials(root: Path) -> str:
    """Fig. 2's numbers: per algorithm, chatter and cost without → with AOR over the trials, paired."""
    t = _table(root)
    if t is None:
        return ""
    t = _seed_key(t)
    t["AOR"] = t["aor"].map({True: "with", False: "without"})
    out = [f"**{root.name}** — over the initial conditions", "", _markdown(_summary_rows(t, ["algorithm", "AOR"])), "",
           "without → with AOR, paired by initial condition (one-sided sign / Wilcoxon p)", "",
           _markdown(_aor_tests(t, lambda g: ~g["aor"], lambda g: g["aor"]))]
    return "\n".join(out)


def locomotion(root: Path) -> str:
    """Fig. 3/4's numbers: fraction of the supervisor's distance, chatter (m), regrets, final α̂."""
    import pandas as pd

    t = _table(root)
    if t is None:
        return ""
    t = _seed_key(t)
    t["AOR"] = t["aor"].map({True: "with", False: "without"})
    rows = []
    for (alg, aor), g in t.groupby(["algorithm", "AOR"], sort=False):
        rows.append({"algorithm": alg, "AOR": aor, "runs": len(g), "distance / supervisor's (last 50)": _mi(g["fraction_tail_mean"]),
                     "final": _mi(g["fraction_final"]), "chatter (m)": _mi(g["metric_tail_chatter"]),
                     "regret first 10 (α̂_n)": _mi(g["regret_first10_mean"]), "regret last 10 (α̂_n)": _mi(g["regret_last10_mean"]),
                     "regret last 10 (α₁)": _mi(g["regret_alpha1_last10_mean"]), "final α̂": _mi(g["alpha_final"]),
                     "aborted": _aborted(g)})
    out = [f"**{root.name}** — supervisor's distance {_mi(t['supervisor_metric'])} m (N = {int(t['planned_iterations'].max())} iterations)",
           "", _markdown(pd.DataFrame(rows)), "", "without → with AOR, paired by seed (one-sided sign / Wilcoxon p)", "",
           _markdown(_aor_tests(t, lambda g: ~g["aor"], lambda g: g["aor"]))]
    return "\n".join(out)


def force(root: Path) -> str:
    """The force sweep: mean λ̂ and R_D/N per algorithm and force (median [interval] over seeds)."""
    import pandas as pd

    t = _table(root)
    if t is None:
        return ""
    forces = sorted(t["force_mag"].unique())
    rows = []
    for (alg, what), col in [((a, w), c) for a in t["algorithm"].unique()
                             for w, c in (("mean λ̂", "lambda_hat_mean"), ("R_D/N", "average_dynamic_regret"),
                                          ("tail Σ|angle|", "metric_tail_mean"))]:
        g = t[t["algorithm"] == alg]
        rows.append({"algorithm": alg, "quantity": what,
                     **{f"force {f:g}": _mi(g[g["force_mag"] == f][col]) for f in forces}})
    return "\n".join([f"**{root.name}** — per force, median [95 % interval] over seeds", "", _markdown(pd.DataFrame(rows))])


def alpha(root: Path) -> str:
    """α̂ after the last iteration under AOR per setting and algorithm."""
    import pandas as pd

    t = _table(root)
    if t is None:
        return ""
    rows = [{"setting": s, "algorithm": a, "α̂_1": 0.1 if s == "cartpole" else 1.0, "runs": len(g),
             "α̂_N": _mi(g["alpha_final"]), "α changes": _mi(g["alpha_changes"], "{:.0f}"), "aborted": _aborted(g)}
            for (s, a), g in t.groupby(["tag_setting", "algorithm"], sort=False)]
    return "\n".join([f"**{root.name}** — α̂ after the last iteration under AOR", "", _markdown(pd.DataFrame(rows))])


REPORTS = {"cartpole": cartpole, "cartpole-trials": trials, "walker": locomotion, "hopper": locomotion,
           "alpha": alpha, "force-sweep": force}


def walltimes(base: Path) -> str:
    """Compute, rollout and analysis seconds of every experiment directory found under ``base``."""
    import pandas as pd

    rows = []
    for name in REPORTS:
        for suffix in ("", "-original"):
            p = base / f"{name}{suffix}" / "summary.json"
            if p.exists():
                s = json.loads(p.read_text(encoding="utf-8"))
                rows.append({"experiment": f"{name}{suffix}", "runs": s["runs"],
                             "compute time of all runs (s)": round(s["compute_seconds_all_runs"], 1),
                             "rollout + labels (s)": round(s["rollout_seconds"], 1),
                             "analysis (s)": round(s["analysis_seconds"], 2)})
    return _markdown(pd.DataFrame(rows)) if rows else ""


def report(base: Path) -> str:
    """Every table for the experiment directories under ``base``; :class:`NoRuns` if there are none."""
    parts = []
    for name, fn in REPORTS.items():
        for suffix in ("", "-original"):
            root = base / f"{name}{suffix}"
            if root.exists():
                text = fn(root)
                if text:
                    parts.append(text)
    if not parts:
        raise NoRuns(f"{base} holds no experiment results (looked for {', '.join(f'{n}/table.csv' for n in REPORTS)}); "
                     "run `regretlab experiment NAME --out DIR/NAME` first")
    return "\n\n".join(parts + [walltimes(base)])


def main(argv=None) -> int:
    """Print every table for the experiment directories under ``argv[0]`` (default ``runs``); exit 2 if none."""
    argv = sys.argv[1:] if argv is None else argv
    base = Path(argv[0] if argv else "runs")
    try:
        print(report(base))
    except NoRuns as exc:
        print(f"regretlab.experiments.report: error: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
