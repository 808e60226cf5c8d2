"""``regretlab experiment`` and ``regretlab sweep``: the command-line face of Section 10.

:func:`register` adds both subcommands to the main parser's subparsers. Imports stay light here
(argparse only); gymnasium, MuJoCo, pandas and matplotlib load when a command runs.
"""

from __future__ import annotations

import argparse
import json
import sys

EXPERIMENT_NAMES = ("cartpole", "cartpole-trials", "walker", "hopper", "alpha", "force-sweep")

EPILOG_EXPERIMENT = """\
experiments (Section 10 of the paper):
  cartpole         Fig. 1: easy (force 2) / hard (force 10) / hard + AOR; DAgger, IG, MIG; 100 iterations
  cartpole-trials  Fig. 2: hard cart-pole from 10 initial pole angles, each algorithm without / with AOR
  walker           Fig. 3: Walker2d-v5, actions x5, 300 iterations, without / with AOR
  hopper           Fig. 4: Hopper-v5, same settings as walker
  alpha            the regularization alpha_n chosen by AOR on hard cart-pole, Walker2d and Hopper
  force-sweep      mean lambda-hat against cart-pole force in {0.5, 2, 4, 8, 16, 32}
  all              every experiment above, one after the other

defaults are the paper's text: alpha_1 = 0.1 (cart-pole) / 1.0 (MuJoCo), IG eta = 1e-4, MIG eta = 0.01 with
K = 20 steps of eta each, AOR t = 0.01 (cart-pole) / 0.1 (MuJoCo), lambda-bar = mean of the last 10 lambda-hats,
alpha tuned every 10 iterations, eta = min(eta_1, c / alpha) once alpha moves.
--original turns on every quirk of the authors' code (MIG steps eta/K, lambda-bar shrunk toward 1, the MuJoCo
gate on f(theta*)/f(theta), IG tuned every 20 iterations on cart-pole, t = 0.01 for MuJoCo IG, their eta caps);
each quirk is also a separate option below.

output (DIR defaults to runs/NAME[-original][-quick]):
  DIR/config.json  DIR/table.csv  DIR/summary.json  DIR/figure.png  DIR/figure.pdf
  DIR/runs/RUN/{config.json,result.json,records.parquet,timing.json,summary.json}
an interrupted experiment resumes: run the same command again and finished runs are kept.

examples:
  regretlab experiment cartpole --quick --out /tmp/cp
  regretlab experiment walker --original --jobs 2
  regretlab experiment force-sweep --scheduler tcp://127.0.0.1:8786
"""

EPILOG_SWEEP = """\
every combination of the lists given runs once (paper hyper-parameters for the setting, or --original);
cart-pole's --angles set the initial pole angle and --seeds draw a random initial state U(-0.05, 0.05)^4.
results: DIR/table.csv and DIR/table.parquet (one row per run) plus DIR/runs/RUN/... as for experiments.

examples:
  regretlab sweep --env cartpole --force 2,10 --aor off,on --jobs 2 --out /tmp/sweep
  regretlab sweep --env cartpole --seeds 0,1,2,3 --algorithms dagger --scheduler tcp://127.0.0.1:8786 --out /tmp/s
"""


def _floats(text):
    return tuple(float(x) for x in text.split(",") if x.strip())


def _ints(text):
    return tuple(int(x) for x in text.split(",") if x.strip())


def _algorithms(text):
    names = tuple(x.strip() for x in text.split(",") if x.strip())
    bad = [n for n in names if n not in ("dagger", "ig", "mig")]
    if bad:
        raise argparse.ArgumentTypeError(f"unknown algorithm(s) {bad}; choose from dagger, ig, mig")
    return names


def _switches(text):
    table = {"off": False, "on": True, "false": False, "true": True, "0": False, "1": True}
    try:
        return tuple(table[x.strip().lower()] for x in text.split(",") if x.strip())
    except KeyError as exc:
        raise argparse.ArgumentTypeError(f"AOR values are off/on, got {text!r}") from exc


def _gate(text):
    if text.lower() in ("none", "off"):
        return ()
    try:
        window, threshold = text.split(":")
        return (int(window), float(threshold))
    except ValueError as exc:
        raise argparse.ArgumentTypeError(f"--gate is WINDOW:THRESHOLD (e.g. 10:0.98) or 'off', got {text!r}") from exc


