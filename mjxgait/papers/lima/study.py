"""The lima study (Lima et al., "Optimization of a humanoid robot gait: multilocal optimization
approach"): the paper's reference numbers (§4) and the notebook's study (``notebooks/lima.ipynb``):
its :class:`Budget`, the runs (:func:`run`: SSA and the plain-SA control, every seed warm-started
at x0), the runs file, the statistics, the verdicts and summary text and the figures, as small
functions over explicit inputs."""

from __future__ import annotations

import ast
import dataclasses
import time

import jax
import jax.numpy as jnp
import numpy as np

from mjxgait import experiments, loop
from mjxgait.optim import SimulatedAnnealing
from mjxgait.papers.lima.config import LimaConfig
from mjxgait.papers.lima.gait import JOINTS, LIMA_COLUMNS, x0 as lima_x0
from mjxgait.studies import device, read_runs, should_run, write_runs  # noqa: F401  (the study's runs-file helpers)

PAPER_F_X0 = 0.089202  # m, f(x0) (§4)
PAPER_BEST = 0.174153  # m, the SSA optimum (§4)
PAPER_SECONDS = 3030.0  # s on an Intel Core i7-2600 3.4 GHz (§4)
PAPER_ITERATIONS = 2942  # (§4)

# ----------------------------------------------------------------------------------------------
# The notebook's study (notebooks/lima.ipynb): budget, runs, runs file, statistics, text, figures
# ----------------------------------------------------------------------------------------------

#: the PRNG key of every arm's runs (the same key for SSA and the control: paired seeds)
KEY_SEED = 12
#: the key of the single evaluation of f(x0) (the walk is deterministic; the key is unused noise)
F_X0_KEY_SEED = 0
#: a best coordinate counts as on a bound within this many degrees of x0 +- alpha
BOUND_TOL_DEG = 0.01


@dataclasses.dataclass(frozen=True)
class Budget:
    """The notebook's budget (§4 gives the paper's: one run of 2942 iterations).

    Attributes:
      seeds: independent SSA runs (and control runs), all in one compiled call per arm.
      chains: SA chains side by side = evaluations per loop iteration.
      iterations: loop iterations (``chains x iterations`` walks per seed at most).
      steps: SA steps per SSA outer iteration.
      duration: walk time per evaluation, s.
      control: also run the plain-SA control (same chains, schedule and budget, no stretching).
    """

    seeds: int = 32
    chains: int = 32
    iterations: int = 100
    steps: int = 40
    duration: float = 3.3
    control: bool = True

    def __post_init__(self):
        for f in ("seeds", "chains", "iterations", "steps"):
            if int(getattr(self, f)) < 1:
                raise ValueError(f"lima Budget.{f} must be >= 1, got {getattr(self, f)!r}")
        if not self.duration > 0:
            raise ValueError(f"lima Budget.duration must be > 0, got {self.duration!r}")


#: "paper": the budget the committed runs file was made at (32 seeds x 100 iterations x 32 chains,
#: 3200 walks per seed, about the paper's 2942); "smoke": the tiny one of tests/test_notebooks.py
BUDGETS = {
    "paper": Budget(),
    "smoke": Budget(seeds=2, chains=4, iterations=3, steps=2, duration=0.5),
}


def budget(name: str = "paper") -> Budget:
    """The preset ``name`` of :data:`BUDGETS` (the notebook's ``MJXGAIT_BUDGET``)."""
    if name not in BUDGETS:
        raise ValueError(f"unknown lima budget {name!r}; choose one of {sorted(BUDGETS)}")
    return BUDGETS[name]


def overrides(budget_: Budget) -> dict:
    """The lima experiment's config overrides at ``budget_`` (``experiments.get("lima", **...)``)."""
    return {"chains": budget_.chains, "iterations": budget_.iterations, "steps": budget_.steps,
            "duration": budget_.duration}


def recorded_budget(runs: dict) -> Budget:
    """The budget a runs file records (its ``control``: whether the "sa" arm is in it)."""
    return Budget(seeds=int(runs["seeds"]), chains=int(runs["chains"]), iterations=int(runs["iterations"]),
                  steps=int(runs["steps"]), duration=float(runs["duration"]), control="sa" in arms(runs))


def budget_line(budget_: Budget) -> str:
    """The notebook's budget line."""
    return (f"budget: {budget_.seeds} seeds x {budget_.iterations} iterations x {budget_.chains} chains, "
            f"{budget_.steps} SA steps per outer iteration, {budget_.duration} s walks, control={budget_.control}")


