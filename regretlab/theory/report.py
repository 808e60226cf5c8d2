"""`regretlab check`: the constants, conditions, step sizes and fixed points of a system (docs/cli-json.md).

:func:`analyze` computes everything into a :class:`TheoryReport`; :func:`check_system` returns exactly
the JSON object of docs/cli-json.md (``regretlab check --json``); :func:`format_report` is the readable
report (how each constant was obtained, which results apply and why, the spectral-radius range).

Interval semantics (docs/cli-json.md): each constant's true value over Θ lies in [lower, upper]. α's upper
and γ's, β's, G's lower ends are attained values (witnesses); the other ends are certified bounds
(:mod:`regretlab.theory.certified`) when ``certified`` is true. A ``null`` end is unknown (e.g. infinite
on Θ = R^d). ``conditions`` are true only when certified, false when refuted by witnesses, null
otherwise. Beyond these keys each constant reports the ``method`` that certified it, its ``witness``
(the attained value and where), and ``tight`` (bound within ``rel_tol`` of the witness); the top level
adds the closed-loop spectral-radius range over Θ and a ``diagnosis`` (:mod:`regretlab.theory.diagnosis`).
"""

from __future__ import annotations

import math
import time
from dataclasses import asdict, dataclass, field

import numpy as np

from ..errors import RegretlabError
from ..problems.linear import LinearSystem
from ..sets import Free
from . import parallel
from . import theorems as T
from .certified import CertifiedBound, certified_constants
from .constants import NumericConstants, Witness, numeric_constants
from .pointwise import HEAVY_EVALUATION
from .diagnosis import Diagnosis, SpectralRange, diagnose, spectral_radius_range
from .fixedpoint import (FixedPoint, FixedPointSearch, Modulus, contraction_modulus, default_starts,
                         search_fixed_points)
from .rollout import rollout_bytes

#: the constants of Assumptions 1–4, in the order of the report
NAMES = ("alpha", "gamma", "beta", "G")
#: a witness must exceed a threshold by this relative margin to refute a condition
REFUTE_MARGIN = 1e-9
#: work (bytes of exact first derivatives of the rollout) the contraction modulus and the fixed-point search
#: may each use; a system whose single evaluation is large gets fewer samples and evaluations
SEARCH_WORK = 2 ** 29



@dataclass
class Interval:
    """An interval [lower, upper] containing a constant (None: that end is unknown); ``certified`` when
    the rigorous end comes from :mod:`regretlab.theory.certified`, ``method`` names the route that gave
    it, ``witness`` is the attained other end, ``how`` says how the ends were found."""

    lower: float | None
    upper: float | None
    certified: bool = False
    how: str = ""
    method: str = ""
    witness: Witness | None = None
    tight: bool = False
    note: str = ""


