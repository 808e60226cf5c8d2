"""The figures of Section 10, drawn from the saved runs: medians over seeds with 95 % bootstrap bands.

Every per-iteration panel shows, for each configuration, the median over its seeds and a shaded 95 %
bootstrap band of that median (:func:`regretlab.experiments.stats.median_band`); a single-trial run
(``--original``) is its own curve. Configurations compared in a panel (without / with AOR, easy /
hard) differ in colour *and* line style. Regrets are drawn on a log axis between
:data:`REGRET_FLOOR` and a top set by the runs that did not diverge: values below the floor are drawn
at it (marked ▼, "≤ 1e−8"), a run that diverged (its rollouts overflowed and the run stopped) is cut
at the top with ▲ and a note of when it diverged, instead of stretching the axis to 1e300.
Figures are written at 150 dpi (PNG) and as PDF.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..algorithms import ALGORITHMS
from ..io import atomic_write_with
from .core import load_result
from .stats import median_band, paired_test

#: regrets are drawn on a log axis above this floor (an exact 0 has no place on it)
REGRET_FLOOR = 1e-8
DPI = 150
METRIC_LABEL = {"angle_sum": "Σ_t |θ_pole| over T = 200 steps (rad)", "distance": "distance / supervisor's"}


def _plt():
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    plt.rcParams.update({"font.size": 9, "axes.titlesize": 9, "axes.labelsize": 9, "xtick.labelsize": 8,
                         "ytick.labelsize": 8, "legend.fontsize": 8, "figure.dpi": DPI})
    return plt


#: the file formats every figure is written in (:func:`save_figure`)
FORMATS = ("png", "pdf")


def save_figure(fig, root: Path, stem: str = "figure", dpi: int = DPI, formats=None) -> list[str]:
    """Write ``stem.png`` and ``stem.pdf`` (or ``formats``) atomically; returns their names."""
    names = []
    for ext in formats or FORMATS:
        path = Path(root) / f"{stem}.{ext}"
        meta = {"CreationDate": None} if ext == "pdf" else None
        atomic_write_with(path, lambda tmp, ext=ext, meta=meta: fig.savefig(tmp, format=ext, dpi=dpi, metadata=meta,
                                                                           bbox_inches="tight"))
        names.append(path.name)
    return names


# -- data ------------------------------------------------------------------------------------------------
class Curves:
    """The per-iteration series of one configuration's runs (seeds × planned N, NaN after a stop)."""

    def __init__(self, root, specs):
        self.specs = list(specs)
        self.results = [load_result(root, s) for s in self.specs]
        self.N = max(s.iterations for s in self.specs)
        self.stopped = [r.iterations for r in self.results if not r.completed]

    def series(self, key: str) -> np.ndarray:
        """``key`` ("regrets", "alphas", "lambda_hats" or an extra such as "angle_sum") per run and n."""
        out = np.full((len(self.results), self.N), np.nan)
        for i, r in enumerate(self.results):
            v = np.asarray(getattr(r, key) if hasattr(r, key) else r.extras.get(key, []), dtype=float)
            out[i, :v.size] = v
        return out

    @property
    def runs(self) -> int:
        """The number of runs (seeds) of the configuration."""
        return len(self.results)


def by_config(root, specs) -> dict[str, Curves]:
    """The runs grouped by their ``config`` tag (a configuration over its seeds), in spec order."""
    groups: dict[str, list] = {}
    for s in specs:
        groups.setdefault(s.tags.get("config", s.name), []).append(s)
    return {k: Curves(root, v) for k, v in groups.items()}


# -- drawing ---------------------------------------------------------------------------------------------
def band(ax, curves: Curves, key: str, *, scale=None, clip_log=False, **style):
    """Median over seeds and its 95 % band of ``curves.series(key)`` (÷ ``scale``) on ``ax``; returns the median."""
    V = curves.series(key)
    if scale is not None:
        V = V / scale
    with np.errstate(over="ignore", invalid="ignore"):  # a diverged run's 1e300s
        med, low, high = median_band(V)
    n = np.arange(1, V.shape[1] + 1)
    if clip_log:
        med, low, high = (np.where(np.isfinite(x), np.maximum(x, REGRET_FLOOR), np.nan) for x in (med, low, high))
    line, = ax.plot(n, med, **style)
    if curves.runs > 1:
        ax.fill_between(n, low, high, color=line.get_color(), alpha=0.18, lw=0)
    return med


