"""Leg kinematics of a three-joint (rotator, abductor, knee) quadruped leg, Aibo-style.

Implements the forward kinematics eq. 5 and the inverse kinematics eq. 6 of

    Rong, X. et al. (2009), "Quadruped gait optimisation with adaptive PSO"
    (section 3.1, Fig. 1).

Leg convention (shared with the robot models in ``models/``)
-----------------------------------------------------------
Legs are ordered ``LEGS = ("rf", "lf", "rh", "lh")`` (right fore, left fore, right hind,
left hind; the same order as the tables of Hornby et al. 2005). Each leg has a *canonical leg frame*:

* origin at the rotator joint (shoulder for fore legs, hip for hind legs);
* ``x_c = sign_x * x_body`` with ``sign_x = +1`` for fore, ``-1`` for hind legs
  (so ``x_c`` points forward for fore legs and backward for hind legs);
* ``y_c = sign_y * y_body`` with ``sign_y = +1`` for left, ``-1`` for right legs
  (so ``y_c`` always points *outward*);
* ``z_c = z_body`` (up).

Joint angles ``theta = (t1, t2, t3)`` are (rotator, abductor, knee), all in radians. With all
angles zero the leg points straight down: ``p = (0, 0, -(l1 + l2))``. The forward kinematics is
``p = R_pitch(t1) R_roll(t2) (u + R_pitch(t3) w)`` with upper limb ``u = (0, 0, -l1)`` and lower
limb ``w = (0, 0, -l2)``; written out this is exactly eq. 5 of Rong et al. (2009). A positive abductor angle
moves the paw outward (+y_c); a positive knee angle moves the paw towards +x_c.

All lengths are in the caller's unit (the robots use metres). All functions are pure ``jnp``,
jittable, vmappable and differentiable.
"""

from __future__ import annotations

import jax.numpy as jnp
import numpy as np

__all__ = [
    "LEGS",
    "LEG_SIGN_X",
    "LEG_SIGN_Y",
    "leg_fk",
    "leg_ik",
    "leg_ik_branches",
    "body_to_leg_frame",
    "leg_to_body_frame",
    "quadruped_body_to_leg_frames",
    "quadruped_leg_to_body_frames",
    "quadruped_joint_targets",
]

LEGS: tuple[str, ...] = ("rf", "lf", "rh", "lh")
"""Leg order used everywhere in mjxgait: right fore, left fore, right hind, left hind."""

LEG_SIGN_X = np.array([1.0, 1.0, -1.0, -1.0], dtype=np.float32)
"""(4,) ``x_c = sign_x * x_body``: +1 fore, -1 hind (legs in ``LEGS`` order)."""

LEG_SIGN_Y = np.array([-1.0, 1.0, -1.0, 1.0], dtype=np.float32)
"""(4,) ``y_c = sign_y * y_body``: +1 left, -1 right, so ``y_c`` points outward."""

# Relative margin that keeps targets strictly inside the workspace shell: the knee never
# reaches exactly 0 or pi (where d acos / dx is infinite) and the asin argument never 1.
_REL_EPS = 1e-5
_TINY = 1e-12


