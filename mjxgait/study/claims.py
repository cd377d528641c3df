"""Claims and verdicts (``../shared/STUDY_RULES.md`` rules 1-5, in the project's words).

A paper's study declares each claim before the run that decides it: what the paper says, the statistic
computed from the runs, the test, the claimed direction, the margin and, for the power statement, the
claimed (or smallest interesting) effect in standard deviations. :func:`judge` turns the data into a
:class:`Verdict`, the same way for every paper:

* **not testable** — a world check the claim requires failed or was not run (rule 1), or the runs
  cannot show the statistic (too few iterations, say): whatever the numbers;
* **holds** — the test is significant (p < alpha) in the claimed direction, beyond the margin;
* **fails** — significant the other way (beyond the margin against the claim), or for an
  equivalence / non-inferiority claim the confidence interval lies wholly outside what the claim allows;
* **inconclusive** — neither; the verdict states n and the power the design had at the claimed effect.

There is no "partly": a claim made of two parts is two claims.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from mjxgait.study import stats

__all__ = ["Claim", "TESTS", "VERDICTS", "Verdict", "judge", "markdown", "not_testable"]

VERDICTS = ("holds", "fails", "inconclusive", "not testable")
TESTS = ("wilcoxon", "mann_whitney", "binomial", "fisher", "equivalence", "noninferiority")
_POWER_TEST = {"wilcoxon": "wilcoxon", "mann_whitney": "mann_whitney", "noninferiority": "wilcoxon"}


@dataclasses.dataclass(frozen=True)
class Claim:
    """One claim of a paper (or of ours: ``source="ours"``), fixed before the run.

    Attributes:
      id: short name (``"1"``, ``"3a"``).
      paper_text: what the paper says, quoted or closely paraphrased.
      statistic: what is computed from the runs, in words (the data :func:`judge` gets).
      test: one of :data:`TESTS`: ``wilcoxon`` (paired differences x - y, or one sample x), ``mann_whitney``
        (two independent samples x, y), ``binomial`` (x successes of y trials against the rate
        ``margin``), ``fisher`` (x, y: whether each trial of two independent groups has the property; Fisher's
        exact test, the estimate the conditional odds ratio against 1; ``margin`` 0), ``equivalence`` (TOST
        within +-``margin``), ``noninferiority`` (x - y > -``margin``).
      alternative: the claimed direction, ``"greater"`` or ``"less"`` (``"two-sided"`` for equivalence).
      margin: the boundary the effect must pass in the claimed direction (the null value; 0 for "any
        difference"), the equivalence or non-inferiority margin, or the binomial rate.
      effect: the claimed effect in standard deviations of the data, for the power statement (None: the
        paper states none and we chose none); for ``equivalence`` the margin in standard deviations (the power
        at a true difference 0, :func:`mjxgait.study.stats.equivalence_power`).
      requires: the world checks (by name) the claim needs.
      alpha: the significance level.
      source: ``"paper"`` or ``"ours"`` (a claim the project added).
    """

    id: str
    paper_text: str
    statistic: str
    test: str = "wilcoxon"
    alternative: str = "greater"
    margin: float = 0.0
    effect: float | None = None
    requires: tuple[str, ...] = ()
    alpha: float = 0.05
    source: str = "paper"

    def __post_init__(self):
        if self.test not in TESTS:
            raise ValueError(f"claim {self.id}: test must be one of {TESTS}, got {self.test!r}")
        allowed = ("two-sided",) if self.test == "equivalence" else ("greater", "less")
        if self.alternative not in allowed:
            raise ValueError(f"claim {self.id}: alternative must be one of {allowed}, got {self.alternative!r}")
        if not 0.0 < self.alpha < 1.0:
            raise ValueError(f"claim {self.id}: alpha must be in (0, 1), got {self.alpha!r}")
        if self.test == "fisher" and self.margin != 0:
            raise ValueError(f"claim {self.id}: a fisher claim tests the odds ratio against 1; its margin must be 0, "
                             f"got {self.margin!r}")
        if self.test in ("equivalence", "noninferiority") and not self.margin > 0:
            raise ValueError(f"claim {self.id}: an {self.test} claim needs a margin > 0, got {self.margin!r}")


@dataclasses.dataclass(frozen=True)
class Verdict:
    """A claim's verdict with the numbers behind it: the estimate (median difference, shift or rate)
    and its confidence interval, the test's p, n, and the power at the claim's effect (NaN when the
    claim has none or the verdict is decided)."""

    claim: Claim
    verdict: str
    why: str
    n: int = 0
    estimate: float = math.nan
    ci: tuple[float, float] = (math.nan, math.nan)
    p: float = math.nan
    power: float = math.nan
    numbers: dict = dataclasses.field(default_factory=dict)

    @property
    def testable(self) -> bool:
        return self.verdict != "not testable"


def not_testable(claim: Claim, why: str, **numbers) -> Verdict:
    """The claim cannot be tested: ``why`` names the failed world check or what the runs lack."""
    return Verdict(claim, "not testable", why, numbers=numbers)


def _fmt(v: float, signed: bool = False) -> str:
    if not np.isfinite(v):
        return "n/a"
    return f"{v:+.3g}" if signed else f"{v:.3g}"


def _power(claim: Claim, n: int, n_y: int | None) -> float:
    if claim.effect is not None and claim.test == "equivalence" and n_y is None and n >= 2:
        return float(stats.equivalence_power(n, claim.effect, alpha=claim.alpha))  # effect: the margin in SD
    if claim.effect is None or claim.test not in _POWER_TEST or n < 2:
        return math.nan
    alt = "two-sided" if claim.test != "noninferiority" else "greater"
    return float(stats.power(_POWER_TEST[claim.test], n, claim.effect, alpha=claim.alpha, alternative=alt, n_y=n_y))


def judge(claim: Claim, x, y=None, *, checks: dict | None = None, **numbers) -> Verdict:
    """The verdict on ``claim`` from its data: ``x`` (and ``y``) as the claim's :attr:`Claim.test` reads
    them; ``checks`` the world checks by name (True: passed). ``numbers`` are kept with the verdict."""
    checks = checks or {}
    missing = [c for c in claim.requires if c not in checks]
    failed = [c for c in claim.requires if c in checks and not checks[c]]
    if failed or missing:
        why = "; ".join(([f"world check failed: {', '.join(failed)}"] if failed else [])
                        + ([f"world check not run: {', '.join(missing)}"] if missing else []))
        return not_testable(claim, why, **numbers)
    sign = -1.0 if claim.alternative == "less" else 1.0
    if claim.test == "binomial":
        k, n = int(x), int(y)
        t = stats.binomial(k, n, claim.margin, alternative="two-sided")
        est, ci, n_x, n_y = k / n if n else math.nan, t.ci, n, None
    elif claim.test in ("wilcoxon", "mann_whitney"):
        if claim.test == "wilcoxon":  # the median (paired) difference with its order-statistic interval
            d = np.asarray(x, np.float64) - (0.0 if y is None else np.asarray(y, np.float64))
            d = d[np.isfinite(d)]
            t = stats.wilcoxon(d, mu=claim.margin, alternative="two-sided")
            est, ci, n_x, n_y = (float(np.median(d)) if d.size else math.nan), stats.median_ci(d), d.size, None
        else:  # the Hodges-Lehmann shift x - y with its interval
            t = stats.mann_whitney(np.asarray(x, np.float64) - claim.margin, y, alternative="two-sided")
            n_x, n_y = int(np.size(x)), int(np.size(y))
            est, ci = t.estimate + claim.margin, tuple(c + claim.margin for c in t.ci)
    elif claim.test == "fisher":  # the odds ratio of having the property, x's group against y's
        a, b = np.asarray(x, bool).ravel(), np.asarray(y, bool).ravel()
        t = stats.fisher_exact([[int(a.sum()), int((~a).sum())], [int(b.sum()), int((~b).sum())]],
                               alternative="two-sided")
        est, ci, n_x, n_y = t.estimate, t.ci, a.size, b.size
    elif claim.test == "equivalence":
        t = stats.equivalence(x, y, margin=claim.margin)
        est, ci, n_x, n_y = t.estimate, t.ci, t.n, None
    else:  # noninferiority
        t = stats.noninferiority(x, y, margin=claim.margin, alternative="greater")
        est, ci, n_x, n_y = t.estimate, t.ci, t.n, None
    p, n = t.p, int(n_x)
    base = dict(claim=claim, n=n, estimate=float(est), ci=(float(ci[0]), float(ci[1])), p=float(p), numbers=numbers)
    stat = f"{_fmt(est, True)} [{_fmt(ci[0], True)}, {_fmt(ci[1], True)}], p = {_fmt(p)}, n = {n}"
    if not np.isfinite(p):
        return Verdict(verdict="inconclusive", why=f"the test is undefined ({t.note or 'no data'}); {stat}",
                       power=_power(claim, n, n_y), **base)
    if claim.test in ("wilcoxon", "mann_whitney", "binomial", "fisher"):
        null = 1.0 if claim.test == "fisher" else claim.margin  # fisher: the odds ratio against 1
        side = sign * (est - null)
        beyond = f"{'above' if sign > 0 else 'below'} {null:g}"
        if p < claim.alpha and side > 0:
            return Verdict(verdict="holds", why=f"significantly {beyond}: {stat}", **base)
        if p < claim.alpha and side < 0:
            return Verdict(verdict="fails", why=f"significantly on the other side of {null:g}: {stat}", **base)
    elif claim.test == "equivalence":
        if p < claim.alpha:
            return Verdict(verdict="holds", why=f"equivalent within ±{claim.margin:g} (TOST): {stat}", **base)
        if ci[0] > claim.margin or ci[1] < -claim.margin:
            return Verdict(verdict="fails", why=f"the interval lies outside ±{claim.margin:g}: {stat}", **base)
    else:
        if p < claim.alpha:
            return Verdict(verdict="holds", why=f"not worse by {claim.margin:g} or more: {stat}", **base)
        if ci[1] < -claim.margin:
            return Verdict(verdict="fails", why=f"worse by more than {claim.margin:g}: {stat}", **base)
    power = _power(claim, n, n_y)
    at = (f"; power {power:.2f} at {claim.effect:g} SD" if np.isfinite(power)
          else "; no claimed effect size, so no power statement")
    return Verdict(verdict="inconclusive", why=f"inconclusive at n = {n}: {stat}{at}", power=power, **base)


def markdown(verdicts, *, digits: int = 3) -> str:
    """The verdicts as one Markdown table: claim, what the paper says, the statistic and test, n, the
    estimate with its CI, p, power, verdict."""
    def num(v, signed=True):
        return "—" if not np.isfinite(v) else (f"{v:+.{digits}g}" if signed else f"{v:.{digits}g}")

    lines = ["| claim | the paper says | statistic (test) | n | estimate [95 % CI] | p | power | verdict |",
             "|:--|:--|:--|--:|--:|--:|--:|:--|"]
    for v in verdicts:
        c = v.claim
        tag = "" if c.source == "paper" else " (ours)"
        test = f"{c.test}, {c.alternative}" + (f", margin {c.margin:g}" if c.margin else "")
        est = "—" if not v.testable else f"{num(v.estimate)} [{num(v.ci[0])}, {num(v.ci[1])}]"
        lines.append(f"| {c.id}{tag} | {c.paper_text} | {c.statistic} ({test}) | {v.n if v.testable else '—'} | "
                     f"{est} | {num(v.p, False)} | {num(v.power, False)} | **{v.verdict}** |")
    return "\n".join(lines)
