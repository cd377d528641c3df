"""The niehaus2007 study's ``after`` stage (:data:`.study.STUDY`): the directions' bests walked again, once
every arm of the study folder is complete (``mjxgait study niehaus2007`` runs it; :func:`run`).

* ``select`` (issue 40: robust bests): each run's top noisy evaluations re-walked under the noise; the run's
  best is the candidate with the highest mean, not the single noisy maximum (the luckiest walk);
* ``evaluate``: one batch of every re-evaluation: Table III (each direction's best re-run ``reruns`` times
  under the noise, as the paper did, and each seed's robust best likewise), the noise curve (the Table II sets
  and our bests at several noise levels), perturbations of each best (robustness), each best noise-free inside
  the batch, and the intermediate directions through :class:`.gait.OmniWalk` with the nearest main set as the
  baseline.

Both go into ``OUT/evaluation.npz`` (written once both ran; a study folder that has it is not walked again).
"""

from __future__ import annotations

import pathlib
import time
from typing import Callable

import jax
import jax.numpy as jnp
import numpy as np

from mjxgait import robots
from mjxgait.papers.niehaus2007 import gait
from mjxgait.papers.niehaus2007.records import EVALUATION, load_runs, margin_at, nearest_axis, reported_best, run_margin
from mjxgait.papers.niehaus2007.config import DIRECTIONS, MARGIN_MM
from mjxgait.papers.niehaus2007.experiment import (servo_offsets, space, table2, walk_evaluate, walk_fitness,
                                                   walk_simulator, walk_vector)
from mjxgait.study.runs_file import device, write_runs

def top_candidates(all_x: np.ndarray, all_f: np.ndarray, k: int) -> tuple[np.ndarray, np.ndarray]:
    """Per run the ``k`` evaluations with the highest (noisy) fitness: ``(seeds, k, 22)`` sets and ``(seeds, k)``
    fitness, best first. ``all_x`` (seeds, iterations, n, 22), ``all_f`` (seeds, iterations, n)."""
    x = np.asarray(all_x).reshape(all_x.shape[0], -1, all_x.shape[-1])
    f = np.asarray(all_f).reshape(all_f.shape[0], -1)
    if not 1 <= k <= f.shape[1]:
        raise ValueError(f"top_candidates: k = {k} must lie in 1 ... {f.shape[1]} (evaluations per run)")
    order = np.argsort(-f, axis=1, kind="stable")[:, :k]
    return np.take_along_axis(x, order[:, :, None], 1), np.take_along_axis(f, order, 1)


def select_part(b, runs: dict, key, device: str, backend: str = "auto",
                log: Callable[[str], None] = print) -> dict:
    """Each direction's runs: the ``b.top_candidates`` best noisy evaluations of every seed re-walked
    ``b.select_walks`` times under ``b.noise_deg`` (one batched rollout, key ``fold_in(key, 5)``); the seed's
    robust best is the candidate with the highest mean (not the single noisy maximum, which is the luckiest walk).
    Records per direction ``sel<d>_x`` (seeds, k, 22), ``sel<d>_f`` their optimisation fitness, ``sel<d>_walks``
    (seeds, k, walks), and ``dir<d>_robust_x`` (seeds, 22), ``dir<d>_robust_f`` (its optimisation fitness),
    ``dir<d>_robust_mean`` (seeds,)."""
    dirs = [d for d in DIRECTIONS if f"dir{d:g}_all_x" in runs]
    cand = {d: top_candidates(runs[f"dir{d:g}_all_x"], runs[f"dir{d:g}_all_f"], b.top_candidates) for d in dirs}
    walks = np.concatenate([np.repeat(np.asarray(walk_vector(cand[d][0].reshape(-1, 22), d, run_margin(runs, d))),
                                      b.select_walks, 0) for d in dirs])
    simulator = walk_simulator(robots.load("kondo_khr1"), float(runs["duration"]), backend)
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


def perturb(key, best_full: np.ndarray, n: int, frac: float) -> np.ndarray:
    """(n, 22) copies of a set with every free parameter moved by N(0, frac x its range), clipped to Table I."""
    sp = space()
    lo, hi = np.asarray(sp.full_lower), np.asarray(sp.full_upper)
    free = hi > lo
    eps = np.asarray(jax.random.normal(key, (n, lo.shape[0]))) * frac * (hi - lo)
    return np.clip(np.asarray(best_full)[None] + np.where(free, eps, 0.0), lo, hi).astype(np.float32)


def evaluation_plan(b, runs: dict, key) -> tuple[np.ndarray, np.ndarray, dict]:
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

    best = {float(d): reported_best(runs, float(d)) for d in runs["directions"]}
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


def evaluate_part(b, runs: dict, key, device: str, backend: str = "auto",
                  log: Callable[[str], None] = print) -> dict:
    """Every re-evaluation (:func:`evaluation_plan`) as one batch, walked in chunks (:func:`evaluate_in_chunks`),
    key ``fold_in(key, 3)``."""
    walks, noise, groups = evaluation_plan(b, runs, jax.random.fold_in(key, 4))
    simulator = walk_simulator(robots.load("kondo_khr1"), float(runs["duration"]), backend)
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
               eval_perturb_frac=np.float64(b.perturb_frac),
               eval_omni=np.array([a for a in b.omni_directions if f"omni_{a:g}" in groups], np.float64))
    log(f"evaluate: {len(walks)} walks in one batch in {wall:.1f} s on {device}")
    return rec


def run(b, out, *, key: int = 0, log: Callable[[str], None] = print) -> dict:
    """The ``after`` stage of the study folder ``out``: select, then evaluate, into ``out/evaluation.npz``
    (skipped when it exists, or when the folder has no direction arms); ``b`` a :class:`.study.Budget`, ``key`` the
    PRNG seed of the re-walks' noise. Returns the record."""
    path = pathlib.Path(out) / EVALUATION
    runs = load_runs(out, evaluation=None)
    if path.exists() or not len(runs["directions"]):
        return {}
    key, dev = jax.random.PRNGKey(key), device()
    backend = str(runs["backend"])
    rec = select_part(b, runs, key, dev, backend, log)
    rec.update(evaluate_part(b, {**runs, **rec}, key, dev, backend, log))
    write_runs(path, rec)
    log(f"evaluation: {path}")
    return rec
