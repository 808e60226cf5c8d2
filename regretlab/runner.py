"""Running an on-policy algorithm (Algorithms 1–3, optionally wrapped by AOR, Algorithm 4).

For n = 1..N: roll out θ_n to observe f_n = f_{θ_n} (with the current α̂_n), solve θ*_n = argmin_Θ f_n
exactly, record the instantaneous regret and the estimates λ̂_n, β̂_n, then (for n < N) take the
algorithm's Update and AOR's Estimate/Tune. N iterations = N policies θ_1..θ_N rolled out.

With sampling (:mod:`regretlab.sampled`) the learner observes f̂_n from M sampled rollouts instead; the
records describe what it saw, and the exact expected f_n(θ_n), argmin_Θ f_n and regret are recorded
beside them (the ``expected_*`` fields of :data:`regretlab.results.FIELDS`).

A run can be checkpointed after each iteration and continued from the checkpoint bit for bit
(:mod:`regretlab.checkpoint`; ``checkpoint=`` and ``resume_from=`` of :func:`run`).
"""

from __future__ import annotations

import math
import numbers
from pathlib import Path
from typing import Callable, NamedTuple

import numpy as np

from ._validate import as_count, as_finite_array
from .algorithms.aor import AOR, AORState
from .algorithms.base import OnPolicyAlgorithm, make_algorithm
from .checkpoint import Checkpoint, RunState, load_checkpoint, loss_from_state, loss_to_state
from .errors import InputError, RegretlabError, RunAborted
from .losses.base import Certificate, Solution
from .regret import DEFAULT_STEP_TOL, beta_hat, lambda_hat, static_regret, step_is_informative
from .results import FIELD, FIELDS, RunResult
from .sampled import DEFAULT_LAMBDA_ESTIMATE, Observed, Sampler, resolve_sampling

#: which θ*_{n−1} λ̂_n compares with θ*_n after AOR changed α (see :func:`run`)
LAMBDA_REFERENCES = ("resolve", "stored")

#: what a problem must have (the :class:`~regretlab.problems.Problem` protocol)
PROBLEM_MEMBERS = ("dim", "theta_set", "alpha", "theta1", "loss_at")


class _Iteration(NamedTuple):
    """What iteration n leaves for the Update that follows it and for λ̂_{n+1}, β̂_{n+1}."""

    theta: np.ndarray
    loss: object
    solution: Solution
    residual: float
    value: float
    alpha: float
    eta: float | None
    lam: float | None
    seen: Observed | None  # what a sampled run observed (None for exact losses)


