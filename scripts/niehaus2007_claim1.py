"""Claim 1 of niehaus2007 (the 2 x 2 study, :mod:`mjxgait.papers.niehaus2007.claim1`): run the arms, judge them.

    python scripts/niehaus2007_claim1.py run [BUDGET] [OUT] [TIME_BUDGET_S]   # default: cpu notebooks/niehaus2007_claim1
    python scripts/niehaus2007_claim1.py judge [OUT]
    python scripts/niehaus2007_claim1.py time [SEEDS]    # wall time of one full-12 iteration on this machine

``run`` is resumable: the same command goes on from the last checkpoint (every 5 iterations) or finished arm; with
TIME_BUDGET_S it stops after the first checkpoint past it. ``judge`` prints the verdicts of what finished.
"""

from __future__ import annotations

import pathlib
import sys
import tempfile
import time

from mjxgait import study
from mjxgait.papers.niehaus2007 import claim1

DEFAULT_OUT = pathlib.Path(__file__).resolve().parent.parent / "notebooks" / "niehaus2007_claim1"


def time_one_iteration(seeds: int = 10) -> float:
    """Seconds of one full-12 iteration (seeds x 12 walks of 20 s): a 3-iteration run minus a 1-iteration run
    (the compilation cancels)."""
    walls = []
    for its in (1, 3):
        arm = [a for a in claim1.arms(claim1.Budget(seeds=seeds, iterations=its)) if a.name == claim1.REFERENCE]
        with tempfile.TemporaryDirectory() as d:
            t0 = time.perf_counter()
            study.run(arm, d, progress=False, log=lambda m: None)
            walls.append(time.perf_counter() - t0)
    return (walls[1] - walls[0]) / 2.0


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    cmd = argv[0] if argv else ""
    if cmd == "run":
        budget = claim1.BUDGETS[argv[1] if len(argv) > 1 else "cpu"]
        out = pathlib.Path(argv[2]) if len(argv) > 2 else DEFAULT_OUT
        limit = float(argv[3]) if len(argv) > 3 else None
        r = study.run(claim1.arms(budget), out, time_budget_s=limit, checkpoint_every=5,
                      meta={"name": "niehaus2007 claim 1", "budget": argv[1] if len(argv) > 1 else "cpu"})
        print(f"complete: {r.complete}; ran {r.ran}, left {r.left}, {r.wall_s:.0f} s")
    elif cmd == "judge":
        print(study.markdown(claim1.verdicts(argv[1] if len(argv) > 1 else DEFAULT_OUT)))
    elif cmd == "time":
        seeds = int(argv[1]) if len(argv) > 1 else 10
        print(f"one full-12 iteration, {seeds} seeds x 12 walks of 20 s: {time_one_iteration(seeds):.1f} s")
    else:
        raise SystemExit(__doc__)


if __name__ == "__main__":
    main()
