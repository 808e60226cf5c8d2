"""The bifunction f_{θ'}(θ) = E_{p(τ;θ')} J_τ(θ) (Eq. imitation-obj) as a small protocol.

A *problem* knows how to roll out a distribution-generating parameter θ' and return the loss it induces
on the evaluation parameter θ. Everything else — the algorithms, the regret metrics, AOR — only talks to
this protocol, so a user plugs in their own system by implementing it.
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

import numpy as np

from ..errors import InputError
from ..losses.base import Loss
from ..sets import ThetaSet

__all__ = ["Problem", "STATE_LIMIT", "theta_matrix"]

#: states (and labels) beyond this magnitude are refused: their squares would overflow the loss' sums
STATE_LIMIT = 1e150


def theta_matrix(theta, m: int, p: int) -> np.ndarray:
    """θ as the m × p matrix of the policy u = θᵀs (row-major unflattening: entry i·p + j is θ[i, j]).

    Parameters
    ----------
    theta : array_like
        The flat parameter, length m·p.
    m, p : int
        The state and input dimensions.
    """
    x = np.asarray(theta, dtype=float)
    if x.shape != (m * p,):
        raise InputError(f"θ must be a flat vector of length m·p = {m * p}, got shape {x.shape}")
    return x.reshape(m, p)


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
        """Roll out θ' = ``theta_gen`` and return f_{θ'} (Eq. imitation-obj) with weight ``alpha``.

        Parameters
        ----------
        theta_gen : numpy.ndarray
            The policy θ' rolled out, a flat vector of length ``dim``.
        alpha : float, optional
            The regularization weight α of f_{θ'} (default the problem's ``alpha``).

        Returns
        -------
        Loss
            f_{θ'}, a function of the next policy θ.
        """
        ...
