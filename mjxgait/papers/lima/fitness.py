"""The lima fitness: distance walked in metres (Lima et al. §3: "the objective function f(x) gives
the distance, in meters"), maximised."""

from __future__ import annotations

import jax.numpy as jnp

from mjxgait.fitness import FALL_SCORE

UNIT = "m"


# --------------------------------------------------------------------------------------------
# Lima et al., "Optimization of a humanoid robot gait: multilocal optimization approach":
# "the objective function f(x) gives the distance, in meters" (§3), maximised
# --------------------------------------------------------------------------------------------


def walk_distance(summary) -> jnp.ndarray:
    """Distance walked forward in metres over the simulator's fixed walk time, from a
    :class:`mjxgait.sim.Summary` (the lima experiment walks 3.3 s: the start transition and one
    10-keyframe cycle, see :mod:`mjxgait.papers.lima`).

    ``d = (p_end - p_start) . h`` with ``h`` the torso's horizontal heading at t = 0 and ``p`` the
    torso position. Fall handling (the paper does not say how SimTwo scored a fall): a walk that
    falls at ``t_f`` (torso below / tilted beyond the simulator's thresholds) ends there and scores
    ``d(t_f) * t_f / T``, its distance at the fall scaled by the share of the walk time it stayed
    up. So a fall never scores more than walking the same distance upright for the whole time, a
    lunge that falls early scores little, and the landscape stays informative where every nearby
    gait falls at some point (with 0 for any fall, a gait space in which x0 falls would be flat).
    A blown-up simulation scores :data:`FALL_SCORE`. Walking backwards scores negative.
    """
    start = summary.torso_xyz[..., 0, :2]
    end = summary.final_xyz[..., :2]
    yaw = summary.start_yaw
    heading = jnp.stack([jnp.cos(yaw), jnp.sin(yaw)], axis=-1)
    d = jnp.sum((end - start) * heading, axis=-1)
    share = jnp.where(summary.fallen, summary.fall_time / summary.duration, 1.0)
    return jnp.where(summary.unstable, FALL_SCORE, d * share)
