"""Every result of Sections 6–7 and the appendix as a named function returning (measured, bound).

In the PEPit style each check returns a :class:`TheoremCheck` with the measured quantity, the bound
the paper proves, the result's hypotheses and whether each holds (``hypotheses``; ``applicable`` is
their conjunction) and ``status``: "holds" (measured ≤ bound, or ≥ for a lower bound, up to a relative
tolerance for rounding), "fails", "not applicable" (a hypothesis fails) or "undefined" (the hypotheses
hold but the paper's bound has no value, e.g. a denominator ≤ 0). The constants
(:class:`TheoryConstants`) must be valid ones — α a lower bound, γ, β, G upper bounds (e.g. certified
ones from :mod:`regretlab.theory.certified`) — then every applicable check must hold. Each function
tests the hypotheses it can test itself: Assumption 3 (every θ*_n interior), the algorithm, step size
and number of inner steps of the run it is given, and the conditions on the constants.

Closed-form parts (conditions, step sizes, bounds) are plain functions of the constants:
:func:`contraction_condition`, :func:`imitation_gradient_condition`, :func:`imitation_gradient_eta`,
:func:`imitation_gradient_bound`, :func:`multiple_imitation_gradient_condition`,
:func:`multiple_imitation_gradient_eta_max`, :func:`multiple_imitation_gradient_K`,
:func:`multiple_imitation_gradient_denominator`, :func:`multiple_imitation_gradient_bound`,
:func:`cheng_boots_bound`, :func:`dagger_regret_bound` (and the paper's own sum,
:func:`paper_dagger_regret_bound`, which is false for an arbitrary θ₁).

Names: the paper's K is both the supervisor gain and MIG's number of inner steps; in code the latter
is ``inner_steps`` (the JSON key ``multiple_imitation_gradient_K`` keeps the paper's letter). N is the
number of iterations (``iterations``), not the rollout's number of steps. G is the gradient bound of
Assumption 2 (``TheoryConstants.G``), not a Gram matrix.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError
from ..regret import merit
from ..sets import Ball, Box
from .fixedpoint import best_response, find_fixed_points

LOG4 = math.log(4.0)
#: relative slack allowed when comparing a measured value to a bound (floating-point rounding)
RTOL = 1e-9
#: MIG uses this fraction of the theorem's strict upper limit on η by default
MIG_ETA_FRACTION = 0.5
#: a fitted growth exponent of R_D may exceed the theorem's by this much at finite N (see dynamic_regret_rate)
RATE_SLACK = 0.05
STATUSES = ("holds", "fails", "not applicable", "undefined")


# -- constants and closed-form conditions ----------------------------------------------------------
@dataclass(frozen=True)
class TheoryConstants:
    """α (Assumption 1), γ and G (Assumption 2), β (Assumption 4), D = diam Θ; λ = β/α, ψ = α/γ."""

    alpha: float
    gamma: float
    beta: float
    G: float
    D: float

    def __post_init__(self):
        for name in ("alpha", "gamma", "beta", "G", "D"):
            v = getattr(self, name)
            if v is None or not (v >= 0) or math.isnan(v):
                raise InputError(f"constant {name} must be a number ≥ 0 (inf allowed), got {v!r}")
        if self.alpha <= 0:
            raise InputError(f"α must be > 0 (Assumption 1), got {self.alpha}")

    @property
    def lam(self) -> float:
        """λ = β/α, the stability constant (Section 6.1)."""
        return self.beta / self.alpha

    @property
    def psi(self) -> float:
        """ψ = α/γ, the condition number of f_n (Section 6.3)."""
        return self.alpha / self.gamma


def contraction_condition(c: TheoryConstants) -> bool:
    """λ < 1 (Proposition 1 / Corollary 1: F is a contraction, θ* unique)."""
    return c.lam < 1.0


def imitation_gradient_condition(c: TheoryConstants) -> bool:
    """λ < 1 and 2λ < ψ, i.e. α > β and α² > 2γβ (Theorem 3, Imitation Gradient)."""
    return c.lam < 1.0 and 2.0 * c.lam < c.psi


def imitation_gradient_eta(c: TheoryConstants) -> float:
    """η = α(α² − 2γβ) / (2γ²(α² − β²)) (Theorem 3)."""
    return c.alpha * (c.alpha ** 2 - 2 * c.gamma * c.beta) / (2 * c.gamma ** 2 * (c.alpha ** 2 - c.beta ** 2))


def imitation_gradient_rho(c: TheoryConstants, eta: float) -> float:
    """ρ = (1 − αη + γ²η²)^{1/2} (Lemma 5, series bound)."""
    return math.sqrt(max(1.0 - c.alpha * eta + c.gamma ** 2 * eta ** 2, 0.0))


def imitation_gradient_factor(c: TheoryConstants, eta: float) -> float:
    """q = ρ + ηβγ/α: the proof's per-iteration factor, ‖θ_{n+1} − θ*_{n+1}‖ ≤ q‖θ_n − θ*_n‖ (Lemmas 4–5);
    Theorem 3's denominator is 1 − q."""
    return imitation_gradient_rho(c, eta) + eta * c.beta * c.gamma / c.alpha


def imitation_gradient_bound(c: TheoryConstants, eta: float | None = None) -> float:
    """R_D ≤ GD/(1 − ρ − ηβγ/α) (Theorem 3's proof, Eq. ogd-parameter-diff); NaN (undefined) if the
    denominator is ≤ 0."""
    eta = imitation_gradient_eta(c) if eta is None else eta
    denom = 1.0 - imitation_gradient_factor(c, eta)
    return c.G * c.D / denom if denom > 0 else math.nan


def multiple_imitation_gradient_condition(c: TheoryConstants) -> bool:
    """λ < 1 and λ log 4 < ψ^{3/2}, i.e. βγ^{3/2} log 4 < α^{5/2} (Theorem 4, MIG)."""
    return c.lam < 1.0 and c.lam * LOG4 < c.psi ** 1.5


