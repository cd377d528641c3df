"""The niehaus2007 analysis: small functions over a study folder that return numbers, Markdown tables, verdict
lines and figures; ``notebooks/niehaus2007.ipynb`` only calls them.

:func:`.records.load_runs` (re-exported here) reads a study folder into one flat record keyed as the earlier runs
files were, so every function below reads the stored runs as it did before the study moved onto the layer.
:func:`verdicts` judges every claim of :data:`.study.CLAIMS` on the layer (holds / fails / inconclusive / not
testable, ``../shared/STUDY_RULES.md``); :func:`folder_results` is the docs page's results block of a study folder.
"""

from __future__ import annotations

import dataclasses
import pathlib

import jax
import numpy as np

from mjxgait import results, robots
from mjxgait.papers.niehaus2007 import gait
from mjxgait.papers.niehaus2007.config import DIRECTIONS, MARGIN_MM
from mjxgait.papers.niehaus2007.experiment import NOISE_DEG, space, walk_evaluate, walk_simulator, walk_vector
from mjxgait.papers.niehaus2007.study import (CELLS, CLAIM3, CLAIM3_BAND, CLAIM_1A, CLAIM_1B, CLAIM_2A, CLAIM_2B,
                                              CLAIM_2C, CLAIM_4A, CLAIM_4B, CLAIM_5, CLAIM_6, CLAIM_7A, CLAIM_7B,
                                              CONVERGED_AT, EQUAL_EVALUATIONS, REFERENCE, SPEED_CM_S, cell_name,
                                              claim_at)
from mjxgait.study import judge, markdown, not_testable, stats
from mjxgait.papers.niehaus2007.records import (EVALUATION, load_runs, margin_at, nearest_axis,  # noqa: F401
                                                reported_best, reported_best_fitness, run_margin, seed_bests)
from mjxgait.study.runs_file import other_backend

PAPER_TABLE3: dict[float, tuple[float, float, float, float]] = {
    0.0: (140.1, 12.027, 100, 152), 90.0: (89.1, 14.072, 54, 109), 180.0: (84.1, 5.938, 68, 91),
    -45.0: (89.47, 9.677, 64, 105), -135.0: (70.87, 12.998, 36, 83)}
"""Table III: per direction (mean, sd, min, max) cm of the 30 re-runs of the best set on the real robot."""
PAPER_BEST_CM = {0.0: 150.0, 90.0: 96.0}
"""Table II: the best fitness of the 0 and 90 deg runs (the paper's mean / best: 0.93 and 0.93)."""
PAPER_FORWARD_SPEED_CM_S = 17.0
"""sec. VII: the best forward set's top speed, about 17 cm/s."""
def cv(f) -> float:
    """sd (ddof 1) / mean of re-runs (the scatter Table III shows; inf for a zero mean)."""
    f = np.asarray(f, np.float64)
    m = f.mean()
    return float(f.std(ddof=1) / m) if m > 0 and len(f) > 1 else float("inf")


def noise_markdown(levels, res: dict, paper_cv: dict) -> str:
    """The noise curve: per set and noise level the re-runs' mean, sd, sd / mean (the paper's beside) and
    mean / max. ``res``: ``{(set, level): (n,) cm}``."""
    rows = ["| set | noise (deg) | mean (cm) | sd | sd / mean | paper sd / mean | mean / max |", "|---|---|---|---|---|---|---|"]
    for (name, lv), f in res.items():
        pc = paper_cv.get(name)
        rows.append(f"| {name} | {lv:g} | {np.mean(f):.1f} | {np.std(f, ddof=1) if len(f) > 1 else 0:.1f} | "
                    f"{cv(f):.3f} | {'' if pc is None else f'{pc:.3f}'} | {np.mean(f) / max(np.max(f), 1e-9):.2f} |")
    return "\n".join(rows)


def stored_directions(runs: dict) -> list[float]:
    """The directions of :data:`DIRECTIONS` whose optimisation is stored, in the paper's order."""
    return [d for d in DIRECTIONS if f"dir{d:g}_best" in runs]


