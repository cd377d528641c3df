"""The lima study (Lima et al., "Optimization of a humanoid robot gait: multilocal optimization
approach") on the study layer: its budgets, arms and claims.

Two arms, each a standard result folder (``mjxgait study lima --budget B``, :mod:`mjxgait.study.arms`):
``ssa``, the paper's stretched SA (§3), and ``sa``, the control: plain SA with SSA's chains and
schedule at equal walks (:func:`.experiment.control`), every seed of both warm-started at x0 and drawn
from the same key (paired). Once both are complete the study's ``after`` stage (:func:`.rewalks.run`)
walks x0 and every best again, natively: falls, feet vs torso distance, noisy walks, the other backend,
the rigid-joint control (``OUT/rewalks.npz``), then the noise curve (``OUT/noise_curve.npz``). :func:`.records.load_runs` reads the folder back as
one flat record, :mod:`.analysis` computes the tables, verdicts and figures from it. The stored runs
are ``notebooks/lima/`` (budget ``paper6``, converted from the earlier runs file by
``scripts/lima_runs_to_folders.py``, nothing simulated again).

**Budget** (§4: "The solution was obtained after 2942 iterations"): the paper ran one
point-to-point SA chain, 2942 walks in sequence. "The SSA method solves, in each iteration, a global
optimization problem using the simulated annealing (SA) algorithm" (§3; Algorithm 1 step 1: "Find the
solution of problem, x^j, using SA method"): every outer iteration is one whole SA solve from "the initial
control parameter values for SA algorithm", and the paper's one solution took the 2942 walks. So here every outer
iteration is a real anneal of the paper's size: 64 chains side by side x 45 steps, with the first
iteration (x0 in every chain) 2944 walks, the SA's temperature and neighbourhood restarted at t0 / step0
(:class:`mjxgait.optim.StretchedSA`), and a run holds :data:`OUTER` = 3 of them (136 iterations), so the
stopping rule ("for a predefined set of consecutive iterations no other solution is encountered", patience
2) can fire. The control anneals once over the same 136 iterations (equal walks). The stored runs
(``paper6``) predate this: three outer iterations of 15 steps in 46 (:data:`LEGACY`), where SSA found
its best in the first and the control was still improving at step 46 (issue 39). Each chain anneals
45 steps, not 2942 (a sequence of 2942 walks of 4.4 s is hours of GPU time per seed); the ``p2p``
budget runs the paper's layout, one chain of 2942 walks, at a few seeds.
"""

from __future__ import annotations

import dataclasses

from mjxgait.config import ConfigError, param
from mjxgait.papers.lima import rewalks
from mjxgait.papers.lima.config import INTERVAL, MIPSD_ROBOT, REIDENTIFIED_INTERVAL, REIDENTIFIED_ROBOT, walk_duration
from mjxgait.papers.lima.experiment import ENTRY
from mjxgait.papers.lima.rewalks import NOISE_DEG, NOISE_KEY_SEED  # noqa: F401  (the noisy system of the re-walks)
from mjxgait.study import Arm, Claim, Study, StudyBudget, presets, stats
from mjxgait.study.runs_file import device, should_run  # noqa: F401  (the notebook's device line and MJXGAIT_RUN)

__all__ = ["BUDGETS", "Budget", "CLAIM1", "CLAIM2", "CLAIMS", "CLAIM_NOISE", "CLAIM_SA", "KEY_SEED", "LEGACY", "REIDENTIFIED",
           "MARGIN_M", "NOISE_DEG", "NOISE_KEY_SEED", "OUTER", "P2P", "PAPER_F_X0", "PAPER_WALKS", "SD_CLAIM1_GUESS",
           "SD_GUESS_M", "SEEDS",
           "STUDY", "arms", "budget", "layout", "overrides", "seeds_needed", "tost_power"]

#: the PRNG key of every arm's runs (the same key for SSA and the control: paired seeds)
KEY_SEED = 12


def _worlds():
    from mjxgait.papers.lima.world import WORLDS

    return tuple(WORLDS)


