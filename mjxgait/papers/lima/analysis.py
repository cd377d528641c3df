"""The lima study's analysis: the tables, statistics, verdicts and figures of the notebook
(``notebooks/lima.ipynb``), as small functions over one flat record of the runs
(:func:`.records.load_runs` of a study folder; :mod:`.study` declares the budgets, arms and claims). The
verdicts are :func:`mjxgait.study.judge`'s four words (:func:`verdicts`); one that differs between the two
timesteps is "dt-dependent" (:func:`dt_labels`); :func:`results_block` is the documentation page's block.
"""

from __future__ import annotations

import ast
import dataclasses

import numpy as np

from mjxgait.papers.lima.config import LimaConfig
from mjxgait.papers.lima.gait import JOINTS, LIMA_COLUMNS
from mjxgait.papers.lima.records import load_runs  # noqa: F401  (the notebook reads the folder through here)
from mjxgait.papers.lima.study import (CLAIM1, CLAIM2, CLAIM_NOISE, CLAIM_SA, NOISE_DEG, PAPER_F_X0, PAPER_WALKS,
                                       Budget, overrides)
from mjxgait.study import Verdict, judge, markdown, not_testable, stats

PAPER_BEST = 0.174153  # m, the SSA optimum (§4)
PAPER_SECONDS = 3030.0  # s on an Intel Core i7-2600 3.4 GHz (§4)
PAPER_ITERATIONS = 2942  # (§4)

#: a best coordinate counts as on a bound within this many degrees of x0 +- alpha
BOUND_TOL_DEG = 0.01
#: the (epsilon, accept_tol) grid of the solution-count sensitivity table
EPSILONS = (2.0, 5.0, 10.0, 20.0)
EPSILON_USED, TOL_USED = LimaConfig().epsilon, LimaConfig().accept_tol
TOLERANCES = (0.005, 0.01, 0.02, float("inf"))


def recorded_budget(runs: dict) -> Budget:
    """The budget a record holds (its ``control``: whether the "sa" arm is in it)."""
    return Budget(seeds=int(runs["seeds"]), chains=int(runs["chains"]), iterations=int(runs["iterations"]),
                  steps=int(runs["steps"]), duration=float(runs["duration"]), control="sa" in arms(runs),
                  noise_trials=int(runs["noise_trials"]), world=str(runs.get("world", "shipped")),
                  robot=str(runs["robot"]), interval=float(runs["interval"]))


def budget_line(budget_: Budget) -> str:
    """The notebook's budget line."""
    return (f"budget: {budget_.seeds} seeds x {budget_.iterations} iterations x {budget_.chains} chains, "
            f"{budget_.steps} SA steps per outer iteration, {budget_.duration} s walks, control={budget_.control}, "
            f"{budget_.noise_trials} noisy re-walks")



def arms(runs: dict) -> list[str]:
    """The arms of a runs file, in run order ("ssa", then "sa" when the control ran)."""
    return [str(a) for a in runs["arms"]]


def report(runs: dict) -> dict:
    """The stored re-simulation of x0 and of the best gait: ``{"x0": {...}, "best": {...}}``."""
    return ast.literal_eval(str(runs["report"]))


def config_line(budget_: Budget) -> str:
    """The experiment's config at ``budget_`` (its repr: every other field at its default)."""
    return repr(LimaConfig(**overrides(budget_)))


def arm_line(name: str, evaluations: np.ndarray, wall_s: float, budget_: Budget, device_: str, backend: str) -> str:
    """One arm's run line: walks (the sum of every seed's last evaluation count) and wall time."""
    return (f"{name}: {budget_.seeds} seeds x {budget_.iterations} iterations x {budget_.chains} chains = "
            f"{int(evaluations[:, -1].sum())} walks of {budget_.duration} s in {wall_s:.1f} s wall (compilation included) "
            f"on {device_}, backend {backend}")


def runs_text(runs: dict, path) -> str:
    """The runs' printed lines, from the runs file ``path`` alone: the recorded budget and config, one line per arm, the
    file's arms, device and backend, and the re-simulated x0 and best gait."""
    b, dev, backend = recorded_budget(runs), str(runs["device"]), str(runs["backend"])
    lines = [budget_line(b), config_line(b)]
    lines += [arm_line(a, runs[f"{a}_evaluations"], float(runs[f"{a}_wall_s"]), b, dev, backend) for a in arms(runs)]
    lines.append(f"runs file: {path} | arms: {arms(runs)} | recorded on: {dev} | backend: {backend}")
    lines.append(f"x0 and best gait (re-simulated): {runs['report']}")
    return "\n".join(lines)


