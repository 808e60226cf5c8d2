"""The experiments of Section 10 by name, with the paper's settings as defaults.

======================  ===========================================================================
``cartpole``            Fig. 1: rows Easy (force 2) / Hard (force 10) / Hard + AOR; instantaneous
                        regret (left) and Σ|angle| with the supervisor's dashed (right); DAgger, IG, MIG;
                        100 iterations.
``cartpole-trials``     Fig. 2: 10 initial pole angles, hard setting, each algorithm without / with AOR;
                        the last 50 of 100 iterations.
``walker``, ``hopper``  Fig. 3–4: 300 iterations; instantaneous regret and fraction of the supervisor's
                        distance, without / with AOR.
``alpha``               α̂_n under AOR for each algorithm on hard cart-pole, Walker2d and Hopper.
``force-sweep``         λ̂ (mean over a run) against cart-pole force ∈ {0.5, 2, 4, 8, 16, 32}.
======================  ===========================================================================

Paper defaults (Section 10): cart-pole α̂_1 = 0.1, MuJoCo α̂_1 = 1.0; IG η = 1e−4; MIG η = 0.01 with
K = 20 steps of η each; AOR with t = 0.01 (cart-pole) / 0.1 (MuJoCo), λ̄ the mean of the last 10 λ̂,
α̂ tuned every 10 iterations, and η following α̂ as η = min(η_1, c/α̂) (c = 1 for cart-pole IG, 0.1
otherwise). ``original=True`` switches to the authors' code (EXPERIMENTS.md): MIG steps of
η/K, λ̄ shrunk toward 1 by ten pseudo-samples (all but cart-pole DAgger), the MuJoCo gate on
f_n(θ*_n)/f_n(θ_n), IG tuned every 20 iterations on cart-pole, t = 0.01 for MuJoCo IG, and the
code's step-size caps. Every one of these is also a separate option of :class:`Options`.
"""

from __future__ import annotations

import time
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import Callable

import numpy as np

from ..io import atomic_write_json, atomic_write_with
from .core import ALGORITHM_NAMES, RunSpec, execute, load_result, load_timing
from .envs import CARTPOLE_ANGLES, CARTPOLE_EASY_FORCE, CARTPOLE_HARD_FORCE, FORCE_SWEEP, HORIZON, LOCOMOTION_FORCE

ALGO_LABEL = {"dagger": "DAgger", "ig": "IG", "mig": "MIG"}
ALGO_COLOR = {"dagger": "tab:blue", "ig": "tab:orange", "mig": "tab:green"}


@dataclass(frozen=True)
class Options:
    """Settings shared by every experiment; ``None`` means the paper's value (or the original's)."""

    quick: bool = False
    original: bool = False
    iterations: int | None = None
    horizon: int | None = None
    alpha1: float | None = None
    eta_ig: float | None = None
    eta_mig: float | None = None
    K: int | None = None
    divide_eta_by_K: bool | None = None
    t: float | None = None
    every: int | None = None
    window: int | None = None
    prior_ones: int | None = None
    gate: tuple | None = None
    eta_follows_alpha: bool | None = None
    max_growth: float | None = None
    algorithms: tuple = ALGORITHM_NAMES

    def to_dict(self) -> dict:
        """The options as a JSON-ready dict (tuples as lists)."""
        return {k: (list(v) if isinstance(v, tuple) else v) for k, v in asdict(self).items()}


def _setting(env: str) -> str:
    return "cartpole" if env == "cartpole" else "mujoco"


def aor_config(env: str, algorithm: str, opt: Options) -> dict:
    """AOR's parameters for one setting and algorithm (paper's, or the original code's), with overrides."""
    from ..algorithms import AOR

    setting = _setting(env)
    if opt.original:
        cfg = AOR.original(setting, algorithm).params()
    else:
        rule = ({"ig": (1e-4, 1.0), "mig": (1e-2, 0.1)} if setting == "cartpole"
                else {"ig": (1e-4, 0.1), "mig": (1e-2, 0.1)}).get(algorithm)
        cfg = {"t": 0.01 if setting == "cartpole" else 0.1, "window": 10, "every": 10, "prior_ones": 0,
               "gate": None, "eta_follows_alpha": list(rule) if rule else None, "max_growth": None, "alpha1": None}
    for key in ("t", "every", "window", "prior_ones", "max_growth"):
        if getattr(opt, key) is not None:
            cfg[key] = getattr(opt, key)
    if opt.gate is not None:
        cfg["gate"] = list(opt.gate) if opt.gate else None
    if opt.eta_follows_alpha is False:
        cfg["eta_follows_alpha"] = None
    cfg.pop("alpha1", None)
    return cfg


