"""The result of a run: per-iteration records and the totals R_D, R_S, V, S (Sections 1, 5).

Stored as JSON (everything, exact floats via ``repr`` round-trip) plus a Parquet or CSV table of the
records; both written atomically. Loading never unpickles anything.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .io import atomic_write_json, atomic_write_with
from .regret import dynamic_regret, path_variation, squared_path_variation

#: per-iteration arrays of a run, in record order
ARRAY_FIELDS = ("thetas", "theta_stars", "losses", "loss_stars", "regrets", "alphas", "etas",
                "lambda_hats", "beta_hats", "kkt_residuals")


@dataclass(frozen=True)
class IterationRecord:
    """Iteration n: θ_n, θ*_n, f_n(θ_n), f_n(θ*_n), r_n, α_n, η_n, λ̂_n, β̂_n and the solve's certificate."""

    n: int
    theta: np.ndarray
    theta_star: np.ndarray
    loss: float
    loss_star: float
    regret: float
    alpha: float
    eta: float | None
    lambda_hat: float | None
    beta_hat: float | None
    kkt_residual: float
    method: str

    def to_contract(self) -> dict:
        """The iteration object of ``regretlab run --json`` (docs/cli-json.md)."""
        return {"n": self.n, "theta": self.theta.tolist(), "theta_star": self.theta_star.tolist(),
                "loss": self.loss, "loss_star": self.loss_star, "regret": self.regret, "alpha": self.alpha,
                "lambda_hat": self.lambda_hat, "beta_hat": self.beta_hat}


def _nan_to_none(x):
    x = float(x)
    return None if np.isnan(x) else x


