"""The niehaus2007 fitness: the acceleration walk of Niehaus et al. (2007), sec. VI-B, in cm."""

from __future__ import annotations

import jax.numpy as jnp

from mjxgait.fitness import FALL_SCORE

UNIT = "cm"


# Niehaus, Roefer and Laue (2007), "Gait optimization on a humanoid robot using particle swarm
# optimization", sec. VI-B: the acceleration walk and its abort rules
# --------------------------------------------------------------------------------------------

NIEHAUS2007_MIN_FALL_DISTANCE_CM = 10.0
"""A fall scores the distance covered until the fall only if it exceeds 10 cm (sec. VI-B)."""
NIEHAUS2007_MAX_DRIFT_DEG = 45.0
"""Abort (fitness 0) when the walk direction drifts more than 45 deg from the desired one (sec. VI-B)."""
NIEHAUS2007_DRIFT_MIN_DISTANCE_CM = 10.0
"""The direction of travel is judged once the robot is this far from its start (closer, the lateral body
sway of stepping in place, a few cm, would make the angle meaningless); our choice."""


def _wrap(a):
    return jnp.arctan2(jnp.sin(a), jnp.cos(a))


def acceleration_walk_score(xy, yaw, sample_dt, direction_deg, fallen, fall_time, final_xy, unstable=False,
                            min_fall_distance_cm=NIEHAUS2007_MIN_FALL_DISTANCE_CM):
    """Fitness of one acceleration walk of niehaus2007 sec. VI-B, in cm (pure JAX, batched over leading axes).

    Args:
      xy: ``(..., R, 2)`` torso positions, m, sampled every ``sample_dt`` s from t = 0.
      yaw: ``(..., R)`` torso heading at the same instants, rad.
      sample_dt: seconds between samples (float).
      direction_deg: desired walk direction relative to the robot's heading at t = 0 (0 forward, 90 left,
        180 backward, -45 forward-right, ...), scalar or ``(...)``.
      fallen, fall_time: ``(...)`` whether and when (s) the robot fell.
      final_xy: ``(..., 2)`` position at the end, or at the fall.
      unstable: ``(...)`` the simulation blew up (scores 0).
      min_fall_distance_cm: a fall keeps its distance only above this (the paper: 10 cm; ``inf``: every fall
        scores 0, a stricter variant of ours).

    Returns:
      ``(...)`` fitness in cm. The distance covered is the displacement projected on the desired
      direction (in the start frame). The test ends at the first abort:

      * the robot falls: the distance until the fall if it exceeds 10 cm, else 0;
      * no movement in the desired direction (distance <= 0 at the end): 0;
      * the walk direction drifts more than 45 deg from the desired one: 0. We count a drift when the
        heading turned more than 45 deg, or when the direction of travel from the start (once more than
        10 cm away) is more than 45 deg off the desired direction, at any sample before a fall.
    """
    xy = jnp.asarray(xy, jnp.float32)
    yaw = jnp.asarray(yaw, jnp.float32)
    yaw0 = yaw[..., 0]
    c, s = jnp.cos(yaw0)[..., None], jnp.sin(yaw0)[..., None]
    a = jnp.deg2rad(jnp.asarray(direction_deg, jnp.float32))
    ux, uy = (c * jnp.cos(a)[..., None] - s * jnp.sin(a)[..., None],
              s * jnp.cos(a)[..., None] + c * jnp.sin(a)[..., None])  # desired direction in the world
    rel = xy - xy[..., :1, :]
    along = rel[..., 0] * ux + rel[..., 1] * uy  # (..., R) m
    across = -rel[..., 0] * uy + rel[..., 1] * ux
    dist = jnp.hypot(along, across)
    off = jnp.abs(jnp.arctan2(across, along))
    limit = jnp.deg2rad(NIEHAUS2007_MAX_DRIFT_DEG)
    drift = (jnp.abs(_wrap(yaw - yaw0[..., None])) > limit) | (
        (off > limit) & (dist > NIEHAUS2007_DRIFT_MIN_DISTANCE_CM / 100.0))
    times = jnp.arange(xy.shape[-2], dtype=jnp.float32) * sample_dt
    fallen = jnp.asarray(fallen, bool)
    fall_t = jnp.where(fallen, jnp.asarray(fall_time, jnp.float32), jnp.inf)
    drift = drift & (times <= fall_t[..., None])
    drift_t = jnp.min(jnp.where(drift, times, jnp.inf), axis=-1)
    final = jnp.asarray(final_xy, jnp.float32) - xy[..., 0, :]
    d_end = 100.0 * (final[..., 0] * ux[..., 0] + final[..., 1] * uy[..., 0])  # cm
    score = jnp.where(fallen, jnp.where(d_end > min_fall_distance_cm, d_end, 0.0), jnp.maximum(d_end, 0.0))
    score = jnp.where(jnp.isfinite(drift_t) & (drift_t <= fall_t), 0.0, score)  # drift before a fall (or without one) ends the test
    return jnp.where(jnp.asarray(unstable, bool), FALL_SCORE, score)


def acceleration_walk(summary, direction_deg, sample_dt, min_fall_distance_cm=NIEHAUS2007_MIN_FALL_DISTANCE_CM):
    """:func:`acceleration_walk_score` of a :class:`mjxgait.sim.Summary` (``sample_dt`` = the simulator's
    ``record_every * robot.control_period``)."""
    return acceleration_walk_score(summary.torso_xyz[..., :2], summary.torso_rpy[..., 2], sample_dt, direction_deg,
                                   summary.fallen, summary.fall_time, summary.final_xyz[..., :2], summary.unstable,
                                   min_fall_distance_cm)
