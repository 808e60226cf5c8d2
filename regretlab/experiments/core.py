"""One run of Section 10 as data: a :class:`RunSpec`, its execution, its directory, and parallel execution.

A run is fully described by a :class:`RunSpec` (environment, force, initial condition, algorithm,
step size, α̂_1, AOR options, iterations, T). :func:`compute_run` builds the problem *inside* the
process that runs it (a worker builds its own env from the spec, nothing unpicklable travels), runs it
and returns a JSON-ready payload; :func:`save_run` writes the payload into the run's directory:

    RUN_DIR/config.json      the spec
    RUN_DIR/result.json      every per-iteration array (exact floats), totals, per-iteration metrics
    RUN_DIR/records.parquet  one row per iteration (θ_n, θ*_n, f_n(θ_n), regret, α_n, λ̂_n, metrics…)
    RUN_DIR/summary.json     written last: its presence marks the run complete

Every file is written atomically, so an interrupted experiment resumes by skipping each run whose
``summary.json`` exists (:func:`execute`). Runs execute sequentially, on joblib workers (``jobs``) or
on a Dask cluster (``scheduler``: an address such as ``tcp://127.0.0.1:8786`` or a ``Client``) — the
same function either way, and the same files come out.
"""

from __future__ import annotations

import json
import time
from dataclasses import asdict, dataclass, field, fields
from pathlib import Path
from typing import Any, Iterable

import numpy as np

from ..io import atomic_write_json
from .envs import CARTPOLE_RESET, HORIZON, EnvFactory

ALGORITHM_NAMES = ("dagger", "ig", "mig")
#: per-setting metric logged each iteration and whether lower is better
METRICS = {"cartpole": ("angle_sum", "lower"), "walker": ("distance", "higher"), "hopper": ("distance", "higher")}


# -- per-rollout metrics (module level: picklable) ---------------------------------------------------
def cartpole_metrics(env, rollout) -> dict:
    """Angular deviation Σ_t |θ_pole| (the env's reward is −|θ_pole|)."""
    return {"angle_sum": -rollout.total_reward}


def locomotion_metrics(env, rollout) -> dict:
    """Distance travelled x_T − x_0 of the torso."""
    x_end = rollout.infos[-1]["x_position"] if rollout.infos else rollout.first_info["x_position"]
    return {"distance": float(x_end - rollout.first_info["x_position"])}


@dataclass(frozen=True)
class RunSpec:
    """Everything that determines one run (and so its directory's contents)."""

    name: str
    env: str = "cartpole"
    force_mag: float = 2.0
    algorithm: str = "dagger"
    iterations: int = 100
    alpha1: float = 0.1
    eta: float | None = None
    K: int = 20
    divide_eta_by_K: bool = False
    aor: dict | None = None
    horizon: int = HORIZON
    initial_angle: float | None = None
    state_seed: int | None = None
    tags: dict = field(default_factory=dict)

    def __post_init__(self):
        if self.env not in METRICS:
            raise ValueError(f"env must be one of {sorted(METRICS)}, got {self.env!r}")
        if self.algorithm not in ALGORITHM_NAMES:
            raise ValueError(f"algorithm must be one of {ALGORITHM_NAMES}, got {self.algorithm!r}")
        if self.algorithm != "dagger" and self.eta is None:
            raise ValueError(f"{self.algorithm} needs a step size eta")

    def to_dict(self) -> dict:
        """The spec as a JSON-ready dict (what ``config.json`` holds)."""
        return asdict(self)

    @classmethod
    def from_dict(cls, doc: dict) -> "RunSpec":
        """The spec from :meth:`to_dict`'s output; unknown keys are refused."""
        names = {f.name for f in fields(cls)}
        unknown = set(doc) - names
        if unknown:
            raise ValueError(f"unknown RunSpec keys {sorted(unknown)}")
        return cls(**doc)

    # -- building the pieces ----------------------------------------------------------------------
    def env_factory(self) -> EnvFactory:
        """The picklable env factory of the spec (force, initial angle or seeded initial state)."""
        if self.env == "cartpole":
            state = np.array(CARTPOLE_RESET, dtype=float)
            if self.state_seed is not None:  # a random reset U(−0.05, 0.05)^4, as in training
                state = np.random.default_rng(self.state_seed).uniform(-0.05, 0.05, size=4)
            kwargs = {"force_mag": float(self.force_mag), "initial_state": tuple(float(v) for v in state)}
            if self.initial_angle is not None:
                kwargs["initial_angle"] = float(self.initial_angle)
            return EnvFactory("cartpole", **kwargs)
        return EnvFactory(self.env, force_mag=float(self.force_mag))

    def algorithm_object(self):
        """DAgger, IG or MIG with the spec's step size and K."""
        from ..algorithms import DAgger, ImitationGradient, MultipleImitationGradient

        if self.algorithm == "dagger":
            return DAgger()
        if self.algorithm == "ig":
            return ImitationGradient(self.eta)
        return MultipleImitationGradient(self.eta, K=self.K, divide_eta_by_K=self.divide_eta_by_K)

    def aor_object(self):
        """The :class:`~regretlab.algorithms.AOR` of the spec, or ``None`` without AOR."""
        if self.aor is None:
            return None
        from ..algorithms import AOR

        kwargs = dict(self.aor)
        for key in ("gate", "eta_follows_alpha"):
            if kwargs.get(key) is not None:
                kwargs[key] = tuple(kwargs[key])
        return AOR(**kwargs)


