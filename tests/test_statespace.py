"""python-control interoperability: a discrete StateSpace with a dlqr supervisor (docs/system-format.md)."""

from __future__ import annotations

import numpy as np
from scipy.linalg import solve_discrete_are, solve_discrete_lyapunov

from regretlab.algorithms import DAgger
from regretlab.problems import LinearSystem, lqr_supervisor
from regretlab.runner import run
from regretlab.sets import Box


def test_statespace_with_dlqr_supervisor_matches_raw_matrices():
    import control

    A = np.array([[1.0, 0.1], [0.0, 1.0]])
    B = np.array([[0.0], [0.1]])
    sys = control.ss(A, B, np.eye(2), np.zeros((2, 1)), dt=0.1)
    Q, R = np.diag([1.0, 0.5]), np.array([[2.0]])
    K = lqr_supervisor(sys, Q=Q, R=R)
    # independent of how lqr_supervisor computes K: the closed loop A + BK is stable, and the cost-to-go
    # of u = Ks (the Lyapunov solution P_K = Q + KᵀRK + (A + BK)ᵀ P_K (A + BK)) is the stabilizing
    # solution P of the discrete Riccati equation (scipy), with K = −(R + BᵀPB)⁻¹BᵀPA
    closed = A + B @ K
    assert np.max(np.abs(np.linalg.eigvals(closed))) < 1
    P_K = solve_discrete_lyapunov(closed.T, Q + K.T @ R @ K)
    P = solve_discrete_are(A, B, Q, R)
    np.testing.assert_allclose(P_K, P, rtol=1e-9)
    np.testing.assert_allclose(K, -np.linalg.solve(R + B.T @ P @ B, B.T @ P @ A), rtol=1e-9)
    # any other gain costs more: trace P_K grows under a perturbation of K
    for dK in (np.array([[0.05, 0.0]]), np.array([[0.0, -0.05]])):
        worse = solve_discrete_lyapunov((A + B @ (K + dK)).T, Q + (K + dK).T @ R @ (K + dK))
        assert np.trace(worse) > np.trace(P_K)
    box = Box([-5.0, -5.0], [0.0, 0.0])
    a = LinearSystem.from_statespace(sys, K, [1.0, 0.0], 40, alpha=0.1, theta_set=box, theta1=[-1.0, -1.0])
    b = LinearSystem(A, B, K, [1.0, 0.0], 40, alpha=0.1, theta_set=box, theta1=[-1.0, -1.0])
    ra, rb = run(a, DAgger(), 10), run(b, DAgger(), 10)
    assert np.array_equal(ra.thetas, rb.thetas)
    # the learner can represent the supervisor (θ = Kᵀ, k = 0): with a vanishing ridge weight the first
    # DAgger step recovers it from any visited data
    tiny = LinearSystem.from_statespace(sys, K, [1.0, 0.0], 40, alpha=1e-10, theta1=[-1.0, -1.0])
    assert np.allclose(run(tiny, DAgger(), 2).thetas[1], K.ravel(), atol=1e-6)


def test_lqr_supervisor_is_the_limit_of_the_riccati_recursion_and_refuses_unstabilizable_systems():
    """K against an independent route: the finite-horizon Riccati recursion run to its fixed point."""
    import pytest

    from regretlab.errors import InputError

    rng = np.random.default_rng(5)
    A, B = rng.normal(size=(3, 3)), rng.normal(size=(3, 2))
    Q, R = np.diag([1.0, 2.0, 0.5]), np.diag([0.3, 1.0])
    P = Q.copy()
    for _ in range(5000):
        P = Q + A.T @ P @ A - A.T @ P @ B @ np.linalg.solve(R + B.T @ P @ B, B.T @ P @ A)
    gain = -np.linalg.solve(R + B.T @ P @ B, B.T @ P @ A)
    np.testing.assert_allclose(lqr_supervisor(A, B, Q, R), gain, rtol=1e-9, atol=1e-12)
    with pytest.raises(InputError, match="no LQR gain"):
        lqr_supervisor([[2.0]], [[0.0]])  # unstable and uncontrollable: no stabilizing solution
