"""Gaussian noise of a linear system and the exact moments of its trajectories (docs/system-format.md, ``[noise]``).

    s_{t+1} = M s_t + w_t,   w_t ~ N(0, W) independent,   s_1 ~ N(s̄_1, Σ_1),   M = A + Bθ'ᵀ.

The paper's bifunction is an expectation, f_{θ'}(θ) = E_{p(τ;θ')} J_τ(θ) (Eq. imitation-obj). For the ridge
loss of Section 8.1 it needs only the first two moments of the states, which follow exactly from

    μ_1 = s̄_1,  P_1 = Σ_1 + s̄_1 s̄_1ᵀ,   μ_{t+1} = M μ_t,   P_{t+1} = M P_t Mᵀ + W      (P_t = E[s_t s_tᵀ]),

so the expected loss is again a ridge loss with G = c Σ_t P_t, C = c Σ_t (P_t Kᵀ + μ_t kᵀ) and
κ = c Σ_t E‖K s_t + k‖² (:func:`expected_statistics`). With W = Σ_1 = 0 this is the deterministic rollout.

:func:`sample_states` draws M trajectories at once (one batched recursion over all of them) from a numpy
``Generator``; the draws do not depend on θ', so two rollouts from generators in the same state share
their noise (common random numbers), and :func:`sample_rollouts` advances several policies on the same
draws together.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from .._validate import as_finite_array
from ..errors import InputError

#: relative asymmetry ‖X − Xᵀ‖_max / max(1, ‖X‖_max) tolerated in a covariance (then symmetrized)
SYMMETRY_TOL = 1e-10
#: a covariance's smallest eigenvalue may be this far below 0, relative to its largest, before it is refused
PSD_TOL = 1e-12
#: default memory limit (bytes) of one batch of sampled trajectories; larger requests are refused
MAX_SAMPLE_BYTES = 2 * 1024 ** 3


def covariance(value, name: str, m: int) -> np.ndarray:
    """``value`` as an m × m symmetric positive semidefinite matrix, or :class:`InputError` naming ``name``.

    The error for an indefinite matrix states its smallest eigenvalue.
    """
    X = as_finite_array(value, name)
    if X.shape != (m, m):
        raise InputError(f"{name} must be an m × m = {m} × {m} covariance matrix, got shape {X.shape}")
    scale = max(1.0, float(np.max(np.abs(X))))
    asym = float(np.max(np.abs(X - X.T)))
    if asym > SYMMETRY_TOL * scale:
        raise InputError(f"{name} must be symmetric (a covariance), but |{name}[i,j] − {name}[j,i]| reaches {asym:.3g}")
    X = 0.5 * (X + X.T)
    smallest = float(np.linalg.eigvalsh(X)[0])
    if smallest < -PSD_TOL * scale:
        raise InputError(f"{name} must be positive semidefinite (a covariance), but its smallest eigenvalue is "
                         f"{smallest:.6g}")
    X.setflags(write=False)
    return X


def psd_factor(X: np.ndarray) -> np.ndarray:
    """L with L Lᵀ = X for a symmetric PSD X: √X elementwise for a diagonal X, else Q√Λ (singular X allowed)."""
    if not np.any(X - np.diag(np.diag(X))):
        return np.diag(np.sqrt(np.clip(np.diag(X), 0.0, None)))
    lam, Q = np.linalg.eigh(X)
    return Q * np.sqrt(np.clip(lam, 0.0, None))


def _multiplier(L: np.ndarray) -> tuple[bool, float | np.ndarray]:
    """How rows z ↦ (L z)ᵀ are applied to a tall Z: (True, scalar or row) for an elementwise product when L
    is diagonal, else (False, Lᵀ) for a matrix product.

    With equal diagonal entries (isotropic noise, same sign bits) the product is by that scalar: the same
    products, but numpy broadcasts a scalar several times faster than a length-m row over a tall Z.
    """
    diagonal = np.diag(L)
    if not np.any(L - np.diag(diagonal)):
        same = np.all(diagonal == diagonal[0]) and np.all(np.signbit(diagonal) == np.signbit(diagonal[0]))  # ±0 too
        return True, (float(diagonal[0]) if same else diagonal)
    return False, np.ascontiguousarray(L.T)


def _apply(Z: np.ndarray, multiplier: tuple[bool, float | np.ndarray], out: np.ndarray) -> np.ndarray:
    """``out`` = rows (L z)ᵀ of the rows of Z (n × m), L's :func:`_multiplier` given."""
    elementwise, factor = multiplier
    return np.multiply(Z, factor, out=out) if elementwise else np.matmul(Z, factor, out=out)


