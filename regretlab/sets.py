"""The parameter set Θ ⊂ R^d (Section 3): a convex compact box or ball, or all of R^d.

Each set gives the Euclidean projection P_Θ(θ) = argmin_{θ'∈Θ} ‖θ' − θ‖ used by Imitation Gradient
(Alg. 2) and Multiple Imitation Gradient (Alg. 3), the diameter D = max ‖θ₁ − θ₂‖ used by the regret
bounds, a membership test, and the cvxpy constraint for convex programs over Θ.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass, field

import numpy as np

from ._validate import as_finite_array
from .errors import EmptySetError, InputError

#: slack allowed when testing membership, relative to the set's scale
MEMBERSHIP_TOL = 1e-9


def _freeze(value):
    """A hashable copy of a JSON-like value (lists → tuples, dicts → sorted item tuples)."""
    if isinstance(value, dict):
        return tuple(sorted((k, _freeze(v)) for k, v in value.items()))
    if isinstance(value, (list, tuple)):
        return tuple(_freeze(v) for v in value)
    return value


class ThetaSet(ABC):
    """Common interface of Θ: ``dim``, ``project``, ``diameter``, ``contains``, ``cvxpy_constraints``.

    An abstract base class: a subclass that does not implement every abstract method cannot be
    instantiated. Sets compare equal (and hash) by their kind and parameters.
    """

    dim: int

    @abstractmethod
    def project(self, theta: np.ndarray) -> np.ndarray:
        """P_Θ(θ), the Euclidean projection onto Θ.

        Parameters
        ----------
        theta : array_like
            A flat vector of length ``dim``.

        Returns
        -------
        numpy.ndarray
            The point of Θ nearest to θ (a new array).
        """

    @property
    @abstractmethod
    def diameter(self) -> float:
        """D = max_{θ₁,θ₂∈Θ} ‖θ₁ − θ₂‖ (``inf`` for an unbounded Θ)."""

    @abstractmethod
    def contains(self, theta: np.ndarray, tol: float = MEMBERSHIP_TOL) -> bool:
        """Whether θ ∈ Θ up to ``tol`` (relative to the set's scale).

        Parameters
        ----------
        theta : array_like
            A flat vector of length ``dim``.
        tol : float, default MEMBERSHIP_TOL
            The slack allowed, relative to the set's scale (its bounds, its radius).

        Returns
        -------
        bool
        """

    @abstractmethod
    def cvxpy_constraints(self, var) -> list:
        """The constraints ``var ∈ Θ`` as a list of cvxpy constraints.

        Parameters
        ----------
        var : cvxpy.Variable
            A vector variable of length ``dim``.

        Returns
        -------
        list of cvxpy.Constraint
            Empty for Θ = R^d.
        """

    @abstractmethod
    def to_dict(self) -> dict:
        """The TOML/JSON form of ``theta_set`` (docs/system-format.md)."""

    def _key(self) -> tuple:
        """What identifies the set: its kind and parameters (for ``==`` and ``hash``)."""
        return (type(self).__name__, _freeze(self.to_dict()))

    def __eq__(self, other):
        if not isinstance(other, ThetaSet):
            return NotImplemented
        return type(self) is type(other) and self._key() == other._key()

    def __hash__(self):
        return hash(self._key())

    def _check_dim(self, theta) -> np.ndarray:
        x = np.asarray(theta, dtype=float)
        if x.shape != (self.dim,):
            raise InputError(f"θ must be a flat vector of length {self.dim}, got shape {x.shape}")
        return x


@dataclass(frozen=True, eq=False)
class Box(ThetaSet):
    """Θ = {θ : lower ≤ θ ≤ upper} (coordinate-wise), a convex compact box.

    Parameters
    ----------
    lower, upper : array_like
        The bounds, flat vectors of the same length d with lower ≤ upper (else :class:`EmptySetError`).
    """

    lower: np.ndarray
    upper: np.ndarray
    dim: int = field(init=False)

    def __post_init__(self):
        lo = as_finite_array(self.lower, "theta_set.lower", ndim=1)
        hi = as_finite_array(self.upper, "theta_set.upper", ndim=1)
        if lo.shape != hi.shape:
            raise InputError(f"box lower {lo.shape} and upper {hi.shape} must have the same length")
        if np.any(lo > hi):
            bad = np.flatnonzero(lo > hi).tolist()
            raise EmptySetError(f"empty box Θ: lower > upper at coordinates {bad}")
        lo.setflags(write=False)
        hi.setflags(write=False)
        object.__setattr__(self, "lower", lo)
        object.__setattr__(self, "upper", hi)
        object.__setattr__(self, "dim", lo.size)
        object.__setattr__(self, "_bounds", list(zip(lo.tolist(), hi.tolist())))

    def project(self, theta):
        """P_Θ(θ) = clip(θ, lower, upper)."""
        return np.clip(self._check_dim(theta), self.lower, self.upper)

    @property
    def diameter(self) -> float:
        """D = ‖upper − lower‖."""
        return float(np.linalg.norm(self.upper - self.lower))

    def contains(self, theta, tol=MEMBERSHIP_TOL):
        x = self._check_dim(theta)
        scale = tol * (1.0 + np.maximum(np.abs(self.lower), np.abs(self.upper)))
        return bool(np.all(x >= self.lower - scale) and np.all(x <= self.upper + scale))

    def contains_exactly(self, values: list) -> bool:
        """Exact membership of a Python list of floats (the fast path of the exact QP solvers).

        Parameters
        ----------
        values : list of float
            The d coordinates of θ.

        Returns
        -------
        bool
            Whether lower ≤ θ ≤ upper holds exactly, with no tolerance.
        """
        return all(lo <= v <= hi for v, (lo, hi) in zip(values, self._bounds))

    def cvxpy_constraints(self, var):
        return [var >= self.lower, var <= self.upper]

    def vertices(self) -> np.ndarray:
        """All 2^d vertices of the box (rows), for maximizing a convex function over Θ."""
        grid = np.array(np.meshgrid(*[[lo, hi] for lo, hi in self._bounds], indexing="ij"))
        return grid.reshape(self.dim, -1).T

    def to_dict(self):
        return {"kind": "box", "lower": self.lower.tolist(), "upper": self.upper.tolist()}


@dataclass(frozen=True, eq=False)
class Ball(ThetaSet):
    """Θ = {θ : ‖θ − center‖ ≤ radius}, a Euclidean ball.

    Parameters
    ----------
    center : array_like
        The centre c, a flat vector of length d.
    radius : float
        r > 0 (else :class:`EmptySetError`).
    """

    center: np.ndarray
    radius: float
    dim: int = field(init=False)

    def __post_init__(self):
        c = as_finite_array(self.center, "theta_set.center", ndim=1)
        r = float(as_finite_array(self.radius, "theta_set.radius", ndim=0))
        if r <= 0:
            raise EmptySetError(f"ball Θ needs radius > 0, got {r}")
        c.setflags(write=False)
        object.__setattr__(self, "center", c)
        object.__setattr__(self, "radius", r)
        object.__setattr__(self, "dim", c.size)

    def project(self, theta):
        """P_Θ(θ) = c + (θ − c)·min(1, r/‖θ − c‖)."""
        x = self._check_dim(theta)
        offset = x - self.center
        dist = float(np.linalg.norm(offset))
        if dist <= self.radius:
            return x.copy()
        return self.center + offset * (self.radius / dist)

    @property
    def diameter(self) -> float:
        """D = 2r."""
        return 2.0 * self.radius

    def contains(self, theta, tol=MEMBERSHIP_TOL):
        x = self._check_dim(theta)
        return bool(np.linalg.norm(x - self.center) <= self.radius * (1.0 + tol) + tol)

    def cvxpy_constraints(self, var):
        import cvxpy as cp

        return [cp.norm(var - self.center, 2) <= self.radius]

    def to_dict(self):
        return {"kind": "ball", "center": self.center.tolist(), "radius": self.radius}


@dataclass(frozen=True, eq=False)
class Free(ThetaSet):
    """Θ = R^d. Not compact: D = ∞, so the theorems that need D (or a compact Θ) do not apply.

    Parameters
    ----------
    dim : int
        d ≥ 1.
    """

    dim: int

    def __post_init__(self):
        if int(self.dim) != self.dim or self.dim < 1:
            raise InputError(f"Free set needs a positive integer dimension, got {self.dim!r}")

    def project(self, theta):
        """P_Θ is the identity."""
        return self._check_dim(theta).copy()

    @property
    def diameter(self) -> float:
        return float("inf")

    def contains(self, theta, tol=MEMBERSHIP_TOL):
        return bool(np.all(np.isfinite(self._check_dim(theta))))

    def cvxpy_constraints(self, var):
        return []

    def to_dict(self):
        return {"kind": "free"}

    def _key(self):
        return ("Free", self.dim)


def theta_set_from_dict(spec: dict, dim: int) -> ThetaSet:
    """Build Θ from its TOML table (``kind`` = box | ball | free), checking it has dimension ``dim``."""
    from .errors import ConfigError

    if not isinstance(spec, dict) or "kind" not in spec:
        raise ConfigError("theta_set must be a table with a 'kind' key: box, ball or free")
    kind = spec["kind"]
    allowed = {"box": {"kind", "lower", "upper"}, "ball": {"kind", "center", "radius"}, "free": {"kind"}}
    if kind not in allowed:
        raise ConfigError(f"theta_set.kind must be one of {sorted(allowed)}, got {kind!r}")
    unknown = set(spec) - allowed[kind]
    missing = allowed[kind] - set(spec)
    if unknown:
        raise ConfigError(f"unknown keys {sorted(unknown)} in theta_set of kind {kind!r}; valid: {sorted(allowed[kind])}")
    if missing:
        raise ConfigError(f"missing keys {sorted(missing)} in theta_set of kind {kind!r}")
    if kind == "box":
        theta_set = Box(spec["lower"], spec["upper"])
    elif kind == "ball":
        theta_set = Ball(spec["center"], spec["radius"])
    else:
        theta_set = Free(dim)
    if theta_set.dim != dim:
        raise ConfigError(f"theta_set has dimension {theta_set.dim}, but θ has m·p = {dim} entries")
    return theta_set