@dataclass
class TheoryReport:
    """Everything `regretlab check` computes; ``to_json()`` is the docs/cli-json.md object."""

    system: LinearSystem
    numeric: NumericConstants
    certified: dict[str, CertifiedBound]
    constants: dict[str, Interval]
    lam: Interval
    psi: Interval
    modulus: Modulus
    search: FixedPointSearch
    conditions: dict[str, bool | None]
    reasons: dict[str, str]
    step_sizes: dict[str, float | int | None]
    seconds: dict[str, float] = field(default_factory=dict)
    symbolic: str | None = None
    spectral: SpectralRange | None = None
    diagnosis: Diagnosis = field(default_factory=Diagnosis)

    @property
    def fixed_points(self) -> list[FixedPoint]:
        """The fixed points θ* = F(θ*) the search found."""
        return self.search.points

    @property
    def all_fixed_points_found(self) -> bool | None:
        """True when Corollary 1 proves the single point found is the only one (λ < 1 certified), else
        None: a search that finds points does not prove there are no others."""
        if self.conditions.get("contraction") is True and len(self.fixed_points) == 1:
            return True
        return None

    @property
    def safe_constants(self) -> T.TheoryConstants | None:
        """The conservative constants (α lower, γ, β, G upper) when all are certified and α > 0, else None
        (α = 0, e.g. ridge weight 0 and states on a subspace: Assumption 1 fails, no theorem applies)."""
        c = self.constants
        if not all(c[k].certified for k in ("alpha", "gamma", "beta", "G")) or not c["alpha"].lower > 0:
            return None
        return T.TheoryConstants(c["alpha"].lower, c["gamma"].upper, c["beta"].upper, c["G"].upper,
                                 _finite(self.system.theta_set.diameter) or math.inf)

    def to_json(self) -> dict:
        """Exactly the JSON object of ``regretlab check --json`` (docs/cli-json.md); the key ``symbolic``
        (the formulas as text) only when the report was made with ``symbolic=True``."""
        c = self.constants
        D = self.system.theta_set.diameter
        return {
            "dimension": self.system.dim,
            "constants": {
                **{k: {"lower": _num(c[k].lower), "upper": _num(c[k].upper), "certified": bool(c[k].certified),
                       "method": c[k].method, "tight": bool(c[k].tight), "note": c[k].note,
                       "witness": None if c[k].witness is None else c[k].witness.to_dict()}
                   for k in ("alpha", "gamma", "beta", "G")},
                "D": _num(D),
            },
            "lambda": {"lower": _num(self.lam.lower), "upper": _num(self.lam.upper)},
            "psi": {"lower": _num(self.psi.lower), "upper": _num(self.psi.upper)},
            "contraction_modulus": {"lower": _num(self._modulus_lower()), "upper": _num(self._modulus_upper())},
            "fixed_points": [{k: (_num(v) if isinstance(v, float) else v) for k, v in p.to_dict().items()}
                             for p in self.fixed_points],
            "fixed_point_search": {**self.search.to_dict(), "all_found": self.all_fixed_points_found},
            "conditions": dict(self.conditions),
            "step_sizes": {k: (_num(v) if isinstance(v, float) else v) for k, v in self.step_sizes.items()},
            "closed_loop_spectral_radius": None if self.spectral is None else self.spectral.to_dict(),
            "diagnosis": list(self.diagnosis.messages),
            **({"symbolic": self.symbolic} if self.symbolic is not None else {}),
        }

    def _modulus_lower(self) -> float | None:
        vals = [self.modulus.value] + [p.modulus for p in self.fixed_points]
        vals = [v for v in vals if v is not None and np.isfinite(v)]
        return max(vals) if vals else None

    def _modulus_upper(self) -> float | None:
        """Proposition 1: F is λ-Lipschitz, so a certified λ upper bound bounds the modulus."""
        c = self.constants
        if c["alpha"].certified and c["beta"].certified:
            return self.lam.upper
        return None


def _num(x):
    """JSON-safe number: None for None/NaN/inf."""
    if x is None:
        return None
    x = float(x)
    return x if math.isfinite(x) else None


def _finite(x):
    return x if x is not None and math.isfinite(x) else None


def _div(a, b):
    if a is None or b is None or b <= 0 or not math.isfinite(a) or not math.isfinite(b):
        return None
    return a / b


#: a certified end may pass the attained end by this relative amount from rounding alone
ROUNDING = 1e-9


def _order_within_rounding(iv: Interval, bound_end: str) -> None:
    """lower ≤ upper: where the bound (``bound_end``, "lower" or "upper") and the attained witness cross
    by rounding only — e.g. α's lower bound is the ridge weight and the attained λ_min(2G + α) comes out
    a few ulps below it when G is singular — the true value is the bound: both ends become it."""
    lo, hi = iv.lower, iv.upper
    if lo is None or hi is None or lo <= hi or lo - hi > ROUNDING * max(abs(lo), abs(hi)):
        return
    iv.lower = iv.upper = lo if bound_end == "lower" else hi


def _unbounded(system: LinearSystem) -> bool:
    """On Θ = R^d the statistics are non-constant polynomials in θ' (N ≥ 2, B ≠ 0 and P_1 = E s₁s₁ᵀ ≠ 0, or
    N ≥ 3 and W ≠ 0 with noise): sups are ∞."""
    moving = bool(np.any(system.s1))
    if getattr(system, "noisy", False):
        moving = moving or bool(np.any(system.noise.s1_cov)) or (system.steps >= 3 and bool(np.any(system.noise.W)))
    return system.steps >= 2 and bool(np.any(system.B)) and moving


