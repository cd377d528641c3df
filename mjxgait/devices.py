"""The one sharding policy of mjxgait: split a leading batch axis over all local devices.

Exactly one place shards: :func:`mjxgait.run_seeds` puts its seed axis (keys, hyperparameters,
warm starts) on a 1-D device mesh before the compiled run; everything inside (vmapped optimizer
steps, vmapped rollouts) follows that sharding, so a run needs no collectives between devices.
A direct :meth:`mjxgait.sim.Simulator.rollout` call outside any trace shards its candidate axis the
same way. When the batch does not divide the device count it is padded (by repeating the last row)
and the padding is cut off afterwards: never silently left unsharded.
"""

from __future__ import annotations


import jax
import jax.numpy as jnp
import numpy as np

AXIS = "batch"


def count() -> int:
    """Number of local devices the batch axis is split over."""
    return jax.local_device_count()


def mesh() -> jax.sharding.Mesh:
    return jax.sharding.Mesh(np.array(jax.local_devices()), (AXIS,))


def padded_size(n: int) -> int:
    """``n`` rounded up to a multiple of the device count."""
    d = count()
    return -(-int(n) // d) * d


def pad(tree, n: int):
    """Pad the leading axis (of size ``n``) of every leaf to :func:`padded_size` by repeating the last row."""
    m = padded_size(n)
    if m == n:
        return tree
    return jax.tree.map(lambda a: jnp.concatenate([a, jnp.repeat(a[-1:], m - n, axis=0)], axis=0), tree)


def unpad(tree, n: int):
    """Cut the leading axis back to ``n`` rows."""
    return jax.tree.map(lambda a: a[:n], tree)


def shard(tree):
    """Place every leaf with its leading axis split over the local devices (a no-op on one device).

    The leading axis must already be a multiple of :func:`count` (see :func:`pad`)."""
    if count() == 1:
        return tree
    m = mesh()

    def put(a):
        a = jnp.asarray(a)
        spec = jax.sharding.PartitionSpec(AXIS, *([None] * (a.ndim - 1)))
        return jax.device_put(a, jax.sharding.NamedSharding(m, spec))

    return jax.tree.map(put, tree)


#: the name of the axis over which :func:`mjxgait.run_seeds` (every compiled run) vmaps its runs
RUNS_AXIS = "mjxgait_runs"


def runs_in_trace() -> int:
    """The size of the enclosing vmap over runs (:data:`RUNS_AXIS`), 1 outside one.

    Read while a rollout is traced: MuJoCo Warp shares one contact buffer among every world of a
    batched call, so a rollout traced inside the loop's vmap over ``R`` runs sizes it for ``R`` x its
    candidates. The count is the traced program's own named axis (a static int of its shapes), no
    state of the Python process, so a compiled program never outlives the size it was traced for."""
    try:
        return int(jax.lax.axis_size(RUNS_AXIS))
    except NameError:  # not inside the loop's vmap over runs
        return 1
