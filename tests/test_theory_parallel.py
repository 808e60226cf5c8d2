"""regretlab check with --jobs 2: the certified constants in a forked child give the same answer.

The child's result comes back as JSON (floats bit-identical); whatever goes wrong in the child, the
parent computes the same thing itself.
"""

import functools
import json
import math

import numpy as np
import pytest

from regretlab.problems.linear import LinearSystem
from regretlab.sets import Box
from regretlab.testing.strategies import random_system
from regretlab.theory import parallel
from regretlab.theory.report import analyze
from budgets import FAST_BOXES

pytestmark = pytest.mark.skipif(not parallel.available(), reason="needs fork and two cores")


def test_a_forked_result_comes_back_bit_identical_and_a_failure_as_none():
    vals = {"x": [0.1 + 0.2, 1e-310, -2.5e300, math.pi], "inf": float("inf"), "n": np.float64(1 / 3),
            "arr": np.array([1 / 7, 2 / 7])}
    out = parallel.Forked(lambda: vals).result()
    assert out["x"] == vals["x"] and out["inf"] == math.inf and out["n"] == 1 / 3 and out["arr"] == [1 / 7, 2 / 7]
    assert math.isnan(parallel.Forked(lambda: float("nan")).result())
    assert parallel.Forked(lambda: 1 / 0).result() is None  # an exception in the child
    assert parallel.Forked(lambda: object()).result() is None  # not JSON-able


@pytest.mark.parametrize("unstable", [False, True])
def test_analyze_with_two_jobs_gives_the_one_job_answer(unstable, monkeypatch):
    """Stable loops: the child computes all four constants (they share the LMI certificates); Θ with a
    loop of ρ ≥ 1: α and γ are computed here, β and G in the child. (The searches, which run here in
    both cases, are made short: two starts, eight samples.)"""
    from regretlab.theory import report

    monkeypatch.setattr(report, "search_fixed_points", functools.partial(report.search_fixed_points, n_starts=0))
    monkeypatch.setattr(report, "contraction_modulus", functools.partial(report.contraction_modulus, n_samples=8))
    if unstable:
        s = LinearSystem([[1.05]], [[0.5]], [[-0.3]], [1.0], 5, alpha=0.1, theta_set=Box([-0.6], [0.4]), theta1=[-0.3])
    else:
        s = random_system(np.random.default_rng(7), 1, 1, kind="regularized", steps=5)
    one = analyze(s, boxes=FAST_BOXES)
    assert (one.numeric.spectral_radius[1] >= 1) == unstable
    assert json.dumps(analyze(s, boxes=FAST_BOXES, jobs=2).to_json()) == json.dumps(one.to_json())


def test_a_failed_child_is_computed_in_the_parent():
    from regretlab.theory.report import _collected

    assert _collected(parallel.Forked(lambda: 1 / 0), lambda: "computed here") == "computed here"
