"""The optimizer protocol shared by every optimizer and wrapper in :mod:`mjxgait.optim`, and the one
base that implements its bookkeeping.

An optimizer is an immutable object that holds only its *static* structure (population size,
topology, number of stages) and pure functions over two pytrees, like optax and evosax:

* ``params``: the tunable numbers (inertia, coefficients, temperatures, step sizes), a frozen
  dataclass; ``opt.default_params`` gives the paper's values. A sweep over them is a ``vmap`` over
  stacked params (one compilation), not a new object;
* ``state``: everything that changes during a run; every state has an ``evaluations`` counter.

::

    state = opt.init(key, space, params, x0=None)            # space: a ParamSpace; x0 (D,): warm start
    ask, state = opt.ask(key, state, params)                 # ask.x (n, D), ask.mask (n,)
    state, metrics = opt.tell(key, state, ask, fitness, params)   # fitness (n,), maximised
    best_x, best_f = opt.best(state)                         # best counted finite candidate ever told
    opt.done(state, params)                                  # bool scalar: converged, stop
    # what wrappers use (every optimizer here has them; :func:`check_composable`):
    state = opt.reset(key, state, params, x0=None, box=None) # start again (in ``box``: a ParamSpace, or
                                                             # its Bounds, traced arrays a wrapper derives),
                                                             # keeping the count, the best, the memory
    opt.seen(state, x, params)                               # (n,) bool: x evaluated before (memory)

``n = opt.population_size`` (an int) is the same at every ask. ``ask.mask`` marks the candidates
that count as evaluations (False for padding or a point evaluated before); ``tell`` adds
``sum(mask)`` to ``state.evaluations`` and the loop counts only those. ``tell`` works from
``ask.x`` (a wrapper may rewrite the asked points: the told ones are the evaluated ones).
``metrics`` is a frozen dataclass of scalars whose first two fields are always ``mean`` (the mean of
this iteration's counted, finite fitness values) and ``best_half_mean`` (:class:`PopulationMetrics`);
:func:`mjxgait.run` stacks it. All functions are jittable and vmappable.

:class:`Strategy` is the base of every family: it implements ``init / reset / tell / best / done /
seen`` once (evaluation counter, best so far, non-finite fitness, population metrics); a family
writes ``_init`` (its state in a box), ``_ask`` and ``_tell`` (its inner step) only; the base's ``ask``
confines every asked point to the box, once for every family. Family states
derive from :class:`Record` (the bookkeeping fields). The validators (:func:`check_int`, ...) are
the one set every constructor uses.
"""

from __future__ import annotations

import dataclasses
import math
import numbers
from typing import Any, Protocol, runtime_checkable

import chex
import jax
import jax.numpy as jnp
import numpy as np

from mjxgait.space import Bounds, ParamSpace, as_bounds

#: what :func:`mjxgait.run` calls
PROTOCOL = ("init", "ask", "tell", "best", "done", "population_size", "default_params")
#: what a wrapper needs of its inner optimizer besides :data:`PROTOCOL`
COMPOSABLE = PROTOCOL + ("reset", "seen")


# --- validators (the one copy every constructor uses) ------------------------------------------
def check_int(name: str, value, minimum: int = 1) -> int:
    """``value`` as an int; ValueError unless it is an integer (not a bool) ``>= minimum``."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral) or int(value) < minimum:
        raise ValueError(f"{name} must be an integer >= {minimum}, got {value!r}")
    return int(value)


def check_real(name: str, value, lo: float = -math.inf, hi: float = math.inf) -> float:
    """``value`` as a float; ValueError unless it is a number (not a bool, not NaN) in ``[lo, hi]``."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real) or math.isnan(value) \
            or not lo <= float(value) <= hi:
        raise ValueError(f"{name} must be a number in [{lo}, {hi}], got {value!r}")
    return float(value)


def check_positive(name: str, value, *, allow_inf: bool = False) -> float:
    """``value`` as a float; ValueError unless it is a positive finite number (``inf`` allowed with
    ``allow_inf``)."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real) or math.isnan(value) or value <= 0 \
            or (math.isinf(value) and not allow_inf):
        raise ValueError(f"{name} must be a positive {'number' if allow_inf else 'finite number'}, got {value!r}")
    return float(value)


def check_nonneg(name: str, value) -> float:
    """``value`` as a float; ValueError unless it is a finite number ``>= 0``."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real) or not math.isfinite(value) or value < 0:
        raise ValueError(f"{name} must be a finite number >= 0, got {value!r}")
    return float(value)


