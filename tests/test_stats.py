"""mjxgait.study.stats against scipy, brute-force enumeration and hand cases (fast tier: numpy and
scipy only, no JAX compile)."""

import itertools
import math

import numpy as np
import pytest
import scipy.stats

from mjxgait.study import stats

ALTS = ("two-sided", "greater", "less")


def _brute_signed_rank(d, alternative):
    """p of W+ over all 2^n sign flips of the nonzero |d| (mid-ranks), scipy.permutation_test's convention."""
    d = np.asarray(d, float)
    d = d[d != 0]
    ranks = scipy.stats.rankdata(np.abs(d))
    obs = ranks[d > 0].sum()
    null = np.array(list(itertools.product((0, 1), repeat=d.size))) @ ranks
    ge, le = np.mean(null >= obs - 1e-9), np.mean(null <= obs + 1e-9)
    return {"greater": ge, "less": le, "two-sided": min(1.0, 2 * min(ge, le))}[alternative]


def _brute_rank_sum(x, y, alternative):
    """p of the rank sum of x over every way to pick len(x) of the pooled values (mid-ranks)."""
    both = np.concatenate([x, y]).astype(float)
    ranks = scipy.stats.rankdata(both)
    obs = ranks[: len(x)].sum()
    null = np.array([ranks[list(c)].sum() for c in itertools.combinations(range(both.size), len(x))])
    ge, le = np.mean(null >= obs - 1e-9), np.mean(null <= obs + 1e-9)
    return {"greater": ge, "less": le, "two-sided": min(1.0, 2 * min(ge, le))}[alternative]


# --- the signed-rank test -------------------------------------------------------------------------
@pytest.mark.parametrize("n", [6, 13, 25, 50, 51, 120])
@pytest.mark.parametrize("alternative", ALTS)
def test_wilcoxon_equals_scipy_default_without_ties(n, alternative):
    rng = np.random.default_rng(n)
    x, y = rng.standard_normal(n) + 0.3, rng.standard_normal(n)
    ours = stats.wilcoxon(x, y, alternative=alternative)
    ref = scipy.stats.wilcoxon(x, y, alternative=alternative)
    assert ours.p == pytest.approx(ref.pvalue, rel=1e-12, abs=1e-15)
    assert ours.method == ("exact" if n <= 50 else "normal approximation")
    assert ours.n == n and ours.estimate == np.median(x - y)
    assert ours.ci == stats.median_ci(x - y)
    one = stats.wilcoxon(x, mu=0.2, alternative=alternative)
    assert one.p == pytest.approx(scipy.stats.wilcoxon(x - 0.2, alternative=alternative).pvalue, rel=1e-12, abs=1e-15)
    assert one.estimate == np.median(x)


@pytest.mark.parametrize("alternative", ALTS)
def test_wilcoxon_with_ties_and_zeros_above_50_equals_scipy_default(alternative):
    # what the rong2009 verdicts use: scipy's default above 50 is the tie-corrected normal approximation
    rng = np.random.default_rng(7)
    for n in (60, 100):
        d = np.round(rng.standard_normal(n) + 0.2, 1)  # ties and zeros
        assert np.any(d == 0) and np.unique(np.abs(d)).size < n
        ours = stats.wilcoxon(d, alternative=alternative)
        assert ours.p == pytest.approx(scipy.stats.wilcoxon(d, alternative=alternative).pvalue, rel=1e-12)
        assert ours.n == np.count_nonzero(d) and "zero differences dropped" in ours.note
    # a continuity correction is scipy's correction=True
    d = np.round(rng.standard_normal(80), 1)
    assert stats.wilcoxon(d, alternative=alternative, continuity=True).p == pytest.approx(
        scipy.stats.wilcoxon(d, alternative=alternative, correction=True).pvalue, rel=1e-12)


HAND_SIGNED = [
    [1, -1, 2, 2, -2, 3, 0, 0, 4, -4, 4, 5],
    [0.5, 0.5, 0.5, -0.5, 1.5, 1.5, 2.0],
    [3, 3, 3, 3, 3, -3],
    [-2, -2, 1, 1, 1, 0, 7, -7, 9, 9],
]


