"""Atomic file writing: a result is written to a temporary file beside its target and renamed into
place, so an interrupted run never leaves a half-written file (nothing lost, nothing corrupt). Files
get the permissions of an ordinary new file (0666 minus the umask), and JSON is strict (no NaN/Infinity).
:func:`check_output_dir` and :func:`check_output_file` test an output path before the work starts, so a
bad ``--out`` or ``--plot`` is refused up front instead of failing after the computation.
"""

from __future__ import annotations

import json
import math
import os
import tempfile
from pathlib import Path

from .errors import OutputPathError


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

    # a path is a chain (parent, suffix), joined into "$.a[3].b" only when a value is replaced: formatting
    # every element's path costs more than the rest of the walk over a long run's records
    def joined(where) -> str:
        parts = []
        while isinstance(where, tuple):
            where, suffix = where
            parts.append(suffix)
        return where + "".join(reversed(parts))

    def kept(v) -> bool:  # a finite Python float, most of a run's records: kept without a call of clean
        return type(v) is float and math.isfinite(v)

    def clean(x, where):
        if isinstance(x, dict):
            return {k: v if kept(v) else clean(v, (where, f".{k}")) for k, v in x.items()}
        if isinstance(x, (list, tuple)):
            return [v if kept(v) else clean(v, (where, f"[{i}]")) for i, v in enumerate(x)]
        if isinstance(x, bool) or x is None or isinstance(x, (str, int)):
            return x
        if hasattr(x, "tolist"):  # numpy scalar or array
            return clean(x.tolist(), where)
        if isinstance(x, float):
            if math.isfinite(x):
                return x
            replaced.append(joined(where))
            return None
        return x

    return clean(obj, path), replaced


def _probe(directory: Path) -> None:
    """Create and delete a file in ``directory``: the one reliable test that it is writable."""
    fd, tmp = tempfile.mkstemp(dir=directory, prefix=".regretlab-probe-")
    os.close(fd)
    os.unlink(tmp)


def _writable_dir(directory: Path, option: str, target: Path) -> None:
    """Create ``directory`` if needed and prove it writable; messages name ``option`` and ``target``."""
    if directory.exists() and not directory.is_dir():
        raise OutputPathError(f"{option} {target}: {directory} is a file, not a directory")
    for parent in directory.parents:
        if parent.exists():
            if not parent.is_dir():
                raise OutputPathError(f"{option} {target}: {parent} is a file, not a directory")
            break
    try:
        directory.mkdir(parents=True, exist_ok=True)
        _probe(directory)
    except OSError as exc:
        raise OutputPathError(f"{option} {target}: cannot write there ({exc.strerror or exc})") from None


def check_output_dir(path, option: str = "--out") -> Path:
    """Make sure results can be written into the directory ``path`` (creating it) before any work starts.

    Refused with :class:`~regretlab.errors.OutputPathError` naming ``option``: an existing file, a path
    under a file, a place that cannot be written (permissions, a read-only file system).
    """
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise OutputPathError(f"{option} {path}: exists and is not a directory; give a directory for the results")
    _writable_dir(path, option, path)
    return path


def check_output_file(path, option: str, suffixes=None) -> Path:
    """Make sure the file ``path`` can be written (creating its directory) before any work starts.

    ``suffixes`` is the set of accepted extensions, without the dot (e.g. the figure formats). Refused
    with :class:`~regretlab.errors.OutputPathError` naming ``option``: a directory, an unsupported
    extension, a path under a file, a place that cannot be written.
    """
    path = Path(path)
    if path.is_dir():
        raise OutputPathError(f"{option} {path}: is a directory; give a file name such as {path / 'figure.png'}")
    if suffixes is not None:
        suffix = path.suffix.lstrip(".").lower()
        if suffix not in suffixes:
            got = f"'.{suffix}'" if suffix else "no extension"
            raise OutputPathError(f"{option} {path}: unsupported file type ({got}); use one of "
                                  f"{', '.join('.' + s for s in sorted(suffixes))}")
    _writable_dir(path.parent, option, path)
    return path
