"""Where a PSO iteration's time goes: mjxgait's PSO beside evosax's on the same work.

    python scripts/bench_pso_overhead.py [--seeds 1000] [--dim 30] [--swarm 20] [--iterations 300] [--out DIR]

Every row runs ``seeds`` independent swarms on the negated Rastrigin function (dim, swarm) for
``iterations`` iterations as one jitted, vmapped ``lax.scan`` and reports the warm wall time per
seed (ms) and per iteration (us):

* ``mg.run_seeds``          — the whole loop: best-ever records, evaluation counts, History with
                               the swarm mean and best-half mean (pairwise ranks) every iteration;
* ``mg.run_seeds, best half by sort`` — the same with the best half found by a sort (before);
* ``mg.run_seeds, no best half`` — the same with the best-half mean dropped (metrics = mean only);
* ``ask/tell only``          — our PSO's ``ask`` and ``tell`` in a bare scan (no loop records);
* ``ask/tell, r per particle`` — the same with evosax's rule for the random coefficients: one
                               r1 and one r2 per particle, shared by its D dimensions (ours, as
                               standard PSO and SPSO, draws them per dimension: 2 N D uniforms
                               per iteration instead of 2 N), i.e. at evosax's semantics;
* ``mg.run_seeds, r per particle`` — the whole loop at evosax's rule for the coefficients;
* ``evosax PSO``             — evosax's PSO (``evosax.algorithms.PSO``) in the same bare scan,
                               told ``-fitness`` (it minimises); it neither clips to the bounds
                               nor limits velocities, which ours does every iteration.

Writes DIR/bench_pso.json (default results/bench) with the device named.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import pathlib
import time
from unittest import mock

import jax
import jax.numpy as jnp
import numpy as np

import mjxgait as mg
from mjxgait.optim import base


def _time(fn, *args, repeats=3):
    jax.block_until_ready(fn(*args))
    best = np.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        jax.block_until_ready(fn(*args))
        best = min(best, time.perf_counter() - t0)
    return best


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--seeds", type=int, default=1000)
    ap.add_argument("--dim", type=int, default=30)
    ap.add_argument("--swarm", type=int, default=20)
    ap.add_argument("--iterations", type=int, default=300)
    ap.add_argument("--out", type=pathlib.Path, default=pathlib.Path("results/bench"))
    a = ap.parse_args(argv)
    problem = mg.benchmarks.rastrigin(a.dim)
    opt = mg.optim.PSO(swarm_size=a.swarm, inertia=0.7213, c1=1.1931, c2=1.1931, topology="full", vmax_fraction=None)
    keys = jax.random.split(jax.random.PRNGKey(0), a.seeds)
    rows = {}

    rows["mg.run_seeds"] = _time(lambda: mg.run_seeds(problem, opt, seeds=keys, iterations=a.iterations).best_f)

    def mean_only(fitness, mask=None):
        ok = jnp.isfinite(fitness) if mask is None else mask & jnp.isfinite(fitness)
        m = jnp.sum(jnp.where(ok, fitness, 0.0)) / jnp.maximum(jnp.sum(ok), 1)
        return base.PopulationMetrics(mean=m, best_half_mean=m)

    fresh = iter(1.0 - 1e-7 * np.arange(1, 10))  # another optimizer object per row: compiled afresh
    again = lambda: dataclasses.replace(opt, vmax_fraction=float(next(fresh)))
    with mock.patch.object(base, "_PAIRWISE_RANK_MAX", 0):
        opt_sorted = again()
        rows["mg.run_seeds, best half by sort"] = _time(lambda: mg.run_seeds(problem, opt_sorted, seeds=keys,
                                                                              iterations=a.iterations).best_f)
    with mock.patch.object(base, "population_metrics", mean_only):
        opt2 = again()
        rows["mg.run_seeds, no best half"] = _time(lambda: mg.run_seeds(problem, opt2, seeds=keys,
                                                                         iterations=a.iterations).best_f)

    f = problem.evaluate
    b = problem.space.bounds()
    params = opt.default_params

    def make_ours():  # a new function object per row: jit's trace cache is keyed on it
        def ours(keys):
            def one(key):
                state = opt.init(key, problem.space, params)

                def step(state, k):
                    k1, k2, k3 = jax.random.split(k, 3)
                    ask, s = opt.ask(k1, state, params)
                    s, _ = opt.tell(k3, s, ask, f(k2, ask.x), params)
                    return s, None

                state, _ = jax.lax.scan(step, state, jax.random.split(key, a.iterations))
                return jnp.max(state.pbest_f)
            return jax.vmap(one)(keys)
        return ours

    rows["ask/tell only"] = _time(jax.jit(make_ours()), keys)
    uniform = jax.random.uniform

    def per_particle(key, shape=(), dtype=jnp.float32, *args, **kw):  # (2, n, d) -> (2, n, 1), broadcast
        if len(shape) == 3:
            return jnp.broadcast_to(uniform(key, shape[:2] + (1,), dtype, *args, **kw), shape)
        return uniform(key, shape, dtype, *args, **kw)

    with mock.patch.object(jax.random, "uniform", per_particle):  # only while this row is traced
        shared_r = jax.jit(make_ours()).lower(keys).compile()
    rows["ask/tell, r per particle"] = _time(shared_r, keys)
    opt3 = again()
    with mock.patch.object(jax.random, "uniform", per_particle):
        rows["mg.run_seeds, r per particle"] = _time(lambda: mg.run_seeds(problem, opt3, seeds=keys,
                                                                            iterations=a.iterations).best_f)
    try:
        from evosax.algorithms import PSO as EPSO

        es = EPSO(population_size=a.swarm, solution=jnp.zeros(a.dim))
        ep = es.default_params

        @jax.jit
        def theirs(keys):
            def one(key):
                k0, k1, k2 = jax.random.split(key, 3)
                x0 = jax.random.uniform(k1, (a.swarm, a.dim), minval=b.lower, maxval=b.upper)
                state = es.init(k0, x0, -f(k2, x0), ep)  # evosax evaluates the first swarm in init

                def step(state, k):
                    k1, k2, k3 = jax.random.split(k, 3)
                    x, state = es.ask(k1, state, ep)
                    state, _ = es.tell(k3, x, -f(k2, x), state, ep)
                    return state, None

                state, _ = jax.lax.scan(step, state, jax.random.split(key, a.iterations))
                return state.best_fitness
            return jax.vmap(one)(keys)

        rows["evosax PSO"] = _time(theirs, keys)
    except ImportError:
        pass
    dev = jax.devices()[0]
    out = {"device": f"{dev.platform}: {dev.device_kind}", "seeds": a.seeds, "dim": a.dim, "swarm": a.swarm,
           "iterations": a.iterations,
           "rows": {k: {"wall_s": v, "ms_per_seed": 1e3 * v / a.seeds, "us_per_iteration": 1e6 * v / a.iterations}
                    for k, v in rows.items()}}
    a.out.mkdir(parents=True, exist_ok=True)
    (a.out / "bench_pso.json").write_text(json.dumps(out, indent=2))
    print(f"{out['device']}: {a.seeds} seeds, rastrigin-{a.dim}, swarm {a.swarm}, {a.iterations} iterations")
    for k, v in out["rows"].items():
        print(f"  {k:<24} {v['wall_s']:8.3f} s  {v['ms_per_seed']:8.4f} ms/seed  {v['us_per_iteration']:9.1f} us/iteration")


if __name__ == "__main__":
    main()
