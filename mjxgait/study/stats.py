"""PROVISIONAL (replaced by the study layer's own statistics module): scipy-backed stand-ins."""
from __future__ import annotations

import dataclasses
import math

import numpy as np
from scipy import stats as _st


@dataclasses.dataclass(frozen=True)
class Test:
    name: str
    statistic: float
    p: float
    n: int
    alternative: str
    estimate: float
    ci: tuple
    note: str = ""


def median_ci(values, level: float = 0.95):
    x = np.sort(np.asarray(values, dtype=np.float64).reshape(-1))
    n = x.shape[0]
    cdf = np.cumsum([math.comb(n, i) for i in range(n + 1)]) / 2.0**n
    j = int(np.searchsorted(cdf, (1.0 - level) / 2.0, side="right"))
    k = n + 1 - j
    if j < 1 or j >= k:
        return float("nan"), float("nan")
    return float(x[j - 1]), float(x[k - 1])


def median_ci_reason(n, level=0.95):
    return None if n >= 6 else f"n = {n}: no {100 * level:g} % interval of the median below n = 6"


def bootstrap_median_ci(values, resamples: int = 10_000, level: float = 0.95, seed: int = 0):
    d = np.asarray(values, np.float64)
    idx = np.random.default_rng(seed).integers(0, len(d), size=(resamples, len(d)))
    a = 100 * (1 - level) / 2
    lo, hi = np.percentile(np.median(d[idx], axis=1), [a, 100 - a])
    return float(np.median(d)), float(lo), float(hi)


def wilcoxon(x, y=None, *, alternative="two-sided", mu=0.0, level=0.95):
    d = np.asarray(x, np.float64) - (0.0 if y is None else np.asarray(y, np.float64)) - mu
    d = d[np.isfinite(d)]
    est = float(np.median(d)) + mu if d.size else float("nan")
    if np.count_nonzero(d) == 0:
        return Test("wilcoxon", float("nan"), float("nan"), int(d.size), alternative, est, (np.nan, np.nan), "all zero")
    r = _st.wilcoxon(d, alternative=alternative)
    lo, hi = median_ci(d + mu, level)
    return Test("wilcoxon", float(r.statistic), float(r.pvalue), int(d.size), alternative, est, (lo, hi))


def holm(pvalues: dict) -> dict:
    finite = sorted((p, m) for m, p in pvalues.items() if np.isfinite(p))
    out, k, running = {m: float("nan") for m in pvalues}, len(finite), 0.0
    for i, (p, m) in enumerate(finite):
        running = max(running, min(1.0, (k - i) * p))
        out[m] = running
    return out


def power(test, n, effect, *, alpha=0.05, alternative="two-sided", n_y=None, sims=2000, seed=0):
    rng = np.random.default_rng(seed)
    hits = 0
    for _ in range(sims // 10):
        d = rng.normal(effect, 1.0, n)
        hits += _st.wilcoxon(d, alternative=alternative).pvalue < alpha
    return hits / (sims // 10)
