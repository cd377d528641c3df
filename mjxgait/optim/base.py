"""The optimizer protocol shared by every optimizer in :mod:`mjxgait.optim`.

An optimizer is an immutable object holding its *static* structure (population size, topology,
schedule) and four pure functions over a state pytree, like optax/evosax::

    state = opt.init(key, space)          # state: a chex dataclass of arrays
    x, state = opt.ask(key, state)        # x: (opt.population_size, space.dim) candidates
    state = opt.tell(state, x, fitness)   # fitness: (population_size,), maximised, finite
    best_x, best_f = opt.best(state)
    opt.done(state)                       # bool scalar: converged, stop evaluating

Every state has an ``evaluations`` counter (int32 scalar): the number of *real* evaluations so far.
It is maintained by ``tell`` (an optimizer that re-visits points, like hill climbing, counts only
new ones). All of these are jittable and vmappable; :func:`mjxgait.run` scans them.
"""

from __future__ import annotations

from typing import Any, Protocol, runtime_checkable

import jax
import jax.numpy as jnp

from mjxgait.space import ParamSpace


@runtime_checkable
class Optimizer(Protocol):
    population_size: int

    def init(self, key: jax.Array, space: ParamSpace) -> Any: ...

    def ask(self, key: jax.Array, state: Any) -> tuple[jax.Array, Any]: ...

    def tell(self, state: Any, x: jax.Array, fitness: jax.Array) -> Any: ...

    def best(self, state: Any) -> tuple[jax.Array, jax.Array]: ...

    def done(self, state: Any) -> jax.Array: ...


def check_optimizer(opt: Any) -> None:
    """Raise TypeError if ``opt`` does not follow the protocol."""
    missing = [m for m in ("init", "ask", "tell", "best", "done", "population_size") if not hasattr(opt, m)]
    if missing:
        raise TypeError(f"{type(opt).__name__} is not an optimizer: missing {', '.join(missing)}")


def best_half_mean(fitness: jax.Array) -> jax.Array:
    """Mean of the better half of a population (rong2009 Fig. 3, blue line); at least one member."""
    n = fitness.shape[0]
    top = jnp.sort(fitness)[::-1][: max(1, n // 2)]
    return jnp.mean(top)
