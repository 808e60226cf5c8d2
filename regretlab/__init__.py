"""regretlab: dynamic regret, convergence conditions and Adaptive On-Policy Regularization for on-policy
imitation learning (Lee, Laskey, Tanwani, Aswani, Goldberg).

The most used names are importable from the package itself (loaded on first use, so ``import regretlab``
stays fast): ``run``, ``RunResult``, ``LinearSystem``, ``load_system``, ``Box``, ``Ball``, ``Free``,
``DAgger``, ``ImitationGradient``, ``MultipleImitationGradient``, ``MirrorDescentIG``, ``AOR``, ``RidgeLoss``.
"""

from __future__ import annotations

import importlib

__version__ = "0.1.0"

_EXPORTS = {
    "run": "runner", "RunResult": "results", "LinearSystem": "problems.linear", "load_system": "config",
    "Box": "sets", "Ball": "sets", "Free": "sets", "DAgger": "algorithms", "ImitationGradient": "algorithms",
    "MultipleImitationGradient": "algorithms", "MirrorDescentIG": "algorithms", "AOR": "algorithms",
    "RidgeLoss": "losses",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name):
    if name in _EXPORTS:
        return getattr(importlib.import_module(f".{_EXPORTS[name]}", __name__), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
