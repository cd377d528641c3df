"""The kawai runs (Kawai et al., RoboCup 2012, §4-5): the exhaustive landscapes, the offline Fig. 6
bars on them (both trial counts), the synchronised stage alone, the live runs, the release sweep,
the falls and the servo/ball sensitivity, each a function of explicit inputs; the ``record_*``
functions are the study's steps (:class:`mjxgait.study.Step`, :mod:`.study`), and :func:`load_runs`
reads a study folder back into the flat runs dict :mod:`.analysis` reads (keys ``bars/<bar>/<field>``,
``falls/<field>``, ...: :func:`.analysis.group`).
"""

from __future__ import annotations

import pathlib
import time

import jax
import jax.numpy as jnp
import numpy as np

from mjxgait import loop
from mjxgait.landscape import Landscape, exhaustive, grid_points, run_on_tables, table_problem
from mjxgait.optim import HillClimb, freeze_and_release
from mjxgait.papers.kawai import fitness, gait
from mjxgait.papers.kawai.config import KawaiConfig
from mjxgait.papers.kawai.experiment import NAMES, optimizer, problem, pso, simulator, space
from mjxgait.study.runs_file import device

#: the study's PRNG key (every step folds in its own index)
KEY_SEED = 2012
#: the timing values of one coordinate, t in [-5, 2] (§4)
T = np.arange(-5, 3)
#: the hand openings (deg beyond the grip) of the release-model sensitivity table (0: release at the command)
RELEASE_SWEEP = (0.0, 5.0, 10.0, 20.0, 30.0, 45.0)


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


def table_value(points: np.ndarray, fitness_: np.ndarray, z) -> float:
    """The recorded fitness of the integer timing ``z``."""
    i = np.flatnonzero(np.all(np.asarray(points) == np.asarray(z, np.float64), axis=1))
    if len(i) != 1:
        raise ValueError(f"timing {tuple(z)} is not a point of the table")
    return float(fitness_[int(i[0])])


def run_sync_stage(tables, key: jax.Array, *, iterations: int = 40, pso_runs: int = 10) -> dict:
    """The synchronised stage alone (§5.1: PSO's swarm finds t_init = -5 as gbest, HC reaches -1 from
    any start above -3): ``freeze_and_release(inner, [names], [])`` from every start on each table.
    PSO here is the proposed one (normal start around t_init).

    Returns ``{label: {"x0": (L, runs), "t_init": (L, runs), "evaluations": (L, runs)}}``.
    """
    tables = np.asarray(tables, np.float64)
    out = {}
    for i, (label, inner, runs) in enumerate([("HC", HillClimb(dim=3), 1), ("PSO N=8", pso(swarm_size=8), pso_runs),
                                              ("PSO N=20", pso(swarm_size=20), pso_runs)]):
        x0 = initial_values("fr_pso", runs)
        keys = jnp.stack([jax.random.split(jax.random.fold_in(jax.random.fold_in(key, i), l), len(x0))
                          for l in range(len(tables))])
        r = run_on_tables(space(), tables, freeze_and_release(inner, [NAMES], []), keys=keys,
                          iterations=iterations, x0=np.broadcast_to(x0, (len(tables),) + x0.shape))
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


def bar_rows(bars: str = "all") -> tuple:
    """The rows of :data:`FIG6_BARS` named in ``bars`` (comma-separated labels; ``"all"``), in Fig. 6's order."""
    known = [b[0] for b in FIG6_BARS]
    want = known if bars == "all" else [b.strip() for b in bars.split(",")]
    unknown = sorted(set(want) - set(known))
    if unknown or not want:
        raise ValueError(f"kawai bars must be 'all' or labels of FIG6_BARS {known}, got {bars!r}")
    return tuple(b for b in FIG6_BARS if b[0] in want)


def _config(trials: int, backend: str, **overrides) -> KawaiConfig:
    return KawaiConfig(trials=trials, backend=backend, **overrides)


def record_landscapes(inputs: dict, *, landscapes: int, trials: int, backend: str, key: int = KEY_SEED) -> dict:
    """Step ``landscapes``: ``landscapes`` independent landscapes (each 512 timings x ``trials``, one
    batch, its own trial noise) and the world's release constants."""
    k = jax.random.PRNGKey(key)
    config = _config(trials, backend)
    problem_ = problem(config)
    lands, walls, invalid = [], [], []
    for l in range(landscapes):
        t0 = time.time()
        land = exhaustive(problem_, key=jax.random.fold_in(k, 100 + l))
        walls.append(time.time() - t0)
        lands.append(land.fitness)
        invalid.append(int(land.invalid.sum()))
    lands = np.stack(lands)
    return {"landscapes": lands, "landscapes_invalid": np.array(invalid), "landscapes_wall_s": np.array(walls),
            "landscape": lands[0], "landscape2": lands[min(1, len(lands) - 1)], "landscape_wall_s": walls[0],
            "landscape_invalid": invalid[0], "points": land.points, "trials": trials, "n_landscapes": landscapes,
            "release_open_deg": config.release_open_deg,
            "release_delay_s": gait.opening_delay(simulator(config).robot, config.release_open_deg),
            "noise_deg": config.noise_deg, "device": device(), "backend": simulator(config).resolve_backend(3)}


