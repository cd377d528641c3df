"""The niehaus2007 studies (Niehaus, Roefer and Laue 2007) as compiled runs, and the notebook's analysis.

Runs (``python -m mjxgait.papers.niehaus2007.study run --budget paper --out FILE.npz``):

* ``optimise``: the 2 x 2 swarm-size x neighbourhood study of sec. VI-A (noise-free, forward, as the paper's
  simulator) and the five directions of sec. VI-B (under the calibrated trial noise of the real robot, one
  walk per evaluation, as the paper's runs), **all in one compiled call**: every cell's swarms ask, all
  candidates walk in one batched rollout (:func:`fused_run`; the swarm size and the neighbourhood are static
  structure, so cells cannot be a ``run_sweep`` axis, but they can share the rollout);
* ``evaluate``: one batched rollout of every re-evaluation: Table III (each direction's best re-run
  ``reruns`` times under the noise, as the paper did), the noise curve (the Table II sets and our bests at
  several noise levels), perturbations of each best (robustness), each best noise-free inside the batch, and
  the intermediate directions through :class:`.gait.OmniWalk` with the nearest main set as the baseline.

Analysis: small functions over the stored record that return numbers, Markdown tables, verdict lines and
figures; ``notebooks/niehaus2007.ipynb`` only calls them.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import os
import pathlib
import time
from typing import Callable

import jax
import jax.numpy as jnp
import numpy as np

from mjxgait import robots
from mjxgait.study.runs_file import other_backend, read_runs, write_runs
from mjxgait.papers.niehaus2007 import gait
from mjxgait.papers.niehaus2007.config import DIRECTIONS, MARGIN_MM
from mjxgait.study import Claim, judge, stats
from mjxgait.papers.niehaus2007.experiment import (NOISE_DEG, servo_offsets, space, spso, table2, walk_evaluate,
                                                   walk_fitness, walk_simulator, walk_vector)

STUDY_CELLS: tuple[tuple[int, str], ...] = ((12, "full"), (12, "k_random"), (20, "full"), (20, "k_random"))
"""sec. VI-A / Fig. 8 left: swarm sizes 12 and 20 x neighbourhoods full and k-random."""

PARTS: tuple[str, ...] = ("optimise", "select", "evaluate")
"""The parts that simulate, in order (select re-walks each run's top candidates, evaluate reads the chosen bests)."""

KEY_SEED = 2007
"""The root PRNG seed: the study's cells share ``fold_in(key, 1)`` (paired seeds), direction i uses
``fold_in(key, 10 + i)``, the optimisation's walks ``fold_in(key, 2)``, the evaluation ``fold_in(key, 3)``."""

FITNESS_RULE = "issue40: per-level drift, the in-place level 0 not judged, a partial last level judged only if >= one walk cycle"
"""Stored with the runs: which version of :func:`.fitness.acceleration_walk_score` scored them."""

PAPER_TABLE3: dict[float, tuple[float, float, float, float]] = {
    0.0: (140.1, 12.027, 100, 152), 90.0: (89.1, 14.072, 54, 109), 180.0: (84.1, 5.938, 68, 91),
    -45.0: (89.47, 9.677, 64, 105), -135.0: (70.87, 12.998, 36, 83)}
"""Table III: per direction (mean, sd, min, max) cm of the 30 re-runs of the best set on the real robot."""
PAPER_BEST_CM = {0.0: 150.0, 90.0: 96.0}
"""Table II: the best fitness of the 0 and 90 deg runs (the paper's mean / best: 0.93 and 0.93)."""
PAPER_FORWARD_SPEED_CM_S = 17.0
"""sec. VII: the best forward set's top speed, about 17 cm/s."""
OMNI_TEST_DIRECTIONS: tuple[float, ...] = (22.5, 67.5, -22.5, -67.5)
"""Intermediate directions walked with interpolated sets (weight 0.5 between two main directions)."""


@dataclasses.dataclass(frozen=True)
class Budget:
    """What a run simulates, chosen by name (:data:`BUDGETS`)."""
    seeds: int = 10  # PSO runs per walk direction (the paper: one on the real robot)
    iterations: int = 25  # sec. VI-B: 25
    duration: float = 20.0  # acceleration walk, s (sec. VI-B: 20), for every part
    directions: tuple[float, ...] = DIRECTIONS
    study_seeds: int = 30  # runs per cell of the 2 x 2 study (power: :func:`power_line`)
    study_iterations: int = 25  # sec. VI-A: 25
    noise_deg: float = NOISE_DEG  # trial noise of the directions' optimisation and of the re-runs
    reruns: int = 30  # Table III: 30
    top_candidates: int = 5  # select: each run's best noisy evaluations re-walked (issue 40: robust bests)
    select_walks: int = 5  # select: noisy re-walks of each candidate (its mean picks the run's best)
    noise_levels: tuple[float, ...] = (0.0, 0.05, 0.1, 0.2, 0.5, 1.0)  # the noise curve
    perturbations: int = 30  # perturbed copies of each best (robustness)
    perturb_frac: float = 0.01  # sd of a perturbation, fraction of each parameter's range
    omni_directions: tuple[float, ...] = OMNI_TEST_DIRECTIONS
    backend: str = "auto"
    chunk: int = 1  # iterations per call of the one compiled optimisation step (progress and the time budget)
    time_budget_s: float | None = None  # stop the optimisation after the chunk that would overrun this
    parts: tuple[str, ...] = PARTS

    def __post_init__(self):
        unknown = set(self.parts) - set(PARTS)
        if unknown:
            raise ValueError(f"unknown parts {sorted(unknown)}; choose from {PARTS}")
        if set(self.directions) - set(DIRECTIONS):
            raise ValueError(f"directions {self.directions}: choose from {DIRECTIONS}")
        for name in ("seeds", "iterations", "study_iterations", "reruns", "top_candidates", "select_walks"):
            if int(getattr(self, name)) < 1:
                raise ValueError(f"Budget.{name} must be >= 1, got {getattr(self, name)}")
        if self.study_seeds < 0 or self.perturbations < 0:
            raise ValueError("Budget.study_seeds and Budget.perturbations must be >= 0")


BUDGETS: dict[str, Budget] = {
    "paper": Budget(),
    "cpu": Budget(seeds=4, study_seeds=0, noise_levels=(0.05, 0.1, 0.2, 0.5)),
    "cpu10": Budget(seeds=10, study_seeds=0, noise_levels=(0.05, 0.1, 0.2, 0.5)),
    "smoke": Budget(seeds=1, iterations=2, duration=1.0, study_seeds=2, study_iterations=2,
                    reruns=2, noise_levels=(0.0, 0.5), perturbations=2, omni_directions=(22.5,), top_candidates=2,
                    select_walks=2),
}
"""``paper``: the stored runs (20 s walks; 2 x 2 study 30 seeds x 25 iterations per cell; five directions 10 seeds x
25 iterations; 30 re-runs); ``cpu``: what a 2-core CPU does in about 15 min (native MuJoCo: one seed per direction, no
2 x 2 study, a shorter noise curve; 4 seeds per direction); ``cpu10``: the same at the paper budget's 10 seeds per
direction (about an hour there); ``smoke``: the tiny budget of the CPU tests (1 s walks)."""


def budget(name: str | None = None) -> Budget:
    """The preset ``name`` of :data:`BUDGETS` (``None`` or empty: ``"paper"``)."""
    name = name or "paper"
    try:
        return BUDGETS[name]
    except KeyError:
        raise ValueError(f"unknown budget {name!r}; choose from {sorted(BUDGETS)}") from None


def run_now(flag: str | None, runs_exists: bool) -> bool:
    """``MJXGAIT_RUN``: ``"1"`` simulate, ``"0"`` only read the runs file, unset or empty: simulate only when the
    runs file is missing."""
    if flag in (None, ""):
        return not runs_exists
    if flag not in ("0", "1"):
        raise ValueError(f"MJXGAIT_RUN={flag!r}: use 0, 1 or leave it unset")
    return flag == "1"


def device_description() -> str:
    """The device line stored beside every part: accelerators, jax backend, CPU cores."""
    return (f"{jax.device_count()} x {jax.devices()[0].device_kind} (jax backend {jax.default_backend()}), "
            f"{os.cpu_count()} CPU cores")


# --- the runs file -----------------------------------------------------------------------------------

def load_runs(path) -> dict:
    """Every array of the runs file ``path`` (``{}`` if it does not exist)."""
    return read_runs(path) if pathlib.Path(path).exists() else {}


def save_runs(path, update: dict) -> None:
    """Merge ``update`` into the runs file ``path`` atomically (:func:`mjxgait.studies.write_runs`)."""
    write_runs(path, {**load_runs(path), **update})


# --- fused optimisation ------------------------------------------------------------------------------

@dataclasses.dataclass(frozen=True)
class Cell:
    """One optimisation setting of a fused run: ``seeds`` SPSO-2006 runs of ``swarm_size`` x ``topology`` on the
    acceleration walk in ``direction`` (deg), each walk with servo offsets ~ N(0, ``noise_deg``)."""
    name: str
    swarm_size: int
    topology: str
    direction: float
    seeds: int
    noise_deg: float = 0.0
    margin_mm: float | None = None
    keep_all: bool = False  # also return every evaluated set and its fitness (the cluster analysis)


def fused_run(cells, *, iterations: int, duration: float = 20.0, backend: str = "auto", key=None,
              seed_keys: dict | None = None, chunk: int | None = None, time_budget_s: float | None = None,
              log: Callable[[str], None] | None = None) -> dict:
    """Optimise every cell at once: one compiled ``lax.scan`` over iterations whose body asks every cell's swarms
    (``vmap`` over seeds), walks all their candidates in **one** batched rollout and tells each swarm its part.

    Args:
      cells: :class:`Cell` s. seed_keys: ``{cell name: (seeds, 2) keys}`` (default: split from ``fold_in(key, i)``;
        cells given the same keys run paired seeds). key: also the walks' noise (``fold_in(key, 2)``).

    Returns ``{cell name: dict}`` with ``best`` (seeds, iterations) best-ever fitness, ``iteration_best`` and
    ``mean`` (seeds, iterations), ``evaluations`` (iterations,), ``best_x`` (seeds, 22) full best sets, ``best_f``
    (seeds,), and with ``keep_all`` ``all_x`` (seeds, iterations, n, 22) and ``all_f`` (seeds, iterations, n).
    A walk that blew up scores 0 (counted in ``invalid``).

    ``chunk``: the scan runs ``chunk`` iterations per call of the one compiled function, the swarms carried on
    the device between calls (the same numbers as one call); with ``time_budget_s`` the run stops before the
    chunk that would overrun the budget (compilation included; judged from the last chunk's time), and the
    records hold the iterations done (``out["_iterations"]``, a label for a shortened run).
    """
    key = jax.random.PRNGKey(KEY_SEED) if key is None else key
    cells = tuple(cells)
    sp = space()
    opts = [spso(c.swarm_size, c.topology) for c in cells]
    robot = robots.load("kondo_khr1")
    simulator = walk_simulator(robot, duration, backend)
    keys = [jnp.asarray(seed_keys[c.name]) if seed_keys and c.name in seed_keys
            else jax.random.split(jax.random.fold_in(key, 10 + i), c.seeds) for i, c in enumerate(cells)]
    rows = []  # per cell: (walk extras (n_rows, 2), noise (n_rows,))
    for c in cells:
        n = c.seeds * c.swarm_size
        margin = MARGIN_MM[float(c.direction)] if c.margin_mm is None else c.margin_mm
        rows.append((np.tile([c.direction, margin], (n, 1)).astype(np.float32), np.full(n, c.noise_deg, np.float32)))
    extra = jnp.asarray(np.concatenate([r[0] for r in rows]))
    noise = jnp.asarray(np.concatenate([r[1] for r in rows]))
    walk_key = jax.random.fold_in(key, 2)

    params = [o.default_params for o in opts]
    d = sp.dim

    def init(keys):
        states = [jax.vmap(lambda k, o=o, p=p: o.init(k, sp, p))(jax.vmap(lambda k: jax.random.fold_in(k, 0))(ks))
                  for o, p, ks in zip(opts, params, keys)]
        return states, [(jnp.zeros((c.seeds, d)), jnp.full((c.seeds,), -jnp.inf)) for c in cells]

    def scan(carry, keys, its):
        def step(carry, it):
            states, bests = carry
            asks, asked = [], []
            for o, p, s, ks in zip(opts, params, states, keys):
                k_ask = jax.vmap(lambda k: jax.random.fold_in(jax.random.fold_in(k, 1), it))(ks)
                a, s2 = jax.vmap(lambda k, st, o=o, p=p: o.ask(k, st, p))(k_ask, s)
                asks.append(a)
                asked.append(s2)
            z = jnp.concatenate([a.x.reshape(-1, d) for a in asks])  # (N, 14)
            walks = jnp.concatenate([sp.expand(z), extra], axis=1)
            f = walk_evaluate(simulator, jax.random.fold_in(walk_key, it), walks, noise)
            invalid = ~jnp.isfinite(f)
            f = jnp.where(invalid, 0.0, f)
            out_states, out_bests, recs, start = [], [], [], 0
            for c, o, p, s, a, ks, (bx, bf) in zip(cells, opts, params, asked, asks, keys, bests):
                n = c.seeds * c.swarm_size
                fc = f[start:start + n].reshape(c.seeds, c.swarm_size)
                bad = invalid[start:start + n].reshape(c.seeds, c.swarm_size)
                start += n
                k_tell = jax.vmap(lambda k: jax.random.fold_in(jax.random.fold_in(k, 2), it))(ks)
                s3, _ = jax.vmap(lambda k, st, aa, ff, o=o, p=p: o.tell(k, st, aa, ff, p))(k_tell, s, a, fc)
                fm = jnp.where(a.mask, fc, -jnp.inf)
                i = jnp.argmax(fm, axis=1)
                fi = jnp.take_along_axis(fm, i[:, None], 1)[:, 0]
                xi = jnp.take_along_axis(a.x, i[:, None, None], 1)[:, 0]
                better = fi > bf
                bx, bf = jnp.where(better[:, None], xi, bx), jnp.where(better, fi, bf)
                cnt = jnp.sum(a.mask, axis=1)
                rec = dict(best=bf, iteration_best=fi, evals=cnt,
                           mean=jnp.sum(jnp.where(a.mask, fc, 0.0), 1) / jnp.maximum(cnt, 1), invalid=jnp.sum(bad, 1))
                if c.keep_all:
                    rec.update(all_x=a.x, all_f=fc)
                out_states.append(s3)
                out_bests.append((bx, bf))
                recs.append(rec)
            return (out_states, out_bests), recs

        return jax.lax.scan(step, carry, its)

    chunk = iterations if chunk is None else max(1, min(int(chunk), iterations))
    carry = jax.jit(init)(keys)
    # the carry with the dtypes (and no weak types) the step returns, so that every call hits the one compilation
    shape = jax.eval_shape(scan, carry, keys, jnp.arange(chunk))[0]
    carry = jax.tree.map(lambda a, sd: jnp.asarray(a, sd.dtype), carry, shape)
    scan_fn = jax.jit(scan)  # one compilation, called once per chunk (a shorter last chunk compiles once more)
    t0, done, parts, walls = time.perf_counter(), 0, [], []
    while done < iterations:
        n = min(chunk, iterations - done)
        carry, rec = scan_fn(carry, keys, jnp.arange(done, done + n))
        parts.append(jax.tree.map(np.asarray, jax.block_until_ready(rec)))
        done += n
        walls.append(time.perf_counter() - t0)
        if log is not None:
            log(f"  fused run: {done}/{iterations} iterations, {walls[-1]:.1f} s")
        per_chunk = walls[-1] - walls[-2] if len(walls) > 1 else 0.0  # the first call includes the compilation
        if time_budget_s is not None and done < iterations and walls[-1] + per_chunk > time_budget_s:
            if log is not None:
                log(f"  fused run: stopped at {done} of {iterations} iterations by the {time_budget_s:.0f} s budget")
            break
    bests = carry[1]
    recs = jax.tree.map(lambda *a: np.concatenate(a, axis=0), *parts)
    out = {}
    for c, (bx, bf), rec in zip(cells, bests, recs):
        rec = jax.tree.map(np.asarray, rec)
        r = dict(best=rec["best"].T, iteration_best=rec["iteration_best"].T, mean=rec["mean"].T,
                 evaluations=np.cumsum(rec["evals"][:, 0]), invalid=rec["invalid"].sum(0),
                 best_x=np.asarray(sp.expand(bx)), best_f=np.asarray(bf))
        if c.keep_all:
            r["all_x"] = np.asarray(sp.expand(jnp.asarray(np.swapaxes(rec["all_x"], 0, 1))))
            r["all_f"] = np.swapaxes(rec["all_f"], 0, 1)
        out[c.name] = r
    out["_iterations"] = done
    return out


def study_cell_name(size: int, topology: str) -> str:
    return f"{topology}-{size}"


def optimise_cells(b: Budget) -> tuple[Cell, ...]:
    """The cells of the optimise part: the 2 x 2 study (forward, noise-free, paired seeds) and the directions
    (under ``b.noise_deg``)."""
    study = tuple(Cell(study_cell_name(s, t), s, t, 0.0, b.study_seeds) for s, t in STUDY_CELLS) if b.study_seeds else ()
    dirs = tuple(Cell(f"dir{d:g}", 12, "full", float(d), b.seeds, b.noise_deg, keep_all=True) for d in b.directions)
    return study + dirs


def optimise_part(b: Budget, key, device: str, log: Callable[[str], None] = print) -> dict:
    """The 2 x 2 study and the directions in one compiled call; flat record for the runs file. The study runs
    ``b.study_iterations``, the directions ``b.iterations``: when they differ, two calls."""
    cells = optimise_cells(b)
    study_keys = jax.random.split(jax.random.fold_in(key, 1), max(b.study_seeds, 1))
    seed_keys = {c.name: study_keys for c in cells if not c.name.startswith("dir")}
    t0 = time.perf_counter()
    kw = dict(duration=b.duration, backend=b.backend, key=key, chunk=b.chunk, time_budget_s=b.time_budget_s, log=log)
    if b.study_iterations == b.iterations:
        res = fused_run(cells, iterations=b.iterations, seed_keys=seed_keys, **kw)
        done = {"study": res["_iterations"], "dirs": res["_iterations"]}
    else:
        st = [c for c in cells if not c.name.startswith("dir")]
        dr = [c for c in cells if c.name.startswith("dir")]
        res = fused_run(dr, iterations=b.iterations, **kw)
        done = {"dirs": res["_iterations"], "study": 0}
        if st:
            res.update(fused_run(st, iterations=b.study_iterations, seed_keys=seed_keys, **kw))
            done["study"] = res["_iterations"]
    res.pop("_iterations")
    wall = time.perf_counter() - t0
    rec = {}
    for name, r in res.items():
        tag = name if name.startswith("dir") else f"study_{name}"
        rec.update({f"{tag}_{k}": v for k, v in r.items()})
    rec.update(study_cells=np.array([study_cell_name(s, t) for s, t in STUDY_CELLS] if b.study_seeds else []),
               fitness_rule=np.array(FITNESS_RULE),
               optimise_wall_s=np.float64(wall), optimise_device=np.array(device),
               study_seeds=np.int64(b.study_seeds), study_iterations=np.int64(done["study"]),
               seeds=np.int64(b.seeds), iterations=np.int64(done["dirs"]),
               planned_iterations=np.int64(b.iterations), planned_study_iterations=np.int64(b.study_iterations), duration=np.float64(b.duration),
               noise_deg=np.float64(b.noise_deg), directions=np.array(b.directions, np.float64),
               margins=np.array([MARGIN_MM[float(d)] for d in b.directions], np.float64))
    log(f"optimise: {len(cells)} cells in one compiled call in {wall:.1f} s on {device}; "
        + ", ".join(f"{n} best {float(np.max(r['best_f'])):.0f}" for n, r in res.items()))
    return rec


# --- robust bests: each run's top candidates re-walked (issue 40) ---------------------------------------------

def run_margin(runs: dict, direction: float) -> float:
    """The step margin the stored runs optimised ``direction`` with (runs before it was stored: :data:`MARGIN_MM`)."""
    if "margins" in runs and "directions" in runs:
        for d, m in zip(np.asarray(runs["directions"]), np.asarray(runs["margins"])):
            if float(d) == float(direction):
                return float(m)
    return float(MARGIN_MM[float(direction)])


def top_candidates(all_x: np.ndarray, all_f: np.ndarray, k: int) -> tuple[np.ndarray, np.ndarray]:
    """Per run the ``k`` evaluations with the highest (noisy) fitness: ``(seeds, k, 22)`` sets and ``(seeds, k)``
    fitness, best first. ``all_x`` (seeds, iterations, n, 22), ``all_f`` (seeds, iterations, n)."""
    x = np.asarray(all_x).reshape(all_x.shape[0], -1, all_x.shape[-1])
    f = np.asarray(all_f).reshape(all_f.shape[0], -1)
    if not 1 <= k <= f.shape[1]:
        raise ValueError(f"top_candidates: k = {k} must lie in 1 ... {f.shape[1]} (evaluations per run)")
    order = np.argsort(-f, axis=1, kind="stable")[:, :k]
    return np.take_along_axis(x, order[:, :, None], 1), np.take_along_axis(f, order, 1)


def select_part(b: Budget, runs: dict, key, device: str, log: Callable[[str], None] = print) -> dict:
    """Each direction's runs: the ``b.top_candidates`` best noisy evaluations of every seed re-walked
    ``b.select_walks`` times under ``b.noise_deg`` (one batched rollout, key ``fold_in(key, 5)``); the seed's
    robust best is the candidate with the highest mean (not the single noisy maximum, which is the luckiest walk).
    Records per direction ``sel<d>_x`` (seeds, k, 22), ``sel<d>_f`` their optimisation fitness, ``sel<d>_walks``
    (seeds, k, walks), and ``dir<d>_robust_x`` (seeds, 22), ``dir<d>_robust_f`` (its optimisation fitness),
    ``dir<d>_robust_mean`` (seeds,)."""
    dirs = [d for d in DIRECTIONS if f"dir{d:g}_all_x" in runs]  # (stored_directions is defined below main)
    cand = {d: top_candidates(runs[f"dir{d:g}_all_x"], runs[f"dir{d:g}_all_f"], b.top_candidates) for d in dirs}
    walks = np.concatenate([np.repeat(np.asarray(walk_vector(cand[d][0].reshape(-1, 22), d, run_margin(runs, d))),
                                      b.select_walks, 0) for d in dirs])
    simulator = walk_simulator(robots.load("kondo_khr1"), float(runs["duration"]), b.backend)
    t0 = time.perf_counter()
    f = np.asarray(jax.jit(lambda k, w: walk_evaluate(simulator, k, w, b.noise_deg))(jax.random.fold_in(key, 5),
                                                                                     jnp.asarray(walks)))
    wall = time.perf_counter() - t0
    f = np.where(np.isfinite(f), f, 0.0)
    rec, start = {}, 0
    for d in dirs:
        x, fo = cand[d]
        n = x.shape[0] * x.shape[1] * b.select_walks
        fw = f[start:start + n].reshape(x.shape[0], x.shape[1], b.select_walks)
        start += n
        pick = np.argmax(fw.mean(2), axis=1)
        rec.update({f"sel{d:g}_x": x, f"sel{d:g}_f": fo, f"sel{d:g}_walks": fw,
                    f"dir{d:g}_robust_x": x[np.arange(len(x)), pick], f"dir{d:g}_robust_f": fo[np.arange(len(x)), pick],
                    f"dir{d:g}_robust_mean": fw.mean(2)[np.arange(len(x)), pick]})
    rec.update(select_wall_s=np.float64(wall), select_device=np.array(device), select_walks=np.int64(b.select_walks),
               select_top=np.int64(b.top_candidates))
    log(f"select: {len(walks)} walks in one batch in {wall:.1f} s on {device}")
    return rec


def seed_bests(runs: dict, direction: float) -> tuple[np.ndarray, np.ndarray, str]:
    """``(sets (seeds, 22), their optimisation fitness (seeds,), how chosen)``: each seed's robust best where the
    select part ran, else its single noisy maximum (runs before issue 40)."""
    if f"dir{direction:g}_robust_x" in runs:
        return runs[f"dir{direction:g}_robust_x"], runs[f"dir{direction:g}_robust_f"], "robust"
    return runs[f"dir{direction:g}_best_x"], runs[f"dir{direction:g}_best_f"], "noisy maximum"


def reported_best(runs: dict, direction: float) -> np.ndarray:
    """(22,) the direction's reported best: the seed whose robust best has the highest mean of its re-walks (issue
    40), or, for runs without the select part, the single noisy maximum over all seeds."""
    if f"dir{direction:g}_robust_x" in runs:
        return runs[f"dir{direction:g}_robust_x"][int(np.argmax(runs[f"dir{direction:g}_robust_mean"]))]
    return runs[f"dir{direction:g}_best_x"][int(np.argmax(runs[f"dir{direction:g}_best_f"]))]


def reported_best_fitness(runs: dict, direction: float) -> float:
    """The optimisation fitness (one noisy walk, as the paper's Table II) of :func:`reported_best`."""
    if f"dir{direction:g}_robust_x" in runs:
        return float(runs[f"dir{direction:g}_robust_f"][int(np.argmax(runs[f"dir{direction:g}_robust_mean"]))])
    return float(np.max(runs[f"dir{direction:g}_best_f"]))


# --- the evaluation batch ----------------------------------------------------------------------------

def margin_at(direction_deg: float) -> float:
    """The step margin of any direction: :data:`MARGIN_MM` mirrored to the eight main directions (45 <- -45,
    -90 <- 90, 135 <- -135) and interpolated linearly in angle, as :class:`.gait.OmniWalk` does the sets."""
    main = [0.0, 45.0, 90.0, 135.0, 180.0, 225.0, 270.0, 315.0]
    mirror = {0.0: 0.0, 45.0: -45.0, 90.0: 90.0, 135.0: -135.0, 180.0: 180.0, 225.0: -135.0, 270.0: 90.0, 315.0: -45.0}
    a = float(direction_deg) % 360.0
    i = int(a // 45.0) % 8
    w = (a - 45.0 * i) / 45.0
    return (1 - w) * MARGIN_MM[mirror[main[i]]] + w * MARGIN_MM[mirror[main[(i + 1) % 8]]]


def nearest_axis(direction_deg: float) -> float:
    """The nearest of 0, 90, 180, -90 deg (the directly optimised axes; a tie goes to either)."""
    return float(90.0 * round(float(direction_deg) / 90.0))


def perturb(key, best_full: np.ndarray, n: int, frac: float) -> np.ndarray:
    """(n, 22) copies of a set with every free parameter moved by N(0, frac x its range), clipped to Table I."""
    sp = space()
    lo, hi = np.asarray(sp.full_lower), np.asarray(sp.full_upper)
    free = hi > lo
    eps = np.asarray(jax.random.normal(key, (n, lo.shape[0]))) * frac * (hi - lo)
    return np.clip(np.asarray(best_full)[None] + np.where(free, eps, 0.0), lo, hi).astype(np.float32)


def evaluation_plan(b: Budget, runs: dict, key) -> tuple[np.ndarray, np.ndarray, dict]:
    """The walks of the evaluate part: ``(walks (N, 24), noise (N,), {group name: slice})``.

    Groups: ``rerun_<d>`` (b.reruns walks of direction d's overall best under ``b.noise_deg``); ``alone_<d>`` (the
    same set, noise-free, once); ``noise_<set>_<level>`` (Table II ``tab0``/``tab90`` and our ``best<d>`` at each of
    ``b.noise_levels``, b.reruns walks each); ``perturb_<d>`` (b.perturbations perturbed copies, noise-free);
    ``omni_<a>`` (b.reruns walks of the interpolated set at intermediate direction a under the noise) and
    ``omninear_<a>`` (the nearest main direction's set walked at a, same noise)."""
    groups, walks, noise = {}, [], []

    def add(name, w, sd):
        w = np.asarray(w, np.float32).reshape(-1, 24)
        groups[name] = slice(sum(len(x) for x in walks), sum(len(x) for x in walks) + len(w))
        walks.append(w)
        noise.append(np.full(len(w), sd, np.float32))

    best = {d: reported_best(runs, d) for d in b.directions}
    for d, x in best.items():
        m = run_margin(runs, d)
        add(f"rerun_{d:g}", np.repeat(np.asarray(walk_vector(x, d, m))[None], b.reruns, 0), b.noise_deg)
        add(f"alone_{d:g}", walk_vector(x, d, m), 0.0)
        if f"dir{d:g}_robust_x" in runs:  # Table III per seed: each seed's robust best, re-run and noise-free
            xs = runs[f"dir{d:g}_robust_x"]
            add(f"seedrerun_{d:g}", np.repeat(np.asarray(walk_vector(xs, d, m)), b.reruns, 0), b.noise_deg)
            add(f"seedalone_{d:g}", walk_vector(xs, d, m), 0.0)
    sets = {"tab0": (table2(0), 0.0), "tab90": (table2(90), 90.0)}
    sets.update({f"best{d:g}": (x, d) for d, x in best.items()})
    for name, (x, d) in sets.items():
        if name.startswith("tab") and d not in MARGIN_MM:
            continue
        m = run_margin(runs, d)
        for lv in b.noise_levels:
            add(f"noise_{name}_{lv:g}", np.repeat(np.asarray(walk_vector(x, d, m))[None], b.reruns, 0), lv)
    for i, (d, x) in enumerate(best.items()):
        if b.perturbations:
            add(f"perturb_{d:g}", walk_vector(perturb(jax.random.fold_in(key, 500 + i), x, b.perturbations,
                                                      b.perturb_frac), d, run_margin(runs, d)), 0.0)
    if set(DIRECTIONS) <= set(best):
        omni = gait.OmniWalk(best)
        for a in b.omni_directions:
            m = margin_at(a)
            add(f"omni_{a:g}", np.repeat(np.asarray(walk_vector(omni.params_at(a), a, m))[None], b.reruns, 0),
                b.noise_deg)
            near = omni.params_at(nearest_axis(a))
            add(f"omninear_{a:g}", np.repeat(np.asarray(walk_vector(near, a, m))[None], b.reruns, 0), b.noise_deg)
    return np.concatenate(walks), np.concatenate(noise), groups


EVAL_CHUNK = 1024
"""Walks per rollout of the evaluation batch: 2935 walks of 20 s in one native rollout took over 11 GB and were
killed on a 23 GB machine (issue 40); the chunks walk the same numbers as one batch."""


def evaluate_in_chunks(simulator, key, walks, noise_deg, chunk: int = EVAL_CHUNK) -> np.ndarray:
    """:func:`.experiment.walk_evaluate` of ``walks`` (N, 24) in rollouts of at most ``chunk`` walks, with the servo
    offsets of the whole batch drawn at once from ``key`` (so the numbers are those of one batch: a native walk does
    not depend on its batch)."""
    walks = jnp.asarray(walks, jnp.float32)
    noise = jnp.broadcast_to(jnp.asarray(noise_deg, jnp.float32), walks.shape[:1])
    offsets = servo_offsets(key, simulator.robot, noise)

    @jax.jit
    def part(w, off):
        s = simulator.rollout(w, variants={"ctrl_offset": off})
        return jnp.where(s.unstable, jnp.nan, walk_fitness(simulator, s, w))

    return np.concatenate([np.asarray(part(walks[i:i + chunk], offsets[i:i + chunk]))
                           for i in range(0, walks.shape[0], chunk)])


def evaluate_part(b: Budget, runs: dict, key, device: str, log: Callable[[str], None] = print) -> dict:
    """Every re-evaluation (:func:`evaluation_plan`) as one batch, walked in chunks (:func:`evaluate_in_chunks`),
    key ``fold_in(key, 3)``."""
    walks, noise, groups = evaluation_plan(b, runs, jax.random.fold_in(key, 4))
    simulator = walk_simulator(robots.load("kondo_khr1"), b.duration, b.backend)
    t0 = time.perf_counter()
    f = evaluate_in_chunks(simulator, jax.random.fold_in(key, 3), walks, noise)
    wall = time.perf_counter() - t0
    f = np.where(np.isfinite(f), f, 0.0)
    rec = {f"eval_{name}": f[s] for name, s in groups.items()}
    for name in [g for g in rec if g.startswith("eval_seedrerun_")]:
        rec[name] = rec[name].reshape(-1, b.reruns)  # (seeds, reruns)
    rec.update({f"evalx_{name}": walks[s] for name, s in groups.items() if name.startswith("perturb_")})
    rec.update(eval_wall_s=np.float64(wall), eval_device=np.array(device), eval_walks=np.int64(len(walks)),
               eval_backend=np.array(simulator.resolved_backend),
               eval_curve_levels=np.array(b.noise_levels, np.float64), eval_reruns=np.int64(b.reruns),
               eval_perturb_frac=np.float64(b.perturb_frac), eval_omni=np.array(b.omni_directions, np.float64))
    log(f"evaluate: {len(walks)} walks in one batch in {wall:.1f} s on {device}")
    return rec


def run_budget(b: Budget, out, *, key=None, log: Callable[[str], None] = print, name: str = "") -> dict:
    """Simulate ``b.parts`` and merge each into the runs file ``out``; returns the whole record. ``name``: the
    budget's name in :data:`BUDGETS` (stored as ``budget``)."""
    key = jax.random.PRNGKey(KEY_SEED) if key is None else key
    device = device_description()
    if "optimise" in b.parts:
        save_runs(out, {**optimise_part(b, key, device, log), "budget": np.array(name)})
    if "select" in b.parts:
        save_runs(out, select_part(b, load_runs(out), key, device, log))
    if "evaluate" in b.parts:
        save_runs(out, evaluate_part(b, load_runs(out), key, device, log))
    return load_runs(out)


def main(argv=None):
    ap = argparse.ArgumentParser(prog="python -m mjxgait.papers.niehaus2007.study",
                                 description="niehaus2007 studies: simulate a budget into a runs file")
    sub = ap.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("run", help="simulate the budget's parts into --out")
    r.add_argument("--budget", default="paper", choices=sorted(BUDGETS))
    r.add_argument("--out", required=True)
    r.add_argument("--parts", default=None, help="comma-separated subset of " + ",".join(PARTS))
    r.add_argument("--iterations", type=int, default=None, help="override both iteration counts (label the result)")
    r.add_argument("--backend", default=None)
    r.add_argument("--time-budget", type=float, default=None,
                   help="stop the optimisation after the chunk that would overrun this many seconds (labelled)")
    args = ap.parse_args(argv)
    b = budget(args.budget)
    if args.parts:
        b = dataclasses.replace(b, parts=tuple(args.parts.split(",")))
    if args.iterations:
        b = dataclasses.replace(b, iterations=args.iterations, study_iterations=args.iterations)
    if args.backend:
        b = dataclasses.replace(b, backend=args.backend)
    if args.time_budget:
        b = dataclasses.replace(b, time_budget_s=args.time_budget)
    run_budget(b, args.out, name=args.budget)


if __name__ == "__main__":
    main()


# --- analysis: small functions over the stored record ------------------------------------------------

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
        lines.append(f"optimise: one compiled call on {runs['optimise_device']} in {float(runs['optimise_wall_s']):.0f} s; "
                     f"{float(runs['duration']):g} s walks")
        lines.append(f"  2 x 2 study: {int(runs['study_seeds'])} seeds per cell x {sit} iterations{short(sit, splanned)}, "
                     f"forward, noise-free")
        lines.append(f"  directions {[float(d) for d in runs['directions']]}: {int(runs['seeds'])} seeds x {it} iterations"
                     f"{short(it, planned)}, one walk per evaluation with servo noise {float(runs['noise_deg']):g} deg, "
                     f"margins {runs['margins'].tolist()} mm per level")
    if "eval_device" in runs:
        lines.append(f"evaluate: {int(runs['eval_walks'])} walks in one batch on {runs['eval_device']} in "
                     f"{float(runs['eval_wall_s']):.0f} s; {int(runs['eval_reruns'])} re-runs per set")
    return lines


# --- claim 1: the 2 x 2 study --------------------------------------------------------------------------

def study_curves(runs: dict) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """sec. VI-A: ``{cell: (best-ever (seeds, iterations) cm, evaluations (iterations,))}`` ({} if not stored)."""
    if "study_cells" not in runs or len(runs["study_cells"]) == 0:
        return {}
    return {str(c): (runs[f"study_{c}_best"], runs[f"study_{c}_evaluations"]) for c in runs["study_cells"]}


def best_at(best: np.ndarray, evaluations: np.ndarray, budget: int) -> np.ndarray:
    """(seeds,) best-ever fitness after at most ``budget`` evaluations (NaN where the first iteration exceeds it)."""
    within = np.asarray(evaluations) <= budget
    if not within.any():
        return np.full(best.shape[0], np.nan)
    return best[:, int(np.nonzero(within)[0][-1])]


def detectable_effect(n: int, alpha: float = 0.05, power: float = 0.8) -> float:
    """The standardised difference (Cohen's d) a two-sided two-sample test with ``n`` per group detects with
    ``power`` at level ``alpha``: ``(z_{1-alpha/2} + z_power) sqrt(2 / n)``, divided by ``sqrt(3 / pi)`` for the
    Mann-Whitney test's asymptotic relative efficiency (0.955) against the t test."""
    from scipy.stats import norm
    return float((norm.ppf(1 - alpha / 2) + norm.ppf(power)) * math.sqrt(2.0 / n) / math.sqrt(3.0 / math.pi))


def power_line(n: int) -> str:
    """The power statement of the 2 x 2 study (the paper gives no spread: Fig. 8 shows one curve per cell)."""
    if n < 2:
        n = BUDGETS["paper"].study_seeds
        return (f"the 2 x 2 study is not stored; at the paper budget's {n} seeds per cell: " + power_line(n))
    return (f"power: {n} seeds per cell detect a difference of d = {detectable_effect(n):.2f} sd between two cells "
            f"with probability 0.8 (two-sided Mann-Whitney, alpha 0.05); a one-sd difference needs "
            f"{int(math.ceil(2 * (2.8 / 1.0) ** 2 / (3 / math.pi)))} per cell")


def claim1(runs: dict) -> dict:
    """sec. VI-A ("full-12 converges after about 200 evaluations and performs at least as good as the other
    combinations"): at equal evaluations (200 and full-12's last), full-12 against every other cell, one-sided
    Mann-Whitney p that the other cell is better; full-12's convergence = median at 200 / median at its last."""
    from scipy.stats import mannwhitneyu
    cur = study_curves(runs)
    if "full-12" not in cur:
        return {}
    b12, e12 = cur["full-12"]
    e_last = int(e12[-1])
    out = {"seeds": b12.shape[0], "evals_last": e_last, "cells": {}}
    ref200, ref_last = best_at(b12, e12, 200), best_at(b12, e12, e_last)
    out["median200"], out["median_last"] = float(np.median(ref200)), float(np.median(ref_last))
    # convergence by 200 evaluations is judged only when full-12 ran past 200 (a shortened run may not have)
    out["converged"] = out["median200"] / max(out["median_last"], 1e-9) if e_last > 200 else float("nan")
    for name, (b, e) in cur.items():
        if name == "full-12":
            continue
        row = {}
        for tag, budget_, ref in (("200", 200, ref200), ("last", e_last, ref_last)):
            other = best_at(b, e, budget_)
            p = float(mannwhitneyu(other, ref, alternative="greater").pvalue) if b.shape[0] > 1 else float("nan")
            row[tag] = dict(median=float(np.median(other)), p_other_better=p)
        row["final_median"] = float(np.median(b[:, -1]))
        row["final_evals"] = int(e[-1])
        out["cells"][name] = row
    return out


def claim1_verdict(c: dict) -> str:
    if not c:
        return "- **Claim 1 (full-12 at least as good, converges in ~200 evaluations)**: not run."
    better = {k: v["last"]["p_other_better"] for k, v in c["cells"].items() if v["last"]["p_other_better"] < 0.05}
    stat = (f"median best at {c['evals_last']} evaluations: full-12 {c['median_last']:.0f} cm vs "
            + ", ".join(f"{k} {v['last']['median']:.0f} (p={v['last']['p_other_better']:.2f})" for k, v in c["cells"].items())
            + f"; at 200: full-12 {c['median200']:.0f} vs "
            + ", ".join(f"{k} {v['200']['median']:.0f} (p={v['200']['p_other_better']:.2f})" for k, v in c["cells"].items())
            + f"; full-12 has {100 * c['converged']:.0f} % of its final median at 200 evaluations "
            f"({c['seeds']} seeds per cell; one-sided Mann-Whitney p that the other cell is better)")
    if c["seeds"] < 30:
        verdict = "inconclusive (fewer than 30 seeds per cell)"
    elif not np.isfinite(c["converged"]):
        verdict = (f"inconclusive (full-12 ended at {c['evals_last']} evaluations: convergence by 200 not testable; "
                   + ("no cell better at equal evaluations)" if not better else ", ".join(better) + " better)"))
    elif better:
        verdict = "not reproduced: " + ", ".join(better) + " better than full-12 at equal evaluations"
    elif c["converged"] >= 0.9:
        verdict = "holds (no cell better at equal evaluations; converged by 200)"
    else:
        verdict = "partly (no cell better at equal evaluations, but not converged by 200)"
    return f"- **Claim 1 (full-12 at least as good, converges in ~200 evaluations)**: {verdict} — {stat}."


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


CLAIM3_BAND = (0.8, 1.0)
"""Claim 3's accepted band of mean / best (fixed with issue 23, before the robust bests were run)."""
CLAIM3 = Claim("3", "the best sets re-run 30 times on the robot average about 10 % under their best (Table III / "
               "Table II: mean / best 0.93 at 0 and 90 deg)",
               "per seed: mean of 30 noisy re-runs of its robust best / that set's optimisation fitness, minus the "
               "band's centre 0.9; one sample over the seeds", test="equivalence", alternative="two-sided",
               margin=0.1)
"""Claim 3 per seed (issue 40): equivalent (TOST) to the accepted band :data:`CLAIM3_BAND` (0.9 +- 0.1)."""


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


def summary(runs: dict, speed: dict | None = None) -> str:
    """Every verdict the stored runs allow, as Markdown."""
    v = [claim1_verdict(claim1(runs))]
    if "dir0_best" in runs:
        v.append(claim2_verdict(runs, speed))
    v.append(claim3_verdict(runs))
    v.append(claim4_verdict(runs))
    v.append(directions_verdict(runs))
    v.append(robustness_verdict(robustness(runs), float(runs.get("eval_perturb_frac", 0.0))))
    v.append(omni_verdict(omni(runs)))
    return "### Summary\n" + "\n".join(v)


# --- tables and figures for the notebook -----------------------------------------------------------------

def claim1_markdown(c: dict) -> str:
    """The 2 x 2 study at equal evaluations (200 and full-12's last), medians and one-sided p."""
    if not c:
        return ""
    rows = [f"| cell | median at 200 | p (better than full-12) | median at {c['evals_last']} | p | final median (evaluations) |",
            "|---|---|---|---|---|---|",
            f"| full-12 | {c['median200']:.1f} | | {c['median_last']:.1f} | | {c['median_last']:.1f} ({c['evals_last']}) |"]
    for k, v in c["cells"].items():
        rows.append(f"| {k} | {v['200']['median']:.1f} | {v['200']['p_other_better']:.2f} | {v['last']['median']:.1f} | "
                    f"{v['last']['p_other_better']:.2f} | {v['final_median']:.1f} ({v['final_evals']}) |")
    return "\n".join(rows)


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


def figure8(runs: dict):
    """Fig. 8. Left: the 2 x 2 study, median best-ever against evaluations with the interquartile band; right: the
    forward runs, every seed's best of iteration (thin), the median best-ever and the median swarm mean."""
    import matplotlib.pyplot as plt
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 3.8))
    for name, (b, e) in study_curves(runs).items():
        a1.plot(e, np.median(b, axis=0), label=name)
        a1.fill_between(e, np.percentile(b, 25, axis=0), np.percentile(b, 75, axis=0), alpha=0.15)
    a1.axvline(200, color="0.5", ls=":", lw=0.8)
    a1.set_xlabel("evaluations")
    a1.set_ylabel("best distance (cm)")
    a1.grid(alpha=0.3)
    if study_curves(runs):
        a1.legend()
        a1.set_title(f"sec. VI-A study, {int(runs['study_seeds'])} seeds per cell, 20 s walks")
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
