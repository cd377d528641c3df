"""The niehaus2007 study (Niehaus, Roefer and Laue 2007) on the study layer: its budgets, arms and claims.

Two kinds of arm, each a standard result folder (``mjxgait study niehaus2007 --budget B``,
:mod:`mjxgait.study.arms`):

* the **2 x 2 study** of sec. VI-A (claim 1, Fig. 8 left): swarm sizes 12 and 20 x neighbourhoods full and
  k-random, forward and noise-free as the paper's simulator, seed i of every cell drawn from the same key
  (paired): arms ``full-12``, ``krandom-12``, ``full-20``, ``krandom-20``;
* the **five directions** of sec. VI-B: full-12 in each walk direction under the calibrated trial noise of
  the real robot (one noisy walk per evaluation, as the paper's runs), every evaluated set kept in the
  history (``record_candidates``): arms ``dir0``, ``dir90``, ``dir180``, ``dir-45``, ``dir-135``.

Once every arm is complete the study's ``after`` stage (:func:`.evaluation.run`) walks the directions' bests
again: each run's top candidates re-walked to choose its robust best (issue 40), then one batch of Table III
re-runs, the noise curve, perturbations and the intermediate directions (``OUT/evaluation.npz``). The
analysis and figures over the folder are :mod:`.analysis`; the stored runs are ``notebooks/niehaus2007/``
(the directions, converted from the earlier runs files by ``scripts/niehaus2007_runs_to_folders.py``) and
``notebooks/niehaus2007_claim1/`` (the 2 x 2 study, budget ``claim1``).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from mjxgait.config import ConfigError, param
from mjxgait.papers.niehaus2007.config import DIRECTIONS
from mjxgait.papers.niehaus2007.experiment import ENTRY, NOISE_DEG
from mjxgait.study import Arm, Claim, Study, StudyBudget, presets, stats

KEY = 2007
"""Every arm's base PRNG seed: seed i of every arm starts from the same random numbers (paired)."""

CELLS: tuple[tuple[int, str], ...] = ((12, "full"), (12, "k_random"), (20, "full"), (20, "k_random"))
"""sec. VI-A / Fig. 8 left: swarm sizes 12 and 20 x neighbourhoods full and k-random (K = 3)."""
REFERENCE = "full-12"
OMNI_TEST_DIRECTIONS: tuple[float, ...] = (22.5, 67.5, -22.5, -67.5)
"""Intermediate directions walked with interpolated sets (weight 0.5 between two main directions)."""


@dataclasses.dataclass(frozen=True)
class Budget(StudyBudget):
    """What a budget simulates (:data:`BUDGETS`).

    ``seeds`` runs per walk direction of ``directions`` (0: no direction arms) of ``iterations`` iterations
    under ``noise_deg`` servo noise; ``study_seeds`` runs per cell of the 2 x 2 study (0: none) of
    ``study_iterations`` iterations; every walk ``duration`` s. The ``after`` stage: each run's
    ``top_candidates`` best noisy evaluations re-walked ``select_walks`` times (the robust bests), then
    ``reruns`` re-runs of each best (Table III), the noise curve at ``noise_levels``, ``perturbations`` copies
    of each best moved by N(0, ``perturb_frac`` x range), and the interpolated sets at ``omni_directions``.
    """

    seeds: int = param(10, ge=0)  # PSO runs per walk direction (the paper: one on the real robot)
    iterations: int = param(25, ge=1)  # sec. VI-B: 25
    duration: float = param(20.0, gt=0.0, le=60.0)  # acceleration walk, s (sec. VI-B: 20), for every arm
    directions: tuple[float, ...] = DIRECTIONS
    study_seeds: int = param(30, ge=0)  # runs per cell of the 2 x 2 study
    study_iterations: int = param(25, ge=1)  # sec. VI-A: 25
    noise_deg: float = param(NOISE_DEG, ge=0.0, le=10.0)  # trial noise of the directions and of the re-runs
    reruns: int = param(30, ge=1)  # Table III: 30
    top_candidates: int = param(5, ge=1)  # each run's best noisy evaluations re-walked (issue 40: robust bests)
    select_walks: int = param(5, ge=1)  # noisy re-walks of each candidate (its mean picks the run's best)
    noise_levels: tuple[float, ...] = (0.0, 0.05, 0.1, 0.2, 0.5, 1.0)  # the noise curve, deg
    perturbations: int = param(30, ge=0)  # perturbed copies of each best (robustness)
    perturb_frac: float = param(0.01, gt=0.0, le=1.0)  # sd of a perturbation, fraction of each parameter's range
    omni_directions: tuple[float, ...] = OMNI_TEST_DIRECTIONS

    def check(self) -> None:
        bad = [d for d in self.directions if float(d) not in DIRECTIONS]
        if bad:
            raise ConfigError(f"directions {bad}: choose from {DIRECTIONS}")
        if not (self.seeds and self.directions) and not self.study_seeds:
            raise ConfigError("a budget needs direction arms (seeds > 0) or the 2 x 2 study (study_seeds > 0)")



