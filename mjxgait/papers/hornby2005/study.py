"""The hornby2005 study (Hornby et al. 2005) on the study layer: its budgets, its steps and its claims.

Five experiments (§III: the OPEN-R pace and trot; §IV: the ERS-110 on the regular and the obstructed carpet,
and seeded from the paper's Table II gait), each **one step** of the study (``mjxgait study hornby2005
--budget B``: one folder per step, resumable step by step; :mod:`.steps` says why a step and not a plain
optimizer arm: its record keeps the EA's final state and the re-walks of every seed's best), then the Table
VI analogue over the ERS-110 bests, claim 6's falls of random draws and, where the budget has them, the batch
comparison (ours); a budget may copy the ERS-110 steps and Table VI from a stored folder (``cpu``: the OPEN-R study
re-run after issue 37, nothing of the ERS-110 simulated again). The first step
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
from mjxgait.papers.hornby2005.claims import CLAIMS
from mjxgait.papers.hornby2005.config import Hornby2005Config
from mjxgait.papers.hornby2005.experiment import optimizer
from mjxgait.sim import BACKENDS
from mjxgait.study import Step, Study, StudyBudget, presets, stats
from mjxgait.study.runs_file import device, should_run  # noqa: F401  (the notebook's device line and MJXGAIT_RUN)

__all__ = ["BUDGETS", "Budget", "CLAIMS", "CPU_HOURS", "KEY", "STUDY", "budget", "estimated_cpu_s", "power_at",
           "seeds_for_claims", "steps"]

KEY = 2005
"""The study's PRNG key seed: experiment i runs on ``fold_in(PRNGKey(KEY), i)`` (the earlier code's keys)."""
PART_FIELDS = ("seeds", "evaluations", "duration", "switch_s", "trials", "population", "batch")
STORED = "notebooks/hornby2005"
"""The stored study folder (budget ``paper``), relative to the repository root."""


@dataclasses.dataclass(frozen=True)
class Budget(StudyBudget):
    """What a budget simulates (:data:`BUDGETS`); the OPEN-R runs (§III) and the ERS-110 runs (§IV) have
    their own numbers.

    Attributes:
      seeds / ers_seeds: seeds of each OPEN-R / ERS-110 run (the paper: one run each).
      openr_evaluations / ers_evaluations: counted evaluations per run from the first draw (§IV: 500); the
        loop length follows from them (:func:`.steps.iterations_for`).
      openr_post_fill: > 0: the OPEN-R budget instead counts this many evaluations **after** the initial population
        stood (§III: the pace 330 after its 84 draws, the trot about 600), the same for both arms, each seed done
        there; the loop allows ``pace_fill_draws`` / ``trot_fill_draws`` draws for the fill
        (:func:`.steps.iterations_post_fill`); 0: the stored runs' count from the first draw.
      falls_draws: random draws of the pace and of the trot walked once for claim 6 (0: no ``falls`` step).
      ers_from: a stored study folder whose ERS-110 steps and Table VI are copied, not run again
        (:func:`.steps.copy_step`; "": run them).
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
    openr_post_fill: int = param(0, ge=0)
    pace_fill_draws: int = param(320, ge=1)
    trot_fill_draws: int = param(120, ge=1)
    falls_draws: int = param(0, ge=0)
    ers_from: str = ""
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
        out = {f: getattr(self, "seeds" if (robot, f) == ("openr", "seeds") else f"{robot}_{f}") for f in PART_FIELDS}
        if robot == "openr" and self.openr_post_fill:
            fill = self.pace_fill_draws if "pace" in experiment else self.trot_fill_draws
            out.update(post_fill=self.openr_post_fill, fill_draws=fill)
        return out