@dataclass(frozen=True, eq=False)
class GaussianNoise:
    """Process noise covariance W (w_t ~ N(0, W)) and initial-state covariance Σ_1 = ``s1_cov``."""

    W: np.ndarray
    s1_cov: np.ndarray

    @classmethod
    def from_values(cls, m: int, W=None, s1_cov=None) -> "GaussianNoise":
        """Validated noise of an m-state system; ``None`` entries are zero."""
        zero = np.zeros((m, m))
        return cls(covariance(zero if W is None else W, "W", m), covariance(zero if s1_cov is None else s1_cov,
                                                                              "s1_cov", m))

    @property
    def is_zero(self) -> bool:
        """Whether both covariances vanish (the deterministic system)."""
        return not (np.any(self.W) or np.any(self.s1_cov))

    @cached_property
    def W_factor(self) -> np.ndarray:
        """L_W with L_W L_Wᵀ = W."""
        return psd_factor(self.W)

    @cached_property
    def s1_factor(self) -> np.ndarray:
        """L_1 with L_1 L_1ᵀ = Σ_1."""
        return psd_factor(self.s1_cov)

    @cached_property
    def _multipliers(self) -> tuple:
        """(L_1's, L_W's) :func:`_multiplier`, decided once."""
        return _multiplier(self.s1_factor), _multiplier(self.W_factor)


#: up to this many states the moments are rolled out as one affine recursion in (vec P, μ, 1) by doubling
DOUBLING_MAX_STATES = 8


def moment_sequence(M: np.ndarray, s1: np.ndarray, noise: GaussianNoise, steps: int) -> tuple[np.ndarray, np.ndarray]:
    """(μ (N, m), P (N, m, m)): μ_t = E s_t and P_t = E[s_t s_tᵀ] for t = 1..N, by the moment recursion.

    For m ≤ :data:`DOUBLING_MAX_STATES` the recursion is run as the affine map z_{t+1} = T z_t of
    z = (vec P, μ, 1), vec(M P Mᵀ) = (M ⊗ M) vec P (row-major), by doubling: log₂N products instead of N
    steps. Otherwise step by step (:func:`moment_steps`).
    """
    m = len(s1)
    if m > DOUBLING_MAX_STATES:
        return moment_steps(M, s1, noise, steps)
    Z = _affine_doubling(M, s1, noise, steps)
    return Z[:, m * m:m * m + m], Z[:, :m * m].reshape(steps, m, m)


def moment_sums(M: np.ndarray, s1: np.ndarray, noise: GaussianNoise, steps: int) -> tuple[np.ndarray, np.ndarray]:
    """(Σ_t μ_t, Σ_t P_t) over t = 1..N, by the moment recursion (see :func:`moment_sequence`)."""
    m = len(s1)
    if m > DOUBLING_MAX_STATES:
        mu, P = moment_steps(M, s1, noise, steps)
        with np.errstate(over="ignore", invalid="ignore"):
            return mu.sum(axis=0), P.sum(axis=0)
    with np.errstate(over="ignore", invalid="ignore"):
        z = _affine_doubling(M, s1, noise, steps).sum(axis=0)
    return z[m * m:m * m + m], z[:m * m].reshape(m, m)


def moment_steps(M: np.ndarray, s1: np.ndarray, noise: GaussianNoise, steps: int) -> tuple[np.ndarray, np.ndarray]:
    """The moment recursion μ_{t+1} = Mμ_t, P_{t+1} = M P_t Mᵀ + W step by step: (μ (N, m), P (N, m, m))."""
    m = len(s1)
    mu = np.empty((steps, m))
    P = np.empty((steps, m, m))
    mu[0] = s1
    P[0] = noise.s1_cov + np.outer(s1, s1)
    with np.errstate(over="ignore", invalid="ignore"):  # an unstable loop overflows: the caller refuses it
        for t in range(steps - 1):
            mu[t + 1] = M @ mu[t]
            P[t + 1] = M @ P[t] @ M.T + noise.W
    return mu, P


def _affine_doubling(M: np.ndarray, s1: np.ndarray, noise: GaussianNoise, steps: int) -> np.ndarray:
    """Rows z_1..z_N of z_{t+1} = T z_t, z = (vec P_t, μ_t, 1): rows [k, 2k) are rows [0, k) times (T^k)ᵀ."""
    m = len(s1)
    q = m * m
    T = np.zeros((q + m + 1, q + m + 1))
    T[:q, :q] = (M[:, None, :, None] * M[None, :, None, :]).reshape(q, q)  # M ⊗ M
    T[:q, -1] = noise.W.ravel()
    T[q:q + m, q:q + m] = M
    T[-1, -1] = 1.0
    Z = np.empty((steps, q + m + 1))
    Z[0, :q] = (noise.s1_cov + np.outer(s1, s1)).ravel()
    Z[0, q:q + m] = s1
    Z[0, -1] = 1.0
    power_T = T.T
    filled = 1
    with np.errstate(over="ignore", invalid="ignore"):  # an unstable loop overflows: the caller refuses it
        while filled < steps:
            take = min(filled, steps - filled)
            np.matmul(Z[:take], power_T, out=Z[filled:filled + take])
            filled += take
            if filled < steps:
                power_T = power_T @ power_T
    return Z


