"""The hornby2005 study's analysis (moved from ``study.py`` unchanged in what it computes): the paper's numbers,
the tables, the claims' statistics, verdicts and text, the figure and the generated results block of the paper's
page (:func:`readme_text`), all over the flat record :func:`.records.load_runs` reads from a study folder
(``<experiment>/<field>``, ``table6/<field>``, ``batch1/`` / ``batchB/<field>`` and the budget's top-level keys)."""

from __future__ import annotations

import dataclasses
import math
import warnings

import numpy as np

from mjxgait.papers.hornby2005 import claims as C
from mjxgait.papers.hornby2005 import world
from mjxgait.study import Verdict, judge, not_testable
from mjxgait.study import stats as study_stats

#: Paper numbers, cm/min: §III and Table VI (evolved on regular / obstructed carpet).
PAPER = {
    "openr_pace_cm_min": 1020.0, "openr_trot_cm_min": 650.0, "hand_crawl_cm_min": (500.0, 600.0),
    "openr_pace_initial_draws": 84, "ers110_seeded_cm_min": 900.0,
    "table6": {"office_carpet": (387.0, 600.0), "robocup_carpet": (369.0, 598.0), "tatami": (369.0, 576.0),
               "wood": (387.0, 443.0)},
}


SURFACES = ("office_carpet", "robocup_carpet", "tatami", "wood")  # Table VI columns


BODY_LENGTH_CM = {"sony_openr": 25.0, "sony_ers110": 27.0}  # models/README.md (OPEN-R: 1020 cm/min = 40 bl/min)

#: the five experiments of the paper (§III, §IV), in the notebook's (and the record's) order
EXPS = ("hornby2005-openr-pace", "hornby2005-openr-trot", "hornby2005-ers110", "hornby2005-ers110-obstructed",
        "hornby2005-ers110-seeded")
#: the short names: the study's step names and the record's key prefixes
SHORT = {e: e.split("-", 1)[1] for e in EXPS}
#: bootstrap resamples of the difference of medians; the significance level of the verdicts
BOOT, ALPHA = 10_000, 0.05


def transfer_text(exps: dict) -> str:
    """One line per stored experiment: its bests' noiseless speed alone on the run's backend and on the
    other one (:func:`transfer`), median difference and range."""
    lines = []
    for n, d in exps.items():
        if "transfer_speed" not in d:
            lines.append(f"- `{n}`: not re-simulated on the other backend (stored before the transfer check)")
            continue
        diff = np.asarray(d["transfer_speed"]) - np.asarray(d["own_speed"])
        if not np.isfinite(diff).any():
            lines.append(f"- `{n}`: {d['transfer_backend']}")
            continue
        lines.append(f"- `{n}`: {d['transfer_backend']} − {d['backend']} per best median {np.nanmedian(diff):+.1f} cm/min "
                     f"[{np.nanmin(diff):+.1f}, {np.nanmax(diff):+.1f}] (alone on {d['backend']}: median "
                     f"{np.median(d['own_speed']):.0f}); {int(np.sum(d['transfer_fallen']))} of {len(diff)} fall there")
    return "\n".join(lines)


def experiment_runs(runs: dict) -> dict:
    """``{short name: {field: array}}`` of the runs file's ``<short>/<field>`` keys; a field that runs
    stored before it existed lack (duration, trials, population, batch, evaluations_budget) falls
    back to the file's top-level value (``ers_evaluations_budget`` for an ERS-110 run)."""
    out = {}
    for e in EXPS:
        name = SHORT[e]
        d = {k.split("/", 1)[1]: runs[k] for k in runs if k.startswith(name + "/")}
        for k in ("duration", "trials", "population", "batch", "evaluations_budget"):
            d.setdefault(k, runs[k if k != "evaluations_budget" else ("ers_evaluations_budget" if "ers110" in name else k)])
        out[name] = d
    return out


def _budget_words(d: dict) -> str:
    """A run's budget: its evaluations after the fill (§III) where it counted them so, else from the first draw."""
    if "post_fill_budget" in d:
        return f"{int(d['post_fill_budget'])} after the fill"
    return f"{int(d['evaluations_budget'])}"


def runs_text(exps: dict, device_: str) -> str:
    """One line per stored experiment: seeds, walk, EA, iterations, median evaluations, wall time,
    backend and device (``device_``: the file's, for runs stored without their own)."""
    return "\n".join(
        f"{name:20s} seeds {d['best'].shape[0]:4d} | {int(d['trials'])} trials x {float(d['duration'])} s walks | "
        f"population {int(d['population'])}, batch {int(d['batch'])} | iterations {int(d['iterations'])} | median "
        f"evaluations {np.median(d['evaluations'][:, -1]):.0f} (budget {_budget_words(d)}) | wall "
        f"{float(d['wall_s']):.1f} s | backend {d['backend']} | {d.get('device', device_)}" for name, d in exps.items())


# ---- Fig. 4 / Fig. 7: best and population mean vs evaluations ----

def on_grid(d: dict, field: str, grid: np.ndarray) -> np.ndarray:
    """Per seed, the history ``d[field]`` (seeds, iterations) interpolated at ``grid`` counted
    evaluations (NaN outside each seed's range and before its population holds anyone):
    (seeds, len(grid))."""
    ev, y = d["evaluations"].astype(float), d[field].astype(float)
    out = np.full((ev.shape[0], grid.size), np.nan)
    for s in range(ev.shape[0]):
        ok = np.isfinite(y[s]) & (d["filled"][s] > 0)
        if ok.any():
            out[s] = np.interp(grid, ev[s][ok], y[s][ok], left=np.nan, right=np.nan)
    return out


def fill_counts(d: dict) -> tuple[np.ndarray, np.ndarray]:
    """Per seed, the counted evaluations when its initial population first stood complete (§II-D: the draws,
    the discarded ones of that iteration included) and those counted after it, from the run's history
    (``evaluations``, ``filled_t``; a seed that never filled: all its evaluations, 0 after)."""
    ev, pop = np.asarray(d["evaluations"]), int(d["population"])
    full = np.asarray(d["filled_t"]) >= pop
    i = np.argmax(full, axis=1)
    fill = np.where(full.any(1), ev[np.arange(len(i)), i], ev[:, -1])
    return fill, ev[:, -1] - fill


def post_fill_history(d: dict) -> np.ndarray:
    """(seeds, iterations) evaluations counted after the fill at each iteration (0 until the population stood)."""
    fill, _ = fill_counts(d)
    full = np.asarray(d["filled_t"]) >= int(d["population"])
    return np.where(full, np.asarray(d["evaluations"]) - fill[:, None], 0)


def best_after(d: dict, post_fill: int) -> np.ndarray:
    """Per seed, its best so far at the last iteration with at most ``post_fill`` evaluations after the fill
    (NaN for a seed that never filled)."""
    post, best = post_fill_history(d), np.asarray(d["best"], float)
    full = np.asarray(d["filled_t"]) >= int(d["population"])
    ok = full & (post <= post_fill)
    i = np.where(ok.any(1), ok.shape[1] - 1 - np.argmax(ok[:, ::-1], axis=1), 0)
    return np.where(ok.any(1), best[np.arange(len(i)), i], np.nan)


#: converged: the median best rose less than this over the last :data:`CONVERGED_WINDOW` evaluations
CONVERGED_CM_MIN, CONVERGED_WINDOW = 10.0, 100


@dataclasses.dataclass(frozen=True)
class Convergence:
    """A run's convergence report (issue 37): its seeds' post-fill evaluations (the fewest ``e_end``), the
    median over seeds of the best so far at ``e_end`` and ``window`` evaluations earlier, their difference
    ``change`` and whether it is under ``tol`` (cm/min)."""

    e_end: int
    window: int
    median_then: float
    median_end: float
    change: float
    converged: bool
    tol: float