SEEDS = 20
"""Seeds per arm of the CPU study: issue 39's floor; the power calculation asks for fewer (:func:`seeds_needed`:
10 for 0.8 at :data:`SD_GUESS_M`), and 20 keep the TOST's power >= 0.8 up to a paired SD of 6.3 mm."""
#: outer iterations a run holds: SSA's first solve and ``patience`` (2) more, so the stopping rule can fire
OUTER = 3
#: the stored runs' layout (``paper6``, before the real anneals): three outer iterations of 15 steps in 46
LEGACY = {"iterations": 46, "steps": 15}
#: the paper's layout (§4): one chain, one SA solve of 2942 walks after x0's (the ``p2p`` budget)
P2P = {"chains": 1, "steps": 2942, "iterations": 2943}


def layout(steps: int) -> dict:
    """``steps`` SA steps per outer iteration and the loop iterations of :data:`OUTER` of them (iteration 0
    walks x0 in every chain)."""
    return {"steps": steps, "iterations": 1 + OUTER * steps}


@dataclasses.dataclass(frozen=True)
class Budget(StudyBudget):
    """One budget of the lima study (§4 gives the paper's: one run of 2942 iterations).

    Attributes:
      seeds: independent SSA runs (and control runs), all in one compiled call per arm.
      chains: SA chains side by side = evaluations per loop iteration.
      iterations: loop iterations (``chains x iterations`` walks per seed at most).
      steps: SA steps per SSA outer iteration (one whole anneal, restarted at t0).
      duration: walk time per evaluation, s.
      control: also run the plain-SA control (same chains, schedule and budget, no stretching).
      noise_trials: noisy re-walks of x0 and of every best (:data:`NOISE_DEG`).
      world: the integration setting (:data:`mjxgait.papers.lima.world.WORLDS`; the stored runs: "shipped").
      robot: the model (the stored runs: the identified MIPSD-like robot; the decisive budgets: the robot
        re-identified at 1 ms, :data:`~mjxgait.papers.lima.config.REIDENTIFIED_ROBOT`).
      interval: the keyframe interval, s (each robot's identified one).
    """

    seeds: int = param(32, ge=1)
    chains: int = param(64, ge=1)
    iterations: int = param(1 + OUTER * 45, ge=1)
    steps: int = param(45, ge=1)
    duration: float = param(4.4, gt=0.0)
    control: bool = True
    noise_trials: int = param(8, ge=1)
    world: str = param("shipped", choices=_worlds)
    robot: str = param(MIPSD_ROBOT, choices=(MIPSD_ROBOT, REIDENTIFIED_ROBOT))
    interval: float = param(INTERVAL, gt=0.0)

    def check(self) -> None:
        if self.iterations < 1 + self.steps:
            raise ConfigError(f"lima budget: {self.iterations} iterations hold no whole outer iteration of "
                              f"{self.steps} steps (at least {1 + self.steps})")


#: the decisive budgets' world: the robot re-identified at 1 ms, its keyframe interval and walk (issue 39)
REIDENTIFIED = {"robot": REIDENTIFIED_ROBOT, "interval": REIDENTIFIED_INTERVAL,
                "duration": walk_duration(REIDENTIFIED_INTERVAL), "world": "converged"}