def run(problem, algorithm: OnPolicyAlgorithm | str, iterations: int, *, theta1=None, aor: AOR | None = None,
        progress: bool = False, callback: Callable | None = None, step_tol: float = DEFAULT_STEP_TOL,
        lambda_reference: str = "resolve", sampling=None, lambda_estimate: str = DEFAULT_LAMBDA_ESTIMATE,
        checkpoint=None, resume_from=None) -> RunResult:
    """Run ``algorithm`` on ``problem`` for N = ``iterations`` rollouts and return a :class:`RunResult`.

    Parameters
    ----------
    problem : Problem
        The system (:class:`~regretlab.problems.Problem`: ``dim``, ``theta_set``, ``alpha``, ``theta1``,
        ``loss_at``), e.g. a :class:`~regretlab.problems.LinearSystem`.
    algorithm : OnPolicyAlgorithm or str
        DAgger, IG, MIG … (:mod:`regretlab.algorithms`), or the registry name of one that needs no
        parameter (``"dagger"``; :func:`~regretlab.algorithms.make_algorithm` builds the others).
    iterations : int
        N ≥ 1, the number of policies rolled out.
    theta1 : array_like, optional
        θ_1 (default the problem's), a flat vector of length d in Θ.
    aor : AOR, optional
        Wrap the algorithm in Adaptive On-Policy Regularization (Algorithm 4).
    progress : bool
        Show a progress bar.
    callback : callable, optional
        ``callback(record_dict)`` after each iteration (``n`` and the record's fields).
    step_tol : float
        λ̂ and β̂ are skipped on steps ‖θ_n − θ_{n−1}‖ below ``step_tol``·max(1, ‖θ_n‖).
    lambda_reference : {"resolve", "stored"}
        Which θ*_{n−1} enters λ̂_n once AOR has changed α: ``"resolve"`` (default) re-solves f_{n−1} at the
        current α̂_n, so both minimizers are of losses with the same weight; ``"stored"`` takes θ*_{n−1} as
        it was solved, at α̂_{n−1} (the authors' code). β̂_n compares the gradients of f_{n−1} and f_n at the
        current α̂_n either way.
    sampling : Sampling, dict, None or False
        Make the learner see f̂_n from M sampled rollouts (:mod:`regretlab.sampled`); default the problem's own
        ``sampling``, ``False`` for exact losses.
    lambda_estimate : {"crn", "plain", "split", "floor"}
        How a sampled run estimates λ̂ (:mod:`regretlab.sampled`).
    checkpoint : str, Path or Checkpoint, optional
        Keep the run's state in this file (a :class:`~regretlab.checkpoint.Checkpoint`, written atomically
        after the first iteration, then every few seconds, and when the run ends however it ends).
    resume_from : str, Path or RunState, optional
        Continue the run saved in this checkpoint (its file or :func:`~regretlab.checkpoint.load_checkpoint`'s
        state): the result holds every iteration, bit-identical to an uninterrupted run. :class:`InputError`
        if the saved run differs (algorithm, AOR, problem, θ_1, sampling, options: named in the message) or
        already has more than ``iterations`` iterations.

    Returns
    -------
    RunResult
        If a rollout or a solve fails, :class:`RunAborted` is raised instead, carrying every completed iteration.
    """
    algorithm = _check_arguments(problem, algorithm, aor, callback, step_tol, lambda_reference)
    iterations = as_count(iterations, "iterations")
    theta_set = problem.theta_set
    theta = _first_policy(problem, theta1)
    sampling = resolve_sampling(problem, sampling)
    if sampling is not None and lambda_reference != "resolve":
        raise InputError("lambda_reference='stored' applies to exact losses; a sampled run estimates λ̂ with "
                         f"lambda_estimate (got {lambda_estimate!r})")
    sampler = Sampler(problem, sampling, theta_set, lambda_estimate) if sampling is not None else None
    config = run_config(problem, algorithm, theta1=theta, aor=aor, step_tol=step_tol, lambda_reference=lambda_reference,
                        sampling=sampling if sampling is not None else False, lambda_estimate=lambda_estimate)
    writer = _writer(checkpoint)
    state = algorithm.init_state()
    if writer is not None:
        algorithm.state_to_dict(state)  # refuses, before any work, a state that cannot be saved
    tuner = aor.start(problem.alpha) if aor is not None else None
    alpha = tuner.alpha if tuner is not None else float(problem.alpha)

    log: dict[str, list] = {f.name: [] for f in FIELDS if not f.optional}
    extras: dict[str, list] = {}
    rows: list[dict] = []  # the records, JSON-ready, for the checkpoint
    total = None
    last: _Iteration | None = None  # iteration n − 1
    if resume_from is not None:
        saved = _resumable(resume_from, config, iterations)
        log, extras, rows = _records(saved)
        total = loss_from_state(saved.state["total"])
        state = algorithm.state_from_dict(saved.state["algorithm"])
        if tuner is not None:
            tuner = AORState.from_dict(aor, saved.state["aor"])
        if saved.state.get("problem") is not None:
            problem.state_from_dict(saved.state["problem"])
        last = _last_iteration(saved, sampler is not None)
        theta, alpha = last.theta, last.alpha
    start = len(log["loss"])

    bar = None
    if progress:
        from tqdm.auto import tqdm

        bar = tqdm(total=iterations, initial=start, desc=algorithm.name + ("+aor" if aor else ""), unit="it",
                   leave=False)

    def result(completed: bool) -> RunResult:
        static = static_regret(log["loss"], total, theta_set) if total is not None else 0.0
        arrays = dict(log)
        for f in FIELDS:  # N × d, also when no iteration completed (N = 0)
            if f.shape == "vector" and f.name in arrays:
                arrays[f.name] = np.asarray(log[f.name], dtype=float).reshape(len(log[f.name]), problem.dim)
        return RunResult(algorithm=algorithm.params(), aor=aor.params() if aor else None,
                         problem=_describe(problem), arrays=arrays, static_regret=static, completed=completed,
                         extras=extras, sampling=sampler.params() if sampler is not None else None)

    def advance(n: int, done: _Iteration):
        """Update(θ_n, α̂_n) → θ_{n+1}, then AOR's Estimate/Tune → α̂_{n+1}."""
        new_theta = algorithm.update(state, done.theta, done.loss, theta_set, done.eta, done.alpha)
        new_alpha = done.alpha
        if tuner is not None:
            ratio = done.solution.value / done.value if done.value > 0 else None
            new_alpha = tuner.observe(n, done.lam, ratio)
        return new_theta, new_alpha

    n = start
    try:
        if last is not None and start < iterations:  # resumed: the Update that followed the saved iteration
            theta, alpha = advance(start, last)
        for n in range(start + 1, iterations + 1):
            seen = None
            if sampler is None:
                loss = problem.loss_at(theta, alpha)
                solution = loss.argmin(theta_set)
            else:
                seen = sampler.observe(n, theta, alpha, last.theta if last is not None else None)
                loss, solution = seen.loss, seen.solution
            value = loss.value(theta)
            regret = loss.excess(theta, solution)
            certificate = solution.certificate
            if not (np.isfinite(value) and np.isfinite(regret)):
                raise FloatingPointError(f"f_n(θ_n) = {value} is not finite at θ_n = {theta.tolist()}")
            lam = bet = None
            if last is not None:
                if step_is_informative(last.theta, theta, step_tol, max(certificate.kkt_residual, last.residual)):
                    if sampler is not None:  # λ̂ under sampling noise (regretlab.sampled)
                        lam, bet = sampler.estimates(last.seen, seen)
                    else:
                        prev_loss, prev_solution = last.loss, last.solution
                        if prev_loss.alpha != loss.alpha:  # compare both losses at the same, current α
                            prev_loss = prev_loss.with_alpha(loss.alpha)
                            if lambda_reference == "resolve":
                                prev_solution = prev_loss.argmin(theta_set)
                        lam = lambda_hat(prev_solution.theta, solution.theta, last.theta, theta)
                        bet = beta_hat(prev_loss.grad(theta), loss.grad(theta), last.theta, theta)
            configured = getattr(algorithm, "eta", None)
            eta = tuner.step_size(configured) if tuner is not None else configured

            record = {"theta": theta, "theta_star": solution.theta, "loss": value, "loss_star": solution.value,
                      "regret": regret, "alpha": alpha, "eta": eta, "lambda_hat": lam, "beta_hat": bet,
                      "kkt_residual": certificate.kkt_residual, "method": certificate.method}
            if sampler is not None:  # the truth beside what the learner saw: f_n = E J_τ, exactly
                exact = problem.loss_at(theta, alpha)
                exact_solution = exact.argmin(theta_set)
                exact_value = exact.value(theta)
                record.update(expected_loss=exact_value, expected_theta_star=exact_solution.theta,
                              expected_regret=exact.excess(theta, exact_solution), loss_error=value - exact_value,
                              estimation_error=float(np.linalg.norm(solution.theta - exact_solution.theta)))
            for name, val in record.items():
                log.setdefault(name, []).append(val)
            for key, val in getattr(problem, "last_rollout_metrics", {}).items():
                extras.setdefault(key, []).append(val)
            # static regret uses each f_n with the α_n it was formed with
            total = loss if total is None else total + loss
            last = _Iteration(theta, loss, solution, certificate.kkt_residual, value, alpha, eta, lam, seen)
            if writer is not None:
                rows.append({"n": n, **{k: v.tolist() if isinstance(v, np.ndarray) else v for k, v in record.items()}})
                writer.offer(RunState(config, iterations, rows, extras, _saved_state(problem, algorithm, state, tuner,
                                                                                    last, total), n))
            if callback is not None:
                callback({"n": n, **record})
            if bar is not None:
                bar.update(1)
            if n == iterations:
                break
            theta, alpha = advance(n, last)
    except (RegretlabError, FloatingPointError, np.linalg.LinAlgError) as exc:
        if hasattr(exc, "iteration") and getattr(exc, "iteration", None) is None:
            exc.iteration = n
        raise RunAborted(f"{algorithm.name} stopped at iteration {n} (θ_n = {np.asarray(theta).tolist()}): {exc}",
                         result(completed=False), exc) from exc
    finally:
        if bar is not None:
            bar.close()
        if writer is not None:
            writer.flush()  # the state after the last completed iteration, however the run ends
    return result(completed=True)