def improvement(best_f: np.ndarray, f_x0: float) -> np.ndarray:
    """Per seed, best / f(x0) - 1 in percent (§4: the paper's +95 % = 0.174153 / 0.089202 - 1)."""
    return 100 * (best_f / float(f_x0) - 1)


def evaluations_to_gain(best: np.ndarray, evaluations: np.ndarray, f_x0: float, gain: float = 0.25) -> int | None:
    """Evaluations until the median seed's best-so-far reaches ``(1 + gain) f(x0)`` (medians over
    seeds of ``best`` and ``evaluations``, both (seeds, iterations)); None if it never does."""
    med = np.median(best, axis=0)
    hit = np.nonzero(med >= (1 + gain) * float(f_x0))[0]
    return int(np.median(evaluations, axis=0)[hit[0]]) if len(hit) else None


def best_within(best: np.ndarray, evaluations: np.ndarray, walks: int) -> np.ndarray:
    """Per seed, the best-so-far after at most ``walks`` walks: ``best`` and ``evaluations`` (seeds, iterations),
    read at each seed's last iteration with ``evaluations <= walks`` (its first iteration where none is)."""
    last = np.maximum((np.asarray(evaluations) <= walks).sum(axis=1) - 1, 0)
    return np.asarray(best)[np.arange(len(last)), last]


def walks_to_best(best: np.ndarray, evaluations: np.ndarray) -> np.ndarray:
    """Per seed, the walks until the run's final best was first reached: ``evaluations`` at the first iteration
    whose best-so-far equals the last one (``best``, ``evaluations`` (seeds, iterations))."""
    best, ev = np.asarray(best), np.asarray(evaluations)
    first = np.argmax(best >= best[:, -1:], axis=1)
    return ev[np.arange(len(first)), first].astype(np.int64)


def walks_to_best_text(runs: dict) -> str:
    """Per arm, the walks each seed took to its final best (:func:`walks_to_best`): median [min, max] of all."""
    parts = []
    for a in arms(runs):
        w = walks_to_best(runs[f"{a}_best"], runs[f"{a}_evaluations"])
        total = int(np.median(runs[f"{a}_evaluations"][:, -1]))
        parts.append(f"{a.upper()} median {np.median(w):.0f} [{w.min()}, {w.max()}] of {total}")
        if a == "ssa" and int(runs["steps"]) * int(runs["chains"]) < total:
            first = int(runs["chains"]) * (int(runs["steps"]) + 1)
            parts[-1] += f" ({int(np.sum(w <= first))} of {len(w)} seeds inside the first outer iteration, {first} walks)"
    return "walks to the final best per seed: " + "; ".join(parts)


def numbers_table(runs: dict) -> str:
    """Our numbers beside the paper's (§4: f(x0), best, improvement, iterations, time) as Markdown:
    per arm the median [min, max] over seeds of the best and of the improvement."""
    f_x0 = float(runs["f_x0"])
    rows = ["| | f(x0) (m) | best (m), median [min, max] over seeds | improvement, median [min, max] | evaluations per seed | wall time |",
            "|---|---|---|---|---|---|",
            f"| paper (SimTwo, 1 run) | {PAPER_F_X0:.4f} | {PAPER_BEST:.4f} | +95 % | {PAPER_ITERATIONS} | {PAPER_SECONDS:.0f} s, Core i7-2600 |"]
    for a in arms(runs):
        bf = runs[f"{a}_best_f"]
        imp = improvement(bf, f_x0)
        ev = int(np.median(runs[f"{a}_evaluations"][:, -1]))
        rows.append(f"| {a.upper()} (ours, {len(bf)} seeds) | {f_x0:.4f} | {np.median(bf):.4f} [{bf.min():.4f}, {bf.max():.4f}] | "
                    f"+{np.median(imp):.0f} % [{imp.min():+.0f}, {imp.max():+.0f}] | {ev} | "
                    f"{float(runs[f'{a}_wall_s']):.1f} s for all seeds, {runs['device']} |")
    return "\n".join(rows)


