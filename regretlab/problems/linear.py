"""Linear dynamical systems with a linear learner and an affine supervisor (Section 8.1).

    s_{t+1} = A s_t + B u_t,   learner u_t = θᵀ s_t (θ ∈ R^{m×p}),   supervisor u*_t = K s_t + k.

Rolling out θ' gives s_t = (A + Bθ'ᵀ)^{t−1} s_1 for t = 1..N, and the ridge loss of Section 8.1,

    f_{θ'}(θ) = c Σ_{t=1}^{N} ‖θᵀ s_t − (K s_t + k)‖² + (α/2)‖θ‖²_F,

with c = 1/N (``reduction="mean"``, the paper's J_τ) or c = 1 (``"sum"``, Section 8.1's display).
θ is flattened row-major: entry ``i*p + j`` is θ[i, j].
"""

from __future__ import annotations

import numpy as np

from .._validate import as_finite_array
from ..errors import InputError, RolloutOverflowError
from ..losses.ridge import RidgeLoss, RidgeStats
from ..sets import Free, ThetaSet

#: states beyond this magnitude make the squared-state sums overflow: the rollout is refused
STATE_LIMIT = 1e150

REDUCTIONS = ("mean", "sum")


class LinearSystem:
    """The bifunction f_{θ'}(θ) of a linear dynamical system (Section 8.1); implements :class:`Problem`."""

    def __init__(self, A, B, K, s1, steps: int, k=None, alpha: float = 0.1, reduction: str = "mean",
                 theta_set: ThetaSet | None = None, theta1=None):
        A = as_finite_array(A, "A", ndim=2)
        m = A.shape[0]
        if A.shape != (m, m):
            raise InputError(f"A must be square (m × m), got shape {A.shape}")
        B = as_finite_array(B, "B")
        if B.ndim == 1 and B.shape == (m,):
            B = B[:, None]
        if B.ndim != 2 or B.shape[0] != m:
            raise InputError(f"B must be m × p with m = {m} rows (A is {m} × {m}), got shape {B.shape}")
        p = B.shape[1]
        K = as_finite_array(K, "K")
        if K.ndim == 1 and p == 1 and K.shape == (m,):
            K = K[None, :]
        if K.shape != (p, m):
            raise InputError(f"supervisor K must be p × m = {p} × {m}, got shape {K.shape}")
        k = np.zeros(p) if k is None else as_finite_array(k, "k", ndim=1, shape=(p,))
        s1 = as_finite_array(s1, "s1", ndim=1, shape=(m,))
        if int(steps) != steps or steps < 1:
            raise InputError(f"steps (N) must be a positive integer, got {steps!r}")
        alpha = float(as_finite_array(alpha, "alpha", ndim=0))
        if alpha < 0:
            raise InputError(f"alpha must be ≥ 0, got {alpha}")
        if reduction not in REDUCTIONS:
            raise InputError(f"reduction must be one of {REDUCTIONS}, got {reduction!r}")
        d = m * p
        theta_set = Free(d) if theta_set is None else theta_set
        if theta_set.dim != d:
            raise InputError(f"theta_set has dimension {theta_set.dim}, but θ has m·p = {d} entries")
        theta1 = np.zeros(d) if theta1 is None else as_finite_array(theta1, "theta1", ndim=1, shape=(d,))
        if not theta_set.contains(theta1):
            raise InputError(f"theta1 = {theta1.tolist()} is outside Θ ({theta_set.to_dict()})")
        for arr in (A, B, K, k, s1, theta1):
            arr.setflags(write=False)
        self.A, self.B, self.K, self.k, self.s1 = A, B, K, k, s1
        self.m, self.p, self.dim = m, p, d
        self.steps = int(steps)
        self.alpha = alpha
        self.reduction = reduction
        self.theta_set = theta_set
        self.theta1 = theta1

    # -- construction from python-control --------------------------------------------------------
    @classmethod
    def from_statespace(cls, sys, K, s1, steps: int, **kwargs) -> "LinearSystem":
        """From a discrete-time python-control ``StateSpace`` (its A and B) and a supervisor gain K.

        For an LQR supervisor use ``K = -control.dlqr(sys, Q, R)[0]`` (``dlqr`` returns the gain of
        u = −K_lqr s), or :func:`lqr_supervisor`.
        """
        dt = getattr(sys, "dt", None)
        if dt is None or dt is False or dt == 0:
            raise InputError("the StateSpace must be discrete time (dt > 0 or True): s_{t+1} = A s_t + B u_t")
        return cls(np.asarray(sys.A), np.asarray(sys.B), K, s1, steps, **kwargs)

    # -- the rollout --------------------------------------------------------------------------------
    def theta_matrix(self, theta) -> np.ndarray:
        """θ as the m × p matrix (row-major unflattening)."""
        x = np.asarray(theta, dtype=float)
        if x.shape != (self.dim,):
            raise InputError(f"θ must be a flat vector of length m·p = {self.dim}, got shape {x.shape}")
        return x.reshape(self.m, self.p)

    def closed_loop(self, theta) -> np.ndarray:
        """A + Bθᵀ, the closed-loop matrix of policy θ."""
        return self.A + self.B @ self.theta_matrix(theta).T

    def states(self, theta_gen) -> np.ndarray:
        """The N × m matrix of states s_1..s_N, s_t = (A + Bθ'ᵀ)^{t−1} s_1, visited by θ' = ``theta_gen``.

        Computed by doubling: rows [k, 2k) are rows [0, k) times (M^k)ᵀ, so log₂N products instead of a
        Python loop of N steps. Raises :class:`RolloutOverflowError` if the states pass 1e150.
        """
        M = self.closed_loop(theta_gen)
        S = np.empty((self.steps, self.m))
        S[0] = self.s1
        power_T = M.T  # (M^filled)ᵀ
        filled = 1
        with np.errstate(over="ignore", invalid="ignore"):
            while filled < self.steps:
                take = min(filled, self.steps - filled)
                np.matmul(S[:take], power_T, out=S[filled:filled + take])
                filled += take
                if filled < self.steps:
                    power_T = power_T @ power_T
        if not np.all(np.abs(S) < STATE_LIMIT):  # also catches inf and nan
            radius = float(np.max(np.abs(np.linalg.eigvals(M))))
            raise RolloutOverflowError(
                f"rollout of θ' = {np.asarray(theta_gen).tolist()} overflows: the closed loop A + Bθ'ᵀ has "
                f"spectral radius {radius:.4g}, and the states exceed {STATE_LIMIT:g} within {self.steps} steps; "
                "shrink Θ to stabilizing gains or reduce steps",
                theta=np.asarray(theta_gen, dtype=float).copy(),
            )
        return S

    def labels(self, states: np.ndarray) -> np.ndarray:
        """Supervisor labels u*_t = K s_t + k for each row s_t."""
        return states @ self.K.T + self.k

    @property
    def weight(self) -> float:
        """c = 1/N (``mean``) or 1 (``sum``)."""
        return 1.0 / self.steps if self.reduction == "mean" else 1.0

    def loss_at(self, theta_gen, alpha: float | None = None) -> RidgeLoss:
        """f_{θ'} of Section 8.1 for θ' = ``theta_gen``, with regularization ``alpha`` (default: self.alpha)."""
        S = self.states(theta_gen)
        stats = RidgeStats.from_data(S, self.labels(S), self.weight)
        return RidgeLoss(stats, self.alpha if alpha is None else alpha)

    # -- description ----------------------------------------------------------------------------------
    def to_dict(self) -> dict:
        """The TOML tables of docs/system-format.md as a dict (for saving a run's configuration)."""
        return {
            "system": {"A": self.A.tolist(), "B": self.B.tolist(), "s1": self.s1.tolist(), "steps": self.steps},
            "supervisor": {"K": self.K.tolist(), "k": self.k.tolist()},
            "learner": {"alpha": self.alpha, "reduction": self.reduction, "theta1": self.theta1.tolist(),
                        "theta_set": self.theta_set.to_dict()},
        }

    def __repr__(self):
        return f"LinearSystem(m={self.m}, p={self.p}, steps={self.steps}, alpha={self.alpha}, theta_set={self.theta_set})"


def lqr_supervisor(sys_or_A, B=None, Q=None, R=None) -> np.ndarray:
    """Supervisor gain K = −K_lqr from ``control.dlqr`` (so that u* = K s is the LQR control)."""
    import control

    if B is None:
        A, B = np.asarray(sys_or_A.A), np.asarray(sys_or_A.B)
    else:
        A, B = np.asarray(sys_or_A, dtype=float), np.asarray(B, dtype=float)
    Q = np.eye(A.shape[0]) if Q is None else Q
    R = np.eye(B.shape[1]) if R is None else R
    K_lqr, _, _ = control.dlqr(A, B, Q, R)
    return -np.asarray(K_lqr)
