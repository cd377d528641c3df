"""The kawai analysis (Kawai et al., RoboCup 2012, §4-5, Fig. 5-7): the landscape statistics, the
tables, texts, verdicts and summary, and the figures, as small functions of the flat runs dict
(:func:`.landscapes.load_runs` of a study folder; keys ``prefix/label/field``, :func:`group`).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from mjxgait.landscape import grid_shape
from mjxgait.papers.kawai.experiment import PAPER_OPTIMUM, PAPER_OPTIMUM_CM, space
from mjxgait.papers.kawai.landscapes import T, table_value  # noqa: F401  (table_value: the notebook's)


def budget_line(budget_, backend: str) -> str:
    """The notebook's budget line (``budget_``: a :class:`.study.Budget`)."""
    return (f"budget: {budget_.seeds} landscapes, PSO {budget_.pso_runs} runs per start, {budget_.random_starts} "
            f"random starts, {budget_.iterations} iterations, {budget_.trials} trials, live {budget_.live_iterations} "
            f"iterations; backend {backend}")


def group(runs: dict, prefix: str, fields: bool = True) -> dict:
    """``{label: {field: array}}`` of the keys ``prefix/label/field``, in the runs file's order;
    ``fields=False``: ``{label: array}`` of the keys ``prefix/label`` (a label may hold "/", as
    "no-load speed 7.0 rad/s")."""
    out = {}
    for k, a in runs.items():
        head, _, rest = k.partition("/")
        if head != prefix or not rest:
            continue
        if not fields:
            out[rest] = a
            continue
        label, _, field = rest.rpartition("/")
        if not label:
            raise ValueError(f"runs key {k!r} has no field after its label")
        out.setdefault(label, {})[field] = a
    return out


def landscapes(runs: dict) -> np.ndarray:
    """The (L, 512) recorded landscapes of a runs file (an older file's one or two: ``landscape``,
    ``landscape2``)."""
    if "landscapes" in runs:
        return np.asarray(runs["landscapes"])
    return np.stack([runs["landscape"], runs["landscape2"]])


def grid(fitness_) -> np.ndarray:
    """The (8, 8, 8) landscape ``G[t_s + 5, t_w + 5, t_k + 5]`` of a recorded (512,) table."""
    return np.asarray(fitness_).reshape(grid_shape(space()))


def sync_curve(grid_: np.ndarray) -> np.ndarray:
    """The synchronised objective t_s = t_w = t_k = t_init (§5.1, Fig. 7a): the grid's diagonal (8,)."""
    return np.array([grid_[i, i, i] for i in range(len(grid_))])


def local_maxima(sync: np.ndarray, t=T) -> list[int]:
    """The t_init of the local maxima of the synchronised curve (§5.1: the paper finds -1 and -5):
    positive, above the left neighbour and not below the right one (ends count one-sided)."""
    n = len(sync)
    return [int(t[i]) for i in range(n) if sync[i] > 0 and (i == 0 or sync[i] > sync[i - 1])
            and (i == n - 1 or sync[i] >= sync[i + 1])]


def held_out(fitness_: np.ndarray) -> dict:
    """The held-out synchronised-curve check on a full (512,) landscape: its local maxima (:func:`local_maxima`) against the paper's (-1, -5)."""
    from mjxgait.papers.kawai.identify import PAPER_SYNC_MAXIMA

    sync = sync_curve(grid(fitness_))
    mx = local_maxima(sync)
    return {"sync_curve_cm": [round(float(v), 1) for v in sync], "sync_maxima": mx,
            "sync_maxima_match": bool(set(PAPER_SYNC_MAXIMA) <= set(mx))}


