"""Claim 1 of niehaus2007 (the 2 x 2 study of :mod:`mjxgait.papers.niehaus2007.study`, budget ``claim1``): a thin
shim over the study layer.

    python scripts/niehaus2007_claim1.py run [BUDGET] [OUT] [TIME_BUDGET_S]   # default: claim1 notebooks/niehaus2007_claim1
    python scripts/niehaus2007_claim1.py judge [OUT]
    python scripts/niehaus2007_claim1.py time [SEEDS]    # wall time of one full-12 iteration on this machine

``run`` is ``mjxgait study niehaus2007 --budget claim1 --out OUT --resume --checkpoint-every 5`` (resumable: the
same command goes on from the last checkpoint or finished arm; with TIME_BUDGET_S it stops after the first
checkpoint past it); ``judge`` prints the verdicts of what finished (:func:`.analysis.claim1_verdicts`).
"""

from __future__ import annotations

import dataclasses
import pathlib
import sys
import tempfile
import time

from mjxgait import study as layer
from mjxgait.papers.niehaus2007 import analysis, study

DEFAULT_OUT = pathlib.Path(__file__).resolve().parent.parent / "notebooks" / "niehaus2007_claim1"
OLD_NAMES = {"cpu": "claim1"}  # the budget names of the earlier script


def time_one_iteration(seeds: int = 10) -> float:
    """Seconds of one full-12 iteration (seeds x 12 walks of 20 s): a 3-iteration run minus a 1-iteration run
    (the compilation cancels)."""
    walls = []
    for its in (1, 3):
        b = dataclasses.replace(study.BUDGETS["claim1"], study_seeds=seeds, study_iterations=its)
        arm = [a for a in study.study_arms(b) if a.name == study.REFERENCE]
        with tempfile.TemporaryDirectory() as d:
            t0 = time.perf_counter()
            layer.run(arm, d, progress=False, log=lambda m: None)
            walls.append(time.perf_counter() - t0)
    return (walls[1] - walls[0]) / 2.0


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    cmd = argv[0] if argv else ""
    if cmd == "run":
        name = argv[1] if len(argv) > 1 else "claim1"
        out = pathlib.Path(argv[2]) if len(argv) > 2 else DEFAULT_OUT
        limit = float(argv[3]) if len(argv) > 3 else None
        r = study.STUDY.run(OLD_NAMES.get(name, name), out, time_budget_s=limit, checkpoint_every=5)
        print(f"complete: {r.complete}; ran {r.ran}, left {r.left}, {r.wall_s:.0f} s")
    elif cmd == "judge":
        print(layer.markdown(analysis.claim1_verdicts(argv[1] if len(argv) > 1 else DEFAULT_OUT)))
    elif cmd == "time":
        seeds = int(argv[1]) if len(argv) > 1 else 10
        print(f"one full-12 iteration, {seeds} seeds x 12 walks of 20 s: {time_one_iteration(seeds):.1f} s")
    else:
        raise SystemExit(__doc__)


if __name__ == "__main__":
    main()