def multiple_imitation_gradient_eta_max(c: TheoryConstants) -> float:
    """The strict upper limit min{1/γ, (α^{5/2} − γ^{3/2}β log 4)/(2γ^{3/2}αβ log 4)} on η (Theorem 4)."""
    if c.beta == 0:
        return 1.0 / c.gamma
    second = (c.alpha ** 2.5 - c.gamma ** 1.5 * c.beta * LOG4) / (2 * c.gamma ** 1.5 * c.alpha * c.beta * LOG4)
    return min(1.0 / c.gamma, second)


def multiple_imitation_gradient_K(c: TheoryConstants, eta: float) -> int:
    """K = ⌈(1/η + α) log 4 / (2α)⌉ inner steps (Theorem 4, Lemma 7)."""
    return int(math.ceil((1.0 / eta + c.alpha) * LOG4 / (2 * c.alpha)))


def multiple_imitation_gradient_denominator(c: TheoryConstants, eta: float, inner_steps: int) -> float:
    """1 − 4β²η²γ³K²/α³, the denominator of Theorem 4's bound (K = ``inner_steps``).

    The proof says it is positive for η < η_max and K > (1/η + α) log 4/(2α); with the ceiling in the
    theorem's K it can be ≤ 0 under the theorem's own conditions (e.g. α = 1, γ = 1.3436, β = 0.22499,
    η = 0.52843 < η_max = 0.5293 gives K = 3 and 4β²η²γ³K²/α³ = 1.234): the bound is then undefined.
    """
    return 1.0 - 4 * c.beta ** 2 * eta ** 2 * c.gamma ** 3 * inner_steps ** 2 / c.alpha ** 3


def multiple_imitation_gradient_bound(c: TheoryConstants, eta: float, inner_steps: int) -> float:
    """R_D ≤ γD²/(1 − 4β²η²γ³K²/α³) (Theorem 4's proof); NaN (undefined) if the denominator is ≤ 0
    (:func:`multiple_imitation_gradient_denominator`)."""
    denom = multiple_imitation_gradient_denominator(c, eta, inner_steps)
    return c.gamma * c.D ** 2 / denom if denom > 0 else math.nan


def multiple_imitation_gradient_factor(c: TheoryConstants, eta: float, inner_steps: int) -> float:
    """q = ½ + βηγK/α: ‖θ_{n+1} − θ*_{n+1}‖ ≤ q‖θ_n − θ*_n‖ in Theorem 4's convergence proof, which
    needs 1 > 2βηγK/α, i.e. q < 1."""
    return 0.5 + c.beta * eta * c.gamma * inner_steps / c.alpha


def cheng_boots_bound(c: TheoryConstants, n: int) -> float:
    """f_n(θ_n) − f_n(θ*_n) ≤ (λe^{1−λ}G)² / (2α n^{2(1−λ)}) (Cheng & Boots 2018, Theorem 2)."""
    lam = c.lam
    return (lam * math.exp(1 - lam) * c.G) ** 2 / (2 * c.alpha * n ** (2 * (1 - lam)))


def first_regret_bound(c: TheoryConstants) -> float:
    """r̄₁ = max_{0≤t≤D}(Gt − αt²/2) ≥ f_1(θ_1) − f_1(θ*_1) for every θ_1 ∈ Θ.

    Strong convexity gives f(θ) − f(θ*) ≤ ⟨∇f(θ), θ − θ*⟩ − (α/2)‖θ − θ*‖² ≤ G t − (α/2)t² with
    t = ‖θ − θ*‖ ≤ D: G²/(2α) when G/α ≤ D, GD − αD²/2 otherwise (no interior optimum needed).
    """
    t = min(c.G / c.alpha, c.D)
    return c.G * t - 0.5 * c.alpha * t * t


def dagger_regret_bound(c: TheoryConstants, iterations: int) -> float:
    """R_D ≤ r̄₁ + Σ_{n=2}^{N} (λe^{1−λ}G)²/(2αn^{2(1−λ)}) = O(max(1, N^{2λ−1})) (Corollary 2, DAgger).

    The paper sums Cheng & Boots' bound from n = 1 (:func:`paper_dagger_regret_bound`); that is false for
    an arbitrary θ₁: the first policy is not produced by DAgger, and with β = 0 (controls without
    influence) the paper's bound is 0 while f_1(θ_1) − f_1(θ*_1) > 0 for every θ_1 ≠ θ*_1. Here the
    first term is :func:`first_regret_bound`, valid for every θ₁ ∈ Θ; N = ``iterations``.
    """
    return first_regret_bound(c) + float(sum(cheng_boots_bound(c, n) for n in range(2, iterations + 1)))


def paper_dagger_regret_bound(c: TheoryConstants, iterations: int) -> float:
    """Σ_{n=1}^{N} (λe^{1−λ}G)²/(2αn^{2(1−λ)}), Corollary 2's sum as printed — **false** for an arbitrary
    θ₁ (see :func:`dagger_regret_bound`); kept to show the counterexample."""
    return float(sum(cheng_boots_bound(c, n) for n in range(1, iterations + 1)))