def convergence(d: dict, window: int = CONVERGED_WINDOW, tol: float = CONVERGED_CM_MIN) -> Convergence:
    """:class:`Convergence` of run ``d``: the change of the median best (:func:`best_after`) over the last
    ``window`` evaluations every seed evolved after its fill; not converged where a seed evolved fewer."""
    _, post = fill_counts(d)
    e_end = int(post.min())
    end = float(np.nanmedian(best_after(d, e_end)))
    then = float(np.nanmedian(best_after(d, e_end - window))) if e_end >= window else math.nan
    change = end - then
    return Convergence(e_end, int(window), then, end, change, bool(np.isfinite(change) and change < tol), float(tol))


def convergence_text(exps: dict) -> str:
    """One line per OPEN-R run: its fill and post-fill evaluations against §III's and its :func:`convergence`."""
    lines = []
    for name in ("openr-pace", "openr-trot"):
        d = exps[name]
        fill, post = fill_counts(d)
        c = convergence(d)
        lines.append(f"- `{name}`: fill median {np.median(fill):.0f} evaluations ({np.median(d['draws']):.0f} draws), after "
                     f"it median {np.median(post):.0f} (fewest {c.e_end}; §III: {C.PAPER_POST_FILL[name]}); median best "
                     + (f"{c.median_then:.0f} -> {c.median_end:.0f} cm/min over the last {c.window} ({c.change:+.0f}): "
                        f"{'converged' if c.converged else 'not converged'} (converged: < {c.tol:g})" if np.isfinite(c.change)
                        else f"{c.median_end:.0f} cm/min; fewer than {c.window} evaluations after the fill: not converged"))
    return "\n".join(lines)


def _curves(ax, d, color, label):
    grid = np.linspace(1, np.nanmax(d["evaluations"]), 120)
    for field, ls in (("pop_best", "-"), ("pop_mean", "--")):
        y = on_grid(d, field, grid)
        keep = np.mean(np.isfinite(y), axis=0) >= 0.5  # where at least half the seeds have reached it
        med = np.nanmedian(np.where(keep, y, np.nan), axis=0)
        ax.plot(grid, med, ls, color=color, label=f"{label}: population {'best' if field == 'pop_best' else 'mean'}")
        if ls == "-":
            lo, hi = np.nanpercentile(y, [25, 75], axis=0)
            ax.fill_between(grid, np.where(keep, lo, np.nan), np.where(keep, hi, np.nan), color=color, alpha=0.15)


def curves_figure(exps: dict):
    """Fig. 4 (OPEN-R) and Fig. 7 (ERS-110) analogues: median over seeds (line) and interquartile band
    of the population's best stored fitness (solid) and the population mean (dashed) against counted
    evaluations (initial draws included), where at least half the seeds have reached them."""
    import matplotlib.pyplot as plt

    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message="All-NaN slice")
        fig, axes = plt.subplots(1, 2, figsize=(12, 4.2))
        _curves(axes[0], exps["openr-pace"], "tab:red", "pace")
        _curves(axes[0], exps["openr-trot"], "tab:blue", "trot")
        axes[0].set_title(f"OPEN-R (Fig. 4): median of {exps['openr-pace']['best'].shape[0]} seeds")
        for name, c in (("ers110", "tab:green"), ("ers110-obstructed", "tab:orange"), ("ers110-seeded", "tab:purple")):
            _curves(axes[1], exps[name], c, name.replace("ers110-", "").replace("ers110", "regular"))
        axes[1].set_title(f"ERS-110 (Fig. 7): median of {exps['ers110']['best'].shape[0]} seeds")
        for ax in axes:
            ax.set_xlabel("evaluations")
            ax.set_ylabel("score (cm/min)")
            ax.grid(alpha=0.3)
            ax.legend(fontsize=7)
        fig.tight_layout()
    return fig


# ---- best parameters beside Tables I and II ----

def near_bound(x, lower, upper, tol: float = 0.01) -> np.ndarray:
    """Whether each value of ``x`` lies within ``tol`` of its range of a bound of [lower, upper]."""
    x, lo, hi = np.asarray(x), np.asarray(lower), np.asarray(upper)
    return np.minimum(x - lo, hi - x) <= tol * (hi - lo)


def best_table(name: str, d: dict, paper_best, paper_label: str) -> str:
    """The best gait over all seeds of the run ``d`` (by its stored fitness) beside the paper's best
    (Table I or II) and its initial range (Markdown): "outside" a value outside the initial range,
    "bound" one within 1 % of our search bound."""
    i = int(np.argmax(d["best_f"]))
    x, ilo, ihi = d["best_x"][i], d["init_lower"], d["init_upper"]
    near = near_bound(x, d["lower"], d["upper"])
    rows = [f"| {n} | {ilo[j]:g} – {ihi[j]:g} | {paper_best[j]:g} | **{x[j]:.1f}** | "
            f"{'outside' if not ilo[j] <= x[j] <= ihi[j] else ''} {'bound' if near[j] else ''} |"
            for j, n in enumerate(d["names"])]
    return (f"**{name}**, seed {i}, score {d['best_f'][i]:.0f} cm/min\n\n| parameter | initial range | {paper_label} | ours | |\n"
            "|---|---|---|---|---|\n" + "\n".join(rows))


def bound_shares(d: dict) -> tuple[float, list[str]]:
    """The share of all best parameters of the run ``d`` (seeds x parameters) within 1 % of a bound,
    and per parameter with any, its more frequent bound and share ("ampl_pitch low 33 %")."""
    x, lo, hi = d["best_x"], d["lower"], d["upper"]
    at_lo = np.mean(x - lo <= 0.01 * (hi - lo), axis=0)
    at_hi = np.mean(hi - x <= 0.01 * (hi - lo), axis=0)
    parts = [f"{n} {'low' if a >= b else 'high'} {100 * max(a, b):.0f} %" for n, a, b in zip(d["names"], at_lo, at_hi) if max(a, b) > 0]
    return float(np.mean((x - lo <= 0.01 * (hi - lo)) | (hi - x <= 0.01 * (hi - lo)))), parts


def bounds_text(exps: dict) -> str:
    """:func:`bound_shares` of every run (Markdown list)."""
    shares = {n: bound_shares(d) for n, d in exps.items()}
    return "**Bests on bounds** (share of all best parameters within 1 % of a bound; parameters with any):\n\n" + "\n".join(
        f"- {n}: {100 * s:.1f} % — {', '.join(p) if p else 'none'}" for n, (s, p) in shares.items())


# ---- Table VI ----

@dataclasses.dataclass(frozen=True)
class Table6:
    """The Table VI analogue's statistics (§IV) of the runs file's ``table6/*`` (rows: the regular
    run's seeds, the obstructed run's seeds, the paper's Table II gait)."""

    reg: np.ndarray  # (seeds, surfaces) regular-carpet bests: noiseless speed, mean over trials and robots
    obs: np.ndarray  # (seeds, surfaces) obstructed-carpet bests
    paper_gait: np.ndarray  # (surfaces,) the paper's Table II gait
    fall: np.ndarray  # (gaits, surfaces) share of falls over robots and trials
    score: np.ndarray  # (gaits, surfaces, robots, trials) trial scores
    n_reg: int
    n_obs: int


def table6_stats(runs: dict, n_reg: int, n_obs: int) -> Table6:
    """:class:`Table6` of the runs file ``runs`` whose regular / obstructed runs had ``n_reg`` /
    ``n_obs`` seeds."""
    sp = np.asarray(runs["table6/speed"]).mean(-1)  # (gaits, surfaces, robots): mean of the trials
    return Table6(reg=sp[:n_reg].mean(-1), obs=sp[n_reg:n_reg + n_obs].mean(-1), paper_gait=sp[-1].mean(-1),
                  fall=np.asarray(runs["table6/fallen"]).mean((-1, -2)), score=np.asarray(runs["table6/score"]),
                  n_reg=n_reg, n_obs=n_obs)