def make_spec(name: str, env: str, algorithm: str, opt: Options, *, aor: bool, force_mag: float | None = None,
              iterations: int, **extra) -> RunSpec:
    """A :class:`RunSpec` with the paper's (or original's) hyper-parameters for ``env`` and ``algorithm``."""
    cart = env == "cartpole"
    eta = {"dagger": None, "ig": opt.eta_ig or 1e-4, "mig": opt.eta_mig or 1e-2}[algorithm]
    divide = opt.divide_eta_by_K if opt.divide_eta_by_K is not None else (opt.original and algorithm == "mig")
    return RunSpec(
        name=name, env=env, algorithm=algorithm,
        force_mag=float(force_mag if force_mag is not None else (CARTPOLE_EASY_FORCE if cart else LOCOMOTION_FORCE)),
        iterations=int(opt.iterations or iterations), alpha1=float(opt.alpha1 or (0.1 if cart else 1.0)),
        eta=eta, K=int(opt.K or 20), divide_eta_by_K=bool(divide),
        aor=aor_config(env, algorithm, opt) if aor else None,
        horizon=int(opt.horizon or (HORIZON if not opt.quick or cart else 50)), **extra)


# -- the experiments' run lists --------------------------------------------------------------------------
def specs_cartpole(opt: Options) -> list[RunSpec]:
    """Fig. 1's runs: Easy / Hard / Hard + AOR × the algorithms."""
    its = 4 if opt.quick else 100
    rows = [("easy", CARTPOLE_EASY_FORCE, False), ("hard", CARTPOLE_HARD_FORCE, False), ("hard-aor", CARTPOLE_HARD_FORCE, True)]
    return [make_spec(f"{row}-{alg}", "cartpole", alg, opt, aor=aor, force_mag=force, iterations=its, tags={"row": row})
            for row, force, aor in rows for alg in opt.algorithms]


def specs_trials(opt: Options) -> list[RunSpec]:
    """Fig. 2's runs: 10 initial pole angles (hard) × the algorithms × without / with AOR."""
    its = 3 if opt.quick else 100
    angles = CARTPOLE_ANGLES[:1] if opt.quick else CARTPOLE_ANGLES
    return [make_spec(f"angle{i}-{alg}-{'aor' if aor else 'plain'}", "cartpole", alg, opt, aor=aor,
                      force_mag=CARTPOLE_HARD_FORCE, iterations=its, initial_angle=float(a), tags={"trial": i})
            for i, a in enumerate(angles) for alg in opt.algorithms for aor in (False, True)]


def _specs_locomotion(env):
    def specs(opt: Options) -> list[RunSpec]:
        its = 3 if opt.quick else 300
        return [make_spec(f"{alg}-{'aor' if aor else 'plain'}", env, alg, opt, aor=aor, iterations=its)
                for aor in (False, True) for alg in opt.algorithms]
    return specs


def specs_alpha(opt: Options) -> list[RunSpec]:
    """The α̂_n runs: AOR on hard cart-pole, Walker2d and Hopper × the algorithms."""
    out = []
    for env, its in (("cartpole", 100), ("walker", 300), ("hopper", 300)):
        force = CARTPOLE_HARD_FORCE if env == "cartpole" else None
        out += [make_spec(f"{env}-{alg}", env, alg, opt, aor=True, force_mag=force, iterations=3 if opt.quick else its,
                          tags={"setting": env}) for alg in opt.algorithms]
    return out


def specs_force(opt: Options) -> list[RunSpec]:
    """The force sweep's runs: force ∈ FORCE_SWEEP × the algorithms, without AOR."""
    forces = FORCE_SWEEP[:2] if opt.quick else FORCE_SWEEP
    return [make_spec(f"force{f:g}-{alg}", "cartpole", alg, opt, aor=False, force_mag=f, iterations=4 if opt.quick else 100)
            for f in forces for alg in opt.algorithms]


# -- figures ---------------------------------------------------------------------------------------------------
def _plt():
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    plt.rcParams.update({"font.size": 8, "axes.titlesize": 8, "legend.fontsize": 7})
    return plt


def save_figure(fig, root: Path, stem: str, dpi: int = 90) -> list[str]:
    """Write ``stem.png`` and ``stem.pdf`` atomically; returns their names."""
    names = []
    for ext in ("png", "pdf"):
        path = Path(root) / f"{stem}.{ext}"
        meta = {"CreationDate": None} if ext == "pdf" else None
        atomic_write_with(path, lambda tmp, ext=ext, meta=meta: fig.savefig(tmp, format=ext, dpi=dpi,
                                                                           metadata=meta))
        names.append(path.name)
    return names