# -- the check record --------------------------------------------------------------------------------
@dataclass
class TheoremCheck:
    """A measured quantity against the paper's bound.

    ``kind``: "upper" (measured ≤ bound), "lower" (measured ≥ bound) or "equal" (measured = bound).
    ``hypotheses`` maps each hypothesis the check tested to whether it holds; ``applicable`` is true
    when all hold. A NaN ``bound`` with all hypotheses holding is "undefined": the paper's formula has
    no value there (a finding about the paper, not a pass).
    """

    name: str
    measured: float
    bound: float
    applicable: bool
    detail: str = ""
    kind: str = "upper"
    hypotheses: dict = field(default_factory=dict)

    @property
    def status(self) -> str:
        """"holds", "fails", "not applicable" or "undefined" (see the class docstring)."""
        if not self.applicable:
            return "not applicable"
        if isinstance(self.bound, float) and math.isnan(self.bound):
            return "undefined"
        slack = RTOL * (abs(self.bound) + abs(self.measured)) + 1e-12
        if self.kind == "upper":
            ok = self.measured <= self.bound + slack
        elif self.kind == "lower":
            ok = self.measured >= self.bound - slack
        else:
            ok = abs(self.measured - self.bound) <= slack
        return "holds" if ok else "fails"

    @property
    def holds(self) -> bool:
        """measured ≤ bound (≥, = for the other kinds) up to rounding; vacuously true when inapplicable,
        false when the bound is undefined."""
        return self.status in ("holds", "not applicable")

    @property
    def ratio(self) -> float:
        """measured/bound for an upper bound, bound/measured for a lower bound (≤ 1 when it holds);
        for "equal" the larger of the two."""
        if self.kind == "equal":
            a, b = abs(self.measured), abs(self.bound)
            return 0.0 if max(a, b) == 0 else max(a, b) / max(min(a, b), 1e-300)
        num, den = (self.measured, self.bound) if self.kind == "upper" else (self.bound, self.measured)
        if math.isnan(den) or math.isnan(num):
            return math.nan
        if den == 0:
            return 0.0 if num <= 1e-12 else math.inf
        if not math.isfinite(den):
            return 0.0
        return num / den

    def as_tuple(self) -> tuple[float, float]:
        """(measured, bound), as PEPit's examples return them."""
        return self.measured, self.bound


def _check(name, measured, bound, hypotheses: dict, detail: str = "", kind: str = "upper") -> TheoremCheck:
    hyp = {k: bool(v) for k, v in hypotheses.items()}
    return TheoremCheck(name, float(measured), float(bound), all(hyp.values()), detail, kind, hyp)


def _worst(checks: list[TheoremCheck], name: str, detail: str) -> TheoremCheck:
    """The check of largest ratio (the tightest instance); NaN ratios (undefined bounds) first."""
    if not checks:
        raise InputError(f"{name}: nothing to check (an empty run?)")
    worst = max(checks, key=lambda ch: math.inf if math.isnan(ch.ratio) else ch.ratio)
    worst.detail = detail + (f"; {worst.detail}" if worst.detail else "")
    return worst


def interior_optima(problem, theta_stars) -> bool:
    """Assumption 3 along a run: every θ*_n strictly inside Θ (∇f_n(θ*_n) = 0)."""
    ts = problem.theta_set
    P = np.atleast_2d(np.asarray(theta_stars, dtype=float))
    if isinstance(ts, Box):
        span = 1e-9 * (1 + ts.upper - ts.lower)
        return bool(np.all((P > ts.lower + span) & (P < ts.upper - span)))
    if isinstance(ts, Ball):
        return bool(np.all(np.linalg.norm(P - ts.center, axis=1) < ts.radius * (1 - 1e-9)))
    return True


def _is_run_of(result, name: str, eta: float | None = None, inner_steps: int | None = None) -> bool:
    """Whether ``result`` is a plain run of algorithm ``name`` (no AOR; the given η and K, if any)."""
    a = result.algorithm or {}
    if a.get("name") != name or result.aor is not None:
        return False
    if eta is not None and not (a.get("eta") == eta and np.all(result.etas == eta)):
        return False
    if inner_steps is not None and (a.get("K") != inner_steps or a.get("divide_eta_by_K")):
        return False
    return True


def _run(problem, algorithm, iterations, theta1=None):
    from ..runner import run

    return run(problem, algorithm, iterations, theta1=theta1)


def _fixed_point_residual(problem, theta_star) -> float:
    x = np.asarray(theta_star, dtype=float)
    return float(np.linalg.norm(best_response(problem, x) - x))


def _is_fixed_point(problem, theta_star, tol: float = 1e-8) -> bool:
    x = np.asarray(theta_star, dtype=float)
    return _fixed_point_residual(problem, x) <= tol * (1 + float(np.linalg.norm(x)))


# -- Section 6.1 ------------------------------------------------------------------------------------------
def proposition_1(problem, theta, theta_hat, c: TheoryConstants) -> TheoremCheck:
    """Proposition 1: ‖θ* − θ̂*‖ ≤ λ‖θ − θ̂‖ for the best responses θ* = F(θ), θ̂* = F(θ̂)."""
    a, b = np.asarray(theta, dtype=float), np.asarray(theta_hat, dtype=float)
    measured = float(np.linalg.norm(best_response(problem, a) - best_response(problem, b)))
    return _check("Proposition 1", measured, c.lam * float(np.linalg.norm(a - b)), {}, f"λ = {c.lam:.6g}")


def corollary_1(problem, c: TheoryConstants, n_starts: int | None = None, seed: int = 0) -> TheoremCheck:
    """Corollary 1: λ < 1 ⇒ exactly one fixed point θ* = F(θ*). measured = number of fixed points the
    search found; holds iff it is 1 (none found fails: the corollary also claims existence)."""
    points = find_fixed_points(problem, n_starts=n_starts, seed=seed)
    return _check("Corollary 1", len(points), 1.0, {"λ < 1": contraction_condition(c)},
                  f"{len(points)} fixed point(s) found; λ = {c.lam:.6g}", kind="equal")


