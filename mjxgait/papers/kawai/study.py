"""The kawai studies: the exhaustive landscape (§4), the offline table problem and Fig. 6's bars as
compiled runs; and the notebook's study (``notebooks/kawai.ipynb``): its :class:`Budget`, the runs
(:func:`run`, in three parts: landscapes, offline runs, live runs), the runs file, the statistics,
verdicts and summary text and the figures, as small functions over explicit inputs.

Command line (each part adds its keys to the runs file; ``--part all`` runs the three in turn)::

    python -m mjxgait.papers.kawai.study --budget paper --runs notebooks/kawai_runs.npz --part landscapes
    python -m mjxgait.papers.kawai.study --budget paper --runs notebooks/kawai_runs.npz --part offline
    python -m mjxgait.papers.kawai.study --budget paper --runs notebooks/kawai_runs.npz --part live
"""

from __future__ import annotations

import dataclasses
import time

import jax
import jax.numpy as jnp
import numpy as np

from mjxgait import loop
from mjxgait.landscape import Landscape, exhaustive, grid_points, grid_shape, run_on_tables, table_problem
from mjxgait.optim import HillClimb, freeze_and_release
from mjxgait.papers.kawai import fitness, gait
from mjxgait.papers.kawai.config import KawaiConfig
from mjxgait.papers.kawai.experiment import (NAMES, PAPER_OPTIMUM, PAPER_OPTIMUM_CM, optimizer,
                                             problem, pso, simulator, space)
from mjxgait.study.runs_file import device, read_runs, should_run, write_runs  # noqa: F401  (the study's runs-file helpers)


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


#: Fig. 6's bars: (label, method, release, swarm size, runs per initial value (PSO: random starts)).
#: "PSO N=8" / "PSO N=20" are the *existing* PSO (uniform initial swarm, §2.2, from 80 random
#: starts, §4); "FR-PSO ..." the *proposed* modified PSO (normal initial swarm around the start).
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
    within ``iterations``. Trials are counted as :func:`.experiment.optimizer` does by default (HC:
    distinct timings; PSO: every evaluation); :func:`fig6_tables` gives both counts.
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


def climber_centre(state) -> np.ndarray:
    """(..., 3) the hill climber's final centre in the full timing space from a (batched) final
    state of :func:`.experiment.optimizer` ``"hc"`` (``HillClimbState``) or ``"fr_hc"``
    (``FreezeReleaseState`` around it: the centre through the tie map of the stage it ended in)."""
    if hasattr(state, "maps"):
        maps, stage = np.asarray(state.maps), np.asarray(state.stage)
        tie = np.take_along_axis(maps, stage[..., None, None], axis=-2)[..., 0, :]
        return np.take_along_axis(np.asarray(state.inner.centre), tie, axis=-1)
    return np.asarray(state.centre)


def plateau_best_x(state, best_x: np.ndarray, best_f: np.ndarray, tables: np.ndarray) -> np.ndarray:
    """``best_x`` (L, S, 3) of hill-climbing runs with the climber's centre (:func:`climber_centre`)
    wherever the centre scores the run's best ``best_f`` (L, S) on its table (L, 512): on a plateau of
    tied timings the reported optimum is where the climber stands (Kawai et al. §2.2: it moves only
    to a better neighbour), not the first tied point in ask order (issue 38)."""
    centre = np.round(climber_centre(state))
    lo = np.asarray(gait.THROW_LOWER)
    n = np.asarray(gait.THROW_UPPER) - lo + 1
    idx = np.ravel_multi_index(tuple(np.moveaxis((centre - lo).astype(int), -1, 0)), tuple(n.astype(int)))
    at_centre = np.take_along_axis(np.asarray(tables, np.float32), idx.reshape(idx.shape[0], -1), axis=1).reshape(idx.shape)
    return np.where((at_centre == np.asarray(best_f, np.float32))[..., None], centre, best_x)