#: regrets are drawn on a log axis between these; a diverging run (MIG with K steps of η) is cut at the top
REGRET_FLOOR, REGRET_CEILING = 1e-8, 1e8


def _floor(values):
    """Regrets for a log axis: exact zeros drawn at the floor, divergence cut at the ceiling (marked ▲)."""
    return np.clip(np.asarray(values, dtype=float), REGRET_FLOOR, REGRET_CEILING)


def _mark_clipped(ax, n, values, color):
    v = np.asarray(values, dtype=float)
    over = ~(v <= REGRET_CEILING)  # includes nan from an aborted run's last values
    if over.any():
        i = int(np.argmax(over))
        ax.plot([n[i]], [REGRET_CEILING], marker="^", color=color, ms=5, clip_on=False)
        ax.annotate("diverges", (n[i], REGRET_CEILING), xytext=(3, -9), textcoords="offset points",
                    fontsize=6, color=color)


def _metric(result, key):
    return np.asarray(result.extras.get(key, []), dtype=float)


def figure_cartpole(root, specs, summaries, opt):
    """Fig. 1: regret (left) and Σ|angle| with the supervisor's dashed (right) per row."""
    plt = _plt()
    rows = [("easy", "Easy (force 2)"), ("hard", "Hard (force 10)"), ("hard-aor", "Hard + AOR")]
    fig, axes = plt.subplots(3, 2, figsize=(7.5, 7), squeeze=False)
    for r, (row, title) in enumerate(rows):
        sup = None
        for spec, summ in zip(specs, summaries):
            if spec.tags.get("row") != row:
                continue
            res = load_result(root, spec)
            n = np.arange(1, res.iterations + 1)
            kw = {"color": ALGO_COLOR[spec.algorithm], "label": ALGO_LABEL[spec.algorithm], "lw": 1}
            axes[r, 0].plot(n, _floor(res.regrets), **kw)
            _mark_clipped(axes[r, 0], n, res.regrets, kw["color"])
            axes[r, 1].plot(n, _metric(res, "angle_sum"), **kw)
            sup = summ["supervisor_metric"]
        if sup is not None:
            axes[r, 1].axhline(sup, color="k", ls="--", lw=1, label="supervisor")
        axes[r, 0].set_ylabel(f"{title}\ninstantaneous regret")
        axes[r, 1].set_ylabel("Σ|angle| (rad)")
        axes[r, 0].set_yscale("log")
        axes[r, 1].set_yscale("log")
    axes[0, 1].legend(loc="upper right")
    for ax in axes[-1]:
        ax.set_xlabel("iteration n")
    fig.suptitle("Cart-pole (Fig. 1)" + (" — original settings" if opt.original else ""))
    fig.tight_layout()
    names = save_figure(fig, root, "figure")
    plt.close(fig)
    return names


def figure_trials(root, specs, summaries, opt):
    """Fig. 2: Σ|angle| over the last 50 iterations, one column per initial angle."""
    plt = _plt()
    trials = sorted({s.tags["trial"] for s in specs})
    rows = [(alg, aor) for alg in opt.algorithms for aor in (False, True)]
    fig, axes = plt.subplots(len(rows), len(trials), figsize=(1.45 * len(trials) + 1, 1.1 * len(rows) + 0.8),
                             squeeze=False, sharex=True, sharey="row")
    sup_by_trial = {}
    for spec, summ in zip(specs, summaries):
        r = rows.index((spec.algorithm, spec.aor is not None))
        c = trials.index(spec.tags["trial"])
        res = load_result(root, spec)
        y = _metric(res, "angle_sum")
        n = np.arange(1, res.iterations + 1)
        last = slice(max(0, res.iterations - 50), None)
        ax = axes[r, c]
        ax.plot(n[last], y[last], color=ALGO_COLOR[spec.algorithm], lw=0.9, ls="-" if spec.aor is None else "-")
        ax.axhline(summ["supervisor_metric"], color="k", ls="--", lw=0.6)
        ax.tick_params(labelsize=5)
        sup_by_trial[c] = spec.initial_angle
        if c == 0:
            ax.set_ylabel(f"{ALGO_LABEL[spec.algorithm]}{' +AOR' if spec.aor else ''}", fontsize=6)
    for r in range(len(rows)):
        axes[r, 0].set_ylim(bottom=0)  # after every curve is in: the row's shared autoscale covers them all
    for c, angle in sup_by_trial.items():
        axes[0, c].set_title(f"θ₀ = {angle:+.3f}", fontsize=6)
    fig.suptitle("Cart-pole hard, 10 initial pole angles: Σ|angle| over the last 50 iterations (Fig. 2)", fontsize=8)
    fig.tight_layout()
    names = save_figure(fig, root, "figure", dpi=70)
    plt.close(fig)
    return names


