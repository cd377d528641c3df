"""Recorded signals by name: the :class:`Layout` of a rollout's frames.

A rollout records one frame per control step (and one at t = 0): a flat float vector gathered from
the state ``qpos``, MuJoCo's ``sensordata`` and a control-finite flag. Which columns a frame holds
and where is the :class:`Layout`, built from the model's names; code reads a signal with
``layout.get(frames, "torso_pos")``, never by column position (as MuJoCo Playground reads sensors
with ``get_sensor_data(model, data, name)``). Both backends record frames of the same layout with
the same gather (:meth:`Layout.gather`), so they can only differ in the physics.

Channels:

* ``"torso_pos"`` (3,) torso position in the world, m (free-joint qpos);
* ``"torso_quat"`` (4,) torso orientation (w, x, y, z);
* ``"foot_contact"`` (n_feet,) number of active contacts (distance < 0) of each foot geom, from
  MuJoCo ``contact`` sensors ``{foot}_contact`` (``data="found"``); > 0 means the foot touches
  something (floor, rods, ...);
* ``"ctrl_ok"`` (1,) 1 where the control step's command was finite, else 0;
* ``"qpos"`` (nq,) the whole configuration, only when asked (rendering);
* any MuJoCo sensor by its name, its ``sensor_dim`` columns; :func:`with_gait_sensors` adds the
  sensors the standard gait measures read (:func:`mjxgait.sim.measures.gait_measure`): per foot geom
  ``{foot}_gait_pos`` (``framepos``, its centre in the world, m), per actuator ``{actuator}_gait_frc``
  (``actuatorfrc``, N or N m) and ``{actuator}_gait_vel`` (``actuatorvel``, m/s or rad/s). Sensors
  do not act on the physics, and both backends record them as any other.

Sensor values follow MuJoCo's timing: a frame after a control step holds the state at its end
and the sensors computed in the last physics step's forward pass (one physics step earlier).
"""

from __future__ import annotations

import dataclasses
import functools
from collections.abc import Mapping, Sequence

import jax
import jax.numpy as jnp
import mujoco
import numpy as np

from mjxgait.robots import Robot

BUILTIN = ("torso_pos", "torso_quat", "foot_contact", "ctrl_ok", "qpos")


def contact_sensor_name(foot_geom: str) -> str:
    """Name of the ``contact`` sensor that reports ``foot_geom``'s contacts."""
    return f"{foot_geom}_contact"


def foot_pos_sensor_name(foot_geom: str) -> str:
    """Name of the ``framepos`` sensor :func:`with_gait_sensors` adds on ``foot_geom``."""
    return f"{foot_geom}_gait_pos"


def actuator_force_sensor_name(actuator: str) -> str:
    """Name of the ``actuatorfrc`` sensor :func:`with_gait_sensors` adds on ``actuator``."""
    return f"{actuator}_gait_frc"


def actuator_velocity_sensor_name(actuator: str) -> str:
    """Name of the ``actuatorvel`` sensor :func:`with_gait_sensors` adds on ``actuator``."""
    return f"{actuator}_gait_vel"


def _add_gait_sensors(foot_geoms: tuple[str, ...], spec: mujoco.MjSpec) -> None:
    for g in foot_geoms:
        spec.add_sensor(name=foot_pos_sensor_name(g), type=mujoco.mjtSensor.mjSENS_FRAMEPOS,
                        objtype=mujoco.mjtObj.mjOBJ_GEOM, objname=g)
    for i, a in enumerate(spec.actuators):
        if not a.name:
            a.name = f"actuator{i}"
        for name, kind in ((actuator_force_sensor_name(a.name), mujoco.mjtSensor.mjSENS_ACTUATORFRC),
                           (actuator_velocity_sensor_name(a.name), mujoco.mjtSensor.mjSENS_ACTUATORVEL)):
            spec.add_sensor(name=name, type=kind, objtype=mujoco.mjtObj.mjOBJ_ACTUATOR, objname=a.name)


def has_gait_sensors(robot: Robot) -> bool:
    """Whether ``robot`` has every sensor :func:`gait_channels` names."""
    m = robot.model
    return all(mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SENSOR, n) >= 0 for n in gait_channels(robot))


def with_gait_sensors(robot: Robot) -> Robot:
    """``robot`` with the sensors of the standard gait measures (the module docstring lists them), as
    the edit ``gaitsensors`` (a new compiled model; the physics is the same). ``robot`` itself if
    it has them; ValueError if it cannot be rebuilt (its model was swapped in memory)."""
    from mjxgait import robots

    if has_gait_sensors(robot):
        return robot
    return robots.with_edits(robot, robots.Edit("gaitsensors", functools.partial(_add_gait_sensors,
                                                                                 tuple(robot.foot_geoms))))


def gait_channels(robot: Robot) -> tuple[str, ...]:
    """The sensor names of :func:`with_gait_sensors`: foot positions (foot order), then each
    actuator's force and velocity (actuator order)."""
    m = robot.model
    acts = [mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_ACTUATOR, i) or f"actuator{i}" for i in range(m.nu)]
    return (tuple(foot_pos_sensor_name(g) for g in robot.foot_geoms)
            + tuple(actuator_force_sensor_name(a) for a in acts)
            + tuple(actuator_velocity_sensor_name(a) for a in acts))