_SUPERVISORS: dict[str, Any] = {}


def supervisor_for(env: str):
    """The shipped supervisor of a setting (loaded once per process)."""
    from .supervisors import load_supervisor

    if env not in _SUPERVISORS:
        _SUPERVISORS[env] = load_supervisor(env)
    return _SUPERVISORS[env]


def build_problem(spec: RunSpec):
    """The :class:`~regretlab.problems.gym.GymProblem` of a spec."""
    from ..problems.gym import GymProblem

    cart = spec.env == "cartpole"
    return GymProblem(spec.env_factory(), supervisor_for(spec.env), spec.horizon, alpha=spec.alpha1,
                      policy="sign" if cart else "linear", seed=0,
                      metrics=cartpole_metrics if cart else locomotion_metrics)


_SUPERVISOR_METRICS: dict[tuple, dict] = {}


def supervisor_metric(spec: RunSpec, problem) -> dict:
    """The supervisor's own metrics on the spec's env (one rollout, cached per env and T)."""
    key = (repr(spec.env_factory()), spec.horizon)
    if key not in _SUPERVISOR_METRICS:
        _SUPERVISOR_METRICS[key] = problem.supervisor_rollout().metrics
    return dict(_SUPERVISOR_METRICS[key])


def _finite(x):
    x = float(x)
    return x if np.isfinite(x) else None


