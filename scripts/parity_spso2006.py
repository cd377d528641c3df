"""SPSO-2006 parity with Clerc's reference results (niehaus2007 §III cites them).

D = 30, 30 000 evaluations, 50 seeds per function as one ``run_seeds`` call each; prints our mean
best error beside Clerc's published means. Ours is synchronous (the whole swarm moves, then all
bests update), Clerc's is asynchronous, so the means differ a little; they should land within
about +-30 % of his.

    python scripts/parity_spso2006.py [--seeds 50] [--dim 30] [--evals 30000] [--topology k_random]
"""

from __future__ import annotations

import argparse
import json
import time

import jax
import numpy as np

import mjxgait as mg
from mjxgait import cache

CLERC_MEANS = {"rastrigin": 48.35, "rosenbrock": 50.16, "griewank": 0.018, "ackley": 1.12}


def parity(seeds: int = 50, dim: int = 30, evals: int = 30_000, topology: str = "k_random") -> list[dict]:
    rows = []
    for name, reference in CLERC_MEANS.items():
        problem = mg.problems.benchmark(name, dim)
        opt = mg.optim.PSO.spso2006(topology=topology)
        n = opt.resolved_swarm_size(dim)
        iterations = evals // n
        t0 = time.perf_counter()
        result = mg.run_seeds(problem, opt, seeds=seeds, iterations=iterations, key=jax.random.PRNGKey(2006))
        wall = time.perf_counter() - t0
        err = -np.asarray(result.best_f)
        rows.append({
            "function": name, "ours_mean": float(err.mean()), "ours_sd": float(err.std()),
            "clerc_mean": reference, "ratio": float(err.mean() / reference), "seeds": seeds,
            "evaluations": int(np.asarray(result.evaluations)[0]), "wall_s": wall,
        })
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--seeds", type=int, default=50)
    ap.add_argument("--dim", type=int, default=30)
    ap.add_argument("--evals", type=int, default=30_000)
    ap.add_argument("--topology", default="k_random", choices=mg.optim.pso.TOPOLOGIES)
    ap.add_argument("--json", help="also write the rows to this file")
    args = ap.parse_args()
    cache.enable()
    rows = parity(args.seeds, args.dim, args.evals, args.topology)
    print(f"SPSO-2006 ({args.topology}), D={args.dim}, {args.evals} evaluations, {args.seeds} seeds, "
          f"device {jax.devices()[0].device_kind}")
    print(f"{'function':<12}{'ours mean':>12}{'ours sd':>10}{'Clerc':>10}{'ratio':>8}{'wall s':>8}")
    for r in rows:
        print(f"{r['function']:<12}{r['ours_mean']:>12.4g}{r['ours_sd']:>10.3g}{r['clerc_mean']:>10.4g}"
              f"{r['ratio']:>8.2f}{r['wall_s']:>8.1f}")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(rows, fh, indent=2)


if __name__ == "__main__":
    main()
