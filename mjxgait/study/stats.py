"""Every statistic a paper study reports, in one tested place (``../shared/STUDY_RULES.md``).

Tests return a :class:`Test` record; none raises for degenerate data (too few values, all
differences zero, every value tied): its ``p`` is NaN and its ``note`` says why. Bad arguments (an
unknown alternative, a level outside (0, 1), paired samples of different lengths) raise ValueError.

* :func:`wilcoxon` — the signed-rank test, paired or one-sample; :func:`mann_whitney` — the
  rank-sum test of two independent samples; both are this module's own code: the exact null
  distribution of the rank sum *given the observed ties* by dynamic programming over doubled
  mid-ranks (Hollander, Wolfe & Chicken, "Nonparametric Statistical Methods", 3rd ed., 2014,
  §3.1 and §4.1 "ties"; Streitberg & Röhmel 1986), the normal approximation with the tie-corrected
  variance (no continuity correction unless asked) above a size limit;
* :func:`sign_test`, :func:`binomial` — exact binomial tests (scipy's two-sided convention);
  :func:`fisher_exact` — Fisher's exact test of a 2 x 2 table;
* :func:`hodges_lehmann` — the Hodges-Lehmann location (Walsh averages) or shift estimate with
  its distribution-free interval (Hollander & Wolfe §3.2 / §4.3, Moses' interval);
* :func:`equivalence` (TOST, Schuirmann 1987) and :func:`noninferiority` — against a margin fixed
  before the run (rule 2);
* :func:`median_ci` (order statistics of binomial(n, 1/2)), :func:`bootstrap_median_ci`;
* :func:`holm` — Holm's step-down adjustment;
* :func:`power`, :func:`seeds_for_power`, :func:`detectable_effect` — the power a design has at a
  normal shift, by a seeded Monte Carlo over this module's own tests (rule 3, rule 4);
* :func:`ties`, :func:`rank_groups` — ties are ties (rule 5): every key tied for the best.

Conventions. Zero differences are dropped (Wilcoxon's method) and the test's ``n`` counts the
differences left; non-finite values are dropped with a note (rule 8: the caller counts invalid
runs). Two-sided exact p-values are ``min(1, 2 min(P(T <= t), P(T >= t)))`` under the
conditional (permutation) distribution, the convention of ``scipy.stats.permutation_test``.
Alternatives name the location of ``x`` (or ``x - y``): ``"greater"`` means x tends to be larger.
"""

from __future__ import annotations

import dataclasses
import functools
import math

import numpy as np
import scipy.special
import scipy.stats

__all__ = ["Test", "ALTERNATIVES", "median_ci", "median_ci_reason", "bootstrap_median_ci", "wilcoxon",
           "mann_whitney", "hodges_lehmann", "equivalence", "noninferiority", "sign_test", "binomial", "fisher_exact",
           "holm", "spearman", "average_ranks", "power", "equivalence_power", "seeds_for_power", "detectable_effect", "ties", "rank_groups"]

ALTERNATIVES = ("two-sided", "greater", "less")

WILCOXON_EXACT_MAX_N = 50
"""``method="auto"``: the exact signed-rank distribution for at most this many finite differences
(zeros included in the count, as ``scipy.stats.wilcoxon`` counts them), the normal approximation above."""

MANN_WHITNEY_EXACT_MAX_N = 100
"""``method="auto"``: the exact rank-sum distribution while ``n_x + n_y`` is at most this (50 against
50), the normal approximation above."""

NAN = float("nan")


@dataclasses.dataclass(frozen=True)
class Test:
    """One test's result.

    ``statistic``: the test's statistic (signed-rank: W+ the sum of the positive differences' ranks;
    rank-sum: U of ``x``; binomial: the count k; TOST: that of the one-sided test with the larger p);
    ``p`` NaN where the test is undefined (``note`` says why); ``n`` the observations the test used
    (paired/one-sample: nonzero finite differences; two-sample: ``n_x + n_y``); ``estimate`` and ``ci``
    the location estimate and its interval (each function's docstring says which); ``method``
    "exact" or "normal approximation"."""

    name: str
    statistic: float
    p: float
    n: int
    alternative: str
    estimate: float
    ci: tuple[float, float]
    note: str = ""
    method: str = ""

    @property
    def significant(self) -> bool:
        """``p < 0.05`` (False for NaN)."""
        return bool(self.p < 0.05)


# --- argument checks ------------------------------------------------------------------------------
def _check_alternative(alternative: str) -> str:
    if alternative not in ALTERNATIVES:
        raise ValueError(f"alternative must be one of {ALTERNATIVES}, got {alternative!r}")
    return alternative


def _check_level(level: float) -> float:
    level = float(level)
    if not 0.0 < level < 1.0:
        raise ValueError(f"level must lie in (0, 1), got {level}")
    return level


def _check_method(method: str) -> str:
    if method not in ("auto", "exact", "asymptotic"):
        raise ValueError(f"method must be 'auto', 'exact' or 'asymptotic', got {method!r}")
    return method


def _vector(name: str, values) -> np.ndarray:
    v = np.asarray(values, np.float64)
    if v.ndim > 1:
        raise ValueError(f"{name} must be one-dimensional, got shape {v.shape}")
    return v.reshape(-1)


def _join(*notes: str) -> str:
    """The non-empty notes, each once, joined by "; "."""
    parts = [p for n in notes if n for p in n.split("; ")]
    return "; ".join(dict.fromkeys(parts))


def _pct(level: float) -> str:
    return f"{100 * level:g} %"


# --- the median's intervals -----------------------------------------------------------------------
def _median_ci_rank(n: int, level: float) -> int:
    """The largest j with P(B < j) <= (1 - level) / 2, B ~ binomial(n, 1/2) (0: none)."""
    cdf = np.cumsum([math.comb(n, i) for i in range(n + 1)]) / 2.0**n
    return int(np.searchsorted(cdf, (1.0 - level) / 2.0, side="right"))


