"""Niehaus, Roefer and Laue (2007), "Gait optimization on a humanoid robot using particle swarm
optimization": SPSO-2006 on the Kondo KHR-1 (:mod:`.experiment`; the walking engine in :mod:`.gait`,
the acceleration walk in :mod:`.fitness`, the studies in :mod:`.study`)."""

from mjxgait.experiments import Entry
from mjxgait.papers.niehaus2007 import config, fitness, gait, study
from mjxgait.papers.niehaus2007.config import DIRECTIONS, MAX_STEP_MM, Niehaus2007Config
from mjxgait.papers.niehaus2007.experiment import (RAMP_S, acceleration_command, controller, experiment, geometry,
                                                   noise_variants, omni_controller, report, space, spso, table2)
from mjxgait.papers.niehaus2007.study import BUDGETS, STUDY_CELLS, Budget, rerun, run_directions, run_study

ENTRIES = (Entry("niehaus2007", Niehaus2007Config, experiment,
                 "SPSO-2006 acceleration walk on the Kondo KHR-1 (Niehaus et al. 2007)"),)

__all__ = ["BUDGETS", "Budget", "DIRECTIONS", "ENTRIES", "MAX_STEP_MM", "Niehaus2007Config", "RAMP_S", "STUDY_CELLS",
           "acceleration_command", "config", "controller", "experiment", "fitness", "gait", "geometry",
           "noise_variants", "omni_controller", "report", "rerun", "run_directions", "run_study", "space", "spso",
           "study", "table2"]
