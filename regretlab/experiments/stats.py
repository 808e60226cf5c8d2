"""Statistics over seeds: medians with 95 % bootstrap intervals, and paired tests of "most cases" claims.

Every experiment runs each configuration from several seeds (initial states drawn from the
environment's reset distribution). A per-iteration curve is summarized by its median over seeds and a
95 % percentile-bootstrap band of that median (:func:`median_band`); a scalar by its median and a 95 %
bootstrap interval (:func:`median_interval`). A claim that AOR lowers a quantity "in most cases" is a
paired comparison over seeds: :func:`paired_test` gives the count, the one-sided sign-test p-value
(:func:`scipy.stats.binomtest`, ties dropped) and the one-sided Wilcoxon signed-rank p-value
(:func:`scipy.stats.wilcoxon`). Resampling is seeded, so every number is reproducible.
"""

from __future__ import annotations

import numpy as np

#: bootstrap resamples and the seed of their generator
RESAMPLES = 2000
BOOTSTRAP_SEED = 20190101


def _bootstrap_median(values: np.ndarray, axis: int = 0) -> tuple[np.ndarray, np.ndarray]:
    from scipy.stats import bootstrap

    res = bootstrap((values,), np.median, axis=axis, vectorized=True, n_resamples=RESAMPLES, method="percentile",
                    confidence_level=0.95, rng=np.random.default_rng(BOOTSTRAP_SEED))
    return np.asarray(res.confidence_interval.low), np.asarray(res.confidence_interval.high)


def median_band(curves) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Median over seeds of per-iteration curves (seeds × N, NaN where a run stopped) and its 95 % band.

    Iterations where fewer than two runs have a value get the median (or NaN) and no band.
    """
    V = np.asarray(curves, dtype=float)
    if V.ndim == 1:
        V = V[None]
    with np.errstate(all="ignore"):
        med = np.array([np.median(c[np.isfinite(c)]) if np.isfinite(c).any() else np.nan for c in V.T])
    low = np.full(V.shape[1], np.nan)
    high = np.full(V.shape[1], np.nan)
    full = np.isfinite(V).all(axis=0)
    if V.shape[0] >= 2 and full.any():
        sub = V[:, full]
        with np.errstate(over="ignore", invalid="ignore"):
            lo, hi = (np.where(np.ptp(sub, axis=0) == 0, sub[0], b) for b in _bootstrap_median(sub, axis=0))
        low[full], high[full] = lo, hi
    return med, low, high


def median_interval(values) -> tuple[float, float, float]:
    """(median, low, high): the median of the finite values and its 95 % bootstrap interval."""
    v = np.asarray([x for x in values if x is not None], dtype=float)
    v = v[np.isfinite(v)]
    if v.size == 0:
        return (np.nan, np.nan, np.nan)
    med = float(np.median(v))
    if v.size < 2 or np.ptp(v) == 0:
        return (med, med, med)
    with np.errstate(over="ignore", invalid="ignore"):  # a diverged run's 1e300s
        lo, hi = _bootstrap_median(v)
    return (med, float(lo), float(hi))


def paired_test(before, after) -> dict:
    """Is ``after`` < ``before`` in most pairs? Count, one-sided sign test and Wilcoxon p-values."""
    from scipy.stats import binomtest, wilcoxon

    b = np.asarray(before, dtype=float)
    a = np.asarray(after, dtype=float)
    ok = np.isfinite(a) & np.isfinite(b)
    d = b[ok] - a[ok]
    lower, higher = int((d > 0).sum()), int((d < 0).sum())
    n = lower + higher
    sign_p = float(binomtest(lower, n, 0.5, alternative="greater").pvalue) if n else float("nan")
    wil_p = float(wilcoxon(d[d != 0], alternative="greater").pvalue) if n else float("nan")
    return {"pairs": int(ok.sum()), "lower": lower, "higher": higher, "ties": int(ok.sum()) - n,
            "sign_p": sign_p, "wilcoxon_p": wil_p}


def format_interval(med: float, low: float, high: float, fmt: str = "{:.3g}") -> str:
    """"median [low, high]" (just the median when the interval is a point)."""
    if not np.isfinite(med):
        return "—"
    if not (np.isfinite(low) and np.isfinite(high)) or low == high:
        return fmt.format(med)
    return f"{fmt.format(med)} [{fmt.format(low)}, {fmt.format(high)}]"
