"""Rectangular-locus trot of Rong et al. (2009), Table 1 (17 parameters).

    Rong, X. et al. (2009), "Quadruped gait optimisation with adaptive PSO"
    (section 3.2, Table 1; IK section 3.1).

The paper lists the parameters with one-line descriptions only; the semantics below are ours,
chosen to match those descriptions and the Aibo walk engines of the time.

Parameters (in this order, physical units)
------------------------------------------
All distances in **mm**, in the torso frame relative to the leg's rotator joint (shoulder for
fore legs, hip for hind legs). "fore" parameters drive both fore legs, "hind" both hind legs;
left and right legs share the same locus (the paper's left/right symmetry).

==================  ===========================================================================
name                meaning
==================  ===========================================================================
fore/hind_height    vertical distance paw -> shoulder / hip on the ground: stance ``z_c = -h``.
fore/hind_width     outward lateral offset of the paw (``y_c``; positive = away from the body).
fore/hind_length    forward (torso +x) offset of the locus centre from the shoulder / hip.
                    The locus moves along torso x for every leg; in the canonical leg frame of
                    a hind leg (``x_c = -x_body``) this is mirrored: ``x_c = -(length + dx)``.
step_length         period of one complete step in 0.008 s units: ``T = 0.008 s * step_length``.
fore/hind_step_h.   height of the rectangular locus (how far the paw is lifted).
fore/hind_step_w.   forward extent (stride) ``S`` of the locus along torso x.
fore/hind_ground_t  fraction of the period on the ground: the paw moves backward (torso -x)
                    at constant speed ``S / (ground * T)`` over the full stride.
fore/hind_lift_t    fraction of the period lifting: straight up, at the rear edge.
fore/hind_lower_t   fraction of the period lowering: straight down, at the front edge.
==================  ===========================================================================

The remaining fraction ``air = 1 - ground - lift - lowering`` is spent moving forward along
the top edge. If ``ground + lift + lowering > 0.95`` the three are scaled down by the same
factor so that their sum is 0.95 (``air >= 0.05``); this keeps every parameter vector
valid so an optimizer never has to be told about the constraint.

Locus (per leg, phase ``u`` of that leg in ``[0, 1)``; ``u = 0`` is touchdown at the front
edge)::

    u in [0, g)            ground    dx: +S/2 -> -S/2   dz = 0
    u in [g, g+l)          lift      dx = -S/2          dz: 0 -> H
    u in [g+l, 1-w)        air       dx: -S/2 -> +S/2   dz = H
    u in [1-w, 1)          lowering  dx = +S/2          dz: H -> 0

with paw = (length + dx, width, -height + dz) in the torso axes relative to the rotator,
converted to the canonical leg frames of ``mjxgait.kinematics``. The locus is piecewise
linear and continuous (no jumps at the segment boundaries or the period wrap).

Trot: diagonal legs are in phase (rf with lh, lf with rh) and the two diagonal pairs are half a
period apart: leg phase offsets ``[0, 0.5, 0.5, 0]`` for ``("rf", "lf", "rh", "lh")``, the
same as ``hornby_leg_phases(0.5, 0.5)`` (hornby2005 Table III, trot). Since fore and hind legs
may have different ground fractions, the diagonal partners touch down together but may lift
at different times.

The "height" is measured along the torso z axis. With ``hind_height > fore_height`` the torso
pitches nose-down (nose-up when ``hind_height < fore_height``; the ranges allow both) by about ``asin((hind_height - fore_height) / 130 mm)`` when all paws are
on flat ground: the paper's forward-leaning posture. The locus is defined in the torso frame
(as the paper's IK is), so with a pitched torso the ground segment is tilted by that pitch
relative to the world floor; we do not correct for it (the paper does not either).

Parameter ranges ("decided by the robot mechanism")
---------------------------------------------------
The paper gives no numbers. The ranges below were derived for the Aibo ERS-7 (l1 = 69.5 mm,
l2 = 71.5 mm fore / 76.5 mm hind, so leg reach l1 + l2 = 141 / 146 mm; shoulder-hip distance
130 mm; joint ranges rotator -120 ... +135, abductor -15 ... +93, knee -30 ... +127 deg) from what
the leg can reach (:func:`mjxgait.kinematics.leg_ik`, ``rong2009_reachability``), the joint
limits, the control frame and the foot clearance, so that they are *not* what stops an optimiser:
where a gait is too big for the leg the IK projects the paw onto the workspace (and the servo's
ctrlrange clips the joint), so the real limit is the mechanism, not the box. An earlier, tighter
box (heights 75-100 / 100-125, period >= 0.2 s, stride <= 90 mm, ...) had 38 % of the 17
parameters of the 4 eq. 8 bests within 1 % of a bound (period on it in all 4); see
``models/README.md`` for the numbers with these ranges.

==========================  ==========  =================================================
parameter                   range       reason
==========================  ==========  =================================================
fore_height (mm)            70 - 132    132 = 0.94 of the fore reach: above it no stride
                                        is left; below 70 the lifted paw (height - step
                                        height) folds the knee past its 127 deg limit
                                        (r_min at 127 deg = 63 mm fore, 65 mm hind)
hind_height (mm)            70 - 132    same range as the fore height: the lean (hind above
                                        fore = nose down) is free, so the paper's premise
                                        that a forward-leaning posture helps can be tested
fore_width (mm)             -25 - 40    -25: the abductor's -15 deg (inward) limit at a
                                        bent knee (sin 15 deg x ~95 mm); 40: wider stances
                                        only cost speed (abductor ~25 deg)
hind_width (mm)             -25 - 40    as fore
fore_length (mm)            -40 - 50    locus centre 40 mm behind to 50 mm ahead of the
                                        shoulder: with half a stride either way the corners
                                        reach the workspace edge (~100 mm at height 100)
hind_length (mm)            -50 - 40    mirror image behind the hip
step_length (0.008 s)       12 - 60     period 0.096 - 0.48 s: 12 control frames is the
                                        shortest cycle with >= 1 frame per locus segment;
                                        the servo's no-load speed (~5 rad/s) limits faster
                                        cycles physically, not the box
fore/hind_step_height (mm)  12 - 40     12 = RONG2009_MIN_STEP_HEIGHT_MM: clears carpet pile
                                        (5-10 mm) plus sag and calibration error, so a
                                        skimming shuffle is not the optimum; 40: the knee
                                        limit at the top of the locus in low stances
fore/hind_step_width (mm)   10 - 140    stride along torso x: 140 mm = 2 x 70 mm is the
                                        horizontal reach left at the 120 mm stances the
                                        bests use (sqrt(141^2 - 120^2) = 74 mm)
fore/hind_ground_time       0.15 - 0.75 trot duty factor; < 0.5 gives flight phases
fore/hind_lift_time         0.03 - 0.4  0.03 x 0.1 s ~ 3 ms is below one control frame:
                                        the shortest lift the servo can be told
fore/hind_lowering_time     0.03 - 0.4  as lift
==========================  ==========  =================================================

Reachability over these ranges (ERS-7 lengths, ``rong2009_reachability(PRNGKey(0), n=5000)``):
3.6 % of all paw targets are projected (fore 3.0 %, hind 4.1 %), 60 % of random gaits are
reachable over the whole cycle, and 4.1 % of the reachable targets ask the knee for more than
127 deg (the model's joint limit clips them). The old tight box had 0.23 %, 95.6 % and 1.1 %: the
wider box trades random-gait feasibility for optima that lie inside it. Corners of a large locus
at the lowest stance may lie outside the workspace; :func:`mjxgait.kinematics.leg_ik` then
projects them onto the workspace boundary (no NaN) and flags them, so such gaits are simply
slower / worse.
"""