def check_choice(name: str, value, choices) -> str:
    """``value`` unchanged; ValueError unless it is one of ``choices``."""
    if value not in choices:
        raise ValueError(f"unknown {name} {value!r}; choose from {tuple(choices)}")
    return value


#: Allowed values of the hyperparameters of each params class: field -> (lo, hi, lo_open), checked
#: on concrete params before a run is traced (:func:`check_param_values`); each family registers its own.
PARAM_RANGES: dict[type, dict[str, tuple[float, float, bool]]] = {}


def check_param_values(params, where: str = "params") -> None:
    """ValueError naming the field when concrete ``params`` hold a NaN anywhere or a value outside the
    range its family registered in :data:`PARAM_RANGES` (e.g. ``t0 <= 0``, ``vmax_fraction < 0``):
    such values would otherwise run silently into NaN states. Tracers (params inside a jit) are skipped."""
    if isinstance(params, jax.core.Tracer):
        return
    if dataclasses.is_dataclass(params) and not isinstance(params, type):
        ranges = PARAM_RANGES.get(type(params), {})
        for f in dataclasses.fields(params):
            value = getattr(params, f.name)
            check_param_values(value, f"{where}.{f.name}")
            if f.name in ranges and not isinstance(value, jax.core.Tracer):
                lo, hi, lo_open = ranges[f.name]
                a = np.asarray(value, np.float64)
                if np.any(a < lo) or np.any(a > hi) or (lo_open and np.any(a == lo)):
                    text = f"{'(' if lo_open else '['}{lo:g}, {hi:g}]"
                    raise ValueError(f"{where}.{f.name} must lie in {text}, got {a.tolist()}")
        return
    if isinstance(params, (tuple, list)):
        for i, v in enumerate(params):
            check_param_values(v, f"{where}[{i}]")
        return
    if isinstance(params, dict):
        for k, v in params.items():
            check_param_values(v, f"{where}.{k}")
        return
    if params is not None:
        a = np.asarray(params)
        if np.issubdtype(a.dtype, np.floating) and np.any(np.isnan(a)):
            raise ValueError(f"{where} holds NaN: {a.tolist()}")


# --- records --------------------------------------------------------------------------------------
@chex.dataclass(frozen=True)
class Ask:
    """What an optimizer asks to be evaluated."""

    x: jax.Array  # (n, D) candidate search vectors
    mask: jax.Array  # (n,) bool: the candidate counts as an evaluation


@chex.dataclass(frozen=True)
class PopulationMetrics:
    """Per-iteration statistics of the counted, finite fitness values of one tell (the swarm mean and
    better-half mean of Rong et al. 2009, Fig. 3). Every family's metrics extend it."""

    mean: jax.Array  # () mean of this iteration's counted finite fitness values
    best_half_mean: jax.Array  # () mean of the better half of them


@chex.dataclass(frozen=True)
class Record:
    """The bookkeeping fields every family state starts with; only :meth:`Strategy.tell` writes the
    last three, and :meth:`Strategy.reset` keeps them (they span restarts and stages)."""

    bounds: Bounds  # the box this run searches
    best_x: jax.Array  # (D,) best counted finite candidate ever told (centre of the initial range before)
    best_f: jax.Array  # () its fitness (-inf before)
    evaluations: jax.Array  # () int32, sum of ask.mask over every tell


def fresh_record(box: Bounds) -> dict:
    """The :class:`Record` fields of a state that has told nothing yet (``**`` them into a state)."""
    dtype = box.lower.dtype
    return dict(bounds=box, best_x=(0.5 * (box.init_lower + box.init_upper)).astype(dtype),
                best_f=jnp.asarray(-jnp.inf, dtype), evaluations=jnp.zeros((), jnp.int32))


def space_box(space) -> Bounds:
    """The :class:`~mjxgait.space.Bounds` of the ParamSpace ``init`` receives (TypeError otherwise)."""
    if not isinstance(space, ParamSpace):
        raise TypeError(f"init takes the ParamSpace, got {type(space).__name__} (wrappers restart an "
                        "optimizer in another box with reset(..., box=Bounds))")
    return space.bounds()


