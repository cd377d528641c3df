"""The niehaus2007 study folder as one record, and which set of a direction's runs is its best.

:func:`load_runs` reads a study folder (:mod:`.study`: one result folder per arm, and the ``after`` stage's
``evaluation.npz``) into one flat record keyed as the earlier runs files were (``dir0_best``, ``dir0_all_x``,
``eval_rerun_0``, ...), what :mod:`.evaluation` walks again and :mod:`.analysis` reads.
"""

from __future__ import annotations

import pathlib

import numpy as np

from mjxgait.papers.niehaus2007 import gait
from mjxgait.papers.niehaus2007.config import MARGIN_MM
from mjxgait.papers.niehaus2007.experiment import NOISE_DEG, space
from mjxgait.study.arms import load, read_spec
from mjxgait.study.runs_file import read_runs

EVALUATION = "evaluation.npz"
"""The ``after`` stage's record in a study folder (:mod:`.evaluation`)."""


# --- the study folder as one record -----------------------------------------------------------------

def _direction_arm(rec: dict, run) -> float:
    cfg = run.config["config"]
    d = float(cfg["direction"])
    h, tag = run.history, f"dir{d:g}"
    rec.update({f"{tag}_best": h["best"], f"{tag}_iteration_best": h["iteration_best"], f"{tag}_mean": h["mean"],
                f"{tag}_evaluations": h["evaluations"][0].astype(np.int64),
                f"{tag}_invalid": h["invalid"].sum(1).astype(np.int64), f"{tag}_best_x": run.best_x,
                f"{tag}_best_f": run.best_f})
    if "candidates_x" in h:
        rec[f"{tag}_all_x"] = np.asarray(space().expand(np.asarray(h["candidates_x"], np.float32)))
        rec[f"{tag}_all_f"] = h["candidates_f"]
    margin = cfg.get("margin_mm")
    return d, float(MARGIN_MM[d] if margin in (None, "none") else margin)


def load_runs(folder, evaluation: str | None = EVALUATION) -> dict:
    """The study folder ``folder`` as one flat record: per direction arm ``dir<d>_best`` / ``_iteration_best`` /
    ``_mean`` (seeds, iterations), ``_evaluations``, ``_invalid``, ``_best_x`` (seeds, 22), ``_best_f`` and, where
    recorded, every evaluation ``_all_x`` (seeds, iterations, n, 22) / ``_all_f``; per cell of the 2 x 2 study
    ``study_<cell>_best`` / ``_evaluations``; what the runs were (``seeds``, ``iterations``, ``duration``,
    ``noise_deg``, ``directions``, ``margins``, devices, walls); and the ``after`` stage's file ``evaluation``
    (None: without it)."""
    folder = pathlib.Path(folder)
    meta = read_spec(folder).get("study", {})
    runs = load(folder, search_names=gait.NIEHAUS2007_NAMES)
    rec, dirs, margins, cells, walls = {}, [], [], [], []
    first_dir = first_cell = None
    for name, run in runs.items():
        if run.config["config"].get("record_candidates") or name.startswith("dir"):
            d, m = _direction_arm(rec, run)
            dirs.append(d)
            margins.append(m)
            walls.append(float(run.summary["wall_s"]))
            first_dir = first_dir or run
        else:
            rec[f"study_{name}_best"] = run.history["best"]
            rec[f"study_{name}_evaluations"] = run.history["evaluations"][0].astype(np.int64)
            cells.append(name)
            first_cell = first_cell or run
    ref = first_dir or first_cell
    rec.update(study_cells=np.array(cells), optimise_device=np.array(meta.get("device", "")),
               optimise_wall_s=np.float64(meta.get("optimise_wall_s", sum(walls))),
               fitness_rule=np.array(meta.get("fitness_rule", "issue40")), budget=np.array(meta.get("budget", "")),
               study_seeds=np.int64(first_cell.seeds if first_cell else 0),
               study_iterations=np.int64(first_cell.iterations if first_cell else 0),
               planned_study_iterations=np.int64(first_cell.config["config"]["iterations"] if first_cell else 0),
               seeds=np.int64(first_dir.seeds if first_dir else 0),
               iterations=np.int64(first_dir.iterations if first_dir else 0),
               planned_iterations=np.int64(first_dir.config["config"]["iterations"] if first_dir else 0),
               duration=np.float64(ref.config["config"]["duration"]),
               noise_deg=np.float64(first_dir.config["config"]["noise_deg"] if first_dir else NOISE_DEG),
               directions=np.array(dirs, np.float64), margins=np.array(margins, np.float64),
               backend=np.array(str(ref.config.get("backend", "auto"))))
    if evaluation is not None and (folder / evaluation).exists():
        rec.update(read_runs(folder / evaluation))
    return rec


