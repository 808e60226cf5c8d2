"""Strongly convex per-iteration losses f_n with exact minimizers and declared assumptions."""

from .base import Certificate, Loss, Solution
from .ridge import RidgeLoss, RidgeStats

__all__ = ["Certificate", "Loss", "Solution", "RidgeLoss", "RidgeStats"]

# other convex losses through cvxpy + Clarabel (cvxpy itself is imported lazily, inside argmin)
from .convex import ConvexDataLoss, HingeLoss, HuberLoss, LogisticLoss

__all__ += ["ConvexDataLoss", "LogisticLoss", "HuberLoss", "HingeLoss"]
