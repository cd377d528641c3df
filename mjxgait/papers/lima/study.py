"""The lima study (Lima et al., "Optimization of a humanoid robot gait: multilocal optimization
approach") on the study layer: its budgets, arms and claims.

Two arms, each a standard result folder (``mjxgait study lima --budget B``, :mod:`mjxgait.study.arms`):
``ssa``, the paper's stretched SA (§3), and ``sa``, the control: plain SA with SSA's chains and
schedule at equal walks (:func:`.experiment.control`), every seed of both warm-started at x0 and drawn
from the same key (paired). Once both are complete the study's ``after`` stage (:func:`.rewalks.run`)
walks x0 and every best again, natively: falls, feet vs torso distance, noisy walks, the other backend,
the rigid-joint control (``OUT/rewalks.npz``). :func:`.records.load_runs` reads the folder back as
one flat record, :mod:`.analysis` computes the tables, verdicts and figures from it. The stored runs
are ``notebooks/lima/`` (budget ``paper6``, converted from the earlier runs file by
``scripts/lima_runs_to_folders.py``, nothing simulated again).

**Budget** (§4: "The solution was obtained after 2942 iterations"): the paper ran one
point-to-point SA chain, 2942 walks in sequence. Here a run is 64 chains side by side x 46 steps =
2944 walks (iteration 0 evaluates x0 in every chain): the same number of walks, but each chain
anneals 46 steps instead of 2942 (a sequence of 2942 walks of 4.4 s is 6.5 M dependent physics
steps, hours of GPU time for one seed). SSA's outer iteration is an SA of 15 steps; with
patience 2 the stopping rule ends a run after two outer iterations without a new solution, which
at this budget happens at step 46 when the first SA's result is the only solution (as in the paper).
"""

from __future__ import annotations

import dataclasses

from mjxgait.config import param
from mjxgait.papers.lima import rewalks
from mjxgait.papers.lima.experiment import ENTRY
from mjxgait.papers.lima.rewalks import NOISE_DEG, NOISE_KEY_SEED  # noqa: F401  (the noisy system of the re-walks)
from mjxgait.study import Arm, Claim, Study, StudyBudget, presets
from mjxgait.study.runs_file import device, should_run  # noqa: F401  (the notebook's device line and MJXGAIT_RUN)

__all__ = ["BUDGETS", "Budget", "CLAIMS", "KEY_SEED", "NOISE_DEG", "NOISE_KEY_SEED", "STUDY", "arms", "budget",
           "overrides"]

#: the PRNG key of every arm's runs (the same key for SSA and the control: paired seeds)
KEY_SEED = 12


def _worlds():
    from mjxgait.papers.lima.world import WORLDS

    return tuple(WORLDS)


@dataclasses.dataclass(frozen=True)
class Budget(StudyBudget):
    """One budget of the lima study (§4 gives the paper's: one run of 2942 iterations).

    Attributes:
      seeds: independent SSA runs (and control runs), all in one compiled call per arm.
      chains: SA chains side by side = evaluations per loop iteration.
      iterations: loop iterations (``chains x iterations`` walks per seed at most).
      steps: SA steps per SSA outer iteration.
      duration: walk time per evaluation, s.
      control: also run the plain-SA control (same chains, schedule and budget, no stretching).
      noise_trials: noisy re-walks of x0 and of every best (:data:`NOISE_DEG`).
      world: the integration setting (:data:`mjxgait.papers.lima.world.WORLDS`; the stored runs: "shipped").
    """

    seeds: int = param(32, ge=1)
    chains: int = param(64, ge=1)
    iterations: int = param(46, ge=1)
    steps: int = param(15, ge=1)
    duration: float = param(4.4, gt=0.0)
    control: bool = True
    noise_trials: int = param(8, ge=1)
    world: str = param("shipped", choices=_worlds)


