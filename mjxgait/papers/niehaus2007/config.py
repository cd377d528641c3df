"""The niehaus2007 experiment's config (Niehaus et al. 2007, sec. VI)."""

from __future__ import annotations

import dataclasses
from typing import Literal

from mjxgait.config import BaseConfig, param

DIRECTIONS: tuple[float, ...] = (0.0, 90.0, 180.0, -45.0, -135.0)
"""The five optimised walk directions (deg; 0 forward, 90 left; sec. VI-B, Fig. 6)."""

MARGIN_MM: dict[float, float] = {0.0: 20.0, 90.0: 5.0, 180.0: 15.0, -45.0: 15.0, -135.0: 10.0}
"""The acceleration walk's increase of the step per level (mm per step, every two walk cycles), per direction.
Forward 20 mm is the paper's (sec. VI-B: "In case of straight ahead walking, the increasing margin was 20 mm");
the others are ours (the paper gives none): backward and the forward diagonal three quarters of it, the backward
diagonal half (a humanoid without hip yaw steps shorter sideways and backward). Sideways 5 mm (issue 40; 10 mm
before) follows the paper's rule for the margin, "chosen in a way that the robot ... increases its step size to end
up at the theoretical maximum step size within the time limit": a sideways step is bounded by the soles meeting
(:func:`.gait.sole_meeting_step_mm`: 44.8 mm for the Table II 90 deg set), and the 8 levels that set's 1.154 s
cycle completes in 20 s end at 40 mm (at 10 mm the set fell at 13 s, 27 cm; ``scripts/niehaus2007_world.py``);
``margin_mm`` overrides them and ``scripts/niehaus2007_sensitivity.py`` scales them."""


@dataclasses.dataclass(frozen=True)
class Niehaus2007Config(BaseConfig):
    iterations: int = 25  # sec. VI-B: 25
    duration: float = 20.0  # acceleration-walk time limit, s (sec. VI-B: 20 s)
    robot: str = "kondo_khr1"
    direction: float = param(0.0, choices=DIRECTIONS)  # desired walk direction, deg
    swarm_size: int = param(12, ge=2)  # sec. VI-A: 12 (or 20)
    topology: Literal["full", "k_random"] = "full"  # sec. VI-A: full (or k-random, K = 3)
    margin_mm: float | None = param(None, gt=0.0, le=50.0)  # step increase per level, mm; None: MARGIN_MM[direction]
    max_step_mm: float | None = param(None, gt=0.0, le=300.0)  # cap on the step, mm; None: none (the paper's rule)
    noise_deg: float = param(0.0, ge=0.0, le=10.0)  # sd of per-rollout servo offsets, deg (0: none; see NOISE_DEG)
    fall_rule: Literal["paper", "zero"] = "paper"  # paper: a fall keeps its distance if > 10 cm; zero: it scores 0
    record_candidates: bool = False  # keep every evaluated set and its fitness in the history (the robust bests)

    @property
    def step_margin_mm(self) -> float:
        return float(MARGIN_MM[self.direction] if self.margin_mm is None else self.margin_mm)
