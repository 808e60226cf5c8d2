"""The bifunction f_{θ'}(θ) (Eq. imitation-obj) of any gymnasium environment with a Box observation space.

Rolling out θ' = ``theta_gen`` visits states s_1..s_T (T = ``horizon``, fewer if the env terminates and
``stop_on_termination``); a supervisor labels them u*_t = π*(s_t), and the loss is the exact ridge
regression of Eq. (ridge-regression),

    f_{θ'}(θ) = (1/T) Σ_t ‖θᵀ s_t − u*_t‖² + (α/2)‖θ‖²_F,      θ ∈ R^{m×p} flattened row-major,

returned as a :class:`~regretlab.losses.ridge.RidgeLoss` (closed-form / active-set argmin over Θ).

The learner's output z_t = θᵀ s_t (no intercept) becomes the env action through ``policy``:
``"linear"`` passes z_t itself (continuous Box actions), ``"sign"`` pushes action 1 iff z_t ≥ 0 and 0
otherwise (two discrete actions; cart-pole's labels are y = 2a − 1), or any callable z -> action.
The same map turns supervisor labels into actions, so :meth:`GymProblem.supervisor_rollout` measures
the supervisor on the very env the learner is evaluated in.

Randomness and seeds. The env's own reset distribution supplies initial states, seeded through
numpy's :class:`~numpy.random.SeedSequence`: draw k (the k-th :meth:`loss_at` call, k = 0, 1, …) is the
child ``SeedSequence(seed, spawn_key=(k,))``, which gives the M = ``rollouts`` reset seeds of that
draw. So a run is a function of ``seed`` alone, bit-identical when repeated, and different seeds (the
parallel runs of a sweep) draw independent streams.

* ``resample=False`` (default): every rollout uses draw 0 — the same M initial states every iteration,
  so f_{θ'} is a deterministic function of θ' (Section 10's setting; with a reset-noise-free env the
  seed does not matter at all).
* ``resample=True``: iteration n uses draw n − 1 — fresh initial states every iteration, and the loss
  is the sample estimate f̂_n over M rollouts (Section 10: "collecting several trajectories per
  iteration"), weighted 1/(total steps) so that M = 1 is the single-trajectory loss.

Rollouts go through gymnasium's ``reset``/``step`` loop, or through a fast ``engine`` (an object with
``policy`` and ``rollouts(thetas, seeds, horizon)``, e.g. :class:`regretlab.experiments.envs.CartPoleEngine`)
that must give the same trajectories. Each :meth:`loss_at` call records its rollouts in
``last_rollouts`` (``last_rollout`` is the first) and appends their metrics — averaged over the M
rollouts — to ``history``.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any, Callable

import numpy as np

from .._validate import as_finite_array
from ..errors import InputError, RolloutOverflowError
from ..losses.ridge import RidgeLoss, RidgeStats
from ..sets import Free, ThetaSet
from .base import STATE_LIMIT, theta_matrix



@dataclass
class Rollout:
    """One trajectory: the states s_1..s_T the policy acted in, its actions, rewards and metrics."""

    states: np.ndarray
    actions: list
    rewards: np.ndarray
    infos: list = field(repr=False, default_factory=list)
    first_info: dict = field(repr=False, default_factory=dict)
    metrics: dict = field(default_factory=dict)
    seconds: float = 0.0

    @property
    def total_reward(self) -> float:
        """Σ_t r_t, the return of the rollout."""
        return float(np.sum(self.rewards))

    @property
    def steps(self) -> int:
        """The number of steps T' ≤ T actually taken."""
        return int(self.states.shape[0])


def _sign_action(z: np.ndarray) -> int:
    return int(z[0] >= 0.0)


def _linear_action(z: np.ndarray) -> np.ndarray:
    return z


POLICIES: dict[str, Callable[[np.ndarray], Any]] = {"linear": _linear_action, "sign": _sign_action}


