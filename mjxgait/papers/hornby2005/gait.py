"""The locomotion modules of Hornby et al. (2005): leg phase offsets (Tables III/IV), the OPEN-R
prototype's 20-parameter module with eq. 1's gain modulation (Table I) and the ERS-110's
21-parameter module (Table II).

    Hornby, G. S., Takamura, S., Yamamoto, T., Fujita, M. (2005), "Autonomous evolution of
    dynamic gaits with two quadruped robots", IEEE Transactions on Robotics 21(3)
    (§II-B, Tables I-IV, eq. 1).

The parameter semantics (the paper lists names and units only) are documented in
:func:`hornby_openr`.

Two offsets parametrise the relative start phase of every leg's movement cycle (the start of
its swing): L-R (left vs right) and F-H (fore vs hind). The right foreleg always starts at 0.0,
the left foreleg at L-R, the right hind leg at F-H, and the left hind leg at L-R + F-H
(reduced to ``[0, 1)`` by subtracting 1 when the sum is >= 1).

The output order ``[right fore, left fore, right hind, left hind]`` is exactly mjxgait's leg
order ``kinematics.LEGS = ("rf", "lf", "rh", "lh")``.
"""

from __future__ import annotations

import dataclasses

import jax.numpy as jnp
import numpy as np

from mjxgait import kinematics

__all__ = ["HORNBY_UNITS", "HORNBY_ERS110_INIT_LOWER", "HORNBY_ERS110_INIT_UPPER", "HORNBY_ERS110_LOWER", "HORNBY_ERS110_NAMES",
           "HORNBY_ERS110_UPPER", "HORNBY_GAIN_MAX", "HORNBY_GAIT_PATTERNS", "HORNBY_OPENR_INIT_LOWER",
           "HORNBY_OPENR_INIT_UPPER", "HORNBY_OPENR_LOWER", "HORNBY_OPENR_NAMES", "HORNBY_OPENR_UPPER", "HORNBY_READINGS",
           "HornbyBody", "HornbyReading",
           "hornby_body", "hornby_ers110", "hornby_gain", "hornby_leg_cycle", "hornby_leg_phases", "hornby_openr",
           "hornby_paw_targets"]

HORNBY_GAIT_PATTERNS: dict[str, tuple[float, float]] = {
    "crawl": (0.5, 0.75),
    "trot": (0.5, 0.5),
    "pace": (0.5, 0.0),
    "skip": (0.0, 0.5),
}
"""``name -> (L-R, F-H)`` of hornby2005 Table IV."""


def hornby_leg_phases(lr, fh):
    """Start phases of the four legs from hornby2005's L-R and F-H offsets.

    Args:
      lr: left-right offset, fraction of the gait cycle, scalar or array ``(...)``.
      fh: fore-hind offset, fraction of the gait cycle, broadcastable with ``lr``.

    Returns:
      ``(..., 4)`` start phases ``[right fore, left fore, right hind, left hind]`` =
      ``[0, lr, fh, (lr + fh) mod 1]`` (legs in ``kinematics.LEGS`` order). ``lr`` and ``fh``
      are returned as given (the paper keeps them in ``[0, 1)``); only the sum is wrapped,
      as in the paper.

    Examples:
      >>> hornby_leg_phases(*HORNBY_GAIT_PATTERNS["crawl"]).tolist()
      [0.0, 0.5, 0.75, 0.25]
    """
    lr, fh = jnp.broadcast_arrays(jnp.asarray(lr, jnp.float32), jnp.asarray(fh, jnp.float32))
    lh = jnp.mod(lr + fh, 1.0)
    return jnp.stack([jnp.zeros_like(lr), lr, fh, lh], axis=-1)


# --------------------------------------------------------------------------------------------
# The locomotion module (hornby2005 §II-B, Tables I and II)
# --------------------------------------------------------------------------------------------

HORNBY_GAIN_MAX = 255.0
"""The "maximum possible" gain of eq. 1 on the min.-gain scale (25-175, Table I). The paper gives no
scale; we read it as an 8-bit servo-ASIC register (max 255) and map gain g to kp = kp_model x g / 255
(estimate; ``models/README.md``)."""