def budget_lines(runs: dict) -> list[str]:
    """What the stored runs are: budgets, iterations done (a shortened run says so), devices and walls."""
    lines = []
    if "optimise_device" in runs:
        it, planned = int(runs["iterations"]), int(runs["planned_iterations"])
        sit, splanned = int(runs["study_iterations"]), int(runs["planned_study_iterations"])
        short = lambda a, b: "" if a == b else f" (SHORTENED from {b} by the time budget)"  # noqa: E731
        lines.append(f"optimise: on {runs['optimise_device']} in {float(runs['optimise_wall_s']):.0f} s; "
                     f"{float(runs['duration']):g} s walks")
        lines.append(f"  2 x 2 study: {int(runs['study_seeds'])} seeds per cell x {sit} iterations{short(sit, splanned)}, "
                     f"forward, noise-free" if int(runs["study_seeds"]) else "  2 x 2 study: not in this folder")
        lines.append(f"  directions {[float(d) for d in runs['directions']]}: {int(runs['seeds'])} seeds x {it} iterations"
                     f"{short(it, planned)}, one walk per evaluation with servo noise {float(runs['noise_deg']):g} deg, "
                     f"margins {runs['margins'].tolist()} mm per level")
    if "eval_device" in runs:
        lines.append(f"evaluate: {int(runs['eval_walks'])} walks in one batch on {runs['eval_device']} in "
                     f"{float(runs['eval_wall_s']):.0f} s; {int(runs['eval_reruns'])} re-runs per set")
    return lines


# --- claim 1: the 2 x 2 study on the layer ---------------------------------------------------------------

def best_after(history: dict, evaluations: int) -> np.ndarray:
    """(seeds,) best-so-far after at most ``evaluations`` evaluations (NaN where the first iteration exceeds it)."""
    e = np.asarray(history["evaluations"], np.float64)
    b = np.asarray(history["best"], np.float64)
    within = e <= evaluations
    idx = np.where(within.any(1), within.sum(1) - 1, 0)
    return np.where(within.any(1), b[np.arange(len(b)), idx], np.nan)


def study_histories(folder) -> dict:
    """``{cell: history or the reason it is missing}`` of the 2 x 2 study's arms in the study folder ``folder``."""
    folder, out = pathlib.Path(folder), {}
    for name in [cell_name(s, t) for s, t in CELLS]:
        if not results.is_complete(folder / name):
            out[name] = f"{folder / name} has no finished run"
            continue
        out[name] = {k.removeprefix("metrics."): np.asarray(v, np.float64)
                     for k, v in results.load_history(folder / name).items()}
    return out


def claim1_verdicts(folder) -> list:
    """Claims 1a (per other cell) and 1b from the finished arms of the study folder ``folder`` (an arm not yet
    finished: its comparison is "not testable" with the reason)."""
    runs = study_histories(folder)
    ref = runs[REFERENCE]
    res = []
    for name in [n for n in runs if n != REFERENCE]:
        claim = dataclasses.replace(CLAIM_1A, id=f"1a ({name})")
        if isinstance(ref, str) or isinstance(runs[name], str):
            res.append(not_testable(claim, "arm not finished: " + "; ".join(
                r for r in (ref, runs[name]) if isinstance(r, str))))
            continue
        x, y = best_after(ref, EQUAL_EVALUATIONS), best_after(runs[name], EQUAL_EVALUATIONS)
        res.append(judge(claim, x, y, median_full12=float(np.median(x)), median_other=float(np.median(y))))
    if isinstance(ref, str):
        res.append(not_testable(CLAIM_1B, f"arm not finished: {ref}"))
    else:
        x, y = best_after(ref, CONVERGED_AT), best_after(ref, EQUAL_EVALUATIONS)
        res.append(judge(CLAIM_1B, x, y, median_200=float(np.median(x)), median_300=float(np.median(y))))
    return res


def study_curves(folder) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """sec. VI-A: ``{cell: (best-ever (seeds, iterations) cm, evaluations (iterations,))}`` of the finished cells."""
    return {n: (h["best"], h["evaluations"][0]) for n, h in study_histories(folder).items() if not isinstance(h, str)}


# --- claim 2: the forward run --------------------------------------------------------------------------

average_ranks = stats.average_ranks
spearman_rho = stats.spearman  # claim 2a's per-seed statistic


def rising(mean: np.ndarray) -> dict:
    """Fig. 8 right ("a steadily rising average level of all particles"): per seed the Spearman rho of the
    swarm mean (seeds, iterations) against the iteration, and their median (claim 2a's data)."""
    it = np.arange(mean.shape[1])
    rho = np.array([stats.spearman(it, m) for m in mean])
    return dict(rho=rho, median_rho=float(np.median(rho)))


