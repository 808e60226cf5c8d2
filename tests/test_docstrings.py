"""Every public function and class of regretlab (and every public method of a public class) has a docstring.

Public = the names in a module's ``__all__`` or, without ``__all__``, the names not starting with ``_``
that the module defines itself; modules whose dotted name has a part starting with ``_`` are private.
A method may inherit its docstring from the interface it implements (``inspect.getdoc``). The docstring
``@dataclass`` writes for a class that has none (``ClassName(field: type, ...)``, its signature) does not count.
"""

from __future__ import annotations

import dataclasses
import functools
import importlib
import inspect
import pkgutil

import pytest

import regretlab

def public_modules() -> list[str]:
    names = ["regretlab"]
    for info in pkgutil.walk_packages(regretlab.__path__, "regretlab."):
        if not any(part.startswith("_") for part in info.name.split(".")):
            names.append(info.name)
    return sorted(names)


def _function_of(member):
    """The function behind a method, property, cached_property, static- or classmethod (else None)."""
    if isinstance(member, (staticmethod, classmethod)):
        return member.__func__
    if isinstance(member, property):
        return member.fget
    if isinstance(member, functools.cached_property):
        return member.func
    return member if inspect.isfunction(member) else None


def written_docstring(obj) -> bool:
    """Whether ``obj`` has a docstring someone wrote: not empty, and for a dataclass not the one ``@dataclass``
    generates from the signature when the class has none."""
    doc = (obj.__doc__ or "").strip()
    if doc and inspect.isclass(obj) and dataclasses.is_dataclass(obj):
        try:
            generated = obj.__name__ + str(inspect.signature(obj)).replace(" -> None", "")
        except (TypeError, ValueError):
            generated = None
        return doc != generated
    return bool(doc)


def public_callables(module_name: str):
    """(qualified name, object, documented?) of the module's public functions, classes and their methods."""
    module = importlib.import_module(module_name)
    exported = getattr(module, "__all__", None)
    names = exported if exported is not None else [n for n in vars(module) if not n.startswith("_")]
    for name in names:
        obj = getattr(module, name)
        if not (inspect.isfunction(obj) or inspect.isclass(obj)):
            continue
        home = getattr(obj, "__module__", "") or ""
        if exported is None and home != module_name:
            continue  # imported from elsewhere: checked in its own module
        if not home.startswith("regretlab"):
            continue
        yield f"{home}.{obj.__qualname__}", obj, written_docstring(obj)
        if inspect.isclass(obj) and home == module_name:
            for attr, member in vars(obj).items():
                fn = _function_of(member)
                if attr.startswith("_") or fn is None:
                    continue
                doc = (fn.__doc__ or "").strip() or (inspect.getdoc(getattr(obj, attr, None)) or "").strip()
                if not doc:  # an interface's docstring counts (e.g. OnPolicyAlgorithm.update)
                    doc = next(((inspect.getdoc(getattr(base, attr)) or "").strip() for base in obj.__mro__[1:]
                                if hasattr(base, attr)), "")
                yield f"{home}.{obj.__qualname__}.{attr}", member, bool(doc)


MODULES = public_modules()


@pytest.mark.parametrize("module_name", MODULES)
def test_public_callables_have_docstrings(module_name):
    missing = [name for name, _, documented in public_callables(module_name) if not documented]
    assert not missing, f"public callables without a docstring in {module_name}: {missing}"


def test_a_dataclass_without_a_docstring_is_caught():
    """The check itself can fail: ``@dataclass`` gives an undocumented class the docstring ``Bare(x: int)``."""

    @dataclasses.dataclass
    class Bare:
        x: int

    @dataclasses.dataclass
    class Documented:
        """A point."""

        x: int

    assert Bare.__doc__  # not empty: a plain emptiness test would accept it
    assert not written_docstring(Bare) and written_docstring(Documented)


def test_every_public_module_has_a_docstring():
    missing = [name for name in MODULES if not (importlib.import_module(name).__doc__ or "").strip()]
    assert not missing, missing