def run_config(problem, algorithm: OnPolicyAlgorithm, *, theta1=None, aor: AOR | None = None,
               step_tol: float = DEFAULT_STEP_TOL, lambda_reference: str = "resolve", sampling=None,
               lambda_estimate: str = DEFAULT_LAMBDA_ESTIMATE) -> dict:
    """What determines the records of ``run`` with these arguments, JSON-ready: a checkpoint is resumed only
    by a run with the same (``sampling`` as for :func:`run`: ``None`` = the problem's own)."""
    sampling = resolve_sampling(problem, sampling)
    return {"algorithm": algorithm.params(), "aor": aor.params() if aor is not None else None,
            "problem": _describe(problem),
            "theta1": np.asarray(problem.theta1 if theta1 is None else theta1, dtype=float).tolist(),
            "step_tol": float(step_tol), "lambda_reference": lambda_reference,
            "sampling": None if sampling is None else {**sampling.to_dict(), "lambda_estimate": lambda_estimate}}


# -- arguments -----------------------------------------------------------------------------------------
def _what(value) -> str:
    text = repr(value)
    return f"{text if len(text) <= 60 else text[:57] + '...'} ({type(value).__name__})"


def _check_arguments(problem, algorithm, aor, callback, step_tol, lambda_reference) -> OnPolicyAlgorithm:
    """Refuse, naming the parameter and what it must be, arguments of the wrong type; returns the algorithm."""
    missing = [name for name in PROBLEM_MEMBERS if not hasattr(problem, name)]
    if missing or not callable(getattr(problem, "loss_at", None)):
        raise InputError(f"problem must be a Problem ({', '.join(PROBLEM_MEMBERS[:-1])} and loss_at(theta_gen, alpha): "
                         f"e.g. a LinearSystem, or load_system('system.toml')), got {_what(problem)}"
                         + (f", which has no {', '.join(missing)}" if missing else ""))
    if isinstance(algorithm, str):
        algorithm = make_algorithm(algorithm)
    elif not isinstance(algorithm, OnPolicyAlgorithm):
        from .algorithms import ALGORITHMS

        raise InputError(f"algorithm must be an OnPolicyAlgorithm (e.g. DAgger(), ImitationGradient(eta)) or the name "
                         f"of one ({', '.join(ALGORITHMS)}), got {_what(algorithm)}")
    if aor is not None and not isinstance(aor, AOR):
        raise InputError(f"aor must be an AOR (regretlab.algorithms.AOR, e.g. AOR()) or None, got {_what(aor)}")
    if callback is not None and not callable(callback):
        raise InputError(f"callback must be a callable callback(record) or None, got {_what(callback)}")
    if isinstance(step_tol, bool) or not isinstance(step_tol, numbers.Real) or not (math.isfinite(step_tol)
                                                                                    and step_tol >= 0):
        raise InputError(f"step_tol must be a finite number ≥ 0, got {_what(step_tol)}")
    if lambda_reference not in LAMBDA_REFERENCES:
        raise InputError(f"lambda_reference must be one of {LAMBDA_REFERENCES}, got {lambda_reference!r}")
    return algorithm