def forward_speeds(sets, duration: float = 20.0, backend: str = "native", margin_mm: float = MARGIN_MM[0.0]) -> dict:
    """sec. VII ("approximated maximum speed of 17 cm/sec"): forward sets (n, 22) walked noise-free in one batch;
    per walk (arrays (n,)) the feet's forward speed ``measured`` over the last two walk cycles before the end or
    the fall onset, the commanded top speed ``commanded`` = 2 x top step / T (top step = the margin x the last
    level reached), ``T``, ``top_mm``, ``end_s``, ``fallen``."""
    from mjxgait.papers.niehaus2007 import fitness as fit
    sets = np.asarray(sets, np.float32).reshape(-1, len(gait.NIEHAUS2007_NAMES))
    sim_ = walk_simulator(robots.load("kondo_khr1"), duration, backend)
    s = sim_.rollout(walk_vector(sets, 0.0, margin_mm))
    dt = sim_.record_every * sim_.robot.control_period
    feet = np.asarray(s.measures[fit.FEET_MEASURE])
    end = np.asarray(fit.fall_onset_index(fit.torso_tilt(s.torso_rpy), s.fallen, s.fall_time, dt))
    T = sets[:, 0].astype(np.float64) / 1000
    start = np.maximum(end - np.maximum(1, np.round(2 * T / dt).astype(int)), 0)
    i = np.arange(len(sets))
    v = 100 * (feet[i, end, 0] - feet[i, start, 0]) / (np.maximum(end - start, 1) * dt)
    top = margin_mm * np.floor(end * dt / (2 * T) + 1e-6)
    return dict(measured=v, commanded=2 * top / T / 10, T=T, top_mm=top, end_s=end * dt, fallen=np.asarray(s.fallen))


def forward_speed(best0: np.ndarray, duration: float = 20.0, backend: str = "native") -> dict:
    """:func:`forward_speeds` of one set (22,), as floats."""
    return {k: (bool(v[0]) if k == "fallen" else float(v[0])) for k, v in forward_speeds(best0, duration, backend).items()}


def seed_forward_speeds(runs: dict, backend: str = "native") -> dict | None:
    """:func:`forward_speeds` of each forward seed's robust best (claim 2c's data; None without the select part)."""
    if "dir0_robust_x" not in runs:
        return None
    return forward_speeds(runs["dir0_robust_x"], float(runs["duration"]), backend, run_margin(runs, 0.0))


def claim2_verdicts(runs: dict, speeds: dict | None = None) -> list:
    """Claims 2a-2c (:data:`.study.CLAIM_2A` ...): the swarm mean's rise per seed, each seed's robust best's re-run
    mean, its noise-free top speed (``speeds``: :func:`seed_forward_speeds`)."""
    if "dir0_mean" not in runs:
        return [not_testable(c, "no forward run in these runs") for c in (CLAIM_2A, CLAIM_2B, CLAIM_2C)]
    r = rising(runs["dir0_mean"])
    out = [judge(CLAIM_2A, r["rho"], median_rho=r["median_rho"])]
    if "eval_seedrerun_0" in runs:
        out.append(judge(CLAIM_2B, np.asarray(runs["eval_seedrerun_0"]).mean(1)))
    else:
        out.append(not_testable(CLAIM_2B, "no per-seed re-runs (the select part of issue 40) in these runs"))
    if speeds is None:
        out.append(not_testable(CLAIM_2C, "the forward bests were not walked for their speed (seed_forward_speeds)"))
    else:
        out.append(judge(CLAIM_2C, np.asarray(speeds["measured"]) - SPEED_CM_S,
                         median_speed=float(np.median(speeds["measured"]))))
    return out


# --- claim 3: Table III re-runs and the noise curve -------------------------------------------------------

def table3_markdown(runs: dict) -> str:
    """Table III beside ours: per direction the paper's mean, sd and range; our best (the noisy optimisation's
    best ever, as the paper's), the re-runs' mean, sd, range, mean / best, sd / mean."""
    rows = ["| direction | paper mean | paper sd | paper min–max | ours: best | mean | sd | min–max | mean / best | sd / mean |",
            "|---|---|---|---|---|---|---|---|---|---|"]
    for d in stored_directions(runs):
        if f"eval_rerun_{d:g}" not in runs:
            continue
        p, f = PAPER_TABLE3[d], runs[f"eval_rerun_{d:g}"]
        b = reported_best_fitness(runs, d)
        rows.append(f"| {d:g}° | {p[0]} | {p[1]} | {p[2]}–{p[3]} | {b:.1f} | {f.mean():.1f} | {np.std(f, ddof=1):.1f} | "
                    f"{f.min():.0f}–{f.max():.0f} | {f.mean() / max(b, 1e-9):.2f} | {cv(f):.2f} |")
    return "\n".join(rows)