def _sensor_columns(model: mujoco.MjModel, name: str) -> np.ndarray:
    sid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SENSOR, name)
    if sid < 0:
        raise ValueError(f"no channel or sensor named {name!r} (channels: {BUILTIN})")
    adr, dim = int(model.sensor_adr[sid]), int(model.sensor_dim[sid])
    return model.nq + np.arange(adr, adr + dim)


def foot_contact_sensor_check(robot: Robot) -> None:
    """Raise a ValueError naming the first foot geom without a proper ``{foot}_contact`` sensor."""
    m = robot.model
    for g in robot.foot_geoms:
        sid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SENSOR, contact_sensor_name(g))
        gid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, g)
        ok = (sid >= 0 and m.sensor_type[sid] == mujoco.mjtSensor.mjSENS_CONTACT
              and m.sensor_objtype[sid] == mujoco.mjtObj.mjOBJ_GEOM and m.sensor_objid[sid] == gid
              and m.sensor_refid[sid] < 0 and m.sensor_intprm[sid, 0] == 1)  # data="found" only
        if not ok:
            raise ValueError(
                f"{robot.name}: foot {g!r} needs the sensor <contact name=\"{contact_sensor_name(g)}\" "
                f"geom1=\"{g}\" num=\"1\" data=\"found\"/> (foot contact is read from MuJoCo's contacts)")


@dataclasses.dataclass(frozen=True, eq=False)
class Layout:
    """Where each named channel sits in a frame.

    Attributes:
      names: channel names, in frame order.
      slices: name -> (start, stop) columns of the frame.
      columns: (width,) int index of each frame column into ``[qpos (nq), sensordata (nsensordata),
        ctrl_ok (1)]`` of one instant.
    """

    names: tuple[str, ...]
    slices: Mapping[str, tuple[int, int]]
    columns: np.ndarray

    @classmethod
    def build(cls, robot: Robot, channels: Sequence[str] = (), *, qpos: bool = False) -> Layout:
        """The layout of ``torso_pos, torso_quat, foot_contact, ctrl_ok``, then ``qpos`` if asked,
        then the extra ``channels`` (built-in names or sensor names), each once."""
        m = robot.model
        nq, ok_col = m.nq, m.nq + m.nsensordata
        qadr = int(m.jnt_qposadr[m.body_jntadr[m.body(robot.torso_body).id]])
        foot = [int(c) for g in robot.foot_geoms for c in _sensor_columns(m, contact_sensor_name(g))]
        source = {
            "torso_pos": np.arange(qadr, qadr + 3),
            "torso_quat": np.arange(qadr + 3, qadr + 7),
            "foot_contact": np.asarray(foot, np.int64),
            "ctrl_ok": np.array([ok_col]),
            "qpos": np.arange(nq),
        }
        wanted = ["torso_pos", "torso_quat", "foot_contact", "ctrl_ok"] + (["qpos"] if qpos else [])
        wanted += [c for c in channels if c not in wanted]
        names, slices, cols, start = [], {}, [], 0
        for name in dict.fromkeys(wanted):
            c = source[name] if name in source else _sensor_columns(m, name)
            names.append(name)
            slices[name] = (start, start + len(c))
            cols.append(np.asarray(c, np.int64))
            start += len(c)
        columns = np.concatenate(cols)
        columns.setflags(write=False)
        return cls(tuple(names), dict(slices), columns)

    @property
    def width(self) -> int:
        """Columns per frame."""
        return int(self.columns.size)

    @property
    def ctrl_ok_column(self) -> int:
        return self.slices["ctrl_ok"][0]

    def get(self, frames, name: str):
        """The ``name`` channel of frames (..., width) -> (..., size); numpy or JAX."""
        if name not in self.slices:
            raise KeyError(f"channel {name!r} not recorded; recorded: {self.names}")
        a, b = self.slices[name]
        return frames[..., a:b]

    def view(self, frames, names: Sequence[str] | None = None) -> dict:
        """name -> channel of ``frames`` (..., width) for ``names`` (default: all)."""
        return {n: self.get(frames, n) for n in (self.names if names is None else names)}

    def gather(self, qpos, sensordata, ctrl_ok):
        """Frames (..., width) from qpos (..., nq), sensordata (..., nsensordata) and ctrl_ok (...)
        (bool or float). Works on numpy and JAX arrays alike (the same gather on both backends)."""
        xp = np if all(isinstance(a, np.ndarray | np.generic | bool | float) for a in (qpos, sensordata, ctrl_ok)) else jnp
        qpos = xp.asarray(qpos)
        ok = xp.broadcast_to(xp.asarray(ctrl_ok, qpos.dtype), qpos.shape[:-1])[..., None]
        raw = xp.concatenate([qpos, xp.asarray(sensordata, qpos.dtype), ok], axis=-1)
        return raw[..., self.columns]

    def set_ctrl_ok(self, frames: jax.Array, ctrl_ok: jax.Array) -> jax.Array:
        """Frames with the ``ctrl_ok`` channel replaced by ``ctrl_ok`` (...,) (JAX)."""
        return frames.at[..., self.ctrl_ok_column].set(ctrl_ok.astype(frames.dtype))
