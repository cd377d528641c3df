"""The niehaus2007 analysis: small functions over a study folder that return numbers, Markdown tables, verdict
lines and figures; ``notebooks/niehaus2007.ipynb`` only calls them.

:func:`.records.load_runs` (re-exported here) reads a study folder into one flat record keyed as the earlier runs
files were, so every function below reads the stored runs as it did before the study moved onto the layer; :func:`claim1_verdicts` and :func:`claim3_verdicts` judge the layer's claims (:data:`.study.CLAIMS`).
"""

from __future__ import annotations

import dataclasses
import math
import pathlib

import jax
import numpy as np

from mjxgait import results, robots
from mjxgait.papers.niehaus2007 import gait
from mjxgait.papers.niehaus2007.config import DIRECTIONS, MARGIN_MM
from mjxgait.papers.niehaus2007.experiment import NOISE_DEG, space, walk_evaluate, walk_simulator, walk_vector
from mjxgait.papers.niehaus2007.study import (CELLS, CLAIM3, CLAIM3_BAND, CLAIM_1A, CLAIM_1B, CONVERGED_AT,
                                              EQUAL_EVALUATIONS, REFERENCE, cell_name)
from mjxgait.study import judge, not_testable, stats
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


def claim1_verdict(vs: list | None) -> str:
    """Claim 1's summary line from :func:`claim1_verdicts` (None: the 2 x 2 study is not in these runs)."""
    if not vs:
        return "- **Claim 1 (full-12 at least as good, converges in ~200 evaluations)**: not run."
    return ("- **Claim 1 (full-12 at least as good, converges in ~200 evaluations)**, non-inferiority by "
            f"{CLAIM_1A.margin:g} cm: " + "; ".join(f"{v.claim.id} {v.verdict} ({v.why})" for v in vs) + ".")


def study_curves(folder) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """sec. VI-A: ``{cell: (best-ever (seeds, iterations) cm, evaluations (iterations,))}`` of the finished cells."""
    return {n: (h["best"], h["evaluations"][0]) for n, h in study_histories(folder).items() if not isinstance(h, str)}


# --- claim 2: the forward run --------------------------------------------------------------------------

def rising(mean: np.ndarray) -> dict:
    """Fig. 8 right ("a steadily rising average level of all particles"): per seed the Spearman rho of the
    swarm mean against the iteration; the Wilcoxon signed-rank p that the rhos are centred above 0."""
    from scipy.stats import spearmanr, wilcoxon
    it = np.arange(mean.shape[1])
    rho = np.array([spearmanr(it, m).statistic if np.ptp(m) > 0 else 0.0 for m in mean])
    p = float(wilcoxon(rho, alternative="greater").pvalue) if len(rho) >= 6 and np.any(rho != 0) else float("nan")
    return dict(rho=rho, median_rho=float(np.median(rho)), p=p)


def forward_speed(best0: np.ndarray, duration: float = 20.0, backend: str = "native") -> dict:
    """sec. VII ("approximated maximum speed of 17 cm/sec"): one noise-free walk of the best forward set; the feet's
    forward speed over the last two walk cycles before the end or the fall onset, and the commanded top speed
    2 x top step / T (top step = the 20 mm margin x the last level reached)."""
    from mjxgait.papers.niehaus2007 import fitness as fit
    sim_ = walk_simulator(robots.load("kondo_khr1"), duration, backend)
    w = walk_vector(np.asarray(best0)[None], 0.0)
    s = sim_.rollout(w)
    dt = sim_.record_every * sim_.robot.control_period
    feet = np.asarray(s.measures[fit.FEET_MEASURE][0])
    end = int(fit.fall_onset_index(fit.torso_tilt(s.torso_rpy), s.fallen, s.fall_time, dt)[0])
    T = float(np.asarray(best0)[0]) / 1000
    win = max(1, int(round(2 * T / dt)))
    start = max(end - win, 0)
    v = 100 * (feet[end, 0] - feet[start, 0]) / (max(end - start, 1) * dt)
    level = math.floor(end * dt / (2 * T) + 1e-6)
    top = MARGIN_MM[0.0] * level
    return dict(measured=float(v), commanded=2 * top / T / 10, T=T, top_mm=top, end_s=end * dt,
                fallen=bool(s.fallen[0]))


