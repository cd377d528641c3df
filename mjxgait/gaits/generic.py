"""Generic gaits for any robot whose legs :func:`mjxgait.robots.from_mjcf` (or ``from_model``) found.

Each generator reads :attr:`mjxgait.robots.Robot.chains` (per leg, the actuated joints from the
trunk to the foot, their axes and the foot position) and returns a :class:`Gait`: a
:class:`~mjxgait.space.ParamSpace` whose bounds come from the joint ranges, and a pure-JAX
controller ``controller(params (P,), t) -> (nu,)`` of servo targets, ready for
:class:`mjxgait.sim.Simulator` and :func:`mjxgait.experiments.gait_problem`.

* :func:`cpg_gait` — a quadruped's legs driven by phase oscillators locked in a gait pattern
  (trot, pace, bound, walk): every leg joint follows ``home + offset + amplitude * sin(phase)``.
  The legs' phases are those of a central pattern generator in its phase-locked steady state
  (Ijspeert, "Central pattern generators for locomotion control in animals and robots: a review",
  Neural Networks 21 (2008), sec. 4: coupled phase oscillators ``dphi_i/dt = 2 pi f +
  sum_j w sin(phi_j - phi_i - psi_ij)`` converge to ``phi_i = 2 pi f t + psi_i``); the offsets
  ``psi_i`` of each pattern are Hildebrand's (1965) footfall phases.
* :func:`keyframe_gait` — joint angles at K keyframes of a cycle (Catmull-Rom, :mod:`.keyframes`),
  for a humanoid or any other robot.

Joint directions: one parameter drives the same joint of two or four legs, so a joint's angle is
multiplied by a sign ``s`` read from its axis (in the trunk frame, home pose): the sign of the axis'
dominant component, times ``-1`` for right legs when that component is roll (x) or yaw (z). Then
a positive pitch moves all feet the same way and a positive roll or yaw moves left and right feet
mirror-symmetrically (both outward), whatever the model's own axis conventions.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Sequence

import jax.numpy as jnp
import numpy as np

from mjxgait.gaits.keyframes import keyframe_angles
from mjxgait.robots import Robot
from mjxgait.space import ParamSpace

__all__ = ["PATTERNS", "Gait", "cpg_gait", "joint_signs", "keyframe_gait"]

#: Leg phase offsets (fraction of a cycle) of each quadruped pattern, legs rf, lf, rh, lh
#: (Hildebrand 1965; "walk" is the lateral-sequence walk: lh, lf, rh, rf a quarter cycle apart).
PATTERNS: dict[str, tuple[float, float, float, float]] = {
    "trot": (0.0, 0.5, 0.5, 0.0),   # diagonal pairs together
    "pace": (0.0, 0.5, 0.0, 0.5),   # lateral pairs together
    "bound": (0.0, 0.0, 0.5, 0.5),  # fore pair, then hind pair
    "walk": (0.0, 0.5, 0.75, 0.25),
}
_QUADRUPED = ("rf", "lf", "rh", "lh")
_AXES = "xyz"
_AXIS_NAMES = {"x": "roll", "y": "pitch", "z": "yaw"}


@dataclasses.dataclass(frozen=True, eq=False)
class Gait:
    """A gait generator bound to one robot.

    Attributes:
      robot: the robot it drives.
      space: the full parameter vector the controller reads (names, bounds from the joint ranges,
        a narrower initial range around the standing pose, units).
      controller: ``controller(params (P,), t) -> (nu,)`` servo targets (rad), pure JAX; joints
        the gait does not move hold the home pose; targets are clipped to the joint limits.
      kind: ``"cpg:trot"``, ``"keyframe:4"``, ...
      joints: the joints the gait moves (actuator order of the robot is kept in the output).
      rest: (P,) a full parameter vector under which the controller holds the home pose (zero
        offsets, amplitudes and keyframe deltas; the middle of the frequency or period range).
    """

    robot: Robot
    space: ParamSpace
    controller: Callable
    kind: str
    joints: tuple[str, ...]
    rest: np.ndarray

    def simulator(self, **kwargs):
        """A :class:`mjxgait.sim.Simulator` of this gait (``kwargs``: duration, backend, ...)."""
        from mjxgait import sim

        return sim.Simulator(self.robot, self.controller, n_params=self.space.full_dim, **kwargs)


def joint_signs(robot: Robot) -> dict[str, float]:
    """Joint name -> direction sign ``s`` (module docstring) of every leg joint of ``robot``."""
    out = {}
    for c in robot.chains:
        for j, axis in zip(c.joints, c.axes, strict=True):
            k = int(np.argmax(np.abs(axis)))
            s = float(np.sign(axis[k])) or 1.0
            out[j] = s * (c.side if k != 1 else 1.0)
    return out


def _axis_label(axis: np.ndarray) -> str:
    return _AXIS_NAMES[_AXES[int(np.argmax(np.abs(axis)))]]


def _smoothstep(u):
    u = jnp.clip(u, 0.0, 1.0)
    return u * u * (3.0 - 2.0 * u)


def cpg_gait(robot: Robot, pattern: str | Sequence[float] = "trot", *, frequency: tuple[float, float] = (0.5, 3.0),
             max_amplitude: float = 0.6, ramp: float = 0.5) -> Gait:
    """A phase-oscillator gait for any quadruped (module docstring).

    Leg ``i`` (``rf, lf, rh, lh``) has phase ``phi_i(t) = 2 pi (f t + psi_i)`` with ``psi`` the
    pattern's offsets (:data:`PATTERNS`). Joint ``r`` of a leg (``r = 0`` nearest the trunk) of the
    fore (or hind) pair follows::

        q(t) = home + s * ramp(t) * (offset_r + amplitude_r * sin(phi_i(t) - 2 pi lag_r))

    clipped to the joint's limits, with ``s`` the joint's direction sign (:func:`joint_signs`) and
    ``ramp`` a smoothstep from 0 to 1 over the first ``ramp`` seconds (the robot starts from its
    standing pose). Left and right legs share the parameters (mirrored by ``s``); fore and hind legs
    have their own. Joints on no leg hold the home pose.

    Parameters (P = 1 + 2 x 3 x J for J joints per leg): ``frequency`` (Hz), then for ``fore``
    and ``hind`` and each joint ``r`` with its axis (``j0_roll``, ``j1_pitch``, ...): ``_offset``
    (rad, within a quarter of the narrowest range of that joint over the pair, at most
    ``max_amplitude``), ``_amplitude`` (rad, from 0 to the same) and ``_lag`` (cycles, 0..1).
    Initial ranges: offsets and amplitudes within 30 % of their bounds, frequency the middle half.

    Args:
      robot: a quadruped whose :attr:`~mjxgait.robots.Robot.chains` are four legs ``rf, lf, rh, lh``
        with the same number of joints.
      pattern: a name of :data:`PATTERNS` or four phase offsets (cycles) for ``rf, lf, rh, lh``.
      frequency: (low, high) stepping frequency bounds, Hz.
      max_amplitude: cap on the offset and amplitude bounds, rad.
      ramp: seconds over which the oscillation fades in.

    Raises:
      ValueError: if the robot is no quadruped of that shape, or the pattern is unknown.
    """
    if isinstance(pattern, str):
        if pattern not in PATTERNS:
            raise ValueError(f"unknown pattern {pattern!r}; choose from {sorted(PATTERNS)} or give four phase offsets")
        offsets, kind = PATTERNS[pattern], pattern
    else:
        offsets = tuple(float(p) for p in pattern)
        if len(offsets) != 4:
            raise ValueError(f"a pattern of phase offsets needs four values (rf, lf, rh, lh), got {len(offsets)}")
        kind = "custom"
    chains = {c.name: c for c in robot.chains}
    if sorted(chains) != sorted(_QUADRUPED):
        raise ValueError(f"cpg_gait needs a quadruped with four legs rf, lf, rh, lh (two fore, two hind); "
                         f"{robot.name} has legs {sorted(chains) or 'none'} (robots.from_mjcf finds them; "
                         f"for other robots use keyframe_gait)")
    n_j = {len(c.joints) for c in chains.values()}
    if len(n_j) != 1:
        raise ValueError(f"cpg_gait needs the same number of joints on every leg; {robot.name} has "
                         f"{ {c.name: len(c.joints) for c in chains.values()} }")
    n_j = n_j.pop()
    if not (0 < frequency[0] < frequency[1]):
        raise ValueError(f"frequency bounds must satisfy 0 < low < high, got {frequency}")
    if not (ramp >= 0 and max_amplitude > 0):
        raise ValueError("ramp must be >= 0 and max_amplitude > 0")
    signs = joint_signs(robot)
    index = {j: i for i, j in enumerate(robot.joint_names)}
    lower, upper, home = robot.joint_lower, robot.joint_upper, robot.default_pose

    names, lo, hi, ilo, ihi, units = ["frequency"], [frequency[0]], [frequency[1]], [], [], {"frequency": "Hz"}
    span = frequency[1] - frequency[0]
    ilo.append(frequency[0] + 0.25 * span)
    ihi.append(frequency[1] - 0.25 * span)
    groups = (("fore", ("rf", "lf")), ("hind", ("rh", "lh")))
    for group, legs in groups:
        for r in range(n_j):
            width = min(upper[index[chains[leg].joints[r]]] - lower[index[chains[leg].joints[r]]] for leg in legs)
            a = float(min(max_amplitude, 0.25 * width))
            stem = f"{group}_j{r}_{_axis_label(chains[legs[0]].axes[r])}"
            for what, (b_lo, b_hi), unit in (("offset", (-a, a), "rad"), ("amplitude", (0.0, a), "rad"),
                                             ("lag", (0.0, 1.0), "cycles")):
                names.append(f"{stem}_{what}")
                lo.append(b_lo)
                hi.append(b_hi)
                units[names[-1]] = unit
                if what == "lag":
                    ilo.append(0.0)
                    ihi.append(1.0)
                else:
                    ilo.append(0.3 * b_lo)
                    ihi.append(0.3 * b_hi)
    space = ParamSpace(names, lo, hi, ilo, ihi, units=units)

    # static index tables: for each moved actuator, its leg's phase offset, its parameter columns, sign
    act, leg_psi, p_off, sgn = [], [], [], []
    for g, (group, legs) in enumerate(groups):
        for leg in legs:
            c = chains[leg]
            for r, j in enumerate(c.joints):
                act.append(index[j])
                leg_psi.append(offsets[_QUADRUPED.index(leg)])
                p_off.append(1 + 3 * (g * n_j + r))
                sgn.append(signs[j])
    act, p_off = np.asarray(act), np.asarray(p_off)
    leg_psi, sgn = jnp.asarray(leg_psi, jnp.float32), jnp.asarray(sgn, jnp.float32)
    home_j, lo_j, hi_j = (jnp.asarray(a, jnp.float32) for a in (home, lower, upper))

    def controller(params, t):
        params = jnp.asarray(params)
        f = params[0]
        offset, amplitude, lag = params[p_off], params[p_off + 1], params[p_off + 2]
        phase = 2 * jnp.pi * (f * t + leg_psi - lag)
        w = _smoothstep(t / ramp) if ramp > 0 else 1.0
        delta = sgn * w * (offset + amplitude * jnp.sin(phase))
        q = home_j.astype(params.dtype).at[act].add(delta)
        return jnp.clip(q, lo_j, hi_j)

    moved = tuple(robot.joint_names[i] for i in act)
    rest = np.zeros(len(names))
    rest[0] = 0.5 * (frequency[0] + frequency[1])
    return Gait(robot=robot, space=space, controller=controller, kind=f"cpg:{kind}", joints=moved, rest=rest)


def keyframe_gait(robot: Robot, keyframes: int = 4, *, joints: Sequence[str] | str | None = None,
                  period: tuple[float, float] = (0.4, 2.0), max_delta: float = 0.5, init_fraction: float = 0.1) -> Gait:
    """A keyframe gait for any robot (a humanoid, or any leg structure): the moved joints' angles at
    ``keyframes`` instants of a cycle, relative to the home pose, interpolated by a periodic
    Catmull-Rom spline (:func:`mjxgait.gaits.keyframes.keyframe_angles`); during the first keyframe
    interval the targets move from the home pose to keyframe 0 (smoothstep).

    Parameters (P = 1 + K x J): ``period`` (s, one cycle; keyframes ``period / K`` apart), then
    ``k{k}_{joint}`` (rad, the offset from home of ``joint`` at keyframe ``k``), bounded by the
    joint's limits and by ``max_delta``; initial ranges ``init_fraction`` of those bounds (the first
    candidates stay near the standing pose).

    Args:
      robot: any robot with leg chains (or name ``joints``).
      keyframes: K >= 2.
      joints: the joints to move: None (default) the leg joints of :attr:`Robot.chains`; ``"all"``
        every actuated joint; or a list of joint names. The others hold the home pose.
      period: (low, high) cycle-duration bounds, s.
      max_delta: cap on how far a keyframe may move a joint from home, rad.
      init_fraction: the initial range of each keyframe delta, as a fraction of its bounds (0..1].
    """
    if isinstance(keyframes, bool) or int(keyframes) != keyframes or keyframes < 2:
        raise ValueError(f"keyframes must be an integer >= 2, got {keyframes!r}")
    keyframes = int(keyframes)
    if joints is None:
        joints = tuple(j for c in robot.chains for j in c.joints)
        if not joints:
            raise ValueError(f"{robot.name} has no leg chains (robots.from_mjcf finds them): pass joints=[...] or 'all'")
    elif isinstance(joints, str):
        if joints != "all":
            raise ValueError(f"joints= takes None, 'all' or a list of joint names, got {joints!r}")
        joints = robot.joint_names
    joints = tuple(joints)
    unknown = [j for j in joints if j not in robot.joint_names]
    if unknown or len(set(joints)) != len(joints):
        raise ValueError(f"joints {unknown or joints} are not distinct actuated joints of {robot.name} "
                         f"({list(robot.joint_names)})")
    if not (0 < period[0] < period[1]) or not max_delta > 0 or not 0 < init_fraction <= 1:
        raise ValueError("period bounds must satisfy 0 < low < high, max_delta > 0 and 0 < init_fraction <= 1")
    index = np.asarray([robot.joint_names.index(j) for j in joints])
    home, lower, upper = robot.default_pose, robot.joint_lower, robot.joint_upper
    d_lo = np.maximum(lower[index] - home[index], -max_delta)
    d_hi = np.minimum(upper[index] - home[index], max_delta)
    if np.any(d_hi - d_lo <= 0):
        bad = [j for j, a, b in zip(joints, d_lo, d_hi, strict=True) if b - a <= 0]
        raise ValueError(f"joints {bad} cannot move from the home pose within their limits")
    names, lo, hi, ilo, ihi, units = ["period"], [period[0]], [period[1]], [], [], {"period": "s"}
    span = period[1] - period[0]
    ilo.append(period[0] + 0.25 * span)
    ihi.append(period[1] - 0.25 * span)
    for k in range(keyframes):
        for j, a, b in zip(joints, d_lo, d_hi, strict=True):
            names.append(f"k{k}_{j}")
            lo.append(a)
            hi.append(b)
            ilo.append(init_fraction * a)
            ihi.append(init_fraction * b)
            units[names[-1]] = "rad"
    space = ParamSpace(names, lo, hi, ilo, ihi, units=units)
    home_j, lo_j, hi_j = (jnp.asarray(a, jnp.float32) for a in (home, lower, upper))
    n_j = len(joints)

    def controller(params, t):
        params = jnp.asarray(params)
        interval = params[0] / keyframes
        kf = params[1:].reshape(keyframes, n_j)
        delta = keyframe_angles(kf, t, interval, start=jnp.zeros(n_j, kf.dtype))
        q = home_j.astype(params.dtype).at[index].add(delta)
        return jnp.clip(q, lo_j, hi_j)

    rest = np.zeros(len(names))
    rest[0] = 0.5 * (period[0] + period[1])
    return Gait(robot=robot, space=space, controller=controller, kind=f"keyframe:{keyframes}", joints=joints,
                rest=rest)

