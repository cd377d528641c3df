"""The niehaus2007 fitness: the acceleration walk of Niehaus et al. (2007), sec. VI-B, in cm.

    "A single test of a parameter set is performed by letting the robot run an almost constantly
    accelerated walk within a time limit of 20 seconds. The step size is increased after the duration of
    two walk motion cycles, which equals four steps. [...] In case of straight ahead walking, the
    increasing margin was 20 mm. The fitness value is defined by the distance covered in the desired walk
    direction [...] measured along the tape. A particle test ends early if [...] the robot falls down. If
    the distance covered until the fall is higher than 10 cm, the distance is taken as the fitness value,
    otherwise a fitness value of 0 is rewarded. [...] no movement into the desired walk direction [...] 0.
    [...] The robot's walk direction drifts away more than 45 degree from the desired walk direction [...] 0."

How we read it (each rule is a pure function below, tested on hand-made trajectories in
``tests/test_niehaus2007.py``):

* **Where the distance is measured**: at the feet (the midpoint of the two sole sites), as a tape on the
  floor measures a standing robot, not at the torso (a falling torso lunges forward). At a fall it is
  taken at the *fall onset*: the last sample before the fall at which the torso was still within
  :data:`FALL_ONSET_TILT_DEG` of upright (the paper gives no number: ours, with a sensitivity row).
* **Segments**: the walk is cut into the acceleration levels (two walk cycles each, the last one ending at
  the end of the test or at the fall onset). The feet midpoint is sampled at segment boundaries, which are
  all at the same gait phase, so the sideways sway of stepping cancels.
* **Drift**: the walk direction of a segment is its displacement; the test ends (0) when a segment that
  moved more than :data:`DRIFT_MIN_SEGMENT_CM` (ours) points more than 45 deg away from the desired
  direction. Measured per segment, not from the start: 100 cm forward then 60 cm sideways drifts. The last,
  partial segment (cut by the time limit or the fall onset) is judged only if it lasted a walk cycle or more.
  The first :data:`IN_PLACE_LEVELS` level is never judged: "the robot starts with zero speed" (sec. VI-B), its
  step is 0, so it has no walk direction to drift from, and its displacement is the sway of stepping in place
  (seed 0 of the stored forward runs walked 302 cm without falling and scored 0 from it, issue 40).
* **No movement**: a distance <= 0 in the desired direction scores 0.
"""

from __future__ import annotations

import jax.numpy as jnp

from mjxgait.fitness import FALL_SCORE

UNIT = "cm"

NIEHAUS2007_MIN_FALL_DISTANCE_CM = 10.0
"""A fall scores the distance covered until the fall only if it exceeds 10 cm (sec. VI-B)."""
NIEHAUS2007_MAX_DRIFT_DEG = 45.0
"""Abort (fitness 0) when the walk direction drifts more than 45 deg from the desired one (sec. VI-B)."""
DRIFT_MIN_SEGMENT_CM = 2.0
"""A segment's direction is judged only when it moved more than this (ours: the paper gives no number; at
the first level the step is 0 and the robot steps in place; one level of 10-20 mm steps covers 4-8 cm)."""
IN_PLACE_LEVELS = 1
"""Levels at the start that the drift rule does not judge: level 0 of the acceleration walk commands a step of 0
("the robot starts with zero speed", sec. VI-B), i.e. stepping in place, which has no walk direction."""
FALL_ONSET_TILT_DEG = 20.0
"""The fall onset: the last sample before the fall with the torso within this tilt of upright (ours)."""


def torso_tilt(rpy):
    """(..., R, 3) roll, pitch, yaw -> (..., R) angle of the torso's up axis from the vertical, rad."""
    return jnp.arccos(jnp.clip(jnp.cos(rpy[..., 0]) * jnp.cos(rpy[..., 1]), -1.0, 1.0))