@pytest.mark.parametrize("d", HAND_SIGNED)
@pytest.mark.parametrize("alternative", ALTS)
def test_wilcoxon_with_ties_and_zeros_equals_brute_force_enumeration(d, alternative):
    ours = stats.wilcoxon(np.asarray(d, float), alternative=alternative)
    assert ours.method == "exact"
    assert ours.p == pytest.approx(_brute_signed_rank(d, alternative), rel=1e-12)
    # scipy's default at n <= 13 with ties is the same full enumeration (permutation_test)
    assert ours.p == pytest.approx(scipy.stats.wilcoxon(d, alternative=alternative).pvalue, rel=1e-9)


def test_wilcoxon_exact_with_ties_differs_from_a_distribution_without_them():
    # the ties change the null distribution: this data's exact p is not the untied table's
    d = np.array([1, 1, 1, 1, 2, 2, 2, -3, 4, 4, 4, 4, 5, 5, 6, -6, 7, 7, 7, 8.0])
    ours = stats.wilcoxon(d, alternative="greater")
    untied = scipy.stats.wilcoxon(d, alternative="greater", method="exact").pvalue  # rounds W+, untied table
    assert ours.method == "exact" and ours.p != pytest.approx(untied, rel=1e-6)
    approx = stats.wilcoxon(d, alternative="greater", method="asymptotic")
    assert approx.p == pytest.approx(scipy.stats.wilcoxon(d, alternative="greater").pvalue, rel=1e-12)


def test_wilcoxon_degenerate_inputs_give_nan_with_a_note():
    zero = stats.wilcoxon(np.ones(12), np.ones(12))
    assert math.isnan(zero.p) and "all 12 differences are zero" in zero.note
    empty = stats.wilcoxon([])
    assert math.isnan(empty.p) and "no finite values" in empty.note
    nan_only = stats.wilcoxon([np.nan, np.inf])
    assert math.isnan(nan_only.p) and "2 non-finite differences dropped" in nan_only.note
    for n in (1, 2):
        t = stats.wilcoxon(np.arange(1.0, n + 1))
        assert t.p >= 0.5 and "smallest attainable p" in t.note
        assert all(math.isnan(c) for c in t.ci) and f"n = {n}: no 95 % interval below n = 6" in t.note
    with_nan = stats.wilcoxon([1.0, 2.0, np.nan, 3.0, -0.5, 4.0, 5.0, 6.0])
    clean = stats.wilcoxon([1.0, 2.0, 3.0, -0.5, 4.0, 5.0, 6.0])
    assert with_nan.p == clean.p and with_nan.n == 7 and "1 non-finite differences dropped" in with_nan.note


def test_bad_arguments_raise():
    with pytest.raises(ValueError, match="alternative"):
        stats.wilcoxon([1.0, 2.0], alternative="bigger")
    with pytest.raises(ValueError, match="level"):
        stats.wilcoxon([1.0, 2.0], level=1.5)
    with pytest.raises(ValueError, match="equal lengths"):
        stats.wilcoxon([1.0, 2.0], [1.0])
    with pytest.raises(ValueError, match="alternative"):
        stats.mann_whitney([1.0], [2.0], alternative="up")
    with pytest.raises(ValueError, match="level"):
        stats.median_ci([1.0, 2.0], level=0.0)
    with pytest.raises(ValueError):
        stats.binomial(5, 3)
    with pytest.raises(ValueError, match="margin"):
        stats.equivalence([1.0, 2.0], margin=0.0)
    with pytest.raises(ValueError, match="one-sided"):
        stats.noninferiority([1.0, 2.0], margin=1.0, alternative="two-sided")


# --- the rank-sum test ----------------------------------------------------------------------------
@pytest.mark.parametrize("sizes", [(5, 7), (8, 8), (9, 4), (20, 30), (50, 50)])
@pytest.mark.parametrize("alternative", ALTS)
def test_mann_whitney_exact_equals_scipy_exact(sizes, alternative):
    rng = np.random.default_rng(sum(sizes))
    x, y = rng.standard_normal(sizes[0]) + 0.4, rng.standard_normal(sizes[1])
    ours = stats.mann_whitney(x, y, alternative=alternative)
    ref = scipy.stats.mannwhitneyu(x, y, alternative=alternative, method="exact")
    assert ours.method == "exact" and ours.statistic == ref.statistic
    assert ours.p == pytest.approx(ref.pvalue, rel=1e-10, abs=1e-15)
    assert ours.estimate == np.median(np.subtract.outer(x, y))


