"""The kawai experiment's config (Kawai et al., RoboCup 2012, §4-5)."""

from __future__ import annotations

import dataclasses
from typing import Literal

from mjxgait.config import BaseConfig, param


@dataclasses.dataclass(frozen=True)
class KawaiConfig(BaseConfig):
    iterations: int = 40  # loop length (every method stops itself well before)
    duration: float = param(1.2, ge=0.8, le=600.0)  # simulated time per throw, s (the ball must land: >= 0.8 s)
    trials: int = 2  # throws averaged per evaluation (§4: 2)
    robot: str = "vision4g_throw"
    method: Literal["hc", "pso", "fr_hc", "fr_pso"] = "fr_hc"  # Fig. 6 bar
    release: Literal["shoulder", "waist", "knee"] = "knee"  # the DoF stage 2 releases (fr_* only)
    swarm_size: int = param(8, ge=2)  # PSO particles (§4: 8; §5.1: 20)
    noise_deg: float = param(1.0, ge=0.0)  # per-trial servo calibration offset std, deg (estimate)
    release_open_deg: float = param(10.0, ge=0.0, le=55.0)  # the hands let the ball go this far open, deg (gait.py)
    # the throw's constants: "as_built" (gait.py's choices; release from release_open_deg) or "identified"
    # (identified from Fig. 5/6 by scripts/identify_kawai.py: identified.json; release_open_deg unused)
    world: Literal["as_built", "identified"] = "as_built"
