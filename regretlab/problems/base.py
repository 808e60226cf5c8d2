"""The bifunction f_{θ'}(θ) = E_{p(τ;θ')} J_τ(θ) (Eq. imitation-obj) as a small protocol.

A *problem* knows how to roll out a distribution-generating parameter θ' and return the loss it induces
on the evaluation parameter θ. Everything else — the algorithms, the regret metrics, AOR — only talks to
this protocol, so a user plugs in their own system by implementing it.
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

import numpy as np

from ..losses.base import Loss
from ..sets import ThetaSet


@runtime_checkable
class Problem(Protocol):
    """What an on-policy algorithm needs from a system.

    ``dim`` is d, ``theta_set`` is Θ, ``alpha`` the default regularization weight, ``theta1`` the default
    first policy, and ``loss_at(theta_gen, alpha)`` rolls out θ' = ``theta_gen`` and returns f_{θ'}
    with regularization weight ``alpha`` (the problem's own ``alpha`` when ``None``).
    """

    dim: int
    theta_set: ThetaSet
    alpha: float
    theta1: np.ndarray

    def loss_at(self, theta_gen: np.ndarray, alpha: float | None = None) -> Loss:
        """Roll out θ' = ``theta_gen`` and return f_{θ'} (Eq. imitation-obj) with weight ``alpha``."""
        ...