#: Table I, in order: (name, initial lower, initial upper, bound lower, bound upper). Initial ranges are
#: the paper's; the bounds are ours, from the mechanism (offspring may leave the initial range, and
#: several of the paper's best values do): see the module section docstring below.
_OPENR_TABLE = [
    ("body_center_x", 85, 95, 60, 110),     # mm, torso height above the ground
    ("body_center_z", -5, 5, -30, 30),      # mm, torso shift forward over the paw pattern
    ("body_pitch", -5, 5, -20, 20),         # deg, nose down positive
    ("all_legs_y", 5, 25, -20, 40),         # mm, paw outward from the hip
    ("front_legs_z", 24, 40, -30, 70),      # mm, fore paw path centre ahead of the shoulder
    ("rear_legs_z", 15, 29, -30, 70),       # mm, hind paw path centre behind the hip
    ("step_length", 80, 220, 0, 260),       # mm, stride (paw travel over the stance)
    ("swing_height", 15, 29, 0, 50),        # mm, paw lift
    ("swing_time", 200, 400, 80, 800),      # ms, duration of a leg's swing
    ("swing_mult", 1.5, 2.5, 0.5, 6.0),     # stance time / swing time
    ("switch_time", 500, 900, 0, 1500),     # ms, ramp from the standing pose into the gait
    ("ampl_body_x", -2, 2, -15, 15),        # mm, vertical body oscillation
    ("ampl_body_y", 0, 20, -40, 40),        # mm, lateral body oscillation (sway)
    ("ampl_body_z", -2, 2, -15, 15),        # mm, fore-aft body oscillation (surge)
    ("ampl_yaw", -2, 2, -15, 15),           # deg
    ("ampl_pitch", -3, 3, -15, 15),         # deg
    ("ampl_roll", -3, 3, -15, 15),          # deg
    ("min_gain", 25, 175, 5, 255),          # eq. 1 min (of HORNBY_GAIN_MAX)
    ("shift", 60, 120, 0, 360),             # deg of leg phase, start of the gain dip
    ("length", 90, 150, 10, 360),           # deg of leg phase, duration of the gain dip
]
#: Table II (ERS-110), same columns. ampl. body y is garbled in the text ("-255"); we read -25 ... 5
#: (the best gait has -10.0, DESIGN.md §4).
_ERS110_TABLE = [
    ("body_center_x", 105, 125, 80, 135),
    ("body_center_z", -10, 10, -40, 40),
    ("body_pitch", -10, 10, -25, 25),
    ("posture_center_x", 0, 20, -40, 40),   # mm, height of the body-rotation centre above the hips
    ("all_legs_y", -5, 15, -25, 40),
    ("front_legs_z", 10, 30, -30, 70),
    ("rear_legs_z", -5, 15, -30, 70),
    ("step_length", 60, 100, 0, 200),
    ("swing_height_front", 25, 45, 0, 60),
    ("swing_height_rear", 25, 45, 0, 60),
    ("swing_time", 460, 540, 80, 1000),
    ("swing_mult", 3, 5, 0.5, 8.0),
    ("switch_time", 500, 900, 0, 1500),
    ("ampl_body_x", -10, 10, -25, 25),
    ("ampl_body_y", -25, 5, -40, 40),
    ("ampl_body_z", -20, 0, -30, 30),
    ("ampl_yaw", -10, 10, -20, 20),
    ("ampl_pitch", -10, 10, -20, 20),
    ("ampl_roll", -5, 15, -20, 20),
    ("lr", 0.25, 0.5, 0.0, 1.0),             # Table IV L-R (phase offset, fraction of the cycle)
    ("fh", 0.5, 0.75, 0.0, 1.0),             # Table IV F-H
]


def _cols(table):
    names = tuple(r[0] for r in table)
    a = np.array([r[1:] for r in table], np.float64)
    return names, a[:, 0], a[:, 1], a[:, 2], a[:, 3]