def control(ssa, iterations: int) -> SimulatedAnnealing:
    """The control arm: plain simulated annealing with SSA's chains and schedule over the whole
    budget (one annealing of ``iterations`` steps: no stretching, no restarts; §3 without eq. 1-2)."""
    return SimulatedAnnealing(chains=ssa.chains, steps=iterations, t0=ssa.t0, t_final=ssa.t_final, step0=ssa.step0,
                              step_final=ssa.step_final, start="x0")


def run(budget_: Budget, key: jax.Array | None = None) -> dict:
    """Every run of the notebook at ``budget_``: f(x0), then one compiled :func:`mjxgait.run_seeds`
    call per arm ("ssa", with ``control`` also "sa"), ``budget_.seeds`` runs each, all warm-started
    at x0 (iteration 0 evaluates x0, so ``<arm>_best[:, 0]`` is f(x0)); wall times include
    compilation. Then x0 and the best seed's best gait are re-simulated (:attr:`Experiment.report`).

    Returns the runs file's contents, a flat dict of numpy arrays: the budget (``seeds``, ``chains``,
    ``iterations``, ``steps``, ``duration``), ``f_x0``, ``x0`` (100,), ``lower``/``upper`` (100,),
    ``device``, ``backend``, ``key``, ``arms``; per arm ``<arm>_best``/``_mean``/``_evaluations``/
    ``_done`` (seeds, iterations), ``_best_x`` (seeds, 100), ``_best_f`` (seeds,), ``_wall_s``; for
    SSA ``ssa_n_solutions``/``_outer`` (seeds,), ``ssa_solutions_x`` (seeds, max_solutions, 100),
    ``ssa_solutions_f`` (seeds, max_solutions), ``ssa_n_solutions_trace`` (seeds, iterations); and
    ``report`` (the repr of ``{"x0": ..., "best": ...}``).
    """
    key = jax.random.PRNGKey(KEY_SEED) if key is None else key
    exp = experiments.get("lima", **overrides(budget_))
    x0 = jnp.asarray(lima_x0())
    f_x0 = float(exp.problem.evaluate(jax.random.PRNGKey(F_X0_KEY_SEED), x0[None])[0])
    arms_ = {"ssa": exp.optimizer}
    if budget_.control:
        arms_["sa"] = control(exp.optimizer, budget_.iterations)
    record = dict(f_x0=np.float64(f_x0), x0=np.asarray(x0), lower=exp.problem.space.lower, upper=exp.problem.space.upper,
                  seeds=np.int64(budget_.seeds), chains=np.int64(budget_.chains),
                  iterations=np.int64(budget_.iterations), steps=np.int64(budget_.steps),
                  duration=np.float64(budget_.duration), device=np.array(device()),
                  backend=np.array(exp.simulator.resolved_backend), key=np.asarray(key), arms=np.array(list(arms_)))
    for name, opt in arms_.items():
        t0 = time.perf_counter()
        res = loop.run_seeds(exp.problem, opt, seeds=budget_.seeds, iterations=budget_.iterations, key=key, x0=x0)
        jax.block_until_ready(res)
        wall = time.perf_counter() - t0
        h = jax.tree.map(np.asarray, res.history)
        record.update({f"{name}_best": h.best, f"{name}_mean": h.mean, f"{name}_evaluations": h.evaluations,
                       f"{name}_done": h.done, f"{name}_best_x": np.asarray(res.best_x),
                       f"{name}_best_f": np.asarray(res.best_f), f"{name}_wall_s": np.float64(wall)})
        if name == "ssa":
            st = res.state
            record.update(ssa_n_solutions=np.asarray(st.n_solutions), ssa_solutions_x=np.asarray(st.solutions_x),
                          ssa_solutions_f=np.asarray(st.solutions_f), ssa_outer=np.asarray(st.outer),
                          ssa_n_solutions_trace=h.metrics.n_solutions)
    # the best gait of the best seed: does it fall?
    i = int(np.argmax(record["ssa_best_f"]))
    rep_best = exp.report(np.asarray(exp.problem.space.expand(jnp.asarray(record["ssa_best_x"][i]))))
    rep_x0 = exp.report(np.asarray(exp.problem.space.expand(x0)))
    record["report"] = np.array(repr({"x0": rep_x0, "best": rep_best}))
    return record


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
            f"{PAPER_SECONDS:.0f} s\nmedian seed reaches +25 % after {ev25} evaluations")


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


def solutions_text(runs: dict) -> str:
    """SSA's distinct solutions per seed (§4: the paper found one), its completed outer iterations
    and how many seeds stopped before the budget, then every arm's :func:`on_bound_line`."""
    ns = runs["ssa_n_solutions"]
    lines = [f"distinct solutions per seed: {np.bincount(ns, minlength=int(ns.max()) + 1).tolist()} "
             "(count of seeds with 0, 1, 2, ... solutions)",
             f"outer iterations completed: {np.bincount(runs['ssa_outer']).tolist()} | stopped (patience or capacity) "
             f"before the budget: {int(runs['ssa_done'][:, -1].sum())} of {len(ns)}"]
    lines += [on_bound_line(a, ob) for a, ob in on_bounds(runs).items()]
    return "\n".join(lines)


