"""How faithful are cheaper physics settings? Forward speeds of many gaits against a converged solver.

    python scripts/fidelity.py [--random 1024] [--duration 5] [--out DIR]

Gaits: ``--random`` rong2009 parameter vectors uniform in the ranges, plus every optimised gait
stored in ``notebooks/rong2009_runs.npz`` (the best gait of each seed of each arm). Each gait walks
``--duration`` s on the Aibo ERS-7 with the native MuJoCo backend (all CPU cores) under each
setting; the 5 s forward speed is compared with the ``reference`` setting (30 Newton iterations,
50 line-search iterations, tolerance 1e-10): Pearson correlation and mean |difference| over all
gaits, over the 64 fastest under the reference, and over the optimised gaits. Settings:

* ``shipped``  — the model as shipped (Newton 4 / line search 8, paw and torso contacts);
* ``fast``     — :func:`mjxgait.robots.with_fidelity` ``"fast"``: only the paws collide;
* ``cg4``      — the CG solver with 4 iterations (shipped otherwise);
* ``newton2``  — Newton 2 / line search 4, only the paws collide.

Writes DIR/fidelity.json (default results/fidelity) and prints the table.
"""

from __future__ import annotations

import argparse
import json
import pathlib
import time

import jax
import jax.numpy as jnp
import mujoco
import numpy as np

from mjxgait import fitness, robots, sim
from mjxgait.papers.rong2009 import gait
from mjxgait.papers import rong2009

ROOT = pathlib.Path(__file__).resolve().parent.parent


def setting(robot, name):
    if name in ("shipped", "fast", "reference"):
        return robots.with_fidelity(robot, name)
    if name == "cg4":
        return robots.with_edits(robot, robots.option_edit("cg4", solver=mujoco.mjtSolver.mjSOL_CG))
    return robots.with_edits(robots.with_fidelity(robot, "fast"), robots.option_edit("newton2", iterations=2, ls_iterations=4))


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--random", type=int, default=1024)
    ap.add_argument("--duration", type=float, default=5.0)
    ap.add_argument("--out", type=pathlib.Path, default=pathlib.Path("results/fidelity"))
    a = ap.parse_args(argv)
    base = robots.load("aibo_ers7")
    rand = np.asarray(jax.random.uniform(jax.random.PRNGKey(0), (a.random, 17), minval=gait.RONG2009_LOWER,
                                         maxval=gait.RONG2009_UPPER))
    with np.load(ROOT / "notebooks" / "rong2009_runs.npz") as z:
        opt = np.asarray(z["best_x"]).reshape(-1, 17)
    params = jnp.asarray(np.concatenate([rand, opt]), jnp.float32)
    speeds, walls = {}, {}
    for name in ("reference", "shipped", "fast", "cg4", "newton2"):
        r = setting(base, name)
        s = sim.Simulator(r, rong2009.controller(r), duration=a.duration, backend="native")
        t0 = time.perf_counter()
        speeds[name] = np.asarray(fitness.forward_speed(s.rollout(params)), np.float64)
        walls[name] = time.perf_counter() - t0
    ref = speeds["reference"]
    top = np.argsort(ref)[-64:]
    optimised = np.arange(a.random, params.shape[0])
    rows = {}
    for name, v in speeds.items():
        if name == "reference":
            continue
        row = {}
        for label, idx in (("all", np.arange(ref.shape[0])), ("top64", top), ("optimised", optimised)):
            row[f"corr_{label}"] = float(np.corrcoef(ref[idx], v[idx])[0, 1])
            row[f"mean_abs_diff_{label}_cm_s"] = float(np.mean(np.abs(ref[idx] - v[idx])))
        row["best_optimised_same"] = bool(np.argmax(v[optimised]) == np.argmax(ref[optimised]))
        row["native_wall_s"] = walls[name]
        rows[name] = row
    dev = f"{jax.devices()[0].platform}; native MuJoCo on {__import__('os').cpu_count()} CPU cores"
    out = {"device": dev, "gaits": int(params.shape[0]), "random": a.random, "optimised": int(opt.shape[0]),
           "duration_s": a.duration, "reference_wall_s": walls["reference"], "settings": rows}
    a.out.mkdir(parents=True, exist_ok=True)
    (a.out / "fidelity.json").write_text(json.dumps(out, indent=2))
    print(f"{out['gaits']} gaits ({a.random} random, {opt.shape[0]} optimised), {a.duration} s walks; {dev}")
    print(f"{'setting':<9} {'corr all':>8} {'top 64':>7} {'optim.':>7} {'|d| all':>8} {'|d| top':>8} {'|d| opt':>8}  best same")
    for name, r in rows.items():
        print(f"{name:<9} {r['corr_all']:8.4f} {r['corr_top64']:7.4f} {r['corr_optimised']:7.4f} "
              f"{r['mean_abs_diff_all_cm_s']:8.3f} {r['mean_abs_diff_top64_cm_s']:8.3f} "
              f"{r['mean_abs_diff_optimised_cm_s']:8.3f}  {r['best_optimised_same']}")


if __name__ == "__main__":
    main()