@dataclasses.dataclass(frozen=True)
class LandscapeStats:
    """The landscape's statistics (§5.2, Fig. 7); distances in cm."""

    best_x: tuple[int, ...]  # our global optimum
    best_f: float
    paper_opt: float  # our value at the paper's optimum (-1, -1, 1)
    second: float  # the runner-up value
    sync: np.ndarray  # (8,) synchronised curve
    best_sync: int  # t_init of its maximum
    local_max: list  # its local maxima
    repeat: bool  # a second, independent landscape was recorded
    noise_sd: float  # sd of one table entry (from the two landscapes)
    r_repeat: float  # correlation of the two landscapes
    best_x2: tuple[int, ...]  # landscape 2's optimum
    best_f2: float
    nonpositive: int = 0  # entries <= 0 cm (the ball lands at or behind the toe)
    negative: int = 0  # entries < 0 cm (clipped to 0 before issue 25)


def landscape_stats(points: np.ndarray, fitness_: np.ndarray, fitness2: np.ndarray) -> LandscapeStats:
    """Statistics of a recorded landscape and its repeat (``fitness2`` equal to ``fitness_``: none)."""
    i, i2 = int(np.argmax(fitness_)), int(np.argmax(fitness2))
    sync = sync_curve(grid(fitness_))
    return LandscapeStats(
        best_x=tuple(int(v) for v in points[i]), best_f=float(fitness_[i]),
        paper_opt=table_value(points, fitness_, PAPER_OPTIMUM), second=np.sort(fitness_)[-2], sync=sync,
        best_sync=int(T[np.argmax(sync)]), local_max=local_maxima(sync),
        repeat=not np.array_equal(fitness_, fitness2), noise_sd=np.std(fitness_ - fitness2) / np.sqrt(2),
        r_repeat=np.corrcoef(fitness_, fitness2)[0, 1], best_x2=tuple(int(v) for v in points[i2]),
        best_f2=float(fitness2[i2]), nonpositive=int(np.sum(fitness_ <= 0)), negative=int(np.sum(fitness_ < 0)))


def all_stats(runs: dict) -> list[LandscapeStats]:
    """:func:`landscape_stats` of every recorded landscape (each against the next as its repeat)."""
    lands = landscapes(runs)
    return [landscape_stats(runs["points"], f, lands[(l + 1) % len(lands)]) for l, f in enumerate(lands)]


def landscape_text(st: LandscapeStats, trials: int, wall_s: float, invalid: int | None) -> str:
    """The landscape's printed lines (``invalid`` None: the runs file does not record it)."""
    inv = "not recorded" if invalid is None else int(invalid)
    lines = [f"512 timings x {trials} trials in {wall_s:.1f} s (one batch); invalid: {inv}",
             f"global optimum {st.best_x} = {st.best_f:.1f} cm (paper: (-1, -1, 1) = 59 cm; ours there: "
             f"{st.paper_opt:.1f} cm); runner-up {st.second:.1f} cm",
             f"synchronised curve t_init -5..2: {np.round(np.asarray(st.sync, np.float64), 1).tolist()} cm",
             f"entries <= 0 cm: {st.nonpositive} (< 0, behind the toe: {st.negative})"]
    if st.repeat:
        lines += [f"repeatability: sd of one table entry {st.noise_sd:.1f} cm, correlation of two landscapes {st.r_repeat:.3f}",
                  f"landscape 2 optimum: {st.best_x2} = {st.best_f2:.1f} cm"]
    lines.append(f"local maxima of the synchronised curve at t_init = {st.local_max}")
    return "\n".join(lines)


def landscapes_table(stats: list[LandscapeStats]) -> str:
    """One Markdown row per recorded landscape: optimum, its distance, the paper optimum's, the
    synchronised curve's best t_init and local maxima, entries <= 0."""
    rows = ["| landscape | optimum | its distance (cm) | at (-1, -1, 1) (cm) | sync best t_init | sync local maxima | entries <= 0 |",
            "|---|---|---|---|---|---|---|"]
    for l, st in enumerate(stats):
        rows.append(f"| {l + 1} | {st.best_x} | {st.best_f:.1f} | {st.paper_opt:.1f} | {st.best_sync} | {st.local_max} | "
                    f"{st.nonpositive} |")
    return "\n".join(rows)