#: the unit of every Table I / II parameter (the tables' comments above; "1": a ratio)
HORNBY_UNITS: dict[str, str] = {
    "body_center_x": "mm", "body_center_z": "mm", "body_pitch": "deg", "posture_center_x": "mm",
    "all_legs_y": "mm", "front_legs_z": "mm", "rear_legs_z": "mm", "step_length": "mm", "swing_height": "mm",
    "swing_height_front": "mm", "swing_height_rear": "mm", "swing_time": "ms", "swing_mult": "1",
    "switch_time": "ms", "ampl_body_x": "mm", "ampl_body_y": "mm", "ampl_body_z": "mm", "ampl_yaw": "deg",
    "ampl_pitch": "deg", "ampl_roll": "deg", "min_gain": "of 255", "shift": "deg of leg phase",
    "length": "deg of leg phase", "lr": "cycle fraction", "fh": "cycle fraction",
}

(HORNBY_OPENR_NAMES, HORNBY_OPENR_INIT_LOWER, HORNBY_OPENR_INIT_UPPER, HORNBY_OPENR_LOWER,
 HORNBY_OPENR_UPPER) = _cols(_OPENR_TABLE)
(HORNBY_ERS110_NAMES, HORNBY_ERS110_INIT_LOWER, HORNBY_ERS110_INIT_UPPER, HORNBY_ERS110_LOWER,
 HORNBY_ERS110_UPPER) = _cols(_ERS110_TABLE)

_LOCOMOTION_DOC = """
Semantics (ours: the paper lists the names and units only). The paper's body axes are read as
**x up, y lateral, z forward** (Table I's "body center x" 85-95 mm is the standing height of the
OPEN-R, "ampl. body y" the lateral sway a pace needs). In the torso frame (x forward, y left, z up):

* posture: torso height ``body_center_x`` above the ground (the paw-centre plane is
  ``body_center_x - paw_radius`` below the hips); the torso stands ``body_center_z`` ahead of the paw
  pattern; static pitch ``body_pitch`` (deg, nose down positive) about a point ``posture_center_x``
  above the hip plane (ERS-110; 0 on the OPEN-R);
* paw path centres: ``front_legs_z`` ahead of the shoulders, ``rear_legs_z`` behind the hips (outward
  positive), ``all_legs_y`` outward;
* timing: a leg swings for ``swing_time`` ms and stands for ``swing_mult x swing_time``, the period is
  ``T = swing_time (1 + swing_mult)`` (duty factor ``swing_mult / (1 + swing_mult)``: 0.6-0.71 on the
  OPEN-R, 0.75-0.83 on the ERS-110); ``step_length`` is the stride in mm, the body's advance per
  cycle without slip. The reading against all three of the paper's gaits (predicted stride / T vs
  measured; ``scripts/hornby2005_openr_sizing.py``): trot 152 mm / 1.43 s = 637 cm/min (measured 650,
  ratio 1.02), pace 182 mm / 0.60 s = 1822 cm/min (measured 1020, ratio 0.56), ERS-110 124 mm / 2.01 s =
  371 cm/min (Table VI regular carpet 387, 1.04). So the trot and the ERS-110 gait walk as predicted and
  the pace only at 56 % of it (slip, or the reading is wrong for the pace). An alternative reading fits
  all three about as well (stride = step length / 2, period = switch time: 571 / 885 / 383 cm/min,
  ratios 1.14 / 1.15 / 1.01) but leaves swing mult. without a role and gives the ERS-110 gait a duty
  factor of 0.48 where the paper calls it halfway between a crawl (>= 0.75) and a trot; we keep ours.
  leg ``i`` starts its swing at ``start_i * T``
  (:func:`hornby_leg_phases`; fixed trot/pace patterns on the OPEN-R, L-R and F-H evolved on the
  ERS-110). The leg phase of eq. 1 runs 0-180 deg over the swing (forward and up) and 180-360 deg
  over the stance (backward);
* paw path from sines and cosines: swing ``dx = -S/2 cos(pi u)``, ``dz = h sin(pi u)``; stance
  ``dx = S/2 cos(pi u)``, ``dz = 0`` (u in [0, 1] over each part, ``S = step_length``, ``h`` the swing
  height; front and rear heights differ on the ERS-110);
* body oscillation at the gait frequency: translation ``(ampl_body_z, ampl_body_y, ampl_body_x) x
  sin(2 pi t / T)`` (forward, left, up) and yaw/pitch/roll ``ampl_* x sin(2 pi t / T)``: with a
  positive sway the torso moves left while the right legs swing (the pace);
* ramp: the joint targets blend linearly from the standing pose into the gait over ``switch_time``
  ms (the paper's robot "spends one second switching gait parameters"; here inside the trial);
* the paw targets go to the joint targets through the quadruped IK
  (:func:`mjxgait.kinematics.quadruped_joint_targets`; unreachable targets are projected onto the
  workspace, never NaN), every control period (8 ms).

Gain modulation (eq. 1, OPEN-R only): over ``length`` degrees of leg phase from ``shift`` the gain
dips ``g = min + (max - min)(1 - sin(psi))`` with ``psi = 180 deg (phase - shift) / length`` (the
argument of eq. 1 rescaled so that the dip from max to min and back lasts ``length`` degrees, as the
text describes); ``g = max`` elsewhere; every joint of the leg gets its leg's gain, ``kp = kp_model x
g / HORNBY_GAIN_MAX``.

Bounds. The initial ranges are the paper's; the search bounds (``HORNBY_*_LOWER/UPPER``) are wider,
from the mechanism: torso height up to the leg reach plus the paw radius, strides up to twice the
horizontal reach, swing times of at least 10 control periods, duty factors 0.33-0.89 and gains from
2 % of kp. The OPEN-R model's legs (l1 = l2 = 74 mm, knee up to 150 deg) are sized so that the paper's
best trot and pace are reachable under this reading (their paw paths need 129 / 142 mm from the hip and
fold the knee to 143 deg: ``scripts/hornby2005_openr_sizing.py``, ``models/README.md``).
"""


