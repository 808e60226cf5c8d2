"""Strongly convex per-iteration losses f_n with exact minimizers and declared assumptions."""

from .base import Certificate, Loss, Solution
from .ridge import RidgeLoss, RidgeStats

__all__ = ["Certificate", "Loss", "Solution", "RidgeLoss", "RidgeStats"]