@pytest.mark.parametrize("alternative", ALTS)
def test_mann_whitney_normal_approximation_equals_scipy_asymptotic(alternative):
    rng = np.random.default_rng(3)
    x, y = np.round(rng.standard_normal(60) + 0.3, 1), np.round(rng.standard_normal(70), 1)  # ties too
    ours = stats.mann_whitney(x, y, alternative=alternative)
    ref = scipy.stats.mannwhitneyu(x, y, alternative=alternative, method="asymptotic", use_continuity=False)
    assert ours.method == "normal approximation" and ours.p == pytest.approx(ref.pvalue, rel=1e-12)
    cont = stats.mann_whitney(x, y, alternative=alternative, continuity=True)
    assert cont.p == pytest.approx(scipy.stats.mannwhitneyu(x, y, alternative=alternative).pvalue, rel=1e-12)
    small = stats.mann_whitney(x[:9], y[:11], alternative=alternative, method="asymptotic")
    assert small.p == pytest.approx(scipy.stats.mannwhitneyu(
        x[:9], y[:11], alternative=alternative, method="asymptotic", use_continuity=False).pvalue, rel=1e-12)


HAND_TWO = [
    ([1, 2, 2, 3, 5], [2, 3, 3, 4, 4, 6]),
    ([0, 0, 1, 1, 1], [1, 1, 2]),
    ([7, 7, 7, 8, 9, 9, 10], [5, 7, 7, 9]),
]


@pytest.mark.parametrize("xy", HAND_TWO)
@pytest.mark.parametrize("alternative", ALTS)
def test_mann_whitney_with_ties_equals_brute_force_enumeration(xy, alternative):
    x, y = (np.asarray(v, float) for v in xy)
    ours = stats.mann_whitney(x, y, alternative=alternative)
    assert ours.method == "exact"
    assert ours.p == pytest.approx(_brute_rank_sum(x, y, alternative), rel=1e-12)


def test_mann_whitney_degenerate_inputs_give_nan_with_a_note():
    empty = stats.mann_whitney([], [1.0, 2.0])
    assert math.isnan(empty.p) and "empty sample" in empty.note
    tied = stats.mann_whitney([3.0, 3.0, 3.0], [3.0, 3.0])
    assert math.isnan(tied.p) and "all 5 values are tied" in tied.note
    dropped = stats.mann_whitney([1.0, np.nan, 2.0, 3.0], [0.0, -np.inf, 0.5])
    assert dropped.n == 5 and "1 non-finite values of x dropped" in dropped.note and "of y dropped" in dropped.note
    assert dropped.p == stats.mann_whitney([1.0, 2.0, 3.0], [0.0, 0.5]).p


# --- Hodges-Lehmann intervals invert the tests ----------------------------------------------------
def test_two_sample_interval_is_the_set_of_shifts_the_exact_test_keeps():
    rng = np.random.default_rng(11)
    x, y = rng.standard_normal(9) + 1.0, rng.standard_normal(12)
    est, lo, hi = stats.hodges_lehmann(x, y)
    assert est == np.median(np.subtract.outer(x, y)) and lo < est < hi
    assert stats.mann_whitney(x, y).ci == (lo, hi)
    eps = 1e-9
    for bound in (lo, hi):
        inside = bound + eps if bound == lo else bound - eps
        outside = bound - eps if bound == lo else bound + eps
        assert stats.mann_whitney(x - inside, y).p > 0.05
        assert stats.mann_whitney(x - outside, y).p <= 0.05