def speed_text(runs: dict) -> str:
    """SSA's time per walk (all seeds at once, compilation included) against the paper's 3030 s for
    one run (§4, claim 3), and the evaluations until the median seed is 25 % above f(x0)."""
    ev_all = runs["ssa_evaluations"][:, -1]
    per_walk = float(runs["ssa_wall_s"]) / ev_all.sum()
    ev25 = evaluations_to_gain(runs["ssa_best"], runs["ssa_evaluations"], float(runs["f_x0"]))
    return (f"SSA: {per_walk * 1e3:.2f} ms per walk of {float(runs['duration'])} s (all seeds at once, compilation included); "
            f"one run of {int(np.median(ev_all))} walks would take {per_walk * np.median(ev_all):.1f} s at that rate vs the paper's "
            f"{PAPER_SECONDS:.0f} s\nmedian seed "
            + (f"reaches +25 % after {ev25} evaluations" if ev25 is not None else "never reaches +25 % within the run"))


@dataclasses.dataclass(frozen=True)
class OnBound:
    """Where the bests lie relative to the bounds x0 +- alpha (shares of all coordinates)."""

    share: float  # on either bound
    lower: float
    upper: float
    seeds: int  # seeds with at least one coordinate on a bound
    n: int  # seeds
    mean_deviation: float  # mean |best - x0|, degrees


def on_bound(best_x: np.ndarray, lower, upper, x0, tol: float = BOUND_TOL_DEG) -> OnBound:
    """The bests ``best_x`` (seeds, D) against the bounds (§4: ``l = x0 - 2``, ``u = x0 + 2``): a
    coordinate within ``tol`` degrees of a bound is on it."""
    lo, hi = np.abs(best_x - lower) < tol, np.abs(best_x - upper) < tol
    on = lo | hi
    return OnBound(share=float(on.mean()), lower=float(lo.mean()), upper=float(hi.mean()), seeds=int(on.any(axis=1).sum()),
                   n=len(best_x), mean_deviation=float(np.abs(best_x - x0).mean()))


def on_bound_line(name: str, ob: OnBound) -> str:
    """One arm's bound line."""
    return (f"{name.upper()}: share of best coordinates on a bound {100 * ob.share:.1f} % "
            f"(lower {100 * ob.lower:.1f} %, upper {100 * ob.upper:.1f} %); "
            f"seeds with at least one coordinate on a bound: {ob.seeds} of {ob.n}; "
            f"mean |best - x0| = {ob.mean_deviation:.2f} deg")


def on_bounds(runs: dict) -> dict[str, OnBound]:
    """:func:`on_bound` of every arm of a runs file."""
    return {a: on_bound(runs[f"{a}_best_x"], runs["lower"], runs["upper"], runs["x0"]) for a in arms(runs)}


def recount(outer_end: np.ndarray, outer_x: np.ndarray, outer_f: np.ndarray, epsilon: float, accept_tol: float) -> np.ndarray:
    """SSA's counting rule (:class:`mjxgait.optim.StretchedSA`: a result becomes a solution when it
    is farther than ``epsilon`` from every known one and within ``accept_tol`` of the best known)
    re-applied to the recorded outer-iteration results: ``outer_end`` (seeds, iterations) bool,
    ``outer_x`` (seeds, iterations, D), ``outer_f`` (seeds, iterations). Returns (seeds,) counts.
    (The run's stretching used the configured epsilon; this recount asks how many of the results
    it produced another (epsilon, accept_tol) would call distinct.)"""
    counts = []
    for ends, xs, fs in zip(outer_end, outer_x, outer_f):
        sol_x, sol_f = [], []
        for x, f in zip(xs[ends], fs[ends]):
            if not np.isfinite(f):
                continue
            distinct = all(np.linalg.norm(x - y) > epsilon for y in sol_x)
            good = not sol_f or f >= max(sol_f) - accept_tol
            if distinct and good:
                sol_x.append(x)
                sol_f.append(f)
        counts.append(len(sol_x))
    return np.array(counts, np.int64)


def sensitivity_table(runs: dict, epsilons=EPSILONS, tolerances=TOLERANCES) -> str:
    """Markdown: share of seeds with exactly one solution (median count) for every (epsilon,
    accept_tol) of the grid, recounted from the recorded outer results (:func:`recount`)."""
    head = "| ε (deg) | " + " | ".join(f"tol {t:g} m" if np.isfinite(t) else "tol ∞" for t in tolerances) + " |"
    rows = [head, "|---|" + "---|" * len(tolerances)]
    for e in epsilons:
        cells = []
        for t in tolerances:
            c = recount(runs["ssa_outer_end"], runs["ssa_outer_x"], runs["ssa_outer_f"], e, t)
            cells.append(f"{100 * np.mean(c == 1):.0f} % ({np.median(c):g})")
        rows.append(f"| {e:g} | " + " | ".join(cells) + " |")
    return "\n".join(rows)


