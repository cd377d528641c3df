"""The lima experiment's config (Lima et al. §3-4; the choices the paper leaves open are marked)."""

from __future__ import annotations

import dataclasses

from mjxgait import robots
from mjxgait.config import BaseConfig, ConfigError, param
from mjxgait.papers.lima.gait import LIMA_COLUMNS

_POSITIVE = {"gt": 0.0}


@dataclasses.dataclass(frozen=True)
class LimaConfig(BaseConfig):
    iterations: int = 100  # loop iterations: chains x iterations evaluations at most
    duration: float = 3.3  # walk time per evaluation, s (start transition + one cycle)
    robot: str = "simtwo_humanoid10"
    alpha: float = param(2.0, **_POSITIVE)  # bounds x0 +- alpha, degrees (§4)
    interval: float = param(0.3, **_POSITIVE)  # s between keyframes (not in the paper)
    chains: int = param(32, ge=1)  # SA chains per iteration (evaluations per iteration)
    steps: int = param(40, ge=1)  # SA steps per SSA outer iteration
    max_solutions: int = param(4, ge=1)  # SSA's static solution store
    patience: int = param(2, ge=1)  # SSA stops after this many outer iterations without a new solution
    t0: float = param(0.01, **_POSITIVE)  # initial SA temperature, m
    t_final: float = param(1e-4, **_POSITIVE)  # final SA temperature, m
    step0: float = param(0.1, **_POSITIVE)  # initial neighbour std, fraction of the 2 alpha range (0.4 degree)
    step_final: float = param(0.02, **_POSITIVE)  # final neighbour std (0.08 degree)
    delta1: float = param(100.0, **_POSITIVE)  # eq. 2 (§4)
    delta2: float = param(1.0, **_POSITIVE)  # eq. 1 (§4)
    kappa: float = param(1e-3, **_POSITIVE)  # eq. 1 (§4)
    epsilon: float = param(2.0, **_POSITIVE)  # radius of V_eps, degrees (Euclidean over D = 100)
    accept_tol: float = param(0.01, gt=0.0, inf=True)  # a new solution must be within 1 cm of the best known
    fall_tilt_deg: float = param(45.0, **_POSITIVE)  # fallen when the torso tilts more than this

    def check(self):
        missing = sorted(set(LIMA_COLUMNS) - set(robots.load(self.robot).joint_names))
        if missing:
            raise ConfigError(f"LimaConfig.robot: {self.robot} lacks the joints {missing} of the lima gait")
