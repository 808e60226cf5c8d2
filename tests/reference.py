"""Independent reference values the tests compare regretlab against (Section 8.1's loss of a linear system).

Everything here is written from the definitions, step by step, sharing no code with regretlab: the rollout
s_{t+1} = (A + Bθ'ᵀ)s_t as a plain loop (regretlab doubles), the loss, gradient and Hessian from the raw
states (regretlab goes through sufficient statistics and forward-mode derivatives), the argmin over a box as
bounded least squares (scipy's BVLS; regretlab has its own active-set solver).
"""

from __future__ import annotations

import numpy as np


def plain_rollout(system, theta_gen):
    """States s_1..s_N visited by θ' (rows, N × m) and the supervisor's labels u*_t = K s_t + k (N × p)."""
    gain = np.asarray(theta_gen, dtype=float).reshape(system.m, system.p)  # row-major θ (m × p)
    S = [np.asarray(system.s1, dtype=float)]
    for _ in range(system.steps - 1):
        S.append((system.A + system.B @ gain.T) @ S[-1])
    S = np.array(S)
    return S, S @ system.K.T + system.k


def loss_value(system, theta_gen, x, alpha=None):
    """f_{θ'}(x) = c Σ_t ‖xᵀ s_t − u*_t‖² + α/2 ‖x‖² over the rollout of θ'."""
    alpha = system.alpha if alpha is None else alpha
    S, U = plain_rollout(system, theta_gen)
    X = np.asarray(x, dtype=float).reshape(system.m, system.p)
    return system.weight * np.sum((S @ X - U) ** 2) + 0.5 * alpha * np.sum(X**2)


def loss_grad(system, theta_gen, x, alpha=None):
    """∇f_{θ'}(x) = 2c Σ_t s_t (xᵀ s_t − u*_t)ᵀ + αx, flattened row-major."""
    alpha = system.alpha if alpha is None else alpha
    S, U = plain_rollout(system, theta_gen)
    X = np.asarray(x, dtype=float).reshape(system.m, system.p)
    return (2 * system.weight * S.T @ (S @ X - U) + alpha * X).ravel()


def loss_hessian(system, theta_gen, alpha=None):
    """∇²f_{θ'} = 2c (Σ_t s_t s_tᵀ) ⊗ I_p + αI (constant in x)."""
    alpha = system.alpha if alpha is None else alpha
    S, _ = plain_rollout(system, theta_gen)
    return 2 * system.weight * np.kron(S.T @ S, np.eye(system.p)) + alpha * np.eye(system.dim)


def loss_jacobian(system, theta_gen, x, h=1e-6):
    """∂_{θ'}∇f_{θ'}(x) by central differences in θ' (d × d, column j = ∂/∂θ'_j)."""
    theta_gen = np.asarray(theta_gen, dtype=float)
    cols = [(loss_grad(system, theta_gen + h * e, x) - loss_grad(system, theta_gen - h * e, x)) / (2 * h)
            for e in np.eye(system.dim)]
    return np.stack(cols, axis=1)


def box_argmin(system, theta_gen, alpha=None):
    """argmin_Θ f_{θ'} for a box Θ: ‖[√c (S ⊗ I_p); √(α/2) I] x − [√c u*; 0]‖² by scipy's BVLS."""
    from scipy.optimize import lsq_linear

    alpha = system.alpha if alpha is None else alpha
    S, U = plain_rollout(system, theta_gen)
    c = system.weight
    M = np.vstack([np.sqrt(c) * np.kron(S, np.eye(system.p)), np.sqrt(alpha / 2) * np.eye(system.dim)])
    rhs = np.concatenate([np.sqrt(c) * U.ravel(), np.zeros(system.dim)])
    box = system.theta_set
    return lsq_linear(M, rhs, bounds=(box.lower, box.upper), method="bvls", tol=1e-14).x


def grid(box, n: int) -> np.ndarray:
    """The n^d points of a regular grid over a box (corners included)."""
    axes = [np.linspace(lo, hi, n) for lo, hi in zip(box.lower, box.upper)]
    return np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, len(axes))
