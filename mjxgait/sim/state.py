"""The initial state of every rollout, for both backends: the ``home`` keyframe configuration,
the given initial velocities, the servo targets at the default pose, then a forward pass."""

from __future__ import annotations

import contextlib
import io

import jax.numpy as jnp
import mujoco
import numpy as np

with contextlib.redirect_stdout(io.StringIO()):  # MJX prints a notice when its optional warp backend is absent
    from mujoco import mjx

from mjxgait.robots import Robot


def initial_state(robot: Robot, model, qvel0, data: mujoco.MjData | None = None, naconmax: int | None = None):
    """The state at t = 0.

    Args:
      robot: gives ``qpos0`` (nq,) and ``default_pose`` (nu,).
      model: an ``mjx.Model`` (returns a new ``mjx.Data``, JAX) or a ``mujoco.MjModel`` (fills and
        returns ``data``, native).
      qvel0: (nv,) initial velocities.
      data: the ``mujoco.MjData`` to fill for a native model.
      naconmax: MuJoCo Warp only: contacts allocated across *all* worlds of the batched call (the
        contact buffer is shared by every vmapped rollout; MJX's default holds one world's).
    """
    if isinstance(model, mujoco.MjModel):
        mujoco.mj_resetData(model, data)
        data.qpos[:] = robot.qpos0
        data.qvel[:] = np.asarray(qvel0, np.float64)
        data.ctrl[:] = robot.default_pose
        mujoco.mj_forward(model, data)
        return data
    impl = getattr(model, "impl", None)
    warp = impl is not None and str(getattr(impl, "value", impl)).lower() == "warp"
    # MuJoCo Warp's data is made from the MjModel (MJX 3.17); MJX's from the (possibly varied) mjx.Model
    d = mjx.make_data(robot.model, impl="warp", naconmax=naconmax) if warp else mjx.make_data(model)
    d = d.replace(qpos=jnp.asarray(robot.qpos0, d.qpos.dtype), qvel=jnp.asarray(qvel0, d.qvel.dtype),
                  ctrl=jnp.asarray(robot.default_pose, d.ctrl.dtype))
    return mjx.forward(model, d)