def fig6_tables(tables, *, iterations: int = 40, pso_runs: int = 10, random_starts: int = 80,
                key: jax.Array | None = None, bars=FIG6_BARS) -> dict:
    """Fig. 6 on each of several recorded tables (L, 512), each bar one compilation for all tables
    (:func:`mjxgait.landscape.run_on_tables`), with **both trial counts**:

    * ``evaluations`` — distinct timings (each timing counted once, §4's rule for HC: HillClimb's
      visited-point memory; for PSO :func:`~mjxgait.optim.wrappers.with_memory` around it);
    * ``evaluations_all`` — every evaluation (HC without its memory: a re-visited point counts again,
      26 neighbours per 3-D iteration as §4 says; PSO: every particle of every iteration).

    The two runs of a bar share keys and starts; on a deterministic table they follow the same path
    (``same_path``: best timing, best distance and stopping iteration agree).

    Returns ``{label: {"x0": (L, runs, 3), "evaluations": (L, runs), "evaluations_all": (L, runs),
    "best_f": (L, runs), "best_x": (L, runs, 3), "done": (L, runs), "same_path": (L, runs)}}``.
    """
    tables = np.asarray(tables, np.float64)
    if tables.ndim != 2:
        raise ValueError(f"fig6_tables needs tables of shape (L, 512), got {tables.shape}")
    n_l = tables.shape[0]
    key = jax.random.PRNGKey(0) if key is None else key
    sp = space()
    out = {}
    index = {b[0]: i for i, b in enumerate(FIG6_BARS)}
    for j, (label, method, release, n, runs) in enumerate(bars):
        i = index.get(label, len(FIG6_BARS) + j)  # a bar's keys do not depend on which other bars run
        runs = random_starts if method == "pso" else (pso_runs if method == "fr_pso" else runs)
        k_x0, k_run = jax.random.split(jax.random.fold_in(key, i))
        x0 = np.stack([initial_values(method, runs, jax.random.fold_in(k_x0, l)) for l in range(n_l)])
        keys = jnp.stack([jax.random.split(jax.random.fold_in(k_run, l), x0.shape[1]) for l in range(n_l)])
        r = {}
        for counted, memory in (("evaluations", True), ("evaluations_all", False)):
            opt = optimizer(method, release or "shoulder", n or 8, memory=memory)
            r[counted] = run_on_tables(sp, tables, opt, keys=keys, iterations=iterations, x0=x0)
        a, b = r["evaluations"], r["evaluations_all"]
        bx = np.round(np.asarray(a.best_x))
        if method.endswith("hc"):  # on a plateau the climber stands at its centre, not the first tied point asked
            bx = plateau_best_x(a.state, bx, np.asarray(a.best_f), tables)
        done_a, done_b = np.asarray(a.history.done), np.asarray(b.history.done)
        same = ((bx == np.round(np.asarray(b.best_x))).all(-1) & (np.asarray(a.best_f) == np.asarray(b.best_f))
                & (done_a == done_b).all(-1))
        out[label] = {"x0": x0, "evaluations": np.asarray(a.evaluations), "evaluations_all": np.asarray(b.evaluations),
                      "best_f": np.asarray(a.best_f), "best_x": bx, "done": done_a[..., -1], "same_path": same}
    return out


# ----------------------------------------------------------------------------------------------
# The notebook's study (notebooks/kawai.ipynb): budget, runs, runs file, statistics, text, figures
# ----------------------------------------------------------------------------------------------

#: the notebook's PRNG key (every part folds in its own index)
KEY_SEED = 2012
#: the timing values of one coordinate, t in [-5, 2] (§4)
T = np.arange(-5, 3)
#: the hand openings (deg beyond the grip) of the release-model sensitivity table (0: release at the command)
RELEASE_SWEEP = (0.0, 5.0, 10.0, 20.0, 30.0, 45.0)
#: the parts of :func:`run`, in order
PARTS = ("landscapes", "offline", "live")
#: "equal performance" (§5.1: FR "while maintaining the high performance"): mean distance within this, cm
EQUAL_CM = 2.0
#: "much fewer" trials (§5.1: "the number of trials in PSO ... is much less"): at most this fraction
MUCH_FEWER = 2.0 / 3.0


