"""Hornby et al. (2005), "Autonomous evolution of dynamic gaits with two quadruped robots": the
steady-state EA on the Sony OPEN-R prototype and the ERS-110 (:mod:`.experiment`; the locomotion
modules in :mod:`.gait`, the §II-C trial in :mod:`.fitness`, five experiments as presets in
:mod:`.config`; the study's budgets, steps and claims in :mod:`.study`, what its steps simulate in :mod:`.steps`,
its folder read back by :mod:`.records`, the statistics, tables and verdicts in :mod:`.analysis`)."""

from mjxgait.papers.hornby2005 import analysis, config, fitness, gait, records, steps, study
from mjxgait.papers.hornby2005.config import EXPERIMENTS, PRESETS, Hornby2005Config
from mjxgait.papers.hornby2005.experiment import (ENTRIES, ENTRY, assess, controller, experiment, optimizer, problem, robot_for,
                                                  space, trial_rollout, trial_scores, trial_variants)
from mjxgait.papers.hornby2005.gait import BEST_ERS110, BEST_OPENR_PACE, BEST_OPENR_TROT
from mjxgait.papers.hornby2005.fitness import speed_cm_min, walk_outcome, walk_stats
from mjxgait.papers.hornby2005.analysis import BODY_LENGTH_CM, PAPER, SURFACES
from mjxgait.papers.hornby2005.steps import table6_variants
from mjxgait.papers.hornby2005.study import BUDGETS, Budget

__all__ = ["BEST_ERS110", "BEST_OPENR_PACE", "BEST_OPENR_TROT", "BODY_LENGTH_CM", "BUDGETS", "Budget", "ENTRIES", "ENTRY",
           "EXPERIMENTS", "Hornby2005Config", "PAPER", "PRESETS", "SURFACES", "analysis", "assess", "config", "controller", "experiment",
           "fitness", "gait", "optimizer", "problem", "records", "robot_for", "space", "speed_cm_min", "steps", "study",
           "table6_variants", "trial_rollout", "trial_scores", "trial_variants", "walk_outcome", "walk_stats"]