from __future__ import annotations

import jax
import jax.numpy as jnp
import numpy as np

from mjxgait import kinematics

__all__ = [
    "AIBO_ERS7_L1",
    "RONG2009_MIN_STEP_HEIGHT_MM",
    "AIBO_ERS7_L2",
    "RONG2009_LOWER",
    "RONG2009_NAMES",
    "RONG2009_UPPER",
    "RONG2009_TIME_UNIT_S",
    "RONG2009_UNITS",
    "RONG2009_TROT_OFFSETS",
    "rong2009_fractions",
    "rong2009_paw_locus",
    "rong2009_period",
    "rong2009_reachability",
    "rong2009_trot",
]

RONG2009_NAMES: tuple[str, ...] = (
    "fore_height",
    "hind_height",
    "fore_width",
    "hind_width",
    "fore_length",
    "hind_length",
    "step_length",
    "fore_step_height",
    "hind_step_height",
    "fore_step_width",
    "hind_step_width",
    "fore_ground_time",
    "hind_ground_time",
    "fore_lift_time",
    "hind_lift_time",
    "fore_lowering_time",
    "hind_lowering_time",
)

RONG2009_MIN_STEP_HEIGHT_MM = 12.0
"""Lower bound of fore/hind step height (mm): the paw must clear carpet pile (the RoboCup
four-legged field carpet and office carpets have a pile of about 5-10 mm) plus a few mm of servo
sag and calibration error, so that a 2 mm skimming shuffle is not in the search space."""