#: "paper": 32 seeds x 46 iterations x 64 chains = 2944 walks per seed (the paper's 2942), 4.4 s walks
#: (start transition + one cycle at the identified 0.4 s interval); "smoke": the tests' tiny one;
#: "cpu": the paper's 46 steps with 16 chains, 2 seeds (14 min natively on 2 busy cores);
#: "cpu6": 46 steps with 8 chains, 6 seeds (the fewest the paired tests take; 4 min on 2 idle cores);
#: "cpu8": 46 steps with 16 chains, 8 seeds (about 12 min there); "paper8": the paper's 2944 walks per seed
#: at 8 seeds (the paired tests' smallest p is 1/128; a 2-core CPU job of about 55 min); "paper6": the same at
#: 6 seeds (the fewest the tests take; the stored runs); "paper-ssa": "paper" without the SA control
BUDGETS = presets(
    Budget, paper={},
    cpu={"seeds": 2, "chains": 16, "noise_trials": 4},
    cpu6={"seeds": 6, "chains": 8, "noise_trials": 4},
    cpu8={"seeds": 8, "chains": 16, "noise_trials": 4},
    paper8={"seeds": 8}, paper6={"seeds": 6}, **{"paper-ssa": {"control": False}},
    smoke={"seeds": 2, "chains": 4, "iterations": 3, "steps": 2, "duration": 0.5, "noise_trials": 2})


def budget(name: str | None = "paper") -> Budget:
    """The preset ``name`` (the notebook's ``MJXGAIT_BUDGET``; :meth:`mjxgait.study.Study.budget`)."""
    return STUDY.budget(name)


def overrides(b: Budget) -> dict:
    """The lima experiment's config overrides at ``b`` (``build(ENTRY, **...)``); the world only where it
    is not the shipped one."""
    out = {"chains": b.chains, "iterations": b.iterations, "steps": b.steps, "duration": b.duration}
    return out if b.world == "shipped" else {**out, "world": b.world}


def arms(b: Budget) -> list[Arm]:
    """The arms of ``b``: ``ssa``, with ``control`` also ``sa``; the same seeds and key (paired)."""
    out = [Arm("ssa", ENTRY, overrides(b), seeds=b.seeds, key=KEY_SEED, label="SSA")]
    if b.control:
        out.append(Arm("sa", ENTRY, {**overrides(b), "optimizer": "sa"}, seeds=b.seeds, key=KEY_SEED, label="plain SA"))
    return out


# --- the claims (fixed before the runs; :mod:`.analysis` gives each its verdict line) --------------------------
PAPER_IMPROVEMENT = 95.0
"""§4: SSA's best walks 95 % further than x0 (0.174 against 0.089 m)."""

CLAIM1 = Claim("1", "SSA improves x0 by 95 % in 2942 iterations (§4: 0.089 -> 0.174 m)",
               "per seed: best / f(x0) - 1 in %, against +95 % (one-sided Wilcoxon signed-rank, 'less' for "
               "not reproduced; holds when not below and the median reaches +95 %)",
               test="wilcoxon", alternative="greater", margin=PAPER_IMPROVEMENT)
CLAIM_SA = Claim("SSA vs SA", "SSA's stretching helps (§3: SSA against SA at equal walks)",
                 "per seed: SSA's best minus the control's (m; paired Wilcoxon, two-sided)",
                 test="wilcoxon", alternative="greater", source="ours")
CLAIM2 = Claim("2", "SSA 'was capable to identify only one solution' (§4)",
               "share of seeds with exactly one solution at ε = 10°, acceptance 1 cm: holds at >= 1/2, "
               "partly when any", test="binomial", alternative="greater", margin=0.5)
CLAIM_NOISE = Claim("noise", "the method works 'even in a noisily system' (§5)",
                    f"per seed: mean of the noisy re-walks ({NOISE_DEG}° servo offsets) of its best minus x0's "
                    "(one-sided Wilcoxon; holds at a median gain of +25 %, ours)", test="wilcoxon",
                    alternative="greater", source="ours")
CLAIMS = (CLAIM1, CLAIM_SA, CLAIM2, CLAIM_NOISE)
"""The study's claims. Their verdict lines are the rules the stored runs were judged by before the move
onto the layer (:func:`.analysis.claim1_verdict`, :func:`.analysis.compare_verdict`,
:func:`.analysis.claim2_verdict`, :func:`.analysis.noise_verdict`); none was chosen from the data."""


def _after(b: Budget, out, log=print) -> None:
    rewalks.run(b, out, log=log)


STUDY = Study(
    "lima", BUDGETS, arms, CLAIMS,
    description="stretched SA (and a plain-SA control) on a 10-joint humanoid's keyframe gait, bests re-walked",
    timings={"paper6": "SSA 889 s, SA 741 s on a 2-core CPU (native, compilation included; the earlier code, "
                       "the stored runs)",
             "smoke": "42 s on a 2-core CPU shared with other jobs (native, compile cache warm; the arms and "
                      "re-walks 18 s)"},
    after=_after)
