"""The kawai fitness: throw distance from the toe to the ball's first landing point (Kawai et al.,
RoboCup 2012, §4 and Fig. 5), in cm, from the :func:`mjxgait.fitness.ball_landing` measure."""

from __future__ import annotations

import jax.numpy as jnp

from mjxgait.fitness import FALL_SCORE

UNIT = "cm"


def throw_distance(summary, measure: str = "ball_landing") -> jnp.ndarray:
    """Throw distance in cm from a :class:`mjxgait.sim.Summary` with a :func:`ball_landing` measure.

    Kawai et al. measure the distance from the robot's toe to the ball's fall point "regardless of
    the posture after throwing" (§4), so a fall of the robot is *not* penalised here. A ball that
    lands behind the toe scores 0 (the paper's throws all go forward; a negative distance would
    reward dropping it far behind less than at the heel), as does a ball that has not landed by the
    end of the rollout or an unstable simulation. The paper's objective is the mean of 2 trials:
    :func:`mjxgait.experiments.gait_problem` with ``trials=2``.
    """
    m = summary.measures[measure]
    d = 100.0 * m[..., 0]
    ok = (m[..., 1] > 0.5) & ~summary.unstable
    return jnp.where(ok, jnp.maximum(d, 0.0), FALL_SCORE)
