"""Convert the kawai runs file of the earlier study code (``notebooks/kawai_runs.npz``: 5 landscapes x 512
timings x 2 trials, every Fig. 6 bar, the stage-1 runs, the live runs, the release sweep, the falls and the
sensitivity, made part by part on a 2-core CPU) into the study layer's folder: one folder per step of
``mjxgait study kawai --budget paper`` plus ``study.toml`` (``python scripts/kawai_runs_to_folders.py
RUNS.npz OUT``). Every array is copied unchanged (nothing is simulated), and the folder read back
(:func:`mjxgait.papers.kawai.landscapes.load_runs`) is checked to equal the runs file key by key. Kept as
the record of how ``notebooks/kawai/`` was made."""

import json
import pathlib
import sys

import numpy as np

from mjxgait import results
from mjxgait.papers.kawai import landscapes, study
from mjxgait.study import arms as arms_
from mjxgait.study.runs_file import read_runs, write_runs

#: the stored wall time of each step where the runs file kept it (s)
WALL = {"landscapes": lambda r: float(np.sum(r["landscapes_wall_s"])), "bars": lambda r: float(r["fig6_wall_s"]),
        "live": lambda r: float(sum(v for k, v in r.items() if k.startswith("live/") and k.endswith("/wall_s")))}


def main(src: str, out: str) -> None:
    r = read_runs(src)
    b = study.budget("paper")
    stored = dict(seeds=int(r["n_landscapes"]), trials=int(r["trials"]), iterations=int(r["iterations"]),
                  pso_runs=int(r["pso_runs"]), random_starts=int(r["random_starts"]),
                  live_iterations=int(r["live_iterations"]), openings=[float(a) for a in r["release/open_deg"]])
    want = dict(seeds=b.seeds, trials=b.trials, iterations=b.iterations, pso_runs=b.pso_runs,
                random_starts=b.random_starts, live_iterations=b.live_iterations, openings=b.openings)
    assert stored == want, f"the runs file is not the paper budget's: {stored} != {want}"
    assert sorted({k.split("/")[1] for k in r if k.startswith("bars/")}) == sorted(x[0] for x in landscapes.FIG6_BARS)
    steps = study.steps(b)
    parts = {s.name: {} for s in steps}
    for k, v in r.items():
        parts[landscapes.step_of(k)][k] = v
    out = pathlib.Path(out)
    out.mkdir(parents=True, exist_ok=False)
    meta = {"name": "kawai", "budget": "paper", "device": str(r["device"]), "backend": str(r["backend"]),
            "converted_from": pathlib.Path(src).name}
    results.atomic_write(out / "study.toml", arms_.spec_toml(steps, meta))
    for s in steps:
        folder = out / s.name
        folder.mkdir()
        write_runs(folder / "arrays.npz", parts[s.name])
        results.atomic_write(folder / "arm.toml", arms_.spec_toml([s]))
        wall = WALL[s.name](r) if s.name in WALL else None
        results.atomic_write(folder / "summary.json", json.dumps(
            {"step": s.spec()["step"], "wall_s": wall, "keys": len(parts[s.name]), "device": str(r["device"]),
             "converted_from": pathlib.Path(src).name}, indent=2))
        print(f"{folder}: {len(parts[s.name])} arrays")
    back = landscapes.load_runs(out)
    assert list(back) == sorted(back, key=lambda k: [s.name for s in steps].index(landscapes.step_of(k)))
    assert set(back) == set(r), set(back) ^ set(r)
    for k, v in r.items():
        assert np.asarray(back[k]).dtype == np.asarray(v).dtype and np.array_equal(back[k], v), k
    print(f"{out}: {len(back)} arrays, every one equal to {src}'s")


if __name__ == "__main__":
    main(*sys.argv[1:3])
