"""GIFs of each paper's best gait for the documentation pages (``docs/_static/gifs/PAPER.gif``), rendered headless
from the stored runs (``MUJOCO_GL=egl`` where there is no display):

    python scripts/docs_gifs.py [PAPER ...]

Each is the first few seconds of the walk (or the whole throw), small and at 12.5 frames/s so the pages stay light.
"""

from __future__ import annotations

import json
import pathlib
import sys

import numpy as np

from mjxgait import experiments, viz
from mjxgait.runs import read_config
from mjxgait.papers.hornby2005 import analysis, records

ROOT = pathlib.Path(__file__).resolve().parent.parent
OUT = ROOT / "docs" / "_static" / "gifs"
WIDTH, HEIGHT, FPS, SECONDS = 240, 160, 12.5, 4.0


def from_folder(folder: str):
    """The experiment and best search vector of a stored result folder."""
    folder = ROOT / folder
    cfg = read_config(folder)
    best = json.loads((folder / "best.json").read_text())
    return experiments.get(cfg["experiment"], **cfg["config"]), np.asarray(best["search_vector"], np.float32)


def hornby_trot():
    """The fastest evolved OPEN-R trot of the decisive hornby2005 study, by its re-walked speed."""
    runs = records.load_runs(ROOT / analysis.DECISIVE)
    i = int(np.argmax(analysis.rewalked(analysis.experiment_runs(runs)["openr-trot"])))
    return experiments.get("hornby2005-openr-trot"), np.asarray(runs["openr-trot/best_x"][i], np.float32)


def kawai_throw():
    """The throw at the paper's optimum timing (t_s, t_w, t_k) = (-2, -1, 1) (§4)."""
    return experiments.get("kawai"), np.asarray([-2.0, -1.0, 1.0], np.float32)


SOURCES = {
    "rong2009": lambda: from_folder("notebooks/rong2009/eq7"),
    "niehaus2007": lambda: from_folder("notebooks/niehaus2007/dir180"),
    "hornby2005": hornby_trot,
    "lima": lambda: from_folder("notebooks/lima-p2p20/ssa"),
    "kawai": kawai_throw,
}


def render(paper: str) -> pathlib.Path:
    exp, x = SOURCES[paper]()
    sim = exp.simulator
    qpos = sim.record_qpos(np.asarray(exp.problem.space.expand(x)))
    every = viz.gif_frame_step(sim.robot.control_period, FPS)
    qpos = np.asarray(qpos)[: int(round(SECONDS / sim.robot.control_period)) + 1]
    frames = viz.render_frames(sim.robot, qpos, width=WIDTH, height=HEIGHT, every=every)
    OUT.mkdir(parents=True, exist_ok=True)
    return viz.save_gif(frames, OUT / f"{paper}.gif", fps=1.0 / (every * sim.robot.control_period)) or OUT / f"{paper}.gif"


def main(argv=None):
    for paper in (argv if argv else list(SOURCES)):
        print(f"{paper}: {render(paper)}", flush=True)


if __name__ == "__main__":
    main(sys.argv[1:])
