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
DECISIVE = "notebooks/hornby2005-cpu8000"
"""The decisive study folder (budget ``cpu8000``: both OPEN-R arms converged), relative to the repository root:
the page's results block, the notebook's default and the tests read it."""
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
#: the longer window reported beside the rule's: the median best moves in rare steps, so a quiet last 100
#: evaluations can sit inside a climb (``cpu4000``'s pace: +1 over its last 100, then +155 by 8000 in ``cpu8000``)
LONG_WINDOW = 1000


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
        c, long = convergence(d), convergence(d, LONG_WINDOW)
        lines.append(f"- `{name}`: fill median {np.median(fill):.0f} evaluations ({np.median(d['draws']):.0f} draws), after "
                     f"it median {np.median(post):.0f} (fewest {c.e_end}; §III: {C.PAPER_POST_FILL[name]}); median best "
                     + (f"{c.median_then:.0f} -> {c.median_end:.0f} cm/min over the last {c.window} ({c.change:+.0f}): "
                        f"{'converged' if c.converged else 'not converged'} (converged: < {c.tol:g})"
                        + (f"; over the last {long.window}: {long.change:+.0f}" if np.isfinite(long.change) else "")
                        if np.isfinite(c.change)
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
    """One-sided Mann–Whitney U p of ``a`` > ``b`` (independent seeds, :func:`mjxgait.study.stats.mann_whitney`, exact
    given the ties); NaN for fewer than 2 values in a group or two constant groups."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    if len(a) < 2 or len(b) < 2 or np.all(a == a[0]) and np.all(b == b[0]):
        return np.nan
    return float(study_stats.mann_whitney(a, b, alternative=alternative).p)


def diff_ci(a, b, seed: int = 0, boot: int = BOOT) -> tuple[float, float, float]:
    """The difference of medians ``a`` − ``b`` and its bootstrap 95 % interval (``boot`` resamples)."""
    a, b = np.asarray(a), np.asarray(b)
    rng = np.random.default_rng(seed)
    ia, ib = rng.integers(0, len(a), (boot, len(a))), rng.integers(0, len(b), (boot, len(b)))
    d = np.median(a[ia], 1) - np.median(b[ib], 1)
    return float(np.median(a) - np.median(b)), *map(float, np.percentile(d, [2.5, 97.5]))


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
    """Independent per-seed statistics ``a`` vs ``b``, reported beside a claim's verdict (no verdict of its own):
    difference of medians with its bootstrap 95 % interval and the one-sided Mann–Whitney p of ``a`` > ``b``."""

    a: np.ndarray
    b: np.ndarray
    diff: float
    lo: float
    hi: float
    p: float


def compare(a, b) -> Comparison:
    """:class:`Comparison` of ``a`` > ``b`` (kept in their dtype: the difference of medians is taken
    as recorded)."""
    a, b = np.asarray(a), np.asarray(b)
    med, lo, hi = diff_ci(a, b)
    return Comparison(a, b, med, lo, hi, mwu(a, b))


def claim1(exps: dict) -> Comparison:
    """Claim 1's fitness statistic (§III, beside :func:`verdict_1`): each seed's best score after the OPEN-R budget
    of evaluations (:func:`at_budget`; after the fill where the budget counts so), pace vs trot."""
    pace, trot = exps["openr-pace"], exps["openr-trot"]
    if "post_fill_budget" in pace:  # a budget counted after the fill (§III): both at its evaluations
        e = int(pace["post_fill_budget"])
        c = compare(best_after(pace, e), best_after(trot, e))
    else:
        b = int(pace["evaluations_budget"])
        c = compare(at_budget(pace, b), at_budget(trot, b))
    return c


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
claim 2 holds where all four surfaces hold, fails where one fails, else inconclusive (`analysis.overall`). Beside it, the difference of
medians with its bootstrap CI.

| surface | obstructed − regular, medians (cm/min) | shift [95 % CI], p, n | verdict |
|---|---|---|---|
{rows}

Verdict: **{overall(vs)}** ({n_hold} of {len(SURFACES)} surfaces hold; paper: +213, +229, +207, +56 cm/min).'''


def claim3(exps: dict) -> Comparison:
    """Claim 3's fitness statistic (§IV, beside :func:`verdict_3`): best score on the obstructed carpet after the
    ERS-110 budget of evaluations, seeded vs unseeded obstructed run."""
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
    """Per-seed values ``a`` against a reference ``ref``, reported beside a claim's verdict (no verdict of its own):
    median with its bootstrap 95 % interval, one-sided Wilcoxon signed-rank p of ``a`` > ``ref`` (and of ``a`` <
    ``ref``) and the share above ``ref``."""

    a: np.ndarray
    ref: float
    med: float
    lo: float
    hi: float
    p: float
    p_rev: float
    share: float


def one_sample(a, ref: float, seed: int = 0, boot: int = BOOT) -> OneSample:
    """:class:`OneSample` of ``a`` (per-seed values) against ``ref`` (:func:`mjxgait.study.stats.wilcoxon`)."""
    a = np.asarray(a, float)
    rng = np.random.default_rng(seed)
    meds = np.median(a[rng.integers(0, len(a), (boot, len(a)))], axis=1)
    lo, hi = np.percentile(meds, [2.5, 97.5])
    d = a - ref
    ok = len(a) >= 2 and np.any(d != 0)
    p = float(study_stats.wilcoxon(d, alternative="greater").p) if ok else np.nan
    p_rev = float(study_stats.wilcoxon(d, alternative="less").p) if ok else np.nan
    return OneSample(a, float(ref), float(np.median(a)), float(lo), float(hi), p, p_rev, float(np.mean(a > ref)))


def claim_over_10m(exps: dict) -> OneSample:
    """Beside claim 4 (§III / abstract: "the robot moves at over 10 m/min", :func:`verdict_4`): each pace seed's
    best, its forward speed re-simulated (one trial's walk, no measurement noise) against 1000 cm/min."""
    return one_sample(exps["openr-pace"]["best_speed"], 1000.0)


def claim_draws(exps: dict) -> Comparison:
    """Beside claim 6 (§II-D: 84 draws for 30 standing pace gaits, :func:`verdict_6`): the initial draws each seed
    needed to fill its population (a non-positive score counted as a fall), pace vs trot."""
    return compare(exps["openr-pace"]["draws"].astype(float), exps["openr-trot"]["draws"].astype(float))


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


def overall(parts: list[Verdict]) -> str:
    """A claim of several parts (claim 2 "on every surface", claim 5 "the evolved gaits"): fails where one part fails,
    holds where every part holds, not testable where a part is (and none fails), else inconclusive."""
    words = [v.verdict for v in parts]
    if "fails" in words:
        return "fails"
    if all(w == "holds" for w in words):
        return "holds"
    return "not testable" if "not testable" in words else "inconclusive"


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


def verdict_5(exps: dict) -> tuple[Verdict, Verdict]:
    """Claim 5 per gait (:data:`.claims.CLAIM_5`): each pace / trot seed's best walked again alone against the fast
    crawl's 600 cm/min; not testable where the run evolved less than §III after the fill (the pace also by its world
    check); the stored noisy fitness' median beside."""
    out = []
    for claim, g in zip(C.CLAIM_5, ("pace", "trot")):
        d = exps[f"openr-{g}"]
        out.append(_judged(claim, rewalked(d), runs_short=short_of_paper_post_fill(exps, (f"openr-{g}",)),
                           fitness_median=float(np.median(d["best_f"]))))
    return tuple(out)


def _shift(v: Verdict, signed: bool = True, spec: str = ".0f") -> str:
    """A verdict's estimate, interval, p and n in one phrase (its computed statistic where it is not testable), the
    numbers in format ``spec`` (``+`` in front where ``signed``)."""
    s = v.numbers.get("statistic", v)
    if not np.isfinite(s.estimate):
        return "n/a"
    f = ("+" if signed else "") + spec
    return f"{s.estimate:{f}} [{s.ci[0]:{f}}, {s.ci[1]:{f}}], p = {fmt(s.p)}, n = {s.n}"


def _why(v: Verdict) -> str:
    return f" — {v.why}" if not v.testable else ""


def swing_heights(d: dict) -> np.ndarray:
    """Per seed, the mean of the best gait's front and rear swing heights (mm, Table II)."""
    names = list(d["names"])
    return 0.5 * (d["best_x"][:, names.index("swing_height_front")] + d["best_x"][:, names.index("swing_height_rear")])


def claim_higher_steps(exps: dict) -> Comparison:
    """Beside claim 7 (:func:`verdict_7`): :func:`swing_heights` of the obstructed-run bests vs the regular-run bests,
    difference of medians with its bootstrap interval."""
    return compare(swing_heights(exps["ers110-obstructed"]), swing_heights(exps["ers110"]))


def verdict_7(exps: dict) -> Verdict:
    """Claim 7 (:data:`.claims.CLAIM_7`, §IV): the obstructed-run bests' swing heights vs the regular-run bests'
    (parameters of the gaits, no walk needed); the difference of medians (:func:`claim_higher_steps`) beside."""
    return judge(C.CLAIM_7, swing_heights(exps["ers110-obstructed"]), swing_heights(exps["ers110"]),
                 medians=claim_higher_steps(exps))


HYBRID_LR, HYBRID_FH = C.HYBRID_LR, C.HYBRID_FH  # the crawl-trot box (:data:`.claims.HYBRID_LR`)


def hybrid_share_prior(init_lower, init_upper, names) -> float:
    """The share of the crawl-trot box under the initial draw (uniform on Table II's initial ranges)."""
    names = list(names)
    share = 1.0
    for n, (a, b) in (("lr", HYBRID_LR), ("fh", HYBRID_FH)):
        lo, hi = float(init_lower[names.index(n)]), float(init_upper[names.index(n)])
        share *= max(0.0, min(hi, b) - max(lo, a)) / (hi - lo)
    return share


def hybrid_inside(d: dict) -> np.ndarray:
    """Per seed, whether the run's best has L-R and F-H (mod 1) in the crawl-trot box (:data:`.claims.HYBRID_LR`,
    :data:`.claims.HYBRID_FH`: L-R in the closed, F-H in the open interval)."""
    names = list(d["names"])
    lr, fh = np.mod(d["best_x"][:, names.index("lr")], 1.0), np.mod(d["best_x"][:, names.index("fh")], 1.0)
    return (lr >= HYBRID_LR[0]) & (lr <= HYBRID_LR[1]) & (fh > HYBRID_FH[0]) & (fh < HYBRID_FH[1])


def verdict_8(exps: dict) -> Verdict:
    """Claim 8 (:data:`.claims.CLAIM_8`, §IV): k of n regular-run bests in the crawl-trot box against the box's share
    under the initial draw; that share computed from the run's own initial ranges beside."""
    d = exps["ers110"]
    inside = hybrid_inside(d)
    return judge(C.CLAIM_8, int(inside.sum()), int(inside.size),
                 prior_from_ranges=hybrid_share_prior(d["init_lower"], d["init_upper"], d["names"]))


def drags(d: dict) -> np.ndarray | None:
    """Per seed, whether its best walked again alone kept a paw on the ground in >= :data:`.claims.DRAG_CONTACT` of
    the control steps (``best_foot_contact``); None for a run stored without it."""
    contact = d.get("best_foot_contact")
    return None if contact is None else np.asarray(contact).max(1) >= C.DRAG_CONTACT


def verdict_9(exps: dict) -> Verdict:
    """Claim 9 (:data:`.claims.CLAIM_9`, §III): k of n trot bests dragging a paw, against one half; not testable where
    the trot evolved less than §III after the fill or the run lacks the paw contacts; the pace's count beside."""
    trot, pace = drags(exps["openr-trot"]), drags(exps["openr-pace"])
    if trot is None:
        return not_testable(C.CLAIM_9, "needs the re-run: the run has no paw contacts of its bests (best_foot_contact)")
    beside = {"pace": (int(pace.sum()), int(pace.size))} if pace is not None else {}
    return _judged(C.CLAIM_9, int(trot.sum()), int(trot.size),
                   runs_short=short_of_paper_post_fill(exps, ("openr-trot",)), **beside)


def verdict_10(runs: dict) -> Verdict:
    """Claim 10 (ours, :data:`.claims.CLAIM_10`): each seed's final best's mean re-walked speed over its fresh trials,
    batch B vs batch 1 paired by seed, TOST within the margin; the re-scored fitness' difference of medians (bootstrap)
    beside. Not testable in a folder without the batch comparison (a budget with ``cmp_seeds = 0``)."""
    if "batch1/rescore_speed" not in runs:
        return not_testable(C.CLAIM_10, "needs a budget with the batch comparison (cmp_seeds > 0: paper, gpu); "
                                        "this folder has none")
    s1, sb = np.asarray(runs["batch1/rescore_speed"]).mean(1), np.asarray(runs["batchB/rescore_speed"]).mean(1)
    f1, fb = np.asarray(runs["batch1/rescore"]).mean(1), np.asarray(runs["batchB/rescore"]).mean(1)
    return judge(C.CLAIM_10, sb, s1, fitness=compare(fb, f1), medians=(float(np.median(sb)), float(np.median(s1))))


def mwu_power(n_a: int, n_b: int, effect_sd: float, alpha: float = ALPHA, sims: int = 2000, seed: int = 0) -> float:
    """Power of the one-sided Mann–Whitney test at ``alpha`` with ``n_a`` vs ``n_b`` seeds against a
    normal shift of ``effect_sd`` standard deviations (:func:`mjxgait.study.stats.power`, ``sims`` draws)."""
    return study_stats.power("mann_whitney", n_a, effect_sd, alpha=alpha, alternative="greater", n_y=n_b, sims=sims,
                             seed=seed)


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


def _counts(v: Verdict) -> str:
    """A binomial verdict's k of n (its computed statistic where it is not testable)."""
    s = v.numbers.get("statistic", v)
    return f"{round(s.estimate * s.n)} of {s.n}" if s.n else "none"


def other_claims_text(exps: dict, runs: dict) -> str:
    """The other claims' sections (Markdown): 10 m/min, the hand-built gaits, the initial draws, higher
    steps on the rods, crawl-trot hybrids, the trot's dragged leg, batch 1 vs batch B; each by the study rules
    (:mod:`.claims`), its statistic beside."""
    c10, dr, steps = claim_over_10m(exps), claim_draws(exps), claim_higher_steps(exps)
    v4, v5, v6, v7, v8, v9, v10 = (verdict_4(exps), verdict_5(exps), verdict_6(exps, runs), verdict_7(exps),
                                   verdict_8(exps), verdict_9(exps), verdict_10(runs))
    pace, trot = exps["openr-pace"], exps["openr-trot"]
    falls = (f"pace {100 * v6.numbers['shares'][0]:.0f} % of {v6.n} draws fall, trot {100 * v6.numbers['shares'][1]:.0f} %; "
             f"odds ratio {v6.estimate:.2g} [{v6.ci[0]:.2g}, {v6.ci[1]:.2g}], Fisher p = {fmt(v6.p)}. " if "shares" in v6.numbers
             else "not in this folder (no falls step). ")
    hand = "; ".join(f"{g}: median {_shift(v, signed=False)}, fitness median {v.numbers['fitness_median']:.0f} — "
                     f"**{v.verdict}**{_why(v)}" for g, v in zip(("pace", "trot"), v5))
    pace_drag = v9.numbers.get("pace")
    if "fitness" in v10.numbers:
        f10, (mb, m1) = v10.numbers["fitness"], v10.numbers["medians"]
        batch = (f"Statistic (the study rules, `claims.CLAIM_10`): each seed's final best re-walked on "
                 f"{runs['batch1/rescore_speed'].shape[1]} fresh trials (mean noise-free speed), {v10.n} seeds x "
                 f"{int(runs['batch1/evaluations_budget'])} evaluations each, batch {int(runs['batchB/batch'])} vs 1, paired "
                 f"by seed: medians {mb:.0f} vs {m1:.0f} cm/min, B − 1 {_shift(v10)} (TOST within ±{C.CLAIM_10.margin:g}, "
                 f"the 90 % Hodges–Lehmann interval). Beside it, the re-scored fitness (noisy trials): B − 1 {f10.diff:+.0f} "
                 f"[{f10.lo:+.0f}, {f10.hi:+.0f}]. Verdict: **{v10.verdict}** ({v10.why}).")
    else:
        batch = f"Not in these runs. Verdict: **{v10.verdict}** — {v10.why}."
    lines = [
        "### (4) Over 10 m/min (§III, abstract)",
        f"Statistic (the study rules, `claims.CLAIM_4`): each pace seed's best walked again alone, noise-free, against "
        f"1000 cm/min (Wilcoxon, two-sided p < 0.05 above it): median {_shift(v4, signed=False)}; fastest seed "
        f"{rewalked(pace).max():.0f} cm/min (trot {rewalked(trot).max():.0f}). Beside it, one trial's walk of each best: "
        f"{_os(c10)}. Verdict: **{v4.verdict}**{_why(v4)}.",
        "### (5) Better than the hand-built gaits (§III: crawl 500, fast crawl 600 cm/min)",
        f"Statistic (the study rules, `claims.CLAIM_5`, one claim per gait): each seed's best walked again alone, "
        f"noise-free, against {C.HAND_BUILT_CM_MIN:.0f} cm/min (Wilcoxon, two-sided p < 0.05 above it); {hand}. "
        f"Verdict (both gaits): **{overall(v5)}**.",
        "### (6) Random pace draws fall more often (§II-D: 84 draws for 30 standing paces)",
        f"Statistic (the study rules, `claims.CLAIM_6`): random initial draws walked once, fallen by the torso "
        f"height/tilt rule, pace vs trot (Fisher exact, the odds ratio): {falls}Beside it, the initial draws per seed to "
        f"fill the population (a non-positive score counted as a fall), pace vs trot: pace median {np.median(dr.a):.0f}, "
        f"trot {np.median(dr.b):.0f}; difference {dr.diff:+.0f} [{dr.lo:+.0f}, {dr.hi:+.0f}], Mann–Whitney p = {fmt(dr.p)}. "
        f"Verdict: **{v6.verdict}**{_why(v6)}.",
        "### (7) Higher steps on the obstructed carpet (§IV)",
        f"Statistic (the study rules, `claims.CLAIM_7`): mean of front and rear swing height of each seed's best, "
        f"obstructed vs regular (mm; Hodges–Lehmann shift, two-sided Mann–Whitney p < 0.05 above 0): {_shift(v7, spec='.1f')}; "
        f"medians {np.median(steps.a):.1f} vs {np.median(steps.b):.1f} mm, difference {steps.diff:+.1f} [{steps.lo:+.1f}, "
        f"{steps.hi:+.1f}] (bootstrap). Verdict: **{v7.verdict}** ({v7.why}).",
        "### (8) Regular-carpet gaits halfway between a crawl and a trot (§IV)",
        f"Statistic (the study rules, `claims.CLAIM_8`): regular-run bests with L-R in [{HYBRID_LR[0]}, {HYBRID_LR[1]}] "
        f"and F-H in ({HYBRID_FH[0]}, {HYBRID_FH[1]}) (trot 0.5 / 0.5, crawl 0.5 / 0.75): {_counts(v8)}, share "
        f"{_shift(v8, signed=False, spec='.2f')}, against {100 * C.HYBRID_PRIOR:.0f} % under the initial draw (exact binomial; "
        f"the run's own initial ranges give {100 * v8.numbers['prior_from_ranges']:.0f} %). Verdict: **{v8.verdict}** ({v8.why}).",
        "### (9) The evolved trot drags a third leg (§III)",
        f"Statistic (the study rules, `claims.CLAIM_9`): trot bests walked again alone with a paw on the ground in >= "
        f"{100 * C.DRAG_CONTACT:.0f} % of the control steps: {_counts(v9)}, share {_shift(v9, signed=False, spec='.2f')} "
        f"against one half (exact binomial)"
        + (f"; beside it, the pace bests: {pace_drag[0]} of {pace_drag[1]}" if pace_drag else "")
        + f". Verdict: **{v9.verdict}**{_why(v9)}.",
        "### (10) Batch B vs batch 1 on the noisy fitness (ours: §II-D's sequence vs parallel steps)",
        batch,
    ]
    return "\n\n".join(lines)


def all_verdicts(exps: dict, runs: dict, t6: "Table6") -> dict[str, str]:
    """Every claim's verdict by name, in the summary's order, each by the study rules (:mod:`.claims`)."""
    return {"(1) pace faster than trot on the OPEN-R": verdict_1(exps).verdict,
            "(2) obstructed-carpet gait more robust on every surface": overall(verdict_2(t6)),
            "(3) the seeded run faster still": verdict_3(exps).verdict,
            "(4) over 10 m/min": verdict_4(exps).verdict,
            "(5) better than the hand-built crawl (pace and trot)": overall(verdict_5(exps)),
            "(6) random pace draws fall more often": verdict_6(exps, runs).verdict,
            "(7) higher steps on the obstructed carpet": verdict_7(exps).verdict,
            "(8) regular-carpet gaits crawl-trot hybrids": verdict_8(exps).verdict,
            "(9) the trot drags a third leg": verdict_9(exps).verdict,
            "(10) batch B as good as batch 1 (ours)": verdict_10(runs).verdict}


def claims_table(exps: dict, runs: dict, t6: "Table6") -> str:
    """Every claim with its statistic and verdict in one Markdown table (cm/min), from the runs."""
    v1, v2, v3, v4, v6 = verdict_1(exps), verdict_2(t6), verdict_3(exps), verdict_4(exps), verdict_6(exps, runs)
    v5, v7, v8, v9, v10 = verdict_5(exps), verdict_7(exps), verdict_8(exps), verdict_9(exps), verdict_10(runs)
    c1, c3, dr = v1.numbers["fitness"], v3.numbers["fitness"], v6.numbers["draws"]
    pace4 = rewalked(exps["openr-pace"])
    falls = (f"falls pace {100 * v6.numbers['shares'][0]:.0f} % vs trot {100 * v6.numbers['shares'][1]:.0f} %, odds ratio "
             f"{v6.estimate:.2g} [{v6.ci[0]:.2g}, {v6.ci[1]:.2g}], p = {fmt(v6.p)}, n = {v6.n} draws each; "
             if "shares" in v6.numbers else "")
    hand = "; ".join(f"{g} median {_shift(v, signed=False)}, {v.verdict}{_why(v)}" for g, v in zip(("pace", "trot"), v5))
    pace9 = v9.numbers.get("pace")
    batch = (f"re-walked B − 1 {_shift(v10)} (margin ±{C.CLAIM_10.margin:g}); fitness B − 1 {v10.numbers['fitness'].diff:+.0f} "
             f"[{v10.numbers['fitness'].lo:+.0f}, {v10.numbers['fitness'].hi:+.0f}]" if "fitness" in v10.numbers
             else f"not run{_why(v10)}")
    rows = [
        ("(1) pace faster than trot (OPEN-R)", f"re-walked pace − trot {_shift(v1)}; fitness at budget {c1.diff:+.0f} "
         f"[{c1.lo:+.0f}, {c1.hi:+.0f}]{_why(v1)}", v1.verdict),
        ("(2) obstructed gait more robust, every surface", "re-walked obstructed − regular, office carpet "
         f"{_shift(v2[0])}; " + ", ".join(f"{s.split('_')[0]} {v.verdict}" for s, v in zip(SURFACES, v2)), overall(v2)),
        ("(3) seeded run faster still", f"re-walked seeded − obstructed {_shift(v3)}; fitness {c3.diff:+.0f} [{c3.lo:+.0f}, "
         f"{c3.hi:+.0f}], p = {fmt(c3.p)}", v3.verdict),
        ("(4) over 10 m/min", f"re-walked pace bests median {_shift(v4, signed=False)} vs 1000, fastest "
         f"{np.max(pace4):.0f}; fitness median {v4.numbers['fitness_median']:.0f}{_why(v4)}", v4.verdict),
        ("(5) beats the hand-built crawl (600)", f"re-walked bests vs 600: {hand}", overall(v5)),
        ("(6) pace draws fall more often", f"{falls}initial draws (non-positive scores) pace − trot {dr.diff:+.0f} "
         f"[{dr.lo:+.0f}, {dr.hi:+.0f}], p = {fmt(dr.p)}{_why(v6)}", v6.verdict),
        ("(7) higher steps on the rods", f"swing height (mm) obstructed − regular {_shift(v7, spec='.1f')}", v7.verdict),
        ("(8) crawl–trot hybrids on the regular carpet", f"{_counts(v8)} in the box, share {_shift(v8, signed=False, spec='.2f')} "
         f"vs {100 * C.HYBRID_PRIOR:.0f} % prior", v8.verdict),
        ("(9) the trot drags a third leg", f"re-walked trot bests dragging {_counts(v9)}, share "
         f"{_shift(v9, signed=False, spec='.2f')} vs one half" + (f" (pace {pace9[0]} of {pace9[1]})" if pace9 else "")
         + _why(v9), v9.verdict),
        ("(10) batch B as good as batch 1 (ours)", batch, v10.verdict),
    ]
    return ("| claim | statistic (cm/min unless stated; [95 % CI]: Hodges–Lehmann / order-statistic / exact binomial and "
            "odds-ratio intervals, claim 10 the 90 % TOST interval; the fitness beside: bootstrap) | verdict |\n|---|---|---|\n") + "\n".join(
        f"| {a} | {b} | **{c}** |" for a, b, c in rows)


def readme_text(runs: dict, folder: str = DECISIVE) -> str:
    """The hornby2005 results block of its documentation page, generated from the study folder ``folder``
    (tests/test_hornby2005_study.py checks that docs/papers/hornby2005.md holds it): one line per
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
    return (f"Stored runs (`{folder}/`):\n\n{budgets}\n\nEvolution after the fill (§III; the median best's change "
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

