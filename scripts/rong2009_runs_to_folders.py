"""Convert the rong2009 runs file of the earlier study code (``notebooks/rong2009_runs.npz``, 3 arms x 100
seeds x 60 iterations, made in one call of 168 s on one NVIDIA H100) into the study layer's folder:
one standard result folder per arm plus ``study.toml`` (``python scripts/rong2009_runs_to_folders.py
RUNS.npz OUT``). Every per-seed record is copied unchanged; the folders' provenance names the device
the runs were made on. Kept as the record of how ``notebooks/rong2009/`` was made."""

import pathlib
import sys
import tomllib

import chex
import jax
import jax.numpy as jnp
import numpy as np

from mjxgait import results
from mjxgait.loop import History, Result
from mjxgait.papers.rong2009 import study
from mjxgait.study import arms as arms_


@chex.dataclass(frozen=True)
class StoredMetrics:
    """The PSO metrics the runs file kept."""

    mean: jax.Array
    best_half_mean: jax.Array
    inertia: jax.Array


def main(src: str, out: str) -> None:
    with np.load(src) as z:
        r = {k: z[k] for k in z.files}
    budget = study.Budget(seeds=int(r["seeds"]), iterations=int(r["iterations"]), duration=float(r["duration"]))
    assert [str(a) for a in r["arms"]] == list(study.ARMS) and np.array_equal(r["knots"], study.knots())
    arms = study.arms(budget)
    out = pathlib.Path(out)
    out.mkdir(parents=True, exist_ok=False)
    meta = {"name": "rong2009", "budget": "paper", "device": str(r["device"]), "backend": str(r["backend"]),
            "converted_from": pathlib.Path(src).name}
    results.atomic_write(out / "study.toml", arms_.spec_toml(arms, meta))
    for p, arm in enumerate(arms):
        exp = arm.experiment()
        s = budget.seeds
        history = History(best=r["best"][p], iteration_best=r["iteration_best"][p], evaluations=r["evaluations"][p],
                          invalid=r["invalid"][p], done=np.zeros_like(r["best"][p], bool),
                          metrics=StoredMetrics(mean=r["mean"][p], best_half_mean=r["best_half_mean"][p],
                                                inertia=r["inertia"][p]))
        result = Result(history=history, best_x=jnp.asarray(r["best_x"][p]), best_f=jnp.asarray(r["best_f"][p]),
                        best_valid=jnp.isfinite(jnp.asarray(r["best_f"][p])),
                        evaluations=r["evaluations"][p][:, -1], state=None)
        folder = out / arm.name
        results.write_config(folder.mkdir() or folder, exp, seeds=s, key=study.KEY)
        cfg = tomllib.loads((folder / "config.toml").read_text())
        cfg["backend"] = str(r["backend"])
        cfg["provenance"]["device"] = str(r["device"])
        cfg["provenance"]["converted_from"] = pathlib.Path(src).name
        results.atomic_write(folder / "config.toml", results.to_toml(cfg))
        results.write(exp, result, folder, wall_s=float(r["wall_s"]), seeds=s, key=study.KEY, video=False)
        results.atomic_write(folder / "arm.toml", arms_.spec_toml([arm]))
        print(f"{folder}: {s} seeds, best {float(r['best_f'][p].max()):.2f} cm/s")


if __name__ == "__main__":
    main(*sys.argv[1:3])
