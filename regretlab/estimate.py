"""What a run will cost, estimated before it starts: an absurd size is refused with the estimate instead
of running out of memory or never finishing.

Memory: a run keeps one record per iteration (θ_n, θ*_n and nine numbers), and ``--json`` builds the
whole output object and its text; :data:`BYTES_PER_ITERATION` was measured with ``tracemalloc`` (peak, d = 1 …
48). Time: an iteration costs about two rollouts with exact solves (f_n, and f_{n−1} again when AOR
changed α) plus the algorithm's update (MIG: K projected gradient steps); :func:`iteration_seconds`
times those pieces once on the actual problem.
"""

from __future__ import annotations

import os
import time

import numpy as np

from ._validate import format_bytes
from .errors import RegretlabError, ResourceError

#: measured peak bytes per iteration, (constant, per entry of θ): the records, and with ``--json`` the output
BYTES_PER_ITERATION = {"records": (520, 32), "json": (2300, 150)}
#: share of the available memory a run may plan to use
MEMORY_SHARE = 0.8
#: fallback when the available memory cannot be read
DEFAULT_AVAILABLE = 8 * 1024 ** 3


def available_memory() -> int:
    """Bytes available to a new allocation (Linux ``MemAvailable``; elsewhere half the physical memory)."""
    try:
        with open("/proc/meminfo", encoding="ascii") as handle:
            for line in handle:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    try:
        return os.sysconf("SC_PHYS_PAGES") * os.sysconf("SC_PAGE_SIZE") // 2
    except (ValueError, OSError, AttributeError):
        return DEFAULT_AVAILABLE


def run_bytes(iterations: int, dim: int, json: bool = False, runs: int = 1) -> int:
    """Estimated peak memory of ``runs`` runs of N = ``iterations`` iterations with θ ∈ R^dim."""
    parts = ("records", "json") if json else ("records",)
    per = sum(BYTES_PER_ITERATION[k][0] + BYTES_PER_ITERATION[k][1] * int(dim) for k in parts)
    return int(runs) * int(iterations) * per


def iteration_seconds(problem, algorithm) -> float | None:
    """Seconds one iteration of ``algorithm`` on ``problem`` takes, timed on θ_1; ``None`` if f_1 fails.

    2 × (rollout + exact solve) + K × (projected gradient step), K = MIG's inner steps (1 otherwise), plus
    2 × (M sampled rollouts + solve) when the problem has ``sampling``;
    each piece is the fastest of a few repetitions after a warm-up, so the estimate is a lower one.
    """
    theta = np.asarray(problem.theta1, dtype=float)
    timings = []
    for _ in range(3):  # the first is a warm-up (imports, caches)
        start = time.perf_counter()
        try:
            loss = problem.loss_at(theta)
            loss.argmin(problem.theta_set)
        except (RegretlabError, FloatingPointError, ArithmeticError, np.linalg.LinAlgError):
            return None  # the run fails at its first iteration and reports why
        timings.append(time.perf_counter() - start)
    solve = min(timings[1:])
    sampling = getattr(problem, "sampling", None)
    if sampling is not None:  # a sampled run also draws M rollouts twice per iteration (f̂_n, and λ̂'s CRN pair)
        draws = []
        for seed in range(3):
            start = time.perf_counter()
            problem.sample_loss(theta, trajectories=sampling.trajectories, rng=seed).argmin(problem.theta_set)
            draws.append(time.perf_counter() - start)
        solve += min(draws[1:])
    inner = int(getattr(algorithm, "inner_steps", 1))
    repeats = 20
    start = time.perf_counter()
    for _ in range(repeats):
        problem.theta_set.project(theta - 1e-3 * loss.grad(theta))
    step = (time.perf_counter() - start) / repeats
    return 2 * solve + inner * step


def format_seconds(seconds: float) -> str:
    """A duration for a message: ``42 s``, ``3.5 min``, ``2.1 h``, ``3.2 days``, ``4e+04 years``."""
    for unit, size in (("years", 365.25 * 86400), ("days", 86400), ("h", 3600), ("min", 60)):
        if seconds >= size:
            return f"{seconds / size:.2g} {unit}"
    return f"{seconds:.2g} s"


def check_run_size(problem, algorithm, iterations: int, *, json: bool = False, runs: int = 1,
                   max_hours: float = 24.0, what: str = "--iterations") -> float | None:
    """Refuse (:class:`ResourceError`, with the estimate) ``runs`` runs that would not fit in memory or take
    longer than ``max_hours``; return the estimated seconds (``None`` if the first iteration fails)."""
    dim = int(problem.dim)
    need = run_bytes(iterations, dim, json=json, runs=runs)
    have = int(MEMORY_SHARE * available_memory())
    if need > have:
        raise ResourceError(
            f"{runs * iterations} iterations (d = {dim}{', with --json' if json else ''}) would keep about "
            f"{format_bytes(need)} of records, more than the {format_bytes(have)} of memory available; reduce {what}")
    per = iteration_seconds(problem, algorithm)
    if per is None:
        return None
    total = runs * iterations * per
    if total > max_hours * 3600:
        inner = getattr(algorithm, "inner_steps", None)
        detail = f" × K = {inner} inner steps" if inner and inner > 1 else ""
        raise ResourceError(
            f"{runs * iterations} iterations{detail} would take about {format_seconds(total)} "
            f"({format_seconds(per)} per iteration, measured), more than the limit of {max_hours:g} h; reduce {what}"
            f"{' or --K' if detail else ''}, or raise --max-hours")
    return total