def proposition_2(problem, algorithm, theta_star, iterations: int = 5, tol: float = 1e-8) -> TheoremCheck:
    """Proposition 2: started at a fixed point θ*, DAgger/IG/MIG stay there. measured = max_n ‖θ_n − θ*‖.

    The bound is the numerical tolerance ``tol``·(1 + ‖θ*‖) (exactly 0 in exact arithmetic).
    Hypothesis: θ* is a fixed point (‖F(θ*) − θ*‖ ≤ ``tol``·(1 + ‖θ*‖)).
    """
    x = np.asarray(theta_star, dtype=float)
    result = _run(problem, algorithm, iterations, theta1=x)
    drift = float(np.max(np.linalg.norm(result.thetas - x, axis=1)))
    return _check("Proposition 2", drift, tol * (1 + float(np.linalg.norm(x))),
                  {"θ* is a fixed point": _is_fixed_point(problem, x, tol)},
                  f"{algorithm.name}, {iterations} iterations from θ*")


def theorem_1(problem, result, theta_star, c: TheoryConstants) -> TheoremCheck:
    """Theorem 1 (sublinear R_D ⇒ a subsequence converges to θ*), quantitatively through the merit v.

    v(θ) ≥ (α/2)‖θ − F(θ)‖² and ‖θ − θ*‖ ≤ ‖θ − F(θ)‖/(1 − λ), so ‖θ − θ*‖ ≤ √(2v(θ)/α)/(1 − λ): the
    level sets Ω_δ of v shrink to θ*. Checked at every θ_n of the run (worst ratio reported).
    """
    x = np.asarray(theta_star, dtype=float)
    hyp = {"λ < 1": contraction_condition(c), "θ* is a fixed point": _is_fixed_point(problem, x)}
    checks = []
    for th in result.thetas:
        v = merit(problem, th)
        bound = math.sqrt(2 * v / c.alpha) / (1 - c.lam) if hyp["λ < 1"] else math.inf
        checks.append(_check("Theorem 1", float(np.linalg.norm(th - x)), bound, hyp))
    return _worst(checks, "Theorem 1", "‖θ_n − θ*‖ ≤ √(2v(θ_n)/α)/(1 − λ), worst n")


def theorem_1_converse(problem, result, theta_star, c: TheoryConstants) -> TheoremCheck:
    """Theorem 1, converse (θ_n → θ* ⇒ sublinear R_D): v(θ) ≤ G(1 + λ)‖θ − θ*‖ (v is Lipschitz at θ*).

    v(θ) = f_θ(θ) − f_θ(F(θ)) ≤ G‖θ − F(θ)‖ and ‖θ − F(θ)‖ ≤ ‖θ − θ*‖ + ‖F(θ*) − F(θ)‖ ≤ (1 + λ)‖θ − θ*‖
    (Proposition 1), so r_n = v(θ_n) → 0 when θ_n → θ* and R_D/N → 0. measured v(θ_n) (an exact
    argmin), bound from the distance to θ*; checked at every θ_n (worst ratio). Any λ.
    """
    x = np.asarray(theta_star, dtype=float)
    hyp = {"θ* is a fixed point": _is_fixed_point(problem, x)}
    checks = [_check("Theorem 1 (converse)", merit(problem, th), c.G * (1 + c.lam) * float(np.linalg.norm(th - x)),
                     hyp) for th in result.thetas]
    return _worst(checks, "Theorem 1 (converse)", "v(θ_n) ≤ G(1 + λ)‖θ_n − θ*‖, worst n")


def best_iterate(problem, result, theta_star, c: TheoryConstants) -> TheoremCheck:
    """The remark after Theorem 1: θ̂_N = argmin_{θ∈{θ_1..θ_N}} v(θ) converges to θ* when R_D is sublinear.

    Quantitatively: v(θ̂_N) ≤ R_D(N)/N (a minimum is at most the mean, r_n = v(θ_n)), and Theorem 1's
    ‖θ − θ*‖ ≤ √(2v(θ)/α)/(1 − λ) give ‖θ̂_N − θ*‖ ≤ √(2R_D(N)/(Nα))/(1 − λ). measured ‖θ̂_N − θ*‖ for
    every prefix N of the run (worst ratio); hypothesis λ < 1.
    """
    x = np.asarray(theta_star, dtype=float)
    hyp = {"λ < 1": contraction_condition(c), "θ* is a fixed point": _is_fixed_point(problem, x)}
    v = np.array([merit(problem, th) for th in result.thetas])
    rd = np.cumsum(result.regrets)
    checks = []
    for N in range(1, len(v) + 1):
        best = int(np.argmin(v[:N]))
        bound = math.sqrt(2 * max(rd[N - 1], 0.0) / (N * c.alpha)) / (1 - c.lam) if hyp["λ < 1"] else math.inf
        checks.append(_check("Best iterate (remark)", float(np.linalg.norm(result.thetas[best] - x)), bound, hyp,
                             f"N = {N}, θ̂_N = θ_{best + 1}"))
    return _worst(checks, "Best iterate (remark)", "‖θ̂_N − θ*‖ ≤ √(2R_D(N)/(Nα))/(1 − λ), worst N")


# -- Section 6.2: DAgger ---------------------------------------------------------------------------------
def cheng_boots_theorem_2(result, c: TheoryConstants) -> TheoremCheck:
    """Cheng & Boots (2018), Theorem 2, for DAgger: f_n(θ_n) − f_n(θ*_n) ≤ (λe^{1−λ}G)²/(2αn^{2(1−λ)}).

    Worst ratio over n ≥ 2 of a DAgger run: θ_1 is arbitrary (with β = 0 the bound is 0 while
    f_1(θ_1) − f_1(θ*_1) is not), the bound concerns the policies DAgger produces.
    """
    hyp = {"λ < 1": contraction_condition(c), "a DAgger run without AOR": _is_run_of(result, "dagger"),
           "N ≥ 2": len(result.regrets) >= 2}
    if not hyp["N ≥ 2"]:
        return _check("Cheng-Boots Theorem 2", 0.0, 0.0, hyp, "needs N ≥ 2")
    checks = [_check("Cheng-Boots Theorem 2", r, cheng_boots_bound(c, n), hyp, f"n = {n}")
              for n, r in enumerate(result.regrets[1:], start=2)]
    return _worst(checks, "Cheng-Boots Theorem 2", f"worst n ≥ 2, λ = {c.lam:.4g}")