_RANGES = {
    "fore_height": (70.0, 132.0),
    "hind_height": (70.0, 132.0),
    "fore_width": (-25.0, 40.0),
    "hind_width": (-25.0, 40.0),
    "fore_length": (-40.0, 50.0),
    "hind_length": (-50.0, 40.0),
    "step_length": (12.0, 60.0),
    "fore_step_height": (RONG2009_MIN_STEP_HEIGHT_MM, 40.0),
    "hind_step_height": (RONG2009_MIN_STEP_HEIGHT_MM, 40.0),
    "fore_step_width": (10.0, 140.0),
    "hind_step_width": (10.0, 140.0),
    "fore_ground_time": (0.15, 0.75),
    "hind_ground_time": (0.15, 0.75),
    "fore_lift_time": (0.03, 0.4),
    "hind_lift_time": (0.03, 0.4),
    "fore_lowering_time": (0.03, 0.4),
    "hind_lowering_time": (0.03, 0.4),
}
RONG2009_LOWER = np.array([_RANGES[n][0] for n in RONG2009_NAMES], dtype=np.float32)
"""(17,) lower bounds in physical units (mm, 0.008 s units, fractions)."""
RONG2009_UPPER = np.array([_RANGES[n][1] for n in RONG2009_NAMES], dtype=np.float32)
"""(17,) upper bounds in physical units (mm, 0.008 s units, fractions)."""

RONG2009_UNITS = {n: ("x 8 ms" if n == "step_length" else "period fraction" if n.endswith("_time") else "mm")
                  for n in RONG2009_NAMES}
"""Units of the 17 parameters: mm, the period in 8 ms control steps, fractions of the period."""

RONG2009_TIME_UNIT_S = 0.008
"""Seconds per unit of ``step_length`` (the Aibo's 8 ms control frame)."""

RONG2009_TROT_OFFSETS = np.array([0.0, 0.5, 0.5, 0.0], dtype=np.float32)
"""(4,) leg phase offsets of the trot, legs ("rf", "lf", "rh", "lh"); = hornby trot."""

AIBO_ERS7_L1 = np.full(4, 0.0695, dtype=np.float32)
"""(4,) nominal ERS-7 upper-limb lengths (m), legs in ``kinematics.LEGS`` order. Used to choose
the ranges; a simulation should pass its robot model's own lengths."""
AIBO_ERS7_L2 = np.array([0.0715, 0.0715, 0.0765, 0.0765], dtype=np.float32)
"""(4,) nominal ERS-7 lower-limb lengths (m): 71.5 mm fore, 76.5 mm hind."""

