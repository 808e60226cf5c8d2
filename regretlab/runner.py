"""Running an on-policy algorithm (Algorithms 1–3, optionally wrapped by AOR, Algorithm 4).

For n = 1..N: roll out θ_n to observe f_n = f_{θ_n} (with the current α̂_n), solve θ*_n = argmin_Θ f_n
exactly, record the instantaneous regret and the estimates λ̂_n, β̂_n, then (for n < N) take the
algorithm's Update and AOR's Estimate/Tune. N iterations = N policies θ_1..θ_N rolled out.

With sampling (:mod:`regretlab.sampled`) the learner observes f̂_n from M sampled rollouts instead; the
records describe what it saw, and the exact expected f_n(θ_n), argmin_Θ f_n and regret are recorded
beside them (the ``expected_*`` fields of :data:`regretlab.results.FIELDS`).
"""

from __future__ import annotations

import math
import numbers
from typing import Callable

import numpy as np

from ._validate import as_count, as_finite_array
from .algorithms.aor import AOR
from .algorithms.base import OnPolicyAlgorithm, make_algorithm
from .errors import InputError, RegretlabError, RunAborted
from .regret import DEFAULT_STEP_TOL, beta_hat, lambda_hat, static_regret, step_is_informative
from .results import FIELDS, RunResult
from .sampled import DEFAULT_LAMBDA_ESTIMATE, Sampler, resolve_sampling

#: which θ*_{n−1} λ̂_n compares with θ*_n after AOR changed α (see :func:`run`)
LAMBDA_REFERENCES = ("resolve", "stored")

#: what a problem must have (the :class:`~regretlab.problems.Problem` protocol)
PROBLEM_MEMBERS = ("dim", "theta_set", "alpha", "theta1", "loss_at")


