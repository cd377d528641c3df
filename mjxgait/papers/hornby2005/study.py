"""The hornby2005 studies: the paper's numbers, Table VI's surface x robot variants, and walk
statistics of given gaits; and the notebook's study (``notebooks/hornby2005.ipynb``): its
:class:`Budget`, the runs (:func:`run`), the runs file, the claims' statistics, verdicts and text and
the figure, as small functions over explicit inputs."""

from __future__ import annotations

import dataclasses
import math
import time
import warnings

import jax
import jax.numpy as jnp
import numpy as np

from mjxgait import robots, terrain
from mjxgait.papers.hornby2005.experiment import assess
from mjxgait.papers.hornby2005.gait import BEST_ERS110
from mjxgait.studies import device, read_runs, should_run, write_runs  # noqa: F401  (the study's runs-file helpers)

#: Paper numbers, cm/min: §III and Table VI (evolved on regular / obstructed carpet).
PAPER = {
    "openr_pace_cm_min": 1020.0, "openr_trot_cm_min": 650.0, "hand_crawl_cm_min": (500.0, 600.0),
    "openr_pace_initial_draws": 84, "ers110_seeded_cm_min": 900.0,
    "table6": {"office_carpet": (387.0, 600.0), "robocup_carpet": (369.0, 598.0), "tatami": (369.0, 576.0),
               "wood": (387.0, 443.0)},
}


SURFACES = ("office_carpet", "robocup_carpet", "tatami", "wood")  # Table VI columns


BODY_LENGTH_CM = {"sony_openr": 25.0, "sony_ers110": 27.0}  # models/README.md (OPEN-R: 1020 cm/min = 40 bl/min)


def table6_variants(robot: robots.Robot, key: jax.Array, n_robots: int = 3) -> tuple[dict, list]:
    """Model-field variants for Table VI: every surface of :data:`SURFACES` x ``n_robots`` robot variants
    (:func:`mjxgait.terrain.sample_variants`), rows surface-major; and the row labels."""
    surf = terrain.surface_variants(robot, [s for s in SURFACES for _ in range(n_robots)])
    rv = terrain.sample_variants(key, robot, n_robots)
    rv = jax.tree.map(lambda a: jnp.tile(a, (len(SURFACES),) + (1,) * (a.ndim - 1)), rv)
    labels = [(s, i) for s in SURFACES for i in range(n_robots)]
    return {**surf, **rv}, labels


# ----------------------------------------------------------------------------------------------
# The notebook's study (notebooks/hornby2005.ipynb): budget, runs, runs file, statistics, text, figures
# ----------------------------------------------------------------------------------------------

#: the five experiments of the paper (§III, §IV), in the notebook's (and the runs file's) order
EXPS = ("hornby2005-openr-pace", "hornby2005-openr-trot", "hornby2005-ers110", "hornby2005-ers110-obstructed",
        "hornby2005-ers110-seeded")
#: the short names: the runs file's key prefixes and :attr:`Budget.only`'s values
SHORT = {e: e.split("-", 1)[1] for e in EXPS}
#: the notebook's PRNG key seed (experiment i runs on ``fold_in(key, i)``, its bests' re-simulation on
#: ``fold_in(key, 100 + i)``)
KEY_SEED = 2005
#: bootstrap resamples of the difference of medians; the significance level of the verdicts
BOOT, ALPHA = 10_000, 0.05
#: the part of a budget per robot (:meth:`Budget.part`)
PART_FIELDS = ("seeds", "evaluations", "duration", "switch_s", "trials", "population", "batch")