def figure_locomotion(title):
    """A Fig. 3/4 drawer titled ``title``: regret and fraction of the supervisor's distance."""
    def figure(root, specs, summaries, opt):
        plt = _plt()
        fig, axes = plt.subplots(2, 2, figsize=(7.5, 5), squeeze=False)
        for spec, summ in zip(specs, summaries):
            r = int(spec.aor is not None)
            res = load_result(root, spec)
            n = np.arange(1, res.iterations + 1)
            kw = {"color": ALGO_COLOR[spec.algorithm], "label": ALGO_LABEL[spec.algorithm], "lw": 0.9}
            axes[r, 0].plot(n, _floor(res.regrets), **kw)
            _mark_clipped(axes[r, 0], n, res.regrets, kw["color"])
            axes[r, 1].plot(n, _metric(res, "distance") / summ["supervisor_metric"], **kw)
        for r, label in enumerate(("without AOR", "with AOR")):
            axes[r, 0].set_ylabel(f"{label}\ninstantaneous regret")
            axes[r, 0].set_yscale("log")
            axes[r, 1].set_ylabel("distance / supervisor's")
            axes[r, 1].axhline(1.0, color="k", ls="--", lw=0.8)
        axes[0, 1].legend(loc="lower right")
        for ax in axes[-1]:
            ax.set_xlabel("iteration n")
        fig.suptitle(title + (" — original settings" if opt.original else ""))
        fig.tight_layout()
        names = save_figure(fig, root, "figure")
        plt.close(fig)
        return names
    return figure


def figure_alpha(root, specs, summaries, opt):
    """α̂_n under AOR, one panel per setting (log scale)."""
    plt = _plt()
    settings = [s for s in ("cartpole", "walker", "hopper") if any(sp.tags.get("setting") == s for sp in specs)]
    fig, axes = plt.subplots(1, len(settings), figsize=(2.8 * len(settings), 2.6), squeeze=False)
    for spec in specs:
        c = settings.index(spec.tags["setting"])
        res = load_result(root, spec)
        axes[0, c].plot(np.arange(1, res.iterations + 1), res.alphas, color=ALGO_COLOR[spec.algorithm],
                        label=ALGO_LABEL[spec.algorithm], lw=1)
    for c, s in enumerate(settings):
        axes[0, c].set_title({"cartpole": "cart-pole hard", "walker": "Walker2d", "hopper": "Hopper"}[s])
        axes[0, c].set_xlabel("iteration n")
        axes[0, c].set_yscale("log")
    axes[0, 0].set_ylabel("α̂_n under AOR")
    axes[0, 0].legend()
    fig.tight_layout()
    names = save_figure(fig, root, "figure")
    plt.close(fig)
    return names


def figure_force(root, specs, summaries, opt):
    """Mean λ̂ and average dynamic regret against force (log–log)."""
    plt = _plt()
    fig, axes = plt.subplots(1, 2, figsize=(7, 2.8), squeeze=False)
    for alg in opt.algorithms:
        rows = [(s.force_mag, summ) for s, summ in zip(specs, summaries) if s.algorithm == alg]
        f = [x for x, _ in rows]
        kw = {"color": ALGO_COLOR[alg], "label": ALGO_LABEL[alg], "marker": "o", "lw": 1, "ms": 3}
        lam = np.array([np.nan if r["lambda_hat_mean"] is None else r["lambda_hat_mean"] for _, r in rows], dtype=float)
        lam[~(lam > 0)] = np.nan  # λ̂ = 0 (θ* did not move) has no place on a log axis
        axes[0, 0].plot(f, lam, **kw)
        reg = np.array([r["average_dynamic_regret"] for _, r in rows], dtype=float)
        axes[0, 1].plot(f, _floor(reg), **kw)
        for x, v in zip(f, reg):
            if not v <= REGRET_CEILING:
                axes[0, 1].plot([x], [REGRET_CEILING], marker="^", color=ALGO_COLOR[alg], ms=5)
    axes[0, 0].set_ylabel("mean λ̂ over the run")
    axes[0, 1].set_ylabel("average dynamic regret R_D/N (▲: diverged)")
    for ax in axes[0]:
        ax.set_xscale("log", base=2)
        ax.set_yscale("log")
        ax.set_xlabel("cart-pole force magnitude")
    axes[0, 0].legend()
    fig.tight_layout()
    names = save_figure(fig, root, "figure")
    plt.close(fig)
    return names