@dataclasses.dataclass(frozen=True, eq=False)
class HornbyBody:
    """What the locomotion module needs of a robot (m, rad, Nm/rad), legs in ``kinematics.LEGS`` order."""

    hip_pos: np.ndarray  # (4, 3) rotator origins in the torso frame
    l1: np.ndarray  # (4,)
    l2: np.ndarray  # (4,)
    paw_radius: float
    home: np.ndarray  # (12,) standing joint targets
    kp: np.ndarray  # (12,) the model's servo kp (the maximum gain)


def hornby_body(robot) -> HornbyBody:
    """:class:`HornbyBody` of a loaded quadruped (:func:`mjxgait.robots.load`)."""
    if robot.legs is None:
        raise ValueError(f"{robot.name} has no 3-DoF legs for the hornby2005 locomotion module")
    return HornbyBody(hip_pos=np.asarray(robot.legs.hip_pos), l1=np.asarray(robot.legs.l1),
                      l2=np.asarray(robot.legs.l2), paw_radius=float(robot.legs.paw_radius),
                      home=np.asarray(robot.default_pose), kp=np.asarray(robot.model.actuator_gainprm[:, 0]))


@dataclasses.dataclass(frozen=True)
class HornbyReading:
    """How the locomotion module reads the parameters the paper names without defining (§II-B).

    Attributes:
      timing: ``"swing-mult"`` (a leg swings ``swing_time`` and stands ``swing_mult x swing_time``;
        period ``swing_time (1 + swing_mult)``) or ``"equal-halves"`` (the same period, the leg phase
        uniform in time: 0-180 deg swing, 180-360 deg stance, so half a cycle each; eq. 1's text).
      sway: the phase of the body oscillation against the legs' cycle: ``"sin"`` (``sin(2 pi t / T)``:
        with a positive ``ampl_body_y`` the torso moves left while the right legs swing),
        ``"-sin"`` (the lateral sway's sign reversed), ``"mid-swing"`` (the oscillation peaks at the
        middle of the right legs' swing: ``cos(2 pi (t / T - sigma / 2))``), ``"cos"``
        (``cos(2 pi t / T)``: peaks at the right legs' lift-off).
      max_abduction_deg: the IK's folded-leg conditioning (:func:`mjxgait.kinematics.leg_ik`'s
        ``max_abduction``, deg), or None for the plain IK (the stored runs').
      stride: ``"step"`` (the paw's travel over the stance is ``step_length`` mm) or ``"half"``
        (``step_length / 2``: Table I gives step length no unit, "n.a.").
    """

    timing: str = "swing-mult"
    sway: str = "sin"
    max_abduction_deg: float | None = None
    stride: str = "step"

    def __post_init__(self):
        if self.timing not in ("swing-mult", "equal-halves"):
            raise ValueError(f"HornbyReading.timing must be 'swing-mult' or 'equal-halves', got {self.timing!r}")
        if self.sway not in ("sin", "-sin", "mid-swing", "cos"):
            raise ValueError(f"HornbyReading.sway must be 'sin', '-sin', 'mid-swing' or 'cos', got {self.sway!r}")
        if self.stride not in ("step", "half"):
            raise ValueError(f"HornbyReading.stride must be 'step' or 'half', got {self.stride!r}")
        if self.max_abduction_deg is not None and not 0.0 < self.max_abduction_deg < 90.0:
            raise ValueError(f"HornbyReading.max_abduction_deg must be in (0, 90) or None, got {self.max_abduction_deg}")