def finish_log_regret(ax, medians: list[tuple[np.ndarray, Curves, str]]):
    """Log axis for regrets: the floor marked, diverged runs cut at the top and annotated."""
    ax.set_yscale("log")
    ok = [m[np.isfinite(m)] for m, c, _ in medians if not c.stopped and np.isfinite(m).any()]
    if ok:  # the axis fits the runs that did not diverge
        top = max(float(np.max(m)) for m in ok) * 20
    else:  # every configuration diverged: show where they started from
        starts = [float(m[np.isfinite(m)][0]) for m, _, _ in medians if np.isfinite(m).any()]
        top = max(starts + [10 * REGRET_FLOOR]) * 1e3
    lows = [float(np.min(m[m > 0])) for m, _, _ in medians if np.isfinite(m).any() and (m > 0).any()]
    ax.set_ylim(max(REGRET_FLOOR / 3, min(lows + [top]) / 5), top)  # the floor only when a curve reaches it
    notes = []
    diverged = 0
    for med, curves, color in medians:
        if np.nanmin(np.where(np.isfinite(med), med, np.inf)) <= REGRET_FLOOR:
            i = int(np.nanargmin(med))
            ax.plot([i + 1], [REGRET_FLOOR], marker="v", color=color, ms=5, clip_on=False)
            notes.append("▼ ≤ 1e−8")
        if curves.stopped or (np.isfinite(med) & (med > top)).any():
            over = np.flatnonzero(~(med <= top))
            i = int(over[0]) if over.size else int(np.nanargmax(med))
            ax.plot([i + 1], [top], marker="^", color=color, ms=6, clip_on=False)
            stop = f", stopped by n = {max(curves.stopped)}" if curves.stopped else ""
            ax.text(0.04, 0.95 - 0.08 * diverged, f"diverges ({len(curves.stopped)}/{curves.runs} runs{stop})",
                    transform=ax.transAxes, va="top", fontsize=7, color=color)
            diverged += 1
    if notes:
        ax.text(0.99, 0.02, notes[0], transform=ax.transAxes, ha="right", va="bottom", fontsize=7)


def _suffix(opt, curves_list) -> str:
    runs = max(c.runs for c in curves_list)
    what = "median and 95 % bootstrap band over {} seeds".format(runs) if runs > 1 else "one trial"
    return f"{' — original settings' if opt.original else ''} ({what})"


# -- the figures -----------------------------------------------------------------------------------------
ROW_STYLE = {"easy": ("tab:green", ":", "easy (force 2)"), "hard": ("tab:red", "-", "hard (force 10)"),
             "hard-aor": ("tab:blue", "--", "hard + AOR")}
AOR_STYLE = {False: ("tab:red", "-", "without AOR"), True: ("tab:blue", "--", "with AOR")}


def figure_cartpole(root, specs, summaries, opt):
    """Fig. 1: per algorithm, regret at α̂_n, regret at α₁ and Σ|angle|; easy / hard / hard + AOR overlaid."""
    plt = _plt()
    groups = by_config(root, specs)
    algs = [a for a in opt.algorithms if any(s.algorithm == a for s in specs)]
    fig, axes = plt.subplots(3, len(algs), figsize=(3.3 * len(algs), 8), squeeze=False, sharex=True)
    for c, alg in enumerate(algs):
        cur, fixed = [], []
        for row, (color, ls, label) in ROW_STYLE.items():
            curves = groups.get(f"{row}-{alg}")
            if curves is None:
                continue
            kw = {"color": color, "ls": ls, "lw": 1.3, "label": label}
            cur.append((band(axes[0, c], curves, "regrets", clip_log=True, **kw), curves, color))
            fixed.append((band(axes[1, c], curves, "regret_alpha1", clip_log=True, **kw), curves, color))
            band(axes[2, c], curves, "angle_sum", **kw)
        sup = np.median([r["supervisor_metric"] for r in summaries if r["algorithm"] == alg])
        axes[2, c].axhline(sup, color="k", ls="-.", lw=0.9, label="supervisor")
        finish_log_regret(axes[0, c], cur)
        finish_log_regret(axes[1, c], fixed)
        axes[2, c].set_yscale("log")
        axes[0, c].set_title(ALGORITHMS[alg].label)
        axes[2, c].set_xlabel("iteration n")
    axes[0, 0].set_ylabel("regret f_n(θ_n) − f_n(θ*_n)\nat the current α̂_n")
    axes[1, 0].set_ylabel("regret at the fixed α₁ = {:g}".format(specs[0].alpha1))
    axes[2, 0].set_ylabel(METRIC_LABEL["angle_sum"])
    axes[2, -1].legend(loc="upper right")
    fig.suptitle("Cart-pole (Fig. 1)" + _suffix(opt, groups.values()))
    fig.tight_layout()
    names = save_figure(fig, root, formats=opt.formats)
    plt.close(fig)
    return names