def median_ci(values, level: float = 0.95) -> tuple[float, float]:
    """Distribution-free confidence interval of the median: the order statistics ``x_(j)`` and
    ``x_(n+1-j)`` with the largest ``j`` such that ``P(B < j) <= (1 - level) / 2`` for
    ``B ~ binomial(n, 1/2)``, so the coverage ``1 - 2 P(B < j)`` is at least ``level`` (n = 100:
    the 40th and 61st sorted values, 96.5 %; Hollander & Wolfe §3.6). NaN for fewer than 6 values
    (no such interval at 95 %; :func:`median_ci_reason` says why). Ties need no convention (order
    statistics); every value counts, -inf included (a NaN sorts last: drop NaN first)."""
    level = _check_level(level)
    x = np.sort(np.asarray(values, dtype=np.float64).reshape(-1))
    n = x.shape[0]
    j = _median_ci_rank(n, level)
    k = n + 1 - j
    if j < 1 or j >= k:
        return NAN, NAN
    return float(x[j - 1]), float(x[k - 1])


def median_ci_reason(n: int, level: float = 0.95) -> str | None:
    """Why :func:`median_ci` of ``n`` values has no interval at ``level`` (None where it has one),
    e.g. ``"n = 3: no 95 % interval below n = 6"``."""
    level = _check_level(level)
    n = int(n)
    j = _median_ci_rank(n, level)
    if 1 <= j < n + 1 - j:
        return None
    smallest = next(m for m in range(1, 10_000) if 1 <= _median_ci_rank(m, level) < m + 1 - _median_ci_rank(m, level))
    return f"n = {n}: no {_pct(level)} interval below n = {smallest}"


def bootstrap_median_ci(values, resamples: int = 10_000, level: float = 0.95,
                        seed: int = 0) -> tuple[float, float, float]:
    """The median of ``values`` and its percentile-bootstrap interval: ``(median, lo, hi)`` from
    ``resamples`` resamples of the values (``numpy.random.default_rng(seed).integers``), the
    ``(1 - level) / 2`` and ``(1 + level) / 2`` percentiles of the resampled medians (Efron &
    Tibshirani 1993, §13.3).
    NaN for no values."""
    level = _check_level(level)
    d = np.asarray(values, np.float64).reshape(-1)
    if d.size == 0:
        return NAN, NAN, NAN
    idx = np.random.default_rng(seed).integers(0, len(d), size=(int(resamples), len(d)))
    tail = round(50.0 * (1.0 - level), 12)  # 2.5 exactly at level 0.95
    lo, hi = np.percentile(np.median(d[idx], axis=1), [tail, 100.0 - tail])
    return float(np.median(d)), float(lo), float(hi)


# --- exact null distributions ---------------------------------------------------------------------
@functools.lru_cache(maxsize=512)
def _signed_rank_pmf(weights: tuple[int, ...]) -> np.ndarray:
    """P(W = w), w = 0 .. sum(weights), of W = the sum of the weights carrying a + sign when each
    sign is + or - with probability 1/2 independently: the signed-rank null distribution given the
    ranks (doubled mid-ranks: integers with ties too). Dynamic programming over the weights
    (a loop over at most :data:`WILCOXON_EXACT_MAX_N` ranks, not over data)."""
    counts = np.zeros(sum(weights) + 1)
    counts[0] = 1.0
    top = 0
    for w in weights:
        counts[w:top + w + 1] += counts[:top + 1].copy()
        top += w
    return counts / 2.0 ** len(weights)


@functools.lru_cache(maxsize=256)
def _rank_sum_pmf(weights: tuple[int, ...], n_x: int) -> np.ndarray:
    """P(R = r), r = 0 .. sum(weights), of R = the sum of ``n_x`` weights drawn without replacement
    from ``weights`` (every subset equally likely): the rank-sum null distribution given the
    (doubled mid-)ranks. Dynamic programming over the weights, a table (chosen, sum)."""
    total = sum(weights)
    counts = np.zeros((n_x + 1, total + 1))
    counts[0, 0] = 1.0
    top = 0
    for w in weights:
        counts[1:, w:top + w + 1] += counts[:-1, :top + 1].copy()
        top += w
    return counts[n_x] / math.comb(len(weights), n_x)


def _rank_sum_null(weights: tuple[int, ...], n_x: int) -> np.ndarray:
    """:func:`_rank_sum_pmf` of ``n_x`` of the weights, tabulated over the smaller of the two samples
    (the sum of the other sample's weights is the total less this one's)."""
    n_other = len(weights) - n_x
    if n_other < n_x:
        return _rank_sum_pmf(weights, n_other)[::-1]
    return _rank_sum_pmf(weights, n_x)


def _exact_p(pmf: np.ndarray, observed, alternative: str):
    """p of the integer statistic(s) ``observed`` under ``pmf`` (upper tail for "greater")."""
    cdf = np.cumsum(pmf)
    sf = np.cumsum(pmf[::-1])[::-1]
    obs = np.asarray(observed, np.int64)
    if alternative == "greater":
        return sf[obs]
    if alternative == "less":
        return cdf[obs]
    return np.minimum(1.0, 2.0 * np.minimum(cdf[obs], sf[obs]))


def _normal_p(z, alternative: str):
    z = np.asarray(z, np.float64)
    if alternative == "greater":
        return scipy.special.ndtr(-z)
    if alternative == "less":
        return scipy.special.ndtr(z)
    return 2.0 * scipy.special.ndtr(-np.abs(z))


def _continuity(diff, alternative: str):
    """``diff`` moved half a unit towards 0 (the continuity correction)."""
    sign = {"greater": 1.0, "less": -1.0}.get(alternative)
    return diff - (np.sign(diff) if sign is None else sign) * 0.5