_IDX = {n: i for i, n in enumerate(RONG2009_NAMES)}
_MAX_NON_AIR = 0.95
_MM = 1e-3


def rong2009_period(params):
    """Gait period ``T = 0.008 s * step_length`` in seconds; params ``(..., 17)`` -> ``(...)``."""
    params = jnp.asarray(params)
    return RONG2009_TIME_UNIT_S * params[..., _IDX["step_length"]]


def rong2009_fractions(params):
    """Normalised time fractions ``(ground, lift, lowering, air)`` for fore and hind legs.

    Args:
      params: ``(..., 17)`` parameters in physical units.

    Returns:
      ``(..., 2, 4)``: row 0 fore, row 1 hind; columns ``(ground, lift, lowering, air)``, each
      row summing to 1. If ``ground + lift + lowering > 0.95`` the three are scaled by
      ``0.95 / (ground + lift + lowering)`` so that ``air = 0.05``. Negative inputs (outside
      the ranges) are clipped to 0.
    """
    params = jnp.asarray(params)
    g = params[..., [_IDX["fore_ground_time"], _IDX["hind_ground_time"]]]
    lift = params[..., [_IDX["fore_lift_time"], _IDX["hind_lift_time"]]]
    low = params[..., [_IDX["fore_lowering_time"], _IDX["hind_lowering_time"]]]
    g, lift, low = (jnp.maximum(v, 0.0) for v in (g, lift, low))
    total = g + lift + low
    scale = jnp.where(total > _MAX_NON_AIR, _MAX_NON_AIR / jnp.maximum(total, 1e-9), 1.0)
    g, lift, low = g * scale, lift * scale, low * scale
    air = 1.0 - g - lift - low
    return jnp.stack([g, lift, low, air], axis=-1)


def _ramp(u, start, duration):
    """0 before ``start``, 1 after ``start + duration``, linear in between."""
    return jnp.clip((u - start) / jnp.maximum(duration, 1e-9), 0.0, 1.0)


def rong2009_paw_locus(params, phase):
    """Paw positions of the rong2009 trot at one gait phase.

    Args:
      params: ``(17,)`` parameters in physical units (``RONG2009_NAMES`` order).
      phase: scalar gait phase in ``[0, 1)`` (values outside are wrapped). Phase 0 is the
        touchdown of the rf/lh diagonal pair at the front of its locus.

    Returns:
      ``(4, 3)`` paw positions in the canonical leg frames of ``mjxgait.kinematics``, legs in
      ``("rf", "lf", "rh", "lh")`` order, in **metres**.

    Pure ``jnp`` and piecewise linear in ``phase``; jit / vmap over ``params`` and ``phase``.
    """
    params = jnp.asarray(params, jnp.float32)
    p = lambda name: params[_IDX[name]]  # noqa: E731

    # Per-leg parameters, legs (rf, lf, rh, lh): fore, fore, hind, hind.
    def per_leg(fore_name, hind_name):
        return jnp.stack([p(fore_name), p(fore_name), p(hind_name), p(hind_name)])

    height = per_leg("fore_height", "hind_height")
    width = per_leg("fore_width", "hind_width")
    length = per_leg("fore_length", "hind_length")
    step_h = per_leg("fore_step_height", "hind_step_height")
    stride = per_leg("fore_step_width", "hind_step_width")
    frac = rong2009_fractions(params)  # (2, 4) fore/hind x (ground, lift, lowering, air)
    frac = frac[jnp.array([0, 0, 1, 1])]  # (4, 4)
    g, lift, low = frac[:, 0], frac[:, 1], frac[:, 2]

    u = jnp.mod(jnp.asarray(phase, jnp.float32) + RONG2009_TROT_OFFSETS, 1.0)  # (4,)
    u_ground = _ramp(u, 0.0, g)
    u_lift = _ramp(u, g, lift)
    u_air = _ramp(u, g + lift, 1.0 - low - (g + lift))
    u_low = _ramp(u, 1.0 - low, low)

    dx = stride * (0.5 - u_ground + u_air)  # torso x relative to the locus centre
    dz = step_h * (u_lift - u_low)

    x_c = kinematics.LEG_SIGN_X * (length + dx)  # hind legs: canonical x is mirrored
    y_c = width  # canonical y already points outward
    z_c = -height + dz
    return jnp.stack([x_c, y_c, z_c], axis=-1) * _MM


