"""Running an on-policy algorithm (Algorithms 1–3, optionally wrapped by AOR, Algorithm 4).

For n = 1..N: roll out θ_n to observe f_n = f_{θ_n} (with the current α̂_n), solve θ*_n = argmin_Θ f_n
exactly, record the instantaneous regret and the estimates λ̂_n, β̂_n, then (for n < N) take the
algorithm's Update and AOR's Estimate/Tune. N iterations = N policies θ_1..θ_N rolled out.

With sampling (:mod:`regretlab.sampled`) the learner observes f̂_n from M sampled rollouts instead; the
records describe what it saw, and the exact expected f_n(θ_n), argmin_Θ f_n and regret are recorded
beside them (the ``expected_*`` fields of :data:`regretlab.results.FIELDS`).
"""

from __future__ import annotations

from typing import Callable

import numpy as np

from ._validate import as_finite_array
from .algorithms.aor import AOR
from .algorithms.base import OnPolicyAlgorithm
from .errors import InputError, RegretlabError, RunAborted
from .regret import DEFAULT_STEP_TOL, beta_hat, lambda_hat, static_regret, step_is_informative
from .results import FIELDS, RunResult
from .sampled import DEFAULT_LAMBDA_ESTIMATE, Sampler, resolve_sampling

#: which θ*_{n−1} λ̂_n compares with θ*_n after AOR changed α (see :func:`run`)
LAMBDA_REFERENCES = ("resolve", "stored")


def run(problem, algorithm: OnPolicyAlgorithm, iterations: int, *, theta1=None, aor: AOR | None = None,
        progress: bool = False, callback: Callable | None = None, step_tol: float = DEFAULT_STEP_TOL,
        lambda_reference: str = "resolve", sampling=None, lambda_estimate: str = DEFAULT_LAMBDA_ESTIMATE) -> RunResult:
    """Run ``algorithm`` on ``problem`` for N = ``iterations`` rollouts and return a :class:`RunResult`.

    ``theta1`` defaults to the problem's θ_1; ``aor`` wraps the algorithm in Adaptive On-Policy
    Regularization; ``callback(record_dict)`` is called after each iteration; ``progress`` shows a bar.
    If a rollout or a solve fails, :class:`RunAborted` is raised carrying every completed iteration.

    ``sampling`` (a :class:`~regretlab.sampling.Sampling`; default the problem's own ``sampling``, ``False``
    for exact losses) makes the learner see f̂_n from M sampled rollouts, with λ̂ estimated by
    ``lambda_estimate`` (:mod:`regretlab.sampled`: ``"crn"``, ``"plain"``, ``"split"``, ``"floor"``).

    ``lambda_reference`` says which θ*_{n−1} enters λ̂_n once AOR has changed α: ``"resolve"`` (default)
    re-solves f_{n−1} at the current α̂_n, so both minimizers are of losses with the same weight;
    ``"stored"`` takes θ*_{n−1} as it was solved, at α̂_{n−1} (the authors' code). β̂_n compares the
    gradients of f_{n−1} and f_n at the current α̂_n either way.
    """
    if lambda_reference not in LAMBDA_REFERENCES:
        raise InputError(f"lambda_reference must be one of {LAMBDA_REFERENCES}, got {lambda_reference!r}")
    if int(iterations) != iterations or iterations < 1:
        raise InputError(f"iterations must be a positive integer, got {iterations!r}")
    theta_set = problem.theta_set
    theta = as_finite_array(problem.theta1 if theta1 is None else theta1, "theta1", ndim=1, shape=(problem.dim,))
    if not theta_set.contains(theta):
        raise InputError(f"theta1 = {theta.tolist()} is outside Θ ({theta_set.to_dict()})")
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


def _describe(problem) -> dict | None:
    describe = getattr(problem, "to_dict", None)
    return describe() if callable(describe) else {"type": type(problem).__name__}
