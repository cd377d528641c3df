"""The servo model of models/*.xml: a DC-motor torque-speed line (models/README.md, "Servo model").

torque = clip(kp (target - q), +-tau_stall) - (tau_stall / w_noload) qdot: driven against a
large target error a joint accelerates to the no-load speed tau_stall / damping, and the actuator
force saturates at the stall torque. Native MuJoCo, the torso pinned (huge mass), no gravity, no
contacts, so that only the servo and the limb's inertia act.
"""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from mjxgait import robots

pytestmark = pytest.mark.slow  # the whole file is `make test-all` only


# Published no-load speeds (Sony's recommended maximum joint speeds, via Tekkotsu's ERS7Info.h /
# ERS210Info.h) and our stall-torque estimates; models/README.md gives the sources.
SERVO = {
    "aibo_ers7": dict(tau=0.9, w={"rotator": 4.87, "abductor": 5.28, "knee": 5.28}),
    "sony_ers110": dict(tau=0.9, w={"rotator": 2.81, "abductor": 2.50, "knee": 2.84}),
    "sony_openr": dict(tau=0.8, w={"rotator": 2.81, "abductor": 2.50, "knee": 2.84}),
}


def _pinned(name):
    m = robots.load(name).model.__copy__()
    torso = m.body("torso").id
    m.body_mass[torso] = 1e6
    m.body_inertia[torso] *= 1e6
    m.opt.gravity[:] = 0.0
    m.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_CONTACT
    return m


@pytest.mark.parametrize("name", sorted(SERVO))
@pytest.mark.parametrize("joint", ["rotator", "abductor", "knee"])
def test_no_load_speed_and_stall_torque(name, joint):
    m = _pinned(name)
    d = mujoco.MjData(m)
    r = robots.load(name)
    d.qpos[:] = r.qpos0
    d.ctrl[:] = r.default_pose
    act = m.actuator(f"rf_{joint}").id
    jid = m.joint(f"rf_{joint}").id
    lo, hi = m.jnt_range[jid]
    d.qpos[m.jnt_qposadr[jid]] = lo + 0.02
    d.ctrl[act] = hi  # a large target error: the servo runs flat out
    mujoco.mj_forward(m, d)
    dof = m.jnt_dofadr[jid]
    speeds, forces = [], []
    while d.qpos[m.jnt_qposadr[jid]] < lo + 0.6 * (hi - lo):
        mujoco.mj_step(m, d)
        speeds.append(d.qvel[dof])
        forces.append(d.actuator_force[act])
    expected = SERVO[name]["w"][joint]
    tau = SERVO[name]["tau"]
    assert m.actuator_forcerange[act, 1] == pytest.approx(tau)
    assert m.dof_damping[dof] == pytest.approx(tau / expected, rel=0.01)
    assert speeds[-1] == pytest.approx(expected, rel=0.10)  # no-load speed tau / damping
    assert max(speeds) < 1.1 * expected
    np.testing.assert_allclose(forces[5:], tau, rtol=1e-6)  # saturated at the stall torque
