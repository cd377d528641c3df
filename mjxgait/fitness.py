"""Fitness measures shared by experiments (maximised), pure JAX.

* :func:`forward_speed` — displacement along the initial heading over the walk time, cm/s (the
  objective of Rong et al. 2009, §4.2), a fall scoring :data:`FALL_SCORE`;
* :func:`ball_landing` — a :class:`~mjxgait.sim.Measure` of a thrown ball's first landing point;
* the generic gait fitness of one's own robot (:func:`mjxgait.experiments.walk_problem`):
  :func:`settled_forward_speed`, the forward speed over the window (:func:`window_speed`) under the
  generic fall rule (:data:`GENERIC_FALL_TILT_DEG`, :data:`GENERIC_FALL_HEIGHT`) checked over the
  window *and* :data:`GENERIC_SETTLE_S` past it (``../shared/STUDY_RULES.md`` rule 7), so a gait that falls just after
  the window (a forward fall timed to the window's edge) scores as fallen.

A paper's own fitness (an acceleration walk, a trial score, a throw distance) lives in its
package, ``mjxgait/papers/<paper>/fitness.py``.
"""

from __future__ import annotations

import jax.numpy as jnp

__all__ = ["FALL_SCORE", "GENERIC_FALL_HEIGHT", "GENERIC_FALL_TILT_DEG", "GENERIC_SETTLE_S", "ball_landing",
           "forward_speed", "settled_forward_speed", "window_speed"]


# --------------------------------------------------------------------------------------------
# Forward speed (Rong et al. 2009 §4.2: "the objective function ... is simply the forward speed")
# --------------------------------------------------------------------------------------------

FALL_SCORE = 0.0
"""Fitness of a candidate that fell or whose simulation blew up (Hornby et al. 2005 score falls 0)."""


def forward_speed(summary) -> jnp.ndarray:
    """Forward speed of a walk in cm/s, from a :class:`mjxgait.sim.Summary`.

    ``v = (p_end - p_start) . h / T`` where ``h`` is the torso's horizontal heading at t = 0 and
    ``T`` the walk time (Rong et al. 2009: a fixed 5 s walk, speed from the start and end
    positions). The paper does not say how a fall is scored; here a robot that falls (torso too low or tilted,
    see :class:`mjxgait.sim.Simulator`) or whose simulation is unstable scores
    :data:`FALL_SCORE` = 0, so a fall never scores well: a gait that lunges forward and falls gets
    nothing, a gait that walks backwards scores negative. Works on batched summaries.
    """
    start = summary.torso_xyz[..., 0, :2]
    end = summary.final_xyz[..., :2]
    yaw = summary.start_yaw
    heading = jnp.stack([jnp.cos(yaw), jnp.sin(yaw)], axis=-1)
    v = 100.0 * jnp.sum((end - start) * heading, axis=-1) / summary.duration
    return jnp.where(summary.fallen | summary.unstable, FALL_SCORE, v)


# --------------------------------------------------------------------------------------------
# A thrown ball's first landing point
# --------------------------------------------------------------------------------------------

def ball_landing(ball_pos: str = "ball_pos", ball_floor: str = "ball_floor", toe_pos: str = "l_toe_pos",
                 name: str = "ball_landing"):
    """A :class:`~mjxgait.sim.Measure` of the ball's first landing: ``(distance_m, landed, time_s)``
    as a (3,) array per rollout. ``distance`` is the ball's forward (+x) position at the first
    recorded frame in which the ``ball_floor`` contact sensor reports a contact, minus the toe's x
    at t = 0; ``landed`` is 1.0 if that happened within the rollout (else distance and time are 0).
    Frames come once per control period (4 ms on ``vision4g_throw``): at a ball speed of 2-3 m/s
    the landing point is read to about 1 cm."""
    from mjxgait.sim.measures import Measure

    def reduce(ch, dt):
        hit = ch[ball_floor][:, 0] > 0.5
        landed = jnp.any(hit)
        i = jnp.argmax(hit)
        d = ch[ball_pos][i, 0] - ch[toe_pos][0, 0]
        return jnp.stack([jnp.where(landed, d, 0.0), landed.astype(d.dtype), jnp.where(landed, i * dt, 0.0)])

    return Measure(name, (ball_pos, ball_floor, toe_pos), reduce)


# --------------------------------------------------------------------------------------------
# The generic gait fitness: the window's speed, the fall rule checked past the window
# --------------------------------------------------------------------------------------------

GENERIC_FALL_TILT_DEG = 45.0
"""Generic fall rule, tilt: fallen when the torso's up axis tilts more than 45 degrees from the vertical
at any instant of the window or the settle period (a rearing or pitching gait is no walk; each paper
keeps its own rule, the simulator's default is 60 degrees)."""

GENERIC_FALL_HEIGHT = 0.5
"""Generic fall rule, height: fallen when the torso is lower than half its standing height."""

GENERIC_SETTLE_S = 1.0
"""Generic settle check: the gait keeps running this long past the window; a fall there is a fall."""

WINDOW_SPEED = "window_speed"


def window_speed(window_s: float, name: str = WINDOW_SPEED):
    """A :class:`~mjxgait.sim.Measure` of the forward speed over the first ``window_s`` s of a
    rollout, cm/s: the torso's displacement along its heading at t = 0, from t = 0 to the frame at
    ``window_s``, over ``window_s`` (:func:`forward_speed` of a walk that ends there), read from the
    ``torso_pos`` and ``torso_quat`` channels. The rollout may run on (the settle period)."""
    from mjxgait.sim.measures import Measure

    if not window_s > 0:
        raise ValueError(f"window_s must be positive, got {window_s}")

    def reduce(ch, dt):
        from mjxgait.sim.simulator import quat_to_rpy

        k = int(round(window_s / dt))
        pos, quat = ch["torso_pos"], ch["torso_quat"]
        if k >= pos.shape[0]:
            raise ValueError(f"window_speed: a {window_s} s window is longer than the rollout")
        q0 = quat[0] / jnp.maximum(jnp.linalg.norm(quat[0]), 1e-9)
        yaw = quat_to_rpy(q0)[2]
        heading = jnp.stack([jnp.cos(yaw), jnp.sin(yaw)])
        return 100.0 * jnp.dot(pos[k, :2] - pos[0, :2], heading) / (k * dt)

    return Measure(name, ("torso_pos", "torso_quat"), reduce)


def settled_forward_speed(summary, name: str = WINDOW_SPEED) -> jnp.ndarray:
    """The generic gait fitness, cm/s: the window's forward speed (``summary.measures[name]``, see
    :func:`window_speed`), :data:`FALL_SCORE` when the robot fell (the simulator's tilt/height rule)
    at any instant of the whole rollout, window and settle period, or the simulation is unstable."""
    v = summary.measures[name]
    return jnp.where(summary.fallen | summary.unstable, FALL_SCORE, v)
