"""Fitness measures shared by experiments (maximised), pure JAX.

* :func:`forward_speed` — displacement along the initial heading over the walk time, cm/s (the
  objective of Rong et al. 2009, §4.2), a fall scoring :data:`FALL_SCORE`;
* :func:`ball_landing` — a :class:`~mjxgait.sim.Measure` of a thrown ball's first landing point.

A paper's own fitness (an acceleration walk, a trial score, a throw distance) lives in its
package, ``mjxgait/papers/<paper>/fitness.py``.
"""

from __future__ import annotations

import jax.numpy as jnp

__all__ = ["FALL_SCORE", "ball_landing", "forward_speed"]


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
