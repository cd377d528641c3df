"""How much a candidate's score depends on where it sits in a batch (issue: GPU scores depend on
batch position).

    python scripts/batch_position.py [--experiment rong2009] [--candidates 64] [--copies 16]
                                     [--duration 5.0] [--out results/bench]

``candidates`` random gaits of the experiment, each simulated (a) alone, one candidate per call
(:meth:`mjxgait.experiments.Experiment.rescore_alone`), and (b) ``copies`` times inside one batch of
``candidates x copies`` rollouts, at ``copies`` different positions. Reports, in the fitness's unit,
the spread of one candidate's score over its batch positions (max - min) and its in-batch scores'
distance from the alone score: median and maximum over candidates. On a CPU both are typically 0
(bit-identical arithmetic at every position); GPU kernels may reduce in another order per batch
size. Writes DIR/batch_position.json.
"""

from __future__ import annotations

import argparse
import json
import pathlib


def measure(experiment: str, candidates: int, copies: int, duration: float) -> dict:
    import jax
    import jax.numpy as jnp
    import numpy as np

    from mjxgait import experiments

    exp = experiments.get(experiment, duration=duration)
    space = exp.problem.space
    x = space.sample(jax.random.PRNGKey(1), candidates)
    key = jax.random.PRNGKey(0)
    batch = jnp.tile(x, (copies, 1))  # copy c of candidate i at position c * candidates + i
    f_batch = np.asarray(jax.jit(lambda b: exp.problem.sanitized(key, b)[0])(batch)).reshape(copies, candidates)
    f_alone = exp.rescore_alone(x, key)
    spread = f_batch.max(axis=0) - f_batch.min(axis=0)
    off = np.abs(f_batch - f_alone[None]).max(axis=0)
    d = jax.devices()[0]
    return {"experiment": experiment, "unit": exp.fitness_unit, "candidates": candidates, "copies": copies,
            "duration": duration, "batch": candidates * copies, "backend": exp.simulator.resolved_backend,
            "spread_median": float(np.median(spread)), "spread_max": float(spread.max()),
            "alone_vs_batch_median": float(np.median(off)), "alone_vs_batch_max": float(off.max()),
            "candidates_moved_over_1_unit": int(np.sum(off > 1.0)),
            "device": d.device_kind if d.platform != "cpu" else "cpu"}


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--experiment", default="rong2009")
    p.add_argument("--candidates", type=int, default=64)
    p.add_argument("--copies", type=int, default=16)
    p.add_argument("--duration", type=float, default=5.0)
    p.add_argument("--out", type=pathlib.Path, default=pathlib.Path("results/bench"))
    a = p.parse_args(argv)
    row = measure(a.experiment, a.candidates, a.copies, a.duration)
    a.out.mkdir(parents=True, exist_ok=True)
    path = a.out / "batch_position.json"
    rows = json.loads(path.read_text()) if path.exists() else []
    rows.append(row)
    path.write_text(json.dumps(rows, indent=1))
    print(json.dumps(row))


if __name__ == "__main__":
    main()
