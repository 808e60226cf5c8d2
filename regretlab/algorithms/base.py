"""Common interface of the on-policy algorithms of Section 4 (Algorithms 1–3).

Following scikit-learn, constructors only store parameters. An algorithm turns the loss f_n observed
after rolling out θ_n into the next policy θ_{n+1} through ``update``; anything it must remember
between iterations (DAgger's aggregate Σ f_m) lives in a state object from ``init_state`` that the
runner owns, so one algorithm object can drive many runs.
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError
from ..losses.base import Loss
from ..sets import ThetaSet


class OnPolicyAlgorithm:
    """Base class: ``update(state, theta, loss, theta_set, eta, alpha) -> θ_{n+1}``."""

    #: short name used by the CLI and in result files
    name = "algorithm"
    #: whether the algorithm takes a step size η (IG, MIG) or not (DAgger)
    uses_step_size = False

    def init_state(self) -> dict:
        """Fresh per-run state."""
        return {}

    def update(self, state: dict, theta: np.ndarray, loss: Loss, theta_set: ThetaSet,
               eta: float | None, alpha: float) -> np.ndarray:  # pragma: no cover - interface
        """θ_{n+1} from θ_n and f_n (formed with regularization weight α_n = ``alpha``)."""
        raise NotImplementedError

    @property
    def eta(self) -> float | None:
        """The configured step size η, or ``None`` for step-free algorithms."""
        return None

    def params(self) -> dict:
        """Constructor parameters, for result files."""
        return {"name": self.name}


def check_step_size(eta, name="eta") -> float:
    """A finite positive step size, or :class:`InputError`."""
    try:
        eta = float(eta)
    except (TypeError, ValueError) as exc:
        raise InputError(f"{name} must be a number, got {eta!r}") from exc
    if not np.isfinite(eta) or eta <= 0:
        raise InputError(f"{name} must be a finite positive step size, got {eta}")
    return eta