def leg_fk(theta, l1, l2):
    """Forward kinematics of one leg, Rong et al. (2009) eq. 5.

    Args:
      theta: ``(..., 3)`` joint angles ``(t1 rotator, t2 abductor, t3 knee)`` in radians.
      l1: upper-limb length, scalar or broadcastable to ``theta.shape[:-1]``.
      l2: lower-limb length, scalar or broadcastable to ``theta.shape[:-1]``.

    Returns:
      ``(..., 3)`` paw position ``(x, y, z)`` in the canonical leg frame (module docstring),
      in the unit of ``l1`` and ``l2``::

        x = l2 cos t1 sin t3 + l2 sin t1 cos t2 cos t3 + l1 sin t1 cos t2
        y = l1 sin t2 + l2 sin t2 cos t3
        z = l2 sin t1 sin t3 - l2 cos t1 cos t2 cos t3 - l1 cos t1 cos t2
    """
    theta = jnp.asarray(theta)
    t1, t2, t3 = theta[..., 0], theta[..., 1], theta[..., 2]
    l1 = jnp.asarray(l1, theta.dtype)
    l2 = jnp.asarray(l2, theta.dtype)
    s1, c1 = jnp.sin(t1), jnp.cos(t1)
    s2, c2 = jnp.sin(t2), jnp.cos(t2)
    s3, c3 = jnp.sin(t3), jnp.cos(t3)
    x = l2 * c1 * s3 + l2 * s1 * c2 * c3 + l1 * s1 * c2
    y = l1 * s2 + l2 * s2 * c3
    z = l2 * s1 * s3 - l2 * c1 * c2 * c3 - l1 * c1 * c2
    return jnp.stack(jnp.broadcast_arrays(x, y, z), axis=-1)


def _safe_atan2(y, x):
    """``atan2`` whose gradient is finite (zero) at the origin."""
    at_origin = (jnp.abs(x) < _TINY) & (jnp.abs(y) < _TINY)
    return jnp.where(at_origin, 0.0, jnp.arctan2(y, jnp.where(at_origin, 1.0, x)))


def _min_radius_for_abduction(uy, l1, l2, max_abduction):
    """The smallest paw distance ``r`` along the unit direction with lateral component ``uy`` at
    which the abductor stays within ``max_abduction`` (rad): the roll radius ``c = l1 + l2 cos t3 =
    (r^2 + l1^2 - l2^2) / (2 l1)`` must satisfy ``|uy| r <= c sin(max_abduction)``, i.e.
    ``r^2 - k r + l1^2 - l2^2 >= 0`` with ``k = 2 l1 |uy| / sin(max_abduction)``: the larger root
    (0 where there is none: every radius is fine)."""
    k = 2.0 * l1 * jnp.abs(uy) / jnp.sin(max_abduction)
    disc = k * k - 4.0 * (l1 * l1 - l2 * l2)
    return jnp.where(disc > 0, 0.5 * (k + jnp.sqrt(jnp.maximum(disc, 0.0))), 0.0)


def _ik_branch(p, l1, l2, knee_sign, max_abduction=None):
    """One knee branch of eq. 6 (``knee_sign = +1``: ``t3 >= 0``; ``-1``: ``t3 <= 0``), with the
    workspace projection (and the optional abduction conditioning) described in :func:`leg_ik`.
    Returns ``(theta, reachable)``."""
    p = jnp.asarray(p)
    dtype = p.dtype if jnp.issubdtype(p.dtype, jnp.floating) else jnp.float32
    p = p.astype(dtype)
    l1 = jnp.asarray(l1, dtype)
    l2 = jnp.asarray(l2, dtype)
    x, y, z = p[..., 0], p[..., 1], p[..., 2]

    r2 = x * x + y * y + z * z
    degenerate = r2 < _TINY
    r = jnp.sqrt(jnp.where(degenerate, 1.0, r2))
    # Unit direction; p = 0 is taken to point straight down.
    ux = jnp.where(degenerate, 0.0, x / r)
    uy = jnp.where(degenerate, 0.0, y / r)
    uz = jnp.where(degenerate, -1.0, z / r)
    r = jnp.where(degenerate, 0.0, r)

    eps = _REL_EPS * (l1 + l2)
    r_min = jnp.abs(l1 - l2) + eps
    r_max = l1 + l2 - eps
    r_in_range = (r >= jnp.abs(l1 - l2)) & (r <= l1 + l2)
    if max_abduction is not None:  # condition the folded leg: push the paw out along its direction
        r_min = jnp.minimum(jnp.maximum(r_min, _min_radius_for_abduction(uy, l1, l2, max_abduction)), r_max)
    rc = jnp.clip(r, r_min, r_max)
    x, y, z = ux * rc, uy * rc, uz * rc

    cos_t3 = (rc * rc - l1 * l1 - l2 * l2) / (2.0 * l1 * l2)
    cos_t3 = jnp.clip(cos_t3, -1.0, 1.0)  # only rounding can leave [-1, 1] here
    t3 = knee_sign * jnp.arccos(cos_t3)

    c = l2 * jnp.cos(t3) + l1  # radial length of the leg in its abduction plane (same on both branches)
    # c = 0 happens only for l2 > l1 at r^2 = l2^2 - l1^2; keep the division finite.
    c_safe = jnp.where(jnp.abs(c) < eps, jnp.where(c < 0, -eps, eps), c)
    s2 = y / c_safe
    sideways_ok = jnp.abs(s2) <= 1.0 + 1e-6
    t2 = jnp.arcsin(jnp.clip(s2, -1.0 + 1e-7, 1.0 - 1e-7))

    a = l2 * jnp.sin(t3)  # changes sign with the branch: the rotator compensates
    b = -c * jnp.cos(t2)
    t1 = _safe_atan2(z, x) - _safe_atan2(b, a)
    t1 = jnp.where(t1 > jnp.pi, t1 - 2 * jnp.pi, t1)
    t1 = jnp.where(t1 <= -jnp.pi, t1 + 2 * jnp.pi, t1)

    theta = jnp.stack(jnp.broadcast_arrays(t1, t2, t3), axis=-1)
    reachable = r_in_range & sideways_ok
    return theta, reachable


