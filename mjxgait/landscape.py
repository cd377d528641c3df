"""Exhaustive landscapes of small integer spaces and recorded tables as problems.

* :func:`exhaustive` — every point of a small all-integer space evaluated in **one** batch (a
  :class:`Landscape`);
* :func:`table_problem` — a recorded table as a :class:`~mjxgait.Problem`, so optimizers run
  offline on it (as Kawai et al., RoboCup 2012, §4: "we evaluate optimization methods using
  dataset obtained by exhaustive search in advance");
* :func:`run_on_tables` — one optimizer on several recorded tables as one compilation.
"""

from __future__ import annotations

import dataclasses
import functools

import jax
import jax.numpy as jnp
import numpy as np

from mjxgait.problem import Problem
from mjxgait.space import ParamSpace

__all__ = ["Landscape", "MAX_POINTS", "exhaustive", "grid_points", "grid_shape", "run_on_tables", "table_problem"]

MAX_POINTS = 1 << 20


@dataclasses.dataclass(frozen=True, eq=False)
class Landscape:
    """Every point of an integer space and its fitness.

    Attributes:
      space: the space.
      points: (N, D) search vectors, in C order over the coordinates (last varies fastest).
      fitness: (N,) sanitized fitness (``problem.invalid_fitness`` where the evaluation was NaN/Inf).
      invalid: (N,) bool, the evaluation was NaN/Inf.
    """

    space: ParamSpace
    points: np.ndarray
    fitness: np.ndarray
    invalid: np.ndarray

    @property
    def shape(self) -> tuple[int, ...]:
        """Number of values of each coordinate."""
        return grid_shape(self.space)

    def grid(self) -> np.ndarray:
        """The fitness as an array of :attr:`shape` (index ``i_d = z_d - lower_d``)."""
        return self.fitness.reshape(self.shape)

    def argmax(self) -> tuple[np.ndarray, float]:
        """The best point (D,) and its fitness."""
        i = int(np.argmax(self.fitness))
        return self.points[i], float(self.fitness[i])

    def value(self, z) -> float:
        """Fitness of one integer point ``z`` (D,)."""
        return float(self.fitness[int(np.asarray(_index(self.space, jnp.asarray(z, jnp.float32))))])


def _check_integer(space: ParamSpace) -> None:
    if not isinstance(space, ParamSpace):
        raise TypeError(f"expected a ParamSpace, got {type(space).__name__}")
    if not space.integer_mask.all():
        free = [n for n, i in zip(space.search_names, space.integer_mask) if not i]
        raise ValueError(f"exhaustive/table needs an all-integer space; not integer: {free}")
    lo, hi = space.lower, space.upper
    if not (np.all(lo == np.round(lo)) and np.all(hi == np.round(hi))):
        raise ValueError(f"exhaustive/table needs integer bounds, got lower {lo.tolist()} upper {hi.tolist()}")


def grid_shape(space: ParamSpace) -> tuple[int, ...]:
    """Number of integer values of each search coordinate."""
    _check_integer(space)
    return tuple(int(h - l) + 1 for l, h in zip(space.lower, space.upper))


def grid_points(space: ParamSpace) -> np.ndarray:
    """(N, D) every integer point of ``space``, C order (the last coordinate varies fastest)."""
    shape = grid_shape(space)
    n = int(np.prod(shape))
    if n > MAX_POINTS:
        raise ValueError(f"exhaustive: the space has {n} points (> {MAX_POINTS}); too large to enumerate")
    axes = [np.arange(int(l), int(h) + 1, dtype=np.float64) for l, h in zip(space.lower, space.upper)]
    return np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(n, space.dim)


def _index(space: ParamSpace, x: jax.Array) -> jax.Array:
    shape = grid_shape(space)
    strides = np.cumprod((1,) + shape[::-1][:-1])[::-1].astype(np.int32)
    i = jnp.clip(jnp.round(x) - jnp.asarray(space.lower, x.dtype), 0, jnp.asarray(shape, x.dtype) - 1)
    return jnp.sum(i.astype(jnp.int32) * jnp.asarray(strides), axis=-1)


@functools.lru_cache(maxsize=16)
def _jitted(problem: Problem):
    return jax.jit(problem.sanitized)


def clear_jitted() -> None:
    """Forget the jitted landscape evaluations kept for reuse (see :func:`mjxgait.cache.release_compiled`)."""
    _jitted.cache_clear()