@dataclass(frozen=True)
class Experiment:
    name: str
    description: str
    specs: Callable[[Options], list[RunSpec]]
    figure: Callable


EXPERIMENTS: dict[str, Experiment] = {e.name: e for e in (
    Experiment("cartpole", "Fig. 1: cart-pole easy / hard / hard+AOR, DAgger, IG, MIG, 100 iterations",
               specs_cartpole, figure_cartpole),
    Experiment("cartpole-trials", "Fig. 2: hard cart-pole from 10 initial pole angles, without/with AOR",
               specs_trials, figure_trials),
    Experiment("walker", "Fig. 3: Walker2d (actions ×5), 300 iterations, without/with AOR",
               _specs_locomotion("walker"), figure_locomotion("Walker2d (Fig. 3)")),
    Experiment("hopper", "Fig. 4: Hopper (actions ×5), 300 iterations, without/with AOR",
               _specs_locomotion("hopper"), figure_locomotion("Hopper (Fig. 4)")),
    Experiment("alpha", "α̂_n under AOR on hard cart-pole, Walker2d and Hopper", specs_alpha, figure_alpha),
    Experiment("force-sweep", "mean λ̂ against cart-pole force ∈ {0.5, 2, 4, 8, 16, 32}", specs_force, figure_force),
)}


def default_out(name: str, opt: Options) -> Path:
    """runs/NAME[-original][-quick], the default output directory."""
    suffix = ("-original" if opt.original else "") + ("-quick" if opt.quick else "")
    return Path("runs") / f"{name}{suffix}"


def run_experiment(name: str, out=None, options: Options | None = None, *, jobs: int = 1, scheduler=None,
                   progress: bool = True, table: str = "parquet") -> dict:
    """Run (or resume) experiment ``name`` into ``out`` and return its summary (also ``out/summary.json``).

    ``out`` receives ``config.json`` (options and every run's spec), ``runs/RUN/…`` (one directory per
    run), ``table.csv`` (one row per run), ``figure.png`` / ``figure.pdf`` and ``summary.json``.
    Re-running with the same options resumes: finished runs are kept, the rest run.
    """
    import json

    import pandas as pd

    if name not in EXPERIMENTS:
        raise ValueError(f"unknown experiment {name!r}; choose one of {sorted(EXPERIMENTS)}")
    exp = EXPERIMENTS[name]
    opt = options or Options()
    root = Path(out) if out is not None else default_out(name, opt)
    specs = exp.specs(opt)
    config = {"experiment": name, "description": exp.description, "options": opt.to_dict(),
              "runs": [s.to_dict() for s in specs]}
    cfg_path = root / "config.json"
    if cfg_path.exists():
        old = json.loads(cfg_path.read_text(encoding="utf-8"))
        if old.get("runs") != json.loads(json.dumps(config["runs"])):
            raise ValueError(f"{root} holds a different configuration of {name!r}; choose another --out "
                             "or delete it to start over")
    atomic_write_json(cfg_path, config)
    start = time.perf_counter()
    summaries = execute(specs, root, jobs=jobs, scheduler=scheduler, progress=progress, table=table)
    wall = time.perf_counter() - start
    frame = pd.DataFrame(summaries)
    atomic_write_with(root / "table.csv", lambda tmp: frame.to_csv(tmp, index=False))
    figures = exp.figure(root, specs, summaries, opt)
    timings = [load_timing(root, s) for s in specs]
    summary = {"experiment": name, "runs": len(specs), "figures": figures, "table": "table.csv",
               "wall_seconds_this_invocation": wall,
               "compute_seconds_all_runs": float(sum(t["total_seconds"] for t in timings)),
               "rollout_seconds": float(sum(t["rollout_seconds"] + t["label_seconds"] for t in timings)),
               "analysis_seconds": float(sum(t["analysis_seconds"] for t in timings)),
               "rows": summaries}
    atomic_write_json(root / "summary.json", summary)
    summary["out"] = str(root)
    return summary


def with_overrides(opt: Options, **changes) -> Options:
    """A copy of ``opt`` with the given non-``None`` fields replaced."""
    return replace(opt, **{k: v for k, v in changes.items() if v is not None})
