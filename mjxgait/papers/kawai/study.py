"""The kawai studies: the exhaustive landscape (§4), the offline table problem and Fig. 6's bars as
compiled runs; and the notebook's study (``notebooks/kawai.ipynb``): its :class:`Budget`, the runs
(:func:`run`), the runs file, the statistics, verdicts and summary text and the figures, as small
functions over explicit inputs."""

from __future__ import annotations

import dataclasses
import time

import jax
import jax.numpy as jnp
import numpy as np

from mjxgait import loop
from mjxgait.landscape import Landscape, exhaustive, grid_shape, table_problem
from mjxgait.optim import HillClimb, freeze_and_release
from mjxgait.papers.kawai import fitness
from mjxgait.papers.kawai.config import KawaiConfig
from mjxgait.papers.kawai.experiment import (NAMES, PAPER_OPTIMUM, PAPER_OPTIMUM_CM, RELEASE_ORDERS, optimizer,
                                             problem, pso, simulator, space)
from mjxgait.studies import device, read_runs, should_run, write_runs  # noqa: F401  (the study's runs-file helpers)


def landscape(config: KawaiConfig | None = None, key: jax.Array | None = None) -> Landscape:
    """The exhaustive 512-point landscape (§4: "dataset obtained by exhaustive search in advance"),
    every timing thrown ``config.trials`` times, in one batch."""
    config = config or KawaiConfig()
    return exhaustive(problem(config), key=key)


def table(land: Landscape):
    """The offline problem on a recorded landscape (§4: the optimizers run on the table)."""
    return table_problem(land.space, land.fitness, name="kawai_table")


def initial_values(method: str, runs: int, key: jax.Array | None = None) -> np.ndarray:
    """Warm starts of §4: every t_init in [-5, 2] on the diagonal, ``runs`` times each (HC: 1,
    PSO: 10); plain PSO: ``runs`` random integer starts (80)."""
    if method == "pso":
        k = jax.random.PRNGKey(0) if key is None else key
        return np.asarray(jax.random.randint(k, (runs, 3), -5, 3), np.float32)
    t = np.repeat(np.arange(-5, 3, dtype=np.float32), runs)
    return np.stack([t, t, t], axis=1)


#: Fig. 6's bars: (label, method, release, swarm size, runs per initial value (PSO: random starts))
FIG6_BARS = (
    ("HC", "hc", None, None, 1),
    ("FR-HC shoulder", "fr_hc", "shoulder", None, 1),
    ("FR-HC waist", "fr_hc", "waist", None, 1),
    ("FR-HC knee", "fr_hc", "knee", None, 1),
    ("PSO N=8", "pso", None, 8, 80),
    ("PSO N=20", "pso", None, 20, 80),
    ("FR-PSO shoulder", "fr_pso", "shoulder", 8, 10),
    ("FR-PSO waist", "fr_pso", "waist", 8, 10),
    ("FR-PSO knee", "fr_pso", "knee", 8, 10),
)


def fig6(problem_, *, iterations: int = 40, pso_runs: int = 10, random_starts: int = 80,
         key: jax.Array | None = None, bars=FIG6_BARS) -> dict:
    """Fig. 6 analogue on ``problem_`` (the table of :func:`table`, or the live problem): every bar
    of :data:`FIG6_BARS` over all 8 initial values (HC once each, PSO ``pso_runs`` times each;
    plain PSO ``random_starts`` random initial values), each bar one compiled :func:`mjxgait.run_seeds`.

    Returns ``{label: {"x0": (runs, 3), "evaluations": (runs,), "best_f": (runs,), "best_x": (runs, 3),
    "done": (runs,)}}`` as numpy arrays; ``best_x`` rounded to the integer timing the problem
    evaluated (a PSO moves continuously; the space rounds), ``done``: the method had stopped itself
    within ``iterations``.
    """
    key = jax.random.PRNGKey(0) if key is None else key
    out = {}
    for i, (label, method, release, n, runs) in enumerate(bars):
        runs = random_starts if method == "pso" else (pso_runs if method == "fr_pso" else runs)
        k_x0, k_run = jax.random.split(jax.random.fold_in(key, i))
        x0 = initial_values(method, runs, k_x0)
        opt = optimizer(method, release or "shoulder", n or 8)
        r = loop.run_seeds(problem_, opt, seeds=x0.shape[0], key=k_run, iterations=iterations, x0=jnp.asarray(x0))
        out[label] = {"x0": x0, "evaluations": np.asarray(r.evaluations), "best_f": np.asarray(r.best_f),
                      "best_x": np.round(np.asarray(r.best_x)), "done": np.asarray(r.history.done[:, -1])}
    return out


