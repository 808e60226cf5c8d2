"""Checks of the paper's claims on families of random linear systems (one module per claim).

``python -m theory_checks [--quick|--full] [--csv FILE]`` prints a table (claim, systems tried,
violations, worst measured/bound ratio), writes it as CSV and exits non-zero on any violation.
Each module defines ``CLAIM`` and ``check(ctx) -> list[TheoremCheck]`` (empty when its hypotheses
cannot be certified for that system); see :mod:`theory_checks._common` for the family.
"""

CLAIM_MODULES = (
    "certified_bounds", "proposition_1", "contraction_modulus", "corollary_1", "proposition_2", "theorem_1",
    "cheng_boots", "dagger_corollary", "imitation_gradient", "multiple_imitation_gradient", "path_variation",
    "series_bound", "decreasing_distance", "zhang_theorem_3", "strong_convexity", "strong_monotonicity",
)