def leg_ik_branches(p, l1, l2, max_abduction=None):
    """Both solutions of eq. 6 for each paw target: the paper's ``t1 = ... +- acos(...)``.

    Eq. 6 has two knee directions for every reachable point (``t3`` and ``-t3``, the rotator
    swinging the other way to compensate). Both are computed here; :func:`leg_ik` returns
    branch 0 only, because on the Aibo the other one is infeasible (Rong et al. 2009, §3.1: "only one
    solution is feasible due to the restriction on the joint structure"): branch 1 bends the knee
    to ``-t3``, outside the ERS-7 knee range (about -30 ... +127 deg) for every stance with the knee
    bent more than 30 deg, and it would point fore elbows forward and hind knees backward.

    Args:
      p: ``(..., 3)`` paw target in the canonical leg frame.
      l1, l2: limb lengths, scalars or broadcastable to ``p.shape[:-1]``.
      max_abduction: see :func:`leg_ik`.

    Returns:
      ``(theta, reachable)``: ``theta`` ``(..., 2, 3)`` with branch 0 (``t3 >= 0``, the one
      :func:`leg_ik` returns) and branch 1 (``t3 <= 0``) on axis ``-2``; ``reachable``
      ``(...)`` bool (the same for both branches).
    """
    th0, ok = _ik_branch(p, l1, l2, 1.0, max_abduction)
    th1, _ = _ik_branch(p, l1, l2, -1.0, max_abduction)
    return jnp.stack([th0, th1], axis=-2), ok


