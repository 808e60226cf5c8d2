"""The rates in N: the fitted growth exponent of R_D(N) against Corollary 2's and Theorems 3 and 4's."""

from __future__ import annotations

import math

import numpy as np

from ...errors import InputError
from .check import TheoremCheck, _check, _is_run_of
from .conditions import (TheoryConstants, contraction_condition, imitation_gradient_condition, imitation_gradient_eta,
                         multiple_imitation_gradient_condition)
from .imitation_gradient import _ig_hypotheses
from .multiple_imitation_gradient import _mig_hypotheses

#: a fitted growth exponent of R_D may exceed the theorem's by this much at finite N (see dynamic_regret_rate)
RATE_SLACK = 0.05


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