# ----------------------------------------------------------------------------------------------
# The notebook's study (notebooks/kawai.ipynb): budget, runs, runs file, statistics, text, figures
# ----------------------------------------------------------------------------------------------

#: the notebook's PRNG key (every part folds in its own index)
KEY_SEED = 2012
#: the timing values of one coordinate, t in [-5, 2] (§4)
T = np.arange(-5, 3)


@dataclasses.dataclass(frozen=True)
class Budget:
    """The notebook's budget (§4-5 give the paper's numbers).

    Attributes:
      trials: throws averaged per evaluation (§4: 2).
      iterations: loop length of every offline run (every method stops itself well before).
      pso_runs: FR-PSO (and stage-1 PSO) runs per initial value (§4: 10).
      random_starts: plain PSO runs from random integer starts (§4: 80).
      live_iterations: iterations of the live HC / FR-HC runs in simulation; 0 skips them.
      sensitivity: re-throw the synchronised curve with the estimated constants changed.
      sync_stage: run the synchronised stage alone (§5.1's explanation of PSO's shortfall).
      repeat: record a second, independent landscape (other trial noise).
      bars: the Fig. 6 bars to run (labels of :data:`FIG6_BARS`); ``None``: all.
      backend: the simulator backend ("auto": native MuJoCo on the CPU, MJX on a GPU).
    """

    trials: int = 2
    iterations: int = 40
    pso_runs: int = 10
    random_starts: int = 80
    live_iterations: int = 25
    sensitivity: bool = True
    sync_stage: bool = True
    repeat: bool = True
    bars: tuple[str, ...] | None = None
    backend: str = "auto"

    def __post_init__(self):
        for f in ("trials", "iterations", "pso_runs", "random_starts"):
            if int(getattr(self, f)) < 1:
                raise ValueError(f"kawai Budget.{f} must be >= 1, got {getattr(self, f)!r}")
        if self.live_iterations < 0:
            raise ValueError(f"kawai Budget.live_iterations must be >= 0, got {self.live_iterations!r}")
        known = [b[0] for b in FIG6_BARS]
        if self.bars is not None and (not self.bars or set(self.bars) - set(known)):
            raise ValueError(f"kawai Budget.bars must be labels of FIG6_BARS {known}, got {self.bars!r}")


#: "paper": the budget the committed notebook ran at; "smoke": the tiny one of tests/test_notebooks.py
BUDGETS = {
    "paper": Budget(),
    "smoke": Budget(trials=1, iterations=12, pso_runs=1, random_starts=4, live_iterations=0, sensitivity=False,
                    sync_stage=False, repeat=False, bars=("HC", "FR-HC knee", "PSO N=8")),
}


def budget(name: str = "paper") -> Budget:
    """The preset ``name`` of :data:`BUDGETS` (the notebook's ``MJXGAIT_BUDGET``)."""
    if name not in BUDGETS:
        raise ValueError(f"unknown kawai budget {name!r}; choose one of {sorted(BUDGETS)}")
    return BUDGETS[name]


def study_config(budget_: Budget) -> KawaiConfig:
    """The live problem's config at ``budget_`` (its trials and backend)."""
    return KawaiConfig(trials=budget_.trials, backend=budget_.backend)