@dataclasses.dataclass(frozen=True)
class Budget:
    """What the notebook simulates when it runs (``MJXGAIT_RUN``), chosen by name with
    ``MJXGAIT_BUDGET``; the OPEN-R runs (``openr_*``, §III) and the ERS-110 runs (``ers_*``, §IV)
    have their own numbers, since the committed runs file holds them at different budgets.

    Attributes:
      openr_seeds / ers_seeds: seeds of each run (the paper: one run each).
      openr_evaluations / ers_evaluations: counted evaluations per run (§III: ~330-600; §IV: 500);
        the loop length follows from them (:func:`iterations_for`).
      openr_duration / ers_duration: s of walking per trial (§II-C: 7).
      openr_switch_s / ers_switch_s: s switching into the gait before the walk (§III: 1).
      openr_trials / ers_trials: trials per evaluation (§II-C: 3).
      openr_population / ers_population: EA population (§II-D: 30).
      openr_batch / ers_batch: EA steps per iteration (1 = the paper's sequence).
      only: the experiments to (re)run (short names of :data:`SHORT`), the others kept from the stored
        runs file (a long budget can run in parts); ``None``: all five. The Table VI analogue is
        recomputed whenever ``ers110`` or ``ers110-obstructed`` runs.
    """

    openr_seeds: int = 4
    openr_evaluations: int = 40
    openr_duration: float = 1.0
    openr_switch_s: float = 0.5
    openr_trials: int = 1
    openr_population: int = 12
    openr_batch: int = 4
    ers_seeds: int = 3
    ers_evaluations: int = 500
    ers_duration: float = 7.0
    ers_switch_s: float = 1.0
    ers_trials: int = 3
    ers_population: int = 30
    ers_batch: int = 10
    only: tuple[str, ...] | None = None

    def __post_init__(self):
        for robot in ("openr", "ers"):
            for f in ("seeds", "evaluations", "trials", "population", "batch"):
                if int(getattr(self, f"{robot}_{f}")) < 1:
                    raise ValueError(f"hornby2005 Budget.{robot}_{f} must be >= 1, got {getattr(self, f'{robot}_{f}')!r}")
        if self.only is not None and (not self.only or set(self.only) - set(SHORT.values())):
            raise ValueError(f"hornby2005 Budget.only must name experiments of {list(SHORT.values())}, got {self.only!r}")

    def part(self, experiment: str) -> dict:
        """The :data:`PART_FIELDS` of ``experiment`` (a name of :data:`EXPS` or :data:`SHORT`)."""
        robot = "ers" if "ers110" in experiment else "openr"
        return {f: getattr(self, f"{robot}_{f}") for f in PART_FIELDS}

    def todo(self) -> tuple[str, ...]:
        """The experiments (names of :data:`EXPS`) a run simulates, in :data:`EXPS`' order."""
        return tuple(e for e in EXPS if self.only is None or SHORT[e] in self.only)


BUDGETS: dict[str, Budget] = {
    "paper": Budget(),
    "full": Budget(openr_seeds=100, openr_evaluations=500, openr_duration=7.0, openr_switch_s=1.0, openr_trials=3,
                   openr_population=30, openr_batch=10, ers_seeds=10),
    "smoke": Budget(openr_seeds=2, openr_evaluations=8, openr_duration=0.3, openr_switch_s=0.2, openr_trials=1,
                    openr_population=6, openr_batch=2, ers_seeds=2, ers_evaluations=8, ers_duration=0.3,
                    ers_switch_s=0.2, ers_trials=1, ers_population=6, ers_batch=2, only=("ers110-seeded",)),
}
"""``paper``: the budget the committed runs file holds (OPEN-R: 4 seeds x 40 evaluations, 1 trial of
0.5 s switch + 1 s walk, population 12, batch 4 -- a CPU smoke budget; ERS-110: 3 seeds x 500
evaluations, 3 trials of 1 s + 7 s, population 30, batch 10 -- the paper's budget per run); ``full``: the
notebook's former environment defaults (OPEN-R 100 seeds, ERS-110 10 seeds, the paper's numbers
everywhere: a GPU job); ``smoke``: the tiny budget of tests/test_notebooks.py (only ``ers110-seeded``
re-runs, the other experiments are kept from the runs file)."""


def budget(name: str | None = None) -> Budget:
    """The preset ``name`` of :data:`BUDGETS` (``None`` or empty: ``"paper"``)."""
    name = name or "paper"
    if name not in BUDGETS:
        raise ValueError(f"unknown hornby2005 budget {name!r}; choose one of {sorted(BUDGETS)}")
    return BUDGETS[name]


def iterations_for(evaluations: int, population: int, batch: int) -> int:
    """Loop length reaching ``evaluations`` counted evaluations in most seeds: the initial phase (>= 1
    iteration of 3 ``batch`` draws until ``population`` stand, §II-D) then >= ``batch`` counted
    evaluations per iteration (children; re-evaluations at age 4 add ~10-40 %)."""
    return max(2, math.ceil(population / (3 * batch)) + math.ceil(max(evaluations - population, 1) / (1.1 * batch)))


def overrides(budget_: Budget, experiment: str) -> dict:
    """The config overrides of ``experiment`` (a name of :data:`EXPS`) at ``budget_``."""
    p = budget_.part(experiment)
    return dict(duration=p["duration"], switch_s=p["switch_s"], trials=p["trials"], population=p["population"],
                batch=p["batch"], iterations=iterations_for(p["evaluations"], p["population"], p["batch"]))