def claim2_verdict(runs: dict, speed: dict | None) -> str:
    best, mean = runs["dir0_best"], runs["dir0_mean"]
    r = rising(mean)
    top = float(np.max(runs["dir0_best_f"]))
    it_best = [int(np.argmax(b)) + 1 for b in runs["dir0_iteration_best"]]
    ok_rise = r["median_rho"] > 0.5 and (r["p"] < 0.05 if np.isfinite(r["p"]) else False)
    ok_speed = speed is not None and 12.0 <= speed["measured"] <= 22.0
    verdict = "holds" if ok_rise and ok_speed else "partly" if ok_rise or ok_speed else "not reproduced"
    sp_txt = ("" if speed is None else f"; top speed {speed['measured']:.1f} cm/s measured at the feet over the last two "
              f"cycles (commanded {speed['commanded']:.1f} = 2 x {speed['top_mm']:.0f} mm / {speed['T']:.2f} s; paper ~17, "
              f"accepted 12-22)")
    return (f"- **Claim 2 (forward: best ~150 cm, steadily rising swarm mean, ~17 cm/s)**: {verdict} — best {top:.0f} cm "
            f"(median over {best.shape[0]} seeds {np.median(best[:, -1]):.0f}; best found at iteration median "
            f"{np.median(it_best):.0f}); swarm mean vs iteration: median Spearman rho {r['median_rho']:.2f} "
            f"(Wilcoxon p {r['p']:.3f} that rho > 0){sp_txt}.")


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
    """Claim 3 per direction on the layer (:data:`CLAIM3`, ratios per seed), for runs with the select part."""
    return [judge(dataclasses.replace(CLAIM3, id=f"3 ({d:g}°)"), t["ratio"] - 0.9, median_ratio=t["median"],
                  median_ci=t["ci"]) for d, t in table3_per_seed(runs).items()]


def robust_best_check(runs: dict) -> dict:
    """Issue 40's check of the reported bests: ``{direction: (noise-free, re-run mean, noise-free >= 0.8 mean)}``."""
    return {d: (float(runs[f"eval_alone_{d:g}"][0]), float(np.mean(runs[f"eval_rerun_{d:g}"])),
                bool(runs[f"eval_alone_{d:g}"][0] >= 0.8 * np.mean(runs[f"eval_rerun_{d:g}"])))
            for d in stored_directions(runs) if f"eval_alone_{d:g}" in runs}


def claim3_verdict(runs: dict) -> str:
    t3 = table3_per_seed(runs)
    if t3:
        return ("- **Claim 3 (re-runs ~10 % under the best), per seed**: "
                + "; ".join(f"{v.claim.id.split()[-1]} {v.verdict} (median mean / best {t['median']:.2f}, 95 % CI "
                            f"{t['ci'][0]:.2f}–{t['ci'][1]:.2f}, n = {v.n})" for v, t in zip(claim3_verdicts(runs),
                                                                                         t3.values()))
                + f" (TOST within {CLAIM3_BAND[0]:g}–{CLAIM3_BAND[1]:g}; each seed's robust best re-run "
                f"{int(runs['eval_reruns'])} times at {float(runs['noise_deg']):g}°).")
    ratio = claim3(runs)
    if not ratio:
        return "- **Claim 3 (re-runs ~10 % under the best, high sd)**: not run."
    ok = {d: 0.8 <= r <= 1.0 for d, r in ratio.items()}
    n_ok = sum(ok.values())
    verdict = "holds" if n_ok == len(ok) else "partly" if n_ok >= len(ok) / 2 else "not reproduced"
    curve = noise_curve(runs)
    lv = sorted({k[1] for k in curve})
    b0 = [f"{v:g}°: {curve[('best0', v)].mean() / max(float(np.max(runs['dir0_best_f'])), 1e-9):.2f}"
          for v in lv if ("best0", v) in curve]
    return (f"- **Claim 3 (re-runs ~10 % under the best, high sd)**: {verdict} — mean / best "
            + ", ".join(f"{d:g}° {r:.2f}" for d, r in ratio.items())
            + f" ({int(runs['eval_reruns'])} re-runs at the calibrated {float(runs['noise_deg']):g}° servo noise; paper "
            f"0.93 at 0° and 90°; accepted 0.8-1.0); as a curve over noise, forward mean / best "
            + ", ".join(b0) + ".")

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


def claim4_verdict(runs: dict) -> str:
    dirs = stored_directions(runs)
    share = on_bound_share(np.concatenate([runs[f"dir{d:g}_best_x"] for d in dirs]))
    spread = {d: float(np.median(cluster_spread(runs[f"dir{d:g}_all_x"], runs[f"dir{d:g}_all_f"])))
              for d in dirs if f"dir{d:g}_all_x" in runs}
    narrow = all(v < 0.1 for v in spread.values())
    return (f"- **Claim 4 (bests inside the borders; the best 10 % form a narrow cluster)**: inside the borders holds "
            f"by construction (confinement); {100 * share:.0f} % of our best-set entries lie on a bound (the paper's "
            f"Table II: {100 * PAPER_ON_BOUND:.0f} %); cluster: median spread of each run's best 10 % of evaluations "
            + ", ".join(f"{d:g}° {v:.3f}" for d, v in spread.items())
            + f" of the range (uniform 0.29; narrow = under 0.1): {'holds' if narrow else 'partly'} — within a run the "
            "best evaluations are the swarm's last positions, so a narrow cluster is what convergence means, not "
            "an independent finding.")