def table6_scores_text(t: Table6) -> str:
    """The office-carpet trial scores (eq. 2-5 with the trial's noise), median over seeds."""
    r, o = t.n_reg, t.n_obs
    return (f"Scores (eq. 2-5 with the trial's noise, median over seeds, office carpet): regular {np.median(t.score[:r, 0].mean((-1, -2))):.0f}, "
            f"obstructed {np.median(t.score[r:r + o, 0].mean((-1, -2))):.0f}, Table II gait {t.score[-1, 0].mean():.0f} cm/min.")


def table6_table(t: Table6) -> str:
    """Table VI analogue (Markdown): per surface the median over seeds of the regular and obstructed
    bests' speed (the paper's Table VI in brackets), the Table II gait and the falls."""
    r, o = t.n_reg, t.n_obs
    rows = []
    for j, s in enumerate(SURFACES):
        pr, po = PAPER["table6"][s]
        rows.append(f"| {s} | {np.median(t.reg[:, j]):.0f} ({pr:.0f}) | {np.median(t.obs[:, j]):.0f} ({po:.0f}) | "
                    f"{t.paper_gait[j]:.0f} | {100 * t.fall[:r, j].mean():.0f} % / {100 * t.fall[r:r + o, j].mean():.0f} % |")
    return ("| surface | evolved on regular carpet (paper) | evolved on obstructed carpet (paper) | paper's Table II gait | falls regular / obstructed |\n"
            "|---|---|---|---|---|\n" + "\n".join(rows))


# ---- the claims' statistics ----

def mwu(a, b, alternative: str = "greater") -> float:
    """One-sided Mann–Whitney U p of ``a`` > ``b`` (independent seeds); NaN for fewer than 2 values
    in a group or two constant groups."""
    from scipy import stats

    a, b = np.asarray(a, float), np.asarray(b, float)
    if len(a) < 2 or len(b) < 2 or np.all(a == a[0]) and np.all(b == b[0]):
        return np.nan
    return float(stats.mannwhitneyu(a, b, alternative=alternative).pvalue)


def diff_ci(a, b, seed: int = 0, boot: int = BOOT) -> tuple[float, float, float]:
    """The difference of medians ``a`` − ``b`` and its bootstrap 95 % interval (``boot`` resamples)."""
    a, b = np.asarray(a), np.asarray(b)
    rng = np.random.default_rng(seed)
    ia, ib = rng.integers(0, len(a), (boot, len(a))), rng.integers(0, len(b), (boot, len(b)))
    d = np.median(a[ia], 1) - np.median(b[ib], 1)
    return float(np.median(a) - np.median(b)), *map(float, np.percentile(d, [2.5, 97.5]))


def verdict(med: float, lo: float, p: float, alpha: float = ALPHA, hi: float = np.inf, p_rev: float = np.nan) -> str:
    """"holds" if the difference ``med`` > 0, its interval's lower end ``lo`` > 0 and p < ``alpha``;
    "partly" if ``med`` > 0 and one of the two; "not reproduced" if the reverse holds (``med`` < 0,
    the interval's upper end ``hi`` < 0 and the reverse one-sided p ``p_rev`` < ``alpha``);
    otherwise "inconclusive" (the budget cannot decide)."""
    if med > 0 and lo > 0 and p < alpha:
        return "holds"
    if med > 0 and (lo > 0 or p < alpha):
        return "partly"
    if med < 0 and hi < 0 and p_rev < alpha:
        return "not reproduced"
    return "inconclusive"


def fmt(p: float) -> str:
    """A p value in two significant digits ("n/a" for NaN)."""
    return "n/a" if not np.isfinite(p) else f"{p:.2g}"


def initial_best(d: dict) -> np.ndarray:
    """Per seed, the best fitness when its initial population first stands complete (§II-D: fallers
    replaced; NaN if it never did): the control for "the EA optimises at all"."""
    full = d["filled_t"] >= int(d["population"])
    i = np.argmax(full, axis=1)
    return np.where(full.any(1), d["best"][np.arange(len(i)), i], np.nan)


def at_budget(d: dict, budget_: int) -> np.ndarray:
    """Per seed, the best fitness so far at the first iteration with >= ``budget_`` counted
    evaluations (the last iteration for a seed that never got there)."""
    ev = d["evaluations"]
    i = np.where((ev >= budget_).any(1), np.argmax(ev >= budget_, axis=1), ev.shape[1] - 1)
    return d["best"][np.arange(len(i)), i].astype(float)


@dataclasses.dataclass(frozen=True)
class Comparison:
    """Independent per-seed statistics ``a`` vs ``b``: difference of medians with its bootstrap 95 %
    interval, one-sided Mann–Whitney p and the :func:`verdict`."""

    a: np.ndarray
    b: np.ndarray
    diff: float
    lo: float
    hi: float
    p: float
    verdict: str


def compare(a, b) -> Comparison:
    """:class:`Comparison` of ``a`` > ``b`` (kept in their dtype: the difference of medians is taken
    as recorded)."""
    a, b = np.asarray(a), np.asarray(b)
    med, lo, hi = diff_ci(a, b)
    p = mwu(a, b)
    return Comparison(a, b, med, lo, hi, p, verdict(med, lo, p, hi=hi, p_rev=mwu(b, a)))


def claim1(exps: dict) -> Comparison:
    """Claim 1 (§III): the evolved pace beats the trot on the OPEN-R. Statistic: each seed's best score
    after the OPEN-R budget of evaluations (:func:`at_budget`), pace vs trot. **Not testable** while the
    world check fails (:data:`~mjxgait.papers.hornby2005.world.PACE_WALKS`: the paper's own Table I pace does
    not walk forward in this model under any reading of §II-B), the statistic kept beside it."""
    pace, trot = exps["openr-pace"], exps["openr-trot"]
    if "post_fill_budget" in pace:  # a budget counted after the fill (§III): both at its evaluations
        e = int(pace["post_fill_budget"])
        c = compare(best_after(pace, e), best_after(trot, e))
    else:
        b = int(pace["evaluations_budget"])
        c = compare(at_budget(pace, b), at_budget(trot, b))
    return c if world.PACE_WALKS else dataclasses.replace(c, verdict="not testable")