def summarize(spec: RunSpec, result, supervisor: dict, window: int | None = None) -> dict:
    """Scalar summary of a run: regrets, λ̂, final α, the task metric and its chattering."""
    metric, _ = METRICS[spec.env]
    values = np.asarray(result.extras.get(metric, []), dtype=float)
    N = result.iterations
    w = window or max(1, min(50, N // 2))
    tail = values[-w:] if values.size else values
    lam = result.lambda_hats[np.isfinite(result.lambda_hats)]
    sup = float(supervisor[metric])
    out = {
        "name": spec.name, "env": spec.env, "force_mag": spec.force_mag, "algorithm": spec.algorithm,
        "aor": spec.aor is not None, "initial_angle": spec.initial_angle, "state_seed": spec.state_seed,
        "iterations": N, "completed": bool(result.completed),
        "dynamic_regret": result.dynamic_regret, "average_dynamic_regret": result.average_dynamic_regret,
        "static_regret": result.static_regret, "path_variation": result.path_variation,
        "regret_last10_mean": _finite(np.mean(result.regrets[-10:])),
        "regret_first10_mean": _finite(np.mean(result.regrets[:10])),
        "alpha_final": float(result.alphas[-1]),
        "lambda_hat_mean": _finite(np.mean(lam)) if lam.size else None,
        "lambda_hat_median": _finite(np.median(lam)) if lam.size else None,
        "lambda_hat_samples": int(lam.size),
        "metric": metric, "supervisor_metric": sup,
        "metric_final": _finite(values[-1]) if values.size else None,
        "metric_tail_mean": _finite(np.mean(tail)) if tail.size else None,
        "metric_tail_chatter": _finite(np.mean(np.abs(np.diff(tail)))) if tail.size > 1 else None,
        "tail_window": int(w),
        **{f"tag_{k}": v for k, v in spec.tags.items()},
    }
    if metric == "distance" and sup != 0:
        out["fraction_final"] = _finite(values[-1] / sup) if values.size else None
        out["fraction_tail_mean"] = _finite(np.mean(tail) / sup) if tail.size else None
    return out


def compute_run(spec_doc: dict, progress: bool = False) -> dict:
    """Run one spec (a dict, so it travels to any worker) and return a JSON-ready payload."""
    from ..errors import RunAborted
    from ..runner import run

    spec = RunSpec.from_dict(spec_doc)
    start = time.perf_counter()
    problem = build_problem(spec)
    sup = supervisor_metric(spec, problem)
    problem.rollout_seconds = problem.label_seconds = 0.0
    t0 = time.perf_counter()
    error = None
    try:
        with np.errstate(over="ignore", invalid="ignore"):  # a diverging run is caught and reported below
            result = run(problem, spec.algorithm_object(), spec.iterations, aor=spec.aor_object(), progress=progress)
    except RunAborted as exc:  # keep every completed iteration; the summary says it stopped
        result, error = exc.result, str(exc)
    run_seconds = time.perf_counter() - t0
    summary = summarize(spec, result, sup)
    summary["error"] = error
    timing = {"total_seconds": time.perf_counter() - start, "run_seconds": run_seconds,
              "rollout_seconds": problem.rollout_seconds, "label_seconds": problem.label_seconds,
              "analysis_seconds": run_seconds - problem.rollout_seconds - problem.label_seconds}
    summary["seconds"] = timing["total_seconds"]
    return {"config": spec.to_dict(), "result": result.to_dict(), "summary": summary, "timing": timing,
            "supervisor": sup}


# -- directories --------------------------------------------------------------------------------------
def run_dir(root, spec: RunSpec) -> Path:
    """ROOT/runs/NAME, the directory of one run."""
    return Path(root) / "runs" / spec.name


def is_complete(root, spec: RunSpec) -> bool:
    """Whether the run's ``summary.json`` (written last) exists: the run need not be redone."""
    return (run_dir(root, spec) / "summary.json").exists()


def save_run(root, payload: dict, table: str = "parquet") -> Path:
    """Write a payload into its run directory (config, result, records, then summary last)."""
    from ..results import RunResult

    spec = RunSpec.from_dict(payload["config"])
    d = run_dir(root, spec)
    atomic_write_json(d / "config.json", payload["config"])
    RunResult.from_dict(payload["result"]).save(d, table=table)
    atomic_write_json(d / "timing.json", payload["timing"])
    atomic_write_json(d / "summary.json", payload["summary"])
    return d


def load_summary(root, spec: RunSpec) -> dict:
    """The saved ``summary.json`` of a run."""
    return json.loads((run_dir(root, spec) / "summary.json").read_text(encoding="utf-8"))


def load_result(root, spec: RunSpec):
    """The saved :class:`~regretlab.results.RunResult` of a run (from JSON, no pickle)."""
    from ..results import RunResult

    return RunResult.load(run_dir(root, spec))


def load_timing(root, spec: RunSpec) -> dict:
    """The saved ``timing.json`` of a run (rollout, labelling and analysis seconds)."""
    return json.loads((run_dir(root, spec) / "timing.json").read_text(encoding="utf-8"))


# -- execution ------------------------------------------------------------------------------------------
def _connect(scheduler):
    from distributed import Client

    if isinstance(scheduler, Client):
        return scheduler, False
    return Client(scheduler), True


def execute(specs: Iterable[RunSpec], root, *, jobs: int = 1, scheduler=None, progress: bool = True,
            table: str = "parquet") -> list[dict]:
    """Run every spec not yet complete under ``root`` and return all summaries in spec order.

    ``jobs`` > 1 (or −1 for all cores) runs them on joblib's process pool; ``scheduler`` (a Dask
    address or ``distributed.Client``) on a Dask cluster. Each finished run is saved as soon as it
    arrives, so an interruption loses at most the runs in flight.
    """
    specs = list(specs)
    names = [s.name for s in specs]
    if len(set(names)) != len(names):
        raise ValueError("run names must be unique within an experiment")
    pending = [s for s in specs if not is_complete(root, s)]
    bar = None
    if progress and pending:
        from tqdm.auto import tqdm

        bar = tqdm(total=len(specs), initial=len(specs) - len(pending), desc=Path(root).name, unit="run")

    def done(payload):
        save_run(root, payload, table)
        if bar is not None:
            bar.update(1)

    try:
        if scheduler is not None and pending:
            from distributed import as_completed

            client, owned = _connect(scheduler)
            try:
                futures = [client.submit(compute_run, s.to_dict(), key=f"regretlab-{Path(root).name}-{s.name}-{id(s)}",
                                         pure=False) for s in pending]
                for fut in as_completed(futures):
                    done(fut.result())
            finally:
                if owned:
                    client.close()
        elif jobs != 1 and len(pending) > 1:
            from joblib import Parallel, delayed

            for payload in Parallel(n_jobs=jobs, return_as="generator_unordered")(
                    delayed(compute_run)(s.to_dict()) for s in pending):
                done(payload)
        else:
            for s in pending:
                done(compute_run(s.to_dict(), progress=progress))
    finally:
        if bar is not None:
            bar.close()
    return [load_summary(root, s) for s in specs]