def budget_line(budget_: Budget) -> str:
    """The notebook's budget line."""
    o, e = budget_.part("openr"), budget_.part("ers110")
    return (f"budget: OPEN-R {o['seeds']} seeds x {o['evaluations']} evaluations "
            f"({iterations_for(o['evaluations'], o['population'], o['batch'])} iterations), {o['trials']} trials x "
            f"({o['switch_s']} s switch + {o['duration']} s walk), population {o['population']}, batch {o['batch']}; "
            f"ERS-110 {e['seeds']} seeds x {e['evaluations']} evaluations "
            f"({iterations_for(e['evaluations'], e['population'], e['batch'])} iterations), {e['trials']} trials x "
            f"({e['switch_s']} s switch + {e['duration']} s walk), population {e['population']}, batch {e['batch']}; "
            f"experiments: {'all' if budget_.only is None else ', '.join(budget_.only)}")


def run_experiment(name: str, budget_: Budget, key: jax.Array, rescore_key: jax.Array) -> tuple[dict, str]:
    """One experiment of :data:`EXPS` at ``budget_``: ONE ``run_seeds`` call; an OPEN-R run's every
    seed's best is re-simulated on the flat carpet (``rescore_key``: its trial noise).

    Returns ``({field: array}, printed line)``: the runs file's fields of the experiment (without the
    ``<short name>/`` prefix), the per-iteration history ``(seeds, iterations)`` -- "best" (best so
    far), "pop_best", "pop_mean" (the population's best and mean stored fitness), "evaluations",
    "invalid", "filled_t" -- the final state, the budget and the search space.
    """
    from mjxgait import experiments

    p = budget_.part(name)
    exp = experiments.get(name, **overrides(budget_, name))
    dev = device()
    t0 = time.perf_counter()
    res = exp.run(seeds=p["seeds"], key=key)  # ONE run_seeds call
    jax.block_until_ready(res.best_f)
    wall = time.perf_counter() - t0
    h, m = res.history, res.history.metrics
    rec = {"best": np.asarray(h.best), "pop_best": np.asarray(m.best), "pop_mean": np.asarray(m.population_mean),
           "evaluations": np.asarray(h.evaluations), "invalid": np.asarray(h.invalid), "best_x": np.asarray(res.best_x),
           "best_f": np.asarray(res.best_f), "draws": np.asarray(res.state.draws), "filled": np.asarray(res.state.filled),
           "final_pop_f": np.asarray(res.state.pop_f), "filled_t": np.asarray(m.filled), "wall_s": np.float64(wall),
           "device": np.array(dev), "duration": np.float64(p["duration"]), "switch_s": np.float64(p["switch_s"]),
           "trials": np.int64(p["trials"]), "population": np.int64(p["population"]), "batch": np.int64(p["batch"]),
           "evaluations_budget": np.int64(p["evaluations"]), "backend": np.array(exp.simulator.resolved_backend),
           "names": np.array(exp.problem.space.search_names), "lower": exp.problem.space.lower,
           "upper": exp.problem.space.upper, "init_lower": exp.problem.space.init_lower,
           "init_upper": exp.problem.space.init_upper, "iterations": np.int64(exp.iterations)}
    if name.startswith("hornby2005-openr"):  # every seed's best re-simulated on the flat carpet
        a = assess(exp.config, exp.simulator, rescore_key, res.best_x)
        rec.update({"best_speed": a["speed"], "best_heading_deg": a["heading_deg"], "best_fallen": a["fallen"],
                    "best_rescore": a["score"], "best_straightness": a["straightness"]})
    line = (f"{name}: {p['seeds']} seeds x {exp.iterations} iterations in {wall:.1f} s wall "
            f"({int(np.asarray(h.evaluations)[:, -1].sum())} evaluations x {p['trials']} trials; backend "
            f"{exp.simulator.resolved_backend}, compilation included)")
    return rec, line


