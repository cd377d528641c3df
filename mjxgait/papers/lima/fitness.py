"""The lima fitness: distance walked in metres (Lima et al. §3: "the objective function f(x) gives
the distance, in meters"), maximised, measured at the feet so that a fall never adds its lunge.

Two pieces:

* :func:`support_measure` -- a :class:`mjxgait.sim.Measure` that records, per rollout, the
  horizontal displacement of the **centre of support** (the midpoint of the two soles, sites
  ``left_sole`` / ``right_sole``) from t = 0 to the end of the walk or to the **fall onset**, the
  first instant the torso tilts beyond ``onset_tilt_deg`` or drops below ``onset_height`` m;
* :func:`walk_distance` -- the fitness from a :class:`mjxgait.sim.Summary` carrying that measure.

Why at the feet: a walk moves the robot by moving its feet; a forward fall moves the torso (the
committed torso-based fitness scored about 90 % of x0's 0.080 m as the lunge of its fall) but not
the soles, which stay where they were when the robot lost its balance.
"""

from __future__ import annotations

import jax.numpy as jnp

from mjxgait.fitness import FALL_SCORE
from mjxgait.sim import Measure

UNIT = "m"
SUPPORT = "support"  # the measure's name in Summary.measures
SOLES = ("left_sole_pos", "right_sole_pos")  # the models' framepos sensors of the sole sites


# --------------------------------------------------------------------------------------------
# Lima et al., "Optimization of a humanoid robot gait: multilocal optimization approach":
# "the objective function f(x) gives the distance, in meters" (§3), maximised
# --------------------------------------------------------------------------------------------


def _tilt(quat):
    cos = 1 - 2 * (quat[..., 1] ** 2 + quat[..., 2] ** 2)
    return jnp.arccos(jnp.clip(cos, -1.0, 1.0))


def support_measure(onset_tilt_deg: float, onset_height: float) -> Measure:
    """The centre of support's displacement up to the fall onset: ``Summary.measures["support"]``
    is ``(dx, dy, t_onset)`` per rollout (m, m, s; ``t_onset`` = the walk time when it never falls).

    Args:
      onset_tilt_deg: the fall onset is the first frame whose torso tilt exceeds this (degrees).
      onset_height: ... or whose torso is lower than this (m).
    """
    if not onset_tilt_deg > 0 or not onset_height >= 0:
        raise ValueError(f"support_measure: onset_tilt_deg must be > 0 and onset_height >= 0, got "
                         f"{onset_tilt_deg!r}, {onset_height!r}")
    lim = float(jnp.deg2rad(onset_tilt_deg))

    def reduce(ch, dt):
        c = 0.5 * (ch[SOLES[0]][:, :2] + ch[SOLES[1]][:, :2])  # (steps + 1, 2)
        bad = (_tilt(ch["torso_quat"]) > lim) | (ch["torso_pos"][:, 2] < onset_height)
        n = c.shape[0]
        onset = jnp.where(jnp.any(bad), jnp.argmax(bad), n - 1)
        d = c[onset] - c[0]
        return jnp.stack([d[0], d[1], onset * dt])

    return Measure(SUPPORT, (*SOLES, "torso_quat", "torso_pos"), reduce)


def walk_distance(summary) -> jnp.ndarray:
    """Distance walked forward in metres, from a :class:`mjxgait.sim.Summary` with the
    :func:`support_measure` (the lima experiment: the start transition and one 10-keyframe cycle).

    ``d = (c(t_end) - c(0)) . h``: ``c`` the centre of support (midpoint of the soles), ``h`` the
    torso's horizontal heading at t = 0, ``t_end`` the end of the walk or the fall onset.
    **Falls** (the paper does not say how SimTwo scored one): a walk whose fall begins at ``t_f``
    scores ``d(t_f) * t_f / T`` when ``d(t_f) > 0`` (the distance its feet covered, scaled by the
    share of the walk it stood: less than walking that far upright) and ``d(t_f)`` otherwise, so a
    fall never scores its lunge nor more than a standing walk; the simulator's ``fallen`` counts it.
    A blown-up simulation scores :data:`FALL_SCORE`. Walking backwards scores negative.
    """
    m = summary.measures[SUPPORT]
    yaw = summary.start_yaw
    d = m[..., 0] * jnp.cos(yaw) + m[..., 1] * jnp.sin(yaw)
    fell = m[..., 2] < summary.duration - 1e-6
    share = jnp.where(fell, m[..., 2] / summary.duration, 1.0)
    score = jnp.where(d > 0, d * share, d)
    return jnp.where(summary.unstable, FALL_SCORE, score)