def noise_curve(runs: dict) -> dict:
    """``{(set, level): (reruns,) cm}`` of the stored noise curve (sets ``tab0``, ``tab90``, ``best<d>``)."""
    out = {}
    for k, v in runs.items():
        if k.startswith("eval_noise_"):
            name, lv = k[len("eval_noise_"):].rsplit("_", 1)
            out[(name, float(lv))] = v
    return dict(sorted(out.items(), key=lambda kv: (kv[0][0], kv[0][1])))


def claim3(runs: dict) -> dict:
    """Per direction the re-runs' mean / best (best = the noisy optimisation's best ever, as the paper's)."""
    return {d: float(runs[f"eval_rerun_{d:g}"].mean() / max(reported_best_fitness(runs, d), 1e-9))
            for d in stored_directions(runs) if f"eval_rerun_{d:g}" in runs}

def table3_per_seed(runs: dict) -> dict:
    """Table III per seed (runs with the select part): ``{direction: dict}`` with each seed's robust best's
    optimisation fitness ``best``, its select mean ``select``, its 30 re-runs ``reruns`` (seeds, 30), noise-free
    walk ``alone`` and ``ratio`` = re-run mean / best; ``median`` ratio and its 95 % order-statistic ``ci``."""
    out = {}
    for d in stored_directions(runs):
        if f"eval_seedrerun_{d:g}" not in runs:
            continue
        best = np.asarray(runs[f"dir{d:g}_robust_f"], np.float64)
        re = np.asarray(runs[f"eval_seedrerun_{d:g}"], np.float64)
        ratio = re.mean(1) / np.maximum(best, 1e-9)
        out[d] = dict(best=best, select=np.asarray(runs[f"dir{d:g}_robust_mean"]), reruns=re,
                      alone=np.asarray(runs[f"eval_seedalone_{d:g}"]), ratio=ratio, median=float(np.median(ratio)),
                      ci=stats.median_ci(ratio))
    return out


def table3_per_seed_markdown(t3: dict) -> str:
    rows = ["| direction | seed | best (optimisation, noisy) | select mean | re-runs mean ± sd | noise-free | mean / best |",
            "|---|---|---|---|---|---|---|"]
    for d, t in t3.items():
        for i in range(len(t["best"])):
            r = t["reruns"][i]
            rows.append(f"| {d:g}° | {i} | {t['best'][i]:.1f} | {t['select'][i]:.1f} | {r.mean():.1f} ± "
                        f"{np.std(r, ddof=1):.1f} | {t['alone'][i]:.1f} | {t['ratio'][i]:.2f} |")
    return "\n".join(rows)


def claim3_verdicts(runs: dict) -> list:
    """Claim 3 per direction on the layer (:data:`CLAIM3`, ratios per seed); runs without the select part: one
    "not testable" (the paper's ratio against the single noisy maximum is a selection effect, issue 40)."""
    t3 = table3_per_seed(runs)
    if not t3:
        return [not_testable(CLAIM3, "no per-seed re-runs (the select part of issue 40): the ratio against the single "
                                     "noisy maximum over the seeds measures the selection, not the noise")]
    return [judge(claim_at(CLAIM3, d), t["ratio"] - 0.9, median_ratio=t["median"], median_ci=t["ci"])
            for d, t in t3.items()]


def robust_best_check(runs: dict) -> dict:
    """Issue 40's check of the reported bests: ``{direction: (noise-free, re-run mean, noise-free >= 0.8 mean)}``."""
    return {d: (float(runs[f"eval_alone_{d:g}"][0]), float(np.mean(runs[f"eval_rerun_{d:g}"])),
                bool(runs[f"eval_alone_{d:g}"][0] >= 0.8 * np.mean(runs[f"eval_rerun_{d:g}"])))
            for d in stored_directions(runs) if f"eval_alone_{d:g}" in runs}


def claim3_verdict(runs: dict) -> str:
    """Claim 3's summary line: its verdict per direction with the per-seed median ratio and its CI."""
    t3 = table3_per_seed(runs)
    if not t3:
        return f"- **Claim 3 (re-runs ~10 % under the best)**: not testable — {claim3_verdicts(runs)[0].why}."
    return ("- **Claim 3 (re-runs ~10 % under the best), per seed**: "
            + "; ".join(f"{v.claim.id.split()[-1]} {v.verdict} (median mean / best {t['median']:.2f}, 95 % CI "
                        f"{t['ci'][0]:.2f}–{t['ci'][1]:.2f}, n = {v.n})" for v, t in zip(claim3_verdicts(runs),
                                                                                     t3.values()))
            + f" (TOST within {CLAIM3_BAND[0]:g}–{CLAIM3_BAND[1]:g}; each seed's robust best re-run "
            f"{int(runs['eval_reruns'])} times at {float(runs['noise_deg']):g}°).")