#: The folded-leg conditioning tried (deg): below the model's abductor limit (93 deg) with margin;
#: ``d t2 / d (y / c) <= 1 / cos(60 deg) = 2`` (:func:`mjxgait.kinematics.leg_ik`).
HORNBY_MAX_ABDUCTION_DEG = 60.0

#: name -> (reading, the paper's words it rests on). "plain" is the stored runs' reading.
HORNBY_READINGS: dict[str, tuple[HornbyReading, str]] = {}
for _t, _tw in (("swing-mult", "Table I: swing time (ms), swing mult."),
                ("equal-halves", "eq. 1: 'at 0 deg swinging forward and up, at 180 deg it starts to swing backward'")):
    for _s, _sw in (("sin", "Fig. 6: balanced on its left legs with its right legs off the ground"),
                    ("-sin", "Table I: ampl. body y, sign not given"),
                    ("mid-swing", "Fig. 6 (a): balanced on the left legs at the right legs' swing"),
                    ("cos", "§II-B: 'a mathematical function of sines and cosines'")):
        if _t == "equal-halves" and _s == "mid-swing":
            continue  # with a swing of half the cycle the mid-swing peak is the "sin" reading
        for _ik, _iw in ((None, ""), (HORNBY_MAX_ABDUCTION_DEG, "; IK conditioned")):
            _name = f"{_t}/{_s}" + ("/ik60" if _ik else "")
            HORNBY_READINGS[_name] = (HornbyReading(_t, _s, _ik), f"{_tw}; {_sw}{_iw}")
for _s, _sw in (("sin", "Fig. 6"), ("-sin", "ampl. body y, sign not given"), ("mid-swing", "Fig. 6 (a)"), ("cos", "§II-B")):
    HORNBY_READINGS[f"half-stride/{_s}/ik60"] = (
        HornbyReading("swing-mult", _s, HORNBY_MAX_ABDUCTION_DEG, "half"),
        f"Table I: step length 'n.a.' (no unit): stride = step length / 2 mm; {_sw}; IK conditioned")
HORNBY_READINGS["plain"] = HORNBY_READINGS["swing-mult/sin"]


def hornby_leg_cycle(t, period, swing_fraction, starts):
    """Per-leg cycle position: ``(swinging (4,) bool, u (4,) in [0, 1] within swing or stance,
    leg phase (4,) in degrees: 0-180 over the swing, 180-360 over the stance)``."""
    phi = jnp.mod(t / period - starts, 1.0)
    swinging = phi < swing_fraction
    u = jnp.where(swinging, phi / swing_fraction, (phi - swing_fraction) / (1.0 - swing_fraction))
    phase = jnp.where(swinging, 180.0 * u, 180.0 + 180.0 * u)
    return swinging, u, phase