def rong2009_trot(params, t, l1, l2):
    """Joint targets of the rong2009 trot at time ``t``.

    Args:
      params: ``(17,)`` parameters in physical units.
      t: scalar time in seconds (phase = ``t / rong2009_period(params)`` mod 1).
      l1: ``(4,)`` upper-limb lengths in metres, legs in ``kinematics.LEGS`` order.
      l2: ``(4,)`` lower-limb lengths in metres.

    Returns:
      ``(12,)`` joint targets in radians ``[rf_rotator, rf_abductor, rf_knee, lf_..., rh_...,
      lh_...]`` (through :func:`mjxgait.kinematics.quadruped_joint_targets`; unreachable paw
      targets are projected onto the workspace). Use :func:`rong2009_paw_locus` and
      ``quadruped_joint_targets`` directly to also get the reachable flags.
    """
    params = jnp.asarray(params, jnp.float32)
    phase = jnp.mod(jnp.asarray(t, jnp.float32) / rong2009_period(params), 1.0)
    targets, _ = kinematics.quadruped_joint_targets(rong2009_paw_locus(params, phase), l1, l2)
    return targets


def rong2009_reachability(key, n=20000, phases=64, l1=AIBO_ERS7_L1, l2=AIBO_ERS7_L2,
                          lower=RONG2009_LOWER, upper=RONG2009_UPPER):
    """How often the locus leaves the workspace over a parameter box (a range check).

    Samples ``n`` uniform parameter vectors in ``[lower, upper]`` and ``phases`` evenly spaced
    gait phases and runs the IK on every paw target.

    Returns:
      dict of floats: ``unreachable_targets`` (fraction of paw targets projected),
      ``gaits_all_reachable`` (fraction of parameter vectors whose whole locus is reachable),
      ``knee_over_127deg`` (fraction of reachable targets whose knee exceeds the ERS-7's
      ~127 deg limit), ``fore_unreachable`` / ``hind_unreachable`` (per leg type).
    """
    lower = jnp.asarray(lower, jnp.float32)
    upper = jnp.asarray(upper, jnp.float32)
    x = jax.random.uniform(key, (n, lower.shape[0]), minval=lower, maxval=upper)
    ph = jnp.arange(phases, dtype=jnp.float32) / phases

    def one(params):
        paws = jax.vmap(lambda s: rong2009_paw_locus(params, s))(ph)  # (P, 4, 3)
        theta, ok = kinematics.leg_ik(paws, l1, l2)  # (P, 4, 3), (P, 4)
        return theta, ok

    theta, ok = jax.jit(jax.vmap(one))(x)
    knee_over = (theta[..., 2] > np.deg2rad(127.0)) & ok
    return {
        "unreachable_targets": float(1.0 - ok.mean()),
        "gaits_all_reachable": float(ok.all(axis=(1, 2)).mean()),
        "knee_over_127deg": float(knee_over.sum() / jnp.maximum(ok.sum(), 1)),
        "fore_unreachable": float(1.0 - ok[..., :2].mean()),
        "hind_unreachable": float(1.0 - ok[..., 2:].mean()),
    }
