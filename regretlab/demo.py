"""``regretlab demo``: DAgger, IG and MIG, each without and with AOR, on the bundled linear system.

The bundled system (``regretlab/data/demo.toml``) is one on which plain Imitation Gradient and Multiple
Imitation Gradient chatter — λ̂ ≈ 3 there, so the on-policy fixed point repels their steps — while
DAgger's averaging converges; AOR raises α until λ̂ < 1 and the gradient methods settle.
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path

from .io import atomic_write_text

DEMO_SYSTEM = "demo.toml"
#: the step sizes used by the demo (see demo.toml for why)
DEMO_ETA_IG = 0.2
DEMO_ETA_MIG = 0.05
DEMO_K = 10


def bundled_system_path(name: str) -> Path:
    """Path of a system file shipped in ``regretlab/data`` (``demo.toml``, ``double_integrator.toml``)."""
    return Path(str(resources.files("regretlab") / "data" / name))


def demo_system_path() -> Path:
    """Path of the bundled demo system file."""
    return bundled_system_path(DEMO_SYSTEM)


def demo_runs(iterations: int = 500, progress: bool = False) -> dict:
    """Run the six configurations of the demo; returns ``{label: RunResult}``."""
    from .algorithms import AOR, DAgger, ImitationGradient, MultipleImitationGradient
    from .config import load_system
    from .runner import run

    system = load_system(demo_system_path())
    algorithms = {"dagger": DAgger(), "ig": ImitationGradient(DEMO_ETA_IG),
                  "mig": MultipleImitationGradient(DEMO_ETA_MIG, DEMO_K)}
    runs = {}
    for name, algorithm in algorithms.items():
        runs[name] = run(system, algorithm, iterations, progress=progress)
        runs[name + "+aor"] = run(system, algorithm, iterations, aor=AOR(), progress=progress)
    return runs


def run_demo(out="demo-output", iterations: int = 500, progress: bool = True) -> int:
    """Print the demo table, write the figure and every run's records into ``out``."""
    from .plotting import plot_runs
    from .summary import totals_table

    out = Path(out)
    runs = demo_runs(iterations, progress)
    report = [
        f"regretlab demo: {demo_system_path().name}, N = {iterations} iterations per run",
        f"IG η = {DEMO_ETA_IG}, MIG η = {DEMO_ETA_MIG} with K = {DEMO_K}; AOR with the defaults "
        "(t = 0.1, window 10, tune every iteration)",
        "",
        totals_table(runs),
        "",
        "settles: the last 50 iterates θ_n span at most 1e-6·max(1, ‖θ_N‖) (spread = that span).",
    ]
    text = "\n".join(report)
    print(text)
    figure = plot_runs(runs, out / "regret.png", title="bundled demo system: without (solid) and with AOR (dashed)")
    for label, result in runs.items():
        result.save(out / label, table="csv")
    atomic_write_text(out / "summary.txt", text + "\n")
    print(f"\nfigure: {figure}\nrecords: {out}/<run>/records.csv, summary: {out}/summary.txt")
    return 0
