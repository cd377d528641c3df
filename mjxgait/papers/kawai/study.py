"""The kawai study on the study layer: its budgets, its steps and its claims (Kawai et al., RoboCup 2012).

The paper ran its optimizers offline on one exhaustive 512-point table of real throws (§4). The study
records ``seeds`` independent landscapes of the simulated throw (each timing thrown ``trials`` times with
its own trial noise), runs every Fig. 6 bar on each of them with both trial counts, the synchronised
stage alone, HC and FR-HC live in simulation, the release-model sweep, the noiseless falls and the
servo/ball sensitivity. None of them is a single optimizer run on one problem — the bars are many
optimizers on many tables in one compilation (:func:`.landscapes.fig6_tables`) — so every part is a
:class:`mjxgait.study.Step` (``mjxgait study kawai --budget paper``: one folder per step,
resumable step by step; :mod:`.landscapes` holds the step functions and :func:`.landscapes.load_runs`
reads the folder back). :mod:`.analysis` computes the tables, verdicts and figures, and
:mod:`.claims` declares and judges the claims, each on one world (``targets`` is its world check).
"""

from __future__ import annotations

import dataclasses

from mjxgait.config import ConfigError, param
from mjxgait.papers.kawai import landscapes as runs_
from mjxgait.papers.kawai.claims import CLAIMS
from mjxgait.sim import BACKENDS
from mjxgait.study import Step, Study, StudyBudget, presets
from mjxgait.study.runs_file import should_run  # noqa: F401  (the notebook's MJXGAIT_RUN)

__all__ = ["BUDGETS", "Budget", "CLAIMS", "STUDY", "budget", "steps"]

N_TIMINGS = 512  # 8 x 8 x 8 integer timings (§4)


@dataclasses.dataclass(frozen=True)
class Budget(StudyBudget):
    """One budget of the kawai study (§4-5 give the paper's numbers).

    Attributes:
      seeds: independently recorded landscapes (512 timings x ``trials``, one batch each, its own trial
        noise); every offline verdict is taken on each of them.
      trials: throws averaged per evaluation (§4: 2).
      iterations: loop length of every offline run (every method stops itself well before).
      pso_runs: FR-PSO (and stage-1 PSO) runs per initial value (§4: 10).
      random_starts: plain (existing) PSO runs from random integer starts (§4: 80).
      live_iterations: iterations of the live HC / FR-HC runs in simulation; 0 skips them.
      release_sweep: hand openings (deg, comma-separated) of the release-model sensitivity table; "" skips it.
      sensitivity: re-throw the synchronised curve with the estimated servo / ball constants changed.
      sync_stage: run the synchronised stage alone (§5.1's explanation of PSO's shortfall).
      falls: throw all 512 timings once without noise and record whether and when the robot falls.
      bars: the Fig. 6 bars to run (comma-separated labels of :data:`.landscapes.FIG6_BARS`, or "all").
      backend: the simulator backend ("auto": native MuJoCo on the CPU, MJX on a GPU).
    """

    seeds: int = param(5, ge=1)
    trials: int = param(2, ge=1)
    iterations: int = param(40, ge=1)
    pso_runs: int = param(10, ge=1)
    random_starts: int = param(80, ge=1)
    live_iterations: int = param(25, ge=0)
    release_sweep: str = ",".join(f"{a:g}" for a in runs_.RELEASE_SWEEP)
    sensitivity: bool = True
    sync_stage: bool = True
    falls: bool = True
    bars: str = "all"
    backend: str = param("auto", choices=BACKENDS)

    @property
    def landscapes(self) -> int:
        return self.seeds

    @property
    def openings(self) -> list[float]:
        """:attr:`release_sweep` as numbers (deg)."""
        return [float(a) for a in self.release_sweep.split(",")] if self.release_sweep.strip() else []

    def check(self) -> None:
        try:
            runs_.bar_rows(self.bars)
            openings = self.openings
        except ValueError as e:
            raise ConfigError(f"kawai Budget: {e}") from None
        if any(not 0.0 <= a <= 55.0 for a in openings):
            raise ConfigError(f"kawai Budget.release_sweep must hold openings in [0, 55] deg, got {self.release_sweep!r}")


#: "paper": the budget the committed notebook ran at; "smoke": the tiny one of the tests; "tiny": every step tiny
BUDGETS = presets(
    Budget, paper={},
    smoke={"seeds": 1, "trials": 1, "iterations": 12, "pso_runs": 1, "random_starts": 4, "live_iterations": 0,
           "release_sweep": "", "sensitivity": False, "sync_stage": False, "falls": False, "bars": "HC,FR-HC knee,PSO N=8"},
    tiny={"seeds": 2, "trials": 1, "iterations": 6, "pso_runs": 1, "random_starts": 2, "live_iterations": 2,
          "release_sweep": "0,10", "bars": "HC,FR-HC knee,PSO N=8,PSO N=20,FR-PSO knee"})


def budget(name: str | None = "paper") -> Budget:
    """The preset ``name`` (the notebook's ``MJXGAIT_BUDGET``; :meth:`mjxgait.study.Study.budget`)."""
    return STUDY.budget(name)


def steps(b: Budget) -> list[Step]:
    """The study's steps at budget ``b``, in order; each step's walks are the throws it simulates (the
    offline bars and the stage-1 runs read the recorded tables and simulate none)."""
    sim = {"trials": b.trials, "backend": b.backend}
    out = [Step("landscapes", runs_.record_landscapes, {"landscapes": b.seeds, **sim},
                walks=b.seeds * N_TIMINGS * b.trials)]
    if b.openings:
        out.append(Step("release", runs_.record_release, {"sweep": b.openings, **sim}, ("landscapes",),
                        walks=len(b.openings) * N_TIMINGS * b.trials))
    if b.falls:
        out.append(Step("falls", runs_.record_falls, sim, walks=N_TIMINGS))
    if b.sensitivity:
        out.append(Step("sensitivity", runs_.record_sensitivity, sim, walks=8 * 8 * b.trials))
    out.append(Step("bars", runs_.record_bars, {"iterations": b.iterations, "pso_runs": b.pso_runs,
                                                 "random_starts": b.random_starts, "bars": b.bars}, ("landscapes",)))
    if b.sync_stage:
        out.append(Step("sync_stage", runs_.record_sync_stage, {"iterations": b.iterations, "pso_runs": b.pso_runs},
                        ("landscapes",)))
    if b.live_iterations > 0:  # HC evaluates at most 27 timings an iteration, each thrown `trials` times
        out.append(Step("live", runs_.record_live, {"live_iterations": b.live_iterations, **sim}, ("landscapes",),
                        walks=2 * 8 * b.live_iterations * 27 * b.trials))
    return out


STUDY = Study("kawai", BUDGETS, steps, claims=CLAIMS,
              description="freeze-and-release throw timing: landscapes, Fig. 6 bars offline, live runs (Kawai et al. 2012)",
              timings={"smoke": "49 s on a 2-core CPU shared with other jobs (native, compile cache warm)",
                       "tiny": "181 s on a 2-core CPU shared with other jobs (native, compile cache warm)",
                       "paper": "3 min 10 s on a quiet 2-core CPU through mjxgait study (native, compilation "
                                "included; its README blocks equal the stored runs', which took about 39 min in three "
                                "parts with an earlier version, shared with other jobs)"})
