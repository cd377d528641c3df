"""The rong2009 experiment's config (Rong et al. 2009, §4.1-4.3)."""

from __future__ import annotations

import dataclasses
from typing import Literal

from mjxgait import robots
from mjxgait.config import BaseConfig, param


@dataclasses.dataclass(frozen=True)
class Rong2009Config(BaseConfig):
    iterations: int = 30  # §4.3: 30
    duration: float = 5.0  # walk time per evaluation, s (§4.2: 5 s)
    robot: str = "aibo_ers7"
    schedule: Literal["eq7", "eq8"] = "eq7"  # inertia schedule, eq. 7 or eq. 8
    swarm_size: int = param(10, ge=2)  # particles (§4.1: 10)
    fidelity: str = param("shipped", choices=robots.FIDELITIES)  # physics setting (mjxgait.robots.with_fidelity)