def selected_bars(budget_: Budget) -> tuple:
    """The rows of :data:`FIG6_BARS` the budget runs, in Fig. 6's order."""
    return tuple(b for b in FIG6_BARS if budget_.bars is None or b[0] in budget_.bars)


def budget_line(budget_: Budget, backend: str) -> str:
    """The notebook's budget line."""
    return (f"budget: PSO {budget_.pso_runs} runs per start, {budget_.random_starts} random starts, "
            f"{budget_.iterations} iterations, {budget_.trials} trials, live {budget_.live_iterations} iterations; "
            f"backend {backend}")


def run_sync_stage(table_problem_, budget_: Budget, key: jax.Array) -> dict:
    """The synchronised stage alone (§5.1: PSO's swarm finds t_init = -5 as gbest, HC reaches -1 from
    any start above -3): ``freeze_and_release(inner, [names], [])`` from every start on the table.

    Returns ``{label: {"x0": (runs,), "t_init": (runs,), "evaluations": (runs,)}}``.
    """
    out = {}
    for label, inner, runs in [("HC", HillClimb(dim=3), 1), ("PSO N=8", pso(swarm_size=8), budget_.pso_runs),
                               ("PSO N=20", pso(swarm_size=20), budget_.pso_runs)]:
        x0 = initial_values("fr_pso", runs)
        r = loop.run_seeds(table_problem_, freeze_and_release(inner, [NAMES], []), seeds=len(x0), key=key,
                           iterations=budget_.iterations, x0=jnp.asarray(x0))
        out[label] = {"x0": x0[:, 0], "t_init": np.round(np.asarray(r.best_x))[:, 0],
                      "evaluations": np.asarray(r.evaluations)}
    return out


def run_live(problem_, land: Landscape, iterations: int, key: jax.Array) -> dict:
    """HC and FR-HC (knee first) live in simulation from all 8 starts (not in the paper, which ran
    offline, §4); each best timing is re-scored on the recorded table (``table_f``)."""
    live = {}
    x0 = initial_values("hc", 1)
    for label, opt in [("HC", optimizer("hc")), ("FR-HC knee", optimizer("fr_hc", "knee"))]:
        t0 = time.time()
        r = loop.run_seeds(problem_, opt, seeds=len(x0), key=key, iterations=iterations, x0=jnp.asarray(x0))
        live[label] = {"evaluations": np.asarray(r.evaluations), "best_f": np.asarray(r.best_f),
                       "best_x": np.asarray(r.best_x), "done": np.asarray(r.history.done[:, -1]),
                       "wall_s": time.time() - t0}
        live[label]["table_f"] = np.array([land.value(b) for b in live[label]["best_x"]])
    return live


