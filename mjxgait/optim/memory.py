"""A memory of evaluated points: a ring buffer of points with their first fitness.

Used by :func:`~mjxgait.optim.wrappers.with_memory` (any optimizer) and by
:class:`~mjxgait.optim.HillClimb` (built in, as Kawai et al. 2012, §4 need: *we do not count the
evaluations of the parameters where the robot once searched*). Points are equal when every
coordinate differs by less than ``tol`` (a scalar or (D,)). Capacity is static; when more distinct
points than that have been stored the oldest are forgotten (and would be counted again). Looking a
batch up costs ``O(n x capacity x D)``.
"""

from __future__ import annotations

import chex
import jax
import jax.numpy as jnp


@chex.dataclass(frozen=True)
class Memory:
    x: jax.Array  # (m, D) points evaluated so far (ring buffer)
    f: jax.Array  # (m,) their fitness (first score)
    used: jax.Array  # (m,) bool, slot holds a point
    cursor: jax.Array  # () int32, next ring-buffer slot


def empty(capacity: int, dim: int, dtype) -> Memory:
    return Memory(x=jnp.zeros((capacity, dim), dtype), f=jnp.full((capacity,), -jnp.inf, dtype),
                  used=jnp.zeros((capacity,), bool), cursor=jnp.zeros((), jnp.int32))


def matches(mem: Memory, x: jax.Array, tol) -> jax.Array:
    """(n, m) bool: candidate i equals stored point j."""
    close = jnp.all(jnp.abs(x[:, None, :] - mem.x[None, :, :]) < tol, axis=-1)
    return close & mem.used[None, :]


def seen(mem: Memory, x: jax.Array, tol) -> jax.Array:
    """(n,) bool: the points of ``x`` (n, D) stored before."""
    return jnp.any(matches(mem, x, tol), axis=1)


def new_points(mem: Memory, x: jax.Array, mask: jax.Array, tol) -> jax.Array:
    """(n,) bool: ``mask`` without the points stored before and without repeats of an earlier
    candidate of the batch that is counted or stored (what an evaluation counter should count)."""
    s = seen(mem, x, tol)
    same = jnp.all(jnp.abs(x[:, None, :] - x[None, :, :]) < tol, axis=-1)
    earlier = jnp.tril(same, k=-1) & (mask | s)[None, :]
    return mask & ~s & ~jnp.any(earlier, axis=1)


def remember(mem: Memory, x: jax.Array, fitness: jax.Array, new: jax.Array, tol) -> tuple[Memory, jax.Array]:
    """Store the ``new`` (n,) points of ``x`` (distinct by construction of :func:`new_points`) with
    their ``fitness``; return the memory and every candidate's remembered (first) score (its told
    one where nothing matches, e.g. after the buffer wrapped)."""
    m = mem.f.shape[0]
    slot = jnp.where(new, (mem.cursor + jnp.cumsum(new) - 1) % m, m)
    stored = Memory(x=mem.x.at[slot].set(x.astype(mem.x.dtype), mode="drop"),
                    f=mem.f.at[slot].set(fitness.astype(mem.f.dtype), mode="drop"),
                    used=mem.used.at[slot].set(True, mode="drop"),
                    cursor=((mem.cursor + jnp.sum(new)) % m).astype(jnp.int32))
    match = matches(stored, x, tol)
    recalled = jnp.max(jnp.where(match, stored.f[None, :], -jnp.inf), axis=1)
    return stored, jnp.where(jnp.any(match, axis=1), recalled, fitness).astype(fitness.dtype)