# --- claim 4: bounds and cluster ---------------------------------------------------------------------

_FREE_IDX = np.array([gait.NIEHAUS2007_NAMES.index(n) for n in gait.NIEHAUS2007_FREE])
PAPER_ON_BOUND = 4 / 28
"""Table II: of the 2 x 14 free values, 4 lie within 1 % of the range of a Table I bound, all in the 90 deg set
(stepOriginY 49.88, stepOriginZ -190, doubleSupport 0.0, bodyTiltBackFrontRatio 0.100); the 0 deg set has none."""


def on_bound_share(best_x: np.ndarray) -> float:
    """Share of (best set x free parameter) entries within 1 % of the range of a Table I bound."""
    sp = space()
    z = (np.asarray(best_x)[:, _FREE_IDX] - np.asarray(sp.lower)) / (np.asarray(sp.upper) - np.asarray(sp.lower))
    return float(((z < 0.01) | (z > 0.99)).mean())


def cluster_spread(all_x: np.ndarray, all_f: np.ndarray, top: float = 0.1) -> np.ndarray:
    """sec. VII ("the best 10 % of all test runs ... form a narrow cluster"): per seed the sd of the best ``top``
    share of its evaluations, as a fraction of each free parameter's range, median over the parameters
    (a uniform spread gives 0.29). ``all_x`` (seeds, iterations, n, 22), ``all_f`` (seeds, iterations, n)."""
    sp = space()
    idx = _FREE_IDX
    rng = np.asarray(sp.upper) - np.asarray(sp.lower)
    out = []
    for x, f in zip(all_x, all_f):
        x, f = x.reshape(-1, x.shape[-1])[:, idx], f.reshape(-1)
        k = max(2, int(round(top * len(f))))
        out.append(np.median(x[np.argsort(f)[::-1][:k]].std(0) / rng))
    return np.array(out)


def on_bound_count(best_x: np.ndarray) -> tuple[int, int]:
    """(entries within 1 % of the range of a Table I bound, entries) of the sets (n, 22)' free parameters."""
    return int(round(on_bound_share(best_x) * best_x.shape[0] * len(_FREE_IDX))), int(best_x.shape[0] * len(_FREE_IDX))


def claim4_verdicts(runs: dict) -> list:
    """Claims 4a (every direction's seed bests' entries on a bound, one binomial) and 4b per direction (each seed's
    spread of its best 10 % evaluations, :func:`cluster_spread`)."""
    dirs = stored_directions(runs)
    if not dirs:
        return [not_testable(CLAIM_4A, "no direction runs"), not_testable(CLAIM_4B, "no direction runs")]
    k, n = on_bound_count(np.concatenate([seed_bests(runs, d)[0] for d in dirs]))
    out = [judge(CLAIM_4A, k, n, how=seed_bests(runs, dirs[0])[2], paper_share=PAPER_ON_BOUND)]
    for d in dirs:
        c = claim_at(CLAIM_4B, d)
        if f"dir{d:g}_all_x" not in runs:
            out.append(not_testable(c, "the runs did not record every evaluation (record_candidates)"))
            continue
        spread = cluster_spread(runs[f"dir{d:g}_all_x"], runs[f"dir{d:g}_all_f"])
        out.append(judge(c, spread, median_spread=float(np.median(spread))))
    return out


# --- directions, robustness, omni-directional -----------------------------------------------------------

def direction_verdicts(runs: dict) -> list:
    """Claim 5 per direction: each seed's robust best's re-run mean beyond half the paper's Table III mean."""
    out = []
    for d in stored_directions(runs):
        c = claim_at(CLAIM_5, d)
        if f"eval_seedrerun_{d:g}" not in runs:
            out.append(not_testable(c, "no per-seed re-runs (the select part of issue 40) in these runs"))
            continue
        m = np.asarray(runs[f"eval_seedrerun_{d:g}"]).mean(1)
        out.append(judge(c, m, median_cm=float(np.median(m))))
    return out