def run_sensitivity(config: KawaiConfig, key: jax.Array) -> tuple[dict, int]:
    """The synchronised curve re-thrown with the estimated constants changed (servo no-load speed
    and stall torque, ball mass: ``models/README.md``), all cases in ONE batched rollout of
    model-field variants. Returns ``({case: (8,) cm}, number of unstable simulations)``."""
    sim_ = simulator(config)
    m = sim_.robot.model
    robot_dofs = np.arange(m.nv) >= 6
    robot_dofs[m.jnt_dofadr[m.joint("ball").id]:m.jnt_dofadr[m.joint("ball").id] + 6] = False
    tau0, w0 = float(m.actuator_forcerange[0, 1]), float(m.actuator_forcerange[0, 1] / m.dof_damping[6])
    xs = np.stack([T, T, T], 1).astype(np.float32)
    cases = {"as built": {}}
    for w in (7.0, 9.5, 15.0):
        cases[f"no-load speed {w} rad/s"] = {"dof_damping": np.where(robot_dofs, tau0 / w, 0.0)}
    for tau in (2.0, 3.0):
        cases[f"stall torque {tau} N m"] = {"dof_damping": np.where(robot_dofs, tau / w0, 0.0),
                                             "actuator_forcerange": np.tile([-tau, tau], (m.nu, 1))}
    for scale in (0.7, 1.3):
        bm = np.array(m.body_mass)
        bm[m.body("ball").id] *= scale
        cases[f"ball mass x{scale}"] = {"body_mass": bm}
    # every case sets the same three fields, so all cases go through ONE batched rollout (one compilation)
    base = {"dof_damping": np.array(m.dof_damping), "actuator_forcerange": np.array(m.actuator_forcerange),
            "body_mass": np.array(m.body_mass)}
    trials = config.trials
    per = len(xs) * trials
    fields = {k: np.concatenate([np.broadcast_to(c.get(k, a), (per,) + a.shape) for c in cases.values()])
              for k, a in base.items()}
    v = {k: jnp.asarray(a, jnp.float32) for k, a in fields.items()}
    v["ctrl_offset"] = np.deg2rad(config.noise_deg) * jax.random.normal(key, (per * len(cases), m.nu))
    s = sim_.rollout(jnp.tile(jnp.repeat(jnp.asarray(xs), trials, axis=0), (len(cases), 1)), variants=v)
    d = np.asarray(fitness.throw_distance(s)).reshape(len(cases), len(xs), trials).mean(-1)
    return dict(zip(cases, d)), int(np.asarray(s.unstable).sum())


def run(budget_: Budget, key: jax.Array | None = None) -> dict:
    """Every part of the notebook at ``budget_``: the landscape (twice with ``repeat``), the Fig. 6
    bars on its table, the synchronised stage alone, the live runs and the sensitivity study.

    Returns the runs file's contents: a flat dict of numpy arrays and scalars; per-run fields under
    ``fig6/<bar>/<field>``, ``sync_stage/<optimizer>/<field>``, ``live/<optimizer>/<field>`` and
    ``sensitivity/<case>`` (see :func:`group`).
    """
    key = jax.random.PRNGKey(KEY_SEED) if key is None else key
    config = study_config(budget_)
    problem_ = problem(config)
    t0 = time.time()
    land = exhaustive(problem_, key=jax.random.fold_in(key, 1))
    t_land = time.time() - t0
    land2 = exhaustive(problem_, key=jax.random.fold_in(key, 2)) if budget_.repeat else land
    table_ = table(land)
    t0 = time.time()
    res = fig6(table_, iterations=budget_.iterations, pso_runs=budget_.pso_runs,
               random_starts=budget_.random_starts, key=jax.random.fold_in(key, 3), bars=selected_bars(budget_))
    t_fig6 = time.time() - t0
    sync_stage = run_sync_stage(table_, budget_, jax.random.fold_in(key, 4)) if budget_.sync_stage else {}
    live = (run_live(problem_, land, budget_.live_iterations, jax.random.fold_in(key, 5))
            if budget_.live_iterations > 0 else {})
    sens, unstable = run_sensitivity(config, jax.random.fold_in(key, 6)) if budget_.sensitivity else ({}, 0)
    out = {"landscape": land.fitness, "landscape2": land2.fitness, "points": land.points, "trials": budget_.trials,
           "iterations": budget_.iterations, "pso_runs": budget_.pso_runs, "random_starts": budget_.random_starts,
           "device": device(), "landscape_wall_s": t_land, "fig6_wall_s": t_fig6,
           "backend": simulator(config).resolve_backend(3), "live_iterations": budget_.live_iterations,
           "landscape_invalid": int(land.invalid.sum())}
    if budget_.sensitivity:
        out["sensitivity_unstable"] = unstable
    for prefix, parts in (("fig6", res), ("sync_stage", sync_stage), ("live", live)):
        for k, v in parts.items():
            for f, a in v.items():
                out[f"{prefix}/{k}/{f}"] = np.asarray(a)
    for k, v in sens.items():
        out[f"sensitivity/{k}"] = v
    return out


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