def openr_walks(b: Budget, experiment: str) -> int:
    """Walks one OPEN-R step of ``b`` simulates: every iteration walks the EA's whole ask (masked slots and a done
    seed's included: static shapes) x trials, then each best's three re-walks. An upper bound: a checkpointed step
    stops after the chunk in which every seed is done (:func:`mjxgait.loop.run`)."""
    p = b.part(experiment)
    o = steps_.overrides(p["duration"], p["switch_s"], p["trials"], p["population"], p["batch"], p["evaluations"],
                         True, p.get("post_fill", 0), p.get("fill_draws", 0))
    ask = optimizer(Hornby2005Config(population=p["population"], batch=p["batch"])).population_size
    return p["seeds"] * (o["iterations"] * ask * p["trials"] + 3)


_GPU = {"seeds": 100, "openr_evaluations": 500, "openr_gain_dip": True, "openr_post_fill": 600, "falls_draws": 100,
        "ers_evaluations": 500}
_TINY = {"seeds": 2, "openr_evaluations": 8, "openr_duration": 0.3, "openr_switch_s": 0.2, "openr_trials": 1,
         "openr_population": 6, "openr_batch": 2, "openr_gain_dip": True, "ers_seeds": 2, "ers_evaluations": 8,
         "ers_duration": 0.3, "ers_switch_s": 0.2, "ers_trials": 1, "ers_population": 6, "ers_batch": 2,
         "openr_post_fill": 4, "pace_fill_draws": 12, "trot_fill_draws": 6, "falls_draws": 2}
CPU_SEEDS = 6
"""The CPU presets' OPEN-R seeds per arm, from the power calculation: claim 1 asks for 4 (:func:`seeds_for_claims`),
and 6 is the fewest at which a two-sided Wilcoxon test (claims 4, 5, 9) can reach p < 0.05; ``cpu4000`` fits
:data:`CPU_HOURS` at them, the decisive ``cpu8000`` (both arms converged) takes 2 h 17 min (:func:`estimated_cpu_s`;
tests/test_hornby2005_study.py checks both)."""
_CPU = {"seeds": CPU_SEEDS, "openr_gain_dip": True, "openr_post_fill": 600, "falls_draws": 100, "ers_from": STORED,
        "cmp_seeds": 0, "backend": "native"}
BUDGETS = presets(
    Budget, paper={}, full={**_GPU, "cmp_seeds": 0}, gpu=_GPU, cpu=_CPU,
    **{"cpu-long": {**_CPU, "openr_post_fill": 1500}}, cpu4000={**_CPU, "openr_post_fill": 4000},
    cpu8000={**_CPU, "openr_post_fill": 8000},
    gpu330={**_GPU, "seeds": 50, "openr_evaluations": 330, "openr_post_fill": 0},
    tiny={**_TINY, "cmp_seeds": 2, "cmp_evaluations": 8, "cmp_duration": 0.3, "cmp_switch_s": 0.2, "cmp_trials": 2,
          "cmp_batch": 2},
    smoke={**_TINY, "cmp_seeds": 0})
"""``paper``: the stored runs (``notebooks/hornby2005/``: OPEN-R 20 seeds x 200 evaluations, 3 trials of 1 s + 7 s,
population 30, batch 10, without the eq. 1 gain dip; ERS-110 10 seeds x 300 evaluations, the same walks and EA;
the batch comparison 20 seeds x 150 evaluations of 1 s + 4 s walks -- the 2-core CPU run of issue 24, native
MuJoCo, about 1 h 30 min on 2 shared cores); ``full``: the paper's numbers everywhere, OPEN-R 100 seeds (a GPU
job), no batch comparison; ``gpu``: the GPU job (OPEN-R 100 seeds, the paper's, with the dip, both arms 600
evaluations after the fill, the falls step's 100 draws each; ERS-110 10 x 500, the batch comparison); ``cpu``: the
OPEN-R study on a 2-core CPU (native): pace and trot :data:`CPU_SEEDS` seeds x 600 evaluations after
the fill with the dip, the falls step, the ERS-110 runs and Table VI copied from the stored folder (nothing of them
simulated), no batch comparison (measured: 1 h 58 min with the per-period gain rewrite, before the native gain
model; neither arm converged by its 600th evaluation after the fill); ``cpu-long``: ``cpu`` at 1500 evaluations
after the fill (25 min; not converged either); ``cpu4000``: ``cpu`` at 4000 after the fill (the same seeds and
keys, so its first 1500 evaluations are ``cpu-long``'s; the pace converged, the trot not); ``cpu8000``: ``cpu`` at
8000 after the fill, the decisive OPEN-R study (both arms converged; its pace's first 4000 evaluations are
``cpu4000``'s; its trot, a checkpointed step, parts from ``cpu4000``'s at the last float bit,
:class:`mjxgait.study.Step`);
``gpu330``: the 330 s of GPU time issue 24 had (OPEN-R 50 x 330, §III: the pace reached 1020
cm/min after 330); ``tiny``: every step at a CPU test budget; ``smoke``: ``tiny`` without the batch comparison."""