def claim1_text(exps: dict, c: Comparison) -> str:
    """Claim 1's section (Markdown): the rule, the scores, the difference, the re-simulated speeds
    (§III: 1020 vs 650 cm/min), the control and the initial draws (§III: 84 for the pace)."""
    pace, trot = exps["openr-pace"], exps["openr-trot"]
    pop0 = int(pace["population"])
    b_openr = (f"{int(pace['post_fill_budget'])} evaluations after the fill (the best so far at the last iteration within\n"
               "them)" if "post_fill_budget" in pace else f"{int(pace['evaluations_budget'])}\nevaluations (the best so far at "
               "the first iteration that reaches them)")
    pa, ta = c.a, c.b
    v = verdict_1(exps)
    vs = diff_ci(pace["best_speed"], trot["best_speed"])
    bl = BODY_LENGTH_CM["sony_openr"]
    return f'''### (1) Is the evolved pace faster than the trot on the OPEN-R?

Statistic (the study rules, `claims.CLAIM_1`): each seed's best walked again alone, noise-free, pace vs trot
(Hodges–Lehmann shift, two-sided Mann–Whitney p < 0.05 in the claimed direction), after §III's evaluations past the
fill (pace 330, trot 600): {_shift(v)}. Beside it, the fitness: each seed's best score (cm/min) after {b_openr}, difference of medians with bootstrap 95 % CI.

- scores: pace median **{np.median(pa):.0f}** cm/min (IQR {np.percentile(pa, 25):.0f}–{np.percentile(pa, 75):.0f}), trot **{np.median(ta):.0f}** ({np.percentile(ta, 25):.0f}–{np.percentile(ta, 75):.0f}); at the end of the runs ({np.median(pace['evaluations'][:, -1]):.0f} / {np.median(trot['evaluations'][:, -1]):.0f} evaluations) {np.median(pace['best_f']):.0f} / {np.median(trot['best_f']):.0f}; paper (one run each) 1020 / 650 (fitness 630 for the trot)
- difference **{c.diff:+.0f}** cm/min [{c.lo:+.0f}, {c.hi:+.0f}], p = {fmt(c.p)}
- re-simulated forward speed of each seed's best at the end of the run (no noise): pace median {np.median(pace['best_speed']):.0f} cm/min = {np.median(pace['best_speed']) / bl:.1f} body lengths/min, trot {np.median(trot['best_speed']):.0f} = {np.median(trot['best_speed']) / bl:.1f} bl/min (body {bl:.0f} cm); difference {vs[0]:+.0f} [{vs[1]:+.0f}, {vs[2]:+.0f}]
- fastest seed: pace {pace['best_speed'].max():.0f}, trot {trot['best_speed'].max():.0f} cm/min (paper 1020 / 650: ratio {pace['best_speed'].max() / 1020:.2f} / {trot['best_speed'].max() / 650:.2f}); bests that fall when re-simulated: pace {int(pace['best_fallen'].sum())}, trot {int(trot['best_fallen'].sum())}; median heading change of the bests over the walk: pace {np.median(np.abs(pace['best_heading_deg'])):.1f}°, trot {np.median(np.abs(trot['best_heading_deg'])):.1f}°; median straightness s (eq. 4, noiseless): pace {np.median(pace.get('best_straightness', np.nan)):.3f}, trot {np.median(trot.get('best_straightness', np.nan)):.3f}
- control (the EA optimises): median best of the initial population (when all {pop0} stand) pace {np.nanmedian(initial_best(pace)):.0f}, trot {np.nanmedian(initial_best(trot)):.0f} cm/min vs final {np.median(pace['best_f']):.0f} / {np.median(trot['best_f']):.0f}
- initial draws to find {pop0} standing gaits (paper: 84 of 30 for the pace, 30 for the trot): pace median {np.median(pace['draws']):.0f} (range {pace['draws'].min()}–{pace['draws'].max()}; {int((pace['filled'] < pop0).sum())} seeds never filled), trot {np.median(trot['draws']):.0f} ({int((trot['filled'] < pop0).sum())} never filled)

World check: {"the paper's Table I pace walks" if world.PACE_WALKS else world.PACE_WORLD_NOTE + ": the claim is not testable in this world (the rule above is not applied)"}.

Evolution after the fill:

{convergence_text(exps)}

Verdict: **{v.verdict}**{_why(v)}.'''


def claim2(t: Table6) -> list[Comparison]:
    """Claim 2 (§IV, Table VI): per surface, the obstructed-run bests vs the regular-run bests (each
    best's mean forward speed over the three robot variants)."""
    return [compare(t.obs[:, j], t.reg[:, j]) for j in range(len(SURFACES))]


def claim2_verdict(per_surface: list[Comparison]) -> str:
    """"holds" if claim 1's rule holds on every surface, "partly" if it holds or partly holds on some,
    "not reproduced" if it is reversed on every surface, else "inconclusive"."""
    if all(c.verdict == "holds" for c in per_surface):
        return "holds"
    if any(c.verdict in ("holds", "partly") for c in per_surface):
        return "partly"
    return "not reproduced" if all(c.verdict == "not reproduced" for c in per_surface) else "inconclusive"


def claim2_text(per_surface: list[Comparison]) -> str:
    """Claim 2's section (Markdown): the rule, one row per surface, the verdict (the paper's Table VI
    differences: +213, +229, +207, +56 cm/min)."""
    vs = [judge(claim, c.a, c.b) for claim, c in zip(C.CLAIM_2, per_surface)]
    n_hold = sum(v.verdict == "holds" for v in vs)
    rows = "\n".join(f"| {s} | {c.diff:+.0f} [{c.lo:+.0f}, {c.hi:+.0f}] | {_shift(v)} | {v.verdict} |"
                     for s, c, v in zip(SURFACES, per_surface, vs))
    return f'''### (2) Is the gait evolved on the obstructed carpet more robust on every surface?

Statistic: per seed's best gait, its noise-free forward speed walked again on each surface, mean over the three
robot variants x 3 trials; obstructed-run seeds vs regular-run seeds. The study rules (`claims.CLAIM_2`, one
claim per surface): Hodges–Lehmann shift with its interval, two-sided Mann–Whitney p < 0.05 in the claimed direction;
claim 2 holds where all four surfaces hold, fails where one fails, else inconclusive. Beside it, the difference of
medians with its bootstrap CI.

| surface | obstructed − regular, medians (cm/min) | shift [95 % CI], p, n | verdict |
|---|---|---|---|
{rows}

Verdict: **{claim2_overall(vs)}** ({n_hold} of {len(SURFACES)} surfaces hold; paper: +213, +229, +207, +56 cm/min).'''


def claim3(exps: dict) -> Comparison:
    """Claim 3 (§IV): the seeded run does better still. Statistic: best score on the obstructed carpet
    after the ERS-110 budget of evaluations, seeded vs unseeded obstructed run."""
    b = int(exps["ers110-seeded"]["evaluations_budget"])
    return compare(at_budget(exps["ers110-seeded"], b), at_budget(exps["ers110-obstructed"], b))


def claim3_text(exps: dict, c: Comparison, t: Table6) -> str:
    """Claim 3's section (Markdown; §IV: 900 cm/min seeded); the control is the seed gait's own speed
    on the flat floors of Table VI."""
    v = verdict_3(exps)
    return f'''### (3) Does the seeded run do better still?

Statistic (the study rules, `claims.CLAIM_3`): each seed's best walked again alone, noise-free, on the obstructed
carpet, seeded run (initial population = small perturbations of the paper's Table II gait) vs the unseeded obstructed
run: seeded median {np.median(rewalked(exps["ers110-seeded"])):.0f}, unseeded {np.median(rewalked(exps["ers110-obstructed"])):.0f} cm/min, shift {_shift(v)}.
Beside it, the fitness: best score on the obstructed carpet after {int(exps["ers110-seeded"]["evaluations_budget"])} evaluations:

- seeded median **{np.median(c.a):.0f}** cm/min, unseeded **{np.median(c.b):.0f}**; difference {c.diff:+.0f} [{c.lo:+.0f}, {c.hi:+.0f}], p = {fmt(c.p)} (paper: 900 cm/min seeded)
- control: the seed gait itself walks {np.median(t.paper_gait):.0f} cm/min on the flat floors (median over the four surfaces of Table VI); on the rods the seeded run's initial population (the seed and its perturbations) scores a median best of {np.nanmedian(initial_best(exps["ers110-seeded"])):.0f} cm/min when it first stands complete, so the seeded run improved it by {np.median(c.a) - np.nanmedian(initial_best(exps["ers110-seeded"])):+.0f}

Verdict: **{v.verdict}** ({v.why}).'''


def speed_ratios(exps: dict, t: Table6) -> dict:
    """Simulated / real speeds (the 0.5-2x check): the fastest re-simulated pace and trot vs §III's
    1020 / 650 cm/min, the regular and obstructed bests on the office carpet vs Table VI's 387 / 600,
    the seeded run's median score vs §IV's 900."""
    pace, trot = exps["openr-pace"], exps["openr-trot"]
    return {"pace": pace["best_speed"].max() / PAPER["openr_pace_cm_min"],
            "trot": trot["best_speed"].max() / PAPER["openr_trot_cm_min"],
            "ERS-110 regular": np.median(t.reg[:, 0]) / PAPER["table6"]["office_carpet"][0],
            "ERS-110 obstructed": np.median(t.obs[:, 0]) / PAPER["table6"]["office_carpet"][1],
            "ERS-110 seeded (score)": float(np.median(exps["ers110-seeded"]["best_f"])) / PAPER["ers110_seeded_cm_min"]}