def robustness(runs: dict) -> dict:
    """Per direction: the best noise-free in the batch (``alone`` group: one walk), its perturbations' median, IQR,
    min, max and the share scoring under half of the set's re-run mean under the noise (its expected score; the
    noise-free walk itself may be 0 for a set selected on a lucky noisy walk)."""
    out = {}
    for d in stored_directions(runs):
        if f"eval_perturb_{d:g}" not in runs:
            continue
        base = float(runs[f"eval_alone_{d:g}"][0])
        ref = float(np.mean(runs[f"eval_rerun_{d:g}"])) if f"eval_rerun_{d:g}" in runs else base
        p = runs[f"eval_perturb_{d:g}"]
        q1, med, q3 = np.percentile(p, [25, 50, 75])
        out[d] = dict(base=base, ref=ref, median=float(med), q1=float(q1), q3=float(q3), min=float(p.min()),
                      max=float(p.max()), collapse=float(np.mean(p < 0.5 * ref)) if ref > 0 else float("nan"),
                      optimised=float(np.max(runs[f"dir{d:g}_best_f"])))
    return out


def robustness_markdown(rob: dict, alone: tuple[str, dict] | None = None) -> str:
    """The robustness table; ``alone``: :func:`alone_other_backend`'s ``(backend, {direction: fitness})``."""
    backend, walks = alone if alone else ("other backend", {})
    rows = [f"| direction | best (optimisation, noisy) | re-run mean (noisy) | noise-free in the batch | alone ({backend}) | "
            "perturbed, noise-free: median | IQR | min–max | share < half the re-run mean |",
            "|---|---|---|---|---|---|---|---|---|"]
    for d, r in rob.items():
        a = f"{walks[d]:.1f}" if d in walks else ""
        rows.append(f"| {d:g}° | {r['optimised']:.1f} | {r['ref']:.1f} | {r['base']:.1f} | {a} | {r['median']:.1f} | "
                    f"{r['q1']:.0f}–{r['q3']:.0f} | {r['min']:.0f}–{r['max']:.0f} | {100 * r['collapse']:.0f} % |")
    return "\n".join(rows)


def run_backend(runs: dict) -> str:
    """The backend the evaluate part ran on (files before ``eval_backend``: native on a CPU-only host)."""
    if "eval_backend" in runs:
        return str(runs["eval_backend"])
    return "native" if "jax backend cpu" in str(runs.get("eval_device", runs.get("optimise_device", ""))) else "mjx"


def alone_other_backend(runs: dict) -> tuple[str, dict]:
    """Each direction's best walked alone (one rollout per call), noise-free, on the backend the study did
    not use (MJX after a native run, native after an MJX run): ``(backend, {direction: fitness})``."""
    other = other_backend(run_backend(runs))
    sim_ = walk_simulator(robots.load("kondo_khr1"), float(runs["duration"]), other)
    out = {}
    for d in stored_directions(runs):
        w = walk_vector(reported_best(runs, d)[None], d, run_margin(runs, d))
        out[d] = float(np.asarray(walk_evaluate(sim_, jax.random.PRNGKey(0), w, 0.0))[0])
    return other, out


def robustness_verdicts(runs: dict) -> list:
    """Claim 6 per direction (ours): of the best's perturbed copies (noise-free), how many score under half its
    re-run mean (binomial against :data:`.study.COLLAPSE_RATE`); a best whose re-run mean is 0 has no walk to keep."""
    out = []
    for d, r in robustness(runs).items():
        c = claim_at(CLAIM_6, d)
        if not r["ref"] > 0:
            out.append(not_testable(c, "the best's re-run mean is 0: no walk to keep"))
            continue
        p = np.asarray(runs[f"eval_perturb_{d:g}"])
        out.append(judge(c, int(np.sum(p < 0.5 * r["ref"])), len(p), perturbed_median=r["median"], ref=r["ref"]))
    return out or [not_testable(CLAIM_6, "no perturbed copies in these runs")]


def omni(runs: dict) -> dict:
    """Per intermediate direction: the interpolated set's and the nearest axis set's re-runs, and the two-sided
    Mann-Whitney p of their difference."""
    out = {}
    for a in np.asarray(runs.get("eval_omni", [])):
        a = float(a)
        fi, fn = runs[f"eval_omni_{a:g}"], runs[f"eval_omninear_{a:g}"]
        out[a] = dict(interp=fi, near=fn, p=float(stats.mann_whitney(fi, fn).p), near_axis=nearest_axis(a))
    return out


def omni_verdicts(runs: dict) -> list:
    """Claims 7a (the interpolated set walks its way) and 7b (farther than the nearest axis's set) per intermediate
    direction, from the re-runs of :func:`omni`."""
    om = omni(runs)
    if not om:
        why = "no interpolated walks in these runs (they need all five directions' bests)"
        return [not_testable(CLAIM_7A, why), not_testable(CLAIM_7B, why)]
    out = []
    for a, r in om.items():
        out.append(judge(claim_at(CLAIM_7A, a), r["interp"], mean_cm=float(np.mean(r["interp"]))))
        out.append(judge(claim_at(CLAIM_7B, a), r["interp"], r["near"], near_axis=r["near_axis"],
                         mean_near_cm=float(np.mean(r["near"]))))
    return out


