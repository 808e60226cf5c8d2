"""Every result of Sections 6–7 and the appendix as a named function returning (measured, bound).

In the PEPit style each check returns a :class:`TheoremCheck` with the measured quantity, the bound
the paper proves, whether the result's hypotheses hold for the constants supplied (``applicable``)
and ``holds`` (measured ≤ bound, or ≥ for lower-bound claims, up to a relative tolerance for
rounding). The constants (:class:`TheoryConstants`) should be valid ones — α a lower bound, γ, β, G
upper bounds (e.g. certified ones from :mod:`regretlab.theory.certified`) — then every applicable
check must hold.

Closed-form parts (conditions, step sizes, bounds) are plain functions of the constants:
:func:`contraction_condition`, :func:`imitation_gradient_condition`, :func:`imitation_gradient_eta`,
:func:`imitation_gradient_bound`, :func:`multiple_imitation_gradient_condition`,
:func:`multiple_imitation_gradient_eta_max`, :func:`multiple_imitation_gradient_K`,
:func:`multiple_imitation_gradient_bound`, :func:`cheng_boots_bound`, :func:`dagger_regret_bound`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from ..problems.linear import LinearSystem
from ..regret import merit
from .fixedpoint import best_response, find_fixed_points

LOG4 = math.log(4.0)
#: relative slack allowed when comparing a measured value to a bound (floating-point rounding)
RTOL = 1e-9
#: MIG uses this fraction of the theorem's strict upper limit on η by default
MIG_ETA_FRACTION = 0.5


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
    """ρ = (1 − αη + γ²η²)^{1/2} (Lemma 4, series bound)."""
    return math.sqrt(max(1.0 - c.alpha * eta + c.gamma ** 2 * eta ** 2, 0.0))


def imitation_gradient_bound(c: TheoryConstants, eta: float | None = None) -> float:
    """R_D ≤ GD/(1 − ρ − ηβγ/α) (Theorem 3's proof, Eq. ogd-parameter-diff); inf if the denominator ≤ 0."""
    eta = imitation_gradient_eta(c) if eta is None else eta
    denom = 1.0 - imitation_gradient_rho(c, eta) - eta * c.beta * c.gamma / c.alpha
    return c.G * c.D / denom if denom > 0 else math.inf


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


def multiple_imitation_gradient_bound(c: TheoryConstants, eta: float, K: int) -> float:
    """R_D ≤ γD²/(1 − 4β²η²γ³K²/α³) (Theorem 4's proof); inf if the denominator ≤ 0."""
    denom = 1.0 - 4 * c.beta ** 2 * eta ** 2 * c.gamma ** 3 * K ** 2 / c.alpha ** 3
    return c.gamma * c.D ** 2 / denom if denom > 0 else math.inf


def cheng_boots_bound(c: TheoryConstants, n: int) -> float:
    """f_n(θ_n) − f_n(θ*_n) ≤ (λe^{1−λ}G)² / (2α n^{2(1−λ)}) (Cheng & Boots 2018, Theorem 2)."""
    lam = c.lam
    return (lam * math.exp(1 - lam) * c.G) ** 2 / (2 * c.alpha * n ** (2 * (1 - lam)))


def dagger_regret_bound(c: TheoryConstants, N: int) -> float:
    """R_D ≤ Σ_{n≤N} (λe^{1−λ}G)²/(2αn^{2(1−λ)}) = O(max(1, N^{2λ−1})) (Corollary 2, DAgger)."""
    return float(sum(cheng_boots_bound(c, n) for n in range(1, N + 1)))


# -- the check record --------------------------------------------------------------------------------
@dataclass
class TheoremCheck:
    """A measured quantity against the paper's bound. ``kind``: "upper" (measured ≤ bound) or "lower"."""

    name: str
    measured: float
    bound: float
    applicable: bool
    detail: str = ""
    kind: str = "upper"

    @property
    def holds(self) -> bool:
        """measured ≤ bound (or ≥ for a lower bound) up to rounding; vacuously true when inapplicable."""
        if not self.applicable:
            return True
        if self.kind == "upper":
            return self.measured <= self.bound + RTOL * (abs(self.bound) + abs(self.measured)) + 1e-12
        return self.measured >= self.bound - RTOL * (abs(self.bound) + abs(self.measured)) - 1e-12

    @property
    def ratio(self) -> float:
        """measured/bound for an upper bound, bound/measured for a lower bound (≤ 1 when it holds)."""
        num, den = (self.measured, self.bound) if self.kind == "upper" else (self.bound, self.measured)
        if den == 0:
            return 0.0 if num <= 1e-12 else math.inf
        if not math.isfinite(den):
            return 0.0
        return num / den

    def as_tuple(self) -> tuple[float, float]:
        """(measured, bound), as PEPit's examples return them."""
        return self.measured, self.bound


def _run(system, algorithm, iterations, theta1=None):
    from ..runner import run

    return run(system, algorithm, iterations, theta1=theta1)


# -- Section 6.1 ------------------------------------------------------------------------------------------
def proposition_1(system: LinearSystem, theta, theta_hat, c: TheoryConstants) -> TheoremCheck:
    """Proposition 1: ‖θ* − θ̂*‖ ≤ λ‖θ − θ̂‖ for the best responses θ* = F(θ), θ̂* = F(θ̂)."""
    a, b = np.asarray(theta, dtype=float), np.asarray(theta_hat, dtype=float)
    measured = float(np.linalg.norm(best_response(system, a) - best_response(system, b)))
    return TheoremCheck("Proposition 1", measured, c.lam * float(np.linalg.norm(a - b)), True,
                        f"λ = {c.lam:.6g}")


def corollary_1(system: LinearSystem, c: TheoryConstants, n_starts: int = 12, seed: int = 0) -> TheoremCheck:
    """Corollary 1: λ < 1 ⇒ exactly one fixed point θ* = F(θ*). measured = number of fixed points found."""
    points = find_fixed_points(system, n_starts=n_starts, seed=seed)
    applicable = contraction_condition(c)
    return TheoremCheck("Corollary 1", float(len(points)), 1.0, applicable,
                        f"{len(points)} fixed point(s) found; λ = {c.lam:.6g}")


def proposition_2(system: LinearSystem, algorithm, theta_star, iterations: int = 5, tol: float = 1e-8) -> TheoremCheck:
    """Proposition 2: started at a fixed point θ*, DAgger/IG/MIG stay there. measured = max_n ‖θ_n − θ*‖.

    The bound is the numerical tolerance ``tol``·(1 + ‖θ*‖) (exactly 0 in exact arithmetic).
    """
    x = np.asarray(theta_star, dtype=float)
    result = _run(system, algorithm, iterations, theta1=x)
    drift = float(np.max(np.linalg.norm(result.thetas - x, axis=1)))
    return TheoremCheck("Proposition 2", drift, tol * (1 + float(np.linalg.norm(x))), True,
                        f"{algorithm.name}, {iterations} iterations from θ*")


def theorem_1(system: LinearSystem, result, theta_star, c: TheoryConstants) -> TheoremCheck:
    """Theorem 1 (sublinear R_D ⇒ a subsequence converges to θ*), quantitatively through the merit v.

    v(θ) ≥ (α/2)‖θ − F(θ)‖² and ‖θ − θ*‖ ≤ ‖θ − F(θ)‖/(1 − λ), so ‖θ − θ*‖ ≤ √(2v(θ)/α)/(1 − λ): the
    level sets Ω_δ of v shrink to θ*. Checked at every θ_n of the run (worst ratio reported).
    """
    x = np.asarray(theta_star, dtype=float)
    applicable = contraction_condition(c)
    worst = None
    for th in result.thetas:
        v = merit(system, th)
        bound = math.sqrt(2 * v / c.alpha) / (1 - c.lam) if applicable else math.inf
        chk = TheoremCheck("Theorem 1", float(np.linalg.norm(th - x)), bound, applicable)
        if worst is None or chk.ratio > worst.ratio:
            worst = chk
    worst.detail = "‖θ_n − θ*‖ ≤ √(2v(θ_n)/α)/(1 − λ), worst n"
    return worst


def theorem_1_converse(system: LinearSystem, result, theta_star, c: TheoryConstants) -> TheoremCheck:
    """Theorem 1, converse (θ_n → θ* ⇒ sublinear R_D): v(θ) ≤ G(1 + λ)‖θ − θ*‖ (v is Lipschitz at θ*).

    Since r_n = v(θ_n), R_D/N → 0 when θ_n → θ*. Checked at every θ_n (worst ratio), plus R_D = Σv(θ_n).
    """
    x = np.asarray(theta_star, dtype=float)
    worst = None
    vs = []
    for th in result.thetas:
        v = merit(system, th)
        vs.append(v)
        chk = TheoremCheck("Theorem 1 (converse)", v, c.G * (1 + c.lam) * float(np.linalg.norm(th - x)), True)
        if worst is None or chk.ratio > worst.ratio:
            worst = chk
    gap = abs(float(np.sum(vs)) - result.dynamic_regret)
    worst.detail = f"v(θ_n) ≤ G(1+λ)‖θ_n − θ*‖, worst n; |R_D − Σ v(θ_n)| = {gap:.3g}"
    return worst


# -- Section 6.2: DAgger ---------------------------------------------------------------------------------
def cheng_boots_theorem_2(result, c: TheoryConstants) -> TheoremCheck:
    """Cheng & Boots (2018), Theorem 2, for DAgger: f_n(θ_n) − f_n(θ*_n) ≤ (λe^{1−λ}G)²/(2αn^{2(1−λ)}).

    Worst ratio over n ≥ 2 of a DAgger run: θ_1 is arbitrary (with β = 0 the bound is 0 while
    f_1(θ_1) − f_1(θ*_1) is not), the bound concerns the policies DAgger produces.
    """
    worst = None
    for n, r in enumerate(result.regrets[1:], start=2):
        chk = TheoremCheck("Cheng-Boots Theorem 2", float(r), cheng_boots_bound(c, n), contraction_condition(c),
                           f"n = {n}, λ = {c.lam:.4g}")
        if worst is None or chk.ratio > worst.ratio:
            worst = chk
    if worst is None:
        return TheoremCheck("Cheng-Boots Theorem 2", 0.0, 0.0, False, "needs N ≥ 2")
    return worst


def dagger_corollary(result, c: TheoryConstants) -> TheoremCheck:
    """Corollary 2 (DAgger): R_D ≤ r_1 + Σ_{n≥2} (λe^{1−λ}G)²/(2αn^{2(1−λ)}) = O(max(1, N^{2λ−1})),
    so R_D/N = O(max(N⁻¹, N^{2λ−2})). (r_1 = f_1(θ_1) − f_1(θ*_1) of the arbitrary θ_1 is kept as is.)"""
    N = len(result.regrets)
    bound = float(result.regrets[0]) + sum(cheng_boots_bound(c, n) for n in range(2, N + 1))
    return TheoremCheck("DAgger corollary", result.dynamic_regret, bound, contraction_condition(c),
                        f"N = {N}, rate exponent max(−1, 2λ − 2) = {max(-1.0, 2 * c.lam - 2):.4g}")


# -- Section 6.3: Imitation Gradient ------------------------------------------------------------------
def imitation_gradient_theorem(system: LinearSystem, c: TheoryConstants, iterations: int = 200,
                               theta1=None) -> TheoremCheck:
    """Theorem 3: λ < 1, 2λ < ψ and η = α(α² − 2γβ)/(2γ²(α² − β²)) ⇒ R_D ≤ GD/(1 − ρ − ηβγ/α).

    Runs Imitation Gradient with that η; measured = R_D. The proof also uses Assumption 3 (interior
    optima, ∇f_n(θ*_n) = 0): the check is applicable only when every θ*_n of the run is interior.
    """
    from ..algorithms import ImitationGradient

    applicable = imitation_gradient_condition(c)
    if not applicable:
        return TheoremCheck("Imitation Gradient theorem", math.nan, math.inf, False,
                            f"conditions fail: λ = {c.lam:.4g}, 2λ = {2 * c.lam:.4g}, ψ = {c.psi:.4g}")
    eta = imitation_gradient_eta(c)
    result = _run(system, ImitationGradient(eta), iterations, theta1=theta1)
    interior = _all_interior(system, result.theta_stars)
    return TheoremCheck("Imitation Gradient theorem", result.dynamic_regret, imitation_gradient_bound(c, eta),
                        interior, f"η = {eta:.6g}, N = {iterations}, interior optima (Assumption 3): {interior}")


def multiple_imitation_gradient_theorem(system: LinearSystem, c: TheoryConstants, iterations: int = 100,
                                        eta: float | None = None, theta1=None) -> TheoremCheck:
    """Theorem 4: λ < 1, λ log 4 < ψ^{3/2}, η < η_max and K = ⌈(1/η + α) log 4/(2α)⌉ ⇒
    R_D ≤ γD²/(1 − 4β²η²γ³K²/α³). Runs MIG (K steps of size η each); measured = R_D.

    Applicable only when every θ*_n of the run is interior (Assumption 3): the proof's last step
    f_n(θ_n) − f_n(θ*_n) ≤ (γ/2)‖θ_n − θ*_n‖² needs ∇f_n(θ*_n) = 0, and with θ*_n at a corner of Θ
    the bound does fail (theory_checks --full finds such a system).
    """
    from ..algorithms import MultipleImitationGradient

    applicable = multiple_imitation_gradient_condition(c)
    if not applicable:
        return TheoremCheck("Multiple Imitation Gradient theorem", math.nan, math.inf, False,
                            f"conditions fail: λ log 4 = {c.lam * LOG4:.4g}, ψ^1.5 = {c.psi ** 1.5:.4g}")
    eta_max = multiple_imitation_gradient_eta_max(c)
    eta = MIG_ETA_FRACTION * eta_max if eta is None else eta
    if not 0 < eta < eta_max:
        raise InputError(f"Theorem 4 needs 0 < η < {eta_max:.6g}, got {eta}")
    K = multiple_imitation_gradient_K(c, eta)
    result = _run(system, MultipleImitationGradient(eta, K), iterations, theta1=theta1)
    interior = _all_interior(system, result.theta_stars)
    return TheoremCheck("Multiple Imitation Gradient theorem", result.dynamic_regret,
                        multiple_imitation_gradient_bound(c, eta, K), interior,
                        f"η = {eta:.6g} (< {eta_max:.6g}), K = {K}, N = {iterations}, "
                        f"interior optima (Assumption 3): {interior}")


def _all_interior(system, theta_stars) -> bool:
    ts = system.theta_set
    from ..sets import Ball, Box

    if isinstance(ts, Box):
        span = 1e-9 * (1 + ts.upper - ts.lower)
        return bool(np.all((theta_stars > ts.lower + span) & (theta_stars < ts.upper - span)))
    if isinstance(ts, Ball):
        return bool(np.all(np.linalg.norm(theta_stars - ts.center, axis=1) < ts.radius * (1 - 1e-9)))
    return True


# -- Section 7 and the appendix: supporting lemmas ------------------------------------------------------
def strong_convexity_lemma(system: LinearSystem, theta_gen, theta, c: TheoryConstants) -> TheoremCheck:
    """Lemma 3: f(θ) − f(θ*) ≥ (α/2)‖θ − θ*‖² for f = f_{θ'} and θ* = argmin_Θ f (a lower bound)."""
    loss = system.loss_at(np.asarray(theta_gen, dtype=float))
    sol = loss.argmin(system.theta_set)
    th = np.asarray(theta, dtype=float)
    return TheoremCheck("Strong convexity lemma", loss.excess(th, sol),
                        0.5 * c.alpha * float(np.sum((th - sol.theta) ** 2)), True, kind="lower")


def path_variation_lemma(result, c: TheoryConstants, eta: float) -> TheoremCheck:
    """Lemma 4: for Imitation Gradient, V(θ*_{1:N}) ≤ η(βγ/α) Σ_n ‖θ_n − θ*_n‖ (uses Assumption 3)."""
    dist = float(np.sum(np.linalg.norm(result.thetas - result.theta_stars, axis=1)))
    return TheoremCheck("Path-variation lemma", result.path_variation, eta * c.beta * c.gamma / c.alpha * dist, True,
                        f"η = {eta:.6g}")


def series_bound_lemma(result, c: TheoryConstants, eta: float) -> TheoremCheck:
    """Lemma 5: Σ‖θ_n − θ*_n‖ ≤ ‖θ_1 − θ*_1‖ + ρΣ‖θ_n − θ*_n‖ + V(θ*_{1:N}), ρ = (1 − αη + γ²η²)^{1/2}."""
    d = np.linalg.norm(result.thetas - result.theta_stars, axis=1)
    rho = imitation_gradient_rho(c, eta)
    return TheoremCheck("Series-bound lemma", float(d.sum()), float(d[0] + rho * d.sum() + result.path_variation),
                        True, f"ρ = {rho:.6g}")


def decreasing_distance_lemma(system: LinearSystem, theta_gen, theta_prime, eta: float,
                              c: TheoryConstants) -> TheoremCheck:
    """Lemma 6: for η < 1/γ, θ̂ = P_Θ(θ' − η∇f_n(θ')) has ‖θ̂ − θ*_n‖² ≤ (1 − 2α/(1/η + α))‖θ' − θ*_n‖²."""
    loss = system.loss_at(np.asarray(theta_gen, dtype=float))
    star = loss.argmin(system.theta_set).theta
    tp = np.asarray(theta_prime, dtype=float)
    hat = system.theta_set.project(tp - eta * loss.grad(tp))
    factor = 1 - 2 * c.alpha / (1 / eta + c.alpha)
    return TheoremCheck("Decreasing-distance lemma", float(np.sum((hat - star) ** 2)),
                        factor * float(np.sum((tp - star) ** 2)), eta < 1 / c.gamma, f"η = {eta:.6g}")


def zhang_theorem_3(result, c: TheoryConstants, eta: float, K: int) -> TheoremCheck:
    """Lemma 7 (Zhang et al. 2017, Theorem 3): η < 1/γ, K = ⌈(1/η + α) log 4/(2α)⌉ ⇒
    R_D ≤ 2γS(θ*_{1:N}) + γ‖θ_1 − θ*_1‖² for Multiple Imitation Gradient."""
    d1 = float(np.sum((result.thetas[0] - result.theta_stars[0]) ** 2))
    applicable = eta < 1 / c.gamma and K >= multiple_imitation_gradient_K(c, eta)
    return TheoremCheck("Zhang et al. Theorem 3", result.dynamic_regret,
                        2 * c.gamma * result.squared_path_variation + c.gamma * d1, applicable,
                        f"η = {eta:.6g}, K = {K}")


def strong_monotonicity(system: LinearSystem, theta, theta_hat, c: TheoryConstants) -> TheoremCheck:
    """Section 6.5: F(θ) = ∇f_θ(θ) is (α − β)-strongly monotone:
    ⟨∇f_θ(θ) − ∇f_θ̂(θ̂), θ − θ̂⟩ ≥ (α − β)‖θ − θ̂‖² (a lower bound; applicable when α > β)."""
    a, b = np.asarray(theta, dtype=float), np.asarray(theta_hat, dtype=float)
    inner = float((system.loss_at(a).grad(a) - system.loss_at(b).grad(b)) @ (a - b))
    return TheoremCheck("Strong monotonicity (VI)", inner, (c.alpha - c.beta) * float(np.sum((a - b) ** 2)),
                        True, "strongly monotone when α > β" if c.alpha > c.beta else "α ≤ β: only the inequality",
                        kind="lower")