def dagger_corollary(result, c: TheoryConstants) -> TheoremCheck:
    """Corollary 2 (DAgger): R_D ≤ r̄₁ + Σ_{n≥2}(λe^{1−λ}G)²/(2αn^{2(1−λ)}) = O(max(1, N^{2λ−1})) (the
    sound form, :func:`dagger_regret_bound`: the paper's sum from n = 1 is false for an arbitrary θ₁)."""
    N = len(result.regrets)
    hyp = {"λ < 1": contraction_condition(c), "a DAgger run without AOR": _is_run_of(result, "dagger")}
    return _check("DAgger corollary", result.dynamic_regret, dagger_regret_bound(c, N), hyp,
                  f"N = {N}, rate exponent of R_D/N: max(−1, 2λ − 2) = {max(-1.0, 2 * c.lam - 2):.4g}")


# -- Section 6.3: Imitation Gradient ------------------------------------------------------------------
def _ig_hypotheses(problem, result, c: TheoryConstants, eta: float) -> dict:
    return {"λ < 1 and 2λ < ψ": imitation_gradient_condition(c),
            "an IG run with the theorem's η": _is_run_of(result, "ig", eta=eta),
            "interior optima (Assumption 3)": interior_optima(problem, result.theta_stars)}


def imitation_gradient_theorem(problem, c: TheoryConstants, iterations: int = 200, theta1=None) -> TheoremCheck:
    """Theorem 3: λ < 1, 2λ < ψ and η = α(α² − 2γβ)/(2γ²(α² − β²)) ⇒ R_D ≤ GD/(1 − ρ − ηβγ/α).

    Runs Imitation Gradient with that η; measured = R_D. The proof also uses Assumption 3 (interior
    optima, ∇f_n(θ*_n) = 0): the check is applicable only when every θ*_n of the run is interior.
    """
    from ..algorithms import ImitationGradient

    if not imitation_gradient_condition(c):
        return _check("Imitation Gradient theorem", math.nan, math.inf, {"λ < 1 and 2λ < ψ": False},
                      f"conditions fail: λ = {c.lam:.4g}, 2λ = {2 * c.lam:.4g}, ψ = {c.psi:.4g}")
    eta = imitation_gradient_eta(c)
    result = _run(problem, ImitationGradient(eta), iterations, theta1=theta1)
    return _check("Imitation Gradient theorem", result.dynamic_regret, imitation_gradient_bound(c, eta),
                  _ig_hypotheses(problem, result, c, eta),
                  f"η = {eta:.6g}, N = {iterations}, 1 − ρ − ηβγ/α = {1 - imitation_gradient_factor(c, eta):.4g}")


def _convergence_checks(name, problem, result, theta_star, c, q, path_gain, hyp) -> list[TheoremCheck]:
    """Linear convergence from a per-iteration factor q < 1 on e_n = ‖θ_n − θ*_n‖: e_m ≤ q^{m−1}e_1,
    r_m = f_m(θ_m) − f_m(θ*_m) ≤ G e_m, and ‖θ_m − θ*‖ ≤ Σ_{n≥m}‖θ_{n+1} − θ_n‖ ≤ path_gain·q^{m−1}e_1/(1 − q)
    (‖θ_{n+1} − θ_n‖ ≤ path_gain·e_n): θ_n converges, to the fixed point θ*."""
    x = np.asarray(theta_star, dtype=float)
    hyp = {**hyp, "θ* is a fixed point": _is_fixed_point(problem, x)}
    e1 = float(np.linalg.norm(result.thetas[0] - result.theta_stars[0]))
    defined = q < 1
    reg, it = [], []
    for m, (th, r) in enumerate(zip(result.thetas, result.regrets), start=1):
        geo = q ** (m - 1) * e1 if defined else math.nan
        tol = 1e-9 * (1 + float(np.linalg.norm(x)))  # the solver's accuracy floor
        reg.append(_check(f"{name} (regret → 0)", r, c.G * geo + c.G * tol if defined else math.nan, hyp, f"n = {m}"))
        it.append(_check(f"{name} (θ_n → θ*)", float(np.linalg.norm(th - x)),
                         path_gain * geo / (1 - q) + tol if defined else math.nan, hyp, f"n = {m}"))
    return [_worst(reg, f"{name} (regret → 0)", f"r_n ≤ G q^(n−1) e_1, q = {q:.4g}, worst n"),
            _worst(it, f"{name} (θ_n → θ*)", f"‖θ_n − θ*‖ ≤ {path_gain:.4g}·q^(n−1) e_1/(1 − q), q = {q:.4g}, worst n")]


def imitation_gradient_convergence(problem, c: TheoryConstants, theta_star, iterations: int = 200,
                                   theta1=None) -> list[TheoremCheck]:
    """Theorem 3's second claim: f_n(θ_n) − f_n(θ*_n) → 0 and θ_n converges (to the fixed point θ*).

    The proof's inequalities (Lemma 5's ‖θ_{n+1} − θ*_n‖ ≤ ρ‖θ_n − θ*_n‖ and Lemma 4's per-step
    ‖θ*_{n+1} − θ*_n‖ ≤ ηβγ/α‖θ_n − θ*_n‖) give a per-iteration factor q = ρ + ηβγ/α < 1 and
    ‖θ_{n+1} − θ_n‖ ≤ ηγ‖θ_n − θ*_n‖; returns two checks (regret, iterates) on an IG run with the
    theorem's η, worst n each.
    """
    from ..algorithms import ImitationGradient

    if not imitation_gradient_condition(c):
        bad = _check("Imitation Gradient convergence", math.nan, math.inf, {"λ < 1 and 2λ < ψ": False})
        return [bad]
    eta = imitation_gradient_eta(c)
    result = _run(problem, ImitationGradient(eta), iterations, theta1=theta1)
    return _convergence_checks("Imitation Gradient convergence", problem, result, theta_star, c,
                               imitation_gradient_factor(c, eta), eta * c.gamma,
                               _ig_hypotheses(problem, result, c, eta))