def release_rows(runs: dict) -> list[dict]:
    """The release-model sensitivity (issue 25): per hand opening, its delay after the elbow
    command, the landscape's optimum and distance, the paper optimum's distance, entries <= 0."""
    rel = group(runs, "release", fields=False)
    if not rel:
        return []
    out = []
    for a, dly, f in zip(rel["open_deg"], rel["delay_s"], rel["fitness"]):
        i = int(np.argmax(f))
        out.append({"open_deg": float(a), "delay_ms": 1000.0 * float(dly),
                    "best_x": tuple(int(v) for v in runs["points"][i]), "best_f": float(f[i]),
                    "paper_opt": table_value(runs["points"], f, PAPER_OPTIMUM), "nonpositive": int(np.sum(f <= 0)),
                    "negative": int(np.sum(f < 0)), "sync_max": local_maxima(sync_curve(grid(f)))})
    return out


def release_table(rows: list[dict], chosen: float) -> str:
    """:func:`release_rows` as Markdown (``chosen``: the config's opening, marked)."""
    out = ["| hand opening at release (deg) | delay after the elbow command (ms) | optimum | its distance (cm) | "
           "at (-1, -1, 1) (cm) | entries <= 0 (< 0) | sync local maxima |", "|---|---|---|---|---|---|---|"]
    for r in rows:
        mark = " (ours)" if r["open_deg"] == chosen else (" (release at the command)" if r["open_deg"] == 0 else "")
        out.append(f"| {r['open_deg']:g}{mark} | {r['delay_ms']:.1f} | {r['best_x']} | {r['best_f']:.1f} | "
                   f"{r['paper_opt']:.1f} | {r['nonpositive']} ({r['negative']}) | {r['sync_max']} |")
    return "\n".join(out)


def falls_text(runs: dict) -> str:
    """How the simulated throws end (``falls/``): the robot falls in almost every throw."""
    f = group(runs, "falls", fields=False)
    if not f:
        return "falls not recorded (Budget.falls is off)"
    fell, ft, lt = np.asarray(f["fell"]), np.asarray(f["fall_time"]), np.asarray(f["landing_time"])
    landed = np.asarray(f["landed"]) if "landed" in f else np.ones_like(fell)
    after = fell & landed & (ft > lt)
    return (f"the robot falls in {int(fell.sum())} of {len(fell)} noiseless throws within the rollout: {int(after.sum())} "
            f"after the ball's first landing ({100 * after.mean():.1f} % of throws), {int((fell & ~after).sum())} before it "
            f"(median fall {np.median(ft[fell]):.2f} s, landing {np.median(lt):.2f} s after the start)")


def _mean(a) -> float:
    return float(np.mean(a))


def bars_table(bars: dict, best_f) -> str:
    """Fig. 6's bars over all recorded landscapes (Markdown): both trial counts (distinct timings /
    every evaluation; mean over runs and landscapes, then the range of the per-landscape means),
    distance mean ± sd (over all runs), its mean per-landscape sd, the share of runs that found
    their landscape's optimum ``best_f`` (L,) and that stopped themselves."""
    best_f = np.asarray(best_f, np.float64)
    rows = ["| method | start | runs x landscapes | distinct timings (range over landscapes) | all evaluations (range) | "
            "distance cm (mean ± sd) | sd within a landscape | found the optimum | stopped itself |",
            "|---|---|---|---|---|---|---|---|---|"]
    for k, v in bars.items():
        ev, ea, f = (np.asarray(v[n], np.float64) for n in ("evaluations", "evaluations_all", "best_f"))
        start = "uniform (existing)" if k.startswith("PSO") else ("normal (proposed)" if "PSO" in k else "t_init")
        found = np.mean(f >= best_f[:, None] - 1e-4)
        rows.append(f"| {k} | {start} | {f.shape[1]} x {f.shape[0]} | {ev.mean():.1f} ({ev.mean(1).min():.1f}–{ev.mean(1).max():.1f}) | "
                    f"{ea.mean():.1f} ({ea.mean(1).min():.1f}–{ea.mean(1).max():.1f}) | {f.mean():.1f} ± {f.std():.1f} | "
                    f"{f.std(1).mean():.1f} | {found:.0%} | {np.mean(v['done']):.0%} |")
    return "\n".join(rows)