def _doubled(ranks) -> np.ndarray:
    return np.rint(2.0 * np.asarray(ranks)).astype(np.int64)


def _tie_term(values) -> float:
    """sum(t^3 - t) over the groups of tied values."""
    _, t = np.unique(values, return_counts=True)
    t = t.astype(np.float64)
    return float(np.sum(t**3 - t))


# --- the signed-rank test -------------------------------------------------------------------------
def _differences(x, y) -> tuple[np.ndarray, str]:
    x = _vector("x", x)
    if y is not None:
        y = _vector("y", y)
        if x.shape != y.shape:
            raise ValueError(f"paired samples need equal lengths: x has {x.size} values, y {y.size}")
        x = x - y
    ok = np.isfinite(x)
    note = "" if ok.all() else f"{int((~ok).sum())} non-finite differences dropped"
    return x[ok], note


def _signed_rank_p(d: np.ndarray, alternative: str, method: str, continuity: bool, n_counted: int):
    """(W+, p, method) of the nonzero differences ``d`` (no zeros, finite, nonempty)."""
    ranks = scipy.stats.rankdata(np.abs(d))
    w_plus = float(np.sum(ranks[d > 0]))
    n = d.size
    exact = method == "exact" or (method == "auto" and n_counted <= WILCOXON_EXACT_MAX_N)
    if exact:
        pmf = _signed_rank_pmf(tuple(sorted(_doubled(ranks).tolist())))
        p = float(_exact_p(pmf, int(round(2 * w_plus)), alternative))
        return w_plus, p, "exact"
    mean = n * (n + 1) / 4.0
    se = math.sqrt((n * (n + 1) * (2 * n + 1) - _tie_term(np.abs(d)) / 2.0) / 24.0)
    diff = w_plus - mean
    if continuity:
        diff = _continuity(diff, alternative)
    return w_plus, float(_normal_p(diff / se, alternative)), "normal approximation"


def wilcoxon(x, y=None, *, alternative: str = "two-sided", mu: float = 0.0, level: float = 0.95,
             method: str = "auto", continuity: bool = False) -> Test:
    """Wilcoxon signed-rank test of the differences ``d = x - y`` (paired) or ``d = x`` (one
    sample) against the location ``mu`` (``alternative="greater"``: d tends to exceed ``mu``).

    Hollander & Wolfe §3.1: ``d - mu`` ranked by absolute value, zero differences dropped
    (Wilcoxon's method), tied absolute values given mid-ranks, W+ the sum of the positive ones'
    ranks. ``method="auto"``: the exact null distribution given the ties (dynamic programming on
    doubled mid-ranks) for at most :data:`WILCOXON_EXACT_MAX_N` finite differences (zeros counted,
    as scipy counts them), else the normal approximation with the tie-corrected variance
    ``(n(n+1)(2n+1) - sum(t^3 - t)/2) / 24`` and, unless ``continuity``, no continuity correction.
    Without ties or zeros this is ``scipy.stats.wilcoxon(d - mu, alternative=...)`` (its default,
    exact up to 50, approximate above); above 50 with ties and zeros too; with ties or zeros at up to
    13 values scipy's default enumerates every sign flip (the same exact numbers), from 14 to 50 it
    switches to the normal approximation where this test stays exact.

    ``estimate``: the median of the differences ``x - y`` (or of ``x``; not shifted by ``mu``);
    ``ci``: :func:`median_ci` of them at ``level``. Non-finite differences are dropped with a note;
    ``p`` NaN (with a note) when no nonzero difference is left."""
    alternative, level, method = _check_alternative(alternative), _check_level(level), _check_method(method)
    d, note = _differences(x, y)
    estimate = float(np.median(d)) if d.size else NAN
    ci = median_ci(d, level) if d.size else (NAN, NAN)
    ci_note = median_ci_reason(d.size, level) if d.size else ""
    shifted = d - float(mu)
    nonzero = shifted[shifted != 0]
    zeros = d.size - nonzero.size
    zero_note = f"{zeros} zero differences dropped" if zeros and nonzero.size else ""
    name = "Wilcoxon signed-rank" + (" (paired)" if y is not None else " (one sample)")
    if nonzero.size == 0:
        why = "no finite values" if d.size == 0 else (f"all {d.size} differences are zero" if mu == 0
                                                      else f"all {d.size} values equal mu = {mu:g}")
        return Test(name, NAN, NAN, 0, alternative, estimate, ci, _join(note, why, ci_note or ""), "")
    w_plus, p, used = _signed_rank_p(nonzero, alternative, method, continuity, d.size)
    low_n = ""
    if used == "exact":
        floor = 0.5 ** nonzero.size * (2 if alternative == "two-sided" else 1)
        if floor >= 0.05:
            low_n = f"n = {nonzero.size}: the smallest attainable p is {min(floor, 1.0):.3g}"
    return Test(name, w_plus, p, int(nonzero.size), alternative, estimate, ci,
                _join(note, zero_note, low_n, ci_note or ""), used)


# --- the rank-sum test ----------------------------------------------------------------------------
def _finite(name: str, v) -> tuple[np.ndarray, str]:
    v = _vector(name, v)
    ok = np.isfinite(v)
    return v[ok], ("" if ok.all() else f"{int((~ok).sum())} non-finite values of {name} dropped")