def test_one_sample_interval_is_the_set_of_locations_the_signed_rank_test_keeps():
    rng = np.random.default_rng(12)
    d = rng.standard_normal(15) + 0.5
    est, lo, hi = stats.hodges_lehmann(d)
    i, j = np.triu_indices(d.size)
    assert est == np.median((d[i] + d[j]) / 2)
    eps = 1e-9
    assert stats.wilcoxon(d, mu=lo + eps).p > 0.05 and stats.wilcoxon(d, mu=lo - eps).p <= 0.05
    assert stats.wilcoxon(d, mu=hi - eps).p > 0.05 and stats.wilcoxon(d, mu=hi + eps).p <= 0.05
    assert all(math.isnan(v) for v in stats.hodges_lehmann(d[:5])[1:])  # no 95 % interval below n = 6
    walsh6 = (d[:6][:, None] + d[:6]) / 2
    assert stats.hodges_lehmann(d[:6])[1:] == (walsh6.min(), walsh6.max())  # n = 6: the extreme Walsh averages


# --- equivalence ----------------------------------------------------------------------------------
def test_tost_finds_clear_equivalence_and_rejects_a_clear_difference():
    rng = np.random.default_rng(5)
    same = rng.standard_normal(30) * 0.1
    eq = stats.equivalence(same, margin=0.5)
    assert eq.p < 0.01 and -0.5 < eq.ci[0] < eq.ci[1] < 0.5
    lo_p, hi_p = (stats.wilcoxon(same, mu=-0.5, alternative="greater").p,
                  stats.wilcoxon(same, mu=0.5, alternative="less").p)
    assert eq.p == max(lo_p, hi_p)
    far = stats.equivalence(same + 2.0, margin=0.5)
    assert far.p > 0.5 and far.ci[0] > 0.5
    x, y = rng.standard_normal(25), rng.standard_normal(25)
    assert stats.equivalence(x, y, margin=2.0, test="mann_whitney").p < 0.01
    assert stats.equivalence(x + 3.0, y, margin=0.5, test="mann_whitney").p > 0.5
    assert stats.equivalence(same, same * 0, margin=0.5).p == eq.p  # paired: x - y
    # the interval is the 90 % one at level 0.95
    assert eq.ci == stats.hodges_lehmann(same, level=0.90)[1:]
    dropped = stats.equivalence(np.r_[same, np.nan], margin=0.5)
    assert dropped.p == eq.p and dropped.note.count("1 non-finite differences dropped") == 1


def test_noninferiority_is_one_sided_against_the_margin():
    rng = np.random.default_rng(6)
    d = rng.standard_normal(20) * 0.2 - 0.1  # a little worse, well within a margin of 1
    assert stats.noninferiority(d, margin=1.0).p < 0.001
    assert stats.noninferiority(d, margin=1.0).p == stats.wilcoxon(d, mu=-1.0, alternative="greater").p
    assert stats.noninferiority(d - 2.0, margin=1.0).p > 0.99
    less = stats.noninferiority(d, margin=1.0, alternative="less")
    assert less.p == stats.wilcoxon(d, mu=1.0, alternative="less").p


