"""Run every claim module over the family of systems and tabulate the results."""

from __future__ import annotations

import csv
import importlib
import math
import time
from dataclasses import dataclass, field

import numpy as np

from regretlab.errors import RegretlabError

from . import CLAIM_MODULES
from ._common import Context, family


@dataclass
class ClaimRow:
    """One line of the table: a claim, how many systems it applied to, violations, worst ratio."""

    claim: str
    module: str
    systems: int = 0
    checks: int = 0
    violations: int = 0
    worst_ratio: float = 0.0
    errors: int = 0
    worst_detail: str = ""
    messages: list = field(default_factory=list)


def run_checks(mode: str = "quick", seed: int = 0, modules=CLAIM_MODULES, verbose: bool = False) -> list[ClaimRow]:
    """Evaluate each claim on each system of the family; returns one :class:`ClaimRow` per claim."""
    mods = [importlib.import_module(f"theory_checks.{name}") for name in modules]
    rows = [ClaimRow(m.CLAIM, name) for m, name in zip(mods, modules)]
    for i, system in enumerate(family(mode, seed)):
        ctx = Context(system, mode=mode, seed=seed + i)
        for mod, row in zip(mods, rows):
            try:
                checks = [c for c in mod.check(ctx) if c.applicable]
            except (RegretlabError, np.linalg.LinAlgError, FloatingPointError) as exc:
                row.errors += 1
                row.messages.append(f"system {i}: {type(exc).__name__}: {exc}")
                continue
            if not checks:
                continue
            row.systems += 1
            row.checks += len(checks)
            for c in checks:
                if not c.holds:
                    row.violations += 1
                    row.messages.append(f"system {i} ({system}): {c.name}: measured {c.measured:.6g} vs bound "
                                        f"{c.bound:.6g} ({c.kind}) {c.detail}")
                r = c.ratio
                if math.isfinite(r) and r > row.worst_ratio:
                    row.worst_ratio, row.worst_detail = r, c.detail
        if verbose:
            print(f"  system {i + 1}: {system}")
    return rows


def format_table(rows: list[ClaimRow]) -> str:
    w = max(len(r.claim) for r in rows)
    lines = [f"{'claim':<{w}}  {'systems':>7}  {'checks':>6}  {'violations':>10}  {'worst ratio':>11}  errors",
             "-" * (w + 52)]
    for r in rows:
        lines.append(f"{r.claim:<{w}}  {r.systems:>7}  {r.checks:>6}  {r.violations:>10}  {r.worst_ratio:>11.4g}  "
                     f"{r.errors:>6}")
    return "\n".join(lines)


def write_csv(rows: list[ClaimRow], path) -> None:
    with open(path, "w", newline="", encoding="utf-8") as fh:
        out = csv.writer(fh)
        out.writerow(["claim", "module", "systems_tried", "checks", "violations", "worst_ratio", "errors"])
        for r in rows:
            out.writerow([r.claim, r.module, r.systems, r.checks, r.violations, f"{r.worst_ratio:.6g}", r.errors])


def main(argv=None) -> int:
    import argparse

    parser = argparse.ArgumentParser(prog="python -m theory_checks",
                                     description="Check the paper's claims (measured vs bound) on random linear systems.")
    group = parser.add_mutually_exclusive_group()
    group.add_argument("--quick", action="store_true", help="a small family (default; CI, < 60 s)")
    group.add_argument("--full", action="store_true", help="a larger family up to d = 6 (minutes)")
    parser.add_argument("--csv", default="theory_checks.csv", metavar="FILE",
                        help="write the table as CSV (default theory_checks.csv)")
    parser.add_argument("--seed", type=int, default=0, help="seed of the family (default 0)")
    parser.add_argument("--verbose", "-v", action="store_true", help="list the systems and every violation")
    args = parser.parse_args(argv)
    mode = "full" if args.full else "quick"
    t0 = time.perf_counter()
    rows = run_checks(mode, seed=args.seed, verbose=args.verbose)
    print(format_table(rows))
    write_csv(rows, args.csv)
    violations = sum(r.violations for r in rows)
    errors = sum(r.errors for r in rows)
    for r in rows:
        for msg in r.messages[: (None if args.verbose else 3)]:
            print(f"[{r.module}] {msg}")
    print(f"\n{mode} mode: {len(family(mode, args.seed))} systems, {violations} violation(s), {errors} error(s), "
          f"{time.perf_counter() - t0:.1f} s; table written to {args.csv}")
    return 1 if violations else 0