_CPU_CURVE = {"study_seeds": 0, "noise_levels": (0.05, 0.1, 0.2, 0.5)}
BUDGETS = presets(
    Budget, paper={}, cpu={"seeds": 4, **_CPU_CURVE}, cpu10={"seeds": 10, **_CPU_CURVE},
    claim1={"seeds": 0, "study_seeds": 10}, **{"claim1-60": {"seeds": 0, "study_seeds": 60}},
    smoke={"seeds": 1, "iterations": 2, "duration": 1.0, "directions": (0.0, 90.0), "study_seeds": 2,
           "study_iterations": 2, "reruns": 2, "top_candidates": 2, "select_walks": 2, "noise_levels": (0.0, 0.5),
           "perturbations": 2, "omni_directions": (22.5,)})
"""``paper``: the 2 x 2 study at 30 seeds per cell and the five directions at 10 seeds (the GPU budget: 48 000 +
15 000 walks of 20 s); ``cpu``: the five directions at 4 seeds, no 2 x 2 study, a shorter noise curve; ``cpu10``:
the same at 10 seeds (the stored directions, ``notebooks/niehaus2007/``); ``claim1``: the 2 x 2 study alone at 10
seeds per cell (16 000 walks, ``notebooks/niehaus2007_claim1/``); ``claim1-60``: the same at 60 seeds per cell
(96 000 walks; at the 42 cm spread of the paired differences that ``claim1`` measured, 0.8 power needs about 54),
run on the CPU (native) and on a GPU (MuJoCo Warp) with the same key, so the two folders differ only in the backend;
``smoke``: the tests' (1 s walks)."""


def cell_name(size: int, topology: str) -> str:
    return f"{'full' if topology == 'full' else 'krandom'}-{size}"


def direction_name(direction: float) -> str:
    return f"dir{float(direction):g}"


def study_arms(b: Budget) -> list[Arm]:
    """The 2 x 2 study's four arms: forward and noise-free at ``b.study_iterations`` and ``b.duration``, the
    cell's swarm size and neighbourhood; the same seeds and key (paired)."""
    if not b.study_seeds:
        return []
    return [Arm(cell_name(s, t), ENTRY, {"swarm_size": s, "topology": t, "iterations": b.study_iterations,
                                         "duration": b.duration, "direction": 0.0, "noise_deg": 0.0},
                seeds=b.study_seeds, key=KEY, label=f"{t} {s}") for s, t in CELLS]


def direction_arms(b: Budget, margins: dict | None = None) -> list[Arm]:
    """One arm per walk direction: full-12 (the paper's real-robot setting), one walk per evaluation under
    ``b.noise_deg``, every evaluated set recorded; ``margins`` ``{direction: mm}`` overrides the step margin
    (:data:`.config.MARGIN_MM`) where a run used another."""
    if not b.seeds:
        return []
    margins = margins or {}
    return [Arm(direction_name(d), ENTRY, {"direction": float(d), "noise_deg": b.noise_deg, "iterations": b.iterations,
                                           "duration": b.duration, "record_candidates": True,
                                           **({"margin_mm": float(margins[d])} if d in margins else {})},
                seeds=b.seeds, key=KEY, label=f"{float(d):g} deg") for d in b.directions]


def arms(b: Budget) -> list[Arm]:
    """Every arm of ``b``: the 2 x 2 study's, then the directions'."""
    return study_arms(b) + direction_arms(b)


