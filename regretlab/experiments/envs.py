"""The environments of Section 10 ("Empirical Evaluation") on gymnasium ≥ 1.0 and MuJoCo from PyPI.

* :class:`PaperCartPole` — gymnasium's own ``CartPoleEnv`` (subclassed, not copied) with the paper's
  changes: ``force_mag`` a parameter (easy 2.0, hard 10.0), no termination (the pole may fall and
  spin, its angle is not wrapped), a fixed reset state, and per-step reward −|pole angle| so that the
  reported *angular deviation* Σ_t |θ_pole| is minus the return over T = 200 steps.
* :func:`make_locomotion` — ``Walker2d-v5`` / ``Hopper-v5`` with every action multiplied by
  ``force_mag`` (5 in the paper) before the simulator, reward = forward velocity only (no alive bonus,
  no control cost), no termination and no reset noise, so a rollout is a deterministic function of θ.
  The metric is the distance travelled x_T − x_0.

Every factory returns a fresh environment; :class:`regretlab.problems.gym.GymProblem` resets it with a
fixed seed before each rollout.
"""

from __future__ import annotations

import numpy as np

#: the original code's fixed reset state [x, ẋ, θ_pole, θ̇_pole]
CARTPOLE_RESET = (0.03767902, 0.02171962, -0.02079184, -0.01301764)
#: the two force magnitudes of Fig. 1
CARTPOLE_EASY_FORCE = 2.0
CARTPOLE_HARD_FORCE = 10.0
#: 10 initial pole angles for Fig. 2 (the original's list is not recorded; we span the random-reset
#: range U(−0.05, 0.05) of the supervisor's training, the other state entries kept at CARTPOLE_RESET)
CARTPOLE_ANGLES = tuple(float(a) for a in np.round(np.linspace(-0.05, 0.05, 10), 6))
#: the force sweep of λ̂ against force magnitude
FORCE_SWEEP = (0.5, 2.0, 4.0, 8.0, 16.0, 32.0)
#: T, the rollout length of every experiment
HORIZON = 200

LOCOMOTION_IDS = {"walker": "Walker2d-v5", "hopper": "Hopper-v5"}
#: the action multiplier of the MuJoCo experiments
LOCOMOTION_FORCE = 5.0


def _cartpole_class():
    from gymnasium.envs.classic_control.cartpole import CartPoleEnv
    from gymnasium.spaces import Box

    class PaperCartPole(CartPoleEnv):
        """Cart-pole of Section 10.1: parameterized force, no termination, fixed reset, reward −|θ_pole|.

        Observations are the float64 state [x, ẋ, θ_pole, θ̇_pole] (gymnasium's are rounded to float32).
        """

        def __init__(self, force_mag: float = CARTPOLE_EASY_FORCE, initial_state=CARTPOLE_RESET,
                     render_mode: str | None = None):
            super().__init__(render_mode=render_mode)
            self.force_mag = float(force_mag)
            self.initial_state = np.array(initial_state, dtype=np.float64)
            if self.initial_state.shape != (4,):
                raise ValueError(f"initial_state must have 4 entries, got {self.initial_state.shape}")
            self.observation_space = Box(-np.inf, np.inf, shape=(4,), dtype=np.float64)

        def reset(self, *, seed=None, options=None):
            super().reset(seed=seed, options=options)
            self.state = self.initial_state.copy()
            return np.array(self.state, dtype=np.float64), {}

        def step(self, action):
            _, _, _, _, info = super().step(action)
            # the pole may fall: never terminate, and keep gymnasium's "stepped after termination"
            # bookkeeping quiet (it only affects the reward we replace below)
            self.steps_beyond_terminated = None
            state = np.array(self.state, dtype=np.float64)
            return state, -abs(float(state[2])), False, False, info

    return PaperCartPole


def make_cartpole(force_mag: float = CARTPOLE_EASY_FORCE, initial_angle: float | None = None,
                  initial_state=CARTPOLE_RESET):
    """A :class:`PaperCartPole` (Section 10.1); ``initial_angle`` replaces the pole angle of the reset state."""
    state = np.array(initial_state, dtype=np.float64)
    if initial_angle is not None:
        state[2] = float(initial_angle)
    return _cartpole_class()(force_mag=force_mag, initial_state=state)


def cartpole_training_env(force_mag: float = CARTPOLE_EASY_FORCE, max_episode_steps: int = 500):
    """The supervisor's training env: gymnasium's cart-pole at ``force_mag`` with its standard random
    reset U(−0.05, 0.05)^4, standard termination and +1 reward per step, time limit 500."""
    from gymnasium.envs.classic_control.cartpole import CartPoleEnv
    from gymnasium.wrappers import TimeLimit

    env = CartPoleEnv()
    env.force_mag = float(force_mag)
    return TimeLimit(env, max_episode_steps=max_episode_steps)


def _scale_action_class():
    import gymnasium as gym
    from gymnasium.spaces import Box

    class ScaleAction(gym.ActionWrapper):
        """Multiply every action by ``scale`` before the simulator (the paper's force_mag = 5)."""

        def __init__(self, env, scale: float):
            super().__init__(env)
            self.scale = float(scale)
            low = env.action_space.low / self.scale
            high = env.action_space.high / self.scale
            # the learner's raw action θᵀs is unbounded; MuJoCo clips ctrl to its ctrlrange
            self.action_space = Box(-np.inf, np.inf, shape=env.action_space.shape, dtype=np.float64)
            self.saturation = (low, high)

        def action(self, action):
            return self.scale * np.asarray(action, dtype=np.float64)

    return ScaleAction


def make_locomotion(name: str = "walker", force_mag: float = LOCOMOTION_FORCE):
    """Walker2d-v5 or Hopper-v5 as in Sections 10.2–10.3: actions × ``force_mag``, reward = forward
    velocity, no termination, no reset noise (deterministic)."""
    import gymnasium as gym

    env_id = LOCOMOTION_IDS.get(name, name)
    env = gym.make(env_id, forward_reward_weight=1.0, ctrl_cost_weight=0.0, healthy_reward=0.0,
                   terminate_when_unhealthy=False, reset_noise_scale=0.0, disable_env_checker=True)
    if force_mag != 1.0:
        env = _scale_action_class()(env, force_mag)
    return env


def locomotion_training_env(name: str = "walker"):
    """The supervisors' training env: the standard v5 task (force 1, standard reward and termination)."""
    import gymnasium as gym

    return gym.make(LOCOMOTION_IDS.get(name, name))


def x_position(env) -> float:
    """The torso's x coordinate (qpos[0]) of a MuJoCo locomotion env."""
    return float(env.unwrapped.data.qpos[0])


class EnvFactory:
    """A picklable zero-argument env factory: ``EnvFactory("cartpole", force_mag=10.0)()``.

    Experiments send these (not environments) to joblib / Dask workers, which build their own env.
    """

    def __init__(self, kind: str, **kwargs):
        if kind not in ("cartpole", "walker", "hopper"):
            raise ValueError(f"unknown environment kind {kind!r}: choose cartpole, walker or hopper")
        self.kind = kind
        self.kwargs = dict(kwargs)

    def __call__(self):
        if self.kind == "cartpole":
            return make_cartpole(**self.kwargs)
        return make_locomotion(self.kind, **self.kwargs)

    def __repr__(self):
        args = ", ".join(f"{k}={v!r}" for k, v in self.kwargs.items())
        return f"EnvFactory({self.kind!r}{', ' if args else ''}{args})"
