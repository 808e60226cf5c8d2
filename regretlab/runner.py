"""Running an on-policy algorithm (Algorithms 1–3, optionally wrapped by AOR, Algorithm 4).

For n = 1..N: roll out θ_n to observe f_n = f_{θ_n} (with the current α̂_n), solve θ*_n = argmin_Θ f_n
exactly, record the instantaneous regret and the estimates λ̂_n, β̂_n, then (for n < N) take the
algorithm's Update and AOR's Estimate/Tune. N iterations = N policies θ_1..θ_N rolled out.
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

#: which θ*_{n−1} λ̂_n compares with θ*_n after AOR changed α (see :func:`run`)
LAMBDA_REFERENCES = ("resolve", "stored")


def run(problem, algorithm: OnPolicyAlgorithm, iterations: int, *, theta1=None, aor: AOR | None = None,
        progress: bool = False, callback: Callable | None = None, step_tol: float = DEFAULT_STEP_TOL,
        lambda_reference: str = "resolve") -> RunResult:
    """Run ``algorithm`` on ``problem`` for N = ``iterations`` rollouts and return a :class:`RunResult`.

    ``theta1`` defaults to the problem's θ_1; ``aor`` wraps the algorithm in Adaptive On-Policy
    Regularization; ``callback(record_dict)`` is called after each iteration; ``progress`` shows a bar.
    If a rollout or a solve fails, :class:`RunAborted` is raised carrying every completed iteration.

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

    log: dict[str, list] = {f.name: [] for f in FIELDS if not f.optional}
    extras: dict[str, list] = {}
    total = None
    prev = None  # (θ, loss, solution, KKT residual) of iteration n − 1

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
                         extras=extras)

    n = 0
    try:
        for n in range(1, iterations + 1):
            loss = problem.loss_at(theta, alpha)
            solution = loss.argmin(theta_set)
            value = loss.value(theta)
            regret = loss.excess(theta, solution)
            certificate = solution.certificate
            if not (np.isfinite(value) and np.isfinite(regret)):
                raise FloatingPointError(f"f_n(θ_n) = {value} is not finite at θ_n = {theta.tolist()}")
            lam = bet = None
            if prev is not None:
                prev_theta, prev_loss, prev_solution, prev_residual = prev
                if step_is_informative(prev_theta, theta, step_tol, max(certificate.kkt_residual, prev_residual)):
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
