"""The per-iteration loss f_n(θ) = f_{θ_n}(θ) (Eq. imitation-obj) and its exact minimizer over Θ.

Every loss declares its assumptions the way cvxpy atoms declare curvature: ``strong_convexity`` (the
α of Assumption 1 for this f), ``smoothness`` (the γ of Assumption 2, ``None`` when f is not smooth),
and returns from :meth:`Loss.argmin` a :class:`Solution` carrying a certificate of optimality.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass
from functools import cached_property
from typing import Callable

import numpy as np

from ..sets import ThetaSet


@dataclass(frozen=True)
class Certificate:
    """Evidence that a solution is the exact minimizer.

    ``kkt_residual`` is the relative projected-gradient residual ‖x − P_Θ(x − ∇f(x)/L)‖/max(1, ‖x‖)
    (zero iff the KKT conditions hold; for a non-smooth loss, the same with a subgradient recovered
    from the solver's dual variables). ``duality_gap`` is set by conic solvers. ``method`` names the
    solver that produced the point and ``note`` records fallbacks (e.g. a Clarabel failure).
    """

    kkt_residual: float
    method: str
    iterations: int = 0
    duality_gap: float | None = None
    note: str = ""

    def to_dict(self) -> dict:
        """The certificate as a JSON-ready dict."""
        return {
            "kkt_residual": self.kkt_residual,
            "method": self.method,
            "iterations": self.iterations,
            "duality_gap": self.duality_gap,
            "note": self.note,
        }


class Solution:
    """θ* = argmin_{θ∈Θ} f(θ), its value f(θ*), and a :class:`Certificate` (computed on first access)."""

    __slots__ = ("theta", "value", "_make_certificate", "__dict__")

    def __init__(self, theta: np.ndarray, value: float, certificate: Callable[[], Certificate] | Certificate):
        self.theta = theta
        self.value = value
        self._make_certificate = certificate

    @cached_property
    def certificate(self) -> Certificate:
        """The :class:`Certificate` of optimality (computed once, on first access)."""
        made = self._make_certificate
        return made if isinstance(made, Certificate) else made()

    def __repr__(self):
        return f"Solution(theta={self.theta!r}, value={self.value!r})"


class Loss(ABC):
    """Interface of a strongly convex per-iteration loss f(θ) = data term + (α/2)‖θ‖².

    An abstract base class: a subclass must provide ``value``, ``grad``, ``hessian``, ``argmin``,
    ``with_alpha``, ``__add__`` (the sum Σ f_m that DAgger minimizes: data terms and regularization
    weights add) and the declared assumptions ``strong_convexity`` and ``smoothness``, or it cannot be
    instantiated. :func:`regretlab.testing.check_loss` checks a loss against finite differences, its
    Hessian's eigenvalues and an independent solver.
    """

    dim: int
    alpha: float

    @abstractmethod
    def value(self, theta: np.ndarray) -> float:
        """f(θ).

        Parameters
        ----------
        theta : numpy.ndarray
            A flat vector of length ``dim`` (row-major θ for a multi-output policy).

        Returns
        -------
        float
        """

    @abstractmethod
    def grad(self, theta: np.ndarray) -> np.ndarray:
        """∇f(θ) (a subgradient for a non-smooth loss).

        Parameters
        ----------
        theta : numpy.ndarray
            A flat vector of length ``dim`` (row-major θ for a multi-output policy).

        Returns
        -------
        numpy.ndarray
            A flat vector of length ``dim``.
        """

    @abstractmethod
    def hessian(self, theta: np.ndarray) -> np.ndarray:
        """∇²f(θ) as a dense d × d matrix.

        Parameters
        ----------
        theta : numpy.ndarray
            Where to evaluate it: a flat vector of length ``dim`` (row-major θ for a multi-output policy).

        Returns
        -------
        numpy.ndarray
            d × d, symmetric.
        """

    @abstractmethod
    def argmin(self, theta_set: ThetaSet) -> Solution:
        """θ* = argmin_{θ∈Θ} f(θ), exact, with a certificate.

        Parameters
        ----------
        theta_set : ThetaSet
            Θ (:mod:`regretlab.sets`).

        Returns
        -------
        Solution
            θ*, f(θ*) and a :class:`Certificate` of optimality.
        """

    @abstractmethod
    def with_alpha(self, alpha: float) -> "Loss":
        """The same data term with regularization weight ``alpha`` (AOR's Tune changes α).

        Parameters
        ----------
        alpha : float
            The new weight α ≥ 0 of (α/2)‖θ‖².

        Returns
        -------
        Loss
            A new loss; this one is unchanged.
        """

    @abstractmethod
    def __add__(self, other: "Loss") -> "Loss":
        """Σ f: data terms and regularization weights add."""

    @property
    @abstractmethod
    def strong_convexity(self) -> float:
        """A modulus α_f > 0 with f α_f-strongly convex (Assumption 1)."""

    @property
    @abstractmethod
    def smoothness(self) -> float | None:
        """γ_f with ∇f γ_f-Lipschitz (Assumption 2), or ``None`` if f is not smooth."""

    @property
    def is_smooth(self) -> bool:
        """Whether the smoothness-based results (IG, MIG theorems) can apply to this loss."""
        return self.smoothness is not None

    def excess(self, theta: np.ndarray, solution: Solution) -> float:
        """Instantaneous regret f(θ) − f(θ*) for a solution θ* of this loss.

        Parameters
        ----------
        theta : numpy.ndarray
            The policy θ played, a flat vector of length ``dim``.
        solution : Solution
            This loss's :meth:`argmin` over Θ.

        Returns
        -------
        float
            f(θ) − f(θ*) ≥ 0 for θ ∈ Θ.
        """
        return float(self.value(theta) - solution.value)

    def __radd__(self, other):
        if other == 0:  # so that sum(losses) works
            return self
        return NotImplemented
