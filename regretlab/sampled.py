"""Runs on sampled losses: f̂_n from M rollouts of θ_n, and λ̂ under sampling noise (Sections 9, 10).

With ``[sampling]`` (docs/system-format.md) the learner does not see f_n = E J_τ but its estimate f̂_n from
M sampled rollouts of θ_n (:meth:`~regretlab.problems.linear.LinearSystem.sample_loss`), iteration n
drawing from the n-th stream of :class:`~regretlab.sampling.Sampling`. Then AOR's estimate

    λ̂_n = ‖θ̂*_n − θ̂*_{n−1}‖ / ‖θ_n − θ_{n−1}‖

carries the sampling noise of both θ̂* — independent noises that do not cancel, so E‖θ̂*_n − θ̂*_{n−1}‖ ≥ the
noise floor however small the step, and λ̂ is biased upward (and AOR over-regularizes). The estimators
(``lambda_estimate``):

* ``"plain"`` — the formula above, Section 9 as written;
* ``"crn"`` — common random numbers: θ_{n−1} is rolled out again with iteration n's noise draws (M more
  rollouts, advanced together with θ_n's in one batched recursion when the problem has ``sample_losses``),
  and λ̂_n = ‖θ̂*_n − θ̂*'_{n−1}‖ / ‖θ_n − θ_{n−1}‖ compares two argmins that share their noise, so the
  noise cancels to first order (β̂_n uses the same pair of losses);
* ``"split"`` — split sample: with θ̂*_{n,A}, θ̂*_{n,B} the argmins of two halves of the M trajectories,
  X_g = θ̂*_{n,g} − θ̂*_{n−1,g} are independent given the iterates, so X_A·X_B estimates ‖Δθ*‖² without the
  noise term: λ̂_n = √max(X_A·X_B, 0) / ‖θ_n − θ_{n−1}‖ (needs M ≥ 2);
* ``"floor"`` — noise-floor correction: λ̂_n = √max(‖θ̂*_n − θ̂*_{n−1}‖² − v_n − v_{n−1}, 0) / ‖θ_n − θ_{n−1}‖
  with v_n = ‖θ̂*_{n,A} − θ̂*_{n,B}‖²/4 the split-half estimate of E‖θ̂*_n − θ*_n‖² (needs M ≥ 2).

All four equal Section 9's λ̂ when the losses are exact. ``"crn"`` is the default: measured over 20 seeds
on noisy systems it removes the bias (benchmarks/bench_stochastic.py, examples/09_sampling_noise_and_aor.py),
where the split-sample and noise-floor estimates do not.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .errors import InputError
from .losses.base import Loss, Solution
from .regret import beta_hat, lambda_hat
from .sampling import Sampling
from .sets import ThetaSet

LAMBDA_ESTIMATES = ("crn", "plain", "split", "floor")
DEFAULT_LAMBDA_ESTIMATE = "crn"


@dataclass
class Observed:
    """What iteration n of a sampled run saw: θ_n, f̂_n, θ̂*_n, the half-sample losses (split, floor)."""

    n: int
    theta: np.ndarray
    loss: Loss
    solution: Solution
    parts: list | None = None
    draws: np.ndarray | None = None  # the noise draws, kept for a CRN re-rollout of θ_{n−1} in estimates
    previous: Loss | None = None  # f̂ of θ_{n−1} on these draws (CRN), when rolled out together with θ_n
    previous_theta: np.ndarray | None = None  # that θ_{n−1}


def resolve_sampling(problem, sampling) -> Sampling | None:
    """The run's :class:`Sampling`: ``None`` = the problem's own (its ``[sampling]``), ``False`` = exact losses."""
    if sampling is False:
        return None
    if sampling is None:
        sampling = getattr(problem, "sampling", None)
        if sampling is None:
            return None
    sampling = Sampling.coerce(sampling, "a Sampling, a dict {trajectories, seed}, None or False")
    if not callable(getattr(problem, "sample_loss", None)):
        raise InputError(f"{type(problem).__name__} cannot sample losses: a sampled run needs "
                         "problem.sample_loss(theta_gen, alpha, trajectories, rng) (docs/system-format.md)")
    return sampling


class Sampler:
    """Draws f̂_n for a run and estimates λ̂_n, β̂_n with the chosen ``lambda_estimate``."""

    def __init__(self, problem, sampling: Sampling, theta_set: ThetaSet, lambda_estimate: str = DEFAULT_LAMBDA_ESTIMATE):
        if lambda_estimate not in LAMBDA_ESTIMATES:
            raise InputError(f"lambda_estimate must be one of {LAMBDA_ESTIMATES}, got {lambda_estimate!r}")
        if lambda_estimate in ("split", "floor") and sampling.trajectories < 2:
            raise InputError(f"lambda_estimate={lambda_estimate!r} splits the M trajectories in two halves: "
                             f"it needs trajectories ≥ 2, got {sampling.trajectories}")
        self.problem = problem
        self.sampling = sampling
        self.theta_set = theta_set
        self.method = lambda_estimate
        self.extra_rollouts = 0  # rollouts made for λ̂ only (the CRN re-rollouts of θ_{n−1})

    def observe(self, n: int, theta: np.ndarray, alpha: float, prev_theta: np.ndarray | None = None) -> Observed:
        """Roll out θ_n M times with iteration n's stream: f̂_n, θ̂*_n (and the halves for split/floor).

        For ``"crn"``, ``prev_theta`` = θ_{n−1} is rolled out on the same draws in the same batch when the
        problem offers ``sample_losses`` (:meth:`~regretlab.problems.linear.LinearSystem.sample_losses`).
        """
        M, rng = self.sampling.trajectories, self.sampling.generator(n)
        parts = draws = previous = None
        if self.method in ("split", "floor"):
            loss, parts = self.problem.sample_loss_groups(theta, alpha, M, rng, groups=2)
        elif self.method == "crn" and callable(getattr(self.problem, "draw_noise", None)):
            draws = self.problem.draw_noise(M, rng)  # drawn once, shared by θ_n and θ_{n−1}
            if prev_theta is not None and callable(getattr(self.problem, "sample_losses", None)):
                # only the argmin and gradient of θ_{n−1}'s loss are needed: no square root of its data
                loss, previous = self.problem.sample_losses([theta, prev_theta], alpha, M, draws=draws,
                                                            exact_values=(True, False))
                self.extra_rollouts += M
            else:
                loss = self.problem.sample_loss(theta, alpha, M, draws=draws)
        else:
            loss = self.problem.sample_loss(theta, alpha, M, rng)
        return Observed(n, theta, loss, loss.argmin(self.theta_set), parts, draws, previous,
                        prev_theta if previous is not None else None)

    def estimates(self, prev: Observed, cur: Observed) -> tuple[float, float]:
        """(λ̂_n, β̂_n) from iterations n − 1 and n, both losses at the current α_n."""
        alpha = cur.loss.alpha
        if self.method == "crn":  # θ_{n−1} again, with iteration n's noise draws
            M = self.sampling.trajectories
            if cur.previous is not None and np.array_equal(cur.previous_theta, prev.theta):
                prev_loss = cur.previous if cur.previous.alpha == alpha else cur.previous.with_alpha(alpha)
            else:  # only its argmin and gradient are needed: no square root of the data (exact_values=False)
                prev_loss = (self.problem.sample_loss(prev.theta, alpha, M, draws=cur.draws, exact_values=False)
                             if cur.draws is not None
                             else self.problem.sample_loss(prev.theta, alpha, M, self.sampling.generator(cur.n)))
                self.extra_rollouts += M
            prev_star = prev_loss.argmin(self.theta_set).theta
        else:
            prev_loss = prev.loss if prev.loss.alpha == alpha else prev.loss.with_alpha(alpha)
            prev_star = prev.solution.theta if prev.loss.alpha == alpha else prev_loss.argmin(self.theta_set).theta
        bet = beta_hat(prev_loss.grad(cur.theta), cur.loss.grad(cur.theta), prev.theta, cur.theta)
        step = float(np.linalg.norm(cur.theta - prev.theta))
        if self.method in ("crn", "plain"):
            return lambda_hat(prev_star, cur.solution.theta, prev.theta, cur.theta), bet
        halves = [self._star(c, alpha) for c in cur.parts]
        prev_halves = [self._star(p, alpha) for p in prev.parts]
        if self.method == "split":
            inner = float((halves[0] - prev_halves[0]) @ (halves[1] - prev_halves[1]))
            return float(np.sqrt(max(inner, 0.0)) / step), bet
        diff = cur.solution.theta - prev_star
        floor = 0.25 * (float(np.sum((halves[0] - halves[1]) ** 2)) + float(np.sum((prev_halves[0] - prev_halves[1]) ** 2)))
        return float(np.sqrt(max(float(diff @ diff) - floor, 0.0)) / step), bet

    def _star(self, loss: Loss, alpha: float) -> np.ndarray:
        return (loss if loss.alpha == alpha else loss.with_alpha(alpha)).argmin(self.theta_set).theta

    def params(self) -> dict:
        """The sampling of the run, for result files."""
        return {**self.sampling.to_dict(), "lambda_estimate": self.method}


# -- measuring a sampled run against the truth ------------------------------------------------------
def exact_lambda(problem, result) -> np.ndarray:
    """The exact local λ_n = ‖F_{α_n}(θ_n) − F_{α_n}(θ_{n−1})‖ / ‖θ_n − θ_{n−1}‖ at a run's own iterates.

    F_α(θ') = argmin_Θ f_θ' is the best response of the exact expected loss (``problem.loss_at``) at the
    weight α_n that λ̂_n used; NaN wherever the run has no λ̂_n (n = 1, uninformative steps). This is what
    λ̂_n estimates, so mean(λ̂) / mean(λ) is its bias at the same iterates.
    """
    out = np.full(result.iterations, np.nan)
    stars = result.expected_theta_stars if result.recorded("expected_theta_star") else None
    for n in range(1, result.iterations):
        if not np.isfinite(result.lambda_hats[n]):
            continue
        alpha, theta, prev = float(result.alphas[n]), result.thetas[n], result.thetas[n - 1]
        star = stars[n] if stars is not None else problem.loss_at(theta, alpha).argmin(problem.theta_set).theta
        if stars is not None and result.alphas[n - 1] == alpha:
            prev_star = stars[n - 1]
        else:
            prev_star = problem.loss_at(prev, alpha).argmin(problem.theta_set).theta
        out[n] = lambda_hat(prev_star, star, prev, theta)
    return out


def fixed_alpha_regrets(problem, result, alpha: float) -> np.ndarray:
    """f_n(θ_n) − min_Θ f_n per iteration for the exact expected losses f_n = f_{θ_n} at one fixed weight α.

    Runs whose α̂ moved (AOR) are compared on the same scale this way: at α = α̂_1 it measures how far the
    tuned iterates are from what the learner was asked to imitate (over-regularization shows up here).
    """
    out = np.empty(result.iterations)
    for n, theta in enumerate(result.thetas):
        loss = problem.loss_at(theta, alpha)
        out[n] = loss.excess(theta, loss.argmin(problem.theta_set))
    return out