def budget(name: str | None = None) -> Budget:
    """The preset ``name`` of :data:`BUDGETS` (None or empty: ``paper``; the notebook's ``MJXGAIT_BUDGET``)."""
    return STUDY.budget(name)


def steps(b: Budget) -> list[Step]:
    """The study's steps at budget ``b``, in order: the budget record, the five experiments (walks: each
    seed's counted evaluations x trials and its best's re-walks; an OPEN-R run counted after the fill: every
    iteration's whole ask; copied where ``ers_from`` names a folder), claim 6's falls where ``falls_draws`` > 0,
    the Table VI analogue (every ERS-110 best and the Table II gait x 4 surfaces x 3 robots x 3 trials; copied
    with the ERS-110 runs), the batch comparison where ``cmp_seeds`` > 0."""
    out = [Step("budget", steps_.record_budget, {
        "key_seed": KEY, "seeds": b.seeds, "ers_seeds": b.ers_seeds, "openr_evaluations": b.openr_evaluations,
        "ers_evaluations": b.ers_evaluations, "ers_duration": b.ers_duration, "ers_trials": b.ers_trials,
        "ers_population": b.ers_population, "ers_batch": b.ers_batch})]
    for i, e in enumerate(EXPS):
        p = b.part(e)
        if "ers110" in e and b.ers_from:
            out.append(Step(SHORT[e], steps_.copy_step, {"folder": b.ers_from, "step": SHORT[e]}))
            continue
        dip = b.openr_gain_dip if "openr" in e else True
        walks = (openr_walks(b, e) if "openr" in e and b.openr_post_fill
                 else p["seeds"] * (p["evaluations"] * p["trials"] + 3))
        out.append(Step(SHORT[e], steps_.record_experiment, {"name": e, "index": i, "key_seed": KEY, **p,
                                                             "gain_dip": dip, "backend": b.backend}, walks=walks,
                        checkpointed=True))
    if b.falls_draws:
        out.append(Step("falls", steps_.record_falls, {"draws": b.falls_draws, "key_seed": KEY, "duration": b.openr_duration,
                                                       "switch_s": b.openr_switch_s, "gain_dip": b.openr_gain_dip,
                                                       "backend": b.backend}, walks=2 * b.falls_draws))
    if b.ers_from:
        out.append(Step("table6", steps_.copy_step, {"folder": b.ers_from, "step": "table6"}))
    else:
        out.append(Step("table6", steps_.record_table6, {"duration": b.ers_duration, "switch_s": b.ers_switch_s,
                                                         "backend": b.backend}, ("ers110", "ers110-obstructed"),
                        walks=(2 * b.ers_seeds + 1) * 4 * 3 * 3))
    if b.cmp_seeds:
        out.append(Step("batch", steps_.record_batch, {
            "key_seed": KEY, "seeds": b.cmp_seeds, "evaluations": b.cmp_evaluations, "duration": b.cmp_duration,
            "switch_s": b.cmp_switch_s, "trials": b.cmp_trials, "batch": b.cmp_batch, "backend": b.backend},
            walks=2 * b.cmp_seeds * (b.cmp_evaluations * b.cmp_trials + 6)))
    return out