def hornby_gain(phase_deg, min_gain, shift_deg, length_deg, max_gain=HORNBY_GAIN_MAX):
    """Eq. 1: ``g = min + (max - min)(1 - sin(psi))``, ``psi = 180 (phase - shift) / length`` deg, for a
    leg phase within ``length`` degrees after ``shift`` (wrapping at 360), ``max`` elsewhere."""
    d = jnp.mod(phase_deg - shift_deg, 360.0)
    inside = d < length_deg
    psi = jnp.deg2rad(180.0 * d / length_deg)
    g = min_gain + (max_gain - min_gain) * (1.0 - jnp.sin(psi))
    return jnp.where(inside, g, max_gain)


def _rot(roll, pitch, yaw):
    """Rotation matrix R = Rz(yaw) Ry(pitch) Rx(roll) (torso -> ground-aligned axes)."""
    cr, sr, cp, sp, cy, sy = jnp.cos(roll), jnp.sin(roll), jnp.cos(pitch), jnp.sin(pitch), jnp.cos(yaw), jnp.sin(yaw)
    return jnp.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                      [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                      [-sp, cp * sr, cp * cr]])


def hornby_paw_targets(q: dict, t, body: HornbyBody, starts, reading: HornbyReading = HornbyReading()):
    """Paw targets (4, 3) in the torso frame relative to each hip (m), the period (s) and the leg
    phases (4,) in degrees, from the named parameters ``q`` (mm, deg, ms) under ``reading``."""
    mm = 1e-3
    period = q["swing_time"] * (1.0 + q["swing_mult"]) * 1e-3
    sigma = 1.0 / (1.0 + q["swing_mult"]) if reading.timing == "swing-mult" else 0.5
    swinging, u, phase = hornby_leg_cycle(t, period, sigma, starts)
    fore = jnp.asarray([1.0, 1.0, 0.0, 0.0])
    sx, sy = jnp.asarray(kinematics.LEG_SIGN_X), jnp.asarray(kinematics.LEG_SIGN_Y)
    stride = q["step_length"] * mm * (0.5 if reading.stride == "half" else 1.0)
    height = (fore * q["swing_height_front"] + (1 - fore) * q["swing_height_rear"]) * mm
    dx = jnp.where(swinging, -0.5 * stride * jnp.cos(jnp.pi * u), 0.5 * stride * jnp.cos(jnp.pi * u))
    dz = jnp.where(swinging, height * jnp.sin(jnp.pi * u), 0.0)
    centre = (fore * q["front_legs_z"] + (1 - fore) * q["rear_legs_z"]) * mm
    hip = jnp.asarray(body.hip_pos, jnp.float32)  # (4, 3)
    depth = q["body_center_x"] * mm - body.paw_radius
    # paws in ground-aligned axes centred at the nominal torso origin
    paw_g = jnp.stack([hip[:, 0] + sx * centre + dx - q["body_center_z"] * mm,
                       hip[:, 1] + sy * q["all_legs_y"] * mm,
                       hip[:, 2] - depth + dz], axis=-1)
    w = 2.0 * jnp.pi * t / period
    s = {"sin": jnp.sin(w), "-sin": jnp.sin(w), "cos": jnp.cos(w),
         "mid-swing": jnp.cos(w - jnp.pi * sigma)}[reading.sway]
    sign_y = -1.0 if reading.sway == "-sin" else 1.0
    d = jnp.stack([q["ampl_body_z"], sign_y * q["ampl_body_y"], q["ampl_body_x"]]) * mm * s
    rad = jnp.pi / 180.0
    rmat = _rot(q["ampl_roll"] * rad * s, (q["body_pitch"] + q["ampl_pitch"] * s) * rad, q["ampl_yaw"] * rad * s)
    c = jnp.array([0.0, 0.0, 1.0]) * q["posture_center_x"] * mm  # rotation centre above the hip plane
    paw_t = (paw_g - d - c) @ rmat + c  # R^T (p - d - c) + c, row vectors
    return paw_t - hip, period, phase


