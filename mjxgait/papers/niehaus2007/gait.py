"""The parameterised humanoid walk of Niehaus, Roefer and Laue (2007), Table I (22 parameters).

    Niehaus, C., Roefer, T., Laue, T. (2007), "Gait optimization on a humanoid robot using particle
    swarm optimization", sec. IV (gait modelling), Table I (ranges), Table II (best sets).

The paper describes the walking engine in words and two figures (Fig. 3, Fig. 4); the formulas below
are ours, chosen to match every description, and say where they interpret it. Foot positions are
computed in the ground-aligned frame at the *hip point* (the centre between the two hip joints),
x forward, y left, z up, in mm, then turned into joint angles by
:func:`mjxgait.kinematics.humanoid_leg_ik` (the sole kept parallel to the ground).

Walk cycle
----------
A walk motion cycle (two steps) lasts ``stepDuration`` ms; phase ``phi = t / T``. Each leg has a local
phase ``u = phi - offset`` (mod 1), offset 0 for the left and 0.5 for the right leg, ``u = 0`` at
lift-off. With ``d = doubleSupport`` a leg swings for ``s = 0.5 - d`` of the cycle and stands for
``0.5 + d`` (both feet are on the ground for ``d`` twice per cycle: the double support of stepX).

* **stepX** (Fig. 3, left): on the ground the foot moves backward at the constant speed that carries the
  body one *step* (the commanded step vector, mm) per half cycle, i.e. it travels ``(1 + 2d)`` steps from
  ``front`` to ``-rear`` with ``front / rear = stepRearFrontRatio``; in the air it returns on a half-cosine
  (sine-shaped) path. The step vector orients the motion: forward, sideways or diagonal; a rotation
  command (rad per step) turns the foot about the hip point in the same way (no hip yaw: the robot turns
  by sliding its soles, sec. III). The step is sampled once per leg cycle (a quarter cycle after lift-off; the
  old step sets the rear end of the swing, the new one its front end), so a changing command never makes a foot jump.
* **stepHeight** (Fig. 3, right), phases ground, lift, air, down: while the leg swings its height above
  ``stepOriginZ`` is a bump of height ``stepHeightAir`` that rises on a half cosine until the fraction
  ``stepHeightAirPick`` of the (lift + air) time, stays at the top for ``stepHeightAirLength`` and comes
  down on a half cosine; while the *opposite* leg swings the same bump with the ``stepHeightGround*``
  parameters (0 in Table I: the stance foot stays flat).
* **bodyShift** (Fig. 4, right): the upper body moves sideways over the stance foot,
  ``shift = bodyShiftOrigin + A w(phi + bodyShiftPhaseShift)`` with amplitude
  ``A = stepOriginY + bodyShiftFootDiff`` ("the magnitude of the oscillation in dependency to the
  stepOriginY"), ``w`` a cosine that is -1 (body over the right foot) in the middle of the left swing and
  +1 in the middle of the right swing, flattened to plateaus of relative length ``bodyShiftPause``. The
  feet move by ``-shift`` relative to the hip.
* **bodyTilt** (Fig. 4, left): the robot bends forward at the hips (the KHR-1 has no waist joint) by
  ``tilt = bodyTiltOrigin + bodyTiltScale * |step|_cm * g(2 phi + bodyTiltPhaseShift)`` rad, ``g`` a
  cosine per step whose negative lobes are scaled by ``bodyTiltBackFrontRatio`` (the ratio between
  leaning backward and forward). *Our reading*: bodyTiltScale is rad per cm of step size; per mm, the
  Table II value (-0.0025) would tilt the body by 0.3 rad at the 12 cm top step, beyond the 0-0.15 range
  of Fig. 4.
* **arms**: the shoulder pitch of each arm is ``armTiltScale`` times the opposite leg's fore-aft angle
  (``atan2(x_foot, -z_foot)``), so it swings with the opposite leg; the shoulder roll is
  ``pi/2 + armRollOrigin`` (*our reading*: armRollOrigin is the arm's roll from the horizontal, -1.0 rad
  holds the hands 0.57 rad out from the body); elbows and head stay at 0.

Step lengths are in mm per step, the body moves one step per half cycle: ``v = 2 |step| / T``.
"""

