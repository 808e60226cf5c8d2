"""The conformance suite of regretlab.testing, applied to every built-in loss, algorithm and problem, and
shown to fail on objects that break what it checks."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from regretlab.algorithms import ALGORITHMS, ImitationGradient, OnPolicyAlgorithm, make_algorithm
from regretlab.losses import HingeLoss, HuberLoss, LogisticLoss, RidgeLoss
from regretlab.sets import Ball, Box, Free
from regretlab.testing import check_algorithm, check_loss, check_problem

RNG = np.random.default_rng(7)
S = RNG.normal(size=(15, 3))
U = S @ np.array([0.5, -0.3, 0.2]) + 0.1 * RNG.normal(size=15)
Y = np.where(U >= 0, 1.0, -1.0)
LOSSES = {
    "ridge": RidgeLoss.from_data(S, U[:, None], 0.1, 1 / 15),
    "logistic": LogisticLoss(S, Y, 0.1, 1 / 15),
    "huber": HuberLoss(S, U, 0.1, 1 / 15, delta=0.2),
    "hinge": HingeLoss(S, Y, 0.1, 1 / 15),
}
SETS = {"free": Free(3), "box": Box([-0.2, -0.2, -0.2], [0.3, 0.1, 0.3]), "ball": Ball([0.1, 0.0, 0.0], 0.25)}


@pytest.mark.parametrize("kind", LOSSES)
@pytest.mark.parametrize("where", SETS)
def test_builtin_losses_conform(kind, where):
    assert "argmin" in check_loss(LOSSES[kind], SETS[where])


@pytest.mark.parametrize("name", ALGORITHMS)
def test_builtin_algorithms_conform(name):
    assert "determinism" in check_algorithm(make_algorithm(name, eta=0.2, inner_steps=3))


def test_builtin_problem_conforms(example_system):
    assert "loss_at" in check_problem(example_system)


class WrongGradient(RidgeLoss):
    def grad(self, theta):
        return 1.01 * super().grad(theta)


class OverclaimedCurvature(RidgeLoss):
    @property
    def strong_convexity(self):
        return 1.5 * super().strong_convexity


class WrongArgmin(RidgeLoss):
    def argmin(self, theta_set):
        sol = super().argmin(theta_set)
        sol.theta = theta_set.project(sol.theta + 0.05)
        sol.value = self.value(sol.theta)
        return sol


@pytest.mark.parametrize("broken, check", [(WrongGradient, "grad"), (OverclaimedCurvature, "strong_convexity"),
                                           (WrongArgmin, "argmin")])
def test_check_loss_catches_broken_losses(broken, check):
    loss = LOSSES["ridge"]
    with pytest.raises(AssertionError, match=f"^{check}"):
        check_loss(broken(loss.stats, loss.alpha), SETS["box"])


@dataclasses.dataclass(frozen=True)
class Infeasible(OnPolicyAlgorithm):
    name = "infeasible"
    step: float = 10.0

    def update(self, state, theta, loss, theta_set, eta, alpha):
        return theta - self.step * loss.grad(theta)  # no projection onto Θ


def test_check_algorithm_catches_infeasible_iterates():
    with pytest.raises(AssertionError, match="^feasibility"):
        check_algorithm(Infeasible())


def test_abstract_bases_fail_at_instantiation():
    from regretlab.losses.base import Loss
    from regretlab.sets import ThetaSet

    for base in (Loss, ThetaSet, OnPolicyAlgorithm):
        with pytest.raises(TypeError, match="abstract"):
            base()

    class NoUpdate(OnPolicyAlgorithm):
        name = "no-update"

    with pytest.raises(TypeError, match="update"):
        NoUpdate()


def test_algorithms_show_their_parameters_and_compare_by_value():
    assert repr(ImitationGradient(0.2)) == "ImitationGradient(eta=0.2)"
    assert ImitationGradient(0.2) == ImitationGradient(0.2) != ImitationGradient(0.3)
    assert set(ALGORITHMS) == {"dagger", "ig", "mig", "mirror-ig"}
    labels = {cls.label for cls in ALGORITHMS.values()}  # the figures' names: one per algorithm, none the default
    assert len(labels) == len(ALGORITHMS) and OnPolicyAlgorithm.label not in labels


def test_sets_compare_and_hash_by_value():
    assert Box([0, 1], [2, 3]) == Box([0.0, 1.0], [2.0, 3.0]) and hash(Box([0, 1], [2, 3])) == hash(Box([0.0, 1], [2, 3]))
    assert Box([0, 1], [2, 3]) != Box([0, 1], [2, 4])
    assert Ball([0.0], 1.0) == Ball([0], 1) != Ball([0], 2)
    assert Free(2) == Free(2) != Free(3)
    assert Box([0.0], [1.0]) != Ball([0.5], 0.5)
    assert len({Box([0], [1]), Box([0], [1]), Free(1)}) == 2


def test_package_front_door_lists_its_exports():
    import subprocess
    import sys

    import regretlab

    for name in ("GymProblem", "check_system", "LogisticLoss", "HuberLoss", "HingeLoss", "RunAborted", "run",
                 "ALGORITHMS"):
        assert name in dir(regretlab)
    assert regretlab.RunAborted.__name__ == "RunAborted"
    code = "import sys, regretlab; print(sorted({'cvxpy', 'control', 'gymnasium'} & set(sys.modules)))"
    assert subprocess.run([sys.executable, "-c", code], capture_output=True, text=True).stdout.strip() == "[]"


def test_linear_system_takes_any_strongly_convex_loss(example_system):
    from functools import partial

    from regretlab.problems.linear import LinearSystem
    from regretlab.runner import run

    s = example_system
    huber = LinearSystem(s.A, s.B, s.K, s.s1, s.steps, k=s.k, alpha=s.alpha, theta_set=s.theta_set,
                         theta1=s.theta1, loss=partial(HuberLoss, delta=1e6))
    # δ beyond every residual: the Huber loss is the ridge loss, so both runs agree
    a, b = run(huber, ImitationGradient(0.2), 4), run(s, ImitationGradient(0.2), 4)
    np.testing.assert_allclose(a.thetas, b.thetas, rtol=1e-8, atol=1e-10)
    check_problem(huber)
    with pytest.raises(Exception, match="custom loss"):
        from regretlab.theory import check_system

        check_system(huber)