def leg_ik(p, l1, l2, max_abduction=None):
    """Inverse kinematics of one leg, Rong et al. (2009) eq. 6, with workspace projection.

    The solution follows eq. 6:

    * ``t3 = acos((r^2 - l1^2 - l2^2) / (2 l1 l2))`` with ``r = |p|``. Of the two knee
      directions the branch ``t3 >= 0`` is taken: the paper notes that only one solution is
      feasible for the Aibo joint structure, and this is the one whose knee bends the lower
      limb towards +x_c (the ERS-7 knee range is about -30 deg ... +127 deg). Both branches are
      computed by :func:`leg_ik_branches`; this function returns its branch 0.
    * ``t2 = asin(y / (l2 cos t3 + l1))``.
    * ``t1`` from ``(x, z) = R(t1) (a, b)``, ``a = l2 sin t3``, ``b = -(l2 cos t3 + l1) cos t2``
      (eq. 6's ``a``, ``b``). The paper writes ``t1 = -atan(a/b) +- acos(...)`` and leaves the
      sign to the reader; we use ``t1 = atan2(z, x) - atan2(b, a)`` wrapped to ``(-pi, pi]``,
      which is the unique angle that rotates ``(a, b)`` onto ``(x, z)`` and so resolves the
      paper's +- ambiguity (the sign of ``a`` is the knee branch).

    Unreachable targets are projected onto the reachable workspace instead of producing NaN:
    the radius is clipped into ``[|l1 - l2| + eps, l1 + l2 - eps]`` (``eps = 1e-5 (l1 + l2)``,
    keeping the direction of ``p``; ``p = 0`` is treated as pointing straight down) and the
    ``asin`` argument is clipped into ``[-1, 1]`` (targets too far sideways for the current
    knee angle). Such targets come back with ``reachable = False``; ``leg_fk`` of the
    returned angles is then the nearest-radius point on the workspace boundary.

    Conditioning near the folded-leg singularity (``max_abduction``, rad; None: off). With the knee
    folded the roll radius ``c = l2 cos t3 + l1`` shrinks towards the paw's lateral offset ``y``
    and ``t2 = asin(y / c)`` becomes ill-conditioned: ``d t2 / d (y / c) = 1 / sqrt(1 - (y / c)^2)``
    is unbounded, so a paw path passing a few mm closer to the hip makes the abductor jump (e.g.
    47 -> 63 -> 90 deg within two 8 ms control steps, 59 rad/s, where a hobby servo follows about
    3 rad/s) and beyond ``|y| = c`` the clip saturates it at 90 deg. With ``max_abduction`` the
    minimum radius is raised so that ``|y| <= c sin(max_abduction)`` (the paw is pushed out along
    its direction from the hip: a swing apex that would fold the leg past it comes out lower):
    the abductor stays within ``max_abduction`` with ``d t2 / d (y / c) <= 1 / cos(max_abduction)``,
    and the targets stay continuous in ``p``. Targets moved by it are still ``reachable``.

    Args:
      p: ``(..., 3)`` paw target in the canonical leg frame.
      l1: upper-limb length, scalar or broadcastable to ``p.shape[:-1]``.
      l2: lower-limb length, scalar or broadcastable to ``p.shape[:-1]``.
      max_abduction: the largest abductor angle |t2| (rad) the folded leg is allowed, or None
        (the plain eq. 6 with the workspace projection only).

    Returns:
      ``(theta, reachable)``: ``theta`` ``(..., 3)`` joint angles in radians (never NaN) and
      ``reachable`` ``(...)`` bool, False where the target had to be projected.
    """
    theta, reachable = leg_ik_branches(p, l1, l2, max_abduction)
    return theta[..., 0, :], reachable


def body_to_leg_frame(p_body_rel_hip, sign_x, sign_y):
    """Torso-frame vector (relative to the leg's rotator joint) -> canonical leg frame.

    Args:
      p_body_rel_hip: ``(..., 3)`` position relative to the shoulder/hip, torso axes.
      sign_x: +1 fore, -1 hind (scalar or broadcastable to ``(...)``).
      sign_y: +1 left, -1 right (scalar or broadcastable to ``(...)``).

    Returns:
      ``(..., 3)`` ``(sign_x * x, sign_y * y, z)``.
    """
    p = jnp.asarray(p_body_rel_hip)
    sx = jnp.asarray(sign_x, p.dtype)
    sy = jnp.asarray(sign_y, p.dtype)
    return jnp.stack(
        jnp.broadcast_arrays(sx * p[..., 0], sy * p[..., 1], p[..., 2]), axis=-1
    )


def leg_to_body_frame(p_c, sign_x, sign_y):
    """Inverse of :func:`body_to_leg_frame` (the sign flips are their own inverse)."""
    return body_to_leg_frame(p_c, sign_x, sign_y)


