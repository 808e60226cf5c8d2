"""Atomic file writing: a result is written to a temporary file beside its target and renamed into
place, so an interrupted run never leaves a half-written file (nothing lost, nothing corrupt). Files
get the permissions of an ordinary new file (0666 minus the umask), and JSON is strict (no NaN/Infinity).
"""

from __future__ import annotations

import json
import math
import os
import tempfile
from pathlib import Path


def atomic_write_bytes(path, data: bytes) -> Path:
    """Write ``data`` to ``path`` atomically (temp file + fsync + os.replace)."""

    def write(tmp):
        with open(tmp, "wb") as handle:
            handle.write(data)
            handle.flush()
            os.fsync(handle.fileno())

    return atomic_write_with(path, write)


def atomic_write_text(path, text: str) -> Path:
    """Write text atomically (UTF-8)."""
    return atomic_write_bytes(path, text.encode("utf-8"))


def atomic_write_json(path, obj) -> Path:
    """Write ``obj`` as indented strict JSON atomically: a non-finite number (∞, NaN) is written as ``null``."""
    return atomic_write_text(path, json.dumps(json_sanitize(obj)[0], indent=2, allow_nan=False) + "\n")


def atomic_write_with(path, writer) -> Path:
    """Atomically write a file produced by ``writer(tmp_path)`` (for pandas/matplotlib writers)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=path.suffix)
    try:
        os.fchmod(fd, 0o666 & ~_umask())  # mkstemp makes 0600; a result file is an ordinary file
    finally:
        os.close(fd)
    try:
        writer(tmp)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    return path


def _umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def json_sanitize(obj, path: str = "$"):
    """``(copy, replaced)``: ``obj`` with every non-finite float replaced by ``None`` (strict JSON), and the
    JSON paths (``$.iterations[3].loss``) of the values so replaced. numpy scalars and arrays become lists."""
    replaced: list[str] = []

    def clean(x, where):
        if isinstance(x, dict):
            return {k: clean(v, f"{where}.{k}") for k, v in x.items()}
        if isinstance(x, (list, tuple)):
            return [clean(v, f"{where}[{i}]") for i, v in enumerate(x)]
        if isinstance(x, bool) or x is None or isinstance(x, (str, int)):
            return x
        if hasattr(x, "tolist"):  # numpy scalar or array
            return clean(x.tolist(), where)
        if isinstance(x, float):
            if math.isfinite(x):
                return x
            replaced.append(where)
            return None
        return x

    return clean(obj, path), replaced