def outer_distances(runs: dict) -> np.ndarray:
    """Per seed, the distance (degrees) between its first outer iteration's result and the later
    ones (pooled): the spread epsilon must span for "one solution"."""
    out = []
    for ends, xs in zip(runs["ssa_outer_end"], runs["ssa_outer_x"]):
        r = xs[ends]
        out += [np.linalg.norm(r[j] - r[0]) for j in range(1, len(r))]
    return np.array(out)


def solutions_text(runs: dict) -> str:
    """SSA's distinct solutions per seed (§4: the paper found one), its completed outer iterations,
    the stopping rule, the spread of the outer results, then every arm's :func:`on_bound_line`."""
    ns = runs["ssa_n_solutions"]
    d = outer_distances(runs)
    lines = [f"distinct solutions per seed: {np.bincount(ns, minlength=int(ns.max()) + 1).tolist()} "
             "(count of seeds with 0, 1, 2, ... solutions)",
             f"outer iterations completed: {np.bincount(runs['ssa_outer']).tolist()} | stopping rule fired (patience or "
             f"capacity) by the end: {int(runs['ssa_stopped'].sum())} of {len(ns)}",
             (f"distance of later outer results from the first one: median {np.median(d):.1f} deg "
              f"[{d.min():.1f}, {d.max():.1f}]" if len(d) else "no seed completed a second outer iteration")]
    lines += [on_bound_line(a, ob) for a, ob in on_bounds(runs).items()]
    return "\n".join(lines)


def median_ci(values: np.ndarray, level: float = 0.95, resamples: int = 2000, seed: int = 0) -> tuple[float, float]:
    """Bootstrap percentile interval of the median (fixed seed: the same file gives the same text)."""
    v = np.asarray(values, np.float64)
    rng = np.random.default_rng(seed)
    med = np.median(v[rng.integers(0, len(v), (resamples, len(v)))], axis=1)
    a = (1 - level) / 2
    return float(np.quantile(med, a)), float(np.quantile(med, 1 - a))


def _wilcoxon(d: np.ndarray, alternative: str = "two-sided", min_seeds: int = 6):
    """The signed-rank p of the differences ``d`` (:func:`mjxgait.study.stats.wilcoxon`); None below
    ``min_seeds``, 1 when every difference is 0."""
    d = np.asarray(d, np.float64)
    if len(d) < min_seeds:
        return None
    if np.all(d == 0):
        return 1.0
    return float(stats.wilcoxon(d, alternative=alternative).p)


def resim(runs: dict, field: str, arm: str | None = None) -> np.ndarray:
    """A re-simulation field (``resim_f``, ``noisy_f``, ``rigid_f``, ...) of x0 (``arm=None``) or of
    an arm's bests (seeds,): the gaits were simulated as ``[x0, ssa bests, sa bests]``."""
    return gait_columns(runs, runs[field], arm)


def gait_columns(runs: dict, v: np.ndarray, arm: str | None = None) -> np.ndarray:
    """The last axis of ``v``, one entry per re-walked gait ``[x0, ssa bests, sa bests]``: x0's (``arm=None``)
    or the arm's bests'."""
    if arm is None:
        return v[..., 0]
    i = arms(runs).index(arm)
    n = int(runs["seeds"])
    return v[..., 1 + i * n: 1 + (i + 1) * n]


def noise_gains(runs: dict, arm: str = "ssa") -> tuple[np.ndarray, np.ndarray]:
    """The noise curve of ``arm``: the servo-offset SDs (L,) degrees and per level and seed the mean of its best's
    noisy walks minus x0's (L, seeds), m; from the folder's noise curve (:func:`.rewalks.noise_curve`), else the
    re-walks' one level :data:`NOISE_DEG`."""
    if "curve_f" in runs:
        levels, f = np.asarray(runs["curve_deg"], np.float64), np.asarray(runs["curve_f"], np.float64)
    else:
        levels, f = np.array([NOISE_DEG]), np.asarray(runs["noisy_f"], np.float64)[None]
    return levels, gait_columns(runs, f, arm).mean(axis=1) - gait_columns(runs, f).mean(axis=1)[:, None]


