"""The public API's docstrings pass numpydoc's validation (the numpydoc standard python-control follows).

Checked: the names of the package's front door (``dir(regretlab)``), the interfaces a user implements
(:class:`~regretlab.sets.ThetaSet`, :class:`~regretlab.losses.base.Loss`,
:class:`~regretlab.problems.base.Problem`, :class:`~regretlab.algorithms.OnPolicyAlgorithm`,
:class:`~regretlab.losses.convex.data_loss.ConvexDataLoss`) and the
conformance suite (:mod:`regretlab.testing`), each with its public methods. A method that overrides a
method of an interface listed here takes its "Parameters" from the interface and is not checked again.

The checks (numpydoc's error codes): GL08 a docstring exists; PR01 every parameter is documented;
PR02 no documented parameter is unknown; PR03 they come in the signature's order; PR07 each has a
description; PR10 ``name : type`` with a space on both sides of the colon.
"""

from __future__ import annotations

import importlib
import inspect

import pytest
from numpydoc.validate import validate

CHECKS = ("GL08", "PR01", "PR02", "PR03", "PR07", "PR10")

#: the interfaces a user implements: their methods carry the "Parameters" every implementation shares
INTERFACES = ("regretlab.sets.ThetaSet", "regretlab.losses.base.Loss", "regretlab.problems.base.Problem",
              "regretlab.algorithms.base.OnPolicyAlgorithm", "regretlab.losses.convex.data_loss.ConvexDataLoss")

#: classes whose public methods are part of the classes built from them (checked under those classes' names)
MIXINS = ("SampledLoss",)

#: modules whose functions are public API besides the front door
MODULES = ("regretlab.testing.checks", "regretlab.testing.strategies")

def _resolve(qualname: str):
    module, _, name = qualname.rpartition(".")
    return getattr(importlib.import_module(module), name)


def _members(cls):
    """cls's public methods, properties excluded (numpydoc documents those as attributes), with those of the
    package's mixins it is built from (e.g. LinearSystem's :class:`~regretlab.problems.sampled_loss.SampledLoss`)."""
    mixins = [base for base in cls.__mro__[1:] if base.__module__.startswith("regretlab.") and base.__name__ in MIXINS]
    for klass in (cls, *mixins):
        for attr, member in vars(klass).items():
            if attr.startswith("_"):
                continue
            fn = member.__func__ if isinstance(member, (classmethod, staticmethod)) else member
            if inspect.isfunction(fn):
                yield attr


def _overrides_interface(cls, attr: str) -> bool:
    return any(f"{base.__module__}.{base.__qualname__}" in INTERFACES and attr in vars(base)
               for base in cls.__mro__[1:])


def public_api() -> list[str]:
    import regretlab

    objects = [getattr(regretlab, name) for name in regretlab.__all__]
    objects += [_resolve(name) for name in INTERFACES]
    for module_name in MODULES:
        module = importlib.import_module(module_name)
        objects += [obj for name, obj in vars(module).items() if not name.startswith("_") and inspect.isfunction(obj)
                    and obj.__module__ == module_name]
    names = []
    for obj in objects:
        if not (inspect.isclass(obj) or inspect.isfunction(obj)):
            continue  # ALGORITHMS, a registry (dict)
        qualname = f"{obj.__module__}.{obj.__qualname__}"
        if qualname in names or f"{qualname}.__init__" in names:
            continue
        if not getattr(obj, "_is_protocol", False):  # a Protocol has no constructor to document
            names.append(qualname)
        if inspect.isclass(obj):
            names += [f"{qualname}.{attr}" for attr in _members(obj) if not _overrides_interface(obj, attr)]
    return names


API = public_api()


def test_the_front_door_and_the_interfaces_are_covered():
    import regretlab

    assert {"regretlab.problems.linear.LinearSystem", "regretlab.problems.linear.LinearSystem.loss_at",
            "regretlab.sets.Box", "regretlab.losses.base.Loss.argmin", "regretlab.testing.checks.check_loss",
            "regretlab.testing.strategies.linear_systems", "regretlab.theory.report.check_system"} <= set(API)
    homes = {_resolve_export(name) for name in regretlab.__all__}
    assert all(any(q.startswith(home + ".") for q in API) for home in homes)


def _resolve_export(name: str) -> str:
    import regretlab

    return getattr(regretlab, name).__module__ if name != "ALGORITHMS" else "regretlab.algorithms.base"


@pytest.mark.parametrize("qualname", API)
def test_docstring_passes_numpydoc_validation(qualname):
    errors = [f"{code}: {message}" for code, message in validate(qualname)["errors"] if code in CHECKS]
    assert not errors, f"{qualname}: " + "; ".join(errors)


def test_the_validation_can_fail():
    """An undocumented parameter is reported: the test above is not vacuous."""
    errors = [code for code, _ in validate("tests.test_numpydoc._undocumented")["errors"]]
    assert "PR01" in errors


def _undocumented(x, y):
    """Add two numbers.

    Parameters
    ----------
    x : float
        The first.
    """
    return x + y