class RunResult:
    """Everything a run produced. Learned values are attributes (``thetas``, ``regrets`` …)."""

    def __init__(self, *, algorithm: dict, aor: dict | None, problem: dict | None, thetas, theta_stars, losses,
                 loss_stars, regrets, alphas, etas, lambda_hats, beta_hats, kkt_residuals, methods,
                 static_regret: float, completed: bool = True, extras: dict | None = None):
        self.algorithm = algorithm
        self.aor = aor
        self.problem = problem
        self.thetas = np.asarray(thetas, dtype=float)
        self.theta_stars = np.asarray(theta_stars, dtype=float)
        self.losses = np.asarray(losses, dtype=float)
        self.loss_stars = np.asarray(loss_stars, dtype=float)
        self.regrets = np.asarray(regrets, dtype=float)
        self.alphas = np.asarray(alphas, dtype=float)
        self.etas = np.asarray(etas, dtype=float)
        self.lambda_hats = np.asarray(lambda_hats, dtype=float)
        self.beta_hats = np.asarray(beta_hats, dtype=float)
        self.kkt_residuals = np.asarray(kkt_residuals, dtype=float)
        self.methods = list(methods)
        self.static_regret = float(static_regret)
        self.completed = completed
        self.extras = extras or {}

    # -- totals -----------------------------------------------------------------------------------
    @property
    def iterations(self) -> int:
        """N, the number of policies rolled out."""
        return len(self.losses)

    @property
    def dynamic_regret(self) -> float:
        """R_D = Σ_n f_n(θ_n) − f_n(θ*_n)."""
        return dynamic_regret(self.regrets)

    @property
    def average_dynamic_regret(self) -> float:
        """R_D / N; tends to 0 iff R_D is sublinear."""
        return self.dynamic_regret / max(self.iterations, 1)

    @property
    def path_variation(self) -> float:
        """V(θ*_{1:N}) (Definition 1)."""
        return path_variation(self.theta_stars)

    @property
    def squared_path_variation(self) -> float:
        """S(θ*_{1:N}) (Definition 1)."""
        return squared_path_variation(self.theta_stars)

    @property
    def final_theta(self) -> np.ndarray:
        """θ_N, the last policy rolled out."""
        return self.thetas[-1]

    # -- records ------------------------------------------------------------------------------------
    @property
    def records(self) -> list[IterationRecord]:
        """One :class:`IterationRecord` per iteration n = 1..N."""
        return [
            IterationRecord(n + 1, self.thetas[n], self.theta_stars[n], float(self.losses[n]),
                            float(self.loss_stars[n]), float(self.regrets[n]), float(self.alphas[n]),
                            _nan_to_none(self.etas[n]), _nan_to_none(self.lambda_hats[n]),
                            _nan_to_none(self.beta_hats[n]), float(self.kkt_residuals[n]), self.methods[n])
            for n in range(self.iterations)
        ]

    def to_contract(self) -> dict:
        """Exactly the JSON object of ``regretlab run --json`` (docs/cli-json.md)."""
        return {
            "algorithm": self.algorithm["name"],
            "iterations": [r.to_contract() for r in self.records],
            "dynamic_regret": self.dynamic_regret,
            "static_regret": self.static_regret,
            "path_variation": self.path_variation,
            "squared_path_variation": self.squared_path_variation,
        }

    def to_frame(self):
        """The records as a pandas DataFrame, one row per iteration (θ coordinates as theta_0..)."""
        import pandas as pd

        columns = {"n": np.arange(1, self.iterations + 1)}
        for i in range(self.thetas.shape[1]):
            columns[f"theta_{i}"] = self.thetas[:, i]
        for i in range(self.theta_stars.shape[1]):
            columns[f"theta_star_{i}"] = self.theta_stars[:, i]
        columns.update(loss=self.losses, loss_star=self.loss_stars, regret=self.regrets, alpha=self.alphas,
                       eta=self.etas, lambda_hat=self.lambda_hats, beta_hat=self.beta_hats,
                       kkt_residual=self.kkt_residuals, method=self.methods)
        for key, values in self.extras.items():
            if len(values) == self.iterations:
                columns[key] = values
        return pd.DataFrame(columns)

    # -- persistence -----------------------------------------------------------------------------
    def to_dict(self) -> dict:
        """Everything, JSON-ready (NaN → null)."""
        def arr(a):
            return [[_nan_to_none(v) for v in row] for row in a] if a.ndim == 2 else [_nan_to_none(v) for v in a]

        return {
            "format": "regretlab.run/1",
            "algorithm": self.algorithm, "aor": self.aor, "problem": self.problem, "completed": self.completed,
            "static_regret": self.static_regret,
            "totals": {"dynamic_regret": self.dynamic_regret, "path_variation": self.path_variation,
                       "squared_path_variation": self.squared_path_variation},
            "arrays": {name: arr(getattr(self, name)) for name in ARRAY_FIELDS},
            "methods": self.methods,
            "extras": {k: [_nan_to_none(v) for v in vals] for k, vals in self.extras.items()},
        }

    @classmethod
    def from_dict(cls, doc: dict) -> "RunResult":
        """Rebuild a result from :meth:`to_dict`'s output (refuses anything but ``regretlab.run/1``)."""
        if doc.get("format") != "regretlab.run/1":
            raise ValueError(f"not a regretlab run file (format = {doc.get('format')!r})")
        arrays = {name: np.array([[np.nan if v is None else v for v in row] for row in vals], dtype=float)
                  if vals and isinstance(vals[0], list) else np.array([np.nan if v is None else v for v in vals], dtype=float)
                  for name, vals in doc["arrays"].items()}
        extras = {k: np.array([np.nan if v is None else v for v in vals], dtype=float) for k, vals in doc.get("extras", {}).items()}
        return cls(algorithm=doc["algorithm"], aor=doc["aor"], problem=doc["problem"], methods=doc["methods"],
                   static_regret=doc["static_regret"], completed=doc["completed"], extras=extras, **arrays)

    def save(self, directory, table: str = "parquet") -> Path:
        """Write ``result.json`` and ``records.parquet`` (or ``records.csv``) into ``directory``, atomically."""
        directory = Path(directory)
        atomic_write_json(directory / "result.json", self.to_dict())
        frame = self.to_frame()
        if table == "parquet":
            atomic_write_with(directory / "records.parquet", lambda tmp: frame.to_parquet(tmp, index=False))
        elif table == "csv":
            atomic_write_with(directory / "records.csv", lambda tmp: frame.to_csv(tmp, index=False))
        else:
            raise ValueError(f"table must be 'parquet' or 'csv', got {table!r}")
        return directory

    @classmethod
    def load(cls, directory) -> "RunResult":
        """Read a result saved by :meth:`save` (from its JSON; no pickle)."""
        path = Path(directory)
        path = path / "result.json" if path.is_dir() else path
        return cls.from_dict(json.loads(path.read_text(encoding="utf-8")))

    def __repr__(self):
        return (f"RunResult({self.algorithm['name']}, N={self.iterations}, R_D={self.dynamic_regret:.6g}, "
                f"R_S={self.static_regret:.6g}, completed={self.completed})")
