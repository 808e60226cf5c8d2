"""The ``regretlab`` command line: ``run``, ``demo`` (and ``check``, ``experiment``, ``sweep``).

Heavy libraries are imported inside the handlers, so ``regretlab --help`` and small runs start fast.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from .errors import ConfigError, InputError, RegretlabError, RunAborted

EPILOG_RUN = """\
examples:
  regretlab run system.toml --algorithm dagger --iterations 200
  regretlab run system.toml --algorithm ig --eta 0.05 --iterations 500 --aor --plot ig.png
  regretlab run system.toml --algorithm mig --eta 0.01 --K 20 --iterations 300 --json > run.json

The system file format (A, B, s1, steps; supervisor K, k; learner alpha, theta1, theta_set) is
documented in docs/system-format.md. With --json the output is one JSON object:
{"algorithm", "iterations": [{"n", "theta", "theta_star", "loss", "loss_star", "regret", "alpha",
"lambda_hat", "beta_hat"}, ...], "dynamic_regret", "static_regret", "path_variation",
"squared_path_variation"}.
"""


def _pair(text: str) -> tuple[float, float]:
    try:
        a, b = text.split(":")
        return float(a), float(b)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(f"expected two numbers as A:B, got {text!r}") from exc


def add_aor_arguments(parser: argparse.ArgumentParser) -> None:
    """The AOR options (Algorithm 4) shared by ``run`` and ``demo``."""
    group = parser.add_argument_group("Adaptive On-Policy Regularization (Algorithm 4)")
    group.add_argument("--aor", action="store_true", help="wrap the algorithm in AOR (tune α from λ̂)")
    group.add_argument("--aor-t", type=float, default=0.1, metavar="T",
                       help="Tune weight t in α ← tλ̄α + (1−t)α (default 0.1)")
    group.add_argument("--aor-window", type=int, default=10, metavar="W",
                       help="Estimate: mean of the last W valid λ̂ samples (default 10)")
    group.add_argument("--aor-every", type=int, default=1, metavar="k",
                       help="tune every k iterations (default 1, as Algorithm 4)")
    group.add_argument("--aor-prior-ones", type=int, default=0, metavar="P",
                       help="average the window with P pseudo-samples 1.0 (the authors' code: 10)")
    group.add_argument("--aor-gate", type=_pair, default=None, metavar="W:THR",
                       help="tune only while the mean of f_n(θ*_n)/f_n(θ_n) over W iterations is < THR")
    group.add_argument("--aor-eta-follows", type=_pair, default=None, metavar="ETA_MAX:SCALE",
                       help="after the first tune use η = min(ETA_MAX, SCALE/α)")
    group.add_argument("--aor-max-growth", type=float, default=None, metavar="F",
                       help="cap the factor one tune may change α by (the paper never clips; off by default)")
    group.add_argument("--aor-alpha1", type=float, default=None, metavar="A",
                       help="initial α̂_1 (default: the system's alpha)")


def aor_from_args(args):
    """An :class:`AOR` from the parsed options, or ``None`` without ``--aor``."""
    if not args.aor:
        return None
    from .algorithms import AOR

    return AOR(t=args.aor_t, window=args.aor_window, every=args.aor_every, prior_ones=args.aor_prior_ones,
               gate=args.aor_gate, eta_follows_alpha=args.aor_eta_follows, max_growth=args.aor_max_growth,
               alpha1=args.aor_alpha1)


def _algorithm(args, system):
    from .algorithms import DAgger, ImitationGradient, MultipleImitationGradient

    if args.algorithm == "dagger":
        return DAgger(), None
    eta, note = args.eta, None
    if eta is None:
        gamma = system.loss_at(system.theta1).smoothness
        eta = 1.0 / gamma
        note = f"η = 1/γ(f_1) = {eta:.6g} (no --eta given; `regretlab check` gives the theorems' η)"
    if args.algorithm == "ig":
        return ImitationGradient(eta), note
    return MultipleImitationGradient(eta, args.K, divide_eta_by_K=args.divide_eta_by_K), note


def cmd_run(args) -> int:
    """``regretlab run``: one algorithm on one system; prints a table or the docs/cli-json.md JSON."""
    from .config import load_system
    from .runner import run
    from .summary import fmt, iteration_table

    system = load_system(args.system)
    algorithm, note = _algorithm(args, system)
    aor = aor_from_args(args)
    aborted = None
    try:
        result = run(system, algorithm, args.iterations, aor=aor, progress=args.progress)
    except RunAborted as exc:
        aborted, result = exc, exc.result
    if args.out:
        from .io import atomic_write_json

        out = Path(args.out)
        result.save(out, table=args.table)
        atomic_write_json(out / "system.json", system.to_dict())
    if args.plot:
        from .plotting import plot_runs

        label = algorithm.name + ("+aor" if aor else "")
        plot_runs({label: result}, args.plot, title=f"{label} on {args.system}")
    if args.json:
        print(json.dumps(result.to_contract()))
    else:
        label = algorithm.name + (" + AOR" if aor else "")
        print(f"{label} on {args.system}: N = {result.iterations} policies, d = {system.dim}")
        if note:
            print(note)
        print(iteration_table(result))
        print()
        print(f"dynamic regret R_D      {fmt(result.dynamic_regret)}   (R_D/N = {fmt(result.average_dynamic_regret)})")
        print(f"static regret R_S       {fmt(result.static_regret)}")
        print(f"path variation V        {fmt(result.path_variation)}")
        print(f"squared path var. S     {fmt(result.squared_path_variation)}")
        print(f"max KKT residual        {fmt(float(result.kkt_residuals.max()), 3)}")
        if args.out:
            print(f"saved to {args.out}/")
    if aborted is not None:
        print(f"error: {aborted}", file=sys.stderr)
        if args.out:
            print(f"the {result.iterations} completed iterations are saved in {args.out}/", file=sys.stderr)
        return 1
    return 0


def cmd_demo(args) -> int:
    """``regretlab demo``: see :func:`regretlab.demo.run_demo`."""
    from .demo import run_demo

    return run_demo(out=args.out, iterations=args.iterations, progress=not args.no_progress)


def build_parser() -> argparse.ArgumentParser:
    """The ``regretlab`` argument parser with every subcommand."""
    parser = argparse.ArgumentParser(
        prog="regretlab",
        description="Dynamic regret, convergence conditions and Adaptive On-Policy Regularization for "
                    "on-policy imitation learning (Lee, Laskey, Tanwani, Aswani, Goldberg).",
        epilog="Start with `regretlab demo`, then `regretlab run --help`.",
    )
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    p = sub.add_parser("run", help="run DAgger / IG / MIG (optionally with AOR) on a linear system",
                       description="Run an on-policy algorithm on a linear dynamical system. Every per-iteration "
                                   "loss f_n is minimized exactly, so the regrets are exact.",
                       epilog=EPILOG_RUN, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("system", metavar="SYSTEM.toml", help="the system file")
    p.add_argument("--algorithm", "-a", choices=["dagger", "ig", "mig"], default="dagger",
                   help="dagger (Alg. 1), ig = Imitation Gradient (Alg. 2), mig = Multiple Imitation Gradient (Alg. 3)")
    p.add_argument("--iterations", "-n", type=int, default=100, help="N, the number of policies rolled out (default 100)")
    p.add_argument("--eta", type=float, default=None, help="step size η of IG/MIG (default 1/γ of the first loss)")
    p.add_argument("--K", type=int, default=20, help="MIG's inner gradient steps per iteration (default 20)")
    p.add_argument("--divide-eta-by-K", action="store_true",
                   help="MIG steps of η/K, as the authors' code (the paper uses η)")
    add_aor_arguments(p)
    p.add_argument("--json", action="store_true", help="print the result as one JSON object (for scripts)")
    p.add_argument("--plot", metavar="FILE", help="write a figure of the run (PNG or PDF)")
    p.add_argument("--out", metavar="DIR", help="save result.json, records.parquet and system.json in DIR")
    p.add_argument("--table", choices=["parquet", "csv"], default="parquet", help="format of the records table")
    p.add_argument("--progress", action="store_true", help="show a progress bar")
    p.set_defaults(func=cmd_run)

    p = sub.add_parser("demo", help="DAgger, IG, MIG with and without AOR on the bundled example",
                       description="The main job on the bundled linear system: each algorithm without and with "
                                   "AOR, a table of the results and a figure of the instantaneous regret.")
    p.add_argument("--out", default="demo-output", help="directory for the figure and results (default demo-output)")
    p.add_argument("--iterations", "-n", type=int, default=500, help="iterations per run (default 500)")
    p.add_argument("--no-progress", action="store_true", help="hide progress bars")
    p.set_defaults(func=cmd_demo)

    from .experiments.cli import register as register_experiments
    from .theory.cli import register as register_check

    register_check(sub)
    register_experiments(sub)
    return parser


def main(argv=None) -> int:
    """Entry point: parse ``argv``, run the command; exit status 0 ok, 1 failed run, 2 bad input."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except (ConfigError, InputError) as exc:
        print(f"regretlab {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except RegretlabError as exc:
        print(f"regretlab {args.command}: error: {exc}", file=sys.stderr)
        return 1


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
