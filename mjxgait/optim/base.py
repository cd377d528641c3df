"""The optimizer protocol shared by every optimizer and wrapper in :mod:`mjxgait.optim`.

An optimizer is an immutable object that holds only its *static* structure (population size,
topology, number of stages) and pure functions over two pytrees, like optax and evosax:

* ``params``: the tunable numbers (inertia, coefficients, temperatures, step sizes), a frozen
  dataclass; ``opt.default_params`` gives the paper's values. A sweep over them is a ``vmap`` over
  stacked params (one compilation), not a new object;
* ``state``: everything that changes during a run; every state has an ``evaluations`` counter.

::

    state = opt.init(key, space, params, x0=None)            # x0 (D,): warm start
    ask, state = opt.ask(key, state, params)                 # ask.x (n, D), ask.mask (n,)
    state, metrics = opt.tell(key, state, ask, fitness, params)   # fitness (n,), maximised, finite
    best_x, best_f = opt.best(state)
    opt.done(state, params)                                  # bool scalar: converged, stop

``n = opt.population_size`` (an int) is the same at every ask. ``ask.mask`` marks the candidates
that count as evaluations (False for padding or a point evaluated before); ``tell`` adds
``sum(mask)`` to ``state.evaluations`` and the loop counts only those. ``metrics`` is the
optimizer's own per-iteration record (a frozen dataclass of scalars); :func:`mjxgait.run` stacks it.
All functions are jittable and vmappable.
"""

from __future__ import annotations

from typing import Any, Protocol, runtime_checkable

import chex
import jax
import jax.numpy as jnp

from mjxgait.space import ParamSpace

PROTOCOL = ("init", "ask", "tell", "best", "done", "population_size", "default_params")


@chex.dataclass(frozen=True)
class Ask:
    """What an optimizer asks to be evaluated."""

    x: jax.Array  # (n, D) candidate search vectors
    mask: jax.Array  # (n,) bool: the candidate counts as an evaluation


@chex.dataclass(frozen=True)
class PopulationMetrics:
    """Per-iteration statistics of an evaluated population (rong2009 Fig. 3)."""

    mean: jax.Array  # () mean fitness of the counted candidates
    best_half_mean: jax.Array  # () mean of the better half of them


@runtime_checkable
class Optimizer(Protocol):
    population_size: int
    default_params: Any

    def init(self, key: jax.Array, space: ParamSpace, params: Any, x0: jax.Array | None = None) -> Any: ...

    def ask(self, key: jax.Array, state: Any, params: Any) -> tuple[Ask, Any]: ...

    def tell(self, key: jax.Array, state: Any, ask: Ask, fitness: jax.Array, params: Any) -> tuple[Any, Any]: ...

    def best(self, state: Any) -> tuple[jax.Array, jax.Array]: ...

    def done(self, state: Any, params: Any) -> jax.Array: ...


def check_optimizer(opt: Any) -> None:
    """Raise TypeError if ``opt`` does not follow the protocol."""
    missing = [m for m in PROTOCOL if not hasattr(opt, m)]
    if missing:
        raise TypeError(f"{type(opt).__name__} is not an optimizer: missing {', '.join(missing)}")
    n = opt.population_size
    if not isinstance(n, int) or isinstance(n, bool) or n < 1:
        raise TypeError(f"{type(opt).__name__}.population_size must be a positive int, got {n!r}")


def population_metrics(fitness: jax.Array, mask: jax.Array | None = None) -> PopulationMetrics:
    """Mean and better-half mean of the counted, finite entries of ``fitness`` (n,)."""
    ok = jnp.isfinite(fitness) if mask is None else mask & jnp.isfinite(fitness)
    count = jnp.sum(ok)
    mean = jnp.sum(jnp.where(ok, fitness, 0.0)) / jnp.maximum(count, 1)
    ranked = jnp.sort(jnp.where(ok, fitness, -jnp.inf))[::-1]
    half = jnp.maximum(count // 2, 1)
    top = jnp.arange(fitness.shape[0]) < half
    best_half = jnp.sum(jnp.where(top & jnp.isfinite(ranked), ranked, 0.0)) / half
    nan = jnp.asarray(jnp.nan, fitness.dtype)
    return PopulationMetrics(mean=jnp.where(count > 0, mean, nan), best_half_mean=jnp.where(count > 0, best_half, nan))


def broadcast_x0(x0: jax.Array | None, dim: int) -> jax.Array | None:
    """A warm start as a (D,) float32 vector, or None."""
    if x0 is None:
        return None
    x0 = jnp.asarray(x0, jnp.float32)
    if x0.shape not in ((), (dim,)):
        raise ValueError(f"x0 must have shape ({dim},), got {x0.shape}")
    return jnp.broadcast_to(x0, (dim,))


def seen_by(opt: Any, state: Any, x: jax.Array, params: Any) -> jax.Array:
    """(n,) bool: the points ``x`` (n, D) that ``opt`` remembers having evaluated (its optional
    ``seen(state, x, params)`` hook, e.g. :class:`~mjxgait.optim.hillclimb.HillClimb`); all False
    for an optimizer without a memory."""
    f = getattr(opt, "seen", None)
    return jnp.zeros(x.shape[:1], bool) if f is None else f(state, x, params)


def carry_memory(opt: Any, fresh: Any, old: Any) -> Any:
    """``fresh`` (a restarted state of ``opt``) with the evaluated-point memory of ``old`` (its
    optional ``carry(fresh, old)`` hook); ``fresh`` unchanged for an optimizer without a memory."""
    f = getattr(opt, "carry", None)
    return fresh if f is None else f(fresh, old)
