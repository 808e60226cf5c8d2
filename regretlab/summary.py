"""Plain-text tables of runs for the CLI (no dependencies beyond the standard library)."""

from __future__ import annotations

import numpy as np

def fmt(x, digits: int = 6) -> str:
    """A number for a table (``—`` for missing)."""
    if x is None or (isinstance(x, float) and np.isnan(x)):
        return "—"
    return f"{x:.{digits}g}"


def vec(v, digits: int = 5) -> str:
    """A vector for a table: ``[0.1, 0.2]``."""
    return "[" + ", ".join(f"{x:.{digits}g}" for x in np.asarray(v).ravel()) + "]"


def table(rows: list[list[str]], header: list[str]) -> str:
    """Left-aligned text table."""
    widths = [max(len(str(c)) for c in col) for col in zip(header, *rows)]
    line = lambda cells: "  ".join(str(c).ljust(w) for c, w in zip(cells, widths)).rstrip()
    return "\n".join([line(header), line(["-" * w for w in widths])] + [line(r) for r in rows])


def iteration_table(result, head: int = 5, tail: int = 5) -> str:
    """The first ``head`` and last ``tail`` iterations of a run."""
    records = result.records
    shown = records if len(records) <= head + tail else records[:head] + [None] + records[-tail:]
    rows = []
    for r in shown:
        if r is None:
            rows.append(["…"] + [""] * 7)
            continue
        rows.append([str(r.n), vec(r.theta), vec(r.theta_star), fmt(r.loss), fmt(r.regret), fmt(r.alpha, 4),
                     fmt(r.lambda_hat, 4), fmt(r.beta_hat, 4)])
    return table(rows, ["n", "θ_n", "θ*_n", "f_n(θ_n)", "regret", "α_n", "λ̂_n", "β̂_n"])


def totals_table(results: dict, verdicts: dict | None = None) -> str:
    """One row per run: final θ, R_D, R_S, R_D/N, final α and the verdict (settled, chattered …).

    ``verdicts`` maps each label to a :class:`regretlab.convergence.Verdict` (computed when omitted).
    """
    from .convergence import verdict

    rows = []
    for label, r in results.items():
        v = verdicts[label] if verdicts is not None else verdict(r)
        rows.append([label, vec(r.final_theta), fmt(r.dynamic_regret), fmt(r.static_regret),
                     fmt(r.average_dynamic_regret), fmt(float(r.alphas[-1]), 4), v.describe()])
    return table(rows, ["run", "final θ", "R_D", "R_S", "R_D/N", "final α", "verdict"])