def record_release(inputs: dict, *, sweep: list, trials: int, backend: str, key: int = KEY_SEED) -> dict:
    """Step ``release``: the landscape at every hand opening of ``sweep`` (deg; the config's own
    opening reuses landscape 1 of step ``landscapes``)."""
    k, own = jax.random.PRNGKey(key), _config(trials, backend).release_open_deg
    fits, delays = [], []
    for j, a in enumerate(sweep):
        cfg = _config(trials, backend, release_open_deg=float(a))
        delays.append(gait.opening_delay(simulator(cfg).robot, float(a)))
        fits.append(np.asarray(inputs["landscapes"]["landscapes"])[0] if float(a) == own else
                    exhaustive(problem(cfg), key=jax.random.fold_in(k, 200 + j)).fitness)
    return {"release/open_deg": np.asarray(sweep, np.float64), "release/delay_s": np.asarray(delays),
            "release/fitness": np.stack(fits)}


def record_falls(inputs: dict, *, trials: int, backend: str) -> dict:
    """Step ``falls``: :func:`run_falls` under ``falls/``."""
    return {f"falls/{k}": v for k, v in run_falls(_config(trials, backend)).items()}


def record_sensitivity(inputs: dict, *, trials: int, backend: str, key: int = KEY_SEED) -> dict:
    """Step ``sensitivity``: :func:`run_sensitivity` under ``sensitivity/``."""
    sens, unstable = run_sensitivity(_config(trials, backend), jax.random.fold_in(jax.random.PRNGKey(key), 6))
    return {"sensitivity_unstable": unstable, **{f"sensitivity/{k}": v for k, v in sens.items()}}


def record_bars(inputs: dict, *, iterations: int, pso_runs: int, random_starts: int, bars: str = "all",
                key: int = KEY_SEED) -> dict:
    """Step ``bars``: every Fig. 6 bar of ``bars`` on every landscape (:func:`fig6_tables`, both trial
    counts) under ``bars/``, landscape 1's also under ``fig6/``."""
    lands = np.asarray(inputs["landscapes"]["landscapes"])
    t0 = time.time()
    res = fig6_tables(lands, iterations=iterations, pso_runs=pso_runs, random_starts=random_starts,
                      key=jax.random.fold_in(jax.random.PRNGKey(key), 3), bars=bar_rows(bars))
    out = {"iterations": iterations, "pso_runs": pso_runs, "random_starts": random_starts, "fig6_wall_s": time.time() - t0}
    for label, v in res.items():
        for f, a in v.items():
            out[f"bars/{label}/{f}"] = a
            out[f"fig6/{label}/{f}"] = a[0]
    return out


def record_sync_stage(inputs: dict, *, iterations: int, pso_runs: int, key: int = KEY_SEED) -> dict:
    """Step ``sync_stage``: :func:`run_sync_stage` on every landscape under ``sync_stage/``."""
    lands = np.asarray(inputs["landscapes"]["landscapes"])
    res = run_sync_stage(lands, jax.random.fold_in(jax.random.PRNGKey(key), 4), iterations=iterations, pso_runs=pso_runs)
    return {f"sync_stage/{label}/{f}": a for label, v in res.items() for f, a in v.items()}


def record_live(inputs: dict, *, live_iterations: int, trials: int, backend: str, key: int = KEY_SEED) -> dict:
    """Step ``live``: :func:`run_live` under ``live/`` (each best re-scored on landscape 1)."""
    live = run_live(problem(_config(trials, backend)), np.asarray(inputs["landscapes"]["landscapes"])[0],
                    live_iterations, jax.random.fold_in(jax.random.PRNGKey(key), 5))
    return {"live_iterations": live_iterations,
            **{f"live/{label}/{f}": np.asarray(a) for label, v in live.items() for f, a in v.items()}}


#: the steps in the order a study folder holds them, and the flat runs keys each writes
STEPS = ("landscapes", "release", "falls", "sensitivity", "bars", "sync_stage", "live")


def step_of(key: str) -> str:
    """The step that writes the flat runs key ``key`` (the runs file of before the study layer, converted)."""
    head = key.split("/")[0]
    if head in ("release", "falls", "bars", "sync_stage", "live"):
        return head
    if head == "fig6" or key in ("iterations", "pso_runs", "random_starts", "fig6_wall_s"):
        return "bars"
    if head.startswith("sensitivity"):
        return "sensitivity"
    if key == "live_iterations":
        return "live"
    return "landscapes"


def load_runs(folder) -> dict:
    """The study folder ``folder`` (``mjxgait study kawai``) as the flat runs dict of :mod:`.analysis`:
    every step's arrays, in step order (:func:`mjxgait.study.load`)."""
    from mjxgait.study import StepRun, load

    out = {}
    for name, r in load(pathlib.Path(folder)).items():
        if not isinstance(r, StepRun):
            raise ValueError(f"{folder}: {name} is an optimizer arm; the kawai study folder holds steps only")
        out.update(r.arrays)
    return out