def table6_runs(key: jax.Array, gaits, budget_: Budget, reps: int = 3) -> dict:
    """Table VI analogue (§IV): every gait of ``gaits`` (G, 21) re-simulated on the flat floor with each
    surface's friction and softness x 3 robot variants (:func:`table6_variants`, the same 3 robots for
    all: ``PRNGKey(61)``), ``reps`` noisy trials each, at the budget's ERS-110 walk.

    Returns ``{"score", "speed", "fallen"}``, each (G, surfaces, robots, reps): trial score (cm/min),
    noiseless forward speed (cm/min), fallen.
    """
    from mjxgait import experiments

    p = budget_.part("ers110")
    flat = experiments.get("hornby2005-ers110", duration=p["duration"], switch_s=p["switch_s"])
    var, labels = table6_variants(flat.simulator.robot, jax.random.PRNGKey(61))
    n_cond, g = len(labels), gaits.shape[0]
    full = jnp.repeat(jnp.asarray(gaits, jnp.float32), n_cond * reps, axis=0)
    v = jax.tree.map(lambda a: jnp.tile(jnp.repeat(a, reps, axis=0), (g,) + (1,) * (a.ndim - 1)), var)
    out = assess(flat.config, flat.simulator, key, full, variants=v)
    shape = (g, len(SURFACES), n_cond // len(SURFACES), reps)
    return {k: np.asarray(out[k]).reshape(shape) for k in ("score", "speed", "fallen")}


def run(budget_: Budget, previous: dict | None = None, key: jax.Array | None = None, log=print) -> dict:
    """Every experiment of ``budget_.todo()``, then (when ``ers110`` or ``ers110-obstructed`` ran) the
    Table VI analogue of every seed's best regular and obstructed gait plus the paper's Table II gait.

    ``previous``: the stored runs (:func:`read_runs`), required when ``budget_.only`` selects some
    experiments: the others are kept from it. ``log``: receives one line per experiment.

    Returns the runs file's contents, a flat dict of numpy arrays: per experiment ``<short>/<field>``
    (:func:`run_experiment`), ``table6/<field>`` (:func:`table6_runs`) and the budget (the top-level
    ``duration``, ``trials``, ``population`` and ``batch`` are the ERS-110 ones).
    """
    key = jax.random.PRNGKey(KEY_SEED) if key is None else key
    todo = budget_.todo()
    if set(todo) != set(EXPS) and previous is None:
        raise ValueError(f"Budget.only={budget_.only!r} keeps the other experiments from the stored runs: pass previous")
    record = dict(previous) if set(todo) != set(EXPS) else {}
    o, e = budget_.part("openr"), budget_.part("ers110")
    record.update(dict(device=np.array(device()), seeds=np.int64(o["seeds"]), ers_seeds=np.int64(e["seeds"]),
                       evaluations_budget=np.int64(o["evaluations"]), ers_evaluations_budget=np.int64(e["evaluations"]),
                       duration=np.float64(e["duration"]), trials=np.int64(e["trials"]),
                       population=np.int64(e["population"]), batch=np.int64(e["batch"]), key=np.asarray(key),
                       experiments=np.array(EXPS)))
    for i, name in enumerate(EXPS):
        if name not in todo:
            continue
        rec, line = run_experiment(name, budget_, jax.random.fold_in(key, i), jax.random.fold_in(key, 100 + i))
        record.update({f"{SHORT[name]}/{k}": v for k, v in rec.items()})
        log(line)
    if {"hornby2005-ers110", "hornby2005-ers110-obstructed"} & set(todo):
        gaits = np.concatenate([record["ers110/best_x"], record["ers110-obstructed/best_x"], BEST_ERS110[None]])
        t0 = time.perf_counter()
        record.update({"table6/" + k: v for k, v in table6_runs(jax.random.PRNGKey(6), gaits, budget_).items()})
        record["table6/wall_s"] = np.float64(time.perf_counter() - t0)
    return record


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


def runs_text(exps: dict, device_: str) -> str:
    """One line per stored experiment: seeds, walk, EA, iterations, median evaluations, wall time,
    backend and device (``device_``: the file's, for runs stored without their own)."""
    return "\n".join(
        f"{name:20s} seeds {d['best'].shape[0]:4d} | {int(d['trials'])} trials x {float(d['duration'])} s walks | "
        f"population {int(d['population'])}, batch {int(d['batch'])} | iterations {int(d['iterations'])} | median "
        f"evaluations {np.median(d['evaluations'][:, -1]):.0f} (budget {int(d['evaluations_budget'])}) | wall "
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


def verdict(med: float, lo: float, p: float, alpha: float = ALPHA) -> str:
    """"holds" if the difference ``med`` > 0, its interval's lower end ``lo`` > 0 and p < ``alpha``;
    "partly" if ``med`` > 0 and one of the two; else "not reproduced"."""
    if med > 0 and lo > 0 and p < alpha:
        return "holds"
    if med > 0 and (lo > 0 or p < alpha):
        return "partly"
    return "not reproduced"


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
    return Comparison(a, b, med, lo, hi, p, verdict(med, lo, p))


def claim1(exps: dict) -> Comparison:
    """Claim 1 (§III): the evolved pace beats the trot on the OPEN-R. Statistic: each seed's best score
    after the OPEN-R budget of evaluations (:func:`at_budget`), pace vs trot."""
    b = int(exps["openr-pace"]["evaluations_budget"])
    return compare(at_budget(exps["openr-pace"], b), at_budget(exps["openr-trot"], b))


def claim1_text(exps: dict, c: Comparison) -> str:
    """Claim 1's section (Markdown): the rule, the scores, the difference, the re-simulated speeds
    (§III: 1020 vs 650 cm/min), the control and the initial draws (§III: 84 for the pace)."""
    pace, trot = exps["openr-pace"], exps["openr-trot"]
    b_openr, pop0 = int(pace["evaluations_budget"]), int(pace["population"])
    pa, ta = c.a, c.b
    vs = diff_ci(pace["best_speed"], trot["best_speed"])
    bl = BODY_LENGTH_CM["sony_openr"]
    return f'''### (1) Is the evolved pace faster than the trot on the OPEN-R?

Statistic: each seed's best score (cm/min) after {b_openr} evaluations (the best so far at the first iteration
that reaches them); difference of medians pace − trot with bootstrap 95 % CI,
one-sided Mann–Whitney p. Rule: **holds** if the difference is > 0, its CI excludes 0 and p < 0.05;
**partly** if one of the two; else **not reproduced**.

- scores: pace median **{np.median(pa):.0f}** cm/min (IQR {np.percentile(pa, 25):.0f}–{np.percentile(pa, 75):.0f}), trot **{np.median(ta):.0f}** ({np.percentile(ta, 25):.0f}–{np.percentile(ta, 75):.0f}); at the end of the runs ({np.median(pace['evaluations'][:, -1]):.0f} / {np.median(trot['evaluations'][:, -1]):.0f} evaluations) {np.median(pace['best_f']):.0f} / {np.median(trot['best_f']):.0f}; paper (one run each) 1020 / 650 (fitness 630 for the trot)
- difference **{c.diff:+.0f}** cm/min [{c.lo:+.0f}, {c.hi:+.0f}], p = {fmt(c.p)}
- re-simulated forward speed of each seed's best at the end of the run (no noise): pace median {np.median(pace['best_speed']):.0f} cm/min = {np.median(pace['best_speed']) / bl:.1f} body lengths/min, trot {np.median(trot['best_speed']):.0f} = {np.median(trot['best_speed']) / bl:.1f} bl/min (body {bl:.0f} cm); difference {vs[0]:+.0f} [{vs[1]:+.0f}, {vs[2]:+.0f}]
- fastest seed: pace {pace['best_speed'].max():.0f}, trot {trot['best_speed'].max():.0f} cm/min (paper 1020 / 650: ratio {pace['best_speed'].max() / 1020:.2f} / {trot['best_speed'].max() / 650:.2f}); bests that fall when re-simulated: pace {int(pace['best_fallen'].sum())}, trot {int(trot['best_fallen'].sum())}; median heading change of the bests over the walk: pace {np.median(np.abs(pace['best_heading_deg'])):.1f}°, trot {np.median(np.abs(trot['best_heading_deg'])):.1f}°; median straightness s (eq. 4, noiseless): pace {np.median(pace.get('best_straightness', np.nan)):.3f}, trot {np.median(trot.get('best_straightness', np.nan)):.3f}
- control (the EA optimises): median best of the initial population (when all {pop0} stand) pace {np.nanmedian(initial_best(pace)):.0f}, trot {np.nanmedian(initial_best(trot)):.0f} cm/min vs final {np.median(pace['best_f']):.0f} / {np.median(trot['best_f']):.0f}
- initial draws to find {pop0} standing gaits (paper: 84 of 30 for the pace, 30 for the trot): pace median {np.median(pace['draws']):.0f} (range {pace['draws'].min()}–{pace['draws'].max()}; {int((pace['filled'] < pop0).sum())} seeds never filled), trot {np.median(trot['draws']):.0f} ({int((trot['filled'] < pop0).sum())} never filled)

Verdict: **{c.verdict}**.'''


def claim2(t: Table6) -> list[Comparison]:
    """Claim 2 (§IV, Table VI): per surface, the obstructed-run bests vs the regular-run bests (each
    best's mean forward speed over the three robot variants)."""
    return [compare(t.obs[:, j], t.reg[:, j]) for j in range(len(SURFACES))]


def claim2_verdict(per_surface: list[Comparison]) -> str:
    """"holds" if claim 1's rule holds on every surface, "partly" if it holds or partly holds on some."""
    if all(c.verdict == "holds" for c in per_surface):
        return "holds"
    return "partly" if any(c.verdict in ("holds", "partly") for c in per_surface) else "not reproduced"


def claim2_text(per_surface: list[Comparison]) -> str:
    """Claim 2's section (Markdown): the rule, one row per surface, the verdict (the paper's Table VI
    differences: +213, +229, +207, +56 cm/min)."""
    n_hold = sum(c.verdict == "holds" for c in per_surface)
    n_part = sum(c.verdict in ("holds", "partly") for c in per_surface)
    rows = "\n".join(f"| {s} | {c.diff:+.0f} [{c.lo:+.0f}, {c.hi:+.0f}] | {fmt(c.p)} | {c.verdict} |"
                     for s, c in zip(SURFACES, per_surface))
    return f'''### (2) Is the gait evolved on the obstructed carpet more robust on every surface?

Statistic: per seed's best gait, its mean forward speed over the three robot variants on each surface;
obstructed-run seeds vs regular-run seeds, difference of medians with bootstrap CI and one-sided
Mann–Whitney p per surface. Rule: **holds** if the per-surface rule of claim 1 holds on all four surfaces;
**partly** if it holds or partly holds on some; else **not reproduced**.

| surface | obstructed − regular (cm/min) | p | per surface |
|---|---|---|---|
{rows}

Verdict: **{claim2_verdict(per_surface)}** ({n_hold} of {len(SURFACES)} surfaces hold, {n_part} hold at least partly; paper: +213, +229, +207, +56 cm/min).'''


def claim3(exps: dict) -> Comparison:
    """Claim 3 (§IV): the seeded run does better still. Statistic: best score on the obstructed carpet
    after the ERS-110 budget of evaluations, seeded vs unseeded obstructed run."""
    b = int(exps["ers110-seeded"]["evaluations_budget"])
    return compare(at_budget(exps["ers110-seeded"], b), at_budget(exps["ers110-obstructed"], b))


def claim3_text(exps: dict, c: Comparison, t: Table6) -> str:
    """Claim 3's section (Markdown; §IV: 900 cm/min seeded); the control is the seed gait's own speed
    on the flat floors of Table VI."""
    return f'''### (3) Does the seeded run do better still?

Statistic: best score on the obstructed carpet after {int(exps["ers110-seeded"]["evaluations_budget"])} evaluations, seeded run (initial population = small perturbations
of the paper's Table II gait) vs the unseeded obstructed run; same rule as claim 1.

- seeded median **{np.median(c.a):.0f}** cm/min, unseeded **{np.median(c.b):.0f}**; difference {c.diff:+.0f} [{c.lo:+.0f}, {c.hi:+.0f}], p = {fmt(c.p)} (paper: 900 cm/min seeded)
- control: the seed gait itself walks {np.median(t.paper_gait):.0f} cm/min on the flat floors (median over the four surfaces of Table VI)

Verdict: **{c.verdict}**.'''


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


def summary(verdicts: tuple[str, str, str], ratios: dict, exps: dict, device_: str) -> str:
    """The notebook's summary (Markdown): the three verdicts, the speed ratios and those outside
    0.5-2x, the device and wall times of the stored runs."""
    v1, v2, v3 = verdicts
    return f'''### Summary

| claim | verdict |
|---|---|
| (1) pace faster than trot on the OPEN-R | **{v1}** |
| (2) obstructed-carpet gait more robust on every surface | **{v2}** |
| (3) the seeded run faster still | **{v3}** |

Speeds against the paper's robots (simulated / real; the 0.5–2× check): {", ".join(f"{k} {v:.2f}" for k, v in ratios.items())}.
Out of range: {", ".join(k for k, v in ratios.items() if not 0.5 <= v <= 2) or "none"}.
Device of the stored runs: {device_}; wall times (compilation included): {", ".join(f"{n} {float(d['wall_s']):.0f} s" for n, d in exps.items())}.'''
