"""Convert the lima runs file of the earlier study code (``notebooks/lima_runs.npz``: budget ``paper6``, SSA and
the plain-SA control x 6 seeds x 46 iterations x 64 chains, 889 s / 741 s on a 2-core CPU, native) into the study
layer's folder: one standard result folder per arm plus ``study.toml`` and the after stage's ``rewalks.npz``
(``python scripts/lima_runs_to_folders.py notebooks/lima_runs.npz notebooks/lima``). **Nothing is simulated**:
every per-seed record is copied unchanged (the folders' ``best.json`` / ``summary.json`` have no walk check or
alone re-score of the best, and say so; ``mjxgait report`` walks the best when asked). What the runs file did not keep is marked, not invented: ``iteration_best`` is NaN after iteration 0
(where it is x0's walk, the best), ``invalid`` is 0 (every stored mean is finite, so no candidate blew up),
SSA's ``metrics.outer`` is the running count of its recorded outer ends. The folder read back
(:func:`mjxgait.papers.lima.records.load_runs`) is checked to equal the runs file key by key, dtype included
(plus ``world``, "shipped"). Kept as the record of how ``notebooks/lima/`` was made; the runs file was removed
after the conversion and is in git (``git show 8ec03b8:notebooks/lima_runs.npz``)."""

import json
import pathlib
import sys
import tomllib

import numpy as np

from mjxgait import results
from mjxgait.loop import History
from mjxgait.papers.lima import records, study
from mjxgait.study import arms as arms_
from mjxgait.study.runs_file import read_runs, write_runs

REWALK_KEYS = ("noise_trials", "resim_", "noisy_", "transfer_", "rigid_", "report")


def history(r: dict, a: str) -> History:
    best = r[f"{a}_best"]
    if not np.isfinite(r[f"{a}_mean"]).all():
        raise SystemExit(f"{a}: a stored mean is not finite, so the invalid counts are unknown")
    ib = np.full_like(best, np.nan)
    ib[:, 0] = best[:, 0]  # iteration 0 walks x0 in every chain
    m = {"mean": r[f"{a}_mean"]}
    if a == "ssa":
        outer = np.cumsum(r["ssa_outer_end"], axis=1).astype(np.int32)
        assert np.array_equal(outer[:, -1], r["ssa_outer"]), "the outer ends do not count the outer iterations"
        m.update(n_solutions=r["ssa_n_solutions_trace"], outer=outer, outer_end=r["ssa_outer_end"],
                 outer_x=r["ssa_outer_x"], outer_f=r["ssa_outer_f"], outer_added=r["ssa_outer_added"])
    return History(best=best, iteration_best=ib, evaluations=r[f"{a}_evaluations"],
                   invalid=np.zeros(best.shape, np.int32), done=r[f"{a}_done"], metrics=m)


def write_arm(r: dict, arm, folder: pathlib.Path, src: str) -> None:
    exp, a, s = arm.experiment(), arm.name, arm.seeds
    results.write_config(folder, exp, seeds=s, key=study.KEY_SEED)
    cfg = tomllib.loads((folder / "config.toml").read_text())
    cfg["backend"] = str(r["backend"])
    cfg["provenance"]["device"] = str(r["device"])
    cfg["provenance"]["converted_from"] = src
    results.atomic_write(folder / "config.toml", results.to_toml(cfg))
    h = results._history_arrays(history(r, a))
    with open(folder / "history.npz", "wb") as f:
        np.savez_compressed(f, **h)
    best_f, ev = r[f"{a}_best_f"], r[f"{a}_evaluations"][:, -1]
    results.atomic_write(folder / "bests.csv", results._bests_csv(exp.problem.space, r[f"{a}_best_x"], best_f))
    results.atomic_write(folder / "summary.csv", results._summary_csv(h, ev))
    i = int(np.argmax(best_f))
    space, x = exp.problem.space, r[f"{a}_best_x"][i]
    lo, hi = dict(zip(space.names, space.full_lower.tolist())), dict(zip(space.names, space.full_upper.tolist()))
    params = space.to_dict(x)
    results.atomic_write(folder / "best.json", json.dumps({  # as results.write's, without the walks it simulates
        "experiment": exp.name, "fitness": float(best_f[i]), "fitness_label": exp.fitness_label,
        "fitness_unit": exp.fitness_unit, "seed": i, "seeds": s, "best_valid": True, "params": params,
        "units": results.units_of(space), "bounds": {n: [lo[n], hi[n]] for n in params},
        "search_vector": x.tolist(), "converted_from": src}, indent=2))
    results.atomic_write(folder / "summary.json", json.dumps({
        "best_fitness": float(best_f[i]), "best_seed": i, "best_valid": True, "fitness_label": exp.fitness_label,
        "fitness_unit": exp.fitness_unit, "best_fitness_per_seed": best_f.tolist(),
        "best_valid_per_seed": np.isfinite(best_f).tolist(), "invalid_best_seeds": 0,
        "median_best_fitness": float(np.median(best_f)), "evaluations_per_seed": ev.tolist(),
        "wall_s": float(r[f"{a}_wall_s"]), "converted_from": src,
        "not_simulated": "converted from a runs file: no walk check or alone re-score of the best"}, indent=2))
    results.atomic_write(folder / "arm.toml", arms_.spec_toml([arm]))
    print(f"{folder}: {s} seeds, best {float(best_f.max()):.4f} m")


def main(src: str, out: str) -> None:
    r = read_runs(src)
    b = study.BUDGETS["paper6"]
    stored = (int(r["seeds"]), int(r["chains"]), int(r["iterations"]), int(r["steps"]), float(r["duration"]),
              int(r["noise_trials"]), [str(a) for a in r["arms"]], r["key"].tolist())
    assert stored == (b.seeds, b.chains, b.iterations, b.steps, b.duration, b.noise_trials, ["ssa", "sa"],
                      [0, study.KEY_SEED]), f"the runs file is not the paper6 budget's: {stored}"
    arms = study.arms(b)
    out = pathlib.Path(out)
    out.mkdir(parents=True, exist_ok=False)
    name = pathlib.Path(src).name
    meta = {"name": "lima", "budget": "paper6", "device": str(r["device"]), "backend": str(r["backend"]),
            "converted_from": name}
    results.atomic_write(out / "study.toml", arms_.spec_toml(arms, meta))
    for arm in arms:
        (out / arm.name).mkdir()
        write_arm(r, arm, out / arm.name, name)
    write_runs(out / records.REWALKS, {k: v for k, v in r.items() if k.startswith(REWALK_KEYS)})
    back = records.load_runs(out)
    assert str(back.pop("world")) == "shipped"
    assert list(back) == list(r), (list(back), list(r))
    for k, v in r.items():
        assert np.asarray(back[k]).dtype == np.asarray(v).dtype and np.array_equal(back[k], v), k
    print(f"{out}: {len(back)} arrays, every one equal to {src}'s")


if __name__ == "__main__":
    main(*sys.argv[1:3])
