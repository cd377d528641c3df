"""Kawai et al., "Throwing Skill Optimization through Synchronization and Desynchronization of Degree
of Freedom" (RoboCup 2012): freeze-and-release search for a humanoid's two-hand throw
(:mod:`.experiment`; the throw in :mod:`.gait`, the landscape and Fig. 6 in :mod:`.study`)."""

from mjxgait.papers.kawai import config, fitness, gait, study
from mjxgait.papers.kawai.config import KawaiConfig
from mjxgait.papers.kawai.experiment import (ENTRY, METHODS, NAMES, PAPER_OPTIMUM, PAPER_OPTIMUM_CM, RELEASE_ORDERS,
                                             experiment, optimizer, problem, pso, report, simulator, space)
from mjxgait.papers.kawai.study import BUDGETS, FIG6_BARS, Budget, fig6, initial_values, landscape, table

ENTRIES = (ENTRY,)

__all__ = ["BUDGETS", "Budget", "ENTRIES", "ENTRY", "FIG6_BARS", "KawaiConfig", "METHODS", "NAMES", "PAPER_OPTIMUM", "PAPER_OPTIMUM_CM",
           "RELEASE_ORDERS", "config", "experiment", "fig6", "fitness", "gait", "initial_values", "landscape",
           "optimizer", "problem", "pso", "report", "simulator", "space", "study", "table"]