def _first_policy(problem, theta1) -> np.ndarray:
    """θ_1: the problem's or ``theta1``, a flat vector of length d in Θ."""
    theta = as_finite_array(problem.theta1 if theta1 is None else theta1, "theta1")
    if theta.shape != (problem.dim,):
        raise InputError(f"theta1 must be a flat vector of d = {problem.dim} numbers (the problem's dimension), "
                         f"got shape {theta.shape}")
    if not problem.theta_set.contains(theta):
        raise InputError(f"theta1 = {theta.tolist()} is outside Θ ({problem.theta_set.to_dict()})")
    return theta


def _describe(problem) -> dict | None:
    describe = getattr(problem, "to_dict", None)
    return describe() if callable(describe) else {"type": type(problem).__name__}


# -- checkpoints ---------------------------------------------------------------------------------------
def _writer(checkpoint) -> Checkpoint | None:
    if checkpoint is None or isinstance(checkpoint, Checkpoint):
        return checkpoint
    if isinstance(checkpoint, (str, Path)):
        return Checkpoint(checkpoint)
    raise InputError(f"checkpoint must be a file name or a regretlab.checkpoint.Checkpoint, got {_what(checkpoint)}")


def _saved_state(problem, algorithm, state, tuner, last: _Iteration, total) -> dict:
    """The ``state`` of a checkpoint after iteration n (:mod:`regretlab.checkpoint`)."""
    saved = {"last_loss": loss_to_state(last.loss), "total": loss_to_state(total),
             "algorithm": algorithm.state_to_dict(state), "aor": tuner.to_dict() if tuner is not None else None}
    if last.seen is not None:  # a sampled run: the half-sample losses of θ̂*_{n,A}, θ̂*_{n,B} (split, floor)
        parts = last.seen.parts
        saved["sampled_parts"] = None if parts is None else [loss_to_state(p) for p in parts]
    problem_state = getattr(problem, "state_to_dict", None)
    if callable(problem_state):  # a problem whose losses depend on more than (θ, α), e.g. a draw counter
        saved["problem"] = problem_state()
    return saved


