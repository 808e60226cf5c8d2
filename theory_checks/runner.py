"""Run every registered claim over the family of systems (in parallel over systems) and tabulate.

Each system is one joblib task: its :class:`~theory_checks._common.Context` is built in the worker
and every claim is evaluated on it with one BLAS thread; the outcomes come back as plain tuples and
are merged in the order of the family, so the table does not depend on the number of workers.
"""

from __future__ import annotations

import math
import os
import time
from dataclasses import dataclass, field

import numpy as np

from regretlab.errors import RegretlabError

from ._common import Context, family
from .registry import load_claims

#: exceptions a claim may raise on a hard system (counted as errors, never hidden)
CLAIM_ERRORS = (RegretlabError, np.linalg.LinAlgError, FloatingPointError)


@dataclass
class ClaimRow:
    """One line of the table: a claim, how many systems it applied to, violations, findings, worst ratio."""

    claim: str
    module: str
    systems: int = 0
    checks: int = 0
    violations: int = 0
    undefined: int = 0
    worst_ratio: float = 0.0
    errors: int = 0
    seconds: float = 0.0  # CPU seconds spent in this claim (without the shared certified constants)
    worst_detail: str = ""
    messages: list = field(default_factory=list)


@dataclass
class Timing:
    """Wall time of the whole run and CPU time summed over the workers (seconds)."""

    wall: float = 0.0
    cpu: float = 0.0
    certified: float = 0.0  # CPU seconds of the certified constants (part of cpu)
    per_system: list = field(default_factory=list)  # (index, d, cpu seconds, of it certified constants)
    per_claim: dict = field(default_factory=dict)  # {claim module: [cpu seconds per system]}
    clock_stops: list = field(default_factory=list)  # (index, constant): stopped by the wall-clock safety net


def evaluate_system(spec, mode: str, seed: int, keys: tuple[str, ...]):
    """All claims ``keys`` on one system: {key: ("ok", [(status, ratio, name, measured, bound, kind, detail)],
    cpu seconds) or ("error", message, cpu seconds)}, the CPU seconds spent in all and those of the
    certified constants (computed first, shared by the claims), and the constants the wall-clock safety
    net stopped (normally none)."""
    from threadpoolctl import threadpool_limits

    t0 = time.process_time()
    claims = load_claims()
    ctx = Context(spec.system, mode=mode, seed=seed + spec.index, large=spec.large)
    out = {}
    with np.errstate(all="ignore"), threadpool_limits(limits=1):  # the same BLAS reductions in any worker
        for key in keys:
            cl = claims[key]
            if spec.large and not cl.large and ctx.constants is None:  # no certified constants there
                out[key] = ("ok", [], 0.0)
                continue
            t, shared = time.process_time(), ctx.certified_seconds
            try:
                checks = [c for c in cl.check(ctx) if c.applicable]
            except CLAIM_ERRORS as exc:
                out[key] = ("error", f"{type(exc).__name__}: {exc}",
                            time.process_time() - t - (ctx.certified_seconds - shared))
                continue
            out[key] = ("ok", [(c.status, c.ratio, c.name, c.measured, c.bound, c.kind, c.detail) for c in checks],
                        time.process_time() - t - (ctx.certified_seconds - shared))
    return out, time.process_time() - t0, ctx.certified_seconds, ctx.stopped_by_the_clock()


def run_checks(mode: str = "quick", seed: int = 0, modules=None, verbose: bool = False, jobs: int = 1,
               timing: Timing | None = None) -> list[ClaimRow]:
    """Evaluate each claim on each system of the family; one :class:`ClaimRow` per claim.

    ``modules`` restricts to some claims (their module names); ``jobs`` > 1 runs the systems in
    parallel (joblib, processes); ``timing`` (a :class:`Timing`) receives wall and CPU seconds.
    """
    claims = load_claims()
    keys = tuple(claims if modules is None else modules)
    unknown = [k for k in keys if k not in claims]
    if unknown:
        raise ValueError(f"unknown claim module(s) {unknown}; known: {sorted(claims)}")
    specs = family(mode, seed)
    t0 = time.perf_counter()
    if jobs == 1:
        outcomes = [evaluate_system(s, mode, seed, keys) for s in specs]
    else:
        from joblib import Parallel, delayed

        # the large systems first, so that no worker is left with one at the end
        order = sorted(range(len(specs)), key=lambda i: (not specs[i].large, -specs[i].system.dim, i))
        done = Parallel(n_jobs=jobs, backend="loky")(delayed(evaluate_system)(specs[i], mode, seed, keys) for i in order)
        outcomes = [None] * len(specs)
        for i, res in zip(order, done):
            outcomes[i] = res
    if timing is not None:
        timing.wall = time.perf_counter() - t0
        timing.cpu = float(sum(o[1] for o in outcomes))
        timing.certified = float(sum(o[2] for o in outcomes))
        timing.per_system = [(s.index, s.system.dim, o[1], o[2]) for s, o in zip(specs, outcomes)]
        timing.per_claim = {k: [o[0][k][2] for o in outcomes] for k in keys}
        timing.clock_stops = [(s.index, k) for s, o in zip(specs, outcomes) for k in o[3]]
    rows = [ClaimRow(claims[k].title, k) for k in keys]
    for spec, (result, *_) in zip(specs, outcomes):
        for key, row in zip(keys, rows):
            kind, payload, seconds = result[key]
            row.seconds += seconds
            if kind == "error":
                row.errors += 1
                row.messages.append(f"system {spec.index}: {payload}")
                continue
            if not payload:
                continue
            row.systems += 1
            row.checks += len(payload)
            for status, ratio, name, measured, bound, kind_, detail in payload:
                if status == "fails":
                    row.violations += 1
                    row.messages.append(f"system {spec.index} ({spec.system}): {name}: measured {measured:.6g} vs "
                                        f"bound {bound:.6g} ({kind_}) {detail}")
                elif status == "undefined":
                    row.undefined += 1
                    row.messages.append(f"system {spec.index}: {name}: bound undefined ({detail})")
                if math.isfinite(ratio) and ratio > row.worst_ratio:
                    row.worst_ratio, row.worst_detail = ratio, detail
        if verbose:
            print(f"  system {spec.index + 1}: {spec.system}")
    return rows


