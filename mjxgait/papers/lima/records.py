"""A lima study folder read back as one flat record, keyed as the earlier runs file was.

The study (:mod:`.study`) writes one standard result folder per arm (``ssa``, with the control also
``sa``) and its ``after`` stage's re-walks (:mod:`.rewalks`, ``OUT/rewalks.npz``). :func:`load_runs`
joins them into the dict :mod:`.analysis` reads: the budget (``seeds``, ``chains``, ``iterations``,
``steps``, ``duration``, ``noise_trials``), ``f_x0``, ``x0``, ``lower``/``upper``, ``device``,
``backend``, ``robot``, ``interval``, ``key``, ``arms``, ``world``; per arm ``<arm>_best``/``_mean``/``_evaluations``/``_done``
(seeds, iterations), ``_best_x`` (seeds, 100), ``_best_f`` (seeds,), ``_wall_s``; for SSA the counts
of its final state (``ssa_n_solutions``, ``ssa_solutions_x``/``_f``, ``ssa_outer``, ``ssa_stopped``),
re-derived from the outer iterations its history records (``ssa_n_solutions_trace``, ``ssa_outer_end``/
``_f``/``_added``/``_x``, masked after the stopping rule fired: the loop repeats the last record once an
optimizer is done); then the re-walks (``resim_*``, ``noisy_*``, ``transfer_*``, ``fine_*`` and ``rigid_*`` where walked,
``report``) and the noise
curve (``curve_*``, where the folder holds it).
"""

from __future__ import annotations

import pathlib

import jax
import numpy as np

from mjxgait import results
from mjxgait.config import ConfigError
from mjxgait.papers.lima.experiment import space
from mjxgait.papers.lima.gait import x0 as lima_x0
from mjxgait.study.arms import read_spec
from mjxgait.study.runs_file import read_runs

REWALKS = "rewalks.npz"
"""The ``after`` stage's record in a study folder (:func:`.rewalks.run`)."""
CURVE = "noise_curve.npz"
"""The ``after`` stage's noise curve (:func:`.rewalks.noise_curve`: ``curve_deg``, ``curve_f``, ``curve_fallen``)."""
ARMS = ("ssa", "sa")
"""The study's arms in run order: SSA, then the plain-SA control."""


def _bests(folder: pathlib.Path) -> tuple[np.ndarray, np.ndarray]:
    """``bests.csv``: (seeds,) fitness and (seeds, 100) search vectors, as the run's float32 (the csv
    holds each value's float repr, so the round trip is exact)."""
    rows = [line.split(",") for line in (folder / "bests.csv").read_text().splitlines()]
    body = np.asarray([[float(v) for v in r] for r in rows[1:]], np.float64)
    return body[:, 1].astype(np.float32), body[:, 2:].astype(np.float32)


def no_new(outer_end: np.ndarray, outer_added: np.ndarray) -> np.ndarray:
    """(seeds,) consecutive outer iterations without a new solution at the end of each run (SSA's
    ``no_new``: :class:`mjxgait.optim.StretchedSA`), from the recorded (seeds, iterations) flags."""
    out = []
    for ends, added in zip(outer_end, outer_added):
        n = 0
        for e, a in zip(ends, added):
            if e:
                n = 0 if a else n + 1
        out.append(n)
    return np.array(out, np.int64)


def _ssa_state(h: dict, best_x: np.ndarray, cfg: dict) -> dict:
    """SSA's final-state fields from its history (see the module docstring)."""
    done = h["done"].astype(bool)
    end = h["metrics.outer_end"].astype(bool) & ~done
    added = h["metrics.outer_added"].astype(bool) & ~done
    ox, of = h["metrics.outer_x"], h["metrics.outer_f"]
    n = h["metrics.n_solutions"][:, -1].astype(np.int32)
    m = int(cfg["max_solutions"])
    sx = np.zeros((len(n), m, best_x.shape[1]), ox.dtype)
    sf = np.full((len(n), m), -np.inf, of.dtype)
    for s in range(len(n)):
        k = int(added[s].sum())
        sx[s, :k], sf[s, :k] = ox[s][added[s]], of[s][added[s]]
    stopped = (no_new(end, added) >= int(cfg["patience"])) | (n >= m)
    return dict(ssa_n_solutions=n, ssa_solutions_x=sx, ssa_solutions_f=sf,
                ssa_outer=h["metrics.outer"][:, -1].astype(np.int32), ssa_n_solutions_trace=h["metrics.n_solutions"],
                ssa_outer_end=end, ssa_outer_f=of, ssa_outer_added=added, ssa_outer_x=ox, ssa_stopped=stopped)


def _arm(folder: pathlib.Path, name: str) -> tuple[dict, dict]:
    if not results.is_complete(folder):
        raise ConfigError(f"{folder} holds no finished run (no summary.json): run the study again to finish it")
    h = results.load_history(folder)
    cfg = results.read_config(folder)
    best_f, best_x = _bests(folder)
    wall = float(results.read_json(folder / "summary.json")["wall_s"])
    rec = {f"{name}_best": h["best"], f"{name}_mean": h["metrics.mean"], f"{name}_evaluations": h["evaluations"],
           f"{name}_done": h["done"].astype(bool), f"{name}_best_x": best_x, f"{name}_best_f": best_f,
           f"{name}_wall_s": np.float64(wall)}
    if name == "ssa":
        rec.update(_ssa_state(h, best_x, cfg["config"]))
    return rec, cfg


def load_runs(folder, rewalks: str | None = REWALKS) -> dict:
    """The study folder ``folder`` as one flat record (the module docstring); without its ``rewalks``
    file (the after stage not run yet; None: not read) the record ends with the arms."""
    folder = pathlib.Path(folder)
    spec = read_spec(folder)
    names = [a for a in ARMS if a in spec.get("arm", {})]
    if "ssa" not in names:
        raise ConfigError(f"{folder} holds no lima study (no ssa arm in study.toml)")
    parts = {a: _arm(folder / a, a) for a in names}
    ssa_rec, cfg = parts["ssa"]
    c = cfg["config"]
    sp = space(float(c["alpha"]))
    extra = read_runs(folder / rewalks) if rewalks is not None and (folder / rewalks).exists() else {}
    if rewalks is not None and (folder / CURVE).exists():
        extra.update(read_runs(folder / CURVE))
    rec = dict(f_x0=np.float64(ssa_rec["ssa_best"][0, 0]),  # iteration 0 walks x0 in every chain of every seed
               x0=np.asarray(lima_x0()), lower=np.asarray(sp.lower), upper=np.asarray(sp.upper),
               seeds=np.int64(cfg["seeds"]), chains=np.int64(c["chains"]), iterations=np.int64(c["iterations"]),
               steps=np.int64(c["steps"]), duration=np.float64(c["duration"]))
    if "noise_trials" in extra:
        rec["noise_trials"] = extra.pop("noise_trials")
    rec.update(device=np.array(str(spec.get("study", {}).get("device", ""))), backend=np.array(str(cfg["backend"])),
               robot=np.array(str(c["robot"])), interval=np.float64(c["interval"]), key=np.asarray(jax.random.PRNGKey(int(cfg["key"]))), arms=np.array(names),
               world=np.array(str(c.get("world", "shipped"))))
    for a in names:
        rec.update(parts[a][0])
    rec.update(extra)
    return rec
