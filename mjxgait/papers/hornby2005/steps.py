"""The hornby2005 study's steps (:class:`mjxgait.study.Step`, ``mjxgait study hornby2005``): what simulates.

Each experiment of :data:`.analysis.EXPS` is one step, not a plain optimizer arm: besides the run (ONE
``run_seeds`` call) its record keeps the EA's final state (initial draws, filled population, final fitnesses),
the population's best / mean per iteration and every seed's best walked again alone (the OPEN-R bests on the
flat carpet, every best on both backends), which a standard result folder does not hold. The Table VI analogue
and the batch comparison are steps over those records. Every step function takes plain parameters (what
``study.toml`` records) and returns the arrays of its folder (``OUT/STEP/arrays.npz``); :func:`.records.load_runs`
reads them back into the flat record of :mod:`.analysis`. The PRNG keys are the earlier study code's: experiment
``i`` runs on ``fold_in(PRNGKey(key_seed), i)``, its bests' re-walks on ``fold_in(..., 100 + i)``.
"""

from __future__ import annotations

import dataclasses
import math
import pathlib
import time

import jax
import jax.numpy as jnp
import numpy as np

from mjxgait import robots, terrain
from mjxgait.experiment import build
from mjxgait.papers.hornby2005.analysis import EXPS, SHORT, SURFACES
from mjxgait.papers.hornby2005.config import Hornby2005Config
from mjxgait.papers.hornby2005.experiment import ENTRY, assess, optimizer
from mjxgait.papers.hornby2005.fitness import walk_stats
from mjxgait.papers.hornby2005.gait import BEST_ERS110
from mjxgait.study.runs_file import device, other_backend, read_runs

ROOT = pathlib.Path(__file__).resolve().parents[3]
"""The repository root: a relative study folder of :func:`copy_step` is read from there."""


def table6_variants(robot: robots.Robot, key: jax.Array, n_robots: int = 3) -> tuple[dict, list]:
    """Model-field variants for Table VI: every surface of :data:`SURFACES` x ``n_robots`` robot variants
    (:func:`mjxgait.terrain.sample_variants`), rows surface-major; and the row labels."""
    surf = terrain.surface_variants(robot, [s for s in SURFACES for _ in range(n_robots)])
    rv = terrain.sample_variants(key, robot, n_robots)
    rv = jax.tree.map(lambda a: jnp.tile(a, (len(SURFACES),) + (1,) * (a.ndim - 1)), rv)
    labels = [(s, i) for s in SURFACES for i in range(n_robots)]
    return {**surf, **rv}, labels


def iterations_for(evaluations: int, population: int, batch: int) -> int:
    """Loop length reaching ``evaluations`` counted evaluations in most seeds: the initial phase (>= 1
    iteration of 3 ``batch`` draws until ``population`` stand, §II-D) then >= ``batch`` counted
    evaluations per iteration (children; re-evaluations at age 4 add ~10-40 %)."""
    return max(2, math.ceil(population / (3 * batch)) + math.ceil(max(evaluations - population, 1) / (1.1 * batch)))


def iterations_post_fill(post_fill: int, fill_draws: int, population: int, batch: int) -> int:
    """Loop length giving **every** seed ``post_fill`` evaluations after its initial population stood (§III:
    the pace's 330 after its 84 draws), if its fill took at most ``fill_draws`` draws: the initial phase walks
    the EA's ``population_size`` draws an iteration (§II-D: fallers replaced), each later iteration counts at
    least ``batch`` evaluations (its children; re-evaluations add about 30 %: ``cpu8000`` counted about 13, so
    every seed was done with a quarter of its loop left, which a checkpointed run no longer simulates:
    :func:`mjxgait.run_seeds` stops once every run is done). The EA is done at ``post_fill``
    (:class:`mjxgait.optim.SteadyStateEA` ``post_fill_budget``), so a seed that filled sooner idles: the
    record's ``post_fill_evaluations`` says what each seed evolved."""
    per_draw_iteration = optimizer(Hornby2005Config(population=population, batch=batch)).population_size
    return math.ceil(fill_draws / per_draw_iteration) + math.ceil(post_fill / batch)


