"""The hornby2005 study (Hornby et al. 2005) on the study layer: its budgets, its steps and its claims.

Five experiments (§III: the OPEN-R pace and trot; §IV: the ERS-110 on the regular and the obstructed carpet,
and seeded from the paper's Table II gait), each **one step** of the study (``mjxgait study hornby2005
--budget B``: one folder per step, resumable step by step; :mod:`.steps` says why a step and not a plain
optimizer arm: its record keeps the EA's final state and the re-walks of every seed's best), then the Table
VI analogue over the ERS-110 bests and, where the budget has one, the batch comparison (ours). The first step
records the budget and the device. :func:`.records.load_runs` reads a study folder back into the flat record
that :mod:`.analysis` computes the tables, claims' statistics, verdicts, text and figure from. The stored runs
are ``notebooks/hornby2005/`` (budget ``paper``), converted from the earlier runs file by
``scripts/hornby2005_runs_to_folders.py``, nothing simulated again.
"""

from __future__ import annotations

import dataclasses

from mjxgait.config import param
from mjxgait.papers.hornby2005 import steps as steps_
from mjxgait.papers.hornby2005.analysis import EXPS, SHORT
from mjxgait.sim import BACKENDS
from mjxgait.study import Claim, Step, Study, StudyBudget, presets
from mjxgait.study.runs_file import device, should_run  # noqa: F401  (the notebook's device line and MJXGAIT_RUN)

__all__ = ["BUDGETS", "Budget", "CLAIMS", "KEY", "STUDY", "budget", "steps"]

KEY = 2005
"""The study's PRNG key seed: experiment i runs on ``fold_in(PRNGKey(KEY), i)`` (the earlier code's keys)."""
PART_FIELDS = ("seeds", "evaluations", "duration", "switch_s", "trials", "population", "batch")


@dataclasses.dataclass(frozen=True)
class Budget(StudyBudget):
    """What a budget simulates (:data:`BUDGETS`); the OPEN-R runs (§III) and the ERS-110 runs (§IV) have
    their own numbers.

    Attributes:
      seeds / ers_seeds: seeds of each OPEN-R / ERS-110 run (the paper: one run each).
      openr_evaluations / ers_evaluations: counted evaluations per run (§III: ~330-600; §IV: 500); the
        loop length follows from them (:func:`.steps.iterations_for`).
      *_duration: s of walking per trial (§II-C: 7); *_switch_s: s switching into the gait first (§III: 1).
      *_trials: trials per evaluation (§II-C: 3); *_population: EA population (§II-D: 30);
      *_batch: EA steps per iteration (1 = the paper's sequence).
      openr_gain_dip: the OPEN-R runs send eq. 1's gain dip.
      cmp_*: the batch comparison (ours): ERS-110 regular carpet at batch 1 and at ``cmp_batch``,
        ``cmp_seeds`` x ``cmp_evaluations`` evaluations each (0 seeds: not run).
      backend: the simulator backend of every step ("auto": native MuJoCo on the CPU, MJX on a GPU).
    """

    seeds: int = param(20, ge=1)
    openr_evaluations: int = param(200, ge=1)
    openr_duration: float = param(7.0, gt=0.0, le=60.0)
    openr_switch_s: float = param(1.0, ge=0.0, le=10.0)
    openr_trials: int = param(3, ge=1)
    openr_population: int = param(30, ge=1)
    openr_batch: int = param(10, ge=1)
    openr_gain_dip: bool = False
    ers_seeds: int = param(10, ge=1)
    ers_evaluations: int = param(300, ge=1)
    ers_duration: float = param(7.0, gt=0.0, le=60.0)
    ers_switch_s: float = param(1.0, ge=0.0, le=10.0)
    ers_trials: int = param(3, ge=1)
    ers_population: int = param(30, ge=1)
    ers_batch: int = param(10, ge=1)
    cmp_seeds: int = param(20, ge=0)
    cmp_evaluations: int = param(150, ge=1)
    cmp_duration: float = param(4.0, gt=0.0, le=60.0)
    cmp_switch_s: float = param(1.0, ge=0.0, le=10.0)
    cmp_trials: int = param(3, ge=1)
    cmp_batch: int = param(10, ge=1)
    backend: str = param("auto", choices=BACKENDS)

    def part(self, experiment: str) -> dict:
        """The :data:`PART_FIELDS` of ``experiment`` (a name of :data:`.analysis.EXPS` or its short name)."""
        robot = "ers" if "ers110" in experiment else "openr"
        return {f: getattr(self, "seeds" if (robot, f) == ("openr", "seeds") else f"{robot}_{f}") for f in PART_FIELDS}