def _add_common(p):
    g = p.add_argument_group("settings (default: the paper's; see --original)")
    g.add_argument("--original", action="store_true", help="the authors' code's settings, all quirks on")
    g.add_argument("--quick", action="store_true", help="a few iterations (and T = 50 for MuJoCo): a smoke test")
    g.add_argument("--iterations", "-n", type=int, help="iterations per run (default 100 cart-pole, 300 MuJoCo)")
    g.add_argument("--horizon", type=int, help="steps T per rollout (default 200)")
    g.add_argument("--alpha1", type=float, help="initial regularization alpha_1 (default 0.1 cart-pole, 1.0 MuJoCo)")
    g.add_argument("--eta-ig", type=float, help="IG step size (default 1e-4)")
    g.add_argument("--eta-mig", type=float, help="MIG step size (default 0.01)")
    g.add_argument("--K", type=int, help="MIG inner steps (default 20)")
    g.add_argument("--divide-eta-by-K", dest="divide_eta_by_K", action="store_true", default=None,
                   help="MIG steps of eta/K (the original code's)")
    a = p.add_argument_group("AOR (Algorithm 4) options")
    a.add_argument("--t", type=float, help="Tune weight t (default 0.01 cart-pole, 0.1 MuJoCo)")
    a.add_argument("--every", type=int, help="tune alpha every k iterations (default 10)")
    a.add_argument("--window", type=int, help="lambda-hats averaged by Estimate (default 10)")
    a.add_argument("--prior-ones", type=int, help="pseudo-samples 1.0 averaged into lambda-bar (original: 10)")
    a.add_argument("--gate", type=_gate, help="WINDOW:THRESHOLD: tune only while mean f(theta*)/f(theta) < THRESHOLD")
    a.add_argument("--fixed-eta", dest="eta_follows_alpha", action="store_const", const=False, default=None,
                   help="keep eta fixed when AOR changes alpha")
    a.add_argument("--max-growth", type=float, help="cap on alpha's growth factor per tune (default: none)")
    x = p.add_argument_group("execution")
    x.add_argument("--out", metavar="DIR", help="output directory")
    x.add_argument("--jobs", "-j", type=int, default=1, help="parallel joblib workers (-1: all cores; default 1)")
    x.add_argument("--scheduler", metavar="ADDRESS", help="run on the Dask cluster at ADDRESS (e.g. tcp://127.0.0.1:8786)")
    x.add_argument("--table", choices=["parquet", "csv"], default="parquet", help="per-run records format")
    x.add_argument("--no-progress", action="store_true", help="hide progress bars")
    x.add_argument("--json", action="store_true", help="print the summary as JSON")


def _options(args, algorithms=None):
    from .definitions import Options

    kw = {k: getattr(args, k) for k in ("quick", "original", "iterations", "horizon", "alpha1", "eta_ig", "eta_mig",
                                         "K", "divide_eta_by_K", "t", "every", "window", "prior_ones", "gate",
                                         "eta_follows_alpha", "max_growth")}
    if algorithms:
        kw["algorithms"] = tuple(algorithms)
    return Options(**kw)


def cmd_experiment(args) -> int:
    """Run ``regretlab experiment NAME`` (or ``all``); print a table or JSON; return the exit code."""
    from .definitions import EXPERIMENTS, run_experiment

    names = list(EXPERIMENTS) if args.name == "all" else [args.name]
    if args.out and len(names) > 1:
        from pathlib import Path
        outs = {n: Path(args.out) / n for n in names}
    else:
        outs = {n: args.out for n in names}
    opt = _options(args, args.algorithms)
    for name in names:
        summary = run_experiment(name, outs[name], opt, jobs=args.jobs, scheduler=args.scheduler,
                                 progress=not args.no_progress, table=args.table)
        if args.json:
            print(json.dumps({k: v for k, v in summary.items() if k != "rows"}, indent=2))
        else:
            _print_table(summary)
    return 0


