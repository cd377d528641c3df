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
(the directions, budget ``cpu10``, re-run with issue 40's rules) and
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
    claim1={"seeds": 0, "study_seeds": 60},
    smoke={"seeds": 1, "iterations": 2, "duration": 1.0, "directions": (0.0, 90.0), "study_seeds": 2,
           "study_iterations": 2, "reruns": 2, "top_candidates": 2, "select_walks": 2, "noise_levels": (0.0, 0.5),
           "perturbations": 2, "omni_directions": (22.5,)})
"""``paper``: the 2 x 2 study at 30 seeds per cell and the five directions at 10 seeds (the GPU budget: 48 000 +
15 000 walks of 20 s); ``cpu``: the five directions at 4 seeds, no 2 x 2 study, a shorter noise curve; ``cpu10``:
the same at 10 seeds (the stored directions, ``notebooks/niehaus2007/``); ``claim1``: the 2 x 2 study alone at 60
seeds per cell (96 000 walks, ``notebooks/niehaus2007_claim1/``; at the 42 cm spread of the paired differences that a
first 10-seed run measured, 0.8 power needs about 54); ``smoke``: the tests' (1 s walks)."""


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

# --- claims 2 and 4-7 (issue 40: fixed before the cpu10 re-run of the directions) ---------------------------------
EFFECT_SD = 1.0
"""The effect for the power statement where the paper states none: one sd of the per-seed values beyond the margin
(a one-sided Wilcoxon test over 10 seeds has power 0.88 there, over 30 re-runs 1.0)."""
PAPER_RERUN_MEAN_CM = {0.0: 140.1, 90.0: 89.1, 180.0: 84.1, -45.0: 89.47, -135.0: 70.87}
"""Table III: the mean of the 30 re-runs of each direction's best set on the real robot (cm)."""
WALKS_SHARE = 0.5
"""A set "walks its way" at half the paper's re-run mean in that direction: issue 40's bar for the Table II 90 deg
set (0.5 x 89 cm), the same for every direction; the intermediate directions at half the smallest mean (70.9 cm)."""

CLAIM_2A = Claim("2a", "the forward run shows \"a steadily rising average level of all particles\" (sec. VII, Fig. 8)",
                 "per seed: Spearman rho of the swarm mean against the iteration (one-sample Wilcoxon)",
                 margin=0.5, effect=EFFECT_SD)
"""Margin 0.5: "steadily" is more than a trend; a rank correlation above 0.5 means most iterations raise the mean
(the bar of the earlier verdict line since issue 23, now the test's null)."""
CLAIM_2B = Claim("2b", "the best forward set walks 150 cm (Table II; its 30 re-runs 140.1 cm, Table III)",
                 "per seed: mean of the 30 noisy re-runs of its robust best (cm; one-sample Wilcoxon)",
                 margin=0.8 * PAPER_RERUN_MEAN_CM[0.0], effect=EFFECT_SD)
"""Margin 0.8 x 140.1 = 112 cm, issue 40's bar for the Table II forward set in our world: "reaches" the paper's walk,
judged on re-walked distance (rule 6). Walking farther does not contradict it (another robot, another floor)."""
SPEED_CM_S, SPEED_MARGIN_CM_S = 17.0, 5.0
CLAIM_2C = Claim("2c", "\"an approximated maximum speed of 17 cm/sec for straight forward walking\" (sec. VII)",
                 "per seed: its robust best walked noise-free, the feet's speed over the last two cycles minus 17 "
                 "(cm/s; TOST)", test="equivalence", alternative="two-sided", margin=SPEED_MARGIN_CM_S)
"""Equivalent within +-5 cm/s (12-22 cm/s, the band the earlier verdict line accepted since issue 23): the paper's
speed is "approximated" (no method given), a third of it is the closest it can be read."""
CLAIM_4A = Claim("4a", "the best sets' values \"lie within the preset borders of the search space\" (sec. VII)",
                 "share of (seed's robust best x free parameter) entries within 1 % of a Table I bound, every "
                 "direction (exact binomial)", test="binomial", alternative="less", margin=0.25)