# ---- the other claims of the paper (issue 24): one statistic and verdict each ----

@dataclasses.dataclass(frozen=True)
class OneSample:
    """Per-seed values ``a`` against a reference ``ref``: median with its bootstrap 95 % interval,
    one-sided Wilcoxon signed-rank p of ``a`` > ``ref`` (and of ``a`` < ``ref``), the share above
    ``ref`` and the :func:`verdict` of ``median - ref``."""

    a: np.ndarray
    ref: float
    med: float
    lo: float
    hi: float
    p: float
    p_rev: float
    share: float
    verdict: str


def one_sample(a, ref: float, seed: int = 0, boot: int = BOOT) -> OneSample:
    """:class:`OneSample` of ``a`` (per-seed values) against ``ref``."""
    from scipy import stats

    a = np.asarray(a, float)
    rng = np.random.default_rng(seed)
    meds = np.median(a[rng.integers(0, len(a), (boot, len(a)))], axis=1)
    lo, hi = np.percentile(meds, [2.5, 97.5])
    d = a - ref
    ok = len(a) >= 2 and np.any(d != 0)
    p = float(stats.wilcoxon(d, alternative="greater").pvalue) if ok else np.nan
    p_rev = float(stats.wilcoxon(d, alternative="less").pvalue) if ok else np.nan
    med = float(np.median(a))
    return OneSample(a, float(ref), med, float(lo), float(hi), p, p_rev, float(np.mean(a > ref)),
                     verdict(med - ref, lo - ref, p, hi=hi - ref, p_rev=p_rev))


def claim_over_10m(exps: dict) -> OneSample:
    """§III / abstract: "the robot moves at over 10 m/min". Statistic: each pace seed's best, its
    forward speed re-simulated (one trial's walk, no measurement noise) against 1000 cm/min."""
    return one_sample(exps["openr-pace"]["best_speed"], 1000.0)


def claim_hand_built(exps: dict) -> dict[str, OneSample]:
    """§I / §III: the evolved gaits beat the hand-built ones (crawl 500-600 cm/min). Statistic: each
    seed's best re-simulated forward speed, pace and trot, against the upper end 600 cm/min."""
    hi = PAPER["hand_crawl_cm_min"][1]
    return {g: one_sample(exps[f"openr-{g}"]["best_speed"], hi) for g in ("pace", "trot")}


def claim_draws(exps: dict) -> Comparison:
    """§II-D: random pace draws fall more often (84 draws for 30 standing pace gaits). Statistic: the
    initial draws each seed needed to fill its population, pace vs trot."""
    return compare(exps["openr-pace"]["draws"].astype(float), exps["openr-trot"]["draws"].astype(float))


@dataclasses.dataclass(frozen=True)
class FallShares:
    """Claim 6 on falls: the share of pace and trot draws that fall, the one-sided Fisher exact p
    (the pace's share larger) and the :func:`verdict`-style verdict."""

    pace: float
    trot: float
    n_pace: int
    n_trot: int
    p: float
    verdict: str


def claim_draw_falls(fallen_pace, fallen_trot, alpha: float = ALPHA) -> FallShares:
    """§II-D: random pace draws fall more often than trot draws. Statistic: the share of draws that
    fall (:func:`draw_falls`: the torso height/tilt rule), pace vs trot, one-sided Fisher exact test:
    "holds" if the pace's share is larger with p < ``alpha``, "not reproduced" if the trot's is larger
    with the reverse p < ``alpha``, else "inconclusive"."""
    fp, ft = np.asarray(fallen_pace, bool), np.asarray(fallen_trot, bool)
    if fp.size == 0 or ft.size == 0:
        raise ValueError("claim_draw_falls needs at least one pace and one trot draw")
    table = [[int(fp.sum()), int((~fp).sum())], [int(ft.sum()), int((~ft).sum())]]
    p = study_stats.fisher_exact(table, alternative="greater").p
    p_rev = study_stats.fisher_exact(table, alternative="less").p
    sp, st = float(fp.mean()), float(ft.mean())
    v = "holds" if sp > st and p < alpha else "not reproduced" if sp < st and p_rev < alpha else "inconclusive"
    return FallShares(sp, st, int(fp.size), int(ft.size), float(p), v)


# ---- the claims judged by the study rules (:mod:`.claims`; issue 37: speed on re-walked bests, falls as falls) ----

def rewalked(d: dict) -> np.ndarray:
    """Per seed, its best walked again alone, noise-free, on the run's backend (``own_speed``: cm/min after the
    switch; not the stored noisy maximum of its fitness)."""
    return np.asarray(d["own_speed"], float)


def short_of_paper_post_fill(exps: dict, names) -> str:
    """Why the runs ``names`` cannot decide a claim on their evolved gaits: a seed evolved fewer evaluations after
    its fill than §III's (:data:`.claims.PAPER_POST_FILL`); "" when none did."""
    short = []
    for name in names:
        _, post = fill_counts(exps[name])
        if post.min() < C.PAPER_POST_FILL[name]:
            short.append(f"{name} median {np.median(post):.0f}, fewest {int(post.min())} < {C.PAPER_POST_FILL[name]}")
    return "" if not short else "needs the re-run: evaluations after the fill " + "; ".join(short) + " (§III)"


def _judged(claim, x, y=None, *, runs_short: str = "", **numbers) -> Verdict:
    """:func:`judge` of ``claim`` with the pace world check (:data:`.world.PACE_WALKS`), not testable also where the
    runs are ``runs_short`` of the paper's evolution; the statistic computed anyway is kept as ``numbers["statistic"]``."""
    stat = judge(dataclasses.replace(claim, requires=()), x, y, **numbers)
    checks = {C.PACE_WALKS_CHECK: world.PACE_WALKS}
    why = [f"world check failed: {c} (the paper's Table I pace does not walk)" for c in claim.requires if not checks[c]]
    why += [runs_short] if runs_short else []
    return not_testable(claim, "; ".join(why), statistic=stat, **numbers) if why else stat


def verdict_1(exps: dict) -> Verdict:
    """Claim 1 (:data:`.claims.CLAIM_1`): the bests walked again alone, pace vs trot; the fitness statistic
    (:func:`claim1`) beside."""
    pace, trot, fit = exps["openr-pace"], exps["openr-trot"], claim1(exps)
    return _judged(C.CLAIM_1, rewalked(pace), rewalked(trot), runs_short=short_of_paper_post_fill(exps, C.PAPER_POST_FILL),
                   fitness=fit)


def verdict_2(t: "Table6") -> list[Verdict]:
    """Claim 2 per surface (:data:`.claims.CLAIM_2`): the obstructed-run bests vs the regular-run bests, each best's
    noise-free speed over the Table VI robots and trials."""
    return [judge(c, t.obs[:, j], t.reg[:, j]) for j, c in enumerate(C.CLAIM_2)]


def claim2_overall(per_surface: list[Verdict]) -> str:
    """Claim 2 ("on every surface"): holds where every surface holds, fails where one fails, else inconclusive."""
    words = [v.verdict for v in per_surface]
    return "holds" if all(w == "holds" for w in words) else "fails" if "fails" in words else "inconclusive"


def verdict_3(exps: dict) -> Verdict:
    """Claim 3 (:data:`.claims.CLAIM_3`): the bests walked again alone on the obstructed carpet, seeded vs unseeded;
    the fitness statistic (:func:`claim3`) beside."""
    return judge(C.CLAIM_3, rewalked(exps["ers110-seeded"]), rewalked(exps["ers110-obstructed"]), fitness=claim3(exps))