# --- the seeds (power at each claim's effect, ``../shared/STUDY_RULES.md`` rule 4) and the CPU presets' cost -----
CPU_HOURS = 2.0
S_PER_WALK = (4079.6 + 4157.3) / (236178 + 232722)
"""Wall s per simulated OPEN-R walk (1 s + 7 s with eq. 1's gain dip, trial scoring and compilation included):
the ``cpu8000`` run, pace 4079.6 s for 236 178 walks and trot 4157.3 s for 232 722, native MuJoCo on a quiet 2-core
CPU, the longest quiet run and the dearest walk: ``cpu4000`` took 0.0141 s a walk, ``cpu-long`` 0.0155 s (not
quite quiet)."""


def estimated_cpu_s(b: Budget) -> float:
    """An **estimate** of the wall s ``b``'s OPEN-R steps and falls step take on a 2-core CPU (native): their walks
    times :data:`S_PER_WALK`; copied steps cost nothing. An upper bound, as :func:`openr_walks` is."""
    return (sum(openr_walks(b, e) for e in EXPS[:2]) + 2 * b.falls_draws) * S_PER_WALK


def seeds_for_claims(power: float = 0.8, max_n: int = 500) -> dict[str, int | None]:
    """Seeds per arm for ``power`` at each claim's effect (:mod:`.claims`; the two-sided test :func:`mjxgait.study.judge`
    runs, :func:`mjxgait.study.stats.seeds_for_power`); None beyond ``max_n``; claims without an effect are left out."""
    out = {}
    for c in CLAIMS:
        if c.effect is None or c.test not in ("wilcoxon", "mann_whitney"):
            continue
        try:
            out[c.id] = stats.seeds_for_power(c.test, float(c.effect), power, c.alpha, "two-sided", max_n)
        except ValueError:
            out[c.id] = None
    return out


def power_at(n: int) -> dict[str, float]:
    """The power each claim with an effect has at ``n`` seeds per arm (two-sided, :func:`mjxgait.study.stats.power`)."""
    return {c.id: stats.power(c.test, n, float(c.effect), alpha=c.alpha, alternative="two-sided")
            for c in CLAIMS if c.effect is not None and c.test in ("wilcoxon", "mann_whitney")}


def _hm(s: float) -> str:
    return f"{int(s // 3600)} h {int(round(s % 3600 / 60)):02d} min" if s >= 3600 else f"{int(round(s / 60))} min"


STUDY = Study("hornby2005", BUDGETS, steps, claims=CLAIMS,
              description="steady-state EA on the OPEN-R (pace, trot) and the ERS-110 (regular, obstructed, seeded), "
                          "Table VI, batch 1 vs B",
              timings={"paper": "about 1 h 30 min on a 2-core CPU shared with other jobs (native; the stored runs)",
                       "cpu": "1 h 58 min through mjxgait study on a 2-core CPU shared for about half an hour with "
                              "other jobs (pace 58 min, trot 59 min, falls 56 s; native, compilation included), with "
                              "the per-period gain rewrite; estimated "
                              f"{_hm(estimated_cpu_s(BUDGETS['cpu']))} with the gain model",
                       "cpu-long": "25 min 2 s through mjxgait study on a 2-core CPU, quiet but for a one-minute "
                                   "benchmark and a few niced tests (pace 12 min 47 s, trot 11 min 59 s, falls 10 s; "
                                   "native, compilation included)",
                       "cpu4000": "56 min 48 s through mjxgait study on a quiet 2-core CPU (pace 30 min 21 s, trot 26 min "
                                  "15 s, falls 7 s; native, compilation included)",
                       "cpu8000": "2 h 17 min through mjxgait study on a quiet 2-core CPU, over the study rules' "
                                  "2 h (cpu4000 fits): pace 1 h 8 min in one session, trot 1 h 9 min resumed in the "
                                  "next, falls 13 s; native, compilation included",
                       "smoke": "62 s on a 2-core CPU shared with other jobs, load average 1-2 (159 s at load 7; "
                                "native, compile cache warm)"})