def sync_stage_table(sync_stage: dict, best_sync) -> str:
    """Where stage 1 alone ends (§5.1): at the landscape's best t_init, at -5 (the paper's PSO trap) or
    elsewhere, over all landscapes (``best_sync`` (L,))."""
    best = np.asarray(best_sync)[:, None]
    rows = ["| stage-1 optimizer | runs x landscapes | ends at its landscape's best t_init | ends at -5 | ends elsewhere | trials |",
            "|---|---|---|---|---|---|"]
    for k, v in sync_stage.items():
        t = np.asarray(v["t_init"])
        rows.append(f"| {k} | {t.shape[1]} x {t.shape[0]} | {np.mean(t == best):.0%} | {np.mean(t == -5):.0%} | "
                    f"{np.mean((t != best) & (t != -5)):.0%} | {v['evaluations'].mean():.1f} |")
    return "\n".join(rows)


def live_text(live: dict) -> str:
    """The live runs' lines: trials (distinct timings) and distance mean ± sd, the table value of the
    live best, the share that stopped itself, wall time."""
    return "\n".join(
        f"{k:12s} live: trials {v['evaluations'].mean():.1f} ± {v['evaluations'].std():.1f}, best {v['best_f'].mean():.1f} ± "
        f"{v['best_f'].std():.1f} cm (table value of that timing {v['table_f'].mean():.1f} cm), stopped itself "
        f"{v['done'].mean():.0%}, {float(v['wall_s']):.0f} s" for k, v in live.items())


def sensitivity_text(sens: dict, trials: int, unstable: int | None) -> str:
    """The sensitivity study's printed line (``unstable`` None: not recorded)."""
    n = len(next(iter(sens.values())))
    u = "not recorded" if unstable is None else int(unstable)
    return f"{len(sens)} cases x {n} timings x {trials} trials in one rollout; unstable simulations: {u}"


def sensitivity_table(sens: dict) -> str:
    """The synchronised curve per changed constant, its best t_init and best distance (Markdown)."""
    rows = ["| case | synchronised curve t_init = -5 ... 2 (cm) | best t_init | best (cm) |", "|---|---|---|---|"]
    for k, c in sens.items():
        rows.append(f"| {k} | {' / '.join(f'{v:.0f}' for v in c)} | {int(T[np.argmax(c)])} | {c.max():.1f} |")
    return "\n".join(rows)


# --- verdicts -----------------------------------------------------------------------------------

def world_checks(runs: dict, table: np.ndarray) -> dict:
    """The world checks of one recorded landscape (:mod:`.claims`): ``targets`` — the
    identification's fitted targets (:func:`.identify.targets`) with the runs' noiseless fall record
    (``falls/``; not recorded: the check is not run), ``sync_max_at_-5`` — a local maximum of the
    synchronised curve at -5 (the stage-1 trap's premise)."""
    from mjxgait.papers.kawai import identify

    out = {"sync_max_at_-5": -5 in local_maxima(sync_curve(grid(table)))}
    f = group(runs, "falls", fields=False)
    if f:
        th = {k: np.asarray(f[k])[None, :, None] for k in ("fell", "fall_time", "landed")}
        th["landing_time"] = np.asarray(f["landing_time"])[None, :, None]
        out["targets"] = identify.targets(np.asarray(table, np.float64), float(identify.falls(th)["after"][0]))["met"]
    return out