def verdicts(runs: dict, speeds: dict | None = None, claim1: list | None = None) -> list:
    """Every claim of :data:`.study.CLAIMS` judged, in order (``claim1``: :func:`claim1_verdicts` of the 2 x 2 study,
    None: not in these runs; ``speeds``: :func:`seed_forward_speeds`)."""
    one = claim1 or [not_testable(c, "the 2 x 2 study is not in these runs") for c in (CLAIM_1A, CLAIM_1B)]
    return (list(one) + claim2_verdicts(runs, speeds) + claim3_verdicts(runs) + claim4_verdicts(runs)
            + direction_verdicts(runs) + robustness_verdicts(runs) + omni_verdicts(runs))


def verdict_lines(vs: list) -> str:
    """One Markdown line per verdict: the claim, its verdict word and why (n, estimate, CI, p, power)."""
    return "\n".join(f"- **{v.claim.id}** {v.verdict}: {v.why}." for v in vs)


def summary(runs: dict, speeds: dict | None = None, claim1: list | None = None) -> str:
    """Every verdict the stored runs allow (:func:`verdicts`), as the layer's table and one line each."""
    vs = verdicts(runs, speeds, claim1)
    return "### Summary\n\n" + markdown(vs) + "\n\n" + verdict_lines(vs)


RESULTS_BEGIN = "<!-- niehaus2007 results: generated by mjxgait.papers.niehaus2007.analysis.results_block -->"
RESULTS_END = "<!-- end niehaus2007 results -->"


def results_block(runs: dict, speeds: dict | None = None, claim1: list | None = None, folder: str = "",
                  claim1_folder: str = "") -> str:
    """The results block of docs/papers/niehaus2007.md between :data:`RESULTS_BEGIN` and :data:`RESULTS_END`: what the
    runs are (:func:`budget_lines`) and every verdict (:func:`verdicts`) as the layer's table and lines; ``folder``
    and ``claim1_folder`` name where they came from (the header :func:`results_source` reads back)."""
    vs = verdicts(runs, speeds, claim1)
    what = "\n".join(f"    {line}" for line in budget_lines(runs))
    head = (f"Verdicts on the study layer from `{folder}`" + (f", claim 1 from `{claim1_folder}`" if claim1_folder else "")
            + f" (`analysis.folder_results`, evaluation `{runs.get('evaluation_file', EVALUATION)}`)")
    return f"{RESULTS_BEGIN}\n{head}:\n\n{what}\n\n{markdown(vs)}\n\n{verdict_lines(vs)}\n{RESULTS_END}"


def results_source(block: str) -> tuple[str, str | None]:
    """``(folder, claim-1 folder or None)`` named in the header of a :func:`results_block`."""
    import re
    m = re.search(r"from `([^`]+)`(?:, claim 1 from `([^`]+)`)?", block)
    return m.group(1), m.group(2)


def replace_results_block(page: str, block: str) -> str:
    """``page`` with its results block (between the markers) replaced by ``block``."""
    a, b = page.index(RESULTS_BEGIN), page.index(RESULTS_END) + len(RESULTS_END)
    return page[:a] + block + page[b:]


def folder_results(folder, claim1_folder=None, evaluation: str = EVALUATION, backend: str = "native") -> str:
    """:func:`results_block` of a study folder (a path as the page should name it, relative to the repository root):
    its runs with ``evaluation``, each forward seed's robust best walked for its speed (one native batch of 20 s
    walks, about 10 s), claim 1 from ``claim1_folder`` (None: ``folder`` itself where it holds the 2 x 2 study)."""
    folder = pathlib.Path(folder)
    runs = {**load_runs(folder, evaluation), "evaluation_file": evaluation}
    c1 = claim1_folder if claim1_folder is not None else (folder if (folder / REFERENCE).exists() else None)
    return results_block(runs, seed_forward_speeds(runs, backend), claim1_verdicts(c1) if c1 else None,
                         folder.as_posix(), pathlib.Path(c1).as_posix() if c1 else "")


# --- tables and figures for the notebook -----------------------------------------------------------------