def _print_table(summary):
    print(f"{summary['experiment']}: {summary['runs']} runs -> {summary['out']}/ "
          f"({', '.join(summary['figures'])}, table.csv); {summary['wall_seconds_this_invocation']:.1f} s")
    head = f"{'run':<28} {'R_D/N':>11} {'last-10 regret':>14} {'mean lam':>9} {'alpha_N':>9} {'metric_N':>10} {'supervisor':>10}"
    print(head)
    for r in summary["rows"]:
        def f(x, fmt="{:.4g}"):
            return "—" if x is None else fmt.format(x)
        print(f"{r['name']:<28} {f(r['average_dynamic_regret']):>11} {f(r['regret_last10_mean']):>14} "
              f"{f(r['lambda_hat_mean']):>9} {f(r['alpha_final']):>9} {f(r['metric_final']):>10} "
              f"{f(r['supervisor_metric']):>10}")


def cmd_sweep(args) -> int:
    """Run ``regretlab sweep`` over the grid given on the command line; print the table; return 0."""
    from .sweep import Grid, run_sweep

    grid = Grid(env=args.env, algorithms=args.algorithms or ("dagger", "ig", "mig"), aor=args.aor,
                forces=args.force or ((10.0,) if args.env == "cartpole" else (5.0,)),
                angles=args.angles or (None,), seeds=args.seeds or (None,), iterations=args.iterations)
    out = args.out or f"runs/sweep-{args.env}"
    table = run_sweep(grid, out, _options(args), jobs=args.jobs, scheduler=args.scheduler,
                      progress=not args.no_progress)
    cols = ["name", "average_dynamic_regret", "regret_last10_mean", "lambda_hat_mean", "alpha_final", "metric_final"]
    if args.json:
        print(table.to_json(orient="records"))
    else:
        print(table[cols].to_string(index=False))
        print(f"{len(table)} runs -> {out}/table.csv, {out}/table.parquet")
    return 0


def register(subparsers) -> None:
    """Add ``experiment`` and ``sweep`` to the main CLI's subparsers."""
    p = subparsers.add_parser(
        "experiment", help="run an experiment of Section 10 (cart-pole, Walker2d, Hopper) and draw its figure",
        description="Run one of the paper's experiments (Section 10, 'Empirical Evaluation') on gymnasium and "
                    "MuJoCo with the shipped supervisors, write per-run records, a table, a summary and the figure.",
        epilog=EPILOG_EXPERIMENT, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("name", choices=EXPERIMENT_NAMES + ("all",), metavar="NAME",
                   help="one of: " + ", ".join(EXPERIMENT_NAMES) + ", all")
    p.add_argument("--algorithms", type=_algorithms, help="comma-separated subset of dagger,ig,mig (default all)")
    _add_common(p)
    p.set_defaults(func=cmd_experiment)

    s = subparsers.add_parser(
        "sweep", help="run a grid (algorithm x AOR x force x initial condition x seed) on joblib or Dask",
        description="Run every combination of the given axes in parallel — locally with joblib (--jobs) or on a "
                    "Dask cluster (--scheduler) — and gather the results into one table.",
        epilog=EPILOG_SWEEP, formatter_class=argparse.RawDescriptionHelpFormatter)
    s.add_argument("--env", choices=["cartpole", "walker", "hopper"], default="cartpole", help="setting (default cartpole)")
    s.add_argument("--algorithms", type=_algorithms, help="comma-separated subset of dagger,ig,mig (default all)")
    s.add_argument("--aor", type=_switches, default=(False, True), help="off,on (default both)")
    s.add_argument("--force", type=_floats, help="comma-separated force magnitudes (default 10 cart-pole, 5 MuJoCo)")
    s.add_argument("--angles", type=_floats, help="cart-pole initial pole angles, comma-separated (default: fixed reset)")
    s.add_argument("--seeds", type=_ints, help="cart-pole seeds of random initial states, comma-separated")
    _add_common(s)
    s.set_defaults(func=cmd_sweep)


def main(argv=None) -> int:
    """Stand-alone entry (``python -m regretlab.experiments.cli experiment cartpole --quick``)."""
    parser = argparse.ArgumentParser(prog="regretlab")
    sub = parser.add_subparsers(dest="command", required=True)
    register(sub)
    args = parser.parse_args(argv)
    return args.func(args)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