@dataclasses.dataclass(frozen=True)
class Budget:
    """The notebook's budget (§4-5 give the paper's numbers).

    Attributes:
      trials: throws averaged per evaluation (§4: 2).
      iterations: loop length of every offline run (every method stops itself well before).
      pso_runs: FR-PSO (and stage-1 PSO) runs per initial value (§4: 10).
      random_starts: plain (existing) PSO runs from random integer starts (§4: 80).
      live_iterations: iterations of the live HC / FR-HC runs in simulation; 0 skips them.
      landscapes: independently recorded landscapes (512 timings x ``trials``, one batch each, own
        trial noise); every offline verdict is taken over all of them.
      release_sweep: hand openings (deg) of the release-model sensitivity table (one landscape each;
        the config's own opening reuses landscape 1); empty skips it.
      sensitivity: re-throw the synchronised curve with the estimated servo / ball constants changed.
      sync_stage: run the synchronised stage alone (§5.1's explanation of PSO's shortfall).
      falls: throw all 512 timings once without noise and record whether and when the robot falls.
      bars: the Fig. 6 bars to run (labels of :data:`FIG6_BARS`); ``None``: all.
      backend: the simulator backend ("auto": native MuJoCo on the CPU, MJX on a GPU).
    """

    trials: int = 2
    iterations: int = 40
    pso_runs: int = 10
    random_starts: int = 80
    live_iterations: int = 25
    landscapes: int = 5
    release_sweep: tuple[float, ...] = RELEASE_SWEEP
    sensitivity: bool = True
    sync_stage: bool = True
    falls: bool = True
    bars: tuple[str, ...] | None = None
    backend: str = "auto"

    def __post_init__(self):
        for f in ("trials", "iterations", "pso_runs", "random_starts", "landscapes"):
            if int(getattr(self, f)) < 1:
                raise ValueError(f"kawai Budget.{f} must be >= 1, got {getattr(self, f)!r}")
        if self.live_iterations < 0:
            raise ValueError(f"kawai Budget.live_iterations must be >= 0, got {self.live_iterations!r}")
        known = [b[0] for b in FIG6_BARS]
        if self.bars is not None and (not self.bars or set(self.bars) - set(known)):
            raise ValueError(f"kawai Budget.bars must be labels of FIG6_BARS {known}, got {self.bars!r}")
        if any(not (0.0 <= float(a) <= 55.0) for a in self.release_sweep):
            raise ValueError(f"kawai Budget.release_sweep must hold openings in [0, 55] deg, got {self.release_sweep!r}")


#: "paper": the budget the committed notebook ran at; "smoke": the tiny one of tests/test_notebooks.py;
#: "tiny": every part at a tiny size
BUDGETS = {
    "paper": Budget(),
    "smoke": Budget(trials=1, iterations=12, pso_runs=1, random_starts=4, live_iterations=0, landscapes=1,
                    release_sweep=(), sensitivity=False, sync_stage=False, falls=False,
                    bars=("HC", "FR-HC knee", "PSO N=8")),
    # every part at a tiny size: the CPU test of the paper-budget command
    "tiny": Budget(trials=1, iterations=6, pso_runs=1, random_starts=2, live_iterations=2, landscapes=2,
                   release_sweep=(0.0, 10.0), bars=("HC", "FR-HC knee", "PSO N=8", "PSO N=20", "FR-PSO knee")),
}


def budget(name: str = "paper") -> Budget:
    """The preset ``name`` of :data:`BUDGETS` (the notebook's ``MJXGAIT_BUDGET``)."""
    if name not in BUDGETS:
        raise ValueError(f"unknown kawai budget {name!r}; choose one of {sorted(BUDGETS)}")
    return BUDGETS[name]


def study_config(budget_: Budget, **overrides) -> KawaiConfig:
    """The live problem's config at ``budget_`` (its trials and backend)."""
    return KawaiConfig(trials=budget_.trials, backend=budget_.backend, **overrides)


def selected_bars(budget_: Budget) -> tuple:
    """The rows of :data:`FIG6_BARS` the budget runs, in Fig. 6's order."""
    return tuple(b for b in FIG6_BARS if budget_.bars is None or b[0] in budget_.bars)


def budget_line(budget_: Budget, backend: str) -> str:
    """The notebook's budget line."""
    return (f"budget: {budget_.landscapes} landscapes, PSO {budget_.pso_runs} runs per start, {budget_.random_starts} "
            f"random starts, {budget_.iterations} iterations, {budget_.trials} trials, live {budget_.live_iterations} "
            f"iterations; backend {backend}")


def run_sync_stage(tables, budget_: Budget, key: jax.Array) -> dict:
    """The synchronised stage alone (§5.1: PSO's swarm finds t_init = -5 as gbest, HC reaches -1 from
    any start above -3): ``freeze_and_release(inner, [names], [])`` from every start on each table.
    PSO here is the proposed one (normal start around t_init).

    Returns ``{label: {"x0": (L, runs), "t_init": (L, runs), "evaluations": (L, runs)}}``.
    """
    tables = np.asarray(tables, np.float64)
    out = {}
    for i, (label, inner, runs) in enumerate([("HC", HillClimb(dim=3), 1), ("PSO N=8", pso(swarm_size=8), budget_.pso_runs),
                                              ("PSO N=20", pso(swarm_size=20), budget_.pso_runs)]):
        x0 = initial_values("fr_pso", runs)
        keys = jnp.stack([jax.random.split(jax.random.fold_in(jax.random.fold_in(key, i), l), len(x0))
                          for l in range(len(tables))])
        r = run_on_tables(space(), tables, freeze_and_release(inner, [NAMES], []), keys=keys,
                          iterations=budget_.iterations, x0=np.broadcast_to(x0, (len(tables),) + x0.shape))
        out[label] = {"x0": np.broadcast_to(x0[:, 0], (len(tables), len(x0))).copy(),
                      "t_init": np.round(np.asarray(r.best_x))[..., 0], "evaluations": np.asarray(r.evaluations)}
    return out