# --- robust bests: each run's top candidates re-walked (issue 40) ---------------------------------------------

def run_margin(runs: dict, direction: float) -> float:
    """The step margin the stored runs optimised ``direction`` with (runs before it was stored: :data:`MARGIN_MM`)."""
    if "margins" in runs and "directions" in runs:
        for d, m in zip(np.asarray(runs["directions"]), np.asarray(runs["margins"])):
            if float(d) == float(direction):
                return float(m)
    return float(MARGIN_MM[float(direction)])

def seed_bests(runs: dict, direction: float) -> tuple[np.ndarray, np.ndarray, str]:
    """``(sets (seeds, 22), their optimisation fitness (seeds,), how chosen)``: each seed's robust best where the
    select part ran, else its single noisy maximum (runs before issue 40)."""
    if f"dir{direction:g}_robust_x" in runs:
        return runs[f"dir{direction:g}_robust_x"], runs[f"dir{direction:g}_robust_f"], "robust"
    return runs[f"dir{direction:g}_best_x"], runs[f"dir{direction:g}_best_f"], "noisy maximum"


def reported_best(runs: dict, direction: float) -> np.ndarray:
    """(22,) the direction's reported best: the seed whose robust best has the highest mean of its re-walks (issue
    40), or, for runs without the select part, the single noisy maximum over all seeds."""
    if f"dir{direction:g}_robust_x" in runs:
        return runs[f"dir{direction:g}_robust_x"][int(np.argmax(runs[f"dir{direction:g}_robust_mean"]))]
    return runs[f"dir{direction:g}_best_x"][int(np.argmax(runs[f"dir{direction:g}_best_f"]))]


def reported_best_fitness(runs: dict, direction: float) -> float:
    """The optimisation fitness (one noisy walk, as the paper's Table II) of :func:`reported_best`."""
    if f"dir{direction:g}_robust_x" in runs:
        return float(runs[f"dir{direction:g}_robust_f"][int(np.argmax(runs[f"dir{direction:g}_robust_mean"]))])
    return float(np.max(runs[f"dir{direction:g}_best_f"]))


# --- the evaluation batch ----------------------------------------------------------------------------

def margin_at(direction_deg: float) -> float:
    """The step margin of any direction: :data:`MARGIN_MM` mirrored to the eight main directions (45 <- -45,
    -90 <- 90, 135 <- -135) and interpolated linearly in angle, as :class:`.gait.OmniWalk` does the sets."""
    main = [0.0, 45.0, 90.0, 135.0, 180.0, 225.0, 270.0, 315.0]
    mirror = {0.0: 0.0, 45.0: -45.0, 90.0: 90.0, 135.0: -135.0, 180.0: 180.0, 225.0: -135.0, 270.0: 90.0, 315.0: -45.0}
    a = float(direction_deg) % 360.0
    i = int(a // 45.0) % 8
    w = (a - 45.0 * i) / 45.0
    return (1 - w) * MARGIN_MM[mirror[main[i]]] + w * MARGIN_MM[mirror[main[(i + 1) % 8]]]


def nearest_axis(direction_deg: float) -> float:
    """The nearest of 0, 90, 180, -90 deg (the directly optimised axes; a tie goes to either)."""
    return float(90.0 * round(float(direction_deg) / 90.0))
