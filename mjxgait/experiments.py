"""``mg.experiments``: the experiment record and builders (:mod:`mjxgait.experiment`) and the registry
(:mod:`mjxgait.registry`) under one public name, for users and the application layer. Papers import
:mod:`mjxgait.experiment`, never this module."""

from mjxgait.experiment import Entry, Experiment, build, gait_problem, gait_report, load_robot, walk_problem
from mjxgait.registry import (ENTRY_POINT_GROUP, available, describe, entries, get, register, register_module,
                              skipped)
from mjxgait.config import ConfigError

__all__ = ["ConfigError", "ENTRY_POINT_GROUP", "Entry", "Experiment", "available", "build", "describe", "entries",
           "gait_problem", "gait_report", "get", "load_robot", "register", "register_module", "skipped",
           "walk_problem"]
