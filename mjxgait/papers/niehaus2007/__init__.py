"""Niehaus, Roefer and Laue (2007), "Gait optimization on a humanoid robot using particle swarm
optimization": SPSO-2006 on the Kondo KHR-1 (:mod:`.experiment`; the walking engine in :mod:`.gait`,
the acceleration walk in :mod:`.fitness`, the study's budgets, arms and claims in :mod:`.study`, the
re-walks of its bests in :mod:`.evaluation`, its analysis in :mod:`.analysis`)."""

from mjxgait.papers.niehaus2007 import analysis, config, fitness, gait, study
from mjxgait.papers.niehaus2007.config import DIRECTIONS, MARGIN_MM, Niehaus2007Config
from mjxgait.papers.niehaus2007.experiment import (ENTRY, N_WALK, NOISE_DEG, RAMP_S, WALK_EXTRA, acceleration_command,
                                                   controller, experiment, geometry, omni_controller, report,
                                                   servo_offsets, space, spso, table2, walk_controller, walk_evaluate,
                                                   walk_fitness, walk_problem, walk_simulator, walk_vector)
from mjxgait.papers.niehaus2007.study import BUDGETS, CELLS, STUDY, Budget

ENTRIES = (ENTRY,)

__all__ = ["BUDGETS", "Budget", "CELLS", "STUDY", "DIRECTIONS", "ENTRIES", "ENTRY", "MARGIN_MM", "N_WALK", "NOISE_DEG", "Niehaus2007Config",
           "RAMP_S", "WALK_EXTRA", "analysis", "acceleration_command", "config", "controller", "experiment",
           "fitness", "gait", "geometry", "omni_controller", "report", "servo_offsets", "space", "spso", "study",
           "table2", "walk_controller", "walk_evaluate", "walk_fitness", "walk_problem", "walk_simulator",
           "walk_vector"]