from __future__ import annotations

from collections.abc import Callable

import jax
import jax.numpy as jnp
import numpy as np

from mjxgait import kinematics

__all__ = [
    "NIEHAUS2007_CONSTANTS",
    "NIEHAUS2007_FREE",
    "NIEHAUS2007_LOWER",
    "NIEHAUS2007_NAMES",
    "NIEHAUS2007_TABLE2",
    "NIEHAUS2007_UNITS",
    "NIEHAUS2007_UPPER",
    "KHR1_GEOMETRY",
    "OMNI_DIRECTIONS",
    "HumanoidGeometry",
    "OmniWalk",
    "niehaus2007_acceleration_step",
    "niehaus2007_feet",
    "niehaus2007_period",
    "niehaus2007_walk",
    "sole_meeting_step_mm",
]

NIEHAUS2007_NAMES: tuple[str, ...] = (
    "stepDuration", "stepOriginX", "stepOriginY", "stepOriginZ", "stepRearFrontRatio", "doubleSupport",
    "stepHeightAir", "stepHeightAirPick", "stepHeightAirLength", "stepHeightGround", "stepHeightGroundPick",
    "stepHeightGroundLength", "bodyShiftOrigin", "bodyShiftFootDiff", "bodyShiftPause", "bodyShiftPhaseShift",
    "bodyTiltOrigin", "bodyTiltScale", "bodyTiltPhaseShift", "bodyTiltBackFrontRatio", "armTiltScale",
    "armRollOrigin",
)
"""The 22 parameters of Table I, in table order (units: ms, mm, rad, fractions)."""

NIEHAUS2007_UNITS: dict[str, str] = {
    "stepDuration": "ms", "stepOriginX": "mm", "stepOriginY": "mm", "stepOriginZ": "mm",
    "stepRearFrontRatio": "1", "doubleSupport": "cycle fraction", "stepHeightAir": "mm",
    "stepHeightAirPick": "phase fraction", "stepHeightAirLength": "phase fraction", "stepHeightGround": "mm",
    "stepHeightGroundPick": "phase fraction", "stepHeightGroundLength": "phase fraction", "bodyShiftOrigin": "mm",
    "bodyShiftFootDiff": "mm", "bodyShiftPause": "cycle fraction", "bodyShiftPhaseShift": "cycle fraction",
    "bodyTiltOrigin": "rad", "bodyTiltScale": "rad/cm", "bodyTiltPhaseShift": "cycle fraction",
    "bodyTiltBackFrontRatio": "1", "armTiltScale": "1", "armRollOrigin": "rad",
}
"""The unit of every Table I parameter, as the module docstring reads them ("1": a ratio)."""