#: "paper": the GPU study at its full seeds on the re-identified robot at 1 ms, every outer iteration the paper's
#: 2944 walks (64 chains x 45 steps after x0's walks), 3 per run (8704 walks per seed and arm); "paper-fine": the
#: same at 0.5 ms (the other timestep of a dt-dependent verdict); "paper-ssa": "paper" without the control;
#: "cpu20": the CPU study, :data:`SEEDS` seeds per arm, 8 chains x 33 steps per outer iteration (800 walks per
#: seed and arm, 32 000 walks of 4.9 s; resumable; claim 1 is not testable there, at fewer walks than the paper's:
#: "p2p20" and "paper" judge it); "cpu20-fine": the same at 0.5 ms (twice the cost): the two together are the CPU
#: study of both timesteps, sized for about 2 h on 2 cores;
#: "p2p": the paper's layout, one chain of 2942 walks, 4 seeds, SSA alone (2943 walks in sequence); "p2p20": the
#: same at :data:`SEEDS` seeds, claim 1's decisive run (the paper's layout and walks); "paper6": the
#: stored runs (the identified MIPSD-like robot at its 2 ms, the paper's 2944 walks per seed in the :data:`LEGACY`
#: layout, 6 seeds); "smoke": the tests' tiny one (on the re-identified robot)
_CPU = {"seeds": SEEDS, "chains": 8, **layout(33), "noise_trials": 4, **REIDENTIFIED}
BUDGETS = presets(
    Budget, paper=REIDENTIFIED, **{"paper-fine": {**REIDENTIFIED, "world": "fine"}},
    **{"paper-ssa": {**REIDENTIFIED, "control": False}},
    cpu20=_CPU, **{"cpu20-fine": {**_CPU, "world": "fine"}},
    p2p={"seeds": 4, **P2P, "control": False, "noise_trials": 4, **REIDENTIFIED},
    p2p20={"seeds": SEEDS, **P2P, "control": False, "noise_trials": 4, **REIDENTIFIED},
    paper6={"seeds": 6, **LEGACY},
    smoke={"seeds": 2, "chains": 4, "iterations": 3, "steps": 2, **REIDENTIFIED, "duration": 0.5, "noise_trials": 2})


def budget(name: str | None = "paper") -> Budget:
    """The preset ``name`` (the notebook's ``MJXGAIT_BUDGET``; :meth:`mjxgait.study.Study.budget`)."""
    return STUDY.budget(name)


def overrides(b: Budget) -> dict:
    """The lima experiment's config overrides at ``b`` (``build(ENTRY, **...)``); the world only where it
    is not the shipped one, the robot and interval only where they are not the stored runs'."""
    out = {"chains": b.chains, "iterations": b.iterations, "steps": b.steps, "duration": b.duration}
    if b.robot != MIPSD_ROBOT:
        out.update(robot=b.robot, interval=b.interval)
    return out if b.world == "shipped" else {**out, "world": b.world}


def arms(b: Budget) -> list[Arm]:
    """The arms of ``b``: ``ssa``, with ``control`` also ``sa``; the same seeds and key (paired)."""
    out = [Arm("ssa", ENTRY, overrides(b), seeds=b.seeds, key=KEY_SEED, label="SSA")]
    if b.control:
        out.append(Arm("sa", ENTRY, {**overrides(b), "optimizer": "sa"}, seeds=b.seeds, key=KEY_SEED, label="plain SA"))
    return out


# --- the claims (fixed before the runs that decide them; :func:`.analysis.verdicts` judges them) ------------------
PAPER_F_X0 = 0.089202
"""m, f(x0) (§4)."""
PAPER_IMPROVEMENT = 95.0
"""§4: SSA's best walks 95 % further than x0 (0.174 against 0.089 m)."""
PAPER_WALKS = 2944
"""Claim 1's walks per seed: the paper's 2942 (§4) as whole iterations of 64 chains (46 x 64, the first outer
iteration of the ``paper`` budget and the whole of ``paper6``)."""
MARGIN_M = 0.05 * PAPER_F_X0
"""SSA vs SA's equivalence margin, m (4.46 mm), fixed before any re-run: 5 % of the paper's f(x0), about 5 % of
the gain the paper claims (85 mm), and under the spread of one noisy walk of a stored best (median SD 7.8 mm over
its 8 walks at 0.5 deg, ``notebooks/lima/rewalks.npz``): a difference no single walk of the noisy system
resolves."""
SD_GUESS_M = 0.0042
"""The SD of the paired per-seed difference SSA - SA assumed for the power statement before the run: the stored
runs' (4.2 mm over 6 seeds, 2 ms, the :data:`LEGACY` layout)."""