def run_live(problem_, land_fitness: np.ndarray, iterations: int, key: jax.Array) -> dict:
    """HC and FR-HC (knee first) live in simulation from all 8 starts (not in the paper, which ran
    offline, §4); each best timing is re-scored on recorded landscape 1 (``table_f``). Trials are
    distinct timings (HillClimb's memory keeps a point's first noisy score, as a table would)."""
    live = {}
    x0 = initial_values("hc", 1)
    points = grid_points(space())
    for label, opt in [("HC", optimizer("hc")), ("FR-HC knee", optimizer("fr_hc", "knee"))]:
        t0 = time.time()
        r = loop.run_seeds(problem_, opt, seeds=len(x0), key=key, iterations=iterations, x0=jnp.asarray(x0))
        live[label] = {"evaluations": np.asarray(r.evaluations), "best_f": np.asarray(r.best_f),
                       "best_x": np.asarray(r.best_x), "done": np.asarray(r.history.done[:, -1]),
                       "wall_s": time.time() - t0}
        live[label]["table_f"] = np.array([table_value(points, land_fitness, np.round(b)) for b in live[label]["best_x"]])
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


def run_falls(config: KawaiConfig) -> dict:
    """Every timing thrown once without trial noise: whether the robot fell within the rollout, when,
    and when the ball first landed (Kawai et al. score a throw "regardless of the posture after
    throwing (keep standing or not)", §4). Returns ``{"fell", "fall_time", "landing_time",
    "distance"}``, each (512,)."""
    sim_ = simulator(config)
    s = sim_.rollout(jnp.asarray(grid_points(space()), jnp.float32))
    m = np.asarray(s.measures["ball_landing"])
    return {"fell": np.asarray(s.fallen), "fall_time": np.asarray(s.fall_time), "landing_time": m[:, 2],
            "landed": m[:, 1] > 0.5, "distance": np.asarray(fitness.throw_distance(s))}


def run_landscapes(budget_: Budget, key: jax.Array) -> dict:
    """Part 1: ``budget_.landscapes`` independent landscapes (each 512 timings x trials, one batch,
    its own trial noise), the release-model sweep, the falls and the servo/ball sensitivity."""
    config = study_config(budget_)
    problem_ = problem(config)
    lands, walls, invalid = [], [], []
    for l in range(budget_.landscapes):
        t0 = time.time()
        land = exhaustive(problem_, key=jax.random.fold_in(key, 100 + l))
        walls.append(time.time() - t0)
        lands.append(land.fitness)
        invalid.append(int(land.invalid.sum()))
    lands = np.stack(lands)
    out = {"landscapes": lands, "landscapes_invalid": np.array(invalid), "landscapes_wall_s": np.array(walls),
           "landscape": lands[0], "landscape2": lands[min(1, len(lands) - 1)], "landscape_wall_s": walls[0],
           "landscape_invalid": invalid[0], "points": land.points, "trials": budget_.trials,
           "n_landscapes": budget_.landscapes, "release_open_deg": config.release_open_deg,
           "release_delay_s": gait.opening_delay(simulator(config).robot, config.release_open_deg),
           "noise_deg": config.noise_deg, "device": device(), "backend": simulator(config).resolve_backend(3)}
    if budget_.release_sweep:
        fits, delays = [], []
        for j, a in enumerate(budget_.release_sweep):
            cfg = study_config(budget_, release_open_deg=float(a))
            delays.append(gait.opening_delay(simulator(cfg).robot, float(a)))
            fits.append(lands[0] if float(a) == config.release_open_deg else
                        exhaustive(problem(cfg), key=jax.random.fold_in(key, 200 + j)).fitness)
        out.update({"release/open_deg": np.asarray(budget_.release_sweep, np.float64),
                    "release/delay_s": np.asarray(delays), "release/fitness": np.stack(fits)})
    if budget_.falls:
        for k, v in run_falls(config).items():
            out[f"falls/{k}"] = v
    if budget_.sensitivity:
        sens, unstable = run_sensitivity(config, jax.random.fold_in(key, 6))
        out["sensitivity_unstable"] = unstable
        for k, v in sens.items():
            out[f"sensitivity/{k}"] = v
    return out