def figure_trials(root, specs, summaries, opt):
    """Fig. 2: per algorithm, Σ|angle| over the last 50 iterations (without / with AOR) and the chatter
    of every trial paired, with the one-sided sign-test and Wilcoxon p-values of "AOR lowers chatter"."""
    plt = _plt()
    groups = by_config(root, specs)
    algs = [a for a in opt.algorithms if any(s.algorithm == a for s in specs)]
    fig, axes = plt.subplots(len(algs), 2, figsize=(8, 2.6 * len(algs)), squeeze=False,
                             gridspec_kw={"width_ratios": [2.2, 1]})
    rows = {(r["algorithm"], bool(r["aor"]), r["tag_trial"]): r for r in summaries}
    for i, alg in enumerate(algs):
        ax = axes[i, 0]
        for aor, (color, ls, label) in AOR_STYLE.items():
            curves = groups.get(f"{alg}-{'aor' if aor else 'plain'}")
            if curves is None:
                continue
            V = curves.series("angle_sum")
            last = slice(max(0, V.shape[1] - 50), None)
            n = np.arange(1, V.shape[1] + 1)[last]
            for v in V[:, last]:
                ax.plot(n, v, color=color, ls=ls, lw=0.5, alpha=0.35)
            med, low, high = median_band(V[:, last])
            ax.plot(n, med, color=color, ls=ls, lw=1.6, label=f"{label} (median)")
        ax.set_yscale("log")
        ax.set_ylabel(f"{ALGORITHMS[alg].label}\n" + "Σ_t |θ_pole| (rad)")
        trials = sorted({k[2] for k in rows if k[0] == alg})
        plain = [rows[(alg, False, t)]["metric_tail_chatter"] for t in trials if (alg, True, t) in rows]
        aor = [rows[(alg, True, t)]["metric_tail_chatter"] for t in trials if (alg, False, t) in rows]
        plain = np.array([np.nan if v is None else v for v in plain], dtype=float)
        aor = np.array([np.nan if v is None else v for v in aor], dtype=float)
        bx = axes[i, 1]
        for a, b in zip(plain, aor):
            bx.plot([0, 1], [a, b], color="0.5", lw=0.7, marker="o", ms=3)
        bx.set_xticks([0, 1], ["without\nAOR", "with\nAOR"])
        bx.set_xlim(-0.3, 1.3)
        if np.isfinite(plain).any() and np.nanmin(np.concatenate([plain, aor])) > 0:
            bx.set_yscale("log")
        bx.set_ylabel("chatter (rad)")
        test = paired_test(plain, aor)
        if test["pairs"] and test["lower"] + test["higher"] == 0:
            bx.set_title(f"identical in all {test['pairs']} trials", fontsize=8)
        elif test["pairs"]:
            bx.set_title(f"lower with AOR: {test['lower']}/{test['pairs']}\nsign p = {test['sign_p']:.2g}, "
                         f"Wilcoxon p = {test['wilcoxon_p']:.2g}", fontsize=8)
        else:
            bx.set_title("no finished trial", fontsize=8)
    axes[0, 0].legend(loc="upper left")
    axes[-1, 0].set_xlabel("iteration n (the last 50 of 100)")
    runs = len({k[2] for k in rows})
    fig.suptitle(f"Hard cart-pole from {runs} initial conditions (Fig. 2)" + (" — original settings" if opt.original else "")
                 + "\nleft: every trial (thin) and the median (thick); right: chatter = mean |Δ Σ|angle|| per trial")
    fig.tight_layout()
    names = save_figure(fig, root, formats=opt.formats)
    plt.close(fig)
    return names