_TABLE1 = {  # niehaus2007 Table I: (min, max); one value for the eight constants
    "stepDuration": (1000.0, 2000.0),
    "stepOriginX": (-10.0, 10.0),
    "stepOriginY": (30.0, 50.0),
    "stepOriginZ": (-190.0, -170.0),
    "stepRearFrontRatio": (0.5, 2.0),
    "doubleSupport": (0.0, 0.2),
    "stepHeightAir": (10.0, 30.0),
    "stepHeightAirPick": (0.5,),
    "stepHeightAirLength": (0.0,),
    "stepHeightGround": (0.0,),
    "stepHeightGroundPick": (0.5,),
    "stepHeightGroundLength": (0.0,),
    "bodyShiftOrigin": (0.0,),
    "bodyShiftFootDiff": (-15.0, 15.0),
    "bodyShiftPause": (0.0,),
    "bodyShiftPhaseShift": (-0.1, 0.1),
    "bodyTiltOrigin": (0.0, 0.05),
    "bodyTiltScale": (-0.005, 0.0),
    "bodyTiltPhaseShift": (0.0, 0.2),
    "bodyTiltBackFrontRatio": (0.1, 0.3),
    "armTiltScale": (0.0, 0.5),
    "armRollOrigin": (-1.0,),
}
NIEHAUS2007_CONSTANTS: dict[str, float] = {n: v[0] for n, v in _TABLE1.items() if len(v) == 1}
"""The eight constants of Table I (cursive in the paper)."""
NIEHAUS2007_FREE: tuple[str, ...] = tuple(n for n in NIEHAUS2007_NAMES if n not in NIEHAUS2007_CONSTANTS)
"""The 14 searched parameters, in table order."""
NIEHAUS2007_LOWER = np.array([_TABLE1[n][0] for n in NIEHAUS2007_NAMES], dtype=np.float32)
"""(22,) Table I minima (constants: their value)."""
NIEHAUS2007_UPPER = np.array([_TABLE1[n][-1] for n in NIEHAUS2007_NAMES], dtype=np.float32)
"""(22,) Table I maxima (constants: their value)."""

NIEHAUS2007_TABLE2: dict[int, dict[str, float]] = {
    0: dict(stepDuration=1399.52, stepOriginX=-3.46, stepOriginY=37.90, stepOriginZ=-182.16, stepRearFrontRatio=1.703,
            doubleSupport=0.062, stepHeightAir=21.42, bodyShiftFootDiff=8.06, bodyShiftPhaseShift=-0.030,
            bodyTiltOrigin=0.048, bodyTiltScale=-0.0025, bodyTiltPhaseShift=0.027, bodyTiltBackFrontRatio=0.166,
            armTiltScale=0.351),
    90: dict(stepDuration=1154.03, stepOriginX=-3.98, stepOriginY=49.88, stepOriginZ=-190.0, stepRearFrontRatio=1.680,
             doubleSupport=0.0, stepHeightAir=13.71, bodyShiftFootDiff=-11.52, bodyShiftPhaseShift=-0.069,
             bodyTiltOrigin=0.042, bodyTiltScale=-0.0023, bodyTiltPhaseShift=0.091, bodyTiltBackFrontRatio=0.100,
             armTiltScale=0.433),
}
"""Table II: the best sets found on the real robot for 0 deg (150 cm) and 90 deg (96 cm) (free parameters)."""

_IDX = {n: i for i, n in enumerate(NIEHAUS2007_NAMES)}


class HumanoidGeometry(tuple):
    """``(l1, l2, h, hip_y)`` in m: thigh, shank, ankle point to sole, lateral hip-joint offset from the
    hip point (a plain tuple of floats: static under jit)."""

    __slots__ = ()

    def __new__(cls, l1: float, l2: float, h: float, hip_y: float):
        return super().__new__(cls, (float(l1), float(l2), float(h), float(hip_y)))

    l1 = property(lambda self: self[0])
    l2 = property(lambda self: self[1])
    h = property(lambda self: self[2])
    hip_y = property(lambda self: self[3])


KHR1_GEOMETRY = HumanoidGeometry(0.09, 0.09, 0.03, 0.03)
"""The leg of ``models/kondo_khr1.xml`` (21 cm hip to sole, sec. III); the robot's own values are read
from the model by :func:`mjxgait.papers.niehaus2007.geometry`."""


def niehaus2007_period(params) -> jax.Array:
    """Walk-cycle duration ``T = stepDuration / 1000`` in s; params ``(..., 22)`` -> ``(...)``."""
    return jnp.asarray(params)[..., _IDX["stepDuration"]] * 1e-3