def expected_statistics(sum_mu: np.ndarray, sum_P: np.ndarray, K: np.ndarray, k: np.ndarray, steps: int,
                        weight: float) -> tuple[np.ndarray, np.ndarray, float]:
    """(G, C, κ) of E c Σ_t ‖θᵀ s_t − (K s_t + k)‖² from the moment sums.

    G = c Σ P_t, C = c Σ (P_t Kᵀ + μ_t kᵀ) = G Kᵀ + c (Σ μ_t) kᵀ and
    κ = c Σ E‖K s_t + k‖² = tr(K G Kᵀ) + 2c kᵀK Σ μ_t + cN‖k‖².
    """
    G = weight * sum_P
    C = G @ K.T + weight * np.outer(sum_mu, k)
    const = float(np.sum((K @ G) * K) + 2.0 * weight * (k @ (K @ sum_mu)) + weight * steps * (k @ k))
    return G, C, const


def gram(X: np.ndarray, Y: np.ndarray | None = None) -> np.ndarray:
    """XᵀX (or XᵀY) for a tall X (n × m, n large).

    XᵀX of one column goes through einsum: OpenBLAS multithreads the rank-1 update behind it, which on a
    loaded machine costs milliseconds instead of microseconds.
    """
    if Y is None:
        return np.einsum("ti,tj->ij", X, X) if X.shape[1] == 1 else X.T @ X
    return X.T @ Y


def sample_bytes(trajectories: int, steps: int, m: int) -> int:
    """Bytes of one batch of sampled trajectories (float64): the noise draws, their innovations, the states of
    two policies rolled out together (the CRN pair of a sampled run) and a copy of one for its statistics."""
    return 8 * int(trajectories) * int(steps) * int(m) * 5


def check_sample_size(trajectories: int, steps: int, m: int, limit: int = MAX_SAMPLE_BYTES) -> None:
    """Refuse (:class:`InputError`) a batch of M × N × m sampled states that would not fit in ``limit`` bytes."""
    need = sample_bytes(trajectories, steps, m)
    if need > limit:
        raise InputError(f"sampling M × N × m = {trajectories} × {steps} × {m} states needs about "
                         f"{need / 1024 ** 3:.3g} GiB (noise draws, innovations, the states of two policies and a "
                         f"copy), more than the limit of {limit / 1024 ** 3:.3g} GiB; use fewer trajectories")


def draw_noise(steps: int, trajectories: int, m: int, rng: np.random.Generator) -> np.ndarray:
    """The standard normal draws of ``trajectories`` rollouts, shape (N, M_traj, m): z_1 for s_1, z_t for w_{t−1}.

    Refused before allocating when the batch would not fit in memory (:func:`check_sample_size`).
    """
    check_sample_size(trajectories, steps, m)
    return rng.standard_normal((int(steps), int(trajectories), int(m)))


def innovations(s1: np.ndarray, noise: GaussianNoise, draws: np.ndarray) -> np.ndarray:
    """The terms e_t of s_{t+1} = M s_t + e_{t+1} from the draws z (:func:`draw_noise`), shape (N, M_traj, m).

    e_1 = s_1 = s̄_1 + L_1 z_1 and e_t = w_{t−1} = L_W z_t: they do not depend on M (common random numbers).
    """
    steps, _, m = draws.shape
    first, rest = noise._multipliers
    E = np.empty_like(draws)
    _apply(draws[0], first, E[0])
    E[0] += s1
    if steps > 1:
        _apply(draws[1:].reshape(-1, m), rest, E[1:].reshape(-1, m))
    return E


def sample_rollouts(closed_loops: np.ndarray, s1: np.ndarray, noise: GaussianNoise, draws: np.ndarray) -> np.ndarray:
    """States of sampled rollouts of k closed loops M_1..M_k on the same draws, shape (N, k, M_traj, m).

    s_1 = e_1 and s_{t+1} = M_i s_t + e_{t+1} (:func:`innovations`), step by step: one batched product per
    step advances all k × M_traj trajectories (a stack of k products of M_traj × m by m × m), N − 1 steps in
    all. Each M_i's rollout is its own product in the stack, so it is bit-identical to rolling M_i out
    alone (k = 1): two policies rolled out together see exactly the noise, and get exactly the states,
    each would get alone.
    """
    loops = np.asarray(closed_loops, dtype=float)
    steps, trajectories, m = draws.shape
    S = np.empty((steps, len(loops), trajectories, m))
    S[:] = innovations(s1, noise, draws)[:, None]
    transposed = np.ascontiguousarray(np.swapaxes(loops, 1, 2))  # rows s_tᵀ times M_iᵀ
    product = np.empty(S.shape[1:])
    with np.errstate(over="ignore", invalid="ignore"):  # an unstable loop overflows: the caller refuses it
        for t in range(1, steps):
            np.matmul(S[t - 1], transposed, out=product)
            S[t] += product
    return S


def sample_states(M: np.ndarray, s1: np.ndarray, noise: GaussianNoise, draws: np.ndarray) -> np.ndarray:
    """States of sampled rollouts of one closed loop M from their draws z (:func:`draw_noise`), (N, M_traj, m).

    s_1 = s̄_1 + L_1 z_1 and s_{t+1} = M s_t + L_W z_{t+1}: :func:`sample_rollouts` with k = 1. The draws do
    not depend on M, so the same draws give the same noise for any θ' (common random numbers).
    """
    return sample_rollouts(M[None], s1, noise, draws)[:, 0]