def run_offline(runs: dict, budget_: Budget, key: jax.Array) -> dict:
    """Part 2: every Fig. 6 bar on every recorded landscape (both trial counts), landscape 1's bars
    also under ``fig6/``, and the synchronised stage alone."""
    lands = np.asarray(runs["landscapes"])
    t0 = time.time()
    res = fig6_tables(lands, iterations=budget_.iterations, pso_runs=budget_.pso_runs,
                      random_starts=budget_.random_starts, key=jax.random.fold_in(key, 3), bars=selected_bars(budget_))
    out = {"iterations": budget_.iterations, "pso_runs": budget_.pso_runs, "random_starts": budget_.random_starts,
           "fig6_wall_s": time.time() - t0}
    for label, v in res.items():
        for f, a in v.items():
            out[f"bars/{label}/{f}"] = a
            out[f"fig6/{label}/{f}"] = a[0]
    if budget_.sync_stage:
        for label, v in run_sync_stage(lands, budget_, jax.random.fold_in(key, 4)).items():
            for f, a in v.items():
                out[f"sync_stage/{label}/{f}"] = a
    return out


def run_live_part(runs: dict, budget_: Budget, key: jax.Array) -> dict:
    """Part 3: the live runs (``budget_.live_iterations``; none at 0)."""
    out = {"live_iterations": budget_.live_iterations}
    if budget_.live_iterations > 0:
        live = run_live(problem(study_config(budget_)), np.asarray(runs["landscapes"][0]), budget_.live_iterations,
                        jax.random.fold_in(key, 5))
        for label, v in live.items():
            for f, a in v.items():
                out[f"live/{label}/{f}"] = np.asarray(a)
    return out


def run(budget_: Budget, key: jax.Array | None = None, parts=PARTS, runs: dict | None = None) -> dict:
    """The notebook's runs at ``budget_``: the ``parts`` of :data:`PARTS` in order, each adding its
    keys to ``runs`` (a later part reads the landscapes of an earlier one, from ``runs`` if it is not
    run now).

    Returns the runs file's contents: a flat dict of numpy arrays and scalars; per-run fields under
    ``bars/<bar>/<field>`` (leading landscape axis), ``fig6/<bar>/<field>`` (landscape 1),
    ``sync_stage/<optimizer>/<field>``, ``live/<optimizer>/<field>``, ``release/<field>``,
    ``falls/<field>`` and ``sensitivity/<case>`` (see :func:`group`).
    """
    key = jax.random.PRNGKey(KEY_SEED) if key is None else key
    unknown = set(parts) - set(PARTS)
    if unknown or not parts:
        raise ValueError(f"kawai run parts must be some of {PARTS}, got {parts!r}")
    out = dict(runs or {})
    for part in PARTS:
        if part not in parts:
            continue
        if part != "landscapes" and "landscapes" not in out:
            raise ValueError(f"kawai part {part!r} needs the landscapes: run part 'landscapes' first")
        fn = {"landscapes": lambda: run_landscapes(budget_, key), "offline": lambda: run_offline(out, budget_, key),
              "live": lambda: run_live_part(out, budget_, key)}[part]
        if part == "landscapes":  # a new landscape invalidates every run on the old ones
            out = {k: v for k, v in out.items() if not k.startswith(("bars/", "fig6/", "sync_stage/", "live/"))}
        out.update(fn())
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


def main(argv=None) -> None:
    """``python -m mjxgait.papers.kawai.study --budget paper --runs FILE --part landscapes|offline|live|all
    [--backend native]`` (also ``scripts/kawai_study.py``)."""
    import argparse

    from mjxgait.study.runs_file import read_runs as _read, write_runs as _write

    ap = argparse.ArgumentParser(prog="python -m mjxgait.papers.kawai.study", description=main.__doc__)
    ap.add_argument("--budget", default="paper", choices=sorted(BUDGETS))
    ap.add_argument("--runs", required=True, help="the runs file (.npz); each part adds its keys to it")
    ap.add_argument("--part", default="all", choices=PARTS + ("all",))
    ap.add_argument("--backend", default=None, help="simulator backend (default: the budget's, 'auto')")
    a = ap.parse_args(argv)
    import pathlib

    path = pathlib.Path(a.runs)
    old = _read(path) if path.exists() else {}
    parts = PARTS if a.part == "all" else (a.part,)
    t0 = time.time()
    b = budget(a.budget) if a.backend is None else dataclasses.replace(budget(a.budget), backend=a.backend)
    out = run(b, parts=parts, runs=old)
    _write(path, out)
    print(f"kawai study {a.budget} part {a.part}: {time.time() - t0:.0f} s -> {path}")


if __name__ == "__main__":
    main()