def table_value(points: np.ndarray, fitness_: np.ndarray, z) -> float:
    """The recorded fitness of the integer timing ``z``."""
    i = np.flatnonzero(np.all(np.asarray(points) == np.asarray(z, np.float64), axis=1))
    if len(i) != 1:
        raise ValueError(f"timing {tuple(z)} is not a point of the table")
    return float(fitness_[int(i[0])])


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
        best_f2=float(fitness2[i2]))


def landscape_text(st: LandscapeStats, trials: int, wall_s: float, invalid: int | None) -> str:
    """The landscape's printed lines (``invalid`` None: the runs file does not record it)."""
    inv = "not recorded" if invalid is None else int(invalid)
    lines = [f"512 timings x {trials} trials in {wall_s:.1f} s (one batch); invalid: {inv}",
             f"global optimum {st.best_x} = {st.best_f:.1f} cm (paper: (-1, -1, 1) = 59 cm; ours there: "
             f"{st.paper_opt:.1f} cm); runner-up {st.second:.1f} cm",
             f"synchronised curve t_init -5..2: {np.round(st.sync, 1).tolist()} cm"]
    if st.repeat:
        lines += [f"repeatability: sd of one table entry {st.noise_sd:.1f} cm, correlation of two landscapes {st.r_repeat:.3f}",
                  f"landscape 2 optimum: {st.best_x2} = {st.best_f2:.1f} cm"]
    lines.append(f"local maxima of the synchronised curve at t_init = {st.local_max}")
    return "\n".join(lines)


def fig6_table(res: dict, best_f: float, lower, upper) -> str:
    """Fig. 6's bars as a Markdown table (§5.1): trials (evaluated timings) and distance, mean ± sd
    over the runs, the share that found the global optimum ``best_f``, that ended on a bound of
    ``[lower, upper]`` and that stopped itself."""
    lo, hi = np.asarray(lower), np.asarray(upper)
    rows = ["| method | runs | trials (mean ± sd) | distance cm (mean ± sd) | found global optimum | best on a bound | stopped itself |",
            "|---|---|---|---|---|---|---|"]
    for k, v in res.items():
        on_bound = np.any((v["best_x"] == lo) | (v["best_x"] == hi), axis=1)
        rows.append(f"| {k} | {len(v['best_f'])} | {v['evaluations'].mean():.1f} ± {v['evaluations'].std():.1f} | "
                    f"{v['best_f'].mean():.1f} ± {v['best_f'].std():.1f} | {np.mean(v['best_f'] >= best_f - 1e-4):.0%} | "
                    f"{on_bound.mean():.0%} | {v['done'].mean():.0%} |")
    return "\n".join(rows)


def sync_stage_table(sync_stage: dict, best_sync: int) -> str:
    """Where stage 1 alone ends (§5.1): at our best t_init, at -5 (the paper's PSO trap) or elsewhere."""
    rows = ["| stage-1 optimizer | runs | ends at our best t_init (" + str(best_sync) + ") | ends at -5 | ends elsewhere | trials |",
            "|---|---|---|---|---|---|"]
    for k, v in sync_stage.items():
        t = v["t_init"]
        rows.append(f"| {k} | {len(t)} | {np.mean(t == best_sync):.0%} | {np.mean(t == -5):.0%} | "
                    f"{np.mean((t != best_sync) & (t != -5)):.0%} | {v['evaluations'].mean():.1f} |")
    return "\n".join(rows)


def sync_stage_ends(sync_stage: dict) -> str:
    """Per stage-1 optimizer: every start t_init -> the sorted end t_init its runs reached."""
    return "\n".join(f"{k} start -> end t_init: " + str({int(a): sorted(set(int(b) for b in v["t_init"][v["x0"] == a]))
                                                       for a in T}) for k, v in sync_stage.items())


def live_text(live: dict) -> str:
    """The live runs' lines: trials and distance mean ± sd, the table value of the live best, the
    share that stopped itself, wall time."""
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


