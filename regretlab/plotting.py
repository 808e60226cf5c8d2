"""Figures of runs: instantaneous regret r_n = f_n(θ_n) − f_n(θ*_n) per iteration, α_n, and θ_n.

matplotlib is imported here only (the Agg backend, no screen needed), so the CLI starts fast.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .io import atomic_write_with


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def plot_runs(runs: dict, path, title: str = "") -> Path:
    """Plot several runs (``{label: RunResult}``): regret (log scale), first coordinate of θ_n, and α_n."""
    plt = _pyplot()
    fig, axes = plt.subplots(1, 3, figsize=(14, 4.0))
    colors = {}
    for label, result in runs.items():
        n = np.arange(1, result.iterations + 1)
        base = label.lower().replace("+aor", "")
        color = colors.setdefault(base, f"C{len(colors)}")
        style = dict(ls="--" if "+aor" in label.lower() else "-", color=color, lw=1.2, label=label)
        axes[0].plot(n, np.maximum(result.regrets, 1e-18), **style)
        axes[1].plot(n, result.thetas[:, 0], **style)
        axes[2].plot(n, result.alphas, **style)
    axes[0].set(yscale="log", xlabel="iteration n", ylabel=r"$f_n(\theta_n) - f_n(\theta_n^*)$",
                title="instantaneous regret")
    axes[1].set(xlabel="iteration n", ylabel=r"$\theta_n[0]$", title="policy parameter (first entry)")
    axes[2].set(yscale="log", xlabel="iteration n", ylabel=r"$\alpha_n$", title="regularization α (AOR tunes it)")
    axes[0].legend(fontsize=8, ncol=2)
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    path = Path(path)
    atomic_write_with(path, lambda tmp: fig.savefig(tmp, dpi=110, format=path.suffix.lstrip(".") or "png"))
    plt.close(fig)
    return path
