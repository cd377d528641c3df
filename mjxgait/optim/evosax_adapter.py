"""Any evosax strategy (CMA-ES, OpenES, SNES, PSO, DifferentialEvolution, SimpleGA, ...) as an
mjxgait optimizer.

``mg.optim.from_evosax(strategy)`` wraps an evosax (>= 0.2) strategy instance so it runs in
:func:`mjxgait.run` / :func:`mjxgait.run_seeds` like our own optimizers (it is a
:class:`~mjxgait.optim.base.Strategy`: the base counts, keeps the best and the metrics). What the
adapter does for you (what a plain evosax strategy lacks):

* **bounds** — the strategy searches the unit box ``u in [0, 1]^D``: its samples are clipped
  into the box (repaired) and ``x = lower + u (upper - lower)`` is evaluated;
* **tell from ask.x** — the strategy is told the evaluated points ``ask.x`` (mapped back to the
  unit box), not its own stored samples: the repaired population (told the raw samples, CMA-ES
  ended 0.5-1 off a target near a bound, where the fitness of the clipped points is flat), and
  whatever a wrapper rewrote (freeze-and-release ties) — the strategy learns from what was scored;
* **maximisation** — evosax minimises: it is told ``-fitness``; a non-finite fitness (a sanitised
  invalid candidate) is told as worse than every finite one;
* **population-based strategies** (evosax's ``PopulationBasedAlgorithm``: PSO, DE, GAs, whose
  ``init`` needs an *evaluated* population): the first ask is an initial population uniform in the
  initial range (``x0``, if given, replaces member 0), and the strategy is initialised from it and
  its fitness at the first tell; distribution-based strategies (CMA-ES, ...) start in the space's
  initial box: from the mean ``x0`` or, without one, from a point drawn uniformly in the initial
  box with the run's key (each seed of :func:`mjxgait.run_seeds` its own start, as a population
  method's seeds start from their own random populations), with the step ``std_init`` x the
  initial box's width (the mean over coordinates of ``init_upper - init_lower`` in box widths:
  0.3 of it by default, about the spread of a population drawn uniformly in it; where the initial
  box is the whole box, ``std_init`` as given);
* **metrics** — :class:`EvosaxMetrics`: the population statistics of every family, the
  strategy's step size ``sigma`` (its state's ``std``, mean over coordinates; CMA-ES's sigma) and
  ``spread`` (the largest per-coordinate search std, ``std * sqrt(diag C)`` where the state has a
  covariance ``C``), both in units of the box width (NaN for a strategy without ``std``), and
  evosax's own metrics dict as ``metrics.evosax`` (as evosax computes it: of ``-fitness``,
  solutions in the unit box); :func:`mjxgait.run` stacks them per iteration (the sigma trace);
* **convergence** — ``done`` is true once ``spread < spread_tol`` (default ``1e-7`` of the box
  width: below float32's resolution of the unit box no sample moves; Hansen's TolX criterion for
  CMA-ES) or the spread is no longer finite; the loop then stops counting evaluations. A
  strategy without ``std`` (DE, GAs) never reports done;
* **records** — the evaluation count and the best candidate ever evaluated (the base's).

``default_params`` are the strategy's own params (a pytree: a sweep over, e.g., ``std_init`` is a
vmap), with ``std_init`` set to ``std_init`` (default 0.3 of the box width) where the strategy has
one. evosax is an optional dependency: ``pip install mjxgait[evosax]``.
"""

from __future__ import annotations

import dataclasses
import inspect
from typing import Any

import chex
import jax
import jax.numpy as jnp

from mjxgait.optim.base import Ask, PopulationMetrics, Record, Strategy, check_positive, fresh_record
from mjxgait.space import Bounds


@chex.dataclass(frozen=True)
class EvosaxState(Record):
    inner: Any  # the evosax strategy's state
    initial: jax.Array  # (n, D) population-based: the initial population (unit box); else unused
    iteration: jax.Array  # () int32


@chex.dataclass(frozen=True)
class EvosaxMetrics(PopulationMetrics):
    sigma: jax.Array  # () the strategy's std after this tell (mean over coordinates), box widths; NaN: none
    spread: jax.Array  # () largest per-coordinate search std (std * sqrt(diag C)), box widths; NaN: none
    evosax: Any  # the strategy's own metrics dict (evosax's values: of -fitness, in the unit box)


def _sigma_spread(inner, dtype) -> tuple[jax.Array, jax.Array]:
    """(sigma, spread) of an evosax state: its ``std`` (mean) and the largest per-coordinate std."""
    std = getattr(inner, "std", None)
    if std is None:
        nan = jnp.asarray(jnp.nan, dtype)
        return nan, nan
    std = jnp.asarray(std, dtype)
    per = std
    cov = getattr(inner, "C", None)
    if cov is not None and jnp.ndim(cov) == 2:
        per = std * jnp.sqrt(jnp.maximum(jnp.diagonal(jnp.asarray(cov, dtype)), 0.0))
    return jnp.mean(std), jnp.max(per)


def _population_based(strategy) -> bool:
    """Whether ``strategy.init`` takes an evaluated population (evosax's population-based family)."""
    try:
        return "population" in inspect.signature(strategy.init).parameters
    except (TypeError, ValueError):
        return False


