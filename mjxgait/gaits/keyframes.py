"""Keyframe gaits: joint angles (degrees) for J joints at K instants, interpolated in time and
repeated as a cycle (the gait of Lima et al., "Optimization of a humanoid robot gait: multilocal
optimization approach", §2.3: "10 degrees of freedom (each joint axis) and 10 time instants").

Interpolation: **uniform periodic Catmull-Rom** (a cubic Hermite spline whose tangent at keyframe
``k`` is ``(P[k+1] - P[k-1]) / 2``, indices mod K): it passes through every keyframe, is C1 in time
(no velocity jumps at the keyframes, which a position servo would turn into torque spikes) and
closes the cycle smoothly from keyframe K-1 back to keyframe 0. Keyframes are ``interval`` seconds
apart, so the cycle lasts ``K * interval``.

A gait may start from a fixed pose (:func:`keyframe_angles` ``start``): for ``0 <= t < interval`` the
targets move from the start pose to keyframe 0 along a cubic smoothstep ``3u^2 - 2u^3``
(zero velocity at the start pose); the cycle begins at ``t = interval``.
"""

from __future__ import annotations

import jax
import jax.numpy as jnp

__all__ = ["catmull_rom_periodic", "keyframe_angles"]


def catmull_rom_periodic(points: jax.Array, phase: jax.Array) -> jax.Array:
    """Uniform periodic Catmull-Rom spline through ``points`` (K, J) at ``phase`` (in keyframes:
    ``phase = k`` gives ``points[k mod K]``). Returns (J,)."""
    k = points.shape[0]
    phase = jnp.mod(phase, k)
    i = jnp.floor(phase).astype(jnp.int32)
    u = phase - i
    p0, p1, p2, p3 = (points[(i + o) % k] for o in (-1, 0, 1, 2))
    return 0.5 * (2 * p1 + (p2 - p0) * u + (2 * p0 - 5 * p1 + 4 * p2 - p3) * u**2 + (3 * p1 - p0 - 3 * p2 + p3) * u**3)


def keyframe_angles(keyframes: jax.Array, t: jax.Array, interval: float, start: jax.Array | None = None) -> jax.Array:
    """Joint angles (same units as ``keyframes``) at time ``t`` (s).

    Args:
      keyframes: (K, J) angles at the K keyframes of one cycle.
      t: time, s (scalar).
      interval: time between keyframes, s (the cycle lasts ``K * interval``).
      start: (J,) start pose, or None. With a start pose the targets move from it to keyframe 0
        during ``[0, interval)`` (cubic smoothstep) and the cycle starts at ``t = interval``;
        without one the cycle starts at keyframe 0 at ``t = 0``.

    Returns:
      (J,) angles.
    """
    keyframes = jnp.asarray(keyframes)
    t = jnp.asarray(t, keyframes.dtype)
    if start is None:
        return catmull_rom_periodic(keyframes, t / interval)
    u = jnp.clip(t / interval, 0.0, 1.0)
    s = 3 * u**2 - 2 * u**3
    ramp = start + s * (keyframes[0] - start)
    cyc = catmull_rom_periodic(keyframes, jnp.maximum(t - interval, 0.0) / interval)
    return jnp.where(t < interval, ramp, cyc)