def _mean(a) -> float:
    return float(np.mean(a))


def verdicts(st: LandscapeStats, res: dict, sync_stage: dict) -> dict:
    """The verdict ("holds" / "partly" / "not reproduced") of each claim the recorded runs can test.

    * ``landscape`` (claim 1, §5.2): our optimum is the paper's (-1, -1, 1);
    * ``fr_hc`` (claim 2 for HC, §5.1): every FR-HC order needs fewer trials (mean over starts) than
      plain HC and throws within 2 cm or better ("partly": some fewer);
    * ``hc_everywhere`` (claim 3a, §5.1): plain HC reaches the global optimum from every start
      ("partly": over half);
    * ``fr_pso`` (claim 2 for PSO): every FR-PSO order needs fewer trials than plain PSO N = 8 and
      throws within 2 cm or better ("partly": some fewer or some within 2 cm);
    * ``pso_trap`` (claim 3b, §5.1): the synchronised curve has a local maximum at -5 and over 20 %
      of stage-1 PSO N = 8 runs end there ("partly": N = 8 throws > 2 cm short of N = 20).

    Claims whose bars were not run are absent.
    """
    out = {"landscape": "holds" if st.best_x == PAPER_OPTIMUM else "not reproduced"}
    hc = res.get("HC")
    fr_hc = {k: res[f"FR-HC {k}"] for k in RELEASE_ORDERS if f"FR-HC {k}" in res}
    if hc and fr_hc:
        fewer = [k for k, v in fr_hc.items() if _mean(v["evaluations"]) < _mean(hc["evaluations"])]
        equal = [k for k, v in fr_hc.items() if _mean(v["best_f"]) >= _mean(hc["best_f"]) - 2.0]
        both = [k for k in fewer if k in equal]
        out["fr_hc"] = "holds" if len(both) == len(fr_hc) else ("partly" if both or fewer else "not reproduced")
        hc_all = _mean(hc["best_f"] >= st.best_f - 1e-4)
        out["hc_everywhere"] = "holds" if hc_all == 1.0 else ("partly" if hc_all > 0.5 else "not reproduced")
    p8, p20 = res.get("PSO N=8"), res.get("PSO N=20")
    fr_pso = {k: res[f"FR-PSO {k}"] for k in RELEASE_ORDERS if f"FR-PSO {k}" in res}
    if p8 and fr_pso:
        fewer = [k for k, v in fr_pso.items() if _mean(v["evaluations"]) < _mean(p8["evaluations"])]
        better = [k for k, v in fr_pso.items() if _mean(v["best_f"]) >= _mean(p8["best_f"]) - 2.0]
        out["fr_pso"] = ("holds" if fewer and set(fewer) <= set(better) and len(fewer) == len(fr_pso)
                         else ("partly" if fewer or better else "not reproduced"))
    if p8 and p20:
        has_trap = -5 in st.local_max
        out["pso_trap"] = ("holds" if has_trap and sync_stage and _mean(sync_stage["PSO N=8"]["t_init"] == -5) > 0.2 else
                           ("partly" if _mean(p8["best_f"]) < _mean(p20["best_f"]) - 2.0 else "not reproduced"))
    return out