def mann_whitney(x, y, *, alternative: str = "two-sided", level: float = 0.95, method: str = "auto",
                 continuity: bool = False) -> Test:
    """Wilcoxon-Mann-Whitney rank-sum test of two independent samples (``alternative="greater"``:
    ``x`` tends to exceed ``y``; Hollander & Wolfe §4.1).

    Both samples ranked together, ties given mid-ranks; ``statistic`` U of x = R_x - n_x(n_x+1)/2.
    ``method="auto"``: the exact permutation distribution of the rank sum given the ties (dynamic
    programming on doubled mid-ranks) while ``n_x + n_y <=`` :data:`MANN_WHITNEY_EXACT_MAX_N`,
    else the normal approximation with the tie-corrected variance
    ``n_x n_y / 12 ((N + 1) - sum(t^3 - t) / (N (N - 1)))``, without a continuity correction unless
    ``continuity``. Without ties the exact p is ``scipy.stats.mannwhitneyu(..., method="exact")``,
    the approximation ``method="asymptotic", use_continuity=False`` (scipy's default
    ``use_continuity=True`` is ``continuity=True``). scipy's default ``method="auto"`` is exact only
    when a sample has at most 8 values and nothing is tied, else continuity-corrected normal: its
    p-values differ from these at 10 x 10 to 50 x 50 (most with heavy ties, where the
    approximation is poor).

    ``estimate``: the Hodges-Lehmann shift, the median of every ``x_i - y_j``; ``ci``: Moses'
    distribution-free interval at ``level`` (:func:`hodges_lehmann`). Non-finite values are dropped
    with a note; ``p`` NaN (with a note) for an empty sample or when every value is tied."""
    alternative, level, method = _check_alternative(alternative), _check_level(level), _check_method(method)
    x, note_x = _finite("x", x)
    y, note_y = _finite("y", y)
    note = _join(note_x, note_y)
    nx, ny = x.size, y.size
    name = "Mann-Whitney rank-sum"
    if nx == 0 or ny == 0:
        return Test(name, NAN, NAN, nx + ny, alternative, NAN, (NAN, NAN),
                    _join(note, f"an empty sample (n_x = {nx}, n_y = {ny})"), "")
    est, lo, hi, ci_note = _hodges_lehmann_two(x, y, level)
    both = np.concatenate([x, y])
    ranks = scipy.stats.rankdata(both)
    u = float(np.sum(ranks[:nx]) - nx * (nx + 1) / 2.0)
    if np.all(both == both[0]):
        return Test(name, u, NAN, nx + ny, alternative, est, (lo, hi),
                    _join(note, f"all {nx + ny} values are tied", ci_note), "")
    exact = method == "exact" or (method == "auto" and nx + ny <= MANN_WHITNEY_EXACT_MAX_N)
    if exact:
        doubled = _doubled(ranks)
        pmf = _rank_sum_null(tuple(sorted(doubled.tolist())), nx)
        p, used = float(_exact_p(pmf, int(doubled[:nx].sum()), alternative)), "exact"
    else:
        n = nx + ny
        se = math.sqrt(nx * ny / 12.0 * ((n + 1) - _tie_term(both) / (n * (n - 1))))
        diff = u - nx * ny / 2.0
        if continuity:
            diff = _continuity(diff, alternative)
        p, used = float(_normal_p(diff / se, alternative)), "normal approximation"
    return Test(name, u, p, nx + ny, alternative, est, (lo, hi), _join(note, ci_note), used)


# --- Hodges-Lehmann estimates ---------------------------------------------------------------------
def _order_interval(sorted_values: np.ndarray, k: int) -> tuple[float, float]:
    m = sorted_values.size
    if k < 1 or k > m + 1 - k:
        return NAN, NAN
    return float(sorted_values[k - 1]), float(sorted_values[m - k])


def _critical_rank(cdf: np.ndarray | None, mean: float, sd: float, level: float) -> int:
    """The largest k with P(T <= k - 1) <= (1 - level) / 2 for the null cdf (exact), or its normal
    approximation ``floor(mean + 1/2 - z sd)`` (continuity-corrected; at 95 % the exact k or one
    below it, a slightly wider interval: signed rank n = 30, 50; rank sum 50 x 50, 20 x 80)."""
    tail = (1.0 - level) / 2.0
    if cdf is not None:
        return int(np.searchsorted(cdf, tail * (1 + 1e-12), side="right"))
    return int(math.floor(mean + 0.5 - scipy.special.ndtri(1.0 - tail) * sd))


def _hodges_lehmann_one(d: np.ndarray, level: float) -> tuple[float, float, float, str]:
    n = d.size
    if n == 0:
        return NAN, NAN, NAN, "no finite values"
    i, j = np.triu_indices(n)
    walsh = np.sort((d[i] + d[j]) / 2.0)
    if n <= WILCOXON_EXACT_MAX_N:
        cdf = np.cumsum(_signed_rank_pmf(tuple(range(1, n + 1))))
    else:
        cdf = None
    k = _critical_rank(cdf, n * (n + 1) / 4.0, math.sqrt(n * (n + 1) * (2 * n + 1) / 24.0), level)
    lo, hi = _order_interval(walsh, k)
    note = "" if np.isfinite(lo) else f"n = {n}: no {_pct(level)} Walsh-average interval"
    return float(np.median(walsh)), lo, hi, note