def overrides(duration: float, switch_s: float, trials: int, population: int, batch: int, evaluations: int,
              gain_dip: bool = True, post_fill: int = 0, fill_draws: int = 0) -> dict:
    """The config overrides of one experiment's part of a budget (``gain_dip`` False: without eq. 1's dip;
    ``post_fill`` > 0: the budget counts ``post_fill`` evaluations after the fill, :func:`iterations_post_fill`,
    instead of ``evaluations`` from the first draw)."""
    its = (iterations_post_fill(post_fill, fill_draws, population, batch) if post_fill
           else iterations_for(evaluations, population, batch))
    out = dict(duration=duration, switch_s=switch_s, trials=trials, population=population, batch=batch, iterations=its)
    if not gain_dip:
        out["gain_dip"] = False
    if post_fill:
        out["post_fill"] = post_fill
    return out


def record_budget(inputs: dict, *, key_seed: int, seeds: int, ers_seeds: int, openr_evaluations: int,
                  ers_evaluations: int, ers_duration: float, ers_trials: int, ers_population: int,
                  ers_batch: int) -> dict:
    """The record's top-level keys: the device, the budget (``duration``, ``trials``, ``population`` and
    ``batch`` are the ERS-110 ones), the key and the experiments."""
    return dict(device=np.array(device()), seeds=np.int64(seeds), ers_seeds=np.int64(ers_seeds),
                evaluations_budget=np.int64(openr_evaluations), ers_evaluations_budget=np.int64(ers_evaluations),
                duration=np.float64(ers_duration), trials=np.int64(ers_trials), population=np.int64(ers_population),
                batch=np.int64(ers_batch), key=np.asarray(jax.random.PRNGKey(key_seed)), experiments=np.array(EXPS))


def run_experiment(name: str, part: dict, key: jax.Array, rescore_key: jax.Array, backend: str = "auto",
                   **checkpointing) -> tuple[dict, str]:
    """One experiment of :data:`EXPS` at its ``part`` of a budget (seeds, evaluations, duration, switch_s,
    trials, population, batch, gain_dip): ONE ``run_seeds`` call (``checkpointing``: its ``checkpoint``,
    ``checkpoint_every`` and ``deadline``); an OPEN-R run's every seed's best is re-simulated on the flat
    carpet (``rescore_key``: its trial noise).

    Returns ``({field: array}, printed line)``: the record's fields of the experiment (without the
    ``<short name>/`` prefix), the per-iteration history ``(seeds, iterations)`` -- "best" (best so
    far), "pop_best", "pop_mean" (the population's best and mean stored fitness), "evaluations",
    "invalid", "filled_t" -- the final state, the budget and the search space.
    """
    p = part
    exp = build(ENTRY[name], backend=backend, **overrides(p["duration"], p["switch_s"], p["trials"], p["population"],
                                                          p["batch"], p["evaluations"], p.get("gain_dip", True),
                                                          p.get("post_fill", 0), p.get("fill_draws", 0)))
    dev = device()
    t0 = time.perf_counter()
    res = exp.run(seeds=p["seeds"], key=key, **checkpointing)  # ONE run_seeds call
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
           "init_upper": exp.problem.space.init_upper, "iterations": np.int64(exp.iterations),
           "d_start_cm": np.array([exp.config.d_start_min_cm, exp.config.d_start_max_cm]),
           "walk_noise": np.array([exp.config.servo_noise_deg, exp.config.friction_jitter]),
           "gain_dip": np.bool_(exp.config.gain_dip)}
    if p.get("post_fill", 0):  # the budget after the fill (§III): what each seed filled with and evolved
        evolved = np.asarray(res.state.evolved)
        rec.update({"post_fill_budget": np.int64(p["post_fill"]), "fill_draws_allowed": np.int64(p["fill_draws"]),
                    "post_fill_evaluations": evolved, "fill_evaluations": np.asarray(h.evaluations)[:, -1] - evolved})
    if name.startswith("hornby2005-openr"):  # every seed's best re-simulated on the flat carpet
        a = assess(exp.config, exp.simulator, rescore_key, res.best_x)
        rec.update({"best_speed": a["speed"], "best_heading_deg": a["heading_deg"], "best_fallen": a["fallen"],
                    "best_rescore": a["score"], "best_straightness": a["straightness"],
                    "best_foot_contact": a["foot_contact"]})
    rec.update(transfer(exp, res.best_x))
    line = (f"{name}: {p['seeds']} seeds x {exp.iterations} iterations in {wall:.1f} s wall "
            f"({int(np.asarray(h.evaluations)[:, -1].sum())} evaluations x {p['trials']} trials; backend "
            f"{exp.simulator.resolved_backend}, compilation included)")
    return rec, line