# --- directions, robustness, omni-directional -----------------------------------------------------------

def directions_verdict(runs: dict, moving_cm: float = 20.0) -> str:
    parts, n_ok = [], 0
    for d in stored_directions(runs):
        f = runs[f"dir{d:g}_best_f"]
        re = runs.get(f"eval_rerun_{d:g}")
        share = float(np.mean(f > moving_cm))
        ok = re is not None and float(np.mean(re)) > moving_cm
        n_ok += ok
        parts.append(f"{d:g}° best {np.max(f):.0f} cm, {100 * share:.0f} % of seeds over {moving_cm:g} cm"
                     + ("" if re is None else f", re-run mean {np.mean(re):.0f}"))
    n = len(stored_directions(runs))
    verdict = "holds" if n_ok == n else "partly" if n_ok else "not reproduced"
    return (f"- **Every optimised direction walks its way** (re-run mean over {moving_cm:g} cm): {verdict} — "
            + "; ".join(parts) + ".")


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


def robustness_verdict(rob: dict, frac: float) -> str:
    if not rob:
        return "- **Robustness of the optima**: not run."
    worst = max(rob, key=lambda d: np.nan_to_num(rob[d]["collapse"], nan=-1.0))
    return ("- **Robustness of the optima (ours)**: perturbing every free parameter by N(0, "
            f"{100 * frac:g} % of its range), noise-free, the share of perturbed copies scoring under half the set's "
            "re-run mean: "
            + ", ".join(f"{d:g}° {100 * r['collapse']:.0f} % (perturbed median {r['median']:.0f}, range "
                        f"{r['min']:.0f}–{r['max']:.0f}; unperturbed noise-free {r['base']:.0f}, re-run mean {r['ref']:.0f} cm)"
                        for d, r in rob.items())
            + f"; the most fragile is {worst:g}°.")


def omni(runs: dict) -> dict:
    """Per intermediate direction: the interpolated set's and the nearest axis set's re-runs, and the two-sided
    Mann-Whitney p of their difference."""
    from scipy.stats import mannwhitneyu
    out = {}
    for a in np.asarray(runs.get("eval_omni", [])):
        a = float(a)
        fi, fn = runs[f"eval_omni_{a:g}"], runs[f"eval_omninear_{a:g}"]
        p = float(mannwhitneyu(fi, fn).pvalue) if len(fi) > 1 and np.ptp(np.r_[fi, fn]) > 0 else float("nan")
        out[a] = dict(interp=fi, near=fn, p=p, near_axis=nearest_axis(a))
    return out


def omni_verdict(om: dict, moving_cm: float = 20.0) -> str:
    if not om:
        return "- **Omni-directional walking by interpolation**: not run."
    ok = {a: float(np.mean(r["interp"])) > moving_cm for a, r in om.items()}
    verdict = "holds" if all(ok.values()) else "partly" if any(ok.values()) else "not reproduced"
    return (f"- **Omni-directional walking by interpolation (sec. VII)**: {verdict} — acceleration walks at intermediate "
            "directions with the interpolated set (mean of re-runs under the noise) vs the nearest axis's set unchanged: "
            + "; ".join(f"{a:g}°: {np.mean(r['interp']):.0f} vs {np.mean(r['near']):.0f} cm (p={r['p']:.2f})"
                        for a, r in om.items())
            + f" (interpolation holds where the interpolated set walks over {moving_cm:g} cm its way; the paper's own "
            "test was a joypad demonstration, no number).")

def summary(runs: dict, speed: dict | None = None, claim1: list | None = None) -> str:
    """Every verdict the stored runs allow, as Markdown (``claim1``: :func:`claim1_verdicts` of the 2 x 2 study)."""
    v = [claim1_verdict(claim1)]
    if "dir0_best" in runs:
        v.append(claim2_verdict(runs, speed))
    v.append(claim3_verdict(runs))
    v.append(claim4_verdict(runs))
    v.append(directions_verdict(runs))
    v.append(robustness_verdict(robustness(runs), float(runs.get("eval_perturb_frac", 0.0))))
    v.append(omni_verdict(omni(runs)))
    return "### Summary\n" + "\n".join(v)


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