_GPU = {"seeds": 100, "openr_evaluations": 500, "openr_gain_dip": True, "ers_evaluations": 500}
_TINY = {"seeds": 2, "openr_evaluations": 8, "openr_duration": 0.3, "openr_switch_s": 0.2, "openr_trials": 1,
         "openr_population": 6, "openr_batch": 2, "openr_gain_dip": True, "ers_seeds": 2, "ers_evaluations": 8,
         "ers_duration": 0.3, "ers_switch_s": 0.2, "ers_trials": 1, "ers_population": 6, "ers_batch": 2}
BUDGETS = presets(
    Budget, paper={}, full={**_GPU, "cmp_seeds": 0}, gpu=_GPU, gpu330={**_GPU, "seeds": 50, "openr_evaluations": 330},
    tiny={**_TINY, "cmp_seeds": 2, "cmp_evaluations": 8, "cmp_duration": 0.3, "cmp_switch_s": 0.2, "cmp_trials": 2,
          "cmp_batch": 2},
    smoke={**_TINY, "cmp_seeds": 0})
"""``paper``: the stored runs (``notebooks/hornby2005/``: OPEN-R 20 seeds x 200 evaluations, 3 trials of 1 s + 7 s,
population 30, batch 10, without the eq. 1 gain dip; ERS-110 10 seeds x 300 evaluations, the same walks and EA;
the batch comparison 20 seeds x 150 evaluations of 1 s + 4 s walks -- the 2-core CPU run of issue 24, native
MuJoCo, about 1 h 30 min on 2 shared cores); ``full``: the paper's numbers everywhere, OPEN-R 100 seeds (a GPU
job), no batch comparison; ``gpu``: the issue-24 GPU job (OPEN-R 100 x 500 with the dip, ERS-110 10 x 500, the
batch comparison); ``gpu330``: the 330 s of GPU time issue 24 had (OPEN-R 50 x 330, §III: the pace reached 1020
cm/min after 330); ``tiny``: every step at a CPU test budget; ``smoke``: ``tiny`` without the batch comparison."""


def budget(name: str | None = None) -> Budget:
    """The preset ``name`` of :data:`BUDGETS` (None or empty: ``paper``; the notebook's ``MJXGAIT_BUDGET``)."""
    return STUDY.budget(name)


def steps(b: Budget) -> list[Step]:
    """The study's steps at budget ``b``, in order: the budget record, the five experiments (walks: each
    seed's counted evaluations x trials and its best's re-walks), the Table VI analogue (every ERS-110 best
    and the Table II gait x 4 surfaces x 3 robots x 3 trials), the batch comparison where ``cmp_seeds`` > 0."""
    out = [Step("budget", steps_.record_budget, {
        "key_seed": KEY, "seeds": b.seeds, "ers_seeds": b.ers_seeds, "openr_evaluations": b.openr_evaluations,
        "ers_evaluations": b.ers_evaluations, "ers_duration": b.ers_duration, "ers_trials": b.ers_trials,
        "ers_population": b.ers_population, "ers_batch": b.ers_batch})]
    for i, e in enumerate(EXPS):
        p = b.part(e)
        dip = b.openr_gain_dip if "openr" in e else True
        out.append(Step(SHORT[e], steps_.record_experiment, {"name": e, "index": i, "key_seed": KEY, **p,
                                                             "gain_dip": dip, "backend": b.backend},
                        walks=p["seeds"] * (p["evaluations"] * p["trials"] + 3)))
    out.append(Step("table6", steps_.record_table6, {"duration": b.ers_duration, "switch_s": b.ers_switch_s,
                                                     "backend": b.backend}, ("ers110", "ers110-obstructed"),
                    walks=(2 * b.ers_seeds + 1) * 4 * 3 * 3))
    if b.cmp_seeds:
        out.append(Step("batch", steps_.record_batch, {
            "key_seed": KEY, "seeds": b.cmp_seeds, "evaluations": b.cmp_evaluations, "duration": b.cmp_duration,
            "switch_s": b.cmp_switch_s, "trials": b.cmp_trials, "batch": b.cmp_batch, "backend": b.backend},
            walks=2 * b.cmp_seeds * (b.cmp_evaluations * b.cmp_trials + 6)))
    return out