def _hodges_lehmann_two(x: np.ndarray, y: np.ndarray, level: float) -> tuple[float, float, float, str]:
    nx, ny = x.size, y.size
    if nx == 0 or ny == 0:
        return NAN, NAN, NAN, "an empty sample"
    diffs = np.sort((x[:, None] - y[None, :]).reshape(-1))
    if nx + ny <= MANN_WHITNEY_EXACT_MAX_N:
        # U of the untied null: the rank sum of n_x of the ranks 1..N less n_x(n_x+1)/2
        pmf = _rank_sum_null(tuple(range(1, nx + ny + 1)), nx)[nx * (nx + 1) // 2:]
        cdf = np.cumsum(pmf)
    else:
        cdf = None
    k = _critical_rank(cdf, nx * ny / 2.0, math.sqrt(nx * ny * (nx + ny + 1) / 12.0), level)
    lo, hi = _order_interval(diffs, k)
    note = "" if np.isfinite(lo) else f"n_x = {nx}, n_y = {ny}: no {_pct(level)} shift interval"
    return float(np.median(diffs)), lo, hi, note


def hodges_lehmann(x, y=None, level: float = 0.95) -> tuple[float, float, float]:
    """The Hodges-Lehmann estimate and its distribution-free interval: ``(estimate, lo, hi)``.

    One sample (``y`` None): the median of the Walsh averages ``(x_i + x_j) / 2, i <= j``, the
    interval their order statistics k and M + 1 - k (M = n(n+1)/2) at the signed-rank critical value
    (Hollander & Wolfe §3.2; exact null up to :data:`WILCOXON_EXACT_MAX_N`, continuity-corrected
    normal above). Paired data: pass ``x - y`` as one sample. Two samples: the median of every
    ``x_i - y_j``, Moses' interval at the rank-sum critical value (§4.3). Intervals use the untied
    null distribution (the usual convention; with ties the coverage is approximate). Non-finite
    values are dropped; NaN where no interval exists at ``level`` (one sample: n < 6 at 95 %)."""
    level = _check_level(level)
    x, _ = _finite("x", x)
    if y is None:
        return _hodges_lehmann_one(x, level)[:3]
    y, _ = _finite("y", y)
    return _hodges_lehmann_two(x, y, level)[:3]


# --- rank correlation -----------------------------------------------------------------------------
def average_ranks(v) -> np.ndarray:
    """1-based ranks of ``v``, tied values sharing their mean rank (``scipy.stats.rankdata``)."""
    return scipy.stats.rankdata(np.asarray(v, np.float64))


def spearman(x, y) -> float:
    """Spearman's rank correlation of ``x`` and ``y`` (ties share their mean rank; 0 where either is constant,
    where scipy gives NaN)."""
    rx = average_ranks(x) - (len(x) + 1) / 2
    ry = average_ranks(y) - (len(y) + 1) / 2
    den = float(np.sqrt(np.sum(rx * rx) * np.sum(ry * ry)))
    return float(np.sum(rx * ry) / den) if den > 0 else 0.0


# --- equivalence and non-inferiority --------------------------------------------------------------
def _check_test(test: str, y) -> str:
    if test not in ("wilcoxon", "mann_whitney"):
        raise ValueError(f"test must be 'wilcoxon' or 'mann_whitney', got {test!r}")
    if test == "mann_whitney" and y is None:
        raise ValueError("test='mann_whitney' compares two samples: pass y")
    return test


def _one_sided_at(x, y, test: str, shift: float, alternative: str, level: float) -> Test:
    """The one-sided test that the location (of x - y, or the shift of x against y) exceeds or
    falls below ``shift``."""
    if test == "wilcoxon":
        return wilcoxon(x, y, mu=shift, alternative=alternative, level=level)
    return mann_whitney(_vector("x", x) - shift, y, alternative=alternative, level=level)


def _hl_interval(x, y, test: str, level: float) -> tuple[float, tuple[float, float]]:
    if test == "wilcoxon" and y is not None:
        x, y = _vector("x", x), _vector("y", y)
        est, lo, hi = hodges_lehmann(x - y, None, level)
    else:
        est, lo, hi = hodges_lehmann(x, y if test == "mann_whitney" else None, level)
    return est, (lo, hi)


def _check_margin(margin) -> float:
    margin = float(margin)
    if not math.isfinite(margin) or margin < 0:
        raise ValueError(f"margin must be a finite number >= 0, got {margin}")
    return margin


def equivalence(x, y=None, *, margin: float, level: float = 0.95, test: str = "wilcoxon") -> Test:
    """Two one-sided tests (TOST, Schuirmann 1987) that the location lies within ``(-margin,
    +margin)``: the location of ``x - y`` (paired) or ``x`` (one sample) with ``test="wilcoxon"``,
    the shift of ``x`` against ``y`` with ``test="mann_whitney"``; H0 ``location <= -margin`` against
    "greater" and H0 ``location >= +margin`` against "less" (the data shifted by the margin),
    ``p`` the larger of the two (equivalence at alpha = 1 - level when p < alpha). ``estimate`` and
    ``ci``: the Hodges-Lehmann estimate and its ``1 - 2 alpha`` interval (90 % at level 0.95), the
    interval that lies inside the margins exactly when the TOST rejects (up to the tests'
    discreteness). ``note`` gives both one-sided p."""
    level, test, margin = _check_level(level), _check_test(test, y), _check_margin(margin)
    if margin == 0:
        raise ValueError("equivalence needs a margin > 0")
    low = _one_sided_at(x, y, test, -margin, "greater", level)
    high = _one_sided_at(x, y, test, margin, "less", level)
    worse = low if (np.isnan(low.p) or (not np.isnan(high.p) and low.p >= high.p)) else high  # a NaN side decides
    p = NAN if not (np.isfinite(low.p) and np.isfinite(high.p)) else max(low.p, high.p)
    est, ci = _hl_interval(x, y, test, 1.0 - 2.0 * (1.0 - level))
    note = _join(f"p(> -{margin:g}) = {low.p:.3g}, p(< +{margin:g}) = {high.p:.3g}", low.note, high.note)
    return Test(f"TOST equivalence ({low.name}, margin {margin:g})", worse.statistic, p, worse.n, "two-sided",
                est, ci, note, worse.method)


def noninferiority(x, y=None, *, margin: float, alternative: str = "greater", level: float = 0.95,
                   test: str = "wilcoxon") -> Test:
    """One-sided test against the margin: ``alternative="greater"`` tests H0 ``location <= -margin``
    (x not worse than y by more than ``margin``, larger is better), ``"less"`` H0 ``location >=
    +margin`` (smaller is better). Location and tests as :func:`equivalence`; ``margin = 0`` is the
    plain one-sided superiority test. ``estimate`` and ``ci``: Hodges-Lehmann with the ``1 - 2 alpha``
    interval (its relevant bound is the one-sided ``1 - alpha`` bound)."""
    level, test, margin = _check_level(level), _check_test(test, y), _check_margin(margin)
    if alternative not in ("greater", "less"):
        raise ValueError(f"noninferiority is one-sided: alternative 'greater' or 'less', got {alternative!r}")
    shift = -margin if alternative == "greater" else margin
    one = _one_sided_at(x, y, test, shift, alternative, level)
    est, ci = _hl_interval(x, y, test, 1.0 - 2.0 * (1.0 - level))
    return Test(f"non-inferiority ({one.name}, margin {margin:g})", one.statistic, one.p, one.n, alternative,
                est, ci, one.note, one.method)


# --- binomial tests -------------------------------------------------------------------------------
def binomial(k: int, n: int, p0: float = 0.5, alternative: str = "two-sided", level: float = 0.95) -> Test:
    """Exact binomial test of ``k`` successes in ``n`` trials against the share ``p0``
    (``"greater"``: the share exceeds p0). Two-sided: the probability of every outcome no more
    likely than k (relative tolerance 1e-7), scipy.stats.binomtest's convention. ``estimate`` k/n,
    ``ci`` the Clopper-Pearson interval at ``level``. NaN (with a note) for n = 0."""
    alternative, level = _check_alternative(alternative), _check_level(level)
    if int(k) != k or int(n) != n or not 0 <= k <= n:
        raise ValueError(f"binomial needs integers 0 <= k <= n, got k = {k}, n = {n}")
    k, n, p0 = int(k), int(n), float(p0)
    if not 0.0 <= p0 <= 1.0:
        raise ValueError(f"p0 must lie in [0, 1], got {p0}")
    name = "exact binomial"
    if n == 0:
        return Test(name, float(k), NAN, 0, alternative, NAN, (NAN, NAN), "n = 0 trials", "")
    dist = scipy.stats.binom(n, p0)
    if alternative == "less":
        p = float(dist.cdf(k))
    elif alternative == "greater":
        p = float(dist.sf(k - 1))
    elif k == p0 * n:
        p = 1.0
    else:
        outcomes = np.arange(n + 1)
        unlikely = dist.pmf(outcomes) <= dist.pmf(k) * (1 + 1e-7)
        if k < p0 * n:
            other = outcomes[(outcomes >= math.ceil(p0 * n)) & unlikely]
            p = float(dist.cdf(k) + (dist.sf(other.min() - 1) if other.size else 0.0))
        else:
            other = outcomes[(outcomes <= math.floor(p0 * n)) & unlikely]
            p = float((dist.cdf(other.max()) if other.size else 0.0) + dist.sf(k - 1))
        p = min(1.0, p)
    tail = (1.0 - level) / 2.0
    lo = 0.0 if k == 0 else float(scipy.stats.beta.ppf(tail, k, n - k + 1))
    hi = 1.0 if k == n else float(scipy.stats.beta.ppf(1.0 - tail, k + 1, n - k))
    return Test(name, float(k), p, n, alternative, k / n, (lo, hi), "", "exact")


def sign_test(x, y=None, *, mu: float = 0.0, alternative: str = "two-sided", level: float = 0.95) -> Test:
    """Sign test of ``x - y`` (or ``x``) against ``mu``: the count of positive differences among the
    nonzero ones against binomial(n, 1/2) (:func:`binomial`; zeros dropped, non-finite dropped with a
    note). ``estimate``: the median of the differences (not shifted by mu), ``ci`` :func:`median_ci`."""
    alternative, level = _check_alternative(alternative), _check_level(level)
    d, note = _differences(x, y)
    estimate = float(np.median(d)) if d.size else NAN
    ci = median_ci(d, level) if d.size else (NAN, NAN)
    s = d - float(mu)
    n, k = int(np.count_nonzero(s)), int(np.count_nonzero(s > 0))
    if n == 0:
        why = "no finite values" if d.size == 0 else f"all {d.size} differences equal mu = {mu:g}"
        return Test("sign test", NAN, NAN, 0, alternative, estimate, ci, _join(note, why), "")
    b = binomial(k, n, 0.5, alternative, level)
    zeros = d.size - n
    return Test("sign test", float(k), b.p, n, alternative, estimate, ci,
                _join(note, f"{zeros} zero differences dropped" if zeros else "",
                      median_ci_reason(d.size, level) or ""),
                "exact")


def fisher_exact(table, alternative: str = "two-sided", level: float = 0.95) -> Test:
    """Fisher's exact test of a 2 x 2 table ``[[a, b], [c, d]]`` (rows: the two groups, columns:
    with / without the property): the count ``a`` against the hypergeometric distribution given the
    margins (``"greater"``: the first row's share is larger). Two-sided: the probability of every
    table no more likely than the observed one (relative tolerance 1e-14), scipy.stats.fisher_exact's
    convention. ``estimate`` and ``ci``: the conditional maximum-likelihood odds ratio and its exact
    interval (``scipy.stats.contingency.odds_ratio``). NaN (with a note) when a margin is 0."""
    alternative, level = _check_alternative(alternative), _check_level(level)
    c = np.asarray(table)
    if c.shape != (2, 2) or np.any(c < 0) or np.any(c != np.round(c)):
        raise ValueError(f"fisher_exact needs a 2 x 2 table of counts >= 0, got {c.tolist()}")
    c = c.astype(np.int64)
    name = "Fisher exact"
    if 0 in c.sum(axis=0) or 0 in c.sum(axis=1):
        return Test(name, float(c[0, 0]), NAN, int(c.sum()), alternative, NAN, (NAN, NAN),
                    f"a margin of the table {c.tolist()} is 0", "")
    n1, n2, n = int(c[0].sum()), int(c[1].sum()), int(c[:, 0].sum())
    dist = scipy.stats.hypergeom(n1 + n2, n1, n)
    k = int(c[0, 0])
    if alternative == "less":
        p = float(dist.cdf(k))
    elif alternative == "greater":
        p = float(dist.sf(k - 1))
    else:
        lo_k, hi_k = max(0, n - n2), min(n, n1)
        outcomes = np.arange(lo_k, hi_k + 1)
        pmf = dist.pmf(outcomes)
        mode = int(outcomes[np.argmax(pmf)])
        observed = dist.pmf(k)
        unlikely = pmf <= observed * (1 + 1e-14)
        if abs(observed - pmf.max()) <= 1e-14 * pmf.max():
            p = 1.0
        elif k < mode:
            other = outcomes[(outcomes > mode) & unlikely]
            p = float(dist.cdf(k) + (dist.sf(other.min() - 1) if other.size else 0.0))
        else:
            other = outcomes[(outcomes < mode) & unlikely]
            p = float(dist.sf(k - 1) + (dist.cdf(other.max()) if other.size else 0.0))
        p = min(1.0, p)
    odds = scipy.stats.contingency.odds_ratio(c, kind="conditional")
    ci = odds.confidence_interval(level)
    return Test(name, float(k), p, int(c.sum()), alternative, float(odds.statistic), (float(ci.low), float(ci.high)),
                "", "exact")


# --- multiple comparisons -------------------------------------------------------------------------
def holm(pvalues: dict) -> dict:
    """Holm's step-down adjustment (Holm 1979) of ``{name: p}``: the i-th smallest of the k finite
    p-values times (k - i), made monotone and capped at 1; NaN stays NaN and does not count in k.
    Equal p-values get equal adjusted values (whatever the order of the keys)."""
    finite = sorted((float(p), name) for name, p in pvalues.items() if np.isfinite(p))
    k, running, out = len(finite), 0.0, {}
    for i, (p, name) in enumerate(finite):
        running = max(running, min(1.0, (k - i) * p))
        out[name] = running
    return {name: out.get(name, NAN) for name in pvalues}


# --- power and planning ---------------------------------------------------------------------------
def _check_power_args(test: str, alternative: str, alpha: float) -> None:
    if test not in ("wilcoxon", "mann_whitney"):
        raise ValueError(f"test must be 'wilcoxon' or 'mann_whitney', got {test!r}")
    _check_alternative(alternative)
    if not 0.0 < alpha < 1.0:
        raise ValueError(f"alpha must lie in (0, 1), got {alpha}")


def _simulated_p(test: str, n: int, n_y: int, effect: float, alternative: str, sims: int, seed: int) -> np.ndarray:
    """The p of :func:`wilcoxon` (one sample of ``n`` normal differences with mean ``effect``) or
    :func:`mann_whitney` (``n`` normal values shifted by ``effect`` against ``n_y``) for ``sims``
    seeded draws at once; continuous data: no ties, no zeros (probability 0)."""
    rng = np.random.default_rng(seed)
    if test == "wilcoxon":
        d = rng.standard_normal((sims, n)) + effect
        ranks = np.argsort(np.argsort(np.abs(d), axis=1), axis=1) + 1
        w_plus = np.sum(np.where(d > 0, ranks, 0), axis=1)
        if n <= WILCOXON_EXACT_MAX_N:
            return _exact_p(_signed_rank_pmf(tuple(range(2, 2 * n + 1, 2))), 2 * w_plus, alternative)
        se = math.sqrt(n * (n + 1) * (2 * n + 1) / 24.0)
        return _normal_p((w_plus - n * (n + 1) / 4.0) / se, alternative)
    a = rng.standard_normal((sims, n)) + effect
    b = rng.standard_normal((sims, n_y))
    ranks = np.argsort(np.argsort(np.concatenate([a, b], axis=1), axis=1), axis=1) + 1
    r_x = np.sum(ranks[:, :n], axis=1)
    if n + n_y <= MANN_WHITNEY_EXACT_MAX_N:
        return _exact_p(_rank_sum_null(tuple(range(2, 2 * (n + n_y) + 1, 2)), n), 2 * r_x, alternative)
    u = r_x - n * (n + 1) / 2.0
    se = math.sqrt(n * n_y * (n + n_y + 1) / 12.0)
    return _normal_p((u - n * n_y / 2.0) / se, alternative)


def power(test: str, n: int, effect: float, *, alpha: float = 0.05, alternative: str = "two-sided",
          n_y: int | None = None, sims: int = 2000, seed: int = 0) -> float:
    """The power of :func:`wilcoxon` (``n`` paired differences, or one sample) or
    :func:`mann_whitney` (``n`` against ``n_y`` values, default ``n_y = n``) at level ``alpha``
    against a shift of ``effect`` standard deviations of normal data (``"greater"``: the shift is
    positive): the share of ``sims`` seeded Monte Carlo draws with ``p < alpha``. Deterministic;
    the same seed's draws for every effect, so the power grows with the effect (two samples: ``x``
    drawn first, then ``y``)."""
    return _power(test, n, effect, alpha, alternative, n_y, sims, seed)


def _power(test, n, effect, alpha, alternative, n_y, sims, seed) -> float:
    _check_power_args(test, alternative, alpha)
    n = int(n)
    n_y = n if n_y is None else int(n_y)
    if n < 1 or n_y < 1:
        raise ValueError(f"power needs n >= 1 (and n_y >= 1), got n = {n}, n_y = {n_y}")
    p = _simulated_p(test, n, n_y, float(effect), alternative, int(sims), int(seed))
    return float(np.mean(p < alpha))


def seeds_for_power(test: str, effect: float, power: float = 0.8, alpha: float = 0.05,
                    alternative: str = "two-sided", max_n: int = 500, *, sims: int = 2000, seed: int = 0) -> int:
    """The smallest n (per arm for "mann_whitney") whose :func:`power` at ``effect`` reaches
    ``power``, by bisection over n in [1, max_n] (the returned n reaches it, n - 1 does not; the
    Monte Carlo power is not strictly monotone in n, so this is a boundary of the same seeded
    estimate). Raises ValueError when even ``max_n`` falls short."""
    target = float(power)
    if not 0.0 < target < 1.0:
        raise ValueError(f"power must lie in (0, 1), got {target}")

    def power_at(n: int) -> float:
        return _power(test, n, effect, alpha, alternative, None, sims, seed)

    if power_at(max_n) < target:
        raise ValueError(f"{test} at effect {effect:g} SD does not reach power {target:g} with max_n = {max_n}")
    lo, hi = 1, int(max_n)
    if power_at(lo) >= target:
        return lo
    while hi - lo > 1:  # power(lo) < target <= power(hi)
        mid = (lo + hi) // 2
        if power_at(mid) >= target:
            hi = mid
        else:
            lo = mid
    return hi


def equivalence_power(n: int, effect: float, *, alpha: float = 0.05, sims: int = 2000, seed: int = 0) -> float:
    """A lower bound on the power of :func:`equivalence` (paired or one sample, Wilcoxon) at ``n`` when the true
    location is 0 and the margin is ``effect`` standard deviations of normal data: ``max(0, 2 P - 1)``, P the
    one-sided :func:`power` at ``effect`` (the TOST rejects when both one-sided tests do; each misses with
    probability ``1 - P``, so both reject with probability at least ``1 - 2 (1 - P)``)."""
    one = _power("wilcoxon", n, effect, alpha, "greater", None, sims, seed)
    return max(0.0, 2.0 * one - 1.0)


def detectable_effect(test: str, n: int, power: float = 0.8, alpha: float = 0.05, alternative: str = "two-sided",
                      *, n_y: int | None = None, sims: int = 2000, seed: int = 0, tol: float = 0.005,
                      method: str = "simulation") -> float:
    """The smallest shift in standard deviations of normal data that the test detects with
    ``power`` at ``n`` (per arm for "mann_whitney"). ``method="simulation"``: bisection on
    :func:`power` (seeded, monotone in the effect) to ``tol``; ``"asymptotic"``: the t test's normal
    formula divided by sqrt(3 / pi), the rank tests' asymptotic relative efficiency 0.955 against it
    (two samples ``(z_{1-a} + z_power) sqrt(1/n + 1/n_y)``, one sample ``(z_{1-a} + z_power) /
    sqrt(n)``, a = alpha / 2 two-sided). NaN when
    even 20 SD is not detected (n too small for any p below alpha)."""
    _check_power_args(test, alternative, alpha)
    target = float(power)
    if not 0.0 < target < 1.0:
        raise ValueError(f"power must lie in (0, 1), got {target}")
    n_y = n if n_y is None else int(n_y)
    if method == "asymptotic":
        a = alpha / 2.0 if alternative == "two-sided" else alpha
        z = scipy.special.ndtri(1.0 - a) + scipy.special.ndtri(target)
        scale = math.sqrt(1.0 / n + 1.0 / n_y) if test == "mann_whitney" else 1.0 / math.sqrt(n)
        return float(z * scale / math.sqrt(3.0 / math.pi))
    if method != "simulation":
        raise ValueError(f"method must be 'simulation' or 'asymptotic', got {method!r}")
    sign = -1.0 if alternative == "less" else 1.0

    def reaches(effect: float) -> bool:
        return _power(test, n, sign * effect, alpha, alternative, n_y, sims, seed) >= target

    lo, hi = 0.0, 20.0
    if not reaches(hi):
        return NAN
    while hi - lo > tol:
        mid = (lo + hi) / 2.0
        lo, hi = (lo, mid) if reaches(mid) else (mid, hi)
    return float(hi)


# --- ties are ties --------------------------------------------------------------------------------
def _check_best(best: str, tol: float) -> float:
    if best not in ("max", "min"):
        raise ValueError(f"best must be 'max' or 'min', got {best!r}")
    if not tol >= 0:
        raise ValueError(f"tol must be >= 0, got {tol}")
    return 1.0 if best == "max" else -1.0


def ties(values: dict, *, best: str = "max", tol: float = 0.0) -> list[str]:
    """Every key whose value is within ``tol`` of the best (``best="max"`` or ``"min"``), in the
    dict's order: ties are ties (rule 5), a winner is never picked by order. NaN values never win
    (an empty list when all are NaN); -inf is a valid, lowest value."""
    sign = _check_best(best, tol)
    scored = {k: sign * float(v) for k, v in values.items() if not math.isnan(float(v))}
    if not scored:
        return []
    top = max(scored.values())
    return [k for k, v in scored.items() if v >= top - tol]


def rank_groups(values: dict, *, best: str = "max", tol: float = 0.0) -> list[list[str]]:
    """The keys grouped by tied value, best group first: a group holds the keys within ``tol`` of
    its best member (keys in the dict's order inside a group); NaN values form a last group."""
    sign = _check_best(best, tol)
    scored = {k: sign * float(v) for k, v in values.items() if not math.isnan(float(v))}
    order = sorted(set(scored.values()), reverse=True)
    groups: list[list[str]] = []
    while order:
        top = order[0]
        members = [k for k, v in scored.items() if top - tol <= v <= top]
        groups.append(members)
        order = [v for v in order if v < top - tol]
    nan = [k for k in values if k not in scored]
    return groups + ([nan] if nan else [])