@dataclasses.dataclass(frozen=True, eq=False)
class EvosaxAdapter(Strategy):
    """An evosax strategy behind the ``init / ask / tell`` protocol (see the module docstring)."""

    strategy: Any
    std_init: float | None = 0.3
    spread_tol: float | None = 1e-7

    Metrics = EvosaxMetrics

    def __post_init__(self):
        for name in ("init", "ask", "tell", "default_params", "population_size"):
            if not hasattr(self.strategy, name):
                raise TypeError(f"from_evosax needs an evosax strategy instance (missing {name!r}), "
                                f"got {type(self.strategy).__name__}")
        if self.std_init is not None:
            check_positive("from_evosax std_init", self.std_init)
        if self.spread_tol is not None:
            check_positive("from_evosax spread_tol", self.spread_tol)

    @property
    def population_based(self) -> bool:
        return _population_based(self.strategy)

    @property
    def population_size(self) -> int:
        return int(self.strategy.population_size)

    @property
    def default_params(self):
        p = self.strategy.default_params
        if self.std_init is not None and hasattr(p, "std_init"):
            p = p.replace(std_init=jnp.asarray(self.std_init, jnp.asarray(p.std_init).dtype))
        return p

    @staticmethod
    def _to_u(x, b: Bounds):
        return jnp.clip((x - b.lower) / (b.upper - b.lower), 0.0, 1.0)

    @staticmethod
    def _to_x(u, b: Bounds):
        return jnp.clip(b.lower + u * (b.upper - b.lower), b.lower, b.upper)

    def _init(self, key, b, params, x0) -> EvosaxState:
        n, d = self.population_size, b.lower.shape[0]
        dtype = b.lower.dtype
        k_start, key = jax.random.split(key)
        narrowed = jnp.any((b.init_lower > b.lower) | (b.init_upper < b.upper))
        if x0 is None:  # a start of this run's own, uniform in the initial box
            start = jax.random.uniform(k_start, (d,), dtype, minval=b.init_lower, maxval=b.init_upper)
        else:
            start = jnp.clip(x0.astype(dtype), b.lower, b.upper)
        if self.population_based:
            k_pop, k_init = jax.random.split(key)
            pop = jax.random.uniform(k_pop, (n, d), dtype, minval=b.init_lower, maxval=b.init_upper)
            if x0 is not None:
                pop = pop.at[0].set(start)
            initial = self._to_u(pop, b)
            # a state of the right structure; the first tell initialises it from the scored population
            inner = self.strategy.init(k_init, initial, jnp.zeros((n,), dtype), params)
        else:
            initial = jnp.zeros((n, d), dtype)
            inner = self.strategy.init(key, self._to_u(start, b), self._initial_step(params, b, narrowed))
        return EvosaxState(inner=inner, initial=initial, iteration=jnp.zeros((), jnp.int32), **fresh_record(b))

    @staticmethod
    def _initial_step(params, b: Bounds, narrowed):
        """``params`` with ``std_init`` (box widths) scaled by the initial box's width: the mean over
        coordinates of ``(init_upper - init_lower) / (upper - lower)`` (left as given, bit for bit,
        where the initial box is the whole box)."""
        if not hasattr(params, "std_init"):
            return params
        std = jnp.asarray(params.std_init)
        width = b.upper - b.lower
        ratio = jnp.mean(jnp.where(width > 0, (b.init_upper - b.init_lower) / jnp.where(width > 0, width, 1), 1))
        ratio = ratio.astype(std.dtype)
        return params.replace(std_init=jnp.where(narrowed, std * ratio, std))

    def _ask(self, key, state: EvosaxState, params):
        b = state.bounds
        u, inner = self.strategy.ask(key, state.inner, params)
        u = jnp.clip(u, 0.0, 1.0).astype(b.lower.dtype)
        if self.population_based:
            first = state.iteration == 0
            u = jnp.where(first, state.initial, u)
            inner = jax.tree.map(lambda a, c: jnp.where(first, a, c), state.inner, inner)
        x = self._to_x(u, b).astype(b.lower.dtype)
        return Ask(x=x, mask=jnp.ones((x.shape[0],), bool)), state.replace(inner=inner)

    def _tell(self, key, state: EvosaxState, ask: Ask, fitness, params):
        ok = jnp.isfinite(fitness)
        worst = jnp.max(jnp.where(ok, -fitness, -jnp.inf))
        loss = jnp.where(ok, -fitness, jnp.where(jnp.isfinite(worst), worst + 1.0, 1.0))
        u = self._to_u(ask.x.astype(state.bounds.lower.dtype), state.bounds)  # the evaluated points
        inner, metrics = self.strategy.tell(key, u, loss, state.inner, params)
        if self.population_based:
            started = self.strategy.init(key, u, loss, params)
            inner = jax.tree.map(lambda a, c: jnp.where(state.iteration == 0, a, c), started, inner)
        sigma, spread = _sigma_spread(inner, state.best_f.dtype)
        return (state.replace(inner=inner, iteration=state.iteration + 1),
                {"sigma": sigma, "spread": spread, "evosax": metrics})

    def done(self, state: EvosaxState, params) -> jax.Array:
        """Converged: the search spread fell below ``spread_tol`` box widths, or is not finite."""
        del params
        if self.spread_tol is None or getattr(state.inner, "std", None) is None:
            return jnp.zeros((), bool)
        _, spread = _sigma_spread(state.inner, state.best_f.dtype)
        return (state.iteration > 0) & ((spread < self.spread_tol) | ~jnp.isfinite(spread))


def from_evosax(strategy, *, std_init: float | None = 0.3, spread_tol: float | None = 1e-7) -> EvosaxAdapter:
    """Wrap an evosax strategy instance (``spread_tol=None``: never report convergence), e.g.
    ``from_evosax(evosax.algorithms.CMA_ES(population_size=16, solution=jnp.zeros(D)))`` or
    ``from_evosax(evosax.algorithms.DifferentialEvolution(population_size=8, solution=jnp.zeros(D)))``."""
    return EvosaxAdapter(strategy, std_init, spread_tol)