def summary(st: LandscapeStats, res: dict, sync_stage: dict, *, device_: str, backend: str, trials: int,
            pso_runs: int, random_starts: int, iterations: int) -> str:
    """The notebook's summary: one Markdown bullet per claim with its :func:`verdicts` and numbers."""
    v = verdicts(st, res, sync_stage)
    mean = _mean
    lines = [f"### Summary (device: {device_}; backend {backend}; budget: {trials} trials, "
             f"PSO {pso_runs} runs per start, {random_starts} random starts, {iterations} iterations)", ""]
    lines.append(f"* **Landscape (claim 1): {v['landscape']}.** Our global optimum is {st.best_x} = {st.best_f:.1f} cm (paper: (-1, -1, 1) = 59 cm; "
                 f"ours there {st.paper_opt:.1f} cm; runner-up {st.second:.1f} cm). The synchronised curve peaks at t_init = {st.best_sync} ({st.sync.max():.1f} cm), "
                 f"local maxima at {st.local_max} (paper: -1 and -5). Good timings throw tens of centimetres and the optimum is clear, but it sits at "
                 f"earlier shoulder and waist starts than the paper's: our ball leaves the hands at the elbow command itself (the weld is switched off), "
                 f"so shoulder and waist must already be moving, and a knee start after the release cannot matter (t_k >= 1 is flat); "
                 f"the real hands take time to open. " + (f"One table entry repeats to +-{st.noise_sd:.1f} cm (two independent landscapes, r = {st.r_repeat:.3f})." if st.repeat else ""))
    hc = res.get("HC")
    fr_hc = {k: res[f"FR-HC {k}"] for k in RELEASE_ORDERS if f"FR-HC {k}" in res}
    if "fr_hc" in v:
        fewer = [k for k, x in fr_hc.items() if mean(x["evaluations"]) < mean(hc["evaluations"])]
        both = [k for k in fewer if mean(fr_hc[k]["best_f"]) >= mean(hc["best_f"]) - 2.0]
        lines.append(f"* **Freeze and release needs fewer trials at equal performance (claim 2), hill climbing: {v['fr_hc']}.** Plain HC "
                     f"{mean(hc['evaluations']):.1f} trials, {mean(hc['best_f']):.1f} cm; FR-HC " + "; ".join(
                     f"{k} first {mean(x['evaluations']):.1f} trials, {mean(x['best_f']):.1f} cm" for k, x in fr_hc.items())
                     + f" (statistic: means over the 8 starts; fewer trials and within 2 cm or better: {both or 'none'}).")
        hc_all = mean(hc["best_f"] >= st.best_f - 1e-4)
        lines.append(f"* **Hill climbing reaches the global optimum from every start (claim 3a): {v['hc_everywhere']}** ({hc_all:.0%} of the plain-HC starts; "
                     f"from late timings the ball drops behind on a flat zero plateau and HC stops at once: no neighbour is strictly better).")
    p8, p20 = res.get("PSO N=8"), res.get("PSO N=20")
    fr_pso = {k: res[f"FR-PSO {k}"] for k in RELEASE_ORDERS if f"FR-PSO {k}" in res}
    if "fr_pso" in v:
        fr_d = " / ".join(f"{mean(x['best_f']):.1f}" for x in fr_pso.values())
        cmp20 = "" if not p20 else (f" Against plain PSO N = 20 at about the same trials ({mean(p20['evaluations']):.1f}), FR-PSO throws "
                                    f"{fr_d} cm vs {mean(p20['best_f']):.1f} cm.")
        lines.append(f"* **Claim 2 for PSO: {v['fr_pso']}.** Plain PSO N = 8 {mean(p8['evaluations']):.1f} trials, {mean(p8['best_f']):.1f} cm; FR-PSO (N = 8, "
                     f"three stages of up to 3 idle iterations each) " + "; ".join(f"{k} first {mean(x['evaluations']):.1f} trials, {mean(x['best_f']):.1f} cm"
                     for k, x in fr_pso.items()) + f": better throws, but more trials, not fewer." + cmp20)
    if "pso_trap" in v:
        trap = "" if not sync_stage else (f" Stage 1 alone ends at t_init = -5 in {mean(sync_stage['PSO N=8']['t_init'] == -5):.0%} of the N = 8 runs "
                                          f"({mean(sync_stage['PSO N=8']['t_init'] == st.best_sync):.0%} at our best {st.best_sync}; HC {mean(sync_stage['HC']['t_init'] == st.best_sync):.0%}).")
        lines.append(f"* **PSO N = 8 falls short, N = 20 matches HC; the t_init = -5 trap (claim 3b): {v['pso_trap']}.** Plain PSO N = 8 {mean(p8['best_f']):.1f} cm vs "
                     f"N = 20 {mean(p20['best_f']):.1f} cm" + (f" (HC {mean(hc['best_f']):.1f} cm)" if hc else "") + "." + trap +
                     (" Our synchronised curve has no local maximum at -5, so the paper's trap cannot arise here: N = 8 falls short by a small swarm's "
                      "premature convergence (3 idle iterations), not by a trap." if -5 not in st.local_max else ""))
    return "\n".join(lines)


