"""Optimizers: ``init / ask / tell / best / done`` (and ``reset / seen``, what wrappers use) over a
state pytree and a params pytree; one base (:class:`Strategy`, :mod:`.base`) keeps the count, the
best and the metrics for every family; wrappers that compose them in any nesting (:mod:`.wrappers`);
any evosax strategy through :func:`from_evosax`."""

from mjxgait.optim import memory, schedules, wrappers
from mjxgait.optim.annealing import (SAMetrics, SAParams, SAState, SimulatedAnnealing, SSAMetrics, SSAParams,
                                     SSAState, StretchedSA, stretch)
from mjxgait.optim.base import (Ask, Optimizer, PopulationMetrics, Record, Strategy, check_composable, check_optimizer,
                                population_metrics)
from mjxgait.optim.evosax_adapter import EvosaxAdapter, from_evosax
from mjxgait.optim.hillclimb import HillClimb, HillClimbMetrics, HillClimbParams, HillClimbState
from mjxgait.optim.policy_gradient import PolicyGradient, PolicyGradientMetrics, PolicyGradientParams, PolicyGradientState
from mjxgait.optim.pso import PSO, PSOMetrics, PSOParams, PSOState
from mjxgait.optim.ssea import SSEAMetrics, SSEAParams, SSEAState, SteadyStateEA
from mjxgait.optim.wrappers import (Wrapper, WrapperState, freeze_and_release, restarts, with_budget, with_candidates,
                                    with_memory, with_patience)

#: Every optimizer family, by name (the contract tests run each).
OPTIMIZERS = {"PSO": PSO, "SteadyStateEA": SteadyStateEA, "SimulatedAnnealing": SimulatedAnnealing,
              "StretchedSA": StretchedSA, "HillClimb": HillClimb, "PolicyGradient": PolicyGradient,
              "from_evosax": from_evosax}

__all__ = ["Ask", "EvosaxAdapter", "Record", "Strategy", "Wrapper", "WrapperState", "check_composable", "memory", "with_memory", "HillClimb", "HillClimbMetrics", "HillClimbParams", "HillClimbState", "OPTIMIZERS",
           "Optimizer", "PSO", "PSOMetrics", "PSOParams", "PSOState", "PolicyGradient", "PolicyGradientMetrics",
           "PolicyGradientParams", "PolicyGradientState", "PopulationMetrics", "SAMetrics", "SAParams", "SAState",
           "SSAMetrics", "SSAParams", "SSAState", "SSEAMetrics", "SSEAParams", "SSEAState", "SimulatedAnnealing",
           "SteadyStateEA", "StretchedSA", "check_optimizer", "freeze_and_release", "from_evosax",
           "population_metrics", "restarts", "schedules", "stretch", "with_budget", "with_candidates", "with_patience", "wrappers"]