def broken(rows: list[ClaimRow]) -> list[ClaimRow]:
    """Claims that raised on every system they were tried on (and so checked nothing)."""
    return [r for r in rows if r.errors and not r.systems]


def frame(rows: list[ClaimRow]):
    """The table as a pandas DataFrame, one row per claim."""
    import pandas as pd

    return pd.DataFrame({"claim": [r.claim for r in rows], "module": [r.module for r in rows],
                         "systems_tried": [r.systems for r in rows], "checks": [r.checks for r in rows],
                         "violations": [r.violations for r in rows], "undefined": [r.undefined for r in rows],
                         "worst_ratio": [float(r.worst_ratio) for r in rows], "errors": [r.errors for r in rows],
                         "cpu_seconds": [float(r.seconds) for r in rows]})


def format_table(rows: list[ClaimRow]) -> str:
    """The table printed by ``python -m theory_checks``."""
    from regretlab.summary import table

    shown = frame(rows).drop(columns="module").rename(columns={
        "systems_tried": "systems", "worst_ratio": "worst ratio", "cpu_seconds": "CPU s"})
    return table(shown, {"worst ratio": 4, "CPU s": 3})


def write_csv(rows: list[ClaimRow], path) -> None:
    """The table as CSV (one row per claim, without the CPU seconds), written atomically."""
    from regretlab.io import atomic_write_text

    table = frame(rows).drop(columns="cpu_seconds")
    atomic_write_text(path, table.to_csv(index=False, float_format="%.6g", na_rep="nan"))


def main(argv=None) -> int:
    """``python -m theory_checks``: 0 when every claim holds, 1 on a violation or a claim that only raised."""
    import argparse

    parser = argparse.ArgumentParser(prog="python -m theory_checks",
                                     description="Check the paper's claims (measured vs bound) on random linear systems.")
    group = parser.add_mutually_exclusive_group()
    group.add_argument("--quick", action="store_true", help="a small family (default; CI, < 60 s)")
    group.add_argument("--full", action="store_true", help="a larger family up to d = 6, plus d = 8, 12, 32 (minutes)")
    parser.add_argument("--csv", default="theory_checks.csv", metavar="FILE",
                        help="write the table as CSV (default theory_checks.csv)")
    parser.add_argument("--seed", type=int, default=0, help="seed of the family (default 0)")
    parser.add_argument("--jobs", "-j", type=int, default=min(2, os.cpu_count() or 1),
                        help="worker processes, one system each at a time (default 2)")
    parser.add_argument("--claims", nargs="+", metavar="MODULE", help="only these claims (module names)")
    parser.add_argument("--verbose", "-v", action="store_true", help="list the systems and every violation")
    args = parser.parse_args(argv)
    if args.jobs < 1:
        parser.error(f"--jobs must be ≥ 1, got {args.jobs}")
    mode = "full" if args.full else "quick"
    timing = Timing()
    try:
        rows = run_checks(mode, seed=args.seed, modules=args.claims, verbose=args.verbose, jobs=args.jobs,
                          timing=timing)
    except ValueError as exc:
        parser.error(str(exc))
    print(format_table(rows))
    write_csv(rows, args.csv)
    violations = sum(r.violations for r in rows)
    errors = sum(r.errors for r in rows)
    undefined = sum(r.undefined for r in rows)
    for r in rows:
        for msg in r.messages[: (None if args.verbose else 3)]:
            print(f"[{r.module}] {msg}")
    dead = broken(rows)
    for r in dead:
        print(f"[{r.module}] raised on every system it was tried on: nothing checked")
    for index, constant in timing.clock_stops:
        print(f"[certified] system {index}: {constant} was stopped by the wall-clock safety net, not by its work "
              "budget: the rows that use it depend on this machine's load")
    print(f"\n{mode} mode: {len(family(mode, args.seed))} systems, {violations} violation(s), {undefined} undefined "
          f"bound(s), {errors} error(s); {timing.wall:.1f} s wall, {timing.cpu:.1f} s CPU ({timing.certified:.1f} s "
          f"of it certified constants) in {args.jobs} worker(s); "
          f"{len(timing.clock_stops)} constant(s) stopped by the wall-clock safety net; "
          f"table written to {args.csv}")
    top = sorted(timing.per_system, key=lambda x: -x[2])[:5]
    print("most CPU: " + ", ".join(f"system {i} (d = {d}) {cpu:.1f} s ({cert:.1f} s certified)" for i, d, cpu, cert in top))
    return 1 if violations or dead else 0