def quadruped_body_to_leg_frames(p_body_rel_hip):
    """``(..., 4, 3)`` torso-frame paw positions (relative to each rotator) -> canonical frames.

    Legs in ``LEGS`` order.
    """
    return body_to_leg_frame(p_body_rel_hip, LEG_SIGN_X, LEG_SIGN_Y)


def quadruped_leg_to_body_frames(p_c):
    """``(..., 4, 3)`` canonical paw positions -> torso axes (relative to each rotator)."""
    return leg_to_body_frame(p_c, LEG_SIGN_X, LEG_SIGN_Y)


def quadruped_joint_targets(paw_c, l1, l2, max_abduction=None):
    """Joint targets of a four-legged robot from canonical paw positions (Rong et al. 2009, eq. 6).

    Args:
      paw_c: ``(4, 3)`` paw positions in each leg's canonical frame, legs in ``LEGS`` order
        (any extra leading axes are kept: ``(..., 4, 3)``).
      l1: ``(4,)`` upper-limb lengths (or a scalar).
      l2: ``(4,)`` lower-limb lengths (or a scalar).
      max_abduction: the folded-leg conditioning of :func:`leg_ik` (rad), or None.

    Returns:
      ``(targets, reachable)``: ``targets`` ``(12,)`` joint angles in radians ordered
      ``[rf_rotator, rf_abductor, rf_knee, lf_..., rh_..., lh_...]`` (``(..., 12)`` with
      leading axes) and ``reachable`` ``(4,)`` bool per leg.
    """
    paw_c = jnp.asarray(paw_c)
    theta, reachable = leg_ik(paw_c, l1, l2, max_abduction)  # (..., 4, 3), (..., 4)
    return theta.reshape(theta.shape[:-2] + (12,)), reachable


# --------------------------------------------------------------------------------------------
# Five-joint humanoid leg (hip roll, hip pitch, knee, ankle pitch, ankle roll): Kondo KHR-1,
# Niehaus, Roefer and Laue (2007), "Gait optimization on a humanoid robot using particle swarm
# optimization", sec. III-IV (foot positions relative to the hip -> joint angles by inverse
# kinematics; no hip yaw). Chain and signs as in models/kondo_khr1.xml:
#
#   sole = Rx(r) Ry(-hp) [ (0, 0, -l1) + Ry(k) ( (0, 0, -l2) + Ry(-ap) Rx(ar) (0, 0, -h) ) ]
#
# in the torso frame with origin at the hip joint (hip roll and pitch axes meet there; ankle pitch
# and roll axes meet at the ankle point, the sole centre is h below it). hip_roll + moves the foot
# to +y, hip_pitch + swings the leg forward, knee + bends the knee (shank backward), ankle_pitch +
# lifts the toes, ankle_roll + as hip roll. All angles in rad, lengths in the caller's unit.
# --------------------------------------------------------------------------------------------

__all__ += ["humanoid_leg_fk", "humanoid_leg_ik"]


def _rx(a):
    c, s = jnp.cos(a), jnp.sin(a)
    o, z = jnp.ones_like(a), jnp.zeros_like(a)
    return jnp.stack([jnp.stack([o, z, z], -1), jnp.stack([z, c, -s], -1), jnp.stack([z, s, c], -1)], -2)


def _ry(a):
    c, s = jnp.cos(a), jnp.sin(a)
    o, z = jnp.ones_like(a), jnp.zeros_like(a)
    return jnp.stack([jnp.stack([c, z, s], -1), jnp.stack([z, o, z], -1), jnp.stack([-s, z, c], -1)], -2)


