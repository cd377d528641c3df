"""The niehaus2007 experiment's config (Niehaus et al. 2007, sec. VI)."""

from __future__ import annotations

import dataclasses
from typing import Literal

from mjxgait.config import BaseConfig, param

DIRECTIONS: tuple[float, ...] = (0.0, 90.0, 180.0, -45.0, -135.0)
"""The five optimised walk directions (deg; 0 forward, 90 left; sec. VI-B, Fig. 6)."""

MAX_STEP_MM: dict[float, float] = {0.0: 120.0, 90.0: 60.0, 180.0: 80.0, -45.0: 80.0, -135.0: 60.0}
"""The "theoretical maximum step size" (mm per step) the acceleration walk ends at, per direction.
Forward: 120 mm = 6 increases of the paper's 20 mm margin (7 levels at T = 1.4 s), which is the paper's
17 cm/s at T = 1.4 s. The others are our estimates (the paper gives none): sideways and the backward
diagonal half of it, backward and the forward diagonal two thirds (sideways and backward steps of a
humanoid without hip yaw are shorter); ``max_step_mm`` overrides them."""


@dataclasses.dataclass(frozen=True)
class Niehaus2007Config(BaseConfig):
    iterations: int = 25  # sec. VI-B: 25
    duration: float = 20.0  # acceleration-walk time limit, s (sec. VI-B: 20 s)
    robot: str = "kondo_khr1"
    direction: float = param(0.0, choices=DIRECTIONS)  # desired walk direction, deg
    swarm_size: int = param(12, ge=2)  # sec. VI-A: 12 (or 20)
    topology: Literal["full", "k_random"] = "full"  # sec. VI-A: full (or k-random, K = 3)
    max_step_mm: float | None = param(None, gt=0.0, le=200.0)  # top step, mm; None: MAX_STEP_MM[direction]
    noise_deg: float = param(0.0, ge=0.0, le=10.0)  # sd of per-rollout servo calibration offsets, deg (0: none)
    fall_rule: Literal["paper", "zero"] = "paper"  # paper: a fall keeps its distance if > 10 cm; zero: it scores 0

    @property
    def top_step_mm(self) -> float:
        return float(MAX_STEP_MM[self.direction] if self.max_step_mm is None else self.max_step_mm)
