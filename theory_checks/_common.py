"""Shared machinery of the theory checks: the family of random systems and a per-system context.

The context computes, once per system, the certified constants (α lower, γ, β, G upper — valid
bounds, so every applicable claim must hold with them), a fixed point and the runs the claims share.
"""

from __future__ import annotations

from functools import cached_property

import numpy as np

from regretlab.errors import RegretlabError
from regretlab.testing.strategies import random_system
from regretlab.theory import theorems as T

#: (number of systems, (m, p) shapes, max N, certified time budget per constant in seconds)
MODES = {
    "quick": (9, [(1, 1), (2, 1), (1, 2), (1, 1), (2, 1), (1, 1)], 12, 0.4),
    "full": (60, [(1, 1), (2, 1), (1, 2), (3, 1), (2, 2), (4, 1), (3, 2), (6, 1), (2, 3)], 30, 3.0),
}
KINDS = ("stable", "regularized", "unstable")


def family(mode: str = "quick", seed: int = 0):
    """The systems of a mode: shapes and kinds (stable / regularized / unstable) cycled, seeded."""
    if mode not in MODES:
        raise ValueError(f"mode must be one of {sorted(MODES)}, got {mode!r}")
    count, shapes, max_steps, _ = MODES[mode]
    rng = np.random.default_rng(seed)
    out = []
    for i in range(count):
        m, p = shapes[i % len(shapes)]
        kind = KINDS[i % len(KINDS)]
        steps = int(rng.integers(3, max_steps + 1))
        set_kind = "ball" if (mode == "full" and i % 5 == 4) else "box"
        out.append(random_system(np.random.default_rng(rng.integers(2 ** 32)), m, p, kind=kind, steps=steps,
                                 set_kind=set_kind))
    return out


class Context:
    """Per-system cache: certified constants, a fixed point, shared runs, a seeded generator."""

    def __init__(self, system, mode: str = "quick", seed: int = 0):
        self.system = system
        self.mode = mode
        self.rng = np.random.default_rng(seed)
        self.budget = MODES[mode][3]
        self._runs = {}

    @cached_property
    def certified(self):
        from regretlab.theory.certified import certified_constants

        return certified_constants(self.system, rel_tol=0.02,
                                   budget={k: self.budget * (2 if k == "beta" else 1)
                                           for k in ("alpha", "gamma", "beta", "G")})

    @cached_property
    def constants(self) -> T.TheoryConstants | None:
        """Valid (certified) constants, or None when some bound is not certified."""
        c = self.certified
        if not all(b.certified for b in c.values()):
            return None
        return T.TheoryConstants(c["alpha"].bound, c["gamma"].bound, c["beta"].bound, c["G"].bound,
                                 self.system.theta_set.diameter)

    @cached_property
    def fixed_point(self):
        """One fixed point θ* (Newton from θ₁, then Banach), or None."""
        from regretlab.theory.fixedpoint import describe_fixed_point, newton

        try:
            run = newton(self.system, self.system.theta1, tol=1e-12)
        except (RegretlabError, np.linalg.LinAlgError):
            return None
        if not run.converged:
            return None
        return describe_fixed_point(self.system, run.theta, "newton")

    def points(self, n: int) -> np.ndarray:
        """n random points of Θ."""
        from regretlab.theory.constants import sample_theta_set

        return sample_theta_set(self.system.theta_set, n, self.rng)[-n:]

    def run(self, key: str, algorithm, iterations: int, theta1=None):
        """A run of ``algorithm`` (cached under ``key``)."""
        from regretlab.runner import run

        if key not in self._runs:
            self._runs[key] = run(self.system, algorithm, iterations, theta1=theta1)
        return self._runs[key]

    @property
    def iterations(self) -> int:
        return 30 if self.mode == "quick" else 150


def interior(system, theta_stars) -> bool:
    """Assumption 3 along a run: every θ*_n in the interior of Θ."""
    return T._all_interior(system, np.atleast_2d(theta_stars))