def table2_markdown(runs: dict) -> str:
    """Table II beside our overall best set of each direction (free parameters, Table I range, fitness)."""
    dirs = stored_directions(runs)
    best = {d: reported_best(runs, d) for d in dirs}
    sp = space()
    names = list(gait.NIEHAUS2007_NAMES)
    rows = ["| parameter | range | paper 0° | paper 90° | " + " | ".join(f"ours {d:g}°" for d in dirs) + " |",
            "|" + "---|" * (4 + len(dirs))]
    for n in gait.NIEHAUS2007_FREE:
        i = names.index(n)
        rows.append(f"| {n} | {sp.full_lower[i]:g} … {sp.full_upper[i]:g} | {gait.NIEHAUS2007_TABLE2[0][n]:g} | "
                    f"{gait.NIEHAUS2007_TABLE2[90][n]:g} | " + " | ".join(f"{best[d][i]:.4g}" for d in dirs) + " |")
    rows.append("| **fitness (cm)** | | 150 | 96 | "
                + " | ".join(f"{float(np.max(runs[f'dir{d:g}_best_f'])):.1f}" for d in dirs) + " |")
    return "\n".join(rows)


def table2_lines(runs: dict) -> list[str]:
    """The paper's Table II sets in our simulation: noise-free walk in the batch, and the stored noise curve."""
    cur = noise_curve(runs)
    lines = []
    for name, d in (("tab0", 0), ("tab90", 90)):
        pts = [(lv, f) for (n, lv), f in cur.items() if n == name]
        if pts:
            lines.append(f"Table II {d} deg set: " + "; ".join(
                f"noise {lv:g} deg: {f.mean():.1f} +- {np.std(f, ddof=1):.1f} cm (sd/mean {cv(f):.2f})" for lv, f in pts))
    return lines


def figure8(runs: dict, curves: dict | None = None):
    """Fig. 8. Left: the 2 x 2 study (``curves``: :func:`study_curves`), median best-ever against evaluations with
    the interquartile band; right: the forward runs, every seed's best of iteration (thin), the median best-ever
    and the median swarm mean."""
    import matplotlib.pyplot as plt
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 3.8))
    curves = curves or {}
    for name, (b, e) in curves.items():
        a1.plot(e, np.median(b, axis=0), label=name)
        a1.fill_between(e, np.percentile(b, 25, axis=0), np.percentile(b, 75, axis=0), alpha=0.15)
    a1.axvline(200, color="0.5", ls=":", lw=0.8)
    a1.set_xlabel("evaluations")
    a1.set_ylabel("best distance (cm)")
    a1.grid(alpha=0.3)
    if curves:
        a1.legend()
        a1.set_title(f"sec. VI-A study, {next(iter(curves.values()))[0].shape[0]} seeds per cell, 20 s walks")
    if "dir0_best" in runs:
        k = np.arange(1, runs["dir0_best"].shape[1] + 1)
        for s in range(runs["dir0_best"].shape[0]):
            a2.plot(k, runs["dir0_iteration_best"][s], color="tab:blue", lw=0.5, alpha=0.4)
        a2.plot(k, np.median(runs["dir0_best"], 0), color="k", lw=2, label="median best so far")
        a2.plot(k, np.median(runs["dir0_mean"], 0), color="tab:orange", lw=2, label="median swarm mean")
        a2.axhline(150, color="tab:red", ls="--", lw=1, label="paper: best 150 cm (real robot)")
        a2.set_xlabel("iteration")
        a2.set_ylabel("distance (cm)")
        a2.legend(fontsize=8)
        a2.grid(alpha=0.3)
        a2.set_title("forward (0 deg), full-12, under the trial noise")
    fig.tight_layout()
    return fig


def noise_figure(runs: dict):
    """Claim 3 as a curve: re-runs' mean / best against the servo noise, per set (our bests: / their optimisation
    best; the Table II sets: / the paper's best), with the paper's 0.93."""
    import matplotlib.pyplot as plt
    cur = noise_curve(runs)
    fig, ax = plt.subplots(figsize=(5.5, 3.6))
    for name in sorted({n for n, _ in cur}):
        lv = sorted(v for n, v in cur if n == name)
        if name.startswith("best"):
            ref = float(np.max(runs[f"dir{name[4:]}_best_f"]))
        else:
            ref = PAPER_BEST_CM[float(name[3:])]
        ax.plot(lv, [cur[(name, v)].mean() / max(ref, 1e-9) for v in lv], "o-", label=name)
    ax.axhline(0.93, color="tab:red", ls="--", lw=1, label="paper 0.93")
    ax.axvline(float(runs.get("noise_deg", NOISE_DEG)), color="0.5", ls=":", lw=1)
    ax.set_xscale("symlog", linthresh=0.05)
    ax.set_xlabel("servo noise sd (deg)")
    ax.set_ylabel("mean / best")
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    return fig