def desired_unit(yaw0, direction_deg):
    """(..., 2) the desired walk direction in the world: ``direction_deg`` (0 forward, 90 left) turned by the
    heading at the start ``yaw0`` (rad)."""
    a = jnp.asarray(yaw0, jnp.float32) + jnp.deg2rad(jnp.asarray(direction_deg, jnp.float32))
    return jnp.stack([jnp.cos(a), jnp.sin(a)], axis=-1)


def fall_onset_index(tilt, fallen, fall_time, sample_dt, onset_tilt_deg=FALL_ONSET_TILT_DEG):
    """(...) int: the sample the test ends at: the last one (no fall), or the fall onset, the last sample at or
    before the fall with ``tilt`` (..., R) rad below ``onset_tilt_deg`` (sample 0 if none)."""
    r = tilt.shape[-1]
    idx = jnp.arange(r)
    fall_i = jnp.clip(jnp.floor(jnp.asarray(fall_time, jnp.float32) / sample_dt + 1e-4).astype(jnp.int32), 0, r - 1)
    upright = (tilt < jnp.deg2rad(onset_tilt_deg)) & (idx <= fall_i[..., None])
    onset = jnp.max(jnp.where(upright, idx, 0), axis=-1)
    return jnp.where(jnp.asarray(fallen, bool), onset, r - 1)


def segment_drift(feet_xy, unit, period, end_index, sample_dt, max_drift_deg=NIEHAUS2007_MAX_DRIFT_DEG,
                  min_segment_cm=DRIFT_MIN_SEGMENT_CM, in_place_levels=IN_PLACE_LEVELS):
    """(...) bool: some segment (an acceleration level, two walk cycles of ``period`` s, the last one cut at
    ``end_index``) after the first ``in_place_levels`` (stepping in place, step 0) moved more than
    ``min_segment_cm`` in a direction more than ``max_drift_deg`` off ``unit``.

    Args:
      feet_xy: (..., R, 2) feet midpoint, m, every ``sample_dt`` s from t = 0; unit: (..., 2) desired direction;
      period: (...) walk cycle T, s; end_index: (...) the last sample of the test.
    """
    r = feet_xy.shape[-2]
    t = jnp.arange(r, dtype=jnp.float32) * sample_dt
    seg_len = 2.0 * jnp.asarray(period, jnp.float32)[..., None]  # (..., 1)
    seg = jnp.floor(t / seg_len + 1e-6)  # (..., R) level of each sample
    idx = jnp.arange(r)
    end_index = jnp.asarray(end_index)[..., None]
    first = jnp.concatenate([jnp.zeros_like(seg[..., :1], bool), seg[..., 1:] > seg[..., :-1]], axis=-1)
    # a level's first sample closes the previous level; the test's last sample closes the level it is in
    closes_prev = first & (idx <= end_index)
    level = jnp.where(closes_prev, seg - 1.0, seg)
    start = jnp.clip(jnp.round(level * seg_len / sample_dt).astype(jnp.int32), 0, r - 1)
    p_start = jnp.take_along_axis(feet_xy, start[..., None], axis=-2)
    delta = 100.0 * (feet_xy - p_start)  # (..., R, 2) cm over the closed level
    # the test's last, partial level is judged only when it lasted a walk cycle or more: a shorter piece ends at
    # another gait phase than it began, and the sway of stepping would read as a direction
    last_long = (idx - start).astype(jnp.float32) * sample_dt >= seg_len[..., 0:1] / 2.0 - 1e-6
    judged = (closes_prev | ((idx == end_index) & last_long)) & (level >= in_place_levels)
    length = jnp.linalg.norm(delta, axis=-1)
    along = jnp.sum(delta * unit[..., None, :], axis=-1)
    off = along < length * jnp.cos(jnp.deg2rad(max_drift_deg))
    return jnp.any(judged & (length > min_segment_cm) & off, axis=-1)