# --- the claims on the layer (fixed before the runs that decide them) ---------------------------------------
MARGIN_CM = 15.0
"""Claim 1's non-inferiority margin, fixed before the run: 10 % of the paper's best forward walk (150 cm, Table
II), about one sd of its 30 re-runs on the robot (12 cm, Table III): a smaller difference is within one trial's
noise."""
EQUAL_EVALUATIONS = 300  # full-12's last (25 x 12); the 20-particle arms at 300 = their iteration 15
CONVERGED_AT = 200  # "converges after about 200 evaluations"
SD_GUESS_CM = 100.0
"""The spread of a run's best between seeds, assumed for claim 1's power statement before the run: the sd of the
stored forward bests walked noise-free (issue 40's drift check: 0-302 cm over 10 seeds, sd about 100 cm)."""

CLAIM_1A = Claim("1a", "full-12 performs at least as good as the other combinations (sec. VI-A)",
                 f"per seed: full-12's best minus the other cell's best, both at {EQUAL_EVALUATIONS} evaluations "
                 "(cm; paired Wilcoxon)", test="noninferiority", alternative="greater", margin=MARGIN_CM,
                 effect=MARGIN_CM / (np.sqrt(2.0) * SD_GUESS_CM))
"""Claim 1a, judged once per other cell (``1a (krandom-12)``, ...)."""
CLAIM_1B = Claim("1b", "full-12 converges after about 200 evaluations (sec. VI-A)",
                 f"per seed: full-12's best at {CONVERGED_AT} minus at {EQUAL_EVALUATIONS} evaluations (cm; paired "
                 "Wilcoxon)", test="noninferiority", alternative="greater", margin=MARGIN_CM,
                 effect=MARGIN_CM / (np.sqrt(2.0) * SD_GUESS_CM))

CLAIM3_BAND = (0.8, 1.0)
"""Claim 3's accepted band of mean / best (fixed with issue 23, before the robust bests were run)."""
CLAIM3 = Claim("3", "the best sets re-run 30 times on the robot average about 10 % under their best (Table III / "
               "Table II: mean / best 0.93 at 0 and 90 deg)",
               "per seed: mean of 30 noisy re-runs of its robust best / that set's optimisation fitness, minus the "
               "band's centre 0.9; one sample over the seeds", test="equivalence", alternative="two-sided",
               margin=0.1)
"""Claim 3 per seed (issue 40), judged once per direction (``3 (0°)``, ...): equivalent (TOST) to the accepted
band :data:`CLAIM3_BAND` (0.9 +- 0.1)."""

CLAIMS = (CLAIM_1A, CLAIM_1B, CLAIM3)
"""The claims judged on the layer (:func:`.analysis.claim1_verdicts`, :func:`.analysis.claim3_verdicts`). Claims
2 and 4, the directions, the robustness and the omni-directional walk keep their earlier verdict lines
(:func:`.analysis.summary`)."""


def seeds_needed(claim: Claim = CLAIM_1A, power: float = 0.8, max_n: int = 500) -> int | None:
    """Seeds per cell for ``power`` at the claim's effect (one-sided Wilcoxon at the margin); None beyond ``max_n``."""
    try:
        return stats.seeds_for_power("wilcoxon", float(claim.effect), power, claim.alpha, "greater", max_n)
    except ValueError:
        return None


def _after(budget, out, log=print) -> None:
    from mjxgait.papers.niehaus2007 import evaluation

    evaluation.run(budget, out, key=KEY, log=log)


STUDY = Study(
    "niehaus2007", BUDGETS, arms, CLAIMS,
    description="SPSO-2006 on the KHR-1: the 2 x 2 swarm study (claim 1) and five walk directions with re-runs",
    timings={"cpu10": "24 min 5 s through mjxgait study (the five directions, select 160 s, evaluation 293 s; native, "
                      "early stop) on a 2-core CPU shared with three helpers' jobs, load average 2-7",
             "claim1": "full-12 12:50, krandom-12 8:00, full-20 21:10, krandom-20 15:05 on a 2-core CPU shared with "
                       "other jobs (native, compilation included)",
             "smoke": "151 s on a 2-core CPU shared with other jobs, load average 10 (native, compilation included)"},
    after=_after)