def analyze(system: LinearSystem, symbolic: bool = False, budget: dict | None = None, rel_tol: float = 0.05,
            seed: int = 0, n_samples: int | None = None, boxes: dict | None = None, jobs: int = 1) -> TheoryReport:
    """Constants (numeric witnesses + certified bounds), λ, ψ, contraction modulus, fixed points, conditions.

    Parameters
    ----------
    system : LinearSystem
        The system to analyze (deterministic or noisy).
    symbolic : bool, default False
        Also derive the exact sympy formulas (``TheoryReport.symbolic``; small systems only).
    budget : dict, optional
        Safety-net seconds per constant of the certified search, keyed by ``"alpha"``, ``"gamma"``,
        ``"beta"``, ``"G"`` (default :data:`~regretlab.theory.certified.DEFAULT_BUDGET`). A search this
        limit stops is said in the constant's note and is not a function of the inputs alone.
    rel_tol : float, default 0.05
        Relative gap between certified bound and witness at which the certified search stops.
    seed : int, default 0
        Seed of the sampled witnesses.
    n_samples : int, optional
        Number of sampled witnesses (default by the system's size).
    boxes : dict, optional
        Box budgets of the certified branch and bound per constant, same keys as ``budget`` (default
        :func:`~regretlab.theory.certified.default_boxes`): the work limit that decides the answer.
    jobs : int, default 1
        With 2 (and a POSIX system with more than one core), the certified constants are computed in a
        forked child process while this one computes the spectral-radius range, the contraction modulus
        and the fixed points (:mod:`regretlab.theory.parallel`); the result is the same either way.

    Returns
    -------
    TheoryReport
        The constants, λ, ψ, fixed points, theorem conditions and diagnosis.
    """
    with np.errstate(all="ignore"):  # unstable closed loops overflow some samples: they become NaN, not noise
        return _analyze(system, symbolic, budget, rel_tol, seed, n_samples, boxes, jobs)


def _analyze(system, symbolic, budget, rel_tol, seed, n_samples, boxes, jobs=1) -> TheoryReport:
    secs = {}
    t = time.perf_counter()
    num = numeric_constants(system, n_samples=n_samples, seed=seed)
    secs["numeric"] = time.perf_counter() - t
    t = time.perf_counter()
    wit = {"alpha": num.alpha.value, "gamma": num.gamma.value, "beta": num.beta.value, "G": num.G.value,
           "spectral_radius": num.spectral_radius[1]}

    def certified(names=NAMES):
        return certified_constants(system, rel_tol=rel_tol, budget=budget, witnesses=wit, boxes=boxes, names=names)

    child = None
    if jobs > 1 and parallel.available():
        # the certified constants in a child, the searches here; when Θ holds a loop with ρ ≥ 1 no robust
        # LMI exists, the constants share nothing, and α, γ (the cheaper ones) are computed here too
        rho = num.spectral_radius[1]
        here = ("alpha", "gamma") if np.isfinite(rho) and rho >= 1 else ()
        there = tuple(k for k in NAMES if k not in here)
        child = parallel.Forked(lambda: {k: asdict(v) for k, v in certified(there).items()})
    else:
        cert = certified()
        secs["certified"] = time.perf_counter() - t
    limits, heavy_note = _search_limits(system)
    try:
        spectral, modulus, search, failures = _searches(system, num, seed, limits, secs)
        if child is not None and here:
            t = time.perf_counter()
            mine = certified(here)
            secs["certified " + ", ".join(here)] = time.perf_counter() - t
    except BaseException:
        if child is not None:
            child.cancel()
        raise
    if child is not None:
        t = time.perf_counter()
        theirs = _collected(child, lambda: certified(there))
        secs["certified (waited for, in parallel)"] = time.perf_counter() - t
        both = {**(mine if here else {}), **theirs}
        cert = {k: both[k] for k in NAMES}

    free = isinstance(system.theta_set, Free)
    constants = {k: _interval(system, k, getattr(num, k), cert[k], free) for k in ("alpha", "gamma", "beta", "G")}
    for k, iv in constants.items():
        _order_within_rounding(iv, "lower" if k == "alpha" else "upper")
    al, au = constants["alpha"].lower, constants["alpha"].upper
    gl, gu = constants["gamma"].lower, constants["gamma"].upper
    bl, bu = constants["beta"].lower, constants["beta"].upper
    lam = Interval(_div(bl, au), _div(bu, al))
    psi = Interval(_div(al, gu), _div(au, gl))

    conditions, reasons = _conditions(system, constants, lam)
    diagnosis = diagnose(system, num, spectral, failures)
    if heavy_note:
        diagnosis.add(heavy_note)
    elif search.budget_exhausted:
        diagnosis.add(f"the fixed-point search stopped at its budget of {search.evaluations} evaluations (sized by "
                      f"work: one exact derivative of the rollout takes {rollout_bytes(system, 1, order=1) / 2**10:.0f} "
                      "KiB at this d): more fixed points may exist")
    report = TheoryReport(system, num, cert, constants, lam, psi, modulus, search, conditions, reasons, {}, secs,
                          spectral=spectral, diagnosis=diagnosis)
    report.step_sizes = _step_sizes(report)
    if symbolic:
        from .symbolic import describe_symbolic

        report.symbolic = describe_symbolic(system)
    return report