# -- Section 6.4: Multiple Imitation Gradient ------------------------------------------------------------
def _mig_eta(c: TheoryConstants, eta: float | None) -> float:
    eta_max = multiple_imitation_gradient_eta_max(c)
    eta = MIG_ETA_FRACTION * eta_max if eta is None else eta
    if not 0 < eta < eta_max:
        raise InputError(f"Theorem 4 needs 0 < η < {eta_max:.6g}, got {eta}")
    return eta


def _mig_hypotheses(problem, result, c: TheoryConstants, eta: float, inner_steps: int) -> dict:
    return {"λ < 1 and λ log 4 < ψ^{3/2}": multiple_imitation_gradient_condition(c),
            "η < η_max": eta < multiple_imitation_gradient_eta_max(c),
            "a MIG run with η and K = ⌈(1/η + α) log 4/(2α)⌉": _is_run_of(result, "mig", eta, inner_steps)
            and inner_steps == multiple_imitation_gradient_K(c, eta),
            "interior optima (Assumption 3)": interior_optima(problem, result.theta_stars)}


def multiple_imitation_gradient_theorem(problem, c: TheoryConstants, iterations: int = 100,
                                        eta: float | None = None, theta1=None) -> TheoremCheck:
    """Theorem 4: λ < 1, λ log 4 < ψ^{3/2}, η < η_max and K = ⌈(1/η + α) log 4/(2α)⌉ ⇒
    R_D ≤ γD²/(1 − 4β²η²γ³K²/α³). Runs MIG (K steps of size η each); measured = R_D.

    Applicable only when every θ*_n of the run is interior (Assumption 3): the proof's last step
    f_n(θ_n) − f_n(θ*_n) ≤ (γ/2)‖θ_n − θ*_n‖² needs ∇f_n(θ*_n) = 0, and with θ*_n at a corner of Θ
    the bound does fail (theory_checks --full finds such a system). Status "undefined" when the
    denominator is ≤ 0 although the conditions hold (the ceiling in K;
    :func:`multiple_imitation_gradient_denominator`).
    """
    from ..algorithms import MultipleImitationGradient

    if not multiple_imitation_gradient_condition(c):
        return _check("Multiple Imitation Gradient theorem", math.nan, math.inf,
                      {"λ < 1 and λ log 4 < ψ^{3/2}": False},
                      f"conditions fail: λ log 4 = {c.lam * LOG4:.4g}, ψ^1.5 = {c.psi ** 1.5:.4g}")
    eta = _mig_eta(c, eta)
    K = multiple_imitation_gradient_K(c, eta)
    result = _run(problem, MultipleImitationGradient(eta, K), iterations, theta1=theta1)
    denom = multiple_imitation_gradient_denominator(c, eta, K)
    return _check("Multiple Imitation Gradient theorem", result.dynamic_regret,
                  multiple_imitation_gradient_bound(c, eta, K), _mig_hypotheses(problem, result, c, eta, K),
                  f"η = {eta:.6g} (< {multiple_imitation_gradient_eta_max(c):.6g}), K = {K}, N = {iterations}, "
                  f"1 − 4β²η²γ³K²/α³ = {denom:.4g}" + (" ≤ 0: bound undefined" if denom <= 0 else ""))


def multiple_imitation_gradient_convergence(problem, c: TheoryConstants, theta_star, iterations: int = 100,
                                            eta: float | None = None, theta1=None) -> list[TheoremCheck]:
    """Theorem 4's second claim: f_n(θ_n) − f_n(θ*_n) → 0 and θ_n converges (to the fixed point θ*).

    From the proof: ‖θ_{n+1} − θ*_n‖ ≤ ½‖θ_n − θ*_n‖ (Lemma 7), ‖θ*_{n+1} − θ*_n‖ ≤ (βηγK/α)‖θ_n − θ*_n‖
    and ‖θ_{n+1} − θ_n‖ ≤ ηγK‖θ_n − θ*_n‖, so q = ½ + βηγK/α; the proof needs 1 > 2βηγK/α (q < 1),
    which it says the condition on η ensures — where it does not, the bounds are undefined. Two checks
    (regret, iterates), worst n each.
    """
    from ..algorithms import MultipleImitationGradient

    if not multiple_imitation_gradient_condition(c):
        return [_check("Multiple Imitation Gradient convergence", math.nan, math.inf,
                       {"λ < 1 and λ log 4 < ψ^{3/2}": False})]
    eta = _mig_eta(c, eta)
    K = multiple_imitation_gradient_K(c, eta)
    result = _run(problem, MultipleImitationGradient(eta, K), iterations, theta1=theta1)
    return _convergence_checks("Multiple Imitation Gradient convergence", problem, result, theta_star, c,
                               multiple_imitation_gradient_factor(c, eta, K), eta * c.gamma * K,
                               _mig_hypotheses(problem, result, c, eta, K))