def _resumable(resume_from, config: dict, iterations: int) -> RunState:
    """The saved state to continue, after checking that it is this run's (else :class:`InputError`)."""
    if isinstance(resume_from, RunState):
        saved = resume_from
    elif isinstance(resume_from, (str, Path)):
        saved = load_checkpoint(resume_from)
    else:
        raise InputError(f"resume_from must be a checkpoint file name or a RunState, got {_what(resume_from)}")
    differences = saved.differences(config)
    if differences:
        more = f" (and {len(differences) - 4} more)" if len(differences) > 4 else ""
        raise InputError(f"cannot resume from {saved.source}: it is a different run — {'; '.join(differences[:4])}"
                         f"{more}")
    if saved.iterations > iterations:
        raise InputError(f"cannot resume from {saved.source}: it already holds {saved.iterations} completed "
                         f"iterations, more than iterations = {iterations}")
    return saved


def _records(saved: RunState) -> tuple[dict, dict, list]:
    """The runner's log, extras and JSON rows rebuilt from a checkpoint's records (floats exact)."""
    log: dict[str, list] = {f.name: [] for f in FIELDS if not f.optional}
    for row in saved.records[:saved.iterations]:
        for name, value in row.items():
            if name == "n":
                continue
            if name not in FIELD:
                raise InputError(f"{saved.source} records an unknown field {name!r}")
            log.setdefault(name, []).append(np.array(value, dtype=float) if FIELD[name].shape == "vector" else value)
    for name, values in log.items():
        if len(values) != saved.iterations:
            raise InputError(f"{saved.source} is damaged: {len(values)} values of {name!r} for {saved.iterations} "
                             "iterations")
    extras = {k: list(v[:saved.iterations]) for k, v in saved.extras.items()}
    return log, extras, list(saved.records[:saved.iterations])


def _last_iteration(saved: RunState, sampled: bool) -> _Iteration:
    """Iteration n from its record and its saved loss f_n (and, sampled, what it observed)."""
    row, loss = saved.records[saved.iterations - 1], loss_from_state(saved.state["last_loss"])
    theta = np.array(row["theta"], dtype=float)
    solution = Solution(np.array(row["theta_star"], dtype=float), row["loss_star"],
                        Certificate(row["kkt_residual"], row["method"]))
    seen = None
    if sampled:
        parts = saved.state.get("sampled_parts")
        seen = Observed(row["n"], theta, loss, solution, None if parts is None else [loss_from_state(p) for p in parts])
    return _Iteration(theta, loss, solution, row["kkt_residual"], row["loss"], row["alpha"], row["eta"],
                      row["lambda_hat"], seen)
