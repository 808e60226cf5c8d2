"""Imitation Gradient (Algorithm 2) and Multiple Imitation Gradient (Algorithm 3).

IG:  θ_{n+1} = P_Θ(θ_n − η∇f_n(θ_n)).
MIG: K projected steps of size η on the same f_n: θ_n^{k+1} = P_Θ(θ_n^k − η∇f_n(θ_n^k)),
     θ_{n+1} = θ_n^{K+1}. (The authors' code used steps of η/K: ``divide_eta_by_K=True``.)
"""

from __future__ import annotations

from ..errors import InputError
from .base import OnPolicyAlgorithm, check_step_size


class ImitationGradient(OnPolicyAlgorithm):
    """Projected online gradient descent on the on-policy losses (Algorithm 2), step size η."""

    name = "ig"
    uses_step_size = True

    def __init__(self, eta: float):
        self._eta = check_step_size(eta)

    @property
    def eta(self):
        return self._eta

    def update(self, state, theta, loss, theta_set, eta, alpha):
        """θ_{n+1} = P_Θ(θ_n − η∇f_n(θ_n)); ``eta`` overrides the configured η (AOR's step rule)."""
        step = self._eta if eta is None else eta
        return theta_set.project(theta - step * loss.grad(theta))

    def params(self):
        return {"name": self.name, "eta": self._eta}


class MultipleImitationGradient(OnPolicyAlgorithm):
    """K projected gradient steps per iteration on f_n (Algorithm 3); K = 1 is Imitation Gradient."""

    name = "mig"
    uses_step_size = True

    def __init__(self, eta: float, K: int = 20, divide_eta_by_K: bool = False):
        self._eta = check_step_size(eta)
        if int(K) != K or K < 1:
            raise InputError(f"K (inner steps) must be a positive integer, got {K!r}")
        self.K = int(K)
        self.divide_eta_by_K = bool(divide_eta_by_K)

    @property
    def eta(self):
        return self._eta

    def update(self, state, theta, loss, theta_set, eta, alpha):
        """θ_{n+1} = θ_n^{K+1}, each inner step P_Θ(θ − η'∇f_n(θ)) with η' = η (or η/K)."""
        step = self._eta if eta is None else eta
        for _ in range(self.K):
            g = loss.grad(theta)
            # η·∇f/K evaluated as the authors' code wrote it (w − η·grad/K), bit for bit
            theta = theta_set.project(theta - step * g / self.K if self.divide_eta_by_K else theta - step * g)
        return theta

    def params(self):
        return {"name": self.name, "eta": self._eta, "K": self.K, "divide_eta_by_K": self.divide_eta_by_K}