def _collected(child: parallel.Forked, certified) -> dict:
    """The child's certified constants as :class:`CertifiedBound`; ``certified()`` here if the child failed."""
    data = child.result()
    return certified() if data is None else {k: CertifiedBound(**v) for k, v in data.items()}


def _searches(system, num, seed, limits, secs) -> tuple:
    """The spectral-radius range, the contraction modulus and the fixed-point search with the sample counts
    ``limits`` of :func:`_search_limits` (failures caught and listed as (what, exception) for the
    diagnosis); their wall seconds go into ``secs``."""
    t = time.perf_counter()
    spectral = spectral_radius_range(system, num)
    secs["spectral radius"] = time.perf_counter() - t
    t = time.perf_counter()
    failures = []
    try:
        modulus = contraction_modulus(system, seed=seed, **limits["modulus"]) \
            if not isinstance(system.theta_set, Free) else Modulus(float("nan"), system.theta1, 0)
    except (RegretlabError, np.linalg.LinAlgError, FloatingPointError) as exc:
        failures.append(("the contraction modulus", exc))
        modulus = Modulus(float("nan"), system.theta1, 0)
    try:
        search = search_fixed_points(system, seed=seed, **limits["search"])
    except (RegretlabError, np.linalg.LinAlgError, FloatingPointError) as exc:
        failures.append(("the fixed-point search", exc))
        search = FixedPointSearch([], f"failed ({type(exc).__name__})", 0, 0, 0, False)
    secs["fixed_points"] = time.perf_counter() - t
    return spectral, modulus, search, failures


