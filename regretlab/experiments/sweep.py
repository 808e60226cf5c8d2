"""Sweeps over a grid — algorithm × AOR × force × initial condition × seed — on joblib or Dask.

    from regretlab.experiments.sweep import Grid, run_sweep
    table = run_sweep(Grid(env="cartpole", forces=(2.0, 10.0), aor=(False, True)), "results/sweep", jobs=2)

Each grid point is one :class:`~regretlab.experiments.core.RunSpec` with the paper's hyper-parameters
for its setting (the same :class:`~regretlab.experiments.definitions.Options` as the experiments);
the points run through :func:`~regretlab.experiments.core.execute` — sequentially, on ``jobs`` joblib
workers, or on the Dask cluster at ``scheduler`` — and their summaries are gathered into one table,
``OUT/table.csv`` and ``OUT/table.parquet``. Interrupted sweeps resume like experiments.
"""

from __future__ import annotations

import itertools
import json
import time
from dataclasses import asdict, dataclass
from pathlib import Path

from ..io import atomic_write_json, atomic_write_with
from .core import ALGORITHM_NAMES, execute
from .definitions import Options, make_spec


@dataclass(frozen=True)
class Grid:
    """The axes of a sweep. ``angles`` and ``seeds`` apply to cart-pole only (its initial pole angle,
    and a seeded random initial state U(−0.05, 0.05)^4); ``None`` entries mean the fixed reset state."""

    env: str = "cartpole"
    algorithms: tuple = ALGORITHM_NAMES
    aor: tuple = (False, True)
    forces: tuple = (10.0,)
    angles: tuple = (None,)
    seeds: tuple = (None,)
    iterations: int | None = None

    def __post_init__(self):
        if self.env != "cartpole" and (any(a is not None for a in self.angles) or any(s is not None for s in self.seeds)):
            raise ValueError("initial angles and seeds only vary cart-pole; the MuJoCo settings are deterministic "
                             "with one fixed reset")
        for alg in self.algorithms:
            if alg not in ALGORITHM_NAMES:
                raise ValueError(f"unknown algorithm {alg!r}; choose from {ALGORITHM_NAMES}")

    def specs(self, opt: Options):
        """One :class:`~regretlab.experiments.core.RunSpec` per grid point, named after its coordinates."""
        default_its = 100 if self.env == "cartpole" else 300
        its = self.iterations or (4 if opt.quick else default_its)
        out = []
        for alg, aor, force, angle, seed in itertools.product(self.algorithms, self.aor, self.forces, self.angles, self.seeds):
            name = f"{self.env}-{alg}-{'aor' if aor else 'plain'}-f{force:g}"
            extra = {}
            if angle is not None:
                name += f"-a{angle:+.4f}"
                extra["initial_angle"] = float(angle)
            if seed is not None:
                name += f"-s{seed}"
                extra["state_seed"] = int(seed)
            out.append(make_spec(name, self.env, alg, opt, aor=aor, force_mag=force, iterations=its, **extra))
        return out

    def to_dict(self):
        """The grid as a JSON-ready dict."""
        return asdict(self)


def run_sweep(grid: Grid, out, options: Options | None = None, *, jobs: int = 1, scheduler=None,
              progress: bool = True):
    """Run every grid point (resuming), write ``table.csv``/``table.parquet``, return the table (pandas)."""
    import pandas as pd

    opt = options or Options()
    root = Path(out)
    specs = grid.specs(opt)
    config = {"sweep": grid.to_dict(), "options": opt.to_dict(), "runs": [s.to_dict() for s in specs]}
    cfg_path = root / "config.json"
    if cfg_path.exists():
        old = json.loads(cfg_path.read_text(encoding="utf-8"))
        if old.get("runs") != json.loads(json.dumps(config["runs"])):
            raise ValueError(f"{root} holds a different sweep; choose another --out or delete it")
    atomic_write_json(cfg_path, config)
    start = time.perf_counter()
    rows = execute(specs, root, jobs=jobs, scheduler=scheduler, progress=progress)
    frame = pd.DataFrame(rows)
    atomic_write_with(root / "table.csv", lambda tmp: frame.to_csv(tmp, index=False))
    atomic_write_with(root / "table.parquet", lambda tmp: frame.to_parquet(tmp, index=False))
    atomic_write_json(root / "summary.json", {"runs": len(specs), "wall_seconds_this_invocation": time.perf_counter() - start,
                                              "table": ["table.csv", "table.parquet"]})
    return frame
