"""The legs of every humanoid in models/ collide with each other: a crossing motion cannot put one
foot through the other (issue 23). Native MuJoCo only (no compile): the torso is pinned in the air
(its free joint removed), one leg is driven across the other by the joint that moves its foot
towards the other foot the most, and the signed distance between the two foot geoms is tracked.
"""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from mjxgait import robots

HUMANOIDS = ("kondo_khr1", "simtwo_humanoid10", "simtwo_humanoid10_mipsd", "simtwo_humanoid10_mipsd_1ms", "vision4g_throw")
NOT_YET: dict[str, str] = {}  # model -> reason, for a model still without leg-leg contacts (xfail, not strict)
MAX_PENETRATION_M = 0.004
"""A soft contact lets two geoms overlap by a few mm under servo force; a foot walked through the other
overlaps by tens of mm."""
CROSS_S = 1.0


def _feet(robot):
    feet = sorted(robot.foot_geoms, key=lambda n: (not n.startswith(("l_", "left")), n))
    if len(feet) != 2 or not feet[0].startswith(("l_", "left")) or not feet[1].startswith(("r_", "right")):
        raise AssertionError(f"{robot.name}: expected a left and a right foot geom, got {robot.foot_geoms}")
    return feet


def _pinned(robot):
    """The robot's model with the torso welded to the world 0.5 m up and gravity off, its home joint angles
    and home servo targets."""
    spec = mujoco.MjSpec.from_file(str(robot.path))
    torso = spec.body(robot.torso_body)
    for j in list(torso.joints):
        if j.type == mujoco.mjtJoint.mjJNT_FREE:
            spec.delete(j)
    for k in list(spec.keys):
        spec.delete(k)
    torso.pos = [0.0, 0.0, 0.5]
    spec.option.gravity = [0.0, 0.0, 0.0]
    m = spec.compile()
    return m, np.asarray(robot.qpos0[7:], np.float64), np.asarray(robot.default_pose, np.float64)


def _crossing_actuator(m, d, foot, other):
    """(actuator, target) that moves ``foot`` towards ``other`` the most (sideways; a planar leg without a
    sideways joint: forwards, past the other leg), driven to its control limit."""
    gf, go = m.geom(foot).id, m.geom(other).id
    towards = d.geom_xpos[go] - d.geom_xpos[gf]
    towards[2] = 0.0
    towards /= np.linalg.norm(towards)
    jacp = np.zeros((3, m.nv))
    mujoco.mj_jacGeom(m, d, jacp, None, gf)
    for direction in (towards, np.array([1.0, 0.0, 0.0])):
        best, gain = None, 0.0
        for a in range(m.nu):
            if m.actuator_trntype[a] != mujoco.mjtTrn.mjTRN_JOINT:
                continue
            g = float(direction @ jacp[:, m.jnt_dofadr[m.actuator_trnid[a, 0]]])
            if abs(g) > abs(gain):
                best, gain = a, g
        if abs(gain) > 1e-3:
            break
    lo, hi = m.actuator_ctrlrange[best]
    return best, (hi if gain > 0 else lo)


def _leg_geoms(m, foot):
    """The geoms of the foot's body and of its parent (the shin)."""
    b = m.geom(foot).bodyid[0]
    bodies = {b, m.body_parentid[b]}
    return [g for g in range(m.ngeom) if m.geom_bodyid[g] in bodies]


def _min_distance(m, d, leg1, leg2):
    """Smallest signed distance between any geom of ``leg1`` and any of ``leg2`` (< 0: overlap), m."""
    return min(mujoco.mj_geomDistance(m, d, g1, g2, 0.2, None) for g1 in leg1 for g2 in leg2)


def _cross(name):
    robot = robots.load(name)
    left, right = _feet(robot)
    m, pose, ctrl = _pinned(robot)
    d = mujoco.MjData(m)
    d.qpos[:] = pose
    d.ctrl[:] = ctrl
    mujoco.mj_forward(m, d)
    act, target = _crossing_actuator(m, d, left, right)
    leg_l, leg_r = _leg_geoms(m, left), _leg_geoms(m, right)
    # kinematically (no contacts), the path to the target puts the left leg into the right one: a crossing motion
    probe = mujoco.MjData(m)
    qadr = m.jnt_qposadr[m.actuator_trnid[act, 0]]
    kinematic = np.inf
    for a in np.linspace(0.0, 1.0, 41):
        probe.qpos[:] = pose
        probe.qpos[qadr] = pose[qadr] + a * (target - pose[qadr])
        mujoco.mj_forward(m, probe)
        kinematic = min(kinematic, _min_distance(m, probe, leg_l, leg_r))
    start = d.ctrl[act]
    worst = np.inf
    for i in range(int(CROSS_S / m.opt.timestep)):
        a = min(1.0, (i + 1) * m.opt.timestep / (0.5 * CROSS_S))
        d.ctrl[act] = start + a * (target - start)
        mujoco.mj_step(m, d)
        worst = min(worst, _min_distance(m, d, leg_l, leg_r))
    return kinematic, worst, m.actuator(act).name


@pytest.mark.parametrize("name", [pytest.param(n, marks=pytest.mark.xfail(reason=NOT_YET[n], strict=False))
                                  if n in NOT_YET else n for n in HUMANOIDS])
def test_a_crossing_leg_cannot_pass_through_the_other_foot(name):
    kinematic, worst, actuator = _cross(name)
    model = robots.load(name).model
    declared = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_TEXT, "no_leg_crossing") >= 0
    if declared:  # the model says why its legs cannot cross: the measurement must agree
        assert kinematic >= 0.0, (f"{name} declares no_leg_crossing, yet driving {actuator} puts one leg "
                                  f"{-kinematic * 1000:.0f} mm into the other")
        return
    assert kinematic < -0.01, (
        f"{name}: driving {actuator} is no crossing motion ({kinematic * 1000:.0f} mm apart at the closest); if its "
        "legs cannot cross, say why in the model (<text name='no_leg_crossing' .../>)")
    assert worst > -MAX_PENETRATION_M, (f"{name}: driving {actuator} across put the legs {-worst * 1000:.0f} mm "
                                        f"into each other")


def test_the_shipped_humanoids_are_all_covered():
    """Every shipped humanoid (two feet, no quadruped legs) is in HUMANOIDS."""
    found = {n for n in robots.available() if robots.load(n).legs is None and len(robots.load(n).foot_geoms) == 2}
    assert found == set(HUMANOIDS), found ^ set(HUMANOIDS)
