"""Reading the linear-dynamical-system TOML format (docs/system-format.md) into a :class:`LinearSystem`."""

from __future__ import annotations

import tomllib
from pathlib import Path

from ._validate import as_finite_array
from .errors import ConfigError, InputError
from .problems.linear import LinearSystem
from .problems.noise import covariance
from .sets import theta_set_from_dict

#: table -> (required keys, optional keys)
SCHEMA = {
    "system": ({"A", "B", "s1", "steps"}, set()),
    "supervisor": ({"K"}, {"k"}),
    "learner": ({"alpha"}, {"reduction", "theta1", "theta_set"}),
    "noise": (set(), {"W", "s1_cov"}),
    "sampling": ({"trajectories"}, {"seed"}),
}
#: tables a system file may omit
OPTIONAL_TABLES = {"noise", "sampling"}


def _check_table(doc: dict, name: str, where: str) -> dict:
    if name not in doc and name in OPTIONAL_TABLES:
        return {}
    if name not in doc:
        raise ConfigError(f"{where}: missing table [{name}]; a system file needs "
                          f"[{'], ['.join(t for t in SCHEMA if t not in OPTIONAL_TABLES)}]")
    table = doc[name]
    if not isinstance(table, dict):
        raise ConfigError(f"{where}: [{name}] must be a table")
    required, optional = SCHEMA[name]
    unknown = set(table) - required - optional
    if unknown:
        raise ConfigError(f"{where}: unknown key(s) {sorted(unknown)} in [{name}]; valid keys: "
                          f"{sorted(required)} (required), {sorted(optional)} (optional)")
    missing = required - set(table)
    if missing:
        raise ConfigError(f"{where}: missing key(s) {sorted(missing)} in [{name}]")
    return table


def system_from_dict(doc: dict, where: str = "system") -> LinearSystem:
    """Build a :class:`LinearSystem` from the parsed TOML document, validating every key."""
    unknown = set(doc) - set(SCHEMA)
    if unknown:
        raise ConfigError(f"{where}: unknown table(s) {sorted(unknown)}; valid tables: {list(SCHEMA)}")
    system = _check_table(doc, "system", where)
    supervisor = _check_table(doc, "supervisor", where)
    learner = _check_table(doc, "learner", where)
    noise = _check_table(doc, "noise", where)
    sampling = _check_table(doc, "sampling", where)
    try:
        A = as_finite_array(system["A"], "A", ndim=2)
        B = as_finite_array(system["B"], "B")
        dim = A.shape[0] * (B.shape[1] if B.ndim == 2 else 1)
        theta_set = theta_set_from_dict(learner.get("theta_set", {"kind": "free"}), dim)
        W, s1_cov = (None if key not in noise else covariance(noise[key], f"[noise] {key}", A.shape[0])
                     for key in ("W", "s1_cov"))
        return LinearSystem(
            system["A"], system["B"], supervisor["K"], system["s1"], system["steps"],
            k=supervisor.get("k"), alpha=learner["alpha"], reduction=learner.get("reduction", "mean"),
            theta_set=theta_set, theta1=learner.get("theta1"), W=W, s1_cov=s1_cov,
            sampling=_sampling_table(sampling) if sampling else None,
        )
    except ConfigError:
        raise
    except InputError as exc:
        raise ConfigError(f"{where}: {exc}") from exc
    except (TypeError, ValueError, IndexError) as exc:
        raise ConfigError(f"{where}: malformed value: {exc}") from exc


def _sampling_table(table: dict):
    """``[sampling]`` → :class:`~regretlab.sampling.Sampling` (integers only: TOML ``10.0`` is refused)."""
    from .sampling import Sampling

    try:
        return Sampling(table["trajectories"], table.get("seed", 0))
    except InputError as exc:
        raise InputError(f"[sampling] {exc}") from exc


def load_system(path) -> LinearSystem:
    """Parse a system TOML file (docs/system-format.md). Raises :class:`ConfigError` with the file name on any problem."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise ConfigError(f"cannot read system file {path}: {exc.strerror or exc}") from exc
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{path}: not valid TOML: {exc}") from exc
    return system_from_dict(doc, where=str(path))