def figure_locomotion(title):
    """A Fig. 3/4 drawer titled ``title``: per algorithm, regret at α̂_n and at α₁ and the distance."""
    def figure(root, specs, summaries, opt):
        plt = _plt()
        groups = by_config(root, specs)
        algs = [a for a in opt.algorithms if any(s.algorithm == a for s in specs)]
        fig, axes = plt.subplots(3, len(algs), figsize=(3.3 * len(algs), 8), squeeze=False, sharex=True)
        sup = float(np.median([r["supervisor_metric"] for r in summaries]))
        for c, alg in enumerate(algs):
            cur, fixed = [], []
            for aor, (color, ls, label) in AOR_STYLE.items():
                curves = groups.get(f"{alg}-{'aor' if aor else 'plain'}")
                if curves is None:
                    continue
                kw = {"color": color, "ls": ls, "lw": 1.3, "label": label}
                cur.append((band(axes[0, c], curves, "regrets", clip_log=True, **kw), curves, color))
                fixed.append((band(axes[1, c], curves, "regret_alpha1", clip_log=True, **kw), curves, color))
                sups = np.array([[r["supervisor_metric"]] for r in summaries if r["name"] in {s.name for s in curves.specs}])
                band(axes[2, c], curves, "distance", scale=sups if sups.size else sup, **kw)
            axes[2, c].axhline(1.0, color="k", ls="-.", lw=0.9, label="supervisor")
            finish_log_regret(axes[0, c], cur)
            finish_log_regret(axes[1, c], fixed)
            axes[0, c].set_title(ALGORITHMS[alg].label)
            axes[2, c].set_xlabel("iteration n")
        axes[0, 0].set_ylabel("regret at the current α̂_n")
        axes[1, 0].set_ylabel("regret at the fixed α₁ = {:g}".format(specs[0].alpha1))
        axes[2, 0].set_ylabel(f"distance x_T − x_0 / supervisor's\n(supervisor: {sup:.2f} m)")
        axes[2, -1].legend(loc="lower right")
        fig.suptitle(title + _suffix(opt, groups.values()))
        fig.tight_layout()
        names = save_figure(fig, root, formats=opt.formats)
        plt.close(fig)
        return names
    return figure


def figure_alpha(root, specs, summaries, opt):
    """α̂_n under AOR, one panel per setting (log scale where α̂ spans decades), median and band over seeds."""
    plt = _plt()
    settings = [s for s in ("cartpole", "walker", "hopper") if any(sp.tags.get("setting") == s for sp in specs)]
    fig, axes = plt.subplots(1, len(settings), figsize=(3.3 * len(settings), 3), squeeze=False)
    styles = {"dagger": ("tab:blue", "-"), "ig": ("tab:orange", "--"), "mig": ("tab:green", ":")}
    for c, setting in enumerate(settings):
        groups = by_config(root, [s for s in specs if s.tags.get("setting") == setting])
        span = []
        for alg, (color, ls) in styles.items():
            curves = groups.get(f"{setting}-{alg}")
            if curves is None:
                continue
            span.append(band(axes[0, c], curves, "alphas", color=color, ls=ls, lw=1.3, label=ALGORITHMS[alg].label))
            if curves.stopped:
                axes[0, c].annotate(f"{ALGORITHMS[alg].label} diverges ({len(curves.stopped)}/{curves.runs} runs)",
                                    (0.02, 0.9 - 0.08 * list(styles).index(alg)), xycoords="axes fraction",
                                    fontsize=7, color=color)
        axes[0, c].set_title({"cartpole": "cart-pole hard", "walker": "Walker2d", "hopper": "Hopper"}[setting])
        axes[0, c].set_xlabel("iteration n")
        values = np.concatenate(span) if span else np.array([1.0])
        if np.nanmax(values) > 10 * np.nanmin(values):  # a log axis only where α̂ grows by decades
            axes[0, c].set_yscale("log")
    axes[0, 0].set_ylabel("α̂_n chosen by AOR")
    axes[0, -1].legend(loc="lower right")
    fig.suptitle("AOR's regularization α̂_n" + (" — original settings" if opt.original else ""))
    fig.tight_layout()
    names = save_figure(fig, root, formats=opt.formats)
    plt.close(fig)
    return names


