"""Checks of the paper's claims on families of random linear systems (one module per claim).

``python -m theory_checks [--quick|--full] [--jobs J] [--csv FILE]`` prints a table (claim, systems
tried, violations, undefined bounds, worst measured/bound ratio), writes it as CSV and exits non-zero
on any violation or on a claim that raised on every system it was tried on. Each claim module
registers one function ``check(ctx) -> list[TheoremCheck]`` with the :func:`~theory_checks.registry.claim`
decorator (an empty list when its hypotheses cannot be met on that system); see
:mod:`theory_checks._common` for the families and the per-system context.
"""

from .registry import claim, load_claims

__all__ = ["claim", "load_claims"]
