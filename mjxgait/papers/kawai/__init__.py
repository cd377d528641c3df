"""Kawai et al., "Throwing Skill Optimization through Synchronization and Desynchronization of Degree
of Freedom" (RoboCup 2012): freeze-and-release search for a humanoid's two-hand throw
(:mod:`.experiment`; the throw in :mod:`.gait`, the landscapes and Fig. 6 in :mod:`.landscapes`, the study's
budgets and steps in :mod:`.study`, its claims in :mod:`.claims`, the tables and figures in :mod:`.analysis`)."""

from mjxgait.papers.kawai import analysis, config, fitness, gait, landscapes, study
from mjxgait.papers.kawai.config import KawaiConfig
from mjxgait.papers.kawai.experiment import (ENTRY, METHODS, NAMES, PAPER_OPTIMUM, PAPER_OPTIMUM_CM, RELEASE_ORDERS,
                                             experiment, optimizer, problem, pso, report, simulator, space)
from mjxgait.papers.kawai.landscapes import FIG6_BARS, fig6, initial_values, landscape, table
from mjxgait.papers.kawai.study import BUDGETS, STUDY, Budget

ENTRIES = (ENTRY,)

__all__ = ["BUDGETS", "Budget", "STUDY", "analysis", "landscapes", "ENTRIES", "ENTRY", "FIG6_BARS", "KawaiConfig", "METHODS", "NAMES", "PAPER_OPTIMUM", "PAPER_OPTIMUM_CM",
           "RELEASE_ORDERS", "config", "experiment", "fig6", "fitness", "gait", "initial_values", "landscape",
           "optimizer", "problem", "pso", "report", "simulator", "space", "study", "table"]
