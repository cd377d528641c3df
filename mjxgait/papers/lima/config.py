"""The lima experiment's config (Lima et al. §2-4; the choices the paper leaves open are marked).

Defaults: the **MIPSD-like** joint model (§2.2; §5: "used since it allows to obtain more stable
results"; a P servo + series spring, no backlash, no omega_ref loop: :mod:`.world`) on the identified robot (``models/simtwo_humanoid10_mipsd.xml``, models/README.md
"lima"); the rigid-joint ``simtwo_humanoid10`` is a labelled control (``robot=...``). Every SSA
outer iteration is one whole SA solve of the paper's 2942 walks (§3: "The SSA method solves, in each
iteration, a global optimization problem using the simulated annealing (SA) algorithm"; §4: the solution
"was obtained after 2942 iterations") as 64 chains x 45 steps after x0's walks (2944 walks), three per run
(the paper ran one point-to-point chain of 2942 steps, :mod:`mjxgait.papers.lima.study` states the difference).
"""

from __future__ import annotations

import dataclasses

from mjxgait import robots
from mjxgait.config import BaseConfig, ConfigError, param
from mjxgait.papers.lima.gait import LIMA_COLUMNS

_POSITIVE = {"gt": 0.0}


def _worlds():
    from mjxgait.papers.lima.world import WORLDS

    return tuple(WORLDS)


#: the headline joint model (§2.2, §5) and the rigid-joint control
MIPSD_ROBOT, RIGID_ROBOT = "simtwo_humanoid10_mipsd", "simtwo_humanoid10"
#: the identified keyframe interval, s (scripts/identify_lima.py; not in the paper)
INTERVAL = 0.4
#: the robot re-identified in the converged world (issue 39; ``scripts/lima_reidentify_probe.py``, models/README.md
#: "lima"): its own timestep is 1 ms, and on it x0 stands 30 s at floor friction 0.6-2.0, steps (at least half of
#: each sole's forward travel unloaded) and is converged (f(x0) within 2 % of 0.5 ms); the decisive budgets run it
REIDENTIFIED_ROBOT = "simtwo_humanoid10_mipsd_1ms"
#: its identified keyframe interval, s (the same search)
REIDENTIFIED_INTERVAL = 0.4465
#: the robots with a rigid-joint twin of the same geometry (the re-walks' labelled control)
RIGID_TWIN = {MIPSD_ROBOT: RIGID_ROBOT}
#: each lima robot's identified keyframe interval, s
IDENTIFIED_INTERVAL = {MIPSD_ROBOT: INTERVAL, RIGID_ROBOT: INTERVAL, REIDENTIFIED_ROBOT: REIDENTIFIED_INTERVAL}


def robot_config(robot: str = MIPSD_ROBOT, **fields) -> "LimaConfig":
    """The config of ``robot`` at its identified keyframe interval and the walk it sets (``fields`` on top)."""
    interval = IDENTIFIED_INTERVAL[robot]
    return LimaConfig(**{"robot": robot, "interval": interval, "duration": walk_duration(interval), **fields})


def walk_duration(interval: float) -> float:
    """The walk time of one evaluation, s: the start transition + one 10-keyframe cycle (11 intervals)."""
    return round(11 * interval, 6)


@dataclasses.dataclass(frozen=True)
class LimaConfig(BaseConfig):
    iterations: int = 136  # x0, then 3 outer iterations of ``steps`` (the first with x0: 46 x 64 = 2944 walks)
    duration: float = walk_duration(INTERVAL)  # walk time, s: the start transition + one 10-keyframe cycle
    robot: str = MIPSD_ROBOT
    # the integration setting (lima.world.WORLDS): "shipped" = the model's own timestep (2 ms for MIPSD_ROBOT, where
    # the stored runs were made, its gearbox springs not converged; 1 ms for REIDENTIFIED_ROBOT); "converged" = 1 ms;
    # "fine" = 0.5 ms, the convergence check's other timestep (issue 39)
    world: str = param("shipped", choices=_worlds)
    alpha: float = param(2.0, **_POSITIVE)  # bounds x0 +- alpha, degrees (§4)
    interval: float = param(INTERVAL, **_POSITIVE)  # s between keyframes (identified; not in the paper)
    chains: int = param(64, ge=1)  # SA chains per iteration (evaluations per iteration)
    steps: int = param(45, ge=1)  # SA steps per SSA outer iteration: one whole anneal (t0 -> t_final), restarted
    max_solutions: int = param(4, ge=1)  # SSA's static solution store
    patience: int = param(2, ge=1)  # SSA stops after this many outer iterations without a new solution
    t0: float = param(0.01, **_POSITIVE)  # initial SA temperature, m
    t_final: float = param(1e-4, **_POSITIVE)  # final SA temperature, m
    step0: float = param(0.1, **_POSITIVE)  # initial neighbour std, fraction of the 2 alpha range (0.4 degree)
    step_final: float = param(0.02, **_POSITIVE)  # final neighbour std (0.08 degree)
    delta1: float = param(100.0, **_POSITIVE)  # eq. 2 (§4)
    delta2: float = param(1.0, **_POSITIVE)  # eq. 1 (§4)
    kappa: float = param(1e-3, **_POSITIVE)  # eq. 1 (§4)
    # radius of V_eps, degrees (Euclidean over D = 100): two gaits closer than an RMS difference of
    # alpha / 2 = 1 degree per angle are one solution (study.py: the sensitivity table)
    epsilon: float = param(10.0, **_POSITIVE)
    accept_tol: float = param(0.01, gt=0.0, inf=True)  # a new solution must be within 1 cm of the best known
    fall_tilt_deg: float = param(30.0, **_POSITIVE)  # fall onset: the torso tilts beyond this (x0 leans <= 25)
    # "ssa": the paper's SSA (§3); "sa": the study's control, plain SA with SSA's chains and schedule over
    # the whole budget (one annealing of ``iterations`` steps: no stretching, no restarts)
    optimizer: str = param("ssa", choices=("ssa", "sa"))

    def check(self):
        missing = sorted(set(LIMA_COLUMNS) - set(robots.load(self.robot).joint_names))
        if missing:
            raise ConfigError(f"LimaConfig.robot: {self.robot} lacks the joints {missing} of the lima gait")
        if self.duration < self.interval:
            raise ConfigError(f"LimaConfig.duration: {self.duration} s is shorter than one keyframe interval "
                              f"({self.interval} s)")