SD_CLAIM1_GUESS = 11.0
"""The SD over seeds of SSA's improvement at the paper's layout assumed for claim 1's power statement, percentage
points: the ``p2p`` pilot's (4 seeds: +80 ... +102 %, fixed before ``p2p20`` ran)."""
CLAIM1 = Claim("1", "SSA improves x0 by 95 % in 2942 iterations (§4: 0.089 -> 0.174 m)",
               f"per seed: SSA's best within {PAPER_WALKS} walks / f(x0) - 1, % (Wilcoxon against +95 %)",
               test="wilcoxon", alternative="greater", margin=PAPER_IMPROVEMENT, effect=10.0 / SD_CLAIM1_GUESS)
"""The power statement (ours) is at a true improvement 10 points off the claim's, in :data:`SD_CLAIM1_GUESS`."""
CLAIM_SA = Claim("SSA vs SA", "SSA and plain SA reach the same best at equal walks (§3 compares them nowhere)",
                 f"per seed: SSA's best minus the control's, m, paired; TOST within ±{1000 * MARGIN_M:.2f} mm, "
                 "Hodges-Lehmann 90 % CI", test="equivalence", alternative="two-sided", margin=MARGIN_M,
                 effect=MARGIN_M / SD_GUESS_M, source="ours")
CLAIM2 = Claim("2", "SSA 'was capable to identify only one solution' (§4)",
               "seeds with exactly one solution at ε = 10°, acceptance 1 cm, of all seeds (binomial against 1/2)",
               test="binomial", alternative="greater", margin=0.5)
CLAIM_NOISE = Claim("noise", "the method works 'even in a noisily system' (§5)",
                    "per seed: the mean of its best's noisy walks minus x0's, m, at each servo-offset SD of "
                    f"{', '.join(f'{d:g}' for d in rewalks.NOISE_LEVELS_DEG)}° (ours; Wilcoxon against 0)",
                    test="wilcoxon", alternative="greater", source="ours")
CLAIMS = (CLAIM1, CLAIM_SA, CLAIM2, CLAIM_NOISE)
"""The study's claims, judged by :func:`mjxgait.study.judge`; none was chosen from the data (the earlier rule words,
"not reproduced" / "partly" / a +25 % threshold, are gone)."""


def tost_power(n: int, claim: Claim = CLAIM_SA) -> float:
    """The TOST's power at ``n`` seeds for a true difference 0 and the claim's effect (margin / SD): at least
    ``2 P - 1``, P the one-sided Wilcoxon's power at the margin (each one-sided test misses with ``1 - P``;
    :func:`mjxgait.study.stats.equivalence_power`)."""
    return stats.equivalence_power(n, float(claim.effect), alpha=claim.alpha)


def seeds_needed(claim: Claim = CLAIM_SA, power: float = 0.8, max_n: int = 500) -> int | None:
    """Seeds per arm for ``power`` of the TOST (:func:`tost_power`: the one-sided Wilcoxon at ``(1 + power) / 2``);
    None beyond ``max_n``."""
    try:
        return stats.seeds_for_power("wilcoxon", float(claim.effect), (1 + power) / 2, claim.alpha, "greater", max_n)
    except ValueError:
        return None


def _after(b: Budget, out, log=print) -> None:
    rewalks.run(b, out, log=log)


STUDY = Study(
    "lima", BUDGETS, arms, CLAIMS,
    description="stretched SA (and a plain-SA control) on a 10-joint humanoid's keyframe gait, bests re-walked",
    timings={"paper6": "SSA 889 s, SA 741 s on a 2-core CPU (native, compilation included; the earlier code, "
                       "the stored runs)",
             "smoke": "44 s wall, 33 s CPU, on a 2-core CPU shared with a long background study (native; the "
                      "re-identified robot at 1 ms; the arms 15 s, the after stage with the noise curve the rest)",
             "cpu20": "27 min 14 s on a 2-core CPU (native, compilation included): SSA 14 min 49 s with some tests "
                      "beside it, SA 10 min 41 s quiet, the after stage 1 min 31 s",
             "p2p20": "50 min 13 s on a 2-core CPU (native, compilation included; about 10 min of it beside tests): "
                      "the arm 49 min 12 s, the after stage 1 min 1 s"},
    after=_after)