def mig_halving(problem, result, c: TheoryConstants) -> TheoremCheck:
    """Lemma 7's intermediate result: ‖θ_{n+1} − θ*_n‖ ≤ ½‖θ_n − θ*_n‖ for MIG with η < 1/γ and
    K ≥ ⌈(1/η + α) log 4/(2α)⌉ (K applications of Lemma 6; no interior optimum needed). Worst n of the
    run; iterations with ‖θ_n − θ*_n‖ at the solver's accuracy are skipped."""
    a = result.algorithm or {}
    eta, K = a.get("eta"), a.get("K")
    hyp = {"a MIG run without AOR": _is_run_of(result, "mig") and not a.get("divide_eta_by_K"),
           "η < 1/γ": eta is not None and eta < 1 / c.gamma,
           "K ≥ ⌈(1/η + α) log 4/(2α)⌉": eta is not None and K is not None and eta > 0
           and K >= multiple_imitation_gradient_K(c, eta)}
    T, S = result.thetas, result.theta_stars
    scale = 1e-9 * (1 + float(np.max(np.abs(S))))
    checks = [_check("MIG halving", float(np.linalg.norm(T[n + 1] - S[n])), 0.5 * float(np.linalg.norm(T[n] - S[n])),
                     hyp, f"n = {n + 1}") for n in range(len(T) - 1) if np.linalg.norm(T[n] - S[n]) > scale]
    if not checks:
        return _check("MIG halving", 0.0, 0.0, hyp, "every θ_n is already at θ*_n")
    return _worst(checks, "MIG halving", f"‖θ_(n+1) − θ*_n‖ ≤ ½‖θ_n − θ*_n‖, η = {eta:.4g}, K = {K}, worst n")


# -- rates in N ---------------------------------------------------------------------------------------
def growth_exponent(regrets, start_fraction: float = 0.5) -> float:
    """The fitted exponent p of R_D(n) ≈ C n^p: least-squares slope of log R_D(n) on log n over
    n ∈ [start_fraction·N, N]. 0 for a bounded, converged R_D; 1 for linear growth (chattering)."""
    rd = np.cumsum(np.asarray(regrets, dtype=float))
    N = len(rd)
    n = np.arange(1, N + 1)
    keep = n >= max(2, int(math.ceil(start_fraction * N)))
    if keep.sum() < 2 or rd[-1] <= 0:
        return 0.0
    y = np.log(np.maximum(rd[keep], 1e-300))
    return float(np.polyfit(np.log(n[keep]), y, 1)[0])


def dynamic_regret_rate(problem, result, c: TheoryConstants, slack: float = RATE_SLACK) -> TheoremCheck:
    """The rates in N: the fitted growth exponent of R_D(N) (:func:`growth_exponent`) against each
    theorem's — DAgger O(max(1, N^{2λ−1})) (Corollary 2), Imitation Gradient and Multiple Imitation
    Gradient O(1) (Theorems 3, 4) — plus ``slack`` for a finite N. The run's algorithm picks the
    theorem, whose hypotheses are checked (conditions; the theorem's η and K; interior optima for IG/MIG).
    """
    a = result.algorithm or {}
    name = a.get("name")
    if name == "dagger":
        exponent = max(0.0, 2 * c.lam - 1)
        hyp = {"λ < 1": contraction_condition(c), "a DAgger run without AOR": _is_run_of(result, "dagger")}
    elif name == "ig":
        exponent = 0.0
        eta = imitation_gradient_eta(c) if imitation_gradient_condition(c) else math.nan
        hyp = _ig_hypotheses(problem, result, c, eta)
    elif name == "mig":
        exponent = 0.0
        eta = a.get("eta", math.nan)
        K = a.get("K", 0)
        hyp = _mig_hypotheses(problem, result, c, eta, K) if multiple_imitation_gradient_condition(c) \
            else {"λ < 1 and λ log 4 < ψ^{3/2}": False}
    else:
        raise InputError(f"no theorem gives a rate for algorithm {name!r}")
    p = growth_exponent(result.regrets)
    return _check(f"Rate in N ({name})", p, exponent + slack, hyp,
                  f"fitted exponent of R_D(N) over N/2..N = {len(result.regrets)}: {p:.4g}; theorem's {exponent:.4g}")


# -- Section 9: AOR's estimates ------------------------------------------------------------------------
def aor_estimates(problem, result, c: TheoryConstants) -> list[TheoremCheck]:
    """Proposition 1's consequence for AOR (Section 9): λ̂_n = ‖θ*_n − θ*_{n−1}‖/‖θ_n − θ_{n−1}‖ never
    exceeds the certified λ, and β̂_n (Eq. regularity) never exceeds β.

    The runner (with its default ``lambda_reference="resolve"``) compares both losses at the current α_n,
    and α only shifts the Hessian, so the bound for iteration n is β/(α − α₀ + α_n) with α₀ = the problem's ridge weight (α is a lower bound at α₀);
    iterations where that is ≤ 0 are skipped. Worst n of each; any algorithm, with or without AOR.
    """
    alpha0 = problem.alpha
    lam_checks, beta_checks = [], []
    for n, (lh, bh, an) in enumerate(zip(result.lambda_hats, result.beta_hats, result.alphas), start=1):
        a_n = c.alpha - alpha0 + an
        if np.isfinite(lh) and a_n > 0:
            lam_checks.append(_check("AOR λ̂ ≤ λ", lh, c.beta / a_n, {}, f"n = {n}, α_n = {an:.4g}"))
        if np.isfinite(bh):
            beta_checks.append(_check("AOR β̂ ≤ β", bh, c.beta, {}, f"n = {n}"))
    out = []
    if lam_checks:
        out.append(_worst(lam_checks, "AOR λ̂ ≤ λ", f"{len(lam_checks)} estimates, worst n"))
    if beta_checks:
        out.append(_worst(beta_checks, "AOR β̂ ≤ β", f"{len(beta_checks)} estimates, worst n"))
    return out


# -- Section 7 and the appendix: supporting lemmas ------------------------------------------------------
def strong_convexity_lemma(problem, theta_gen, theta, c: TheoryConstants) -> TheoremCheck:
    """Lemma 3: f(θ) − f(θ*) ≥ (α/2)‖θ − θ*‖² for f = f_{θ'} and θ* = argmin_Θ f (a lower bound)."""
    loss = problem.loss_at(np.asarray(theta_gen, dtype=float))
    sol = loss.argmin(problem.theta_set)
    th = np.asarray(theta, dtype=float)
    return _check("Strong convexity lemma", loss.excess(th, sol), 0.5 * c.alpha * float(np.sum((th - sol.theta) ** 2)),
                  {}, kind="lower")