def retained_curve(runs: dict, arm: str = "ssa") -> tuple[np.ndarray, np.ndarray]:
    """Per noise level (:func:`noise_gains`), the median noisy gain over x0 as a share of the median noiseless
    gain (``best_f - f(x0)``): 1 = the whole gain kept, 0 = none, < 0 = worse than x0 (ours, no threshold)."""
    levels, g = noise_gains(runs, arm)
    gain0 = float(np.median(runs[f"{arm}_best_f"]) - float(runs["f_x0"]))
    return levels, (np.median(g, axis=1) / gain0 if gain0 != 0 else np.full(len(levels), np.nan))


def noise_curve_text(runs: dict, arm: str = "ssa") -> str:
    """The retained gain at each noise level (:func:`retained_curve`), one line, marked ours."""
    levels, r = retained_curve(runs, arm)
    return ("noise curve (ours: the paper names no level): share of the noiseless gain kept by the bests' noisy "
            "walks over x0's, " + ", ".join(f"{d:g}° {100 * v:.0f} %" for d, v in zip(levels, r)))


def claim1_walks(runs: dict) -> int:
    """The fewest walks a seed of the folder's SSA arm made (x0's included)."""
    return int(np.min(runs["ssa_evaluations"][:, -1]))


def claim1_testable(runs: dict) -> bool:
    """Whether every seed made x0's walks and the paper's 2942 (claim 1 is about that budget)."""
    return claim1_walks(runs) >= 1 + PAPER_ITERATIONS


def verdicts(runs: dict) -> list[Verdict]:
    """Every claim of :mod:`.study` judged on the folder's record (:func:`mjxgait.study.judge`): claim 1 on the
    improvement of SSA's best within :data:`PAPER_WALKS` walks (not testable where a seed made fewer than x0's and
    the paper's 2942: the claim is about that budget), SSA vs SA on the paired final bests (not testable without
    the control), claim 2 on the seeds with one solution (not testable where a run holds one outer iteration: no
    second solution can be found), the noise claim once per level of the curve."""
    f_x0 = float(runs["f_x0"])
    imp = improvement(best_within(runs["ssa_best"], runs["ssa_evaluations"], PAPER_WALKS), f_x0)
    if claim1_testable(runs):
        out = [judge(CLAIM1, imp)]
    else:
        out = [not_testable(CLAIM1, f"{claim1_walks(runs)} walks per seed, fewer than the claim's {PAPER_ITERATIONS} "
                                    f"after x0's (here SSA's median improvement +{np.median(imp):.1f} %)")]
    if "sa" in arms(runs):
        out.append(judge(CLAIM_SA, runs["ssa_best_f"], runs["sa_best_f"]))
    else:
        out.append(not_testable(CLAIM_SA, "this folder holds no control arm"))
    ns = np.asarray(runs["ssa_n_solutions"])
    if int(runs["iterations"]) < 1 + 2 * int(runs["steps"]):
        out.append(not_testable(CLAIM2, "a run holds one outer iteration: SSA cannot find a second solution"))
    else:
        out.append(judge(CLAIM2, int(np.sum(ns == 1)), len(ns)))
    levels, g = noise_gains(runs)
    out += [judge(dataclasses.replace(CLAIM_NOISE, id=f"noise ({d:g}°)", statistic=f"per seed: the mean of its best's "
                                      f"noisy walks minus x0's at {d:g}° servo offsets, m"), row)
            for d, row in zip(levels, g)]
    return out


def fine_verdicts(runs: dict) -> list[Verdict]:
    """Claim 1 and SSA vs SA judged again on the same x0 and bests walked natively at half the run's timestep
    (``fine_f``, a run in the converged world), or [] where the folder has no such walks; claim 1 only where
    :func:`verdicts` judges it and the run's walks per seed are within :data:`PAPER_WALKS` (its final best is then
    its best within them). The other claims are not walked again there."""
    if "fine_f" not in runs:
        return []
    fine = {a: resim(runs, "fine_f", a) for a in arms(runs)}
    out = []
    if claim1_testable(runs) and int(np.max(runs["ssa_evaluations"][:, -1])) <= PAPER_WALKS:
        out.append(judge(CLAIM1, improvement(fine["ssa"], float(resim(runs, "fine_f")))))
    if "sa" in fine:
        out.append(judge(CLAIM_SA, fine["ssa"], fine["sa"]))
    return out