"""Every value lies inside by construction (the search is confined); what can fail is a search pinned to its borders.
Rate 0.25: under a quarter of the entries on a bound, about twice the paper's own Table II (4 of 28)."""
CLAIM_4B = Claim("4b", "the best 10 % of all test runs of each direction \"form a narrow cluster\" (sec. VII)",
                 "per seed: median over the free parameters of the sd of its best 10 % evaluations / the range "
                 "(one-sample Wilcoxon)", alternative="less", margin=0.1, effect=EFFECT_SD)
"""Judged per direction (``4b (0°)``, ...). Margin 0.1 of the range: a third of a uniform spread's 0.29."""
CLAIM_5 = Claim("5", "every optimised direction walks its way (Table III: 70.9-140.1 cm)",
                "per seed: mean of the 30 noisy re-runs of its robust best (cm; one-sample Wilcoxon)",
                margin=WALKS_SHARE, effect=EFFECT_SD)
"""Judged per direction (``5 (0°)``, ...) against :data:`WALKS_SHARE` x :data:`PAPER_RERUN_MEAN_CM` (:func:`claim_at`)."""
COLLAPSE_RATE = 0.2
CLAIM_6 = Claim("6", "the reported best keeps its walk under 1 % perturbations of every free parameter",
                "perturbed copies (noise-free) scoring under half the best's re-run mean, of all copies (binomial)",
                test="binomial", alternative="less", margin=COLLAPSE_RATE, source="ours")
"""Judged per direction. Rate 0.2: a robust optimum keeps its walk in at least 4 of 5 copies moved by 1 % of the
range (on the robot the trial noise alone put 1 of 30 re-runs under half the mean, Table III -135 deg). The budget's
30 copies can show it (0 of 30: p = 0.002); a rate of 0.1 they could not (0 of 30: p = 0.07)."""
CLAIM_7A = Claim("7a", "linear interpolation of the sets gives omni-directional walking (sec. VII, a joypad demo)",
                 "the interpolated set's 30 noisy walks at an intermediate direction (cm; one-sample Wilcoxon)",
                 margin=WALKS_SHARE * min(PAPER_RERUN_MEAN_CM.values()), effect=EFFECT_SD)
CLAIM_7B = Claim("7b", "interpolating helps: the interpolated set walks farther than the nearest axis's set",
                 "interpolated set's 30 noisy walks vs the nearest axis's set walked at that direction (Mann-Whitney)",
                 test="mann_whitney", margin=0.0, effect=EFFECT_SD, source="ours")
"""7a and 7b are judged per intermediate direction; 7b's margin 0: any gain over the unchanged axis set."""

CLAIMS = (CLAIM_1A, CLAIM_1B, CLAIM_2A, CLAIM_2B, CLAIM_2C, CLAIM3, CLAIM_4A, CLAIM_4B, CLAIM_5, CLAIM_6, CLAIM_7A,
          CLAIM_7B)
"""Every claim, judged on the layer (:func:`.analysis.verdicts`): claim 1 on the 2 x 2 study, the rest on the
directions' folder."""


def claim_at(claim: Claim, where: float) -> Claim:
    """``claim`` judged at one direction ``where`` (deg): its id tagged (``5 (90°)``); claim 5's margin
    :data:`WALKS_SHARE` x that direction's Table III mean (cm)."""
    margin = WALKS_SHARE * PAPER_RERUN_MEAN_CM[float(where)] if claim is CLAIM_5 else claim.margin
    return dataclasses.replace(claim, id=f"{claim.id} ({where:g}°)", margin=margin)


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
    timings={"cpu10": "14 min 35 s through mjxgait study on a quiet 2-core CPU (the five directions, select 58 s, "
                      "evaluation 134 s; native, early stop; the committed numbers reproduced array for array); 24 min "
                      "5 s shared with three other jobs, load average 2-7",
             "claim1": "1 h 32 min through mjxgait study on a quiet 2-core CPU (full-12 16:16, krandom-12 17:34, "
                       "full-20 29:48, krandom-20 28:04; native, early stop, compilation included; the committed "
                       "arrays reproduced); the committed run took 1 h 8 min on a faster 2-core CPU shared with other "
                       "jobs for its first 15 min",
             "smoke": "151 s on a 2-core CPU shared with other jobs, load average 10 (native, compilation included)"},
    after=_after)
