"""The hornby2005 fitness: score = velocity x straightness (Hornby et al. 2005, eq. 2-5, Table V)
and one simulated §II-C trial (:func:`hornby_trial`), in cm/min."""

from __future__ import annotations

import jax
import jax.numpy as jnp
import numpy as np


UNIT = "cm/min"


# --------------------------------------------------------------------------------------------
# Hornby et al. (2005), "Autonomous evolution of dynamic gaits with two quadruped robots":
# score = v * s   (eq. 2-5, Table V)
# --------------------------------------------------------------------------------------------

HORNBY_PSD_MIN_CM = 10.0
"""Smallest reliable PSD distance (cm); the ``10`` of hornby2005 eq. 4."""
HORNBY_PSD_MAX_CM = 80.0
"""Largest reliable PSD distance (cm); the ``80`` of hornby2005 eq. 4."""


def hornby_straightness(theta_deg, d_stop_cm):
    """Straightness score ``s(theta, d_stop)`` of hornby2005 eq. 4-5.

    ``s = (d (f - 1) + 80 - 10 f) / 70`` with ``f(theta) = 1 - |theta| / 90 deg``, ``d`` the
    stop distance to the target strip clipped to the PSD's reliable range ``[10, 80]`` cm.

    Zero rule. The text says a robot gets zero "if theta is greater than, or equal to, 90 deg",
    but Table V lists ``s(+-90, 45) = 0.5`` and ``s(+-90, 10) = 1.0``, i.e. eq. 4 evaluated at
    exactly 90 deg. We follow Table V: eq. 4 holds for ``|theta| <= 90`` deg (so at exactly 90
    deg ``s = (80 - d) / 70``) and ``s = 0`` only for ``|theta| > 90`` deg (the robot turned
    past the point where it could see the target; a lost target is handled by
    :func:`hornby_score`). Every Table V entry is reproduced exactly.

    Args:
      theta_deg: heading error to the target in degrees, scalar or array.
      d_stop_cm: distance to the target at the end of the trial in cm, broadcastable.

    Returns:
      Straightness in ``[0, 1]``, broadcast shape of the inputs.
    """
    theta = jnp.abs(jnp.asarray(theta_deg, jnp.float32))
    d = jnp.clip(jnp.asarray(d_stop_cm, jnp.float32), HORNBY_PSD_MIN_CM, HORNBY_PSD_MAX_CM)
    f = 1.0 - theta / 90.0
    s = (d * (f - 1.0) + HORNBY_PSD_MAX_CM - HORNBY_PSD_MIN_CM * f) / (
        HORNBY_PSD_MAX_CM - HORNBY_PSD_MIN_CM
    )
    return jnp.where(theta > 90.0, 0.0, s)


def hornby_score(d_start_cm, d_stop_cm, time_s, theta_deg, fallen=False, target_lost=False):
    """Trial score ``v * s`` of hornby2005 eq. 2-3.

    ``v = (d_start - d_stop) / time`` is the approach speed towards the target strip in
    **cm/s** (the paper reports cm/min: multiply by 60). ``s`` is :func:`hornby_straightness`.
    The score is 0 when the robot fell or lost sight of the target. Negative ``v`` (moving
    away) is kept, as in eq. 3. Distances are used as given for ``v`` (the PSD clipping only
    enters ``s``, as in the paper).

    Args:
      d_start_cm: distance to the target at the start, cm.
      d_stop_cm: distance to the target at the end, cm.
      time_s: trial duration, seconds (> 0).
      theta_deg: heading error to the target at the end, degrees.
      fallen: bool (array), the robot fell.
      target_lost: bool (array), the target was not found at the end.

    Returns:
      Score in cm/s, broadcast shape of the inputs.
    """
    d_start = jnp.asarray(d_start_cm, jnp.float32)
    d_stop = jnp.asarray(d_stop_cm, jnp.float32)
    v = (d_start - d_stop) / jnp.asarray(time_s, jnp.float32)
    score = v * hornby_straightness(theta_deg, d_stop)
    failed = jnp.asarray(fallen, bool) | jnp.asarray(target_lost, bool)
    return jnp.where(failed, 0.0, score)


# --------------------------------------------------------------------------------------------
# Hornby et al. (2005) §II-C: one evaluation trial in simulation
# --------------------------------------------------------------------------------------------


