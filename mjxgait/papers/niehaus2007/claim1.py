"""Claim 1 of niehaus2007 (sec. VI-A, Fig. 8 left) on the study layer: the 2 x 2 study as four arms.

    "Four combinations from two values for the size of the swarm (12, 20) and the neighborhood (full and
    krandom) were chosen. The maximum number of iterations was set to 25 [...] an accelerated walk with a
    time limit was chosen": full-12 "converges after about 200 evaluations" and performs at least as good
    as the other combinations (sec. VI-A).

"At least as good" is a non-inferiority claim, so each comparison is a one-sided test against a margin
fixed here before any arm ran (:data:`MARGIN_CM`), not a difference test: a difference test that finds
nothing does not show "at least as good". Both claims compare at equal evaluations (300, full-12's
last), seed i of every arm drawn from the same key (paired).

    python scripts/niehaus2007_claim1.py [--budget cpu] [--out notebooks/niehaus2007_claim1] [--time-budget S]

runs the arms into result folders (:func:`mjxgait.study.run`, resumable: the same command goes on from
the last checkpoint); :func:`verdicts` judges what finished.
"""

from __future__ import annotations

import dataclasses
import pathlib

import numpy as np

from mjxgait import results
from mjxgait.config import param
from mjxgait.papers.niehaus2007.experiment import ENTRY
from mjxgait.study import Arm, Claim, StudyBudget, judge, not_testable, presets, stats

CELLS: tuple[tuple[int, str], ...] = ((12, "full"), (12, "k_random"), (20, "full"), (20, "k_random"))
"""sec. VI-A: swarm sizes 12 and 20 x neighbourhoods full and k-random (K = 3)."""
REFERENCE = "full-12"
KEY = 2007  # every arm's base seed: paired seeds across the arms
MARGIN_CM = 15.0
"""The non-inferiority margin, fixed before the run: 10 % of the paper's best forward walk (150 cm, Table II),
about one sd of its 30 re-runs on the robot (12 cm, Table III): a smaller difference is within one trial's noise."""
EQUAL_EVALUATIONS = 300  # full-12's last (25 x 12); the 20-particle arms at 300 = their iteration 15
CONVERGED_AT = 200  # "converges after about 200 evaluations"
SD_GUESS_CM = 100.0
"""The spread of a run's best between seeds, assumed for the power statement before the run: the sd of the stored
forward bests walked noise-free (issue 40's drift check: 0-302 cm over 10 seeds, sd about 100 cm)."""


@dataclasses.dataclass(frozen=True)
class Budget(StudyBudget):
    """``seeds`` paired runs per cell of ``iterations`` iterations with ``duration`` s walks (forward, noise-free,
    as the paper's simulator study)."""

    seeds: int = param(30, ge=1)
    iterations: int = param(25, ge=1)  # sec. VI-A: 25
    duration: float = param(20.0, gt=0.0, le=60.0)  # the acceleration walk's 20 s (sec. VI-B)


BUDGETS = presets(Budget, paper={}, cpu={"seeds": 10}, smoke={"seeds": 2, "iterations": 2, "duration": 0.5})
"""``paper``: 30 seeds per cell (the issue's GPU budget, 48 000 walks); ``cpu``: 10 seeds per cell (16 000 walks of
20 s; the least that gives a verdict); ``smoke``: the tests'."""


def cell_name(size: int, topology: str) -> str:
    return f"{'full' if topology == 'full' else 'krandom'}-{size}"


def arms(budget: Budget) -> list[Arm]:
    """The four arms: the niehaus2007 experiment forward and noise-free at ``budget``'s iterations and walk
    length, with the cell's swarm size and neighbourhood; the same seeds and key (paired)."""
    return [Arm(cell_name(s, t), ENTRY, {"swarm_size": s, "topology": t, "iterations": budget.iterations,
                                         "duration": budget.duration, "direction": 0.0, "noise_deg": 0.0},
                seeds=budget.seeds, key=KEY, label=f"{t} {s}") for s, t in CELLS]


CLAIM_1A = Claim("1a", "full-12 performs at least as good as the other combinations (sec. VI-A)",
                 f"per seed: full-12's best minus the other cell's best, both at {EQUAL_EVALUATIONS} evaluations "
                 "(cm; paired Wilcoxon)", test="noninferiority", alternative="greater", margin=MARGIN_CM,
                 effect=MARGIN_CM / (np.sqrt(2.0) * SD_GUESS_CM))
CLAIM_1B = Claim("1b", "full-12 converges after about 200 evaluations (sec. VI-A)",
                 f"per seed: full-12's best at {CONVERGED_AT} minus at {EQUAL_EVALUATIONS} evaluations (cm; paired "
                 "Wilcoxon)", test="noninferiority", alternative="greater", margin=MARGIN_CM,
                 effect=MARGIN_CM / (np.sqrt(2.0) * SD_GUESS_CM))


def seeds_needed(claim: Claim = CLAIM_1A, power: float = 0.8, max_n: int = 500) -> int | None:
    """Seeds per cell for ``power`` at the claim's effect (one-sided Wilcoxon at the margin); None beyond ``max_n``."""
    try:
        return stats.seeds_for_power("wilcoxon", float(claim.effect), power, claim.alpha, "greater", max_n)
    except ValueError:
        return None


def best_at(history: dict, evaluations: int) -> np.ndarray:
    """(seeds,) best-so-far after at most ``evaluations`` evaluations (NaN where the first iteration exceeds it)."""
    e = np.asarray(history["evaluations"], np.float64)
    b = np.asarray(history["best"], np.float64)
    within = e <= evaluations
    idx = np.where(within.any(1), within.sum(1) - 1, 0)
    out = b[np.arange(len(b)), idx]
    return np.where(within.any(1), out, np.nan)


def verdicts(out) -> list:
    """Claims 1a (per other cell) and 1b from the finished arms of the study folder ``out`` (an arm not yet
    finished: its comparison is "not testable" with the reason)."""
    out = pathlib.Path(out)
    runs = {}
    for name in [cell_name(s, t) for s, t in CELLS]:
        try:
            runs.update(load_arm(out, name))
        except FileNotFoundError as e:
            runs[name] = str(e)
    ref = runs.get(REFERENCE)
    res = []
    for name in [cell_name(s, t) for s, t in CELLS if cell_name(s, t) != REFERENCE]:
        claim = dataclasses.replace(CLAIM_1A, id=f"1a ({name})")
        if isinstance(ref, str) or isinstance(runs[name], str):
            res.append(not_testable(claim, "arm not finished: " + "; ".join(
                r for r in (ref, runs[name]) if isinstance(r, str))))
            continue
        x, y = best_at(ref, EQUAL_EVALUATIONS), best_at(runs[name], EQUAL_EVALUATIONS)
        res.append(judge(claim, x, y, median_full12=float(np.median(x)), median_other=float(np.median(y))))
    if isinstance(ref, str):
        res.append(not_testable(CLAIM_1B, f"arm not finished: {ref}"))
    else:
        x, y = best_at(ref, CONVERGED_AT), best_at(ref, EQUAL_EVALUATIONS)
        res.append(judge(CLAIM_1B, x, y, median_200=float(np.median(x)), median_300=float(np.median(y))))
    return res


def load_arm(out: pathlib.Path, name: str) -> dict:
    """``{name: history}`` of one finished arm's result folder (FileNotFoundError naming what is missing)."""
    folder = out / name
    if not results.is_complete(folder):
        raise FileNotFoundError(f"{folder} has no finished run")
    return {name: {k.removeprefix("metrics."): np.asarray(v, np.float64)
                   for k, v in results.load_history(folder).items()}}
