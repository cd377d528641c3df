"""The hornby2005 experiments' config (Hornby et al. 2005, §II-§IV) and the five experiments as
presets of it."""

from __future__ import annotations

import dataclasses
from typing import Literal

from mjxgait.config import BaseConfig, ConfigError, param
from mjxgait.papers.hornby2005.gait import HORNBY_READINGS


@dataclasses.dataclass(frozen=True)
class Hornby2005Config(BaseConfig):
    iterations: int = 44  # ~500 evaluations at batch 10 (30 initial + ~11.5 per iteration)
    duration: float = 7.0  # s of walking per trial (§II-C)
    trials: int = 3  # §II-C: fitness = mean of 3 trials
    robot: str = "sony_openr"
    surface: str = "office_carpet"
    gait: Literal["openr-pace", "openr-trot", "ers110"] = "openr-pace"
    obstructed: bool = False  # evolve on the six-rod carpet (§IV)
    seeded: bool = False  # initial population = small perturbations of x0 (§IV)
    population: int = param(30, ge=3)  # §II-D
    batch: int = param(10, ge=1)  # EA steps per iteration on disjoint tournaments (1 = the paper's sequence)
    post_fill: int | None = param(None, ge=1)  # evaluations after the initial population stands (§III: 330 for the pace after its 84 draws); None: the loop's length alone
    reeval_slots: int | None = param(None, ge=1)  # re-evaluations per iteration; None: 2 batch up to batch 3, else batch // 2 + 1
    gain_dip: bool = True  # OPEN-R: send eq. 1's gain dip (False: kp stays at the maximum, the stored runs')
    reading: str = param("plain", choices=tuple(HORNBY_READINGS))  # the locomotion module's unstated semantics: a name of gait.HORNBY_READINGS ("plain": the stored runs')
    switch_s: float = param(1.0, ge=0.0)  # s spent switching into the gait before the timed walk (§III: one second)
    # §II-C: the robot starts within the PSD's reliable range (10-80 cm; beyond it, it crawls closer first):
    # start distance ~ U(d_start_min_cm, d_start_max_cm) per trial (the lower end is our estimate)
    d_start_min_cm: float = param(40.0, gt=20.0)
    d_start_max_cm: float = param(80.0, gt=20.0, le=80.0)
    psd_noise_cm: float = param(2.0, ge=0.0)  # per-reading PSD noise (estimate)
    heading_noise_deg: float = param(2.0, ge=0.0)  # noise of the measured heading error (estimate)
    start_heading_deg: float = param(6.0, ge=0.0)  # §II-C: centred within +-6 deg of the strip: U(-6, 6) per trial
    servo_noise_deg: float = param(1.0, ge=0.0)  # per-trial offset of every servo target, U(-x, x) (estimate)
    friction_jitter: float = param(0.1, ge=0.0, le=0.5)  # per-trial floor friction x U(1 - x, 1 + x) (estimate)

    def check(self):
        name = type(self).__name__
        if 3 * self.batch > self.population:
            raise ConfigError(f"{name}.batch must satisfy 3 * batch <= population, got {self.batch}")
        if self.d_start_min_cm > self.d_start_max_cm:
            raise ConfigError(f"{name}.d_start_min_cm must be <= d_start_max_cm, got {self.d_start_min_cm} > {self.d_start_max_cm}")
        if self.gait != "ers110" and (self.obstructed or self.seeded):
            raise ConfigError(f"{name}.obstructed / seeded are ERS-110 experiments (gait='ers110')")


#: The five experiments of the paper: the config values each fixes.
PRESETS: dict[str, dict] = {
    "hornby2005-openr-pace": dict(gait="openr-pace", robot="sony_openr"),
    "hornby2005-openr-trot": dict(gait="openr-trot", robot="sony_openr"),
    "hornby2005-ers110": dict(gait="ers110", robot="sony_ers110", obstructed=False, seeded=False),
    "hornby2005-ers110-obstructed": dict(gait="ers110", robot="sony_ers110", obstructed=True, seeded=False),
    "hornby2005-ers110-seeded": dict(gait="ers110", robot="sony_ers110", obstructed=True, seeded=True),
}
EXPERIMENTS = tuple(PRESETS)