def verdict_4(exps: dict) -> Verdict:
    """Claim 4 (:data:`.claims.CLAIM_4`): the pace bests walked again alone against 1000 cm/min; the stored noisy
    fitness' median beside."""
    pace = exps["openr-pace"]
    return _judged(C.CLAIM_4, rewalked(pace), runs_short=short_of_paper_post_fill(exps, ("openr-pace",)),
                   fitness_median=float(np.median(pace["best_f"])))


def verdict_6(exps: dict, runs: dict) -> Verdict:
    """Claim 6 (:data:`.claims.CLAIM_6`) on the ``falls`` step's draws (:func:`.steps.record_falls`); not testable in a
    folder without it (its initial draws counted every non-positive score as a fall); the draws count beside."""
    draws = claim_draws(exps)
    if "falls/pace_fallen" not in runs:
        return not_testable(C.CLAIM_6, "needs the re-run: this folder has no falls step (its initial-draw counts take "
                                       "every non-positive score for a fall)", draws=draws)
    pace, trot = runs["falls/pace_fallen"], runs["falls/trot_fallen"]
    return judge(C.CLAIM_6, pace, trot, draws=draws, shares=(float(np.mean(pace)), float(np.mean(trot))))


def _shift(v: Verdict, signed: bool = True) -> str:
    """A verdict's estimate, interval, p and n in one phrase (its computed statistic where it is not testable)."""
    s = v.numbers.get("statistic", v)
    if not np.isfinite(s.estimate):
        return "n/a"
    f = "+.0f" if signed else ".0f"
    return f"{s.estimate:{f}} [{s.ci[0]:{f}}, {s.ci[1]:{f}}], p = {fmt(s.p)}, n = {s.n}"


def _why(v: Verdict) -> str:
    return f" — {v.why}" if not v.testable else ""


def swing_heights(d: dict) -> np.ndarray:
    """Per seed, the mean of the best gait's front and rear swing heights (mm, Table II)."""
    names = list(d["names"])
    return 0.5 * (d["best_x"][:, names.index("swing_height_front")] + d["best_x"][:, names.index("swing_height_rear")])


def claim_higher_steps(exps: dict) -> Comparison:
    """§IV: on the obstructed carpet the evolved steps are higher. Statistic: :func:`swing_heights`
    of the obstructed-run bests vs the regular-run bests."""
    return compare(swing_heights(exps["ers110-obstructed"]), swing_heights(exps["ers110"]))


#: the crawl-trot box (L-R, F-H): F-H strictly between the trot's 0.5 and the crawl's 0.75 (Table IV)
HYBRID_LR, HYBRID_FH = (0.4, 0.6), (0.55, 0.70)


def hybrid_share_prior(init_lower, init_upper, names) -> float:
    """The share of the crawl-trot box under the initial draw (uniform on Table II's initial ranges)."""
    names = list(names)
    share = 1.0
    for n, (a, b) in (("lr", HYBRID_LR), ("fh", HYBRID_FH)):
        lo, hi = float(init_lower[names.index(n)]), float(init_upper[names.index(n)])
        share *= max(0.0, min(hi, b) - max(lo, a)) / (hi - lo)
    return share


@dataclasses.dataclass(frozen=True)
class Share:
    """``k`` of ``n`` seeds with a property against a reference share ``ref`` (one-sided binomial p)."""

    k: int
    n: int
    ref: float
    p: float
    verdict: str


def claim_hybrid(exps: dict) -> Share:
    """§IV: the gaits evolved on the regular carpet are "halfway between a crawl and a trot".
    Statistic: the share of regular-run bests with L-R and F-H (mod 1) in the crawl-trot box
    (:data:`HYBRID_LR`, :data:`HYBRID_FH`) against its share under the initial draw, one-sided binomial
    p. "holds" if the share exceeds one half and p < 0.05, "partly" if one of the two, "not
    reproduced" if the share is significantly below the prior, else "inconclusive"."""
    from scipy import stats

    d = exps["ers110"]
    names = list(d["names"])
    lr, fh = np.mod(d["best_x"][:, names.index("lr")], 1.0), np.mod(d["best_x"][:, names.index("fh")], 1.0)
    inside = (lr >= HYBRID_LR[0]) & (lr <= HYBRID_LR[1]) & (fh > HYBRID_FH[0]) & (fh < HYBRID_FH[1])
    k, n = int(inside.sum()), int(inside.size)
    ref = hybrid_share_prior(d["init_lower"], d["init_upper"], names)
    p = float(stats.binomtest(k, n, ref, alternative="greater").pvalue)
    p_rev = float(stats.binomtest(k, n, ref, alternative="less").pvalue)
    v = ("holds" if k / n > 0.5 and p < ALPHA else "partly" if k / n > 0.5 or p < ALPHA
         else "not reproduced" if p_rev < ALPHA else "inconclusive")
    return Share(k, n, ref, p, v)


#: a paw that touches the ground this share of the trial's control steps or more is dragged
DRAG_CONTACT = 0.9


def claim_drag(exps: dict) -> tuple[Share, Share, float]:
    """§III: "the evolved trot gaits dragged a third leg along the ground" (the pace did not).
    Statistic: per seed's best (re-simulated), whether any paw touched the ground in at least
    :data:`DRAG_CONTACT` of the control steps (a trot's paws should be up for a third of the walk);
    trot seeds vs pace seeds, one-sided Fisher exact p. Returns (trot, pace, p); the trot's
    :class:`Share` carries the verdict ("holds" if most trot bests drag and more than the pace's,
    p < 0.05)."""
    from scipy import stats

    t = exps["openr-trot"].get("best_foot_contact")
    pc = exps["openr-pace"].get("best_foot_contact")
    if t is None or pc is None:
        na = Share(0, 0, np.nan, np.nan, "inconclusive")
        return na, na, np.nan
    kt, kp = int((t.max(1) >= DRAG_CONTACT).sum()), int((pc.max(1) >= DRAG_CONTACT).sum())
    nt, npace = len(t), len(pc)
    p = float(stats.fisher_exact([[kt, nt - kt], [kp, npace - kp]], alternative="greater")[1])
    p_rev = float(stats.fisher_exact([[kt, nt - kt], [kp, npace - kp]], alternative="less")[1])
    v = ("holds" if kt / nt > 0.5 and p < ALPHA else "partly" if kt / nt > 0.5 or p < ALPHA
         else "not reproduced" if p_rev < ALPHA or kt == 0 and nt >= 10 else "inconclusive")
    return Share(kt, nt, kp / npace, p, v), Share(kp, npace, np.nan, np.nan, ""), p


@dataclasses.dataclass(frozen=True)
class Equivalence:
    """Batch B vs batch 1 (per-seed re-scored final bests): difference of medians B - 1 with its
    bootstrap interval, the margin (10 % of batch 1's median), two-sided Mann–Whitney p, verdict."""

    b1: np.ndarray
    bb: np.ndarray
    diff: float
    lo: float
    hi: float
    margin: float
    p: float
    verdict: str


def claim_batch(runs: dict) -> Equivalence | None:
    """Ours (not the paper's): batch B reaches the quality of the paper's batch 1 at equal evaluations
    on the noisy fitness with re-evaluation. Statistic: each seed's final best re-scored on fresh
    trials (mean), batch B vs batch 1. "holds" (equivalent) if the 95 % interval of the difference
    lies within +-10 % of batch 1's median; "not reproduced" if it lies wholly below -10 %; else
    "inconclusive". ``None`` when the runs file has no batch comparison."""
    if "batch1/rescore" not in runs:
        return None
    from scipy import stats

    b1, bb = runs["batch1/rescore"].mean(1), runs["batchB/rescore"].mean(1)
    med, lo, hi = diff_ci(bb, b1)
    margin = 0.1 * abs(float(np.median(b1)))
    p = float(stats.mannwhitneyu(bb, b1, alternative="two-sided").pvalue)
    v = "holds" if -margin < lo and hi < margin else "not reproduced" if hi < -margin else "inconclusive"
    return Equivalence(b1, bb, med, lo, hi, margin, p, v)


