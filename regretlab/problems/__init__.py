"""Problems: the bifunction f_{θ'}(θ) of Eq. (imitation-obj) for concrete systems.

``LinearSystem`` (Section 8.1) and ``GymProblem`` (any gymnasium env with a Box observation space and a
supervisor callable; gymnasium is imported only when an environment is made).
"""

from .base import Problem
from .gym import GymProblem
from .linear import LinearSystem
from .lqr import lqr_supervisor

__all__ = ["Problem", "GymProblem", "LinearSystem", "lqr_supervisor"]