def transfer(exp, best_x) -> dict:
    """Every seed's best walked **alone** (one rollout per call), noiseless, on the run's backend and on
    the other one (MJX after a native run, native after an MJX run): ``own_speed`` / ``transfer_speed``
    (seeds,) cm/min after the switch, ``transfer_fallen`` and ``transfer_backend`` (both backends send
    eq. 1's per-step servo gains; runs stored before the native backend could carry a NaN transfer
    and say why in ``transfer_backend``)."""
    own = exp.simulator.resolved_backend
    other = other_backend(own)
    full = np.asarray(exp.problem.space.expand(jnp.asarray(best_x)), np.float32)
    walk = lambda sim: [walk_stats(sim, row[None], switch_s=exp.config.switch_s) for row in full]
    own_w = walk(exp.simulator)
    out = {"own_speed": np.array([w["speed"][0] for w in own_w])}
    other_w = walk(dataclasses.replace(exp.simulator, backend=other))
    return {**out, "transfer_speed": np.array([w["speed"][0] for w in other_w]),
            "transfer_fallen": np.array([bool(w["fallen"][0]) for w in other_w]), "transfer_backend": np.array(other)}


def table6_runs(key: jax.Array, gaits, duration: float, switch_s: float, reps: int = 3, backend: str = "auto") -> dict:
    """Table VI analogue (§IV): every gait of ``gaits`` (G, 21) re-simulated on the flat floor with each
    surface's friction and softness x 3 robot variants (:func:`table6_variants`, the same 3 robots for
    all: ``PRNGKey(61)``), ``reps`` noisy trials each, walks of ``duration`` s after ``switch_s``.

    Returns ``{"score", "speed", "fallen"}``, each (G, surfaces, robots, reps): trial score (cm/min),
    noiseless forward speed (cm/min), fallen.
    """
    flat = build(ENTRY["hornby2005-ers110"], duration=duration, switch_s=switch_s, backend=backend)
    var, labels = table6_variants(flat.simulator.robot, jax.random.PRNGKey(61))
    n_cond, g = len(labels), gaits.shape[0]
    full = jnp.repeat(jnp.asarray(gaits, jnp.float32), n_cond * reps, axis=0)
    v = jax.tree.map(lambda a: jnp.tile(jnp.repeat(a, reps, axis=0), (g,) + (1,) * (a.ndim - 1)), var)
    out = assess(flat.config, flat.simulator, key, full, variants=v)
    shape = (g, len(SURFACES), n_cond // len(SURFACES), reps)
    return {k: np.asarray(out[k]).reshape(shape) for k in ("score", "speed", "fallen")}


def batch_runs(key: jax.Array, rescore_key: jax.Array, *, seeds: int, evaluations: int, duration: float, switch_s: float,
               trials: int, batch: int, reps: int = 6, backend: str = "auto") -> tuple[dict, str]:
    """Batch 1 vs batch ``batch`` (§II-D's sequence vs our parallel steps) on the noisy §II-C
    fitness with re-evaluation at age 4 (every due parent re-evaluated: ``reeval_slots`` = 2 batch),
    ERS-110 on the regular carpet, ``seeds`` x ``evaluations`` evaluations each (ONE
    ``run_seeds`` call per batch size, the same seed keys). Each seed's final best is then re-scored
    on ``reps`` fresh trials (``rescore_key``): its stored fitness is a noisy maximum, biased upward.

    Returns ``({"<label>/<field>": array}, printed line)`` with labels ``batch1`` and ``batchB``."""
    out, lines = {}, []
    n, evals = int(seeds), int(evaluations)
    for label, b in (("batch1", 1), ("batchB", int(batch))):
        iters = iterations_for(evals, 30, b)
        exp = build(ENTRY["hornby2005-ers110"], duration=duration, switch_s=switch_s, trials=trials,
                    population=30, batch=b, reeval_slots=2 * b, iterations=iters, backend=backend)
        t0 = time.perf_counter()
        res = exp.run(seeds=n, key=key)
        jax.block_until_ready(res.best_f)
        wall = time.perf_counter() - t0
        full = jnp.repeat(jnp.asarray(res.best_x, jnp.float32), reps, axis=0)
        a = assess(exp.config, exp.simulator, rescore_key, full)
        h = res.history
        out.update({f"{label}/{k}": v for k, v in {
            "best": np.asarray(h.best), "evaluations": np.asarray(h.evaluations), "best_f": np.asarray(res.best_f),
            "best_x": np.asarray(res.best_x), "rescore": np.asarray(a["score"]).reshape(n, reps),
            "rescore_speed": np.asarray(a["speed"]).reshape(n, reps), "batch": np.int64(b), "iterations": np.int64(iters),
            "evaluations_budget": np.int64(evals), "duration": np.float64(duration),
            "switch_s": np.float64(switch_s), "trials": np.int64(trials), "wall_s": np.float64(wall),
            "device": np.array(device())}.items()})
        lines.append(f"{label} (batch {b}): {n} seeds x {iters} iterations in {wall:.1f} s wall")
    return out, "; ".join(lines)


def draw_falls(experiment: str, n: int, key: jax.Array, **overrides) -> np.ndarray:
    """§II-D's fall test of ``n`` random initial draws of ``experiment`` (uniform on its initial ranges,
    ``space.sample``), each walked once as one §II-C trial with its walk variation
    (:func:`.experiment.assess`; config ``overrides``): (n,) bool, True where the draw **fell** by the
    simulator's torso height/tilt rule (``Summary.fallen``; a blown-up simulation counts too). Not a
    non-positive score: that also counts a draw that walks backwards or loses the target, which the
    paper would have kept ("if a set of gait parameters does cause the robot to fall over, it is
    replaced")."""
    if n < 1:
        raise ValueError(f"draw_falls needs n >= 1 draws, got {n}")
    exp = build(ENTRY[experiment], **overrides)
    k_draw, k_walk = jax.random.split(key)
    full = exp.problem.space.expand(exp.problem.space.sample(k_draw, n))
    return np.asarray(assess(exp.config, exp.simulator, k_walk, full)["fallen"], bool)




# --- the step functions (``fn(inputs, **params)``, :class:`mjxgait.study.Step`) ------------------------------

def record_experiment(inputs: dict, *, name: str, index: int, key_seed: int, seeds: int, evaluations: int,
                      duration: float, switch_s: float, trials: int, population: int, batch: int, gain_dip: bool = True,
                      backend: str = "auto", post_fill: int = 0, fill_draws: int = 0, **checkpointing) -> dict:
    """The step of experiment ``name`` (:data:`EXPS`, its ``index`` there): :func:`run_experiment` on the
    earlier code's keys (``fold_in(PRNGKey(key_seed), index)``, re-walks ``fold_in(..., 100 + index)``);
    ``post_fill`` > 0: the budget counted after the fill (:func:`overrides`). A checkpointed step
    (:attr:`mjxgait.study.Step.checkpointed`): ``checkpointing`` is its run's checkpoint."""
    if name not in EXPS:
        raise ValueError(f"unknown hornby2005 experiment {name!r}; choose one of {list(EXPS)}")
    key = jax.random.PRNGKey(key_seed)
    part = dict(seeds=seeds, evaluations=evaluations, duration=duration, switch_s=switch_s, trials=trials,
                population=population, batch=batch, gain_dip=gain_dip, post_fill=post_fill, fill_draws=fill_draws)
    rec, line = run_experiment(name, part, jax.random.fold_in(key, index), jax.random.fold_in(key, 100 + index), backend,
                               **checkpointing)
    print(line, flush=True)
    return rec


def record_table6(inputs: dict, *, duration: float, switch_s: float, backend: str = "auto") -> dict:
    """The Table VI step: every seed's best of the regular and the obstructed run plus the paper's Table II gait
    (:func:`table6_runs`, trial noise ``PRNGKey(6)``), with its wall time."""
    gaits = np.concatenate([inputs[SHORT["hornby2005-ers110"]]["best_x"],
                            inputs[SHORT["hornby2005-ers110-obstructed"]]["best_x"], BEST_ERS110[None]])
    t0 = time.perf_counter()
    out = table6_runs(jax.random.PRNGKey(6), gaits, duration, switch_s, backend=backend)
    return {**out, "wall_s": np.float64(time.perf_counter() - t0)}


def record_batch(inputs: dict, *, key_seed: int, seeds: int, evaluations: int, duration: float, switch_s: float,
                 trials: int, batch: int, backend: str = "auto") -> dict:
    """The batch comparison step (:func:`batch_runs`, keys ``fold_in(PRNGKey(key_seed), 50)`` and ``150``):
    its ``batch1/`` and ``batchB/`` fields."""
    key = jax.random.PRNGKey(key_seed)
    rec, line = batch_runs(jax.random.fold_in(key, 50), jax.random.fold_in(key, 150), seeds=seeds,
                           evaluations=evaluations, duration=duration, switch_s=switch_s, trials=trials, batch=batch,
                           backend=backend)
    print(line, flush=True)
    return rec


def record_falls(inputs: dict, *, draws: int, key_seed: int, duration: float, switch_s: float, gain_dip: bool = True,
                 backend: str = "auto") -> dict:
    """Claim 6's step (§II-D: random pace draws fall more often): ``draws`` random initial draws of the OPEN-R
    pace and of the trot, each walked once as one §II-C trial (:func:`draw_falls`, keys ``fold_in(PRNGKey(key_seed),
    200)`` and ``201``): ``pace_fallen`` / ``trot_fallen`` (draws,) by the torso height/tilt rule."""
    key = jax.random.PRNGKey(key_seed)
    walk = dict(duration=duration, switch_s=switch_s, gain_dip=gain_dip, backend=backend)
    t0 = time.perf_counter()
    out = {f"{g}_fallen": draw_falls(f"hornby2005-openr-{g}", draws, jax.random.fold_in(key, 200 + i), **walk)
           for i, g in enumerate(("pace", "trot"))}
    return {**out, "wall_s": np.float64(time.perf_counter() - t0)}


def copy_step(inputs: dict, *, folder: str, step: str) -> dict:
    """The arrays of step ``step`` of the stored study folder ``folder`` (relative: to the repository root),
    unchanged, with ``copied_from`` naming them: a budget that re-runs some experiments keeps the others'
    stored runs (nothing simulated)."""
    path = pathlib.Path(folder)
    path = (path if path.is_absolute() else ROOT / path) / step / "arrays.npz"
    return {**read_runs(path), "copied_from": np.array(f"{folder}/{step}")}