def verdicts(runs: dict) -> dict[str, dict]:
    """Every claim of :data:`.claims.CLAIMS` judged on every recorded landscape (:func:`.claims.judge_world`:
    the study layer's tests, ties as ties), with :func:`world_checks`. Returns ``{landscape name:
    {claim id: mjxgait.study.Verdict}}``; a claim whose bars were not run is not testable."""
    from mjxgait.papers.kawai import claims

    lands = landscapes(runs)
    bars, sync = group(runs, "bars"), group(runs, "sync_stage")
    out = {}
    for l, table in enumerate(lands):
        b = {k: {f: np.asarray(a)[l] for f, a in v.items()} for k, v in bars.items()}
        st = {k: {f: np.asarray(a)[l] for f, a in v.items()} for k, v in sync.items()} or None
        out[f"landscape {l + 1}"] = claims.judge_world(np.asarray(table, np.float64), b, world_checks(runs, table), st)
    return out


def across(per: dict) -> dict:
    """``{claim id: (verdict across the landscapes, [verdict per landscape])}`` (:func:`.claims.robust`)."""
    from mjxgait.papers.kawai import claims

    ids = [c.id for c in claims.CLAIMS if any(c.id in v for v in per.values())]
    return {cid: (claims.robust([v[cid] for v in per.values() if cid in v]), [v[cid].verdict for v in per.values() if cid in v])
            for cid in ids}


def summary(runs: dict) -> str:
    """The notebook's closing note: the verdict × landscape table, then one bullet per claim with
    the paper's words, the statistic, the test and the first landscape's reason."""
    from mjxgait.papers.kawai import claims

    per = verdicts(runs)
    n_l = len(landscapes(runs))
    live = group(runs, "live")
    lines = [f"### Summary (device: {runs['device']}; backend {runs.get('backend', '?')}; {n_l} landscapes x 512 timings x "
             f"{int(runs['trials'])} trials; PSO {int(runs['pso_runs'])} runs per start, {int(runs['random_starts'])} random "
             f"starts, {int(runs['iterations'])} iterations" + (f"; live {int(runs['live_iterations'])} iterations" if live else "")
             + ")", "",
             f"Release model: the hands let the ball go {float(runs['release_open_deg']):g} deg open, "
             f"{1000 * float(runs['release_delay_s']):.1f} ms after the elbow command; landing distance signed (behind the toe < 0). "
             "Every claim is judged per landscape through the study layer (`mjxgait.papers.kawai.claims`: signed-rank, "
             "rank-sum and binomial tests, ties as ties) and needs the world check `targets` (the identification's fitted "
             "targets, `scripts/identify_kawai.py`).", "", claims.world_table(per), ""]
    first = next(iter(per.values()))
    for cid, (v, _) in across(per).items():
        c = claims.BY_ID[cid]
        lines.append(f"* **{c.paper_text}: {v}**. Statistic: {c.statistic} ({c.test}, {c.alternative}). "
                     f"Landscape 1: {first[cid].why}.")
    return "\n".join(lines)


def verdict_lines(runs: dict) -> list[str]:
    """One Markdown bullet per claim: ``* <paper text>: **<verdict across landscapes>** (<per landscape>)``."""
    from mjxgait.papers.kawai import claims

    def each_text(each):
        return f"on all {len(each)} landscapes" if len(set(each)) == 1 else ", ".join(each)

    return [f"* {claims.BY_ID[cid].paper_text}: **{v}** ({each_text(each)})" for cid, (v, each) in across(verdicts(runs)).items()]


def readme_blocks(runs: dict) -> list[str]:
    """The text blocks the README's kawai section reproduces verbatim from the stored runs
    (``tests/test_kawai_study.py`` checks each is there): the landscapes table, the release-model
    table, the falls line, the bars table, the live runs and the verdict list."""
    stats = all_stats(runs)
    blocks = [landscapes_table(stats)]
    rows = release_rows(runs)
    if rows:
        blocks.append(release_table(rows, float(runs["release_open_deg"])))
    if group(runs, "falls", fields=False):
        blocks.append(falls_text(runs))
    blocks.append(bars_table(group(runs, "bars"), [s.best_f for s in stats]))
    live = group(runs, "live")
    if live:
        blocks += [" ".join(ln.split(", stopped itself")[0].split()) for ln in live_text(live).splitlines()]
    blocks += verdict_lines(runs)
    return blocks