def finite_or_worst(fitness: jax.Array) -> jax.Array:
    """``fitness`` with every NaN / +-Inf replaced by ``-inf``: never a best, never in a mean."""
    return jnp.where(jnp.isfinite(fitness), fitness, -jnp.inf)


def masked_best(x: jax.Array, fitness: jax.Array, mask: jax.Array) -> tuple[jax.Array, jax.Array]:
    """The best counted finite candidate of a batch: ``(x (D,), f ())``, ``f = -inf`` if none."""
    f = jnp.where(mask & jnp.isfinite(fitness), fitness, -jnp.inf)
    i = jnp.argmax(f)
    return x[i], f[i]


_PAIRWISE_RANK_MAX = 64
"""Largest batch whose better half :func:`population_metrics` finds by pairwise ranks (n^2 compares)
instead of a sort."""


def population_metrics(fitness: jax.Array, mask: jax.Array | None = None) -> PopulationMetrics:
    """Mean and better-half mean of the counted, finite entries of ``fitness`` (n,)."""
    ok = jnp.isfinite(fitness) if mask is None else mask & jnp.isfinite(fitness)
    count = jnp.sum(ok)
    mean = jnp.sum(jnp.where(ok, fitness, 0.0)) / jnp.maximum(count, 1)
    half = jnp.maximum(count // 2, 1)
    g = jnp.where(ok, fitness, -jnp.inf)
    n = fitness.shape[0]
    if n <= _PAIRWISE_RANK_MAX:
        # rank by pairwise comparison (ties broken by index): elementwise work that fuses into the
        # step's other kernels, where a sort is its own launch every iteration (scripts/bench_pso_overhead.py)
        idx = jnp.arange(n)
        ahead = (g[None, :] > g[:, None]) | ((g[None, :] == g[:, None]) & (idx[None, :] < idx[:, None]))
        top = ok & (jnp.sum(ahead, axis=1) < half)
        best_half = jnp.sum(jnp.where(top, fitness, 0.0)) / half
    else:
        ranked = jnp.sort(g)[::-1]
        top = jnp.arange(n) < half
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


# --- the protocol -------------------------------------------------------------------------------
@runtime_checkable
class Optimizer(Protocol):
    population_size: int
    default_params: Any

    def init(self, key: jax.Array, space: ParamSpace, params: Any, x0: jax.Array | None = None) -> Any: ...

    def ask(self, key: jax.Array, state: Any, params: Any) -> tuple[Ask, Any]: ...

    def tell(self, key: jax.Array, state: Any, ask: Ask, fitness: jax.Array, params: Any) -> tuple[Any, Any]: ...

    def best(self, state: Any) -> tuple[jax.Array, jax.Array]: ...

    def done(self, state: Any, params: Any) -> jax.Array: ...


def check_optimizer(opt: Any, required: tuple[str, ...] = PROTOCOL) -> None:
    """Raise TypeError if ``opt`` does not follow the protocol (``required`` names)."""
    missing = [m for m in required if not hasattr(opt, m)]
    if missing:
        raise TypeError(f"{type(opt).__name__} is not an optimizer: missing {', '.join(missing)}"
                        + (" (derive it from mjxgait.optim.base.Strategy)" if set(missing) <= {"reset", "seen"}
                           else ""))
    n = opt.population_size
    if not isinstance(n, int) or isinstance(n, bool) or n < 1:
        raise TypeError(f"{type(opt).__name__}.population_size must be a positive int, got {n!r}")


def check_composable(opt: Any) -> None:
    """Raise TypeError unless ``opt`` can be wrapped: the protocol plus ``reset`` and ``seen``."""
    check_optimizer(opt, COMPOSABLE)


class Strategy:
    """Base of every optimizer family (abstract): the public ``init / reset / tell / best / done /
    seen`` written once over a family's inner step.

    A family provides ``population_size``, ``default_params``, ``Metrics`` (a dataclass extending
    :class:`PopulationMetrics`) and:

    * ``_init(key, box, params, x0) -> state``: its state (a :class:`Record` subclass, built with
      ``**fresh_record(box)``) in the box ``box`` (:class:`~mjxgait.space.Bounds`), ``x0`` (D,) or None;
    * ``_ask(key, state, params) -> (Ask, state)``: its candidates; :meth:`ask` clips them into the
      state's box (a family clips earlier only where its own rule needs the confined point: PSO's
      velocity of a clipped coordinate, a hill climber's mask of the repeats a clip makes, annealing's
      reflection);
    * ``_tell(key, state, ask, fitness, params) -> (state, extra_metrics: dict)``: its update, from
      ``ask.x`` and ``fitness`` (n,) in which every non-finite value is already ``-inf``;
    * optionally ``done`` (default: never), ``seen`` and ``_persist`` (a family with a memory).

    The base keeps the :class:`Record` fields: ``evaluations += sum(ask.mask)``; the best counted
    finite candidate; ``metrics.mean`` / ``best_half_mean`` over the counted finite fitness values.
    """

    Metrics = PopulationMetrics

    # --- a family's part ------------------------------------------------------------------------
    def _init(self, key: jax.Array, box: Bounds, params, x0: jax.Array | None):
        raise NotImplementedError

    def _ask(self, key: jax.Array, state, params) -> tuple[Ask, Any]:
        raise NotImplementedError

    def _tell(self, key: jax.Array, state, ask: Ask, fitness: jax.Array, params) -> tuple[Any, dict]:
        raise NotImplementedError

    def _persist(self, fresh, old):
        """``fresh`` (a restarted state) with what outlives a restart of ``old``: the record (and a
        family's memory, where it has one)."""
        return fresh.replace(best_x=old.best_x, best_f=old.best_f, evaluations=old.evaluations)

    def done(self, state, params) -> jax.Array:
        del state, params
        return jnp.zeros((), bool)

    def seen(self, state, x: jax.Array, params) -> jax.Array:
        """(n,) bool: which points of ``x`` (n, D) this optimizer has evaluated before (none: it keeps
        no memory; :func:`~mjxgait.optim.wrappers.with_memory` adds one)."""
        del state, params
        return jnp.zeros(x.shape[:1], bool)

    # --- the public protocol, once ----------------------------------------------------------------
    def init(self, key: jax.Array, space: ParamSpace, params, x0: jax.Array | None = None):
        box = space_box(space)
        return self._init(key, box, params, broadcast_x0(x0, box.lower.shape[0]))

    def reset(self, key: jax.Array, state, params, x0: jax.Array | None = None, box: Bounds | None = None):
        """Start again (as ``init`` with ``key``) in ``box`` (a ParamSpace or its Bounds; default: the
        state's), warm-started at ``x0``; the evaluation count, the best so far and any memory carry over."""
        box = state.bounds if box is None else as_bounds(box)
        fresh = self._init(key, box, params, broadcast_x0(x0, box.lower.shape[-1]))
        return self._persist(fresh, state)

    def ask(self, key: jax.Array, state, params) -> tuple[Ask, Any]:
        """The family's candidates (``_ask``), each in the state's box ``[lower, upper]``."""
        ask, state = self._ask(key, state, params)
        b = state.bounds
        return ask.replace(x=jnp.clip(ask.x, b.lower, b.upper)), state

    def tell(self, key: jax.Array, state, ask: Ask, fitness: jax.Array, params):
        f = finite_or_worst(jnp.asarray(fitness, state.best_f.dtype))
        state, extra = self._tell(key, state, ask, f, params)
        x, fb = masked_best(ask.x, f, ask.mask)
        better = fb > state.best_f
        state = state.replace(best_x=jnp.where(better, x.astype(state.best_x.dtype), state.best_x),
                              best_f=jnp.where(better, fb, state.best_f),
                              evaluations=state.evaluations + jnp.sum(ask.mask).astype(jnp.int32))
        stats = population_metrics(f, ask.mask)
        return state, self.Metrics(mean=stats.mean, best_half_mean=stats.best_half_mean, **extra)

    def best(self, state) -> tuple[jax.Array, jax.Array]:
        return state.best_x, state.best_f

    def solution(self, state) -> jax.Array:
        """(D,) the point this optimizer's own state stands at: where it would continue from (a hill
        climber's centre; by default the best point it has evaluated). Freeze and release starts its
        next stage here, as Kawai et al. start each stage from the previous stage's solution."""
        return state.best_x