def claim1_verdict(median_improvement: float) -> str:
    """Claim 1 (§4: +95 %): "holds" from +80 %, "partly" from +25 %, else "not reproduced"."""
    return "holds" if median_improvement >= 80 else ("partly" if median_improvement >= 25 else "not reproduced")


def claim2_verdict(n_solutions: np.ndarray) -> tuple[str, float]:
    """Claim 2 (§4: SSA "was capable to identify only one solution"): the share of seeds with
    exactly one solution; "holds" when at least half, "partly" when any, else "not reproduced"."""
    one = float(np.mean(n_solutions == 1))
    return ("holds" if one >= 0.5 else "partly" if one > 0 else "not reproduced"), one


def paired_test(ssa_best_f: np.ndarray, sa_best_f: np.ndarray, min_seeds: int = 6):
    """Wilcoxon signed-rank test of SSA against the control, paired by seed; None below ``min_seeds``."""
    from scipy import stats

    return stats.wilcoxon(ssa_best_f, sa_best_f) if len(sa_best_f) >= min_seeds else None


def summary(runs: dict) -> str:
    """The verdicts on the paper's three claims (§4) and the control, bounds, falls and speed
    findings, as Markdown, from a runs file's contents alone."""
    f_x0 = float(runs["f_x0"])
    imp = {a: improvement(runs[f"{a}_best_f"], f_x0) for a in arms(runs)}
    ns = runs["ssa_n_solutions"]
    mi = np.median(imp["ssa"])
    ev25 = evaluations_to_gain(runs["ssa_best"], runs["ssa_evaluations"], f_x0)
    lines = ["### Summary",
             f"- **Claim 1, SSA improves x0 by 95 % (2942 iterations): {claim1_verdict(mi)}** at this budget. Median over {len(imp['ssa'])} seeds of "
             f"best / f(x0) - 1 = +{mi:.0f} % (range {imp['ssa'].min():+.0f} … {imp['ssa'].max():+.0f} %) with "
             f"{int(np.median(runs['ssa_evaluations'][:, -1]))} evaluations per seed; f(x0) = {f_x0:.3f} m here vs 0.089 m in SimTwo. "
             f"The median seed is +25 % after {ev25} evaluations."]
    if "sa" in imp:
        w = paired_test(runs["ssa_best_f"], runs["sa_best_f"])
        lines.append(f"- **Control (plain SA, same chains, schedule and budget):** median +{np.median(imp['sa']):.0f} %; "
                     f"SSA − SA per seed (paired) median {1000 * np.median(runs['ssa_best_f'] - runs['sa_best_f']):+.1f} mm"
                     + (f", Wilcoxon p = {w.pvalue:.2g}" if w is not None else " (too few seeds for a test)") + ".")
    v2, one = claim2_verdict(ns)
    lines.append(f"- **Claim 2, one solution: {v2}** ({100 * one:.0f} % of seeds found exactly one; counts {np.bincount(ns).tolist()}); "
                 "what counts as a solution depends on ε and the acceptance tolerance, which the paper does not print.")
    lines.append(f"- **Claim 3, 3030 s on a Core i7: not comparable as a claim, measured:** {float(runs['ssa_wall_s']):.1f} s for "
                 f"{len(ns)} runs at once on {runs['device']} (compilation included).")
    share = on_bound(runs["ssa_best_x"], runs["lower"], runs["upper"], runs["x0"]).share
    lines.append(f"- Bests on a bound: {100 * share:.1f} % of SSA's coordinates — "
                 + ("the ±2° box constrains the search (a finding about the paper's ranges)." if share > 0.1
                    else "the ±2° box is rarely binding."))
    rep, duration = report(runs), float(runs["duration"])
    lines.append(f"- **Falls.** x0 {'falls' if rep['x0']['fallen'] else 'does not fall'} within the {duration} s walk "
                 f"(torso tilt > 45°), the best gait {'falls too' if rep['best']['fallen'] else 'does not'}: both score by the fall rule "
                 f"of `walk_distance` (distance at the fall × share of the walk time stood). The paper reports distances, not falls; "
                 f"its x0 came from hand tuning on SimTwo's robot, ours is an estimate of that robot (models/README.md).")
    lines.append(f"- **Speed.** The best gait covers {rep['best']['walk_distance_m']:.3f} m-equivalent in {duration} s "
                 f"({100 * rep['best']['walk_distance_m'] / duration:.1f} cm/s); the paper gives no walk time, so its "
                 f"0.174 m cannot be turned into a speed to compare.")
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