def _search_limits(system) -> tuple[dict, str]:
    """Sample and evaluation counts of the modulus and fixed-point searches, sized so that each does at
    most :data:`SEARCH_WORK` bytes of exact derivatives (work, not seconds), and a sentence if they shrank."""
    unit = rollout_bytes(system, 1, order=1)
    if unit <= HEAVY_EVALUATION:
        n = int(SEARCH_WORK // unit)  # binding from d ≈ 30 on (the default is 100 per start, 8 + 4d starts)
        search = {} if n >= 100 * (default_starts(system.dim) + 2) else {"max_evaluations": n}
        return {"modulus": {}, "search": search}, ""
    n = max(2, int(SEARCH_WORK // unit))
    note = (f"d = {system.dim} (m = {system.m}, p = {system.p}, N = {system.steps}): one exact derivative of the "
            f"rollout takes {unit / 2**20:.0f} MiB, so the contraction modulus samples {n} points of Θ and the "
            f"fixed-point search has a budget of {n} evaluations (points found, not a thorough search); "
            "fewer steps N or a smaller state make both cheaper")
    return {"modulus": {"n_samples": n, "n_local": 0}, "search": {"n_starts": 1, "max_evaluations": n}}, note


def _interval(system, k: str, wit: Witness, cb: CertifiedBound, free: bool) -> Interval:
    """The reported interval of one constant: attained value on one side, certified bound on the other."""
    w = wit.value if np.isfinite(wit.value) else None
    if cb.witness is not None and np.isfinite(cb.witness):  # a box centre of the branch and bound
        w = cb.witness if w is None else (min(w, cb.witness) if k == "alpha" else max(w, cb.witness))
    bound = cb.bound if cb.certified else None
    how = f"{'lower' if k == 'alpha' else 'upper'}: {cb.method or 'none (' + cb.note + ')'}; " \
          f"{'upper' if k == 'alpha' else 'lower'}: attained ({wit.how})"
    if k == "alpha":
        return Interval(bound if bound is not None else system.alpha, w, bool(cb.certified), how,
                        cb.method or "ridge weight", wit, cb.converged, cb.note)
    iv = Interval(_finite(w), bound, cb.certified, how, cb.method, wit, cb.converged, cb.note)
    if free and _unbounded(system):
        iv.upper = None
    return iv


def _conditions(system, c, lam) -> tuple[dict, dict]:
    """Certified true / refuted false / undecided None for λ < 1, IG's and MIG's conditions."""
    cert = all(c[k].certified for k in ("alpha", "gamma", "beta"))
    al, au = c["alpha"].lower, c["alpha"].upper
    gl, gu = c["gamma"].lower, c["gamma"].upper
    bl, bu = c["beta"].lower, c["beta"].upper
    out, why = {}, {}
    if isinstance(system.theta_set, Free) and _unbounded(system):
        for k in ("contraction", "imitation_gradient", "multiple_imitation_gradient"):
            out[k] = False
            why[k] = "Θ = R^d: β and γ are infinite (polynomial statistics) and D = ∞"
        return out, why
    if au is not None and au <= 0:  # attained λ_min(∇²f_θ') = 0: not strongly convex, λ = β/α = ∞
        for k in ("contraction", "imitation_gradient", "multiple_imitation_gradient"):
            out[k], why[k] = False, "refuted: α = 0 is attained (f_θ' is not strongly convex, Assumption 1 fails)"
        return out, why
    m = 1 + REFUTE_MARGIN
    # λ < 1
    if cert and lam.upper is not None and lam.upper < 1:
        out["contraction"], why["contraction"] = True, f"certified λ ≤ {lam.upper:.4g} < 1"
    elif lam.lower is not None and lam.lower > m:
        out["contraction"], why["contraction"] = False, f"refuted: λ ≥ {lam.lower:.4g} (witnesses)"
    else:
        out["contraction"], why["contraction"] = None, "undecided: λ interval straddles 1 or is not certified"
    # IG: α > β and α² > 2γβ
    if cert and al > bu and al * al > 2 * gu * bu:
        out["imitation_gradient"], why["imitation_gradient"] = True, "certified α > β and α² > 2γβ (2λ < ψ)"
    elif au is not None and bl is not None and gl is not None and (au * m <= bl or au * au * m <= 2 * gl * bl):
        out["imitation_gradient"], why["imitation_gradient"] = False, \
            f"refuted: 2λ ≥ {2 * bl * gl / (au * au) if au else float('nan'):.4g}·ψ… (α² ≤ 2γβ or α ≤ β by witnesses)"
    else:
        out["imitation_gradient"], why["imitation_gradient"] = None, "undecided"
    # MIG: α > β and βγ^{3/2} log 4 < α^{5/2}
    if cert and al > bu and bu * gu ** 1.5 * T.LOG4 < al ** 2.5:
        out["multiple_imitation_gradient"], why["multiple_imitation_gradient"] = True, \
            "certified λ < 1 and λ log 4 < ψ^{3/2}"
    elif au is not None and bl is not None and gl is not None and (au * m <= bl or bl * gl ** 1.5 * T.LOG4 >= au ** 2.5 * m):
        out["multiple_imitation_gradient"], why["multiple_imitation_gradient"] = False, \
            "refuted: λ ≥ 1 or λ log 4 ≥ ψ^{3/2} by witnesses"
    else:
        out["multiple_imitation_gradient"], why["multiple_imitation_gradient"] = None, "undecided"
    return out, why


def _step_sizes(report: TheoryReport) -> dict:
    c = report.safe_constants
    out = {"imitation_gradient_eta": None, "multiple_imitation_gradient_eta_max": None,
           "multiple_imitation_gradient_K": None}
    if c is None:
        return out
    if report.conditions.get("imitation_gradient"):
        out["imitation_gradient_eta"] = T.imitation_gradient_eta(c)
    if report.conditions.get("multiple_imitation_gradient"):
        eta_max = T.multiple_imitation_gradient_eta_max(c)
        out["multiple_imitation_gradient_eta_max"] = eta_max
        out["multiple_imitation_gradient_K"] = T.multiple_imitation_gradient_K(c, T.MIG_ETA_FRACTION * eta_max)
    return out


def check_system(system: LinearSystem, symbolic: bool = False, **kwargs) -> dict:
    """The JSON object of ``regretlab check --json`` (docs/cli-json.md), keys exactly as specified.

    The constants α, γ, β, G of Assumptions 1–3 over Θ (sampled witnesses and certified bounds), λ = β/α,
    ψ = α/γ, the contraction modulus of F, the fixed points of θ ← F(θ) (Section 6.1) and the theorems'
    conditions, computed by :func:`analyze`.

    Parameters
    ----------
    system : LinearSystem
        The system to check (a deterministic or noisy :class:`~regretlab.problems.linear.LinearSystem`).
    symbolic : bool, default False
        Add the exact sympy formulas of ``regretlab check --symbolic`` as the string ``doc["symbolic"]``
        (small systems; a sentence saying why not otherwise).
    **kwargs
        Passed to :func:`analyze`: ``boxes`` (box budgets per constant of the certified branch and
        bound, a dict keyed by ``"alpha"``, ``"gamma"``, ``"beta"``, ``"G"``: the work limit that decides
        the answer), ``budget`` (safety-net seconds per constant, same keys), ``rel_tol`` (the relative gap
        between certified bound and witness at which the search stops, default 0.05), ``seed`` (of the
        sampled witnesses, default 0) and ``n_samples`` (their number, default by the system's size).

    Returns
    -------
    dict
        The ``--json`` document: plain JSON types only, so ``json.dumps`` writes it as is.
    """
    return analyze(system, symbolic=symbolic, **kwargs).to_json()


# -- text ------------------------------------------------------------------------------------------
def _fmt(x) -> str:
    if x is None:
        return "—"
    if isinstance(x, bool):
        return str(x)
    return f"{x:.6g}"


def _stability(p: FixedPoint) -> str:
    """Attracting iff ρ(J_F) < 1; ‖J_F‖₂ < 1 in addition means every step of θ ← F(θ) gets closer."""
    if not p.attracting:
        return "repelling (ρ ≥ 1)" if p.spectral_radius > 1 else "neutral (ρ = 1)"
    if p.modulus < 1:
        return "attracting (ρ ≤ ‖J_F‖₂ < 1)"
    return "attracting (ρ < 1 ≤ ‖J_F‖₂: iterates can move away before they converge)"


def format_report(report: TheoryReport) -> str:
    """The readable report of `regretlab check`."""
    s = report.system
    lines = [f"System: m = {s.m}, p = {s.p}, d = {s.dim}, N = {s.steps}, ridge α = {s.alpha}, "
             f"reduction = {s.reduction}, Θ = {s.theta_set.to_dict()}"]
    if getattr(s, "noisy", False):
        lines.append(f"Noise: tr W = {np.trace(s.noise.W):.4g}, tr s1_cov = {np.trace(s.noise.s1_cov):.4g} — the "
                     "constants and fixed points are those of the exact expected loss f_θ' = E J_τ (moment recursion)")
    sp = report.spectral
    lo, hi = report.numeric.spectral_radius if sp is None else (sp.lower, sp.upper)
    cert = "" if sp is None or sp.certified_upper is None else f", certified ≤ {sp.certified_upper:.4g}"
    lines.append(f"Closed-loop spectral radius ρ(A + Bθ'ᵀ) over Θ: attained [{lo:.4g}, {hi:.4g}]{cert}"
                 + ("  — unstable policies in Θ inflate γ, β and G" if hi >= 1 else ""))
    lines.append("")
    lines.append(f"{'constant':<10}{'lower':>13}{'upper':>13}  {'certified':<9}  {'tight':<5}  "
                 f"{'bound/witness':>13}  certified by")
    for k, name in (("alpha", "α"), ("gamma", "γ"), ("beta", "β"), ("G", "G")):
        iv = report.constants[k]
        ratio = _div(iv.lower, iv.upper) if k == "alpha" else _div(iv.upper, iv.lower)
        ratio = None if ratio is None else (1.0 / ratio if k == "alpha" else ratio)
        lines.append(f"{name:<10}{_fmt(iv.lower):>13}{_fmt(iv.upper):>13}  {str(iv.certified):<9}  "
                     f"{str(iv.tight):<5}  {_fmt(ratio):>13}  {iv.method or '—'}")
    for k, name in (("alpha", "α"), ("gamma", "γ"), ("beta", "β"), ("G", "G")):
        if report.constants[k].note:
            lines.append(f"  {name}: {report.constants[k].note}")
    lines.append(f"{'D':<10}{_fmt(_finite(s.theta_set.diameter)):>14}")
    lines.append(f"{'λ = β/α':<10}{_fmt(report.lam.lower):>14}{_fmt(report.lam.upper):>14}")
    lines.append(f"{'ψ = α/γ':<10}{_fmt(report.psi.lower):>14}{_fmt(report.psi.upper):>14}")
    j = report.to_json()["contraction_modulus"]
    lines.append(f"contraction modulus of F = sup‖J_F‖₂: ≥ {_fmt(j['lower'])}, ≤ {_fmt(j['upper'])} (β/α bound)"
                 + (f" — sharper than λ by {report.lam.upper / j['lower']:.3g}×"
                    if j["lower"] and report.lam.upper else ""))
    lines.append("")
    lines.append("Conditions:")
    labels = {"contraction": "λ < 1 (Prop. 1, Cor. 1, Thm 1, DAgger corollary)",
              "imitation_gradient": "λ < 1 and 2λ < ψ (Imitation Gradient theorem)",
              "multiple_imitation_gradient": "λ < 1 and λ log 4 < ψ^{3/2} (Multiple Imitation Gradient theorem)"}
    for k, lab in labels.items():
        v = report.conditions[k]
        word = {True: "HOLDS", False: "FAILS", None: "undecided"}[v]
        lines.append(f"  {word:<10}{lab}: {report.reasons[k]}")
    st = report.step_sizes
    lines.append("")
    lines.append("Step sizes:")
    lines.append(f"  Imitation Gradient η = {_fmt(st['imitation_gradient_eta'])}")
    lines.append(f"  Multiple Imitation Gradient η < {_fmt(st['multiple_imitation_gradient_eta_max'])}, "
                 f"K = {_fmt(st['multiple_imitation_gradient_K'])} (for η = {T.MIG_ETA_FRACTION}·η_max)")
    c = report.safe_constants
    if c is not None and st["imitation_gradient_eta"] is not None:
        bound = T.imitation_gradient_bound(c)
        lines.append(f"  IG regret bound R_D ≤ {_fmt(bound)}" if math.isfinite(bound) else
                     "  IG regret bound undefined: 1 − ρ − ηβγ/α ≤ 0 with the theorem's η")
    if c is not None and st["multiple_imitation_gradient_K"] is not None:
        eta = T.MIG_ETA_FRACTION * st["multiple_imitation_gradient_eta_max"]
        K = st["multiple_imitation_gradient_K"]
        bound = T.multiple_imitation_gradient_bound(c, eta, K)
        lines.append(f"  MIG regret bound R_D ≤ {_fmt(bound)}" if math.isfinite(bound) else
                     f"  MIG regret bound undefined: 1 − 4β²η²γ³K²/α³ = "
                     f"{T.multiple_imitation_gradient_denominator(c, eta, K):.4g} ≤ 0 (the ceiling in K)")
    lines.append("")
    lines.append(f"Fixed points θ* = F(θ*) found: {len(report.fixed_points)}"
                 + (" — the only one (Corollary 1: λ < 1 certified)" if report.all_fixed_points_found else
                    " — points found, not a proof that there are no others"))
    lines.append(f"  search: {report.search.describe()}")
    for p in report.fixed_points:
        lines.append(f"  θ* = {np.array2string(p.theta, precision=6)}  residual {p.residual:.2e}  "
                     f"ρ(J_F) = {p.spectral_radius:.4g}  ‖J_F‖₂ = {p.modulus:.4g}  {_stability(p)}  "
                     f"v(θ*) = f(θ*) − min f = {p.merit:.2e}  [{p.method}]")
    if report.diagnosis.messages:
        lines.append("")
        lines.append("Diagnosis:")
        lines.extend(f"  - {m}" for m in report.diagnosis.messages)
    lines.append("")
    lines.append("Timings: " + ", ".join(f"{k} {v:.2f} s" for k, v in report.seconds.items()))
    if report.symbolic:
        lines.append("")
        lines.append(report.symbolic)
    return "\n".join(lines)