def dt_labels(by_world: dict[str, list[Verdict]], partial: tuple[str, ...] = ()) -> dict[str, str]:
    """``{claim id: label}`` over the verdicts of one study at several timesteps (``{world: verdicts}``): the
    verdict where every world gives the same, else "dt-dependent (shipped: …, converged: …)". A world in
    ``partial`` (the bests re-walked at half the timestep, :func:`fine_verdicts`) judges only some claims and is
    left out of the others; any other world without a claim's verdict reads "not run"."""
    ids = list(dict.fromkeys(v.claim.id for vs in by_world.values() for v in vs))
    out = {}
    for i in ids:
        words = {w: v.verdict for w, vs in by_world.items() for v in vs if v.claim.id == i}
        worlds = [w for w in by_world if w in words or w not in partial]
        same = len(set(words.values())) == 1 and len(words) == len(worlds)
        out[i] = next(iter(words.values())) if same else "dt-dependent (" + ", ".join(
            f"{w}: {words.get(w, 'not run')}" for w in worlds) + ")"
    return out


def results_block(by_label: dict[str, dict]) -> str:
    """The documentation page's results block (docs/papers/lima.md, between its ``lima-results`` markers) from the
    study folders' records by label (``{"shipped": runs, "converged": runs, "p2p": runs, ...}``, those that exist;
    a label other than its folder's world is printed beside it): per folder the robot, budget, f(x0), the walks to
    the best and the noise curve, the verdict table; then, per robot and chain layout, the label of every claim over
    the worlds it ran in, the bests re-walked at half the timestep among them (:func:`fine_verdicts`;
    :func:`dt_labels`: a verdict is dt-dependent only between two timesteps of one robot and one layout)."""
    parts, judged, partial = [], {}, []
    for label, runs in by_label.items():
        b, vs, fine = recorded_budget(runs), verdicts(runs), fine_verdicts(runs)
        worlds = judged.setdefault((b.robot, b.chains, b.steps), {})
        worlds[b.world] = vs
        if fine:
            partial.append(f"{b.world} bests at half dt")
            worlds[partial[-1]] = fine
        name = f"{b.world} world" if label == b.world else f"{label}: {b.world} world"
        parts.append(f"**{name}, {b.robot}** ({b.seeds} seeds x {b.iterations} iterations x {b.chains} chains, "
                     f"{b.steps} SA steps per outer iteration, {b.duration:g} s walks; "
                     f"f(x0) = {float(runs['f_x0']):.4f} m)\n\n"
                     f"- {walks_to_best_text(runs)}\n- {noise_curve_text(runs)}\n"
                     + (f"- {convergence_text(runs)}\n" if "fine_f" in runs else "") + f"\n{markdown(vs)}"
                     + (f"\n\nThe same x0 and bests walked at half the timestep:\n\n{markdown(fine)}" if fine else ""))
    for (robot, chains, steps), worlds in judged.items():
        labels = dt_labels(worlds, tuple(partial))
        parts.append(f"Labels on {robot} at {chains} chains x {steps} steps over its worlds ({', '.join(worlds)}): "
                     + "; ".join(f"{i}: **{w}**" for i, w in labels.items())
                     + ("" if len(worlds) > 1 else " (one world run: no verdict can be called dt-dependent yet)"))
    return "\n\n".join(parts)


def falls_text(runs: dict) -> str:
    """Falls of x0 and of every arm's bests on the headline model (re-walked natively), with the
    distance at the feet (the fitness) against the torso's (which a fall's lunge would inflate)."""
    lines = [f"x0: {'falls' if resim(runs, 'resim_fallen') else 'does not fall'} in the {float(runs['duration'])} s walk; "
             f"feet {resim(runs, 'resim_support'):.3f} m, torso {resim(runs, 'resim_torso'):.3f} m"]
    for a in arms(runs):
        fl = resim(runs, "resim_fallen", a)
        lunge = resim(runs, "resim_torso", a) - resim(runs, "resim_support", a)
        lines.append(f"{a.upper()} bests: {int(fl.sum())} of {len(fl)} fall; torso - feet distance median "
                     f"{1000 * np.median(lunge):+.1f} mm [{1000 * lunge.min():+.1f}, {1000 * lunge.max():+.1f}]")
    return "\n".join(lines)


#: a best is converged when its walk at half the timestep is within this share of its walk (issue 39 item 1)
CONVERGED_WITHIN = 0.02