def niehaus2007_acceleration_step(t, period, margin_mm=20.0, max_step_mm=None):
    """Step size (mm per step) of the acceleration walk of sec. VI-B at time ``t``.

    "The step size is increased after the duration of two walk motion cycles, which equals four steps ... In
    case of straight ahead walking, the increasing margin was 20 mm": the step is ``floor(t / 2T) * margin``,
    starting from 0 (zero speed), a fixed ``margin_mm`` per level whatever the cycle T; ``max_step_mm``
    optionally caps it (None: no cap, the literal rule; the paper's "theoretical maximum step size" is where
    this ends at 20 s: 140 mm at T = 1.4 s, 180 mm at T = 1.0 s).
    """
    period = jnp.asarray(period)
    step = jnp.floor(jnp.maximum(t, 0.0) / (2.0 * period) + 1e-6) * margin_mm
    return step if max_step_mm is None else jnp.minimum(step, max_step_mm)


def sole_meeting_step_mm(step_origin_y_mm, double_support, plate_offset_mm: float = 5.0,
                         foot_width_mm: float = 65.0):
    """The sideways step (mm per step) at which the two soles meet, for stepOriginY ``step_origin_y_mm`` and
    ``double_support`` d (the "theoretical maximum step size" sideways, sec. VI-B, in our reading).

    In a sideways walk (stepX along y) the closing foot touches down at the front end of its swing, ``front (1 + 2d)
    step`` towards the other foot, just when the other foot is at the rear end of its stance, ``rear (1 + 2d) step``
    towards it; ``front + rear = 1``, so the sole centres are ``2 y + 2 offset - (1 + 2d) step`` apart (each plate is
    ``plate_offset_mm`` outward of its ankle, ``models/kondo_khr1.xml``), and 90 x ``foot_width_mm`` plates (sec.
    III) touch when that equals the width."""
    return (2.0 * jnp.asarray(step_origin_y_mm) + 2.0 * plate_offset_mm - foot_width_mm) / (
        1.0 + 2.0 * jnp.asarray(double_support))


def _ease(v):
    """Half-cosine 0 -> 1 on v in [0, 1] (clipped)."""
    return 0.5 - 0.5 * jnp.cos(jnp.pi * jnp.clip(v, 0.0, 1.0))


def _bump(v, pick, length):
    """stepHeight shape over the lift/air/down part v in [0, 1): rise until ``pick (1 - length)``, hold for
    ``length``, fall; 0 outside [0, 1)."""
    a = jnp.clip(pick * (1.0 - length), 1e-3, 1.0)
    b = jnp.clip(a + length, a, 1.0 - 1e-3)
    up = _ease(v / a)
    down = 1.0 - _ease((v - b) / (1.0 - b))
    inside = (v >= 0.0) & (v < 1.0)
    return jnp.where(inside, jnp.where(v < b, up, down), 0.0)


def _as_command(command) -> Callable:
    if command is None:
        return lambda t: jnp.zeros(3)
    if callable(command):
        return command
    c = jnp.asarray(command, jnp.float32)
    return lambda t: c