def mwu_power(n_a: int, n_b: int, effect_sd: float, alpha: float = ALPHA, sims: int = 2000, seed: int = 0) -> float:
    """Power of the one-sided Mann–Whitney test at ``alpha`` with ``n_a`` vs ``n_b`` seeds against a
    normal shift of ``effect_sd`` standard deviations (simulated, ``sims`` draws)."""
    from scipy import stats

    rng = np.random.default_rng(seed)
    a = rng.standard_normal((sims, n_a)) + effect_sd
    b = rng.standard_normal((sims, n_b))
    return float(np.mean(stats.mannwhitneyu(a, b, alternative="greater", axis=1).pvalue < alpha))


def power_text(exps: dict) -> str:
    """The power of the seed comparisons at the stored runs' seeds (Markdown line)."""
    n_o, n_e = exps["openr-pace"]["best"].shape[0], exps["ers110"]["best"].shape[0]
    cells = ", ".join(f"{d:g} SD {mwu_power(n_e, n_e, d):.2f}" for d in (0.5, 1.0, 1.5))
    return (f"Power of the one-sided Mann–Whitney test at p < 0.05 (simulated, normal shift): ERS-110 {n_e} vs {n_e} seeds: "
            f"{cells}; OPEN-R {n_o} vs {n_o} seeds: 0.5 SD {mwu_power(n_o, n_o, 0.5):.2f}. The smallest attainable "
            f"one-sided p at {n_e} vs {n_e} is {1 / math.comb(2 * n_e, n_e):.2g}.")


def _os(o: OneSample, unit: str = "cm/min") -> str:
    return (f"median {o.med:.0f} {unit} [{o.lo:.0f}, {o.hi:.0f}] vs {o.ref:.0f}, {100 * o.share:.0f} % of seeds above, "
            f"Wilcoxon p = {fmt(o.p)} (reverse {fmt(o.p_rev)})")


def other_claims_text(exps: dict, runs: dict) -> str:
    """The other claims' sections (Markdown): 10 m/min, the hand-built gaits, the initial draws, higher
    steps on the rods, crawl-trot hybrids, the trot's dragged leg, batch 1 vs batch B."""
    c10, hand, dr, steps, hyb = (claim_over_10m(exps), claim_hand_built(exps), claim_draws(exps),
                                 claim_higher_steps(exps), claim_hybrid(exps))
    v4, v6 = verdict_4(exps), verdict_6(exps, runs)
    drag_t, drag_p, _ = claim_drag(exps)
    eq = claim_batch(runs)
    pace, trot = exps["openr-pace"], exps["openr-trot"]
    falls = (f"pace {100 * v6.numbers['shares'][0]:.0f} % of {v6.n} draws fall, trot {100 * v6.numbers['shares'][1]:.0f} %; "
             f"odds ratio {v6.estimate:.2g} [{v6.ci[0]:.2g}, {v6.ci[1]:.2g}], Fisher p = {fmt(v6.p)}. " if "shares" in v6.numbers
             else "not in this folder (no falls step). ")
    lines = [
        "### (4) Over 10 m/min (§III, abstract)",
        f"Statistic (the study rules, `claims.CLAIM_4`): each pace seed's best walked again alone, noise-free, against "
        f"1000 cm/min (Wilcoxon, two-sided p < 0.05 above it): median {_shift(v4, signed=False)}; fastest seed "
        f"{rewalked(pace).max():.0f} cm/min (trot {rewalked(trot).max():.0f}). Beside it, one trial's walk of each best: "
        f"{_os(c10)}. Verdict: **{v4.verdict}**{_why(v4)}.",
        "### (5) Better than the hand-built gaits (crawl 500–600 cm/min)",
        f"Statistic: each seed's best re-simulated speed against 600 cm/min. Pace: {_os(hand['pace'])} — **{hand['pace'].verdict}**; "
        f"trot: {_os(hand['trot'])} — **{hand['trot'].verdict}**.",
        "### (6) Random pace draws fall more often (§II-D: 84 draws for 30 standing paces)",
        f"Statistic (the study rules, `claims.CLAIM_6`): random initial draws walked once, fallen by the torso "
        f"height/tilt rule, pace vs trot (Fisher exact, the odds ratio): {falls}Beside it, the initial draws per seed to "
        f"fill the population (a non-positive score counted as a fall), pace vs trot: pace median {np.median(dr.a):.0f}, "
        f"trot {np.median(dr.b):.0f}; difference {dr.diff:+.0f} [{dr.lo:+.0f}, {dr.hi:+.0f}], Mann–Whitney p = {fmt(dr.p)}. "
        f"Verdict: **{v6.verdict}**{_why(v6)}.",
        "### (7) Higher steps on the obstructed carpet (§IV)",
        f"Statistic: mean of front and rear swing height of each seed's best, obstructed vs regular: {np.median(steps.a):.1f} vs "
        f"{np.median(steps.b):.1f} mm, difference {steps.diff:+.1f} [{steps.lo:+.1f}, {steps.hi:+.1f}] mm, p = {fmt(steps.p)}. "
        f"Verdict: **{steps.verdict}**.",
        "### (8) Regular-carpet gaits halfway between a crawl and a trot (§IV)",
        f"Statistic: regular-run bests with L-R in [{HYBRID_LR[0]}, {HYBRID_LR[1]}] and F-H in ({HYBRID_FH[0]}, {HYBRID_FH[1]}) "
        f"(trot 0.5 / 0.5, crawl 0.5 / 0.75): {hyb.k} of {hyb.n}, against {100 * hyb.ref:.0f} % under the initial draw; "
        f"binomial p = {fmt(hyb.p)}. Verdict: **{hyb.verdict}**.",
        "### (9) The evolved trot drags a third leg (§III)",
        (f"Statistic: bests with a paw on the ground in >= {100 * DRAG_CONTACT:.0f} % of the control steps: trot {drag_t.k} of "
         f"{drag_t.n}, pace {drag_p.k} of {drag_p.n}; Fisher p = {fmt(drag_t.p)}. Verdict: **{drag_t.verdict}**."
         if drag_t.n else "Statistic: not stored in these runs (no `best_foot_contact`). Verdict: **inconclusive**."),
        "### (10) Batch B vs batch 1 on the noisy fitness (ours: §II-D's sequence vs parallel steps)",
        (f"Statistic: each seed's final best re-scored on {runs['batch1/rescore'].shape[1]} fresh trials (mean), "
         f"{len(eq.b1)} seeds x {int(runs['batch1/evaluations_budget'])} evaluations each, batch {int(runs['batchB/batch'])} vs 1: "
         f"{np.median(eq.bb):.0f} vs {np.median(eq.b1):.0f} cm/min, difference {eq.diff:+.0f} [{eq.lo:+.0f}, {eq.hi:+.0f}] "
         f"(margin +-{eq.margin:.0f}), two-sided p = {fmt(eq.p)}. Verdict (equivalent within 10 %): **{eq.verdict}**."
         if eq is not None else "Not in these runs (`Budget.cmp_seeds = 0`; the GPU budget runs it). Verdict: **inconclusive**."),
    ]
    return "\n\n".join(lines)