# --- the claims (the paper's §III-IV and ours; their statistics and verdicts: :mod:`.analysis`) -------------
CLAIMS = (
    Claim("1", "the evolved pace is faster than the evolved trot on the OPEN-R (§III: 1020 vs 650 cm/min)",
          "per seed: the best score after the OPEN-R evaluations, pace vs trot (Mann-Whitney)", test="mann_whitney",
          requires=("the paper's Table I pace walks (world.PACE_WALKS)",)),
    Claim("2", "the gait evolved on the obstructed carpet is more robust on every surface (§IV, Table VI)",
          "per seed's best: mean forward speed over 3 robot variants per surface, obstructed vs regular",
          test="mann_whitney"),
    Claim("3", "the run seeded with the Table II gait does better still (§IV: 900 cm/min)",
          "per seed: the best score on the obstructed carpet after the ERS-110 evaluations, seeded vs unseeded",
          test="mann_whitney"),
    Claim("4", "the robot moves at over 10 m/min (abstract, §III)",
          "per pace seed: its best's re-walked forward speed against 1000 cm/min (Wilcoxon)", margin=1000.0),
    Claim("5", "the evolved gaits beat the hand-built ones (crawl 500-600 cm/min)",
          "per seed: its best's re-walked speed against 600 cm/min, pace and trot (Wilcoxon)", margin=600.0),
    Claim("6", "random pace draws fall more often (§II-D: 84 draws for 30 standing paces)",
          "per seed: the initial draws to fill the population, pace vs trot", test="mann_whitney"),
    Claim("7", "the steps evolved on the obstructed carpet are higher (§IV)",
          "per seed's best: mean of front and rear swing height, obstructed vs regular", test="mann_whitney"),
    Claim("8", "the regular-carpet gaits are halfway between a crawl and a trot (§IV)",
          "regular-run bests in the crawl-trot box against the box's share under the initial draw", test="binomial"),
    Claim("9", "the evolved trot drags a third leg along the ground (§III)",
          "bests with a paw down in >= 90 % of the control steps, trot vs pace (Fisher exact)", test="binomial",
          margin=0.5),
    Claim("10", "batch B reaches the quality of the paper's batch 1 at equal evaluations (ours)",
          "per seed: the final best re-scored on 6 fresh trials, batch B - batch 1, within 10 % of batch 1's median",
          test="equivalence", alternative="two-sided", margin=0.1, source="ours"),
)
"""The claims as the stored verdicts judged them (:func:`.analysis.all_verdicts`: claim 1 "not testable" while
the paper's pace does not walk, the others by the earlier rules, "partly" included); issue 37 re-decides them
by the study rules on re-walked speed."""


STUDY = Study("hornby2005", BUDGETS, steps, claims=CLAIMS,
              description="steady-state EA on the OPEN-R (pace, trot) and the ERS-110 (regular, obstructed, seeded), "
                          "Table VI, batch 1 vs B",
              timings={"paper": "about 1 h 30 min on a 2-core CPU shared with other jobs (native; the stored runs)",
                       "smoke": "62 s on a 2-core CPU shared with other jobs, load average 1-2 (159 s at load 7; "
                                "native, compile cache warm)"})
