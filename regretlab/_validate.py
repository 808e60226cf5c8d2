"""Shared input validation: shapes, finiteness, counts and memory, with messages that name the offending argument."""

from __future__ import annotations

import math
import numbers

import numpy as np

from .errors import InputError, ResourceError

#: the largest block of memory regretlab allocates for a size given by the user (bytes); larger requests
#: are refused before allocating, with the estimate
MEMORY_LIMIT = 2 * 1024 ** 3


def as_finite_array(value, name: str, *, ndim: int | None = None, shape: tuple | None = None) -> np.ndarray:
    """Return ``value`` as a float array, raising :class:`InputError` on bad shape or non-finite entries."""
    try:
        raw = np.asarray(value)
        if raw.dtype.kind == "b":
            raise InputError(f"{name} must be numeric, got booleans: {value!r}")
        arr = np.array(raw, dtype=float)
    except InputError:
        raise
    except (TypeError, ValueError) as exc:
        raise InputError(f"{name} must be numeric (a number or a rectangular array of numbers), got "
                         f"{_short(value)}") from exc
    except OverflowError as exc:
        raise InputError(f"{name} has an entry too large for a floating-point number: {_short(value)}") from exc
    if ndim is not None and arr.ndim != ndim:
        raise InputError(f"{name} must be {ndim}-dimensional, got shape {arr.shape}")
    if shape is not None and arr.shape != tuple(shape):
        raise InputError(f"{name} must have shape {tuple(shape)}, got {arr.shape}")
    bad = ~np.isfinite(arr)
    if np.any(bad):
        where = tuple(int(i) for i in np.argwhere(bad)[0])
        at = f" at index {where if len(where) > 1 else where[0]}" if where else ""
        raise InputError(f"{name} contains non-finite values (nan or inf){at}: {_short(arr.tolist())}")
    return arr


def as_count(value, name: str, minimum: int = 1) -> int:
    """``value`` as an integer ≥ ``minimum`` (an integral float such as ``1e3`` is accepted).

    Booleans, strings, ``None``, non-integral and non-finite numbers are refused with :class:`InputError`.
    """
    kind = "a positive integer" if minimum == 1 else f"an integer ≥ {minimum}"
    if isinstance(value, (bool, np.bool_)):
        raise InputError(f"{name} must be {kind}, got the boolean {value!r}")
    if isinstance(value, numbers.Integral):
        count = int(value)
    elif isinstance(value, numbers.Real) and math.isfinite(value) and float(value).is_integer():
        count = int(value)
    else:
        got = repr(value) if isinstance(value, numbers.Real) else f"{value!r} ({type(value).__name__})"
        raise InputError(f"{name} must be {kind}, got {got}")
    if count < minimum:
        raise InputError(f"{name} must be {kind}, got {count}")
    return count


def check_memory(nbytes: float, what: str, advice: str, limit: int | None = None) -> None:
    """Refuse (:class:`ResourceError`) to allocate ``nbytes`` for ``what`` when it exceeds ``limit``.

    ``limit`` defaults to :data:`MEMORY_LIMIT`; the message gives the estimate and ``advice``.
    """
    limit = MEMORY_LIMIT if limit is None else limit
    if nbytes > limit:
        raise ResourceError(f"{what} needs about {format_bytes(nbytes)} of memory, more than the limit of "
                            f"{format_bytes(limit)}; {advice}")


def format_bytes(nbytes: float) -> str:
    """A byte count for a message: ``3.2 GiB``, ``1.5e+05 TiB``."""
    for unit, size in (("TiB", 1024 ** 4), ("GiB", 1024 ** 3), ("MiB", 1024 ** 2), ("KiB", 1024)):
        if nbytes >= size:
            return f"{nbytes / size:.3g} {unit}"
    return f"{int(nbytes)} bytes"


def _short(value, limit: int = 120) -> str:
    text = repr(value)
    return text if len(text) <= limit else text[:limit] + " …"
