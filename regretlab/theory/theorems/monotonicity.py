"""Section 6.5: the strong monotonicity of θ ↦ ∇f_θ(θ), the variational-inequality view (Cheng et al. 2019)."""

from __future__ import annotations

import numpy as np

from .check import TheoremCheck, _check
from .conditions import TheoryConstants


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
