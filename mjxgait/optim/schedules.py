"""Inertia-weight schedules ``k -> w`` (k = 0, 1, ... the iteration index).

Iteration 0 evaluates the initial swarm; the velocity update that produces the swarm of iteration
k >= 1 uses ``w(k)`` (see :class:`mjxgait.optim.PSO`).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import jax.numpy as jnp
import numpy as np

Schedule = Callable[[object], object]

def piecewise_linear(points: Sequence[tuple[float, float]]) -> Schedule:
    """A schedule through the knots ``[(k0, w0), (k1, w1), ...]`` (k increasing), linear in between,
    constant before the first and after the last knot.

    ``piecewise_linear([(0, 1.0), (15, 0.1), (25, 0.0)])`` is the inertia schedule of Rong et al.
    (2009) eq. 7.
    """
    pts = np.asarray(points, dtype=np.float64)
    if pts.ndim != 2 or pts.shape[1] != 2 or len(pts) < 1:
        raise ValueError("piecewise_linear needs a list of (k, w) pairs")
    if np.any(np.diff(pts[:, 0]) <= 0):
        raise ValueError(f"piecewise_linear knots must have increasing k, got {pts[:, 0].tolist()}")
    if not np.all(np.isfinite(pts)):
        raise ValueError("piecewise_linear knots must be finite")
    ks, ws = jnp.asarray(pts[:, 0], jnp.float32), jnp.asarray(pts[:, 1], jnp.float32)

    def schedule(k):
        return jnp.interp(jnp.asarray(k, jnp.float32), ks, ws)

    return schedule
