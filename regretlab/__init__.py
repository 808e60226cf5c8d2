"""regretlab: dynamic regret, convergence conditions and Adaptive On-Policy Regularization for on-policy
imitation learning (Lee, Laskey, Tanwani, Aswani, Goldberg).

The names a user needs are importable from the package itself and listed by ``dir(regretlab)``; each is
loaded on first use, so ``import regretlab`` stays fast (cvxpy, python-control and gymnasium are
imported only by the code that needs them):

* running: ``run``, ``RunResult``, ``RunAborted``;
* systems: ``LinearSystem``, ``GymProblem``, ``Problem``, ``load_system``, ``check_system``;
* Θ: ``Box``, ``Ball``, ``Free``;
* algorithms: ``DAgger``, ``ImitationGradient``, ``MultipleImitationGradient``, ``MirrorDescentIG``, ``AOR``,
  ``ALGORITHMS``, ``make_algorithm``;
* losses: ``RidgeLoss``, ``LogisticLoss``, ``HuberLoss``, ``HingeLoss``.
"""

from __future__ import annotations

import importlib

__version__ = "0.1.0"

#: exported name -> the submodule that defines it
_EXPORTS = {
    "run": "runner", "RunResult": "results", "RunAborted": "errors",
    "LinearSystem": "problems.linear", "GymProblem": "problems.gym", "Problem": "problems.base",
    "load_system": "config", "check_system": "theory",
    "Box": "sets", "Ball": "sets", "Free": "sets",
    "DAgger": "algorithms", "ImitationGradient": "algorithms", "MultipleImitationGradient": "algorithms",
    "MirrorDescentIG": "algorithms", "AOR": "algorithms", "ALGORITHMS": "algorithms", "make_algorithm": "algorithms",
    "RidgeLoss": "losses", "LogisticLoss": "losses", "HuberLoss": "losses", "HingeLoss": "losses",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name):
    if name in _EXPORTS:
        value = getattr(importlib.import_module(f".{_EXPORTS[name]}", __name__), name)
        globals()[name] = value  # later look-ups skip this hook
        return value
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(__all__))
