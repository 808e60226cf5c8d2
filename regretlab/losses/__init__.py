"""Strongly convex per-iteration losses f_n with exact minimizers and declared assumptions.

``RidgeLoss`` is the quadratic loss of DAgger/IG/MIG on linear policies; the losses of
:mod:`regretlab.losses.convex` (logistic, Huber, hinge + L2) go through cvxpy + Clarabel, with cvxpy
imported lazily inside ``argmin``.
"""

from .base import Certificate, Loss, Solution
from .convex import ConvexDataLoss, HingeLoss, HuberLoss, LogisticLoss
from .ridge import RidgeLoss, RidgeStats

__all__ = ["Certificate", "Loss", "Solution", "RidgeLoss", "RidgeStats", "ConvexDataLoss", "LogisticLoss",
           "HuberLoss", "HingeLoss"]
