"""Problems: the bifunction f_{θ'}(θ) of Eq. (imitation-obj) for concrete systems."""

from .base import Problem
from .linear import LinearSystem, lqr_supervisor

__all__ = ["Problem", "LinearSystem", "lqr_supervisor"]
