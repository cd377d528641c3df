"""Convert the hornby2005 runs file of the earlier study code into the study layer's folder (issue 37):

    python scripts/hornby2005_runs_to_folders.py notebooks/hornby2005_runs.npz notebooks/hornby2005

The file holds the ``paper`` budget (five experiments, the Table VI analogue, the batch comparison; the 2-core CPU
run of issue 24, native MuJoCo). Each of its parts becomes the folder of one step of :func:`study.steps`
(``arrays.npz`` with its fields unchanged, ``arm.toml``, ``summary.json`` with the part's stored wall time),
the top-level keys the ``budget`` step's; ``study.toml`` names the steps. Nothing is simulated again: the folder
reads back (:func:`records.load_runs`) into exactly the file's record, which the script checks array by array.
The steps' keys are the earlier code's, so a run of the same budget repeats the numbers where the code has not
changed since. The file was removed after the conversion; it is in git (``git show adbac7f:notebooks/hornby2005_runs.npz``).
"""

import json
import pathlib
import sys

import numpy as np

from mjxgait import results
from mjxgait.papers.hornby2005 import records, study
from mjxgait.study import arms as arms_
from mjxgait.study.runs_file import read_runs, write_runs


def split(r: dict, names: list[str]) -> dict[str, dict]:
    """The record's keys by the step that writes them."""
    parts = {n: {} for n in names}
    for k, v in r.items():
        prefix, _, field = k.rpartition("/")
        if prefix in ("batch1", "batchB"):
            parts["batch"][k] = v
        elif prefix:
            parts[prefix][field] = v
        else:
            parts["budget"][k] = v
    return parts


def main(src: str, out: str) -> None:
    r = read_runs(src)
    b = study.BUDGETS["paper"]
    stp = study.steps(b)
    assert np.array_equal(r["key"], np.asarray(__import__("jax").random.PRNGKey(study.KEY))), "another key"
    for s in stp[1:6]:  # the paper budget is what every stored experiment records
        d = {k.split("/", 1)[1]: v for k, v in r.items() if k.startswith(s.name + "/")}
        p = s.params
        assert (d["best"].shape[0], int(d["evaluations_budget"]), float(d["duration"]), float(d["switch_s"]),
                int(d["trials"]), int(d["population"]), int(d["batch"]), bool(d["gain_dip"])) == (
            p["seeds"], p["evaluations"], p["duration"], p["switch_s"], p["trials"], p["population"], p["batch"],
            p["gain_dip"]), s.name
    parts = split(r, [s.name for s in stp])
    out = pathlib.Path(out)
    out.mkdir(parents=True, exist_ok=False)
    meta = {"name": "hornby2005", "budget": "paper", "device": str(r["device"]), "backend": "native",
            "converted_from": pathlib.Path(src).name}
    results.atomic_write(out / "study.toml", arms_.spec_toml(stp, meta))
    for s in stp:
        arrays, folder = parts[s.name], out / s.name
        wall = float(arrays.get("wall_s", arrays.get("batch1/wall_s", 0.0)) + arrays.get("batchB/wall_s", 0.0))
        dev = str(arrays.get("device", arrays.get("batch1/device", r["device"])))
        folder.mkdir()
        write_runs(folder / "arrays.npz", arrays)
        results.atomic_write(folder / "arm.toml", arms_.spec_toml([s]))
        results.atomic_write(folder / "summary.json", json.dumps(
            {"step": s.spec()["step"], "wall_s": wall, "keys": len(arrays), "device": dev,
             "converted_from": meta["converted_from"]}, indent=2))
        print(f"{folder}: {len(arrays)} arrays")
    back = records.load_runs(out)
    assert sorted(back) == sorted(r), "the keys differ"  # the file's order interleaves parts run at other times
    for k, v in r.items():
        assert back[k].dtype == v.dtype and np.array_equal(back[k], v, equal_nan=v.dtype.kind == "f"), k
    print(f"{out}: reads back into the {len(r)} arrays of {src}")


if __name__ == "__main__":
    main(*sys.argv[1:3])