def _targets(q, t, body, starts, reading: HornbyReading):
    rel, period, phase = hornby_paw_targets(q, t, body, starts, reading)
    paw_c = kinematics.quadruped_body_to_leg_frames(rel)
    abd = None if reading.max_abduction_deg is None else float(np.deg2rad(reading.max_abduction_deg))
    joints, _ = kinematics.quadruped_joint_targets(paw_c, jnp.asarray(body.l1, jnp.float32),
                                                   jnp.asarray(body.l2, jnp.float32), abd)
    a = jnp.clip(t / jnp.maximum(q["switch_time"] * 1e-3, 1e-6), 0.0, 1.0)
    home = jnp.asarray(body.home, jnp.float32)
    return home + a * (joints - home), phase, a


def hornby_openr(params, t, body: HornbyBody, pattern: str = "pace", reading: HornbyReading = HornbyReading()):
    """OPEN-R prototype locomotion module (Table I, 20 parameters, ``HORNBY_OPENR_NAMES`` order) at
    time ``t`` (s) with the fixed leg pattern ``"trot"`` or ``"pace"`` (Table III), the unstated
    semantics read as ``reading`` (:class:`HornbyReading`; the default is the stored runs').

    Returns ``(targets (12,) rad, kp (12,) Nm/rad)``: joint targets through the IK and the servo
    stiffness of eq. 1 (the gain is the maximum during the ramp)."""
    if pattern not in ("trot", "pace"):
        raise ValueError(f"hornby_openr pattern must be 'trot' or 'pace', got {pattern!r}")
    q = {n: params[i] for i, n in enumerate(HORNBY_OPENR_NAMES)}
    q["swing_height_front"] = q["swing_height_rear"] = q["swing_height"]
    q["posture_center_x"] = jnp.zeros((), jnp.float32)
    starts = hornby_leg_phases(*HORNBY_GAIT_PATTERNS[pattern])
    joints, phase, a = _targets(q, t, body, starts, reading)
    g = hornby_gain(phase, q["min_gain"], q["shift"], q["length"])  # (4,)
    g = jnp.where(a < 1.0, HORNBY_GAIN_MAX, g)
    kp = jnp.asarray(body.kp, jnp.float32) * jnp.repeat(g / HORNBY_GAIN_MAX, 3)
    return joints, kp


def hornby_ers110(params, t, body: HornbyBody, reading: HornbyReading = HornbyReading()):
    """ERS-110 locomotion module (Table II, 21 parameters, ``HORNBY_ERS110_NAMES`` order): joint
    targets (12,) in rad at time ``t`` (s); the leg phases come from the evolved L-R and F-H
    (:func:`hornby_leg_phases`, taken mod 1). No gain modulation (the ERS-110 module had none)."""
    q = {n: params[i] for i, n in enumerate(HORNBY_ERS110_NAMES)}
    starts = hornby_leg_phases(jnp.mod(q["lr"], 1.0), jnp.mod(q["fh"], 1.0))
    joints, _, _ = _targets(q, t, body, starts, reading)
    return joints


hornby_openr.__doc__ += _LOCOMOTION_DOC


#: The paper's best gaits (Table I trot / pace, Table II), in the names' order.
BEST_OPENR_TROT = np.array([82.7, 6.2, -11.3, 10.6, 24.7, 24.3, 152, 19.6, 421, 2.4, 799, 0.6, 10.3, 0.7, -2.9,
                            -0.4, 2.2, 103, 64, 117], np.float32)


BEST_OPENR_PACE = np.array([89.2, -2.0, 3.2, 10.0, 25.0, 25.3, 182, 29.5, 222, 1.7, 617, -0.4, 5.1, -1.3, 1.6,
                            3.7, 0.4, 101, 125, 103], np.float32)


BEST_ERS110 = np.array([110.1, -4.8, 6.5, -1.8, 7.4, 21.5, 18.5, 124.4, 36.5, 44.1, 503, 3.0, 974, -1.8, -10.0,
                        -13.6, 0.9, -0.5, 4.5, 0.48, 0.67], np.float32)