# --- binomial, sign test, Holm --------------------------------------------------------------------
def test_binomial_equals_scipy_binomtest():
    for n in (1, 7, 20, 84):
        for k in sorted({0, 1, n // 3, n // 2, n - 1, n}):
            for p0 in (0.5, 0.3, 0.84):
                for alt in ALTS:
                    ours = stats.binomial(k, n, p0, alt)
                    ref = scipy.stats.binomtest(k, n, p0, alternative=alt)
                    assert ours.p == pytest.approx(ref.pvalue, rel=1e-12, abs=1e-300), (k, n, p0, alt)
                ci = scipy.stats.binomtest(k, n, p0).proportion_ci(0.95)  # Clopper-Pearson, two-sided
                assert stats.binomial(k, n, p0).ci == pytest.approx((ci.low, ci.high), rel=1e-9, abs=1e-12)
    assert math.isnan(stats.binomial(0, 0).p)


def test_fisher_exact_equals_scipy():
    tables = [[[7, 3], [2, 8]], [[0, 10], [4, 6]], [[12, 8], [9, 11]], [[1, 0], [0, 1]], [[3, 17], [15, 5]],
              [[20, 0], [3, 17]], [[5, 5], [5, 5]]]
    for t in tables:
        for alt in ALTS:
            ref = scipy.stats.fisher_exact(t, alt).pvalue
            assert stats.fisher_exact(t, alt).p == pytest.approx(ref, rel=1e-12), (t, alt)
    assert math.isnan(stats.fisher_exact([[0, 0], [3, 4]]).p)
    with pytest.raises(ValueError):
        stats.fisher_exact([[1, 2, 3], [4, 5, 6]])


def test_sign_test_counts_positive_nonzero_differences():
    d = [1.0, 2.0, 0.0, -1.0, 3.0, 4.0, 0.0, 5.0]
    t = stats.sign_test(d, alternative="greater")
    assert t.n == 6 and t.statistic == 5
    assert t.p == pytest.approx(scipy.stats.binomtest(5, 6, 0.5, alternative="greater").pvalue, rel=1e-12)
    assert math.isnan(stats.sign_test([0.0, 0.0]).p)


def test_holm_matches_the_step_down_rule_and_keeps_nan():
    adj = stats.holm({"a": 0.01, "b": 0.04, "c": 0.03, "d": float("nan")})
    assert adj["a"] == pytest.approx(0.03) and adj["c"] == pytest.approx(0.06) and adj["b"] == pytest.approx(0.06)
    assert math.isnan(adj["d"]) and list(adj) == ["a", "b", "c", "d"]
    tied = stats.holm({"x": 0.02, "y": 0.02})
    assert tied["x"] == tied["y"] == pytest.approx(0.04)
    assert stats.holm({"big": 0.9, "bigger": 0.8})["big"] == 1.0


# --- the median's intervals -----------------------------------------------------------------------
def _old_median_ci(values, level=0.95):  # mjxgait/studies.py's median_ci, as it was moved
    x = np.sort(np.asarray(values, dtype=np.float64).reshape(-1))
    n = x.shape[0]
    cdf = np.cumsum([math.comb(n, i) for i in range(n + 1)]) / 2.0**n
    j = int(np.searchsorted(cdf, (1.0 - level) / 2.0, side="right"))
    k = n + 1 - j
    if j < 1 or j >= k:
        return float("nan"), float("nan")
    return float(x[j - 1]), float(x[k - 1])


def test_median_ci_is_the_order_statistic_interval_it_was():
    rng = np.random.default_rng(0)
    for n in range(0, 120, 7):
        v = rng.standard_normal(n)
        for level in (0.9, 0.95, 0.99):
            assert np.array_equal(stats.median_ci(v, level), _old_median_ci(v, level), equal_nan=True)
    assert stats.median_ci(np.arange(100.0)) == (39.0, 60.0)  # the 40th and 61st values
    assert stats.median_ci(np.arange(6.0), level=1 - 2 / 64) == (0.0, 5.0)  # coverage exactly the level
    assert stats.median_ci_reason(3) == "n = 3: no 95 % interval below n = 6"
    assert stats.median_ci_reason(6) is None
    assert stats.median_ci_reason(7, 0.99) == "n = 7: no 99 % interval below n = 8"


def test_bootstrap_is_bit_identical_to_rong2009s():
    d = np.random.default_rng(4).standard_normal(100)
    for seed, resamples in ((0, 10_000), (2, 333), (0, 101)):  # the last two interpolate between unequal medians
        # rong2009.study.bootstrap_median_ci(d, n=resamples, seed=seed), as it reads
        idx = np.random.default_rng(seed).integers(0, len(d), size=(resamples, len(d)))
        lo, hi = np.percentile(np.median(d[idx], axis=1), [2.5, 97.5])
        assert stats.bootstrap_median_ci(d, resamples, seed=seed) == (float(np.median(d)), float(lo), float(hi))


# --- power ----------------------------------------------------------------------------------------
def test_power_grows_with_n_and_effect_and_is_alpha_at_no_effect():
    for test in ("wilcoxon", "mann_whitney"):
        by_n = [stats.power(test, n, 0.8, sims=1000) for n in (6, 10, 20, 40)]
        assert by_n == sorted(by_n) and by_n[-1] > 0.8 and by_n[0] < 0.5
        by_effect = [stats.power(test, 10, e, sims=1000) for e in (0.0, 0.3, 0.6, 1.2)]
        assert by_effect == sorted(by_effect) and by_effect[0] <= 0.05 + 0.02
    assert stats.power("wilcoxon", 5, 3.0) == 0.0  # n = 5: no two-sided p below 0.0625
    assert stats.power("wilcoxon", 5, 3.0, alternative="greater") > 0.9  # one-sided 1/32


def test_power_uses_the_modules_tests_on_hornby2005s_draws():
    # hornby2005's mwu_power draws x then y from one seeded generator; with scipy's exact test the
    # p-values are this module's, so the power is the same to the last simulation
    n, effect, sims = 10, 1.0, 400
    rng = np.random.default_rng(0)
    a, b = rng.standard_normal((sims, n)) + effect, rng.standard_normal((sims, n))
    ref = float(np.mean(scipy.stats.mannwhitneyu(a, b, alternative="greater", axis=1, method="exact").pvalue < 0.05))
    assert stats.power("mann_whitney", n, effect, alternative="greater", sims=sims) == ref


def test_seeds_for_power_is_the_boundary_of_power():
    for test, effect in (("wilcoxon", 0.8), ("mann_whitney", 1.0)):
        n = stats.seeds_for_power(test, effect, sims=1000)
        assert stats.power(test, n, effect, sims=1000) >= 0.8 > stats.power(test, n - 1, effect, sims=1000)
    with pytest.raises(ValueError, match="does not reach"):
        stats.seeds_for_power("wilcoxon", 0.01, max_n=20, sims=200)


def test_equivalence_power_is_a_lower_bound_of_the_tosts_power():
    n, effect = 10, 1.0
    one = stats.power("wilcoxon", n, effect, alternative="greater")
    assert stats.equivalence_power(n, effect) == pytest.approx(2 * one - 1)
    assert stats.equivalence_power(3, 0.2) == 0.0  # clipped: no negative power
    rng = np.random.default_rng(1)
    hits = np.mean([stats.equivalence(rng.standard_normal(n), margin=effect).p < 0.05 for _ in range(300)])
    assert stats.equivalence_power(n, effect) - 0.05 <= hits <= one + 0.05  # between the bound and one side's power
    assert stats.equivalence_power(20, effect) > stats.equivalence_power(n, effect)


def test_detectable_effect_is_where_power_reaches_the_target():
    e = stats.detectable_effect("mann_whitney", 10, sims=1000, tol=0.01)
    assert stats.power("mann_whitney", 10, e, sims=1000) >= 0.8 > stats.power("mann_whitney", 10, e - 0.01, sims=1000)
    # niehaus2007's detectable_effect(n): the asymptotic formula
    for n in (5, 10, 40):
        z = scipy.stats.norm.ppf(0.975) + scipy.stats.norm.ppf(0.8)
        want = z * math.sqrt(2.0 / n) / math.sqrt(3.0 / math.pi)
        assert stats.detectable_effect("mann_whitney", n, method="asymptotic") == pytest.approx(want, rel=1e-12)
    assert math.isnan(stats.detectable_effect("wilcoxon", 5, sims=200))  # n = 5 never reaches p < 0.05 two-sided


# --- ties are ties --------------------------------------------------------------------------------
def test_ties_returns_every_tied_key():
    v = {"ankle": 12.0, "knee": 10.0, "hip": 10.0, "none": float("nan")}
    assert stats.ties(v, best="min") == ["knee", "hip"]
    assert stats.ties(v, best="max") == ["ankle"]
    assert stats.ties(v, best="max", tol=2.0) == ["ankle", "knee", "hip"]
    assert stats.ties({"a": float("nan")}) == []
    assert stats.ties({"a": -np.inf, "b": -np.inf}) == ["a", "b"]
    assert stats.rank_groups(v, best="min") == [["knee", "hip"], ["ankle"], ["none"]]
    assert stats.rank_groups({"a": 1, "b": 3, "c": 3, "d": 2}) == [["b", "c"], ["d"], ["a"]]
    with pytest.raises(ValueError):
        stats.ties(v, best="first")
    with pytest.raises(ValueError):
        stats.rank_groups(v, tol=-1.0)