def convergence_text(runs: dict) -> str:
    """x0 and every arm's bests walked natively at half the run's timestep against the native re-walk (a run in
    the converged world; :func:`.rewalks.rewalk`'s ``fine_f``), or '' where the folder has no such walks."""
    if "fine_f" not in runs:
        return ""
    def move(a):
        return resim(runs, "fine_f", a) / resim(runs, "resim_f", a) - 1

    parts = [f"x0 {100 * float(move(None)):+.1f} %"]
    for a in arms(runs):
        m = np.abs(move(a))
        parts.append(f"{a.upper()} bests {int(np.sum(m < CONVERGED_WITHIN))} of {m.size} within "
                     f"{100 * CONVERGED_WITHIN:g} % (median {100 * np.median(m):.1f} %, largest {100 * m.max():.1f} %)")
    return "at half the timestep (natively): " + "; ".join(parts)


def transfer_text(runs: dict) -> str:
    """The bests re-walked on the other backend (:func:`transfer_walks`; files without it: natively)
    against their scores in the run (the transfer between backends), on the rigid-joint control model (a robot
    with a rigid twin) and at half the timestep (:func:`convergence_text`, a run in the converged world)."""
    lines = []
    field, other = ("transfer_f", str(runs["transfer_backend"])) if "transfer_f" in runs else ("resim_f", "native")
    for a in arms(runs):
        d = resim(runs, field, a) - runs[f"{a}_best_f"]
        imp_n = improvement(resim(runs, field, a), resim(runs, field))
        line = (f"{a.upper()}: {other} - {runs['backend']} per best median {1000 * np.median(d):+.1f} mm "
                f"[{1000 * d.min():+.1f}, {1000 * d.max():+.1f}]; improvement on {other} +{np.median(imp_n):.0f} %")
        if "rigid_f" in runs:  # only a robot with a rigid twin (config.RIGID_TWIN) has the control
            imp_r = improvement(resim(runs, "rigid_f", a), resim(runs, "rigid_f"))
            line += (f"; on the rigid-joint control {np.median(imp_r):+.0f} % (x0 {resim(runs, 'rigid_f'):.3f} m, "
                     f"{int(resim(runs, 'rigid_fallen', a).sum())} bests fall)")
        lines.append(line)
    if "fine_f" in runs:
        lines.append(convergence_text(runs))
    return "\n".join(lines)


def _verdict_line(v: Verdict) -> str:
    return f"**{v.claim.id}{'' if v.claim.source == 'paper' else ' (ours)'}: {v.verdict}** ({v.why})"


def summary(runs: dict) -> str:
    """The verdicts on the paper's claims (§4-5) and ours (:func:`verdicts`), then the walks to the best, the
    noise curve, the falls, bounds and speed findings, as Markdown, from the folder's record alone."""
    f_x0 = float(runs["f_x0"])
    imp = {a: improvement(runs[f"{a}_best_f"], f_x0) for a in arms(runs)}
    ns = runs["ssa_n_solutions"]
    vs = {v.claim.id: v for v in verdicts(runs)}
    lines = ["### Summary",
             f"- **f(x0) = {f_x0:.3f} m** (paper 0.089 m) on the {runs['robot']} model in the {runs['world']} world, "
             f"{'falling' if resim(runs, 'resim_fallen') else 'without falling'} in the {float(runs['duration'])} s walk.",
             f"- Claim 1, SSA improves x0 by 95 % (2942 iterations): {_verdict_line(vs['1'])}. Median SSA improvement "
             f"+{np.median(imp['ssa']):.0f} % ({imp['ssa'].min():+.0f} … {imp['ssa'].max():+.0f} %) with "
             f"{int(np.median(runs['ssa_evaluations'][:, -1]))} walks per seed; best walk {runs['ssa_best_f'].max():.3f} m."]
    dm = float(np.median(runs["ssa_best_f"] - runs["sa_best_f"])) if "sa" in imp else float("nan")
    lines.append(f"- SSA vs plain SA at equal walks (paired by seed): {_verdict_line(vs['SSA vs SA'])}."
                 + (f" SA median +{np.median(imp['sa']):.0f} %; SSA − SA per seed median {1000 * dm:+.1f} mm." if "sa" in imp
                    else ""))
    lines.append(f"- {walks_to_best_text(runs)}.")
    lines.append(f"- Claim 2, one solution: {_verdict_line(vs['2'])}; counts {np.bincount(ns).tolist()}, stopping rule "
                 f"fired in {int(runs['ssa_stopped'].sum())} of {len(ns)} runs; ε = {EPSILON_USED:g}° and accept_tol = "
                 f"{TOL_USED:g} m (the sensitivity table shows the count under other choices).")
    noise = [v for k, v in vs.items() if k.startswith("noise")]
    lines.append("- Works in a noisy system (§5), per servo-offset SD (ours): "
                 + "; ".join(f"{v.claim.id.split('(')[1][:-1]} **{v.verdict}** (gain {1000 * v.estimate:+.1f} mm, "
                             f"p = {v.p:.2g}, n = {v.n})" for v in noise) + f". {noise_curve_text(runs)}.")
    lines.append(f"- **Claim 3, 3030 s on a Core i7: not comparable as a claim, measured:** {float(runs['ssa_wall_s']):.1f} s for "
                 f"{len(ns)} runs at once on {runs['device']} (compilation included).")
    fl = resim(runs, "resim_fallen", "ssa")
    lines.append(f"- **Falls:** {int(fl.sum())} of {len(fl)} SSA bests fall; the distance is taken at the feet up to the "
                 f"fall onset, so no best scores a lunge.")
    share = on_bound(runs["ssa_best_x"], runs["lower"], runs["upper"], runs["x0"]).share
    lines.append(f"- Bests on a bound: {100 * share:.1f} % of SSA's coordinates — "
                 + ("the ±2° box constrains the search (a finding about the paper's ranges)." if share > 0.1
                    else "the ±2° box is rarely binding."))
    rep, duration = report(runs), float(runs["duration"])
    lines.append(f"- **Speed.** The best gait walks {rep['best']['walk_distance_m']:.3f} m in {duration} s "
                 f"({100 * rep['best']['walk_distance_m'] / duration:.1f} cm/s); the paper gives no walk time.")
    return "\n".join(lines)