class GymProblem:
    """f_{θ'}(θ) for a gymnasium env, a supervisor and a linear learner; implements :class:`Problem`.

    Parameters
    ----------
    env_factory : callable
        A zero-argument callable returning a gymnasium env with a Box observation space.
    supervisor : callable
        Maps an n × m array of states to the n × p array of labels u*_t.
    horizon : int
        T, the number of steps per rollout.
    alpha : float, default 0.1
        The default regularization weight α of the ridge loss.
    theta_set : ThetaSet, optional
        Θ (default: all of R^{m·p}).
    theta1 : array_like, optional
        The first policy θ_1 (default zeros).
    policy : {"linear", "sign"} or callable, default "linear"
        How z = θᵀs becomes an action, or a callable z -> action (see the module docstring).
    seed : int, default 0
        The root of the reset seeds (a non-negative integer; see the module docstring).
    metrics : callable, optional
        ``(env, rollout) -> dict`` of extra per-rollout metrics, e.g. distance (gymnasium's step loop; an
        ``engine`` reports its own).
    stop_on_termination : bool, default True
        End a rollout when the env reports ``terminated`` (the paper's envs never terminate). Truncation
        by a ``TimeLimit`` always ends it.
    rollouts : int, default 1
        M, the number of rollouts of θ' per loss.
    resample : bool, default False
        Draw new initial states every :meth:`loss_at` call (default: the same ones).
    engine : object, optional
        A fast rollout engine for the linear learner (see the module docstring).
    """

    def __init__(self, env_factory: Callable[[], Any], supervisor: Callable[[np.ndarray], np.ndarray],
                 horizon: int, alpha: float = 0.1, theta_set: ThetaSet | None = None, theta1=None,
                 policy: str | Callable = "linear", seed: int = 0,
                 metrics: Callable[[Any, Rollout], dict] | None = None, stop_on_termination: bool = True,
                 rollouts: int = 1, resample: bool = False, engine=None):
        if isinstance(horizon, bool) or int(horizon) != horizon or horizon < 1:
            raise InputError(f"horizon (T) must be a positive integer, got {horizon!r}")
        if isinstance(rollouts, bool) or not isinstance(rollouts, (int, np.integer)) or rollouts < 1:
            raise InputError(f"rollouts (M) must be a positive integer, got {rollouts!r}")
        if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
            raise InputError(f"seed must be a non-negative integer, got {seed!r}")
        alpha = float(as_finite_array(alpha, "alpha", ndim=0))
        if alpha < 0:
            raise InputError(f"alpha must be ≥ 0, got {alpha}")
        if isinstance(policy, str):
            if policy not in POLICIES:
                raise InputError(f"policy must be one of {sorted(POLICIES)} or a callable, got {policy!r}")
            self.policy_name, self._act = policy, POLICIES[policy]
        elif callable(policy):
            self.policy_name, self._act = getattr(policy, "__name__", "custom"), policy
        else:
            raise InputError(f"policy must be 'linear', 'sign' or a callable, got {policy!r}")
        self.env_factory = env_factory
        self.env = env_factory()
        space = getattr(self.env, "observation_space", None)
        shape = getattr(space, "shape", None)
        if type(space).__name__ != "Box" or shape is None or len(shape) != 1:
            raise InputError(f"GymProblem needs a flat Box observation space, got {space!r}")
        self.supervisor = supervisor
        self.horizon = int(horizon)
        self.seed = int(seed)
        self.rollouts = int(rollouts)
        self.resample = bool(resample)
        self.draws = 0
        self.engine = engine
        if engine is not None and getattr(engine, "policy", None) != self.policy_name:
            raise InputError(f"the engine rolls out a {getattr(engine, 'policy', None)!r} policy, not {self.policy_name!r}")
        self.metrics_fn = metrics
        self.stop_on_termination = bool(stop_on_termination)
        self.m = int(shape[0])
        obs0, _ = self.env.reset(seed=self.reset_seeds(0)[0])
        probe = np.asarray(supervisor(np.asarray(obs0, dtype=np.float64)[None]), dtype=np.float64)
        if probe.ndim == 1:
            probe = probe[:, None]
        if probe.ndim != 2 or probe.shape[0] != 1:
            raise InputError(f"supervisor(states) must return an n × p array of labels; got shape {probe.shape} for n = 1")
        self.p = int(probe.shape[1])
        if self.policy_name == "sign" and self.p != 1:
            raise InputError(f"policy='sign' needs one label per state (two discrete actions); the supervisor gives {self.p}")
        self.dim = self.m * self.p
        self.alpha = alpha
        self.theta_set = Free(self.dim) if theta_set is None else theta_set
        if self.theta_set.dim != self.dim:
            raise InputError(f"theta_set has dimension {self.theta_set.dim}, but θ has m·p = {self.dim} entries")
        self.theta1 = (np.zeros(self.dim) if theta1 is None
                       else as_finite_array(theta1, "theta1", ndim=1, shape=(self.dim,)))
        self.theta1.setflags(write=False)
        self.last_rollouts: list[Rollout] = []
        self.last_loss: RidgeLoss | None = None
        self.history: list[dict] = []
        self.rollout_seconds = 0.0
        self.label_seconds = 0.0

    # -- the rollout --------------------------------------------------------------------------------
    def theta_matrix(self, theta) -> np.ndarray:
        """θ as the m × p matrix (row-major unflattening, :func:`~regretlab.problems.base.theta_matrix`).

        Parameters
        ----------
        theta : array_like
            A flat vector of length d = m·p.

        Returns
        -------
        numpy.ndarray
            m × p.
        """
        return theta_matrix(theta, self.m, self.p)

    def reset_seeds(self, draw: int) -> list[int]:
        """The M env reset seeds of draw k: child k of ``SeedSequence(seed)`` (see the module docstring).

        Parameters
        ----------
        draw : int
            k ≥ 0.

        Returns
        -------
        list of int
            M seeds.
        """
        child = np.random.SeedSequence(self.seed, spawn_key=(int(draw),))
        return [int(v) for v in child.generate_state(self.rollouts, np.uint32)]

    def rollout(self, output: Callable[[np.ndarray], np.ndarray], reset_seed: int | None = None) -> Rollout:
        """Roll out the policy s -> action(output(s)) for T steps from the reset with ``reset_seed``
        (default: the first of draw 0), through gymnasium's ``reset``/``step`` loop.

        Parameters
        ----------
        output : callable
            Maps a state s to the policy's output z (an array of p entries).
        reset_seed : int, optional
            The seed of the env's reset.

        Returns
        -------
        Rollout
        """
        start = time.perf_counter()
        env = self.env
        s, first_info = env.reset(seed=self.reset_seeds(0)[0] if reset_seed is None else reset_seed)
        states, actions, rewards, infos = [], [], [], []
        for _ in range(self.horizon):
            s = np.asarray(s, dtype=np.float64)
            if not np.all(np.abs(s) < STATE_LIMIT):
                raise RolloutOverflowError(f"rollout reached a non-finite or huge state {s.tolist()}")
            states.append(s)
            a = self._act(np.asarray(output(s), dtype=np.float64).reshape(self.p))
            actions.append(a)
            s, r, terminated, truncated, info = env.step(a)
            rewards.append(float(r))
            infos.append(info)
            if truncated or (terminated and self.stop_on_termination):
                break
        ro = Rollout(np.array(states), actions, np.array(rewards), infos, first_info)
        ro.metrics = {"return": ro.total_reward, "steps": ro.steps}
        if self.metrics_fn is not None:
            ro.metrics.update(self.metrics_fn(env, ro))
        ro.seconds = time.perf_counter() - start
        return ro

    def policy_rollouts(self, theta, draw: int = 0) -> list[Rollout]:
        """Roll out the learner θ (z = θᵀs) from the M resets of draw k, without labelling.

        Parameters
        ----------
        theta : array_like
            The learner's policy, a flat vector of length d = m·p.
        draw : int, default 0
            k, which resets (:meth:`reset_seeds`).

        Returns
        -------
        list of Rollout
            M rollouts.
        """
        W = self.theta_matrix(theta)
        seeds = self.reset_seeds(draw)
        if self.engine is None:
            return [self.rollout(lambda s: s @ W, seed) for seed in seeds]
        start = time.perf_counter()
        out = [Rollout(np.asarray(states, dtype=np.float64), list(actions), np.asarray(rewards, dtype=float),
                       metrics={"return": float(np.sum(rewards)), "steps": int(len(states)), **metrics})
               for states, actions, rewards, metrics in self.engine.rollouts([W.ravel()] * len(seeds), seeds,
                                                                             self.horizon)]
        # an engine shared by several runs reports this run's share of the time (``last_seconds``)
        elapsed = getattr(self.engine, "last_seconds", time.perf_counter() - start) / len(out)
        for ro in out:
            ro.seconds = elapsed
            if not np.all(np.abs(ro.states) < STATE_LIMIT):
                raise RolloutOverflowError("rollout reached a non-finite or huge state")
        return out

    def policy_rollout(self, theta) -> Rollout:
        """Roll out the learner θ (z = θᵀs) from the first reset of draw 0, without labelling.

        Parameters
        ----------
        theta : array_like
            The learner's policy, a flat vector of length d = m·p.

        Returns
        -------
        Rollout
        """
        W = self.theta_matrix(theta)
        return self.rollout(lambda s: s @ W)

    def supervisor_rollout(self, reset_seed: int | None = None) -> Rollout:
        """Roll out the supervisor itself (its labels through the same ``policy`` map) from the reset with
        ``reset_seed`` (default: the first of draw 0, the learner's first initial state).

        Parameters
        ----------
        reset_seed : int, optional
            The seed of the env's reset.

        Returns
        -------
        Rollout
        """
        sup = self.supervisor
        return self.rollout(lambda s: np.asarray(sup(s[None]), dtype=np.float64).reshape(-1), reset_seed)

    def labels(self, states: np.ndarray) -> np.ndarray:
        """Supervisor labels u*_t for each row s_t (an n × p array).

        Parameters
        ----------
        states : numpy.ndarray
            States s_t as rows, n × m.

        Returns
        -------
        numpy.ndarray
            n × p.
        """
        U = np.asarray(self.supervisor(states), dtype=np.float64)
        return U[:, None] if U.ndim == 1 else U

    # -- the Problem protocol ------------------------------------------------------------------------
    def loss_at(self, theta_gen, alpha: float | None = None) -> RidgeLoss:
        """f_{θ'} for θ' = ``theta_gen``: roll out M times, label the visited states, return the exact
        ridge loss of all M·T samples (weight 1/(total steps)); advances the draw if ``resample``.

        Parameters
        ----------
        theta_gen : array_like
            The policy θ' rolled out, a flat vector of length d = m·p.
        alpha : float, optional
            The ridge weight α (default the problem's).

        Returns
        -------
        RidgeLoss
        """
        draw = self.draws if self.resample else 0
        rollouts = self.policy_rollouts(theta_gen, draw)
        self.draws += 1
        self.rollout_seconds += sum(ro.seconds for ro in rollouts)
        states = rollouts[0].states if len(rollouts) == 1 else np.concatenate([ro.states for ro in rollouts])
        t0 = time.perf_counter()
        U = self.labels(states)
        self.label_seconds += time.perf_counter() - t0
        self.last_rollouts = rollouts
        self.history.append(self.last_rollout_metrics)
        stats = RidgeStats.from_data(states, U, 1.0 / states.shape[0])
        self.last_loss = RidgeLoss(stats, self.alpha if alpha is None else alpha)
        return self.last_loss

    def state_to_dict(self) -> dict:
        """What :meth:`loss_at` depends on besides its arguments, for a run's checkpoint: the draw counter."""
        return {"draws": self.draws}

    def state_from_dict(self, doc: dict) -> None:
        """Continue from :meth:`state_to_dict`'s state (a resumed run draws what the interrupted one would have).

        Parameters
        ----------
        doc : dict
            What :meth:`state_to_dict` returned.
        """
        self.draws = int(doc["draws"])

    @property
    def last_rollout(self) -> Rollout | None:
        """The first rollout of the latest :meth:`loss_at` call."""
        return self.last_rollouts[0] if self.last_rollouts else None

    @property
    def last_rollout_metrics(self) -> dict:
        """Numeric metrics of the latest :meth:`loss_at` call, averaged over its M rollouts (the runner
        logs them per iteration)."""
        if not self.last_rollouts:
            return {}
        keys = self.last_rollouts[0].metrics
        return {k: float(np.mean([ro.metrics[k] for ro in self.last_rollouts])) for k in keys}

    @property
    def data_seconds(self) -> float:
        """Time spent collecting data (rollouts + supervisor labelling) over all :meth:`loss_at` calls."""
        return self.rollout_seconds + self.label_seconds

    def to_dict(self) -> dict:
        """A JSON-ready description (env factory, supervisor, T, α, policy, seeding, shapes, θ_1, Θ)."""
        return {"env": repr(self.env_factory), "supervisor": repr(self.supervisor), "horizon": self.horizon,
                "alpha": self.alpha, "policy": self.policy_name, "seed": self.seed, "rollouts": self.rollouts,
                "resample": self.resample, "m": self.m, "p": self.p,
                "theta1": self.theta1.tolist(), "theta_set": self.theta_set.to_dict()}

    def __repr__(self):
        return (f"GymProblem(env={self.env_factory!r}, m={self.m}, p={self.p}, horizon={self.horizon}, "
                f"alpha={self.alpha}, policy={self.policy_name!r})")
