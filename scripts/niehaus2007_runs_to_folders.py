"""Convert the niehaus2007 runs files of the earlier study code into the study layer's folder (issue 40):

    python scripts/niehaus2007_runs_to_folders.py notebooks/niehaus2007_runs.npz notebooks/niehaus2007_robust_runs.npz notebooks/niehaus2007

The two files share one optimisation (budget ``cpu10``: five directions x 10 seeds x 25 iterations, one fused
call of 3052 s on a 2-core CPU, native); it becomes one standard result folder per direction (``dir0``, ...,
every evaluation kept as ``metrics.candidates_x`` / ``_f`` in ``history.npz``; the swarm's better-half mean,
which the files did not keep, recomputed from the evaluations) plus ``study.toml``. The robust file's select
part and evaluation batch become ``evaluation.npz`` (what the study's ``after`` stage writes); the first file's
evaluation of the noisy-maximum bests (before issue 40) becomes ``evaluation_noisy_max.npz``. Nothing is
simulated again except each folder's own walk check of its best (``results.write``). The arms record the
margins the runs used (90 deg: 10 mm); the keys of the earlier code were not the layer's, so the folders say
where they came from (``provenance.converted_from``) and a run of the same arms gives other numbers. The two
files were removed after the conversion; they are in git (``git show 373f7d3:notebooks/niehaus2007_runs.npz``).
"""

import pathlib
import sys
import tomllib

import jax
import jax.numpy as jnp
import numpy as np

from mjxgait import results
from mjxgait.loop import History, Result
from mjxgait.optim import population_metrics
from mjxgait.optim.wrappers import CandidatesMetrics
from mjxgait.papers.niehaus2007 import study
from mjxgait.papers.niehaus2007.config import MARGIN_MM
from mjxgait.papers.niehaus2007.experiment import space
from mjxgait.study import arms as arms_
from mjxgait.study.runs_file import write_runs

SHARED = ("_best", "_iteration_best", "_mean", "_evaluations", "_invalid", "_best_x", "_best_f", "_all_x", "_all_f")


def read(path) -> dict:
    with np.load(path) as z:
        return {k: z[k] for k in z.files}


def history(r: dict, tag: str, free: np.ndarray) -> tuple[History, np.ndarray]:
    s, k = r[f"{tag}_best"].shape
    if np.any(r[f"{tag}_invalid"]):
        raise SystemExit(f"{tag}: the converter keeps no per-iteration invalid counts, and this run has some")
    all_f = jnp.asarray(r[f"{tag}_all_f"])
    pm = jax.vmap(jax.vmap(population_metrics))(all_f)
    if not np.allclose(np.asarray(pm.mean), r[f"{tag}_mean"], atol=1e-3):
        raise SystemExit(f"{tag}: the stored swarm mean is not the mean of the stored evaluations")
    m = CandidatesMetrics(mean=r[f"{tag}_mean"], best_half_mean=np.asarray(pm.best_half_mean),
                          candidates_x=r[f"{tag}_all_x"][..., free], candidates_f=r[f"{tag}_all_f"], inner=None)
    ev = np.broadcast_to(r[f"{tag}_evaluations"], (s, k)).astype(np.int32)
    h = History(best=r[f"{tag}_best"], iteration_best=r[f"{tag}_iteration_best"], evaluations=ev,
                invalid=np.zeros((s, k), np.int32), done=np.zeros((s, k), bool), metrics=m)
    return h, ev[:, -1]


def main(runs_path: str, robust_path: str, out: str) -> None:
    r, q = read(runs_path), read(robust_path)
    for k in r:
        if k.startswith("dir") and k.endswith(SHARED) and not np.array_equal(r[k], q[k]):
            raise SystemExit(f"{k} differs between the two files: they are not one optimisation")
    dirs = [float(d) for d in r["directions"]]
    margins = {d: float(m) for d, m in zip(dirs, r["margins"]) if float(m) != MARGIN_MM[d]}
    b = study.BUDGETS["cpu10"]
    assert (int(r["seeds"]), int(r["iterations"]), float(r["duration"]), float(r["noise_deg"]), tuple(dirs)) == \
        (b.seeds, b.iterations, b.duration, b.noise_deg, b.directions)
    arms = study.direction_arms(b, margins)
    out = pathlib.Path(out)
    out.mkdir(parents=True, exist_ok=False)
    meta = {"name": "niehaus2007", "budget": "cpu10", "device": str(r["optimise_device"]), "backend": "native",
            "optimise_wall_s": float(r["optimise_wall_s"]), "fitness_rule": str(r["fitness_rule"]),
            "converted_from": f"{pathlib.Path(runs_path).name}, {pathlib.Path(robust_path).name}"}
    results.atomic_write(out / "study.toml", arms_.spec_toml(arms, meta))
    sp = space()
    free = np.array([sp.names.index(n) for n in sp.search_names])
    for d, arm in zip(dirs, arms):
        tag, exp = f"dir{d:g}", arm.experiment()
        h, evals = history(r, tag, free)
        best_x = r[f"{tag}_best_x"][:, free]
        if not np.array_equal(np.asarray(sp.expand(best_x)), r[f"{tag}_best_x"]):
            raise SystemExit(f"{tag}: the best sets do not lie in the search space")
        res = Result(history=h, best_x=jnp.asarray(best_x), best_f=jnp.asarray(r[f"{tag}_best_f"]),
                     evaluations=evals, state=None, best_valid=jnp.isfinite(jnp.asarray(r[f"{tag}_best_f"])))
        folder = out / arm.name
        folder.mkdir()
        results.write_config(folder, exp, seeds=b.seeds, key=study.KEY)
        cfg = tomllib.loads((folder / "config.toml").read_text())
        cfg["backend"] = "native"
        cfg["provenance"]["device"] = str(r["optimise_device"])
        cfg["provenance"]["converted_from"] = meta["converted_from"]
        results.atomic_write(folder / "config.toml", results.to_toml(cfg))
        results.write(exp, res, folder, wall_s=float(r["optimise_wall_s"]), seeds=b.seeds, key=study.KEY, video=False)
        results.atomic_write(folder / "arm.toml", arms_.spec_toml([arm]))
        print(f"{folder}: {b.seeds} seeds, best {float(r[f'{tag}_best_f'].max()):.1f} cm", flush=True)
    evaluation = {k: v for k, v in q.items() if k.startswith(("sel", "eval", "select_")) or "_robust_" in k}
    results_file = out / "evaluation.npz"
    write_runs(results_file, evaluation)
    write_runs(out / "evaluation_noisy_max.npz", {k: v for k, v in r.items() if k.startswith("eval")})
    print(f"{results_file} ({len(evaluation)} arrays), {out / 'evaluation_noisy_max.npz'}")


if __name__ == "__main__":
    main(*sys.argv[1:4])