def path_variation_lemma(problem, result, c: TheoryConstants) -> TheoremCheck:
    """Lemma 4: for Imitation Gradient with step η, V(θ*_{1:N}) ≤ η(βγ/α) Σ_n ‖θ_n − θ*_n‖.

    Hypotheses tested: the run is Imitation Gradient with a constant η (read from the run), and every
    θ*_n is interior (Assumption 3, used for ∇f_n(θ*_n) = 0).
    """
    eta = (result.algorithm or {}).get("eta", math.nan)
    hyp = {"an IG run": _is_run_of(result, "ig", eta=eta),
           "interior optima (Assumption 3)": interior_optima(problem, result.theta_stars)}
    dist = float(np.sum(np.linalg.norm(result.thetas - result.theta_stars, axis=1)))
    return _check("Path-variation lemma", result.path_variation, eta * c.beta * c.gamma / c.alpha * dist, hyp,
                  f"η = {eta:.6g}")


def series_bound_lemma(problem, result, c: TheoryConstants) -> TheoremCheck:
    """Lemma 5: Σ‖θ_n − θ*_n‖ ≤ ‖θ_1 − θ*_1‖ + ρΣ‖θ_n − θ*_n‖ + V(θ*_{1:N}), ρ = (1 − αη + γ²η²)^{1/2},
    for Imitation Gradient (η read from the run; interior optima, Assumption 3, tested)."""
    eta = (result.algorithm or {}).get("eta", math.nan)
    hyp = {"an IG run": _is_run_of(result, "ig", eta=eta),
           "interior optima (Assumption 3)": interior_optima(problem, result.theta_stars)}
    d = np.linalg.norm(result.thetas - result.theta_stars, axis=1)
    rho = imitation_gradient_rho(c, eta) if np.isfinite(eta) else math.nan
    return _check("Series-bound lemma", float(d.sum()), float(d[0] + rho * d.sum() + result.path_variation), hyp,
                  f"ρ = {rho:.6g}")


def decreasing_distance_lemma(problem, theta_gen, theta_prime, eta: float, c: TheoryConstants) -> TheoremCheck:
    """Lemma 6: for η < 1/γ, θ̂ = P_Θ(θ' − η∇f_n(θ')) has ‖θ̂ − θ*_n‖² ≤ (1 − 2α/(1/η + α))‖θ' − θ*_n‖²."""
    loss = problem.loss_at(np.asarray(theta_gen, dtype=float))
    star = loss.argmin(problem.theta_set).theta
    tp = np.asarray(theta_prime, dtype=float)
    hat = problem.theta_set.project(tp - eta * loss.grad(tp))
    factor = 1 - 2 * c.alpha / (1 / eta + c.alpha)
    return _check("Decreasing-distance lemma", float(np.sum((hat - star) ** 2)), factor * float(np.sum((tp - star) ** 2)),
                  {"η < 1/γ": eta < 1 / c.gamma}, f"η = {eta:.6g}")


def zhang_theorem_3(problem, result, c: TheoryConstants) -> TheoremCheck:
    """Lemma 7 (Zhang et al. 2017, Theorem 3): η < 1/γ, K = ⌈(1/η + α) log 4/(2α)⌉ ⇒
    R_D ≤ 2γS(θ*_{1:N}) + γ‖θ_1 − θ*_1‖² for Multiple Imitation Gradient.

    η and K are read from the run. Hypotheses tested: a MIG run, η < 1/γ, K at least the lemma's, and
    interior optima (Assumption 3: the last step f_n(θ_n) − f_n(θ*_n) ≤ (γ/2)‖θ_n − θ*_n‖² needs
    ∇f_n(θ*_n) = 0).
    """
    a = result.algorithm or {}
    eta, K = a.get("eta", math.nan), a.get("K", 0)
    hyp = {"a MIG run": _is_run_of(result, "mig", eta=eta) and not a.get("divide_eta_by_K"),
           "η < 1/γ": eta < 1 / c.gamma,
           "K ≥ ⌈(1/η + α) log 4/(2α)⌉": eta > 0 and K >= multiple_imitation_gradient_K(c, eta),
           "interior optima (Assumption 3)": interior_optima(problem, result.theta_stars)}
    d1 = float(np.sum((result.thetas[0] - result.theta_stars[0]) ** 2))
    return _check("Zhang et al. Theorem 3", result.dynamic_regret,
                  2 * c.gamma * result.squared_path_variation + c.gamma * d1, hyp, f"η = {eta:.6g}, K = {K}")


def strong_monotonicity(problem, theta, theta_hat, c: TheoryConstants) -> TheoremCheck:
    """Section 6.5: ⟨∇f_θ(θ) − ∇f_θ̂(θ̂), θ − θ̂⟩ ≥ (α − β)‖θ − θ̂‖² (a lower bound).

    The inequality holds for any α and β (α-strong convexity in θ plus β-Lipschitz continuity in θ'),
    so the check always applies; when α > β it says the map θ ↦ ∇f_θ(θ) of the variational inequality
    is (α − β)-strongly monotone (Cheng et al. 2019), the paper's statement.
    """
    a, b = np.asarray(theta, dtype=float), np.asarray(theta_hat, dtype=float)
    inner = float((problem.loss_at(a).grad(a) - problem.loss_at(b).grad(b)) @ (a - b))
    return _check("Strong monotonicity (VI)", inner, (c.alpha - c.beta) * float(np.sum((a - b) ** 2)), {},
                  "strongly monotone (α > β)" if c.alpha > c.beta else "α ≤ β: the inequality only", kind="lower")
