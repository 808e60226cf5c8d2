"""Exceptions raised by regretlab: every bad input or numerical failure gets a named, explained error."""

from __future__ import annotations


class RegretlabError(Exception):
    """Base class of every error regretlab raises on purpose."""


class InputError(RegretlabError, ValueError):
    """A user-supplied value has the wrong shape, is not finite, or is otherwise invalid."""


class EmptySetError(InputError):
    """The parameter set Θ is empty (box with lower > upper, ball with radius ≤ 0)."""


class ConfigError(InputError):
    """A system TOML file is malformed, misses a key, or has an unknown one."""


class NotStronglyConvexError(RegretlabError, ValueError):
    """A loss that must be strongly convex (Assumption 1) is not: e.g. α ≤ 0 with a singular Gram matrix."""


class RolloutOverflowError(RegretlabError, FloatingPointError):
    """Rolling out a distribution-generating parameter θ' produced states too large to represent.

    An unstable closed loop (spectral radius of A + Bθ'ᵀ above 1) grows geometrically; past ~1e150 the
    squared states that form the loss overflow, so no meaningful f_{θ'} exists.
    """

    def __init__(self, message: str, theta=None, iteration: int | None = None):
        super().__init__(message)
        self.theta = theta
        self.iteration = iteration


class SolverFailure(RegretlabError, RuntimeError):
    """Every convex solver tried on a per-iteration problem failed; the message lists what was tried."""


class RunAborted(RegretlabError):
    """A run stopped early; ``result`` holds every iteration completed before the failure (nothing lost)."""

    def __init__(self, message: str, result, cause: BaseException):
        super().__init__(message)
        self.result = result
        self.__cause__ = cause