def humanoid_leg_fk(theta, l1, l2, h):
    """Forward kinematics of the 5-DoF humanoid leg (see the section comment above).

    Args:
      theta: ``(..., 5)`` joint angles ``(hip_roll, hip_pitch, knee, ankle_pitch, ankle_roll)``, rad.
      l1: thigh (hip point to knee axis); l2: shank (knee to ankle point); h: ankle point to sole.

    Returns:
      ``(sole, rot)``: ``(..., 3)`` sole-centre position relative to the hip joint in the torso frame
      and ``(..., 3, 3)`` the foot's orientation in the torso frame (identity = sole parallel to the
      torso's x-y plane).
    """
    theta = jnp.asarray(theta)
    r, hp, k, ap, ar = (theta[..., i] for i in range(5))
    down = lambda length: jnp.stack(jnp.broadcast_arrays(0.0 * r, 0.0 * r, -length + 0.0 * r), -1)  # noqa: E731
    r_hip = _rx(r) @ _ry(-hp)
    r_knee = r_hip @ _ry(k)
    rot = r_knee @ _ry(-ap) @ _rx(ar)
    mv = lambda m, v: jnp.einsum("...ij,...j->...i", m, v)  # noqa: E731
    sole = mv(r_hip, down(l1)) + mv(r_knee, down(l2)) + mv(rot, down(h))
    return sole, rot


def humanoid_leg_ik(p, l1, l2, h, pitch=0.0):
    """Inverse kinematics of the 5-DoF humanoid leg, the sole kept parallel to the ground.

    Args:
      p: ``(..., 3)`` sole-centre target relative to the hip joint, in the *ground-aligned* hip frame
        (x forward, z up, the torso's heading).
      l1, l2, h: as :func:`humanoid_leg_fk`.
      pitch: torso pitch relative to the ground, rad (+ = leaning forward: the bodyTilt of Niehaus et al. 2007),
        broadcastable to ``p.shape[:-1]``.

    Returns:
      ``(theta, ok)``: ``(..., 5)`` joint angles and ``(...)`` bool, False where the target was out of
      reach (then the hip-ankle distance is clamped into ``[|l1 - l2|, l1 + l2]`` shrunk by 1e-5: the
      closest reachable leg length along the same direction, no NaN).

    The ankle roll is ``-hip_roll`` and the ankle pitch ``knee - hip_pitch + pitch``: the sole is
    exactly parallel to the ground when ``pitch = 0`` or ``hip_roll = 0``; otherwise its tilt is of
    second order (about ``|hip_roll * pitch| / 2`` rad; a 5-joint leg without hip yaw cannot hold a
    flat sole for both a rolled and a pitched torso). Pure ``jnp``; jit / vmap / grad.
    """
    p = jnp.asarray(p)
    pitch = jnp.asarray(pitch, p.dtype)
    # ankle target in the ground frame (sole flat: the ankle is h above the sole), then the torso frame
    ankle_g = p + jnp.stack(jnp.broadcast_arrays(0.0 * p[..., 0], 0.0 * p[..., 0], h + 0.0 * p[..., 0]), -1)
    a = jnp.einsum("...ji,...j->...i", _ry(pitch + 0.0 * p[..., 0]), ankle_g)  # R_y(pitch)^T v
    ax, ay, az = a[..., 0], a[..., 1], a[..., 2]
    r = jnp.arctan2(ay, -az)
    d = jnp.sqrt(ay * ay + az * az)
    rho = jnp.sqrt(ax * ax + d * d)
    lo = jnp.abs(l1 - l2) * (1.0 + _REL_EPS) + _TINY
    hi = (l1 + l2) * (1.0 - _REL_EPS)
    ok = (rho >= lo) & (rho <= hi)
    scale = jnp.clip(rho, lo, hi) / jnp.maximum(rho, _TINY)
    ax, d, rho = ax * scale, d * scale, jnp.clip(rho, lo, hi)
    k = jnp.arccos(jnp.clip((rho * rho - l1 * l1 - l2 * l2) / (2.0 * l1 * l2), -1.0, 1.0))
    hp = jnp.arctan2(ax, d) + jnp.arctan2(l2 * jnp.sin(k), l1 + l2 * jnp.cos(k))
    ap = k - hp + pitch
    return jnp.stack([r, hp, k, ap, -r], axis=-1), ok