def run(problem, algorithm: OnPolicyAlgorithm | str, iterations: int, *, theta1=None, aor: AOR | None = None,
        progress: bool = False, callback: Callable | None = None, step_tol: float = DEFAULT_STEP_TOL,
        lambda_reference: str = "resolve", sampling=None, lambda_estimate: str = DEFAULT_LAMBDA_ESTIMATE) -> RunResult:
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

    Returns
    -------
    RunResult
        If a rollout or a solve fails, :class:`RunAborted` is raised instead, carrying every completed iteration.
    """
    algorithm = _check_arguments(problem, algorithm, aor, callback, step_tol, lambda_reference)
    iterations = as_count(iterations, "iterations")
    theta_set = problem.theta_set
    theta = _first_policy(problem, theta1)
    tuner = aor.start(problem.alpha) if aor is not None else None
    alpha = tuner.alpha if tuner is not None else float(problem.alpha)
    state = algorithm.init_state()
    sampling = resolve_sampling(problem, sampling)
    if sampling is not None and lambda_reference != "resolve":
        raise InputError("lambda_reference='stored' applies to exact losses; a sampled run estimates λ̂ with "
                         f"lambda_estimate (got {lambda_estimate!r})")
    sampler = Sampler(problem, sampling, theta_set, lambda_estimate) if sampling is not None else None

    log: dict[str, list] = {f.name: [] for f in FIELDS if not f.optional}
    extras: dict[str, list] = {}
    total = None
    prev = None  # (θ, loss, solution, KKT residual) of iteration n − 1
    prev_seen = None  # what iteration n − 1 of a sampled run observed

    bar = None
    if progress:
        from tqdm.auto import tqdm

        bar = tqdm(total=iterations, desc=algorithm.name + ("+aor" if aor else ""), unit="it", leave=False)

    def result(completed: bool) -> RunResult:
        static = static_regret(log["loss"], total, theta_set) if total is not None else 0.0
        arrays = dict(log)
        for f in FIELDS:  # N × d, also when no iteration completed (N = 0)
            if f.shape == "vector" and f.name in arrays:
                arrays[f.name] = np.asarray(log[f.name], dtype=float).reshape(len(log[f.name]), problem.dim)
        return RunResult(algorithm=algorithm.params(), aor=aor.params() if aor else None,
                         problem=_describe(problem), arrays=arrays, static_regret=static, completed=completed,
                         extras=extras, sampling=sampler.params() if sampler is not None else None)

    n = 0
    try:
        for n in range(1, iterations + 1):
            seen = None
            if sampler is None:
                loss = problem.loss_at(theta, alpha)
                solution = loss.argmin(theta_set)
            else:
                seen = sampler.observe(n, theta, alpha)
                loss, solution = seen.loss, seen.solution
            value = loss.value(theta)
            regret = loss.excess(theta, solution)
            certificate = solution.certificate
            if not (np.isfinite(value) and np.isfinite(regret)):
                raise FloatingPointError(f"f_n(θ_n) = {value} is not finite at θ_n = {theta.tolist()}")
            lam = bet = None
            if prev is not None:
                prev_theta, prev_loss, prev_solution, prev_residual = prev
                if step_is_informative(prev_theta, theta, step_tol, max(certificate.kkt_residual, prev_residual)):
                    if sampler is not None:  # λ̂ under sampling noise (regretlab.sampled)
                        lam, bet = sampler.estimates(prev_seen, seen)
                    else:
                        if prev_loss.alpha != loss.alpha:  # compare both losses at the same, current α
                            prev_loss = prev_loss.with_alpha(loss.alpha)
                            if lambda_reference == "resolve":
                                prev_solution = prev_loss.argmin(theta_set)
                        lam = lambda_hat(prev_solution.theta, solution.theta, prev_theta, theta)
                        bet = beta_hat(prev_loss.grad(theta), loss.grad(theta), prev_theta, theta)
            configured = getattr(algorithm, "eta", None)
            eta = tuner.step_size(configured) if tuner is not None else configured

            record = {"theta": theta, "theta_star": solution.theta, "loss": value, "loss_star": solution.value,
                      "regret": regret, "alpha": alpha, "eta": eta, "lambda_hat": lam, "beta_hat": bet,
                      "kkt_residual": certificate.kkt_residual, "method": certificate.method}
            if sampler is not None:  # the truth beside what the learner saw: f_n = E J_τ, exactly
                exact = problem.loss_at(theta, alpha)
                exact_solution = exact.argmin(theta_set)
                record.update(expected_loss=exact.value(theta), expected_theta_star=exact_solution.theta,
                              expected_regret=exact.excess(theta, exact_solution),
                              loss_error=value - exact.value(theta),
                              estimation_error=float(np.linalg.norm(solution.theta - exact_solution.theta)))
            for name, val in record.items():
                log.setdefault(name, []).append(val)
            for key, val in getattr(problem, "last_rollout_metrics", {}).items():
                extras.setdefault(key, []).append(val)
            # static regret uses each f_n with the α_n it was formed with
            total = loss if total is None else total + loss
            if callback is not None:
                callback({"n": n, **record})
            if bar is not None:
                bar.update(1)
            if n == iterations:
                break
            prev = (theta, loss, solution, certificate.kkt_residual)
            prev_seen = seen
            theta = algorithm.update(state, theta, loss, theta_set, eta, alpha)
            if tuner is not None:
                ratio = solution.value / value if value > 0 else None
                alpha = tuner.observe(n, lam, ratio)
    except (RegretlabError, FloatingPointError, np.linalg.LinAlgError) as exc:
        if hasattr(exc, "iteration") and getattr(exc, "iteration", None) is None:
            exc.iteration = n
        raise RunAborted(f"{algorithm.name} stopped at iteration {n} (θ_n = {np.asarray(theta).tolist()}): {exc}",
                         result(completed=False), exc) from exc
    finally:
        if bar is not None:
            bar.close()
    return result(completed=True)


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
