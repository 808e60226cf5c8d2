"""GymProblem: the Problem protocol on any gymnasium env with a Box observation space."""

from __future__ import annotations

import numpy as np
import pytest

import gymnasium as gym

from regretlab.errors import InputError
from regretlab.losses.ridge import RidgeLoss
from regretlab.problems.base import Problem
from regretlab.problems.gym import GymProblem
from regretlab.problems.linear import LinearSystem
from regretlab.sets import Box

A = np.array([[1.0, 0.1], [0.0, 1.0]])
B = np.array([[0.0], [0.1]])
K = np.array([[-3.0, -2.5]])
S1 = np.array([1.0, 0.0])


class LinearEnv(gym.Env):
    """s_{t+1} = A s_t + B u_t as a gymnasium env (Box observations and actions)."""

    def __init__(self):
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, shape=(2,), dtype=np.float64)
        self.action_space = gym.spaces.Box(-np.inf, np.inf, shape=(1,), dtype=np.float64)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.s = S1.copy()
        return self.s.copy(), {}

    def step(self, action):
        self.s = A @ self.s + B @ np.asarray(action, dtype=float).reshape(1)
        return self.s.copy(), -float(self.s @ self.s), False, False, {}


def linear_supervisor(states):
    return states @ K.T


def test_matches_linear_system_exactly():
    """On a linear system GymProblem's loss is LinearSystem's (same states, labels, 1/N weight)."""
    lin = LinearSystem(A, B, K, S1, steps=30, alpha=0.1)
    gp = GymProblem(LinearEnv, linear_supervisor, horizon=30, alpha=0.1)
    assert isinstance(gp, Problem)
    assert (gp.m, gp.p, gp.dim) == (2, 1, 2)
    for theta in ([0.0, 0.0], [-1.0, -1.5], [0.3, -2.0]):
        a, b = lin.loss_at(np.array(theta)), gp.loss_at(np.array(theta))
        np.testing.assert_allclose(a.stats.gram, b.stats.gram, rtol=1e-12, atol=1e-14)
        np.testing.assert_allclose(a.stats.cross, b.stats.cross, rtol=1e-12, atol=1e-14)
        np.testing.assert_allclose(a.argmin(lin.theta_set).theta, b.argmin(gp.theta_set).theta, rtol=1e-10)


def test_loss_is_exact_ridge_of_the_rollout_and_deterministic():
    from regretlab.experiments.envs import make_cartpole

    sup = lambda S: np.where(S[:, 2:3] + 0.3 * S[:, 3:4] >= 0, 1.0, -1.0)  # noqa: E731
    gp = GymProblem(lambda: make_cartpole(2.0), sup, horizon=200, alpha=0.1, policy="sign")
    theta = np.array([0.1, 0.2, 3.0, 0.5])
    L1 = gp.loss_at(theta)
    ro = gp.last_rollout
    assert ro.states.shape == (200, 4) and ro.steps == 200
    assert set(ro.actions) <= {0, 1}
    ref = RidgeLoss.from_data(ro.states, sup(ro.states), 0.1, weight=1 / 200)
    assert L1.value(theta) == ref.value(theta)
    L2 = gp.loss_at(theta)
    np.testing.assert_array_equal(L1.stats.gram, L2.stats.gram)
    np.testing.assert_array_equal(L1.stats.cross, L2.stats.cross)
    assert gp.history[0] == gp.history[1]
    assert gp.last_rollout_metrics["steps"] == 200.0
    assert gp.loss_at(theta, alpha=2.0).alpha == 2.0


def test_any_box_env_pendulum_and_theta_set():
    env_id = "Pendulum-v1"
    sup = lambda S: -2.0 * S[:, 1:2] - 0.5 * S[:, 2:3]  # noqa: E731
    gp = GymProblem(lambda: gym.make(env_id), sup, horizon=20, alpha=1.0,
                    theta_set=Box(-np.ones(3), np.ones(3)), metrics=lambda env, ro: {"mean_reward": ro.rewards.mean()})
    sol = gp.loss_at(gp.theta1).argmin(gp.theta_set)
    assert gp.theta_set.contains(sol.theta)
    assert "mean_reward" in gp.last_rollout_metrics
    assert gp.supervisor_rollout().steps == 20


def test_rejects_non_box_observations_and_bad_args():
    with pytest.raises(InputError):
        GymProblem(lambda: gym.make("FrozenLake-v1"), lambda S: S, horizon=5)
    with pytest.raises(InputError):
        GymProblem(LinearEnv, linear_supervisor, horizon=0)
    with pytest.raises(InputError):
        GymProblem(LinearEnv, linear_supervisor, horizon=5, policy="softmax")
    with pytest.raises(InputError):
        GymProblem(LinearEnv, linear_supervisor, horizon=5, theta1=[1.0])
    with pytest.raises(InputError):
        GymProblem(LinearEnv, lambda S: np.hstack([S, S]), horizon=5, policy="sign")


@pytest.mark.filterwarnings("ignore:.*terminated = True")
def test_stops_on_termination():
    from gymnasium.envs.classic_control.cartpole import CartPoleEnv

    gp = GymProblem(CartPoleEnv, lambda S: np.ones((len(S), 1)), horizon=200, policy="sign")
    gp.loss_at(np.array([1.0, 0, 0, 0]))  # always push right: the standard env terminates early
    assert gp.last_rollout.steps < 200
    gp2 = GymProblem(CartPoleEnv, lambda S: np.ones((len(S), 1)), horizon=30, policy="sign", stop_on_termination=False)
    gp2.loss_at(np.array([1.0, 0, 0, 0]))
    assert gp2.last_rollout.steps == 30