#: a run whose last-10 regret exceeds this (or that stopped) diverged
DIVERGED_REGRET = 1e6


def _diverged(row) -> bool:
    r = row.get("regret_last10_mean")
    return bool(row.get("error")) or r is None or not r < DIVERGED_REGRET


def figure_force(root, specs, summaries, opt):
    """Mean λ̂, average dynamic regret R_D/N and the tail Σ|angle| against force: medians over seeds
    with 95 % bootstrap intervals (λ̂ = 0, θ* never moving, is left off the log axis and counted)."""
    from .stats import median_interval

    plt = _plt()
    fig, axes = plt.subplots(1, 3, figsize=(10.5, 3.2), squeeze=False)
    styles = {"dagger": ("tab:blue", "-", "o"), "ig": ("tab:orange", "--", "s"), "mig": ("tab:green", ":", "^")}
    dropped, diverged = 0, {}
    for alg in opt.algorithms:
        color, ls, marker = styles[alg]
        forces = sorted({r["force_mag"] for r in summaries if r["algorithm"] == alg})
        for k, (key, ax) in enumerate((("lambda_hat_mean", axes[0, 0]), ("average_dynamic_regret", axes[0, 1]),
                                       ("metric_tail_mean", axes[0, 2]))):
            stats, xs = [], []
            for f in forces:
                rows = [r for r in summaries if r["algorithm"] == alg and r["force_mag"] == f]
                if k < 2:  # a diverged run's λ̂ and regret say nothing about λ: counted, not drawn
                    ok = [r for r in rows if not _diverged(r)]
                    if k == 0:
                        diverged[alg] = diverged.get(alg, 0) + len(rows) - len(ok)
                    rows = ok
                vals = [r[key] for r in rows if r[key] is not None and np.isfinite(r[key])]
                if k == 0:
                    dropped += sum(1 for v in vals if v <= 0)
                    vals = [v for v in vals if v > 0]
                if vals:
                    stats.append(median_interval(vals))
                    xs.append(f)
            if not xs:
                continue
            med = np.array([s[0] for s in stats])
            err = np.array([[m - s[1] for m, s in zip(med, stats)], [s[2] - m for m, s in zip(med, stats)]])
            ax.errorbar(xs, med, yerr=np.nan_to_num(err), color=color, ls=ls, marker=marker, ms=4, lw=1.2,
                        capsize=2, label=ALGORITHMS[alg].label)
    notes = [f"{ALGORITHMS[a].label}: {n} diverged runs not shown" for a, n in diverged.items() if n]
    if dropped:
        notes.append(f"{dropped} runs with λ̂ = 0 not shown")
    axes[0, 0].set_ylabel("mean λ̂ over a run")
    axes[0, 1].set_ylabel("average dynamic regret R_D / N")
    axes[0, 2].set_ylabel("Σ|θ_pole| over the last 50 iterations (rad)")
    for ax in axes[0]:
        ax.set_xscale("log", base=2)
        ax.set_yscale("log")
        ax.set_xlabel("cart-pole force magnitude (N)")
    axes[0, 0].legend(loc="upper right")
    n = max(len([r for r in summaries if r["algorithm"] == a and r["force_mag"] == summaries[0]["force_mag"]])
            for a in opt.algorithms)
    fig.suptitle("λ̂ against cart-pole force, without AOR" + (" — original settings" if opt.original else "")
                 + (f" (median and 95 % bootstrap interval over {n} seeds)" if n > 1 else " (one trial)")
                 + ("\nleft and middle: " + "; ".join(notes) if notes else ""))
    fig.tight_layout()
    names = save_figure(fig, root, formats=opt.formats)
    plt.close(fig)
    return names