def niehaus2007_feet(params, t, command=None):
    """Sole targets and body pose of the walk at time ``t``.

    Args:
      params: ``(22,)`` Table I parameters (``NIEHAUS2007_NAMES`` order, physical units).
      t: scalar time, s.
      command: the walk command: ``(3,)`` step per half cycle ``(forward mm, sideways mm, rotation rad)``,
        or a pure function ``t -> (3,)`` (sampled once per leg cycle), or None (stepping in place).

    Returns:
      ``(feet, tilt, arm_pitch)``: ``(2, 3)`` sole centres (left, right) relative to the hip point in the
      ground-aligned frame, mm; the body tilt, rad (+ forward); ``(2,)`` shoulder pitch (left, right), rad.
    """
    params = jnp.asarray(params, jnp.float32)
    p = lambda n: params[_IDX[n]]  # noqa: E731
    cmd = _as_command(command)
    period = niehaus2007_period(params)
    phi = jnp.asarray(t, jnp.float32) / period
    d = jnp.clip(p("doubleSupport"), 0.0, 0.45)
    s = 0.5 - d  # swing fraction of the cycle
    ratio = jnp.maximum(p("stepRearFrontRatio"), 1e-3)
    front, rear = ratio / (1.0 + ratio), 1.0 / (1.0 + ratio)
    offsets = jnp.array([0.0, 0.5])
    side = jnp.array([1.0, -1.0])  # left, right

    def leg(offset, sgn):
        total = phi - offset
        c = jnp.floor(total)
        u = total - c
        # step vectors (3,) of this and the previous leg cycle, sampled a quarter cycle after lift-off (away from
        # the level changes of the acceleration walk at multiples of 2T) by one expression, so that the
        # previous cycle's "new" is bit for bit this cycle's "old"
        new, old = cmd((c + offset + 0.25) * period), cmd((c - 1.0 + offset + 0.25) * period)
        travel_new, travel_old = (1.0 + 2.0 * d) * new, (1.0 + 2.0 * d) * old
        a = -rear * travel_old  # rear end of the swing (where the last stance ended)
        b = front * travel_new  # front end: touchdown
        e = rear * travel_new
        swing = u < s
        q = jnp.where(swing, a + (b - a) * _ease(u / s), b - (b + e) * (u - s) / (1.0 - s))  # (3,) x, y, rot
        neutral = jnp.stack([p("stepOriginX"), sgn * p("stepOriginY")])
        c_r, s_r = jnp.cos(q[2]), jnp.sin(q[2])
        xy = jnp.stack([c_r * neutral[0] - s_r * neutral[1], s_r * neutral[0] + c_r * neutral[1]]) + q[:2]
        z = (p("stepOriginZ")
             + p("stepHeightAir") * _bump(u / s, p("stepHeightAirPick"), p("stepHeightAirLength"))
             + p("stepHeightGround") * _bump((u - 0.5) / s, p("stepHeightGroundPick"), p("stepHeightGroundLength")))
        return jnp.concatenate([xy, z[None]]), jnp.linalg.norm(new[:2])

    feet, step = jax.vmap(leg)(offsets, side)
    # bodyShift: -1 (over the right foot) in the middle of the left swing, +1 in the middle of the right swing
    w = -jnp.cos(2.0 * jnp.pi * (phi + p("bodyShiftPhaseShift") - 0.5 * s))
    w = jnp.clip(w / jnp.maximum(1.0 - p("bodyShiftPause"), 1e-3), -1.0, 1.0)
    shift = p("bodyShiftOrigin") + (p("stepOriginY") + p("bodyShiftFootDiff")) * w
    feet = feet.at[:, 1].add(-shift)
    # bodyTilt: one oscillation per step, backward lobes scaled by bodyTiltBackFrontRatio
    g = jnp.cos(2.0 * jnp.pi * (2.0 * phi + p("bodyTiltPhaseShift")))
    g = jnp.where(g > 0.0, g, p("bodyTiltBackFrontRatio") * g)
    tilt = p("bodyTiltOrigin") + p("bodyTiltScale") * 0.1 * jnp.max(step) * g
    # arms swing with the opposite leg's fore-aft angle
    leg_angle = jnp.arctan2(feet[:, 0] - p("stepOriginX"), -feet[:, 2])
    arm_pitch = p("armTiltScale") * leg_angle[::-1]
    return feet, tilt, arm_pitch


def niehaus2007_walk(params, t, command=None, geometry: HumanoidGeometry = KHR1_GEOMETRY):
    """Joint targets of the walk at time ``t``.

    Args:
      params: ``(22,)`` Table I parameters; t: scalar time, s; command: as :func:`niehaus2007_feet`;
      geometry: the leg, m.

    Returns:
      ``(17,)`` joint targets, rad, in the actuator order of ``models/kondo_khr1.xml``: left leg, right leg
      (hip roll, hip pitch, knee, ankle pitch, ankle roll), left arm, right arm (shoulder pitch, shoulder
      roll, elbow), head. Unreachable soles are brought to the nearest reachable leg length (no NaN).
    """
    params = jnp.asarray(params, jnp.float32)
    feet, tilt, arm_pitch = niehaus2007_feet(params, t, command)
    l1, l2, h, hip_y = geometry
    hips = jnp.array([[0.0, hip_y, 0.0], [0.0, -hip_y, 0.0]], jnp.float32)
    theta, _ = kinematics.humanoid_leg_ik(feet * 1e-3 - hips, l1, l2, h, pitch=tilt)  # (2, 5)
    roll = jnp.pi / 2 + params[_IDX["armRollOrigin"]]
    arms = jnp.stack([jnp.stack([arm_pitch[0], roll, 0.0]), jnp.stack([arm_pitch[1], roll, 0.0])])
    return jnp.concatenate([theta.reshape(-1), arms.reshape(-1), jnp.zeros(1)])