def hornby_trial(key, summary, *, d_start_cm=80.0, stop_cm: float = 20.0, record_dt: float = 0.04,
                 psd_noise_cm: float = 2.0, psd_readings: int = 7, heading_noise_deg: float = 2.0,
                 start_heading_deg: float = 6.0, start_time: float = 0.0):
    """Score of one hornby2005 trial (§II-C) from a simulated walk, in **cm/min** (the unit of the
    paper's fitness axes: its best trot scored 630 and walked 650 cm/min).

    The robot starts (t = 0) facing a target strip ``d_start_cm`` ahead (§II-C: within the PSD's
    reliable 10-80 cm; the caller draws it per trial, :func:`mjxgait.papers.hornby2005.experiment.trial_scores`);
    its centring on the strip is off by ``U(-start_heading_deg, start_heading_deg)`` (§II-C: the
    robot turns until the strip lies within +-6 deg of the image centre). It measures that distance,
    then spends ``start_time`` s switching into the gait (§III: "the robot spends one second switching
    gait parameters ... it would often turn slightly": the switch is simulated, so is any turn it
    causes) and walks; the walk time and distance of eq. 3 both count from the end of the switch
    (:func:`trial_geometry`).
    The trial ends at the end of the walk or as soon as the torso comes within ``stop_cm`` of the strip
    (the wall, §II-C: 20 cm): the stop rule. Measurements: start and stop distances are the true ones
    plus the mean of ``psd_readings`` PSD readings' noise ``N(0, psd_noise_cm)`` (the paper averages
    seven readings); the heading error theta to the strip gets ``N(0, heading_noise_deg)``. Then
    eq. 2-5 (:func:`hornby_score`): ``60 v s``; a fall (or an unstable simulation) scores 0, a target
    at ``|theta| > 90`` deg is lost (0). The noise levels are our estimates (the paper gives none).
    The walk itself varies per trial through the rollout (servo offsets, floor friction:
    :func:`mjxgait.papers.hornby2005.experiment.trial_variants`), not here.

    Args:
      key: PRNG key of this trial.
      summary: one rollout's :class:`mjxgait.sim.Summary` (torso trajectory every ``record_dt`` s).
      d_start_cm: distance to the strip at the start (scalar, may be traced).

    Returns:
      () score in cm/min.
    """
    k_b, k_d0, k_d1, k_th = jax.random.split(key, 4)
    off = jnp.deg2rad(start_heading_deg) * jax.random.uniform(k_b, minval=-1.0, maxval=1.0)
    d_start, d_stop, time, theta = trial_geometry(summary, d_start_cm, off, stop_cm=stop_cm, record_dt=record_dt,
                                                  start_time=start_time)
    sd = psd_noise_cm / jnp.sqrt(float(psd_readings))
    d_start_m = d_start + sd * jax.random.normal(k_d0)
    d_stop_m = d_stop + sd * jax.random.normal(k_d1)
    theta_m = theta + heading_noise_deg * jax.random.normal(k_th)
    fallen = summary.fallen | summary.unstable
    return 60.0 * hornby_score(d_start_m, d_stop_m, time, theta_m, fallen=fallen, target_lost=jnp.abs(theta_m) > 90.0)


def trial_geometry(summary, d_start_cm, bearing_offset, *, stop_cm: float = 20.0, record_dt: float = 0.04,
                   start_time: float = 0.0):
    """True (noiseless) quantities of eq. 3-4 for one §II-C trial: ``(d_start, d_stop, time, theta)``.

    The strip lies ``d_start_cm`` from the start position (t = 0), along the start heading turned by
    ``bearing_offset`` (rad). The timed walk begins after the ``start_time`` s switch, so ``d_start``
    is the distance at that instant and ``time`` counts from it: distance and time cover the same
    interval (a gait that already moves during its switch gains nothing from it). The walk stops at
    its end or at the first record, from the switch on, within ``stop_cm`` of the strip.
    """
    xy = summary.torso_xyz[:, :2] * 100.0  # (R, 2) cm, record k at t = k * record_dt
    i0 = min(int(round(start_time / record_dt)), xy.shape[0] - 1)
    bearing = summary.start_yaw + bearing_offset
    target = xy[0] + d_start_cm * jnp.stack([jnp.cos(bearing), jnp.sin(bearing)])
    dist = jnp.linalg.norm(target - xy, axis=-1)  # (R,)
    close = (dist < stop_cm) & (jnp.arange(xy.shape[0]) >= i0)
    early = jnp.any(close)
    k = jnp.argmax(close)
    end_xy = jnp.where(early, xy[k], summary.final_xyz[:2] * 100.0)
    end_yaw = jnp.where(early, summary.torso_rpy[k, 2], summary.torso_rpy[-1, 2])
    time = jnp.maximum(jnp.where(early, k * record_dt, summary.duration) - i0 * record_dt, record_dt)
    to_t = target - end_xy
    theta = jnp.rad2deg(jnp.angle(jnp.exp(1j * (jnp.arctan2(to_t[1], to_t[0]) - end_yaw))))
    return dist[i0], jnp.linalg.norm(to_t), time, theta


# --------------------------------------------------------------------------------------------
# Walk statistics of given gaits (noiseless): forward speed after the gait switch, heading, falls
# --------------------------------------------------------------------------------------------


def speed_cm_min(simulator, params_full, variants=None, switch_s: float = 0.0) -> np.ndarray:
    """Forward speed (cm/min) of gaits along the start heading, from ``switch_s`` s (the end of the
    gait switch) to the end of the walk; falls count 0."""
    return walk_stats(simulator, params_full, variants, switch_s)["speed"]


def walk_stats(simulator, params_full, variants=None, switch_s: float = 0.0) -> dict:
    """One noiseless rollout per gait: forward speed (cm/min) after ``switch_s``, heading change (deg)
    over the walk, fallen."""
    return walk_outcome(simulator, simulator.rollout(jnp.asarray(params_full, jnp.float32), variants=variants), switch_s)


def walk_outcome(simulator, s, switch_s):
    """Forward speed (cm/min) after ``switch_s``, heading change (deg) and fallen of rolled-out
    summaries ``s`` (a fall or a blown-up simulation counts speed 0)."""
    dt = simulator.robot.control_period * simulator.record_every
    i0 = int(round(switch_s / dt))
    yaw = s.start_yaw
    head = jnp.stack([jnp.cos(yaw), jnp.sin(yaw)], axis=-1)
    d = jnp.sum((s.final_xyz[:, :2] - s.torso_xyz[:, i0, :2]) * head, axis=-1)
    speed = 60.0 * 100.0 * d / (s.duration - i0 * dt)
    bad = s.fallen | s.unstable
    return {"speed": np.asarray(jnp.where(bad, 0.0, speed)),
            "heading_deg": np.rad2deg(np.asarray(s.torso_rpy[:, -1, 2] - s.start_yaw)),
            "fallen": np.asarray(bad)}