def landscape_figure(grid_: np.ndarray, grid2: np.ndarray, st: LandscapeStats):
    """Fig. 7 analogue: (a) the synchronised curve of two landscapes, (b) t_s-t_k slices at our
    optimum's t_w and at the paper's t_w = -1."""
    import matplotlib.pyplot as plt

    best_x, best_f = st.best_x, st.best_f
    fig, ax = plt.subplots(1, 3, figsize=(13, 3.6))
    ax[0].plot(T, st.sync, "o-", label="landscape 1 (mean of trials)")
    ax[0].plot(T, sync_curve(grid2), "x--", color="0.5", label="landscape 2")
    ax[0].axvline(-1, color="tab:red", ls=":", label="paper's best t_init (-1)")
    ax[0].axhline(0, color="k", lw=0.5)
    ax[0].set_xlabel("t_init (steps of 1/30 s)")
    ax[0].set_ylabel("throw distance (cm)")
    ax[0].set_title("(a) synchronised: t_s = t_w = t_k")
    ax[0].legend(fontsize=7)
    ax[0].grid(alpha=0.3)
    lo = float(np.min(grid_))
    for a, (j, name) in zip(ax[1:], [(best_x[1] + 5, f"t_w = {best_x[1]} (our optimum's)"), (4, "t_w = -1 (paper's Fig. 7b)")]):
        im = a.imshow(grid_[:, j, :].T, origin="lower", extent=[-5.5, 2.5, -5.5, 2.5], cmap="viridis", vmin=lo, vmax=best_f)
        a.set_xlabel("t_s")
        a.set_ylabel("t_k")
        a.set_title(f"(b) {name}")
        a.plot(*PAPER_OPTIMUM[::2], "r+", ms=12, mew=2, label="paper's optimum")
        if j == best_x[1] + 5:
            a.plot(best_x[0], best_x[2], "w*", ms=12, label="our optimum")
        a.legend(fontsize=7, loc="upper left")
    fig.colorbar(im, ax=ax[1:], label="cm")
    return fig


def fig6_figure(bars: dict, best_f):
    """Fig. 6 analogue over all landscapes: trials (both counts) and distance per bar (mean ± sd
    over all runs)."""
    import matplotlib.pyplot as plt

    labels = list(bars)
    fig, ax = plt.subplots(1, 2, figsize=(13, 3.8))
    xs = np.arange(len(labels))
    for off, c, col, name in ((-0.2, "evaluations", "tab:pink", "distinct timings"), (0.2, "evaluations_all", "tab:purple", "all evaluations")):
        ax[0].bar(xs + off, [np.mean(bars[k][c]) for k in labels], 0.4, yerr=[np.std(bars[k][c]) for k in labels],
                  color=col, capsize=3, label=name)
    ax[0].set_ylabel("number of trials")
    ax[0].legend(fontsize=7)
    ax[1].bar(xs, [np.mean(bars[k]["best_f"]) for k in labels], yerr=[np.std(bars[k]["best_f"]) for k in labels],
              color="tab:blue", capsize=3)
    ax[1].axhline(float(np.mean(best_f)), color="k", ls="--", lw=1, label=f"our global optima (mean {np.mean(best_f):.0f} cm)")
    ax[1].axhline(PAPER_OPTIMUM_CM, color="tab:red", ls=":", lw=1, label="paper's optimum (59 cm)")
    ax[1].set_ylabel("throw distance (cm)")
    ax[1].legend(fontsize=7)
    for a in ax:
        a.set_xticks(xs, labels, rotation=35, ha="right", fontsize=8)
        a.grid(alpha=0.3, axis="y")
    fig.suptitle("Fig. 6 analogue (offline on every recorded table)")
    fig.tight_layout()
    return fig