def landscape_figure(grid_: np.ndarray, grid2: np.ndarray, st: LandscapeStats):
    """Fig. 7 analogue: (a) the synchronised curve of both landscapes, (b) t_s-t_k slices at our
    optimum's t_w and at the paper's t_w = -1."""
    import matplotlib.pyplot as plt

    best_x, best_f = st.best_x, st.best_f
    fig, ax = plt.subplots(1, 3, figsize=(13, 3.6))
    ax[0].plot(T, st.sync, "o-", label="ours (mean of trials)")
    ax[0].plot(T, sync_curve(grid2), "x--", color="0.5", label="ours, other trials")
    ax[0].axvline(-1, color="tab:red", ls=":", label="paper's best t_init (-1)")
    ax[0].set_xlabel("t_init (steps of 1/30 s)")
    ax[0].set_ylabel("throw distance (cm)")
    ax[0].set_title("(a) synchronised: t_s = t_w = t_k")
    ax[0].legend(fontsize=7)
    ax[0].grid(alpha=0.3)
    for a, (j, name) in zip(ax[1:], [(best_x[1] + 5, f"t_w = {best_x[1]} (our optimum's)"), (4, "t_w = -1 (paper's Fig. 7b)")]):
        im = a.imshow(grid_[:, j, :].T, origin="lower", extent=[-5.5, 2.5, -5.5, 2.5], cmap="viridis", vmin=0, vmax=best_f)
        a.set_xlabel("t_s")
        a.set_ylabel("t_k")
        a.set_title(f"(b) {name}")
        a.plot(*PAPER_OPTIMUM[::2], "r+", ms=12, mew=2, label="paper's optimum")
        if j == best_x[1] + 5:
            a.plot(best_x[0], best_x[2], "w*", ms=12, label="our optimum")
        a.legend(fontsize=7, loc="upper left")
    fig.colorbar(im, ax=ax[1:], label="cm")
    return fig


def fig6_figure(res: dict, best_f: float):
    """Fig. 6 analogue: trials and distance per bar (mean ± sd over the runs)."""
    import matplotlib.pyplot as plt

    labels = list(res)
    fig, ax = plt.subplots(1, 2, figsize=(13, 3.8))
    xs = np.arange(len(labels))
    ax[0].bar(xs, [res[k]["evaluations"].mean() for k in labels], yerr=[res[k]["evaluations"].std() for k in labels],
              color="tab:pink", capsize=3)
    ax[0].set_ylabel("number of trials")
    ax[1].bar(xs, [res[k]["best_f"].mean() for k in labels], yerr=[res[k]["best_f"].std() for k in labels],
              color="tab:blue", capsize=3)
    ax[1].axhline(best_f, color="k", ls="--", lw=1, label=f"our global optimum ({best_f:.0f} cm)")
    ax[1].axhline(PAPER_OPTIMUM_CM, color="tab:red", ls=":", lw=1, label="paper's optimum (59 cm)")
    ax[1].set_ylabel("throw distance (cm)")
    ax[1].legend(fontsize=7)
    for a in ax:
        a.set_xticks(xs, labels, rotation=35, ha="right", fontsize=8)
        a.grid(alpha=0.3, axis="y")
    fig.suptitle("Fig. 6 analogue (offline on the recorded table)")
    fig.tight_layout()
    return fig
