"""Verdicts from iterates (regretlab.convergence): sequences whose behaviour is known by construction."""

from __future__ import annotations

import numpy as np
import pytest

from regretlab.convergence import APPROX, MIN_ITERATIONS, TOL, classify

N = 200


def brute_force_since(thetas, limit, compare):
    """First n₀ (1-based) such that compare(n) ≤ limit for every later n: a plain loop over candidates."""
    for n0 in range(1, len(thetas) + 1):
        if all(compare(n) <= limit for n in range(n0, len(thetas) + 1)):
            return n0


def test_geometric_convergence_settles_and_says_from_when():
    thetas = 1.0 + 0.5 ** np.arange(1, N + 1)
    v = classify(thetas)
    assert v.kind == "settled" and v.period is None
    limit = TOL * max(1.0, abs(thetas[-1]))
    assert v.since == brute_force_since(thetas, limit, lambda n: abs(thetas[n - 1] - thetas[-1])) == 20
    assert v.describe() == "settled from n = 20"


def test_tolerance_is_relative_to_the_size_of_theta():
    wobble = 1e-3 * (-1.0) ** np.arange(N)
    assert classify(1e8 + wobble).kind == "settled"      # 1e-11 relative
    assert classify(1.0 + wobble).kind == "chattered"


@pytest.mark.parametrize("period", [2, 3, 6, 25])
def test_exact_cycle_after_a_transient_gives_its_smallest_period(period):
    rng = np.random.default_rng(period)
    cycle = rng.normal(size=(period, 2))
    transient = 5.0 + rng.normal(size=(20, 2))
    thetas = np.vstack([transient, np.tile(cycle, (N // period + 1, 1))[:N]])
    v = classify(thetas)
    assert (v.kind, v.period, v.exact) == ("chattered", period, True)
    assert v.since == 21  # the first iterate of the cycle
    assert v.describe() == f"chattered, period {period}"


def test_period_longer_than_looked_for_is_not_called_a_cycle():
    cycle = np.random.default_rng(0).normal(size=26)
    assert classify(np.tile(cycle, 10)).kind == "moving"


def test_near_periodic_oscillation_gets_an_approximate_period():
    n = np.arange(1, N + 1)
    v = classify(np.sin(2 * np.pi * n / 24.3))
    assert (v.kind, v.period, v.exact) == ("chattered", 24, False)
    assert v.mismatch <= APPROX * v.spread
    assert v.describe(brief=True) == "chattered, period ≈ 24"
    assert "% of its swing" in v.describe()


def test_a_drift_is_not_mistaken_for_chattering():
    assert classify(0.01 * np.arange(N)).kind == "moving"


def test_growing_oscillation_and_non_finite_iterates_diverge():
    assert classify((-1.1) ** np.arange(N)).kind == "diverged"
    thetas = np.zeros(N)
    thetas[-1] = np.inf
    assert classify(thetas).kind == "diverged"


def test_too_short_to_say():
    thetas = np.full(MIN_ITERATIONS, 0.3)
    assert classify(thetas).kind == "settled"
    v = classify(thetas[:-1])
    assert v.kind == "n/a" and v.iterations == MIN_ITERATIONS - 1
    assert v.describe().startswith("n/a") and "too short" in v.describe()
    assert classify(thetas[:1]).describe(brief=True) == "n/a"