# --------------------------------------------------------------------------------------------
# Omni-directional walking (sec. VI-B, VII): the five optimised sets mirrored to the eight main
# directions and interpolated linearly.
# --------------------------------------------------------------------------------------------

OMNI_DIRECTIONS = (0.0, 45.0, 90.0, 135.0, 180.0, -135.0, -90.0, -45.0)
"""The eight main walk directions, deg, counter-clockwise from 0 (forward)."""
_MIRROR = {0.0: 0.0, 45.0: -45.0, 90.0: 90.0, 135.0: -135.0, 180.0: 180.0, -135.0: -135.0, -90.0: 90.0, -45.0: -45.0}


class OmniWalk:
    """Parameter sets for any walk command from the five optimised directions (niehaus2007 sec. VI-B, VII).

    The sets for 0, 90, 180, -45 and -135 deg are mirrored along the body direction to 45, -90 and 135 deg
    ("we mapped the optimized parameter set for diagonal walking to the walk directions on the other body
    sides"). Table I has no left/right-specific parameter, so the mirrored set is the same vector; the
    mirrored *command* (its sideways component negated) makes the walk go to the other side. For a command
    ``(vx, vy, omega)`` the direction ``atan2(vy, vx)`` falls between two main directions and the set is
    the linear interpolation of their two sets by angle; a pure rotation (vx = vy = 0) uses the forward
    set.

    Args:
      sets: ``{direction_deg: (22,) full parameter vector}`` for the five optimised directions.
    """

    def __init__(self, sets):
        missing = [d for d in (0.0, 90.0, 180.0, -45.0, -135.0) if float(d) not in {float(k) for k in sets}]
        if missing:
            raise ValueError(f"OmniWalk needs sets for 0, 90, 180, -45 and -135 deg; missing {missing}")
        by = {float(k): np.asarray(v, np.float32) for k, v in sets.items()}
        for k, v in by.items():
            if v.shape != (len(NIEHAUS2007_NAMES),):
                raise ValueError(f"OmniWalk: set for {k} deg has shape {v.shape}, expected ({len(NIEHAUS2007_NAMES)},)")
        # sets at 0, 45, ..., 315 deg (ccw): index i <-> angle 45 i
        order = [0.0, 45.0, 90.0, 135.0, 180.0, -135.0, -90.0, -45.0]
        self.table = jnp.asarray(np.stack([by[_MIRROR[d]] for d in order]))  # (8, 22)

    def params(self, command) -> jax.Array:
        """(22,) the interpolated set for a command ``(vx, vy, omega)`` (any scale; only the direction counts)."""
        c = jnp.asarray(command, jnp.float32)
        moving = jnp.hypot(c[0], c[1]) > 1e-9
        ang = jnp.where(moving, jnp.mod(jnp.arctan2(c[1], c[0]), 2 * jnp.pi), 0.0) / (jnp.pi / 4)  # in [0, 8)
        i = jnp.floor(ang).astype(jnp.int32) % 8
        w = ang - jnp.floor(ang)
        return (1.0 - w) * self.table[i] + w * self.table[(i + 1) % 8]

    def params_at(self, direction_deg: float) -> jax.Array:
        """(22,) the set for a walk direction in deg."""
        a = np.deg2rad(direction_deg)
        return self.params(jnp.array([np.cos(a), np.sin(a), 0.0]))
