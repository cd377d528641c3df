"""Hornby et al. (2005), "Autonomous evolution of dynamic gaits with two quadruped robots": the
steady-state EA on the Sony OPEN-R prototype and the ERS-110 (:mod:`.experiment`; the locomotion
modules in :mod:`.gait`, the §II-C trial in :mod:`.fitness`, five experiments as presets in
:mod:`.config`; the notebook's budget, runs, statistics and verdicts in :mod:`.study`)."""

from mjxgait.papers.hornby2005 import config, fitness, gait, study
from mjxgait.papers.hornby2005.config import EXPERIMENTS, PRESETS, Hornby2005Config
from mjxgait.papers.hornby2005.experiment import (ENTRIES, ENTRY, assess, controller, experiment, optimizer, problem, robot_for,
                                                  space, trial_rollout, trial_scores, trial_variants)
from mjxgait.papers.hornby2005.gait import BEST_ERS110, BEST_OPENR_PACE, BEST_OPENR_TROT
from mjxgait.papers.hornby2005.fitness import speed_cm_min, walk_outcome, walk_stats
from mjxgait.papers.hornby2005.study import BODY_LENGTH_CM, BUDGETS, PAPER, SURFACES, Budget, table6_variants

__all__ = ["BEST_ERS110", "BEST_OPENR_PACE", "BEST_OPENR_TROT", "BODY_LENGTH_CM", "BUDGETS", "Budget", "ENTRIES", "ENTRY",
           "EXPERIMENTS", "Hornby2005Config", "PAPER", "PRESETS", "SURFACES", "assess", "config", "controller", "experiment",
           "fitness", "gait", "optimizer", "problem", "robot_for", "space", "speed_cm_min", "study",
           "table6_variants", "trial_rollout", "trial_scores", "trial_variants", "walk_outcome", "walk_stats"]
