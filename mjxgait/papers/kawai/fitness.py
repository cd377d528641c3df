"""The kawai fitness: throw distance from the toe to the ball's first landing point (Kawai et al.,
RoboCup 2012, §4 and Fig. 5), in cm, from the :func:`mjxgait.fitness.ball_landing` measure."""

from __future__ import annotations

import jax.numpy as jnp

from mjxgait.fitness import FALL_SCORE

UNIT = "cm"


def throw_distance(summary, measure: str = "ball_landing") -> jnp.ndarray:
    """Throw distance in cm from a :class:`mjxgait.sim.Summary` with a :func:`ball_landing` measure.

    Kawai et al. measure "the distance between a robot's toe and a ball fall point" (§4, Fig. 5)
    "regardless of the posture after throwing (keep standing or not)", so a fall of the robot is
    *not* penalised here. The paper states no rule for a ball that lands behind the toe, so the
    distance is **signed** along the throwing direction (+x): a ball landing behind the toe scores
    negative (issue 25; clipping it to 0 made a flat plateau of equal scores). A ball that has not
    landed by the end of the rollout, or an unstable simulation, scores ``FALL_SCORE`` (0). The
    paper's objective is the mean of 2 trials: :func:`mjxgait.experiment.gait_problem` with
    ``trials=2``.
    """
    m = summary.measures[measure]
    d = 100.0 * m[..., 0]
    ok = (m[..., 1] > 0.5) & ~summary.unstable
    return jnp.where(ok, d, FALL_SCORE)