def acceleration_walk_score(feet_xy, torso_rpy, sample_dt, direction_deg, period, fallen, fall_time, unstable=False,
                            min_fall_distance_cm=NIEHAUS2007_MIN_FALL_DISTANCE_CM,
                            max_drift_deg=NIEHAUS2007_MAX_DRIFT_DEG, min_segment_cm=DRIFT_MIN_SEGMENT_CM,
                            onset_tilt_deg=FALL_ONSET_TILT_DEG, in_place_levels=IN_PLACE_LEVELS):
    """Fitness of one acceleration walk of niehaus2007 sec. VI-B, in cm (pure JAX, batched over leading axes).

    Args:
      feet_xy: ``(..., R, 2)`` midpoint of the two soles, m, sampled every ``sample_dt`` s from t = 0.
      torso_rpy: ``(..., R, 3)`` torso roll, pitch, yaw at the same instants, rad (the start heading is
        ``yaw[0]``; the tilt marks the fall onset).
      direction_deg: desired walk direction relative to the start heading (0 forward, 90 left, ...), ``(...)``.
      period: ``(...)`` walk cycle ``stepDuration`` in s (the segments are two cycles long).
      fallen, fall_time: ``(...)`` whether and when (s) the robot fell; unstable: the simulation blew up (0).
      min_fall_distance_cm: a fall keeps its distance only above this (the paper: 10 cm; ``inf``: every fall
        scores 0, a stricter control of ours); max_drift_deg, min_segment_cm, onset_tilt_deg, in_place_levels: see
        the module (``in_place_levels=0``: the rule before issue 40, which judged the in-place level too).

    Returns:
      ``(...)`` fitness in cm: the feet's displacement along the desired direction from the start to the end
      of the test (the end of the walk, or the fall onset); 0 if it drifted, did not move that way, or fell
      within ``min_fall_distance_cm``.
    """
    feet_xy = jnp.asarray(feet_xy, jnp.float32)
    rpy = jnp.asarray(torso_rpy, jnp.float32)
    unit = desired_unit(rpy[..., 0, 2], direction_deg)  # (..., 2)
    end = fall_onset_index(torso_tilt(rpy), fallen, fall_time, sample_dt, onset_tilt_deg)
    p_end = jnp.take_along_axis(feet_xy, end[..., None, None], axis=-2)[..., 0, :]
    d_end = 100.0 * jnp.sum((p_end - feet_xy[..., 0, :]) * unit, axis=-1)  # cm
    fallen = jnp.asarray(fallen, bool)
    score = jnp.where(fallen, jnp.where(d_end > min_fall_distance_cm, d_end, 0.0), jnp.maximum(d_end, 0.0))
    drift = segment_drift(feet_xy, unit, period, end, sample_dt, max_drift_deg, min_segment_cm, in_place_levels)
    score = jnp.where(drift, 0.0, score)
    return jnp.where(jnp.asarray(unstable, bool), FALL_SCORE, score)


FEET_MEASURE = "feet_xy"
"""Name of the :class:`mjxgait.sim.measures.Measure` holding the feet midpoint track (:func:`feet_measure`)."""


def feet_measure(record_every: int, sensors=("l_sole_pos", "r_sole_pos")):
    """A Measure: the midpoint of the two sole-position sensors, ``(R, 2)`` m, every ``record_every`` control
    steps (the samples of ``Summary.torso_xyz``)."""
    from mjxgait.sim.measures import Measure

    a, b = sensors
    return Measure(FEET_MEASURE, (a, b), lambda ch, dt: 0.5 * (ch[a] + ch[b])[::record_every, :2])


def acceleration_walk(summary, direction_deg, period, sample_dt, min_fall_distance_cm=NIEHAUS2007_MIN_FALL_DISTANCE_CM,
                      **constants):
    """:func:`acceleration_walk_score` of a :class:`mjxgait.sim.Summary` recorded with :func:`feet_measure`
    (``sample_dt`` = the simulator's ``record_every * robot.control_period``)."""
    return acceleration_walk_score(summary.measures[FEET_MEASURE], summary.torso_rpy, sample_dt, direction_deg, period,
                                   summary.fallen, summary.fall_time, summary.unstable, min_fall_distance_cm,
                                   **constants)