def exhaustive(problem: Problem, *, key: jax.Array | None = None) -> Landscape:
    """Evaluate every point of ``problem.space`` (all-integer, small) in **one** batched call.

    Args:
      problem: its space must have only integer search coordinates with integer bounds.
      key: the PRNG key of the evaluation (trial noise), default ``PRNGKey(0)``.

    Returns:
      A :class:`Landscape`.
    """
    points = grid_points(problem.space)
    key = jax.random.PRNGKey(0) if key is None else jnp.asarray(key)
    x = jnp.asarray(points, problem.space.bounds().lower.dtype)
    f, bad = _jitted(problem)(key, x)
    return Landscape(problem.space, points, np.asarray(f), np.asarray(bad))


def table_problem(space: ParamSpace, fitness, *, name: str = "table") -> Problem:
    """A :class:`Problem` that looks fitness up in a recorded table instead of simulating.

    Args:
      space: an all-integer space.
      fitness: (N,) values in the order of :func:`grid_points` (e.g. ``Landscape.fitness``), or an
        array of shape :func:`grid_shape`.

    Candidates are rounded to the nearest integer point and clipped into the box; the lookup is
    deterministic (the key is unused). ``fitness`` may be a tracer of an outer ``jax.jit``/``jax.vmap``
    (runs on many recorded tables as one compilation, :func:`run_on_tables`); its finiteness is then
    the caller's to check.
    """
    shape = grid_shape(space)
    if isinstance(fitness, jax.core.Tracer):  # a table traced by an outer jit/vmap (many tables, one compilation)
        if tuple(fitness.shape) not in ((int(np.prod(shape)),), shape):
            raise ValueError(f"table_problem: fitness has shape {tuple(fitness.shape)}, the space needs {shape} "
                             f"or ({int(np.prod(shape))},)")
        flat = jnp.reshape(fitness, (-1,)).astype(jnp.float32)
    else:
        table = np.asarray(fitness, np.float64)
        if table.shape not in ((int(np.prod(shape)),), shape):
            raise ValueError(f"table_problem: fitness has shape {table.shape}, the space needs {shape} "
                             f"or ({int(np.prod(shape))},)")
        if not np.all(np.isfinite(table)):
            raise ValueError("table_problem: fitness has non-finite entries")
        flat = jnp.asarray(table.reshape(-1), jnp.float32)

    def evaluate(key, x):
        del key
        return flat[_index(space, x)]

    return Problem(space, evaluate, name=name)


def run_on_tables(space: ParamSpace, tables, opt, *, keys: jax.Array, iterations: int, x0=None):
    """One optimizer's runs on each of several recorded tables as **one** compilation: a ``jax.vmap``
    over the tables of :func:`mjxgait.run_seeds` on :func:`table_problem` (one table per run batch).

    Args:
      tables: (L, N) recorded tables, each in :func:`grid_points` order (finite).
      keys: (L, S, 2) PRNG keys, S runs per table.
      x0: None, or (L, S, D) warm starts.

    Returns the :class:`~mjxgait.loop.Result` of ``run_seeds`` with leading axes (L, S).
    """
    from mjxgait import loop

    tables = np.asarray(tables, np.float64)
    n = int(np.prod(grid_shape(space)))
    if tables.ndim != 2 or tables.shape[1] != n:
        raise ValueError(f"run_on_tables: tables must have shape (L, {n}), got {tables.shape}")
    if not np.all(np.isfinite(tables)):
        raise ValueError("run_on_tables: tables have non-finite entries")
    keys = jnp.asarray(keys)
    if keys.ndim != 3 or keys.shape[0] != tables.shape[0]:
        raise ValueError(f"run_on_tables: keys must have shape ({tables.shape[0]}, runs, 2), got {keys.shape}")

    def one(table, k, z):
        return loop.run_seeds(table_problem(space, table), opt, seeds=k, iterations=iterations, x0=z)

    if x0 is None:
        return jax.jit(jax.vmap(lambda t, k: one(t, k, None)))(jnp.asarray(tables, jnp.float32), keys)
    x0 = jnp.asarray(x0, jnp.float32)
    if x0.shape[:2] != keys.shape[:2]:
        raise ValueError(f"run_on_tables: x0 must have shape {keys.shape[:2] + (space.dim,)}, got {x0.shape}")
    return jax.jit(jax.vmap(one))(jnp.asarray(tables, jnp.float32), keys, x0)
