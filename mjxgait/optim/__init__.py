"""Optimizers: ``init / ask / tell / best / done`` over a state pytree (see :mod:`.base`)."""

from mjxgait.optim import schedules
from mjxgait.optim.base import Optimizer, best_half_mean, check_optimizer
from mjxgait.optim.pso import PSO, PSOState

__all__ = ["Optimizer", "PSO", "PSOState", "best_half_mean", "check_optimizer", "schedules"]