def all_verdicts(exps: dict, runs: dict, t6: "Table6") -> dict[str, str]:
    """Every claim's verdict by name, in the summary's order (1-4 and 6 by the study rules, :mod:`.claims`)."""
    eq = claim_batch(runs)
    hand = claim_hand_built(exps)
    return {"(1) pace faster than trot on the OPEN-R": verdict_1(exps).verdict,
            "(2) obstructed-carpet gait more robust on every surface": claim2_overall(verdict_2(t6)),
            "(3) the seeded run faster still": verdict_3(exps).verdict,
            "(4) over 10 m/min": verdict_4(exps).verdict,
            "(5) better than the hand-built crawl (pace / trot)": f"{hand['pace'].verdict} / {hand['trot'].verdict}",
            "(6) random pace draws fall more often": verdict_6(exps, runs).verdict,
            "(7) higher steps on the obstructed carpet": claim_higher_steps(exps).verdict,
            "(8) regular-carpet gaits crawl-trot hybrids": claim_hybrid(exps).verdict,
            "(9) the trot drags a third leg": claim_drag(exps)[0].verdict,
            "(10) batch B as good as batch 1 (ours)": eq.verdict if eq is not None else "inconclusive"}


def claims_table(exps: dict, runs: dict, t6: "Table6") -> str:
    """Every claim with its statistic and verdict in one Markdown table (cm/min), from the runs."""
    v1, v2, v3, v4, v6 = verdict_1(exps), verdict_2(t6), verdict_3(exps), verdict_4(exps), verdict_6(exps, runs)
    c1, c3, dr = v1.numbers["fitness"], v3.numbers["fitness"], v6.numbers["draws"]
    hand, steps, hyb = claim_hand_built(exps), claim_higher_steps(exps), claim_hybrid(exps)
    drag, drag_p, _ = claim_drag(exps)
    eq = claim_batch(runs)
    pace4 = rewalked(exps["openr-pace"])
    falls = (f"falls pace {100 * v6.numbers['shares'][0]:.0f} % vs trot {100 * v6.numbers['shares'][1]:.0f} %, odds ratio "
             f"{v6.estimate:.2g} [{v6.ci[0]:.2g}, {v6.ci[1]:.2g}], p = {fmt(v6.p)}, n = {v6.n} draws each; "
             if "shares" in v6.numbers else "")
    rows = [
        ("(1) pace faster than trot (OPEN-R)", f"re-walked pace − trot {_shift(v1)}; fitness at budget {c1.diff:+.0f} "
         f"[{c1.lo:+.0f}, {c1.hi:+.0f}]{_why(v1)}", v1.verdict),
        ("(2) obstructed gait more robust, every surface", "re-walked obstructed − regular, office carpet "
         f"{_shift(v2[0])}; " + ", ".join(f"{s.split('_')[0]} {v.verdict}" for s, v in zip(SURFACES, v2)), claim2_overall(v2)),
        ("(3) seeded run faster still", f"re-walked seeded − obstructed {_shift(v3)}; fitness {c3.diff:+.0f} [{c3.lo:+.0f}, "
         f"{c3.hi:+.0f}], p = {fmt(c3.p)}", v3.verdict),
        ("(4) over 10 m/min", f"re-walked pace bests median {_shift(v4, signed=False)} vs 1000, fastest "
         f"{np.max(pace4):.0f}; fitness median {v4.numbers['fitness_median']:.0f}{_why(v4)}", v4.verdict),
        ("(5) beats the hand-built crawl (600)", f"median pace {hand['pace'].med:.0f}, trot {hand['trot'].med:.0f}", f"{hand['pace'].verdict} / {hand['trot'].verdict}"),
        ("(6) pace draws fall more often", f"{falls}initial draws (non-positive scores) pace − trot {dr.diff:+.0f} "
         f"[{dr.lo:+.0f}, {dr.hi:+.0f}], p = {fmt(dr.p)}{_why(v6)}", v6.verdict),
        ("(7) higher steps on the rods", f"swing height obstructed − regular {steps.diff:+.1f} [{steps.lo:+.1f}, {steps.hi:+.1f}] mm, p = {fmt(steps.p)}", steps.verdict),
        ("(8) crawl–trot hybrids on the regular carpet", f"{hyb.k} of {hyb.n} in the box vs {100 * hyb.ref:.0f} % prior, p = {fmt(hyb.p)}", hyb.verdict),
        ("(9) the trot drags a third leg", (f"trot {drag.k} of {drag.n}, pace {drag_p.k} of {drag_p.n} bests, p = {fmt(drag.p)}" if drag.n else "not stored"), drag.verdict),
        ("(10) batch B as good as batch 1 (ours)", (f"B − 1 {eq.diff:+.0f} [{eq.lo:+.0f}, {eq.hi:+.0f}] (margin ±{eq.margin:.0f})" if eq is not None else "not run"),
         eq.verdict if eq is not None else "inconclusive"),
    ]
    return ("| claim | statistic (cm/min unless stated; [95 % CI]: claims 1-4 and 6 by the study rules, Hodges–Lehmann / "
            "order-statistic / exact odds-ratio intervals, the others bootstrap) | verdict |\n|---|---|---|\n") + "\n".join(
        f"| {a} | {b} | **{c}** |" for a, b, c in rows)


def readme_text(runs: dict) -> str:
    """The hornby2005 results block of its documentation page, generated from the stored runs
    (tests/test_hornby2005_study.py checks that docs/papers/hornby2005.md holds it): one line per stored
    experiment's budget, then :func:`claims_table`."""
    exps = experiment_runs(runs)
    t6 = table6_stats(runs, exps["ers110"]["best"].shape[0], exps["ers110-obstructed"]["best"].shape[0])
    budgets = "\n".join(
        f"- `{n}`: {d['best'].shape[0]} seeds × "
        + (f"{int(d['post_fill_budget'])} evaluations after the fill" if "post_fill_budget" in d
           else f"{int(d['evaluations_budget'])} evaluations") + f", {int(d['trials'])} trials × "
        f"({float(d['switch_s']):g} s + {float(d['duration']):g} s)"
        f"{', start 40–80 cm, own walk per trial' if 'd_start_cm' in d else ', start 150 cm, one walk per trial (before issue 24)'}"
        f"{', no eq. 1 gain dip' if 'gain_dip' in d and not bool(d['gain_dip']) else ''}, "
        + (f"copied from `{d['copied_from']}`" if "copied_from" in d else f"{float(d['wall_s']):.0f} s on {d.get('device', runs['device'])}")
        for n, d in exps.items())
    if "batch1/rescore" in runs:
        budgets += (f"\n- batch comparison: {runs['batch1/rescore'].shape[0]} seeds × {int(runs['batch1/evaluations_budget'])} evaluations, "
                    f"batch 1 ({float(runs['batch1/wall_s']):.0f} s) vs {int(runs['batchB/batch'])} ({float(runs['batchB/wall_s']):.0f} s)")
    return (f"Stored runs (`notebooks/hornby2005/`):\n\n{budgets}\n\nEvolution after the fill (§III; the median best's change "
            f"over the last {CONVERGED_WINDOW} evaluations):\n\n{convergence_text(exps)}\n\n{claims_table(exps, runs, t6)}\n\n"
            f"Every seed's best walked alone on both backends (noiseless speed after the switch):\n\n{transfer_text(exps)}")


def summary(verdicts: dict, ratios: dict, exps: dict, device_: str) -> str:
    """The notebook's summary (Markdown): every claim's verdict (:func:`all_verdicts`), the speed
    ratios and those outside 0.5-2x, the device and wall times of the stored runs."""
    rows = "\n".join(f"| {k} | **{v}** |" for k, v in verdicts.items())
    return f'''### Summary

| claim | verdict |
|---|---|
{rows}

Speeds against the paper's robots (simulated / real; the 0.5–2× check): {", ".join(f"{k} {v:.2f}" for k, v in ratios.items())}.
Out of range: {", ".join(k for k, v in ratios.items() if not 0.5 <= v <= 2) or "none"}.
Device of the stored runs: {device_}; wall times (compilation included): {", ".join(f"{n} {float(d['wall_s']):.0f} s" for n, d in exps.items())}.'''