#: the figures' colour of each arm
COLORS = {"ssa": "tab:blue", "sa": "tab:orange"}


def progress_figure(runs: dict):
    """Fig. 6 analogue: every seed's best-so-far against evaluations (thin), the median over seeds
    (thick), per arm; the paper's f(x0) and optimum (dotted), our f(x0), the paper's 2942 iterations."""
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 3.8))
    for a in arms(runs):
        ev, b = runs[f"{a}_evaluations"], runs[f"{a}_best"]
        for s in range(b.shape[0]):
            ax.plot(ev[s], b[s], color=COLORS[a], lw=0.5, alpha=0.35)
        ax.plot(np.median(ev, axis=0), np.median(b, axis=0), color=COLORS[a], lw=2.2,
                label=f"{a.upper()} (median of {b.shape[0]} seeds)")
    ax.axhline(PAPER_F_X0, color="0.3", ls=":", lw=1)
    ax.text(0, PAPER_F_X0, " paper f(x0)", va="bottom", fontsize=8)
    ax.axhline(PAPER_BEST, color="0.3", ls=":", lw=1)
    ax.text(0, PAPER_BEST, " paper optimum", va="bottom", fontsize=8)
    ax.axhline(float(runs["f_x0"]), color="k", lw=0.8)
    ax.text(0, float(runs["f_x0"]), " our f(x0)", va="top", fontsize=8)
    ax.axvline(PAPER_ITERATIONS, color="0.6", ls="--", lw=0.8)
    ax.set_xlabel("evaluations (walks)")
    ax.set_ylabel("best distance walked (m)")
    ax.grid(alpha=0.3)
    ax.legend(loc="lower right")
    ax.set_title("best-so-far distance (Fig. 6 analogue)")
    fig.tight_layout()
    return fig


def deviation_figure(best_x: np.ndarray, x0: np.ndarray, alpha: float = 2.0):
    """SSA's bests relative to x0 per joint (eq. 3's columns), all keyframes and seeds pooled, with
    the bounds +- ``alpha`` (§4)."""
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 2.6))
    d = best_x - x0
    ax.boxplot(d.reshape(-1, JOINTS))  # rows: (seed, keyframe), columns: eq. 3 columns
    ax.set_xticks(range(1, JOINTS + 1), [c.replace("_", "\n") for c in LIMA_COLUMNS])
    ax.axhline(alpha, color="r", lw=0.6)
    ax.axhline(-alpha, color="r", lw=0.6)
    ax.set_ylabel("best - x0 (deg)")
    ax.tick_params(axis="x", labelsize=6)
    ax.set_title("SSA bests relative to x0, per joint (all keyframes, seeds)")
    fig.tight_layout()
    return fig


