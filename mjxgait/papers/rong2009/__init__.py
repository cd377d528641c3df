"""Rong et al. (2009), "Quadruped gait optimisation with adaptive PSO": APSO on the Aibo ERS-7
(:mod:`.experiment`; the trot of Table 1 in :mod:`.gait`)."""

from mjxgait.papers.rong2009 import config, fitness, gait, study
from mjxgait.papers.rong2009.config import Rong2009Config
from mjxgait.papers.rong2009.experiment import (ENTRY, INERTIA, INERTIA_KNOTS, apso, controller, experiment,
                                                inertia_eq7, inertia_eq8, space)
from mjxgait.papers.rong2009.study import plot_schedules

ENTRIES = (ENTRY,)

__all__ = ["ENTRIES", "ENTRY", "INERTIA", "INERTIA_KNOTS", "Rong2009Config", "apso", "config", "controller", "experiment",
           "fitness", "gait", "inertia_eq7", "inertia_eq8", "plot_schedules", "space", "study"]
