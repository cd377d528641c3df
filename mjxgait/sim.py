"""Batched rollouts: n candidates (x trials x variants) simulated in one jitted ``vmap(lax.scan)``.

A *controller* is a pure function ``controller(params, t) -> ctrl`` (params: one candidate's full
parameter vector, t: time in s, ctrl: (nu,) joint-angle targets for the position servos), or, for
a closed-loop controller, ``controller(params, t, obs)`` with ``obs = observe(mjx_data)`` (MJX
backend only). It is
applied once per control period and held over ``robot.substeps`` physics steps (MJX practice,
DESIGN.md §3). A rollout returns a compact :class:`Summary`, never per-step MJX ``Data``.

Two backends produce the same summary:

* ``"mjx"`` — MuJoCo MJX, pure JAX: the rollout is traced into the caller's jit (the optimisation
  loop), vmapped over candidates and sharded over local devices when there are several;
* ``"native"`` — multithreaded native MuJoCo (``mujoco.rollout``) for open-loop controllers: the
  controls are computed in JAX, the physics runs in C++ through a ``jax.pure_callback``. MJX on a
  CPU is about 10x slower than native MuJoCo, so this is the fast path on a CPU.

``backend="auto"`` picks MJX on a GPU/TPU and native MuJoCo on a CPU.

Robot variants are batched by vmapping over MJX model fields (``variants={"body_mass": (n, nbody),
...}``), not by recompiling one model per variant; a ``"ctrl_offset"`` entry (n, nu) adds servo
calibration offsets to the targets.
"""

from __future__ import annotations

import contextlib
import copy
import dataclasses
import functools
import io
import os
from collections.abc import Callable, Mapping

import chex
import jax
import jax.numpy as jnp
import mujoco
import numpy as np

with contextlib.redirect_stdout(io.StringIO()):  # MJX prints a notice when its optional warp backend is absent
    from mujoco import mjx

from mjxgait.robots import Robot

Controller = Callable[[jax.Array, jax.Array], jax.Array]
BACKENDS = ("auto", "mjx", "native")


@chex.dataclass(frozen=True)
class Summary:
    """What a rollout returns, per candidate (leading batch axes added by batching).

    Positions are in m, angles in rad, times in s.
    """

    torso_xyz: jax.Array  # (R, 3) torso position every `record_every` control steps, t = 0 first
    torso_rpy: jax.Array  # (R, 3) roll, pitch, yaw at the same instants
    final_xyz: jax.Array  # (3,) torso position at the end (or at the fall)
    start_yaw: jax.Array  # () heading at t = 0
    fallen: jax.Array  # () bool: torso too low or tilted beyond the threshold at some instant
    fall_time: jax.Array  # () first time fallen, = duration if never
    min_height: jax.Array  # () lowest torso height
    max_tilt: jax.Array  # () largest angle between the torso's up axis and the vertical
    foot_contact: jax.Array  # (n_feet,) fraction of control steps each foot touched the ground
    unstable: jax.Array  # () bool: the simulation produced NaN/Inf (or exploded)
    duration: jax.Array  # () s


def _quat_to_rpy(q):
    w, x, y, z = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    roll = jnp.arctan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    pitch = jnp.arcsin(jnp.clip(2 * (w * y - z * x), -1.0, 1.0))
    yaw = jnp.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
    return jnp.stack([roll, pitch, yaw], axis=-1)


def _tilt(q):
    """Angle between the body z axis and the world z axis for unit quaternions (w, x, y, z)."""
    cos = 1 - 2 * (q[..., 1] ** 2 + q[..., 2] ** 2)
    return jnp.arccos(jnp.clip(cos, -1.0, 1.0))


@dataclasses.dataclass(frozen=True, eq=False)
class Simulator:
    """Batched rollouts of one robot (and terrain) under a controller.

    Args:
      robot: from :func:`mjxgait.robots.load` (or a terrain variant of it, :mod:`mjxgait.terrain`).
      controller: ``controller(params, t) -> (nu,)`` joint targets, pure JAX; with ``observe``
        set, ``controller(params, t, observe(data))`` (closed loop, MJX backend only).
      duration: simulated time per rollout, s.
      record_every: keep the torso trajectory every this many control steps.
      fall_height: fallen when the torso is lower than this fraction of ``robot.stand_height``.
      fall_tilt_deg: fallen when the torso's up axis tilts more than this from the vertical.
      contact_margin: a foot is in contact when its centre is within its radius + this of the floor, m.
      backend: ``"auto"``, ``"mjx"`` or ``"native"``.
      native_threads: threads for the native backend (default: all cores).
      observe: ``observe(data: mjx.Data) -> obs`` for closed-loop controllers, or None.
    """

    robot: Robot
    controller: Controller
    duration: float = 5.0
    record_every: int = 5
    fall_height: float = 0.5
    fall_tilt_deg: float = 60.0
    contact_margin: float = 0.003
    backend: str = "auto"
    native_threads: int | None = None
    observe: Callable | None = None

    def __post_init__(self):
        if self.backend not in BACKENDS:
            raise ValueError(f"unknown backend {self.backend!r}; choose from {BACKENDS}")
        if not self.duration > 0:
            raise ValueError(f"duration must be positive, got {self.duration}")
        if int(self.record_every) < 1:
            raise ValueError(f"record_every must be >= 1, got {self.record_every}")
        m = self.robot.model
        if m.nq < 7 or m.jnt_type[0] != mujoco.mjtJoint.mjJNT_FREE:
            raise ValueError(f"{self.robot.name}: the first joint must be the torso's free joint")
        missing = [g for g in self.robot.foot_geoms if mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SENSOR, f"{g}_pos") < 0]
        if missing:
            raise ValueError(f"{self.robot.name}: no framepos sensor named {missing[0]}_pos for foot {missing[0]!r}")

    # --- static facts ---------------------------------------------------------------------------
    @property
    def steps(self) -> int:
        """Control steps per rollout."""
        return int(round(self.duration / self.robot.control_period))

    @property
    def physics_steps(self) -> int:
        return self.steps * self.robot.substeps

    @property
    def resolved_backend(self) -> str:
        if self.backend != "auto":
            return self.backend
        return "native" if jax.default_backend() == "cpu" and self.observe is None else "mjx"

    @functools.cached_property
    def mjx_model(self) -> mjx.Model:
        with jax.ensure_compile_time_eval():  # may be first asked for inside a trace
            return mjx.put_model(self.robot.model)

    @functools.cached_property
    def _foot_sensor_adr(self) -> np.ndarray:
        m = self.robot.model
        return np.array([m.sensor_adr[m.sensor(f"{g}_pos").id] for g in self.robot.foot_geoms], np.int32)

    @functools.cached_property
    def _foot_radius(self) -> np.ndarray:
        m = self.robot.model
        return np.array([m.geom_size[m.geom(g).id][0] for g in self.robot.foot_geoms], np.float32)

    def times(self) -> jax.Array:
        """(steps,) the instants the controller is called at."""
        return jnp.arange(self.steps, dtype=jnp.float32) * self.robot.control_period

    def controls(self, params: jax.Array, ctrl_offset: jax.Array | None = None) -> jax.Array:
        """(n, steps, nu) servo targets of n candidates (the open-loop control sequence)."""
        ctrl = jax.vmap(lambda p: jax.vmap(lambda t: self.controller(p, t))(self.times()))(params)
        if ctrl_offset is not None:
            ctrl = ctrl + ctrl_offset[:, None, :]
        return ctrl

    # --- the two backends: frames (n, steps + 1, 7 + n_feet + 1): torso qpos, foot z, ctrl finite --
    def _frame(self, qpos, sensordata, ctrl_ok):
        feet_z = sensordata[..., self._foot_sensor_adr + 2]
        return jnp.concatenate([qpos[..., :7], feet_z, ctrl_ok[..., None].astype(qpos.dtype)], axis=-1)

    def _safe_ctrl(self, ctrl):
        """Non-finite targets are replaced by the default pose (and flagged): MuJoCo would
        otherwise reset the state silently."""
        ok = jnp.all(jnp.isfinite(ctrl), axis=-1)
        return jnp.where(ok[..., None], ctrl, jnp.asarray(self.robot.default_pose, ctrl.dtype)), ok

    def _initial_data(self, mx: mjx.Model, qvel0: jax.Array) -> mjx.Data:
        d = mjx.make_data(mx)
        d = d.replace(qpos=jnp.asarray(self.robot.qpos0, d.qpos.dtype), qvel=qvel0.astype(d.qvel.dtype),
                      ctrl=jnp.asarray(self.robot.default_pose, d.ctrl.dtype))
        return mjx.forward(mx, d)

    def _mjx_frames(self, params, ctrl_offset, variants, qvel0):
        base = self.mjx_model
        n = params.shape[0]
        if variants:
            in_axes = jax.tree.map(lambda _: None, base)
            in_axes = in_axes.tree_replace({k: 0 for k in variants})
            models = base.tree_replace(dict(variants))
        else:
            in_axes, models = None, base
        offset = jnp.zeros((n, self.robot.nu)) if ctrl_offset is None else ctrl_offset
        params, offset, qvel0 = _shard_batch(params), _shard_batch(offset), _shard_batch(qvel0)
        substeps, times = self.robot.substeps, self.times()

        def one(mx, p, off, v0):
            d0 = self._initial_data(mx, v0)

            def control_step(d, t):
                target = self.controller(p, t) if self.observe is None else self.controller(p, t, self.observe(d))
                ctrl, ok = self._safe_ctrl(target + off)
                d = d.replace(ctrl=ctrl)
                d = jax.lax.fori_loop(0, substeps, lambda _, dd: mjx.step(mx, dd), d)
                return d, self._frame(d.qpos, d.sensordata, ok)

            _, frames = jax.lax.scan(control_step, d0, times)
            first = self._frame(d0.qpos, d0.sensordata, jnp.ones((), bool))
            return jnp.concatenate([first[None], frames], axis=0)

        return jax.vmap(one, in_axes=(in_axes, 0, 0, 0))(models, params, offset, qvel0)

    def _native_frames(self, params, ctrl_offset, variants, qvel0):
        ctrl, ok = self._safe_ctrl(self.controls(params, ctrl_offset))  # (n, steps, nu) in JAX
        n = params.shape[0]
        out = jax.ShapeDtypeStruct((n, self.steps + 1, 7 + len(self.robot.foot_geoms)), jnp.float32)
        variants = dict(variants or {})
        frames = jax.pure_callback(
            functools.partial(_native_rollout, self, sorted(variants)), out, ctrl, qvel0,
            *[variants[k] for k in sorted(variants)],
            vmap_method="expand_dims",
        )
        ok = jnp.concatenate([jnp.ones(ok.shape[:-1] + (1,), bool), ok], axis=-1)
        return jnp.concatenate([frames, ok[..., None].astype(frames.dtype)], axis=-1)

    # --- public ---------------------------------------------------------------------------------
    def rollout(self, params: jax.Array, *, variants: Mapping[str, jax.Array] | None = None,
                qvel0: jax.Array | None = None, backend: str | None = None) -> Summary:
        """Simulate n candidates. ``params``: (n, P) full parameter vectors.

        ``variants``: optional per-candidate model fields (n, ...) (e.g. ``geom_friction``,
        ``body_mass``, ``actuator_gainprm``) and ``"ctrl_offset"`` (n, nu). ``qvel0``: optional
        (n, nv) initial velocities (a push; default: at rest). Jittable.
        """
        params = jnp.asarray(params, jnp.float32)
        if params.ndim != 2:
            raise ValueError(f"rollout takes params of shape (n, P), got {params.shape}")
        nv = self.robot.model.nv
        if qvel0 is None:
            qvel0 = jnp.zeros((params.shape[0], nv), jnp.float32)
        qvel0 = jnp.asarray(qvel0, jnp.float32)
        if qvel0.shape != (params.shape[0], nv):
            raise ValueError(f"qvel0 must have shape ({params.shape[0]}, {nv}), got {qvel0.shape}")
        variants = dict(variants or {})
        ctrl_offset = variants.pop("ctrl_offset", None)
        for k, v in variants.items():
            if not hasattr(self.mjx_model, k):
                raise ValueError(f"unknown model field {k!r} in variants")
            if v.shape[0] != params.shape[0]:
                raise ValueError(f"variant {k!r} has {v.shape[0]} rows for {params.shape[0]} candidates")
        backend = backend or self.resolved_backend
        if backend == "native" and self.observe is not None:
            raise ValueError("the native backend runs open-loop controllers only; use backend='mjx' with observe")
        if backend == "mjx":
            frames = self._mjx_frames(params, ctrl_offset, variants, qvel0)
        elif backend == "native":
            frames = self._native_frames(params, ctrl_offset, variants, qvel0)
        else:
            raise ValueError(f"unknown backend {backend!r}")
        return jax.vmap(self.summarize)(frames)

    def summarize(self, frames: jax.Array) -> Summary:
        """(steps + 1, 7 + n_feet + 1) frames of one rollout (torso qpos, foot heights, control
        finite flag) -> :class:`Summary` (pure JAX)."""
        dt = self.robot.control_period
        finite = jnp.all(jnp.isfinite(frames), axis=-1) & (frames[:, -1] > 0.5)
        sane = finite & jnp.all(jnp.abs(frames[:, :3]) < 1e3, axis=-1)
        unstable = ~jnp.all(sane)
        frames = jnp.where(sane[:, None], frames, 0.0)
        xyz, quat, feet_z = frames[:, :3], frames[:, 3:7], frames[:, 7:-1]
        quat = quat / jnp.maximum(jnp.linalg.norm(quat, axis=-1, keepdims=True), 1e-9)
        tilt = _tilt(quat)
        low = xyz[:, 2] < self.fall_height * self.robot.stand_height
        fallen_t = low | (tilt > jnp.deg2rad(self.fall_tilt_deg)) | ~sane
        fallen = jnp.any(fallen_t)
        first = jnp.argmax(fallen_t)
        fall_time = jnp.where(fallen, first * dt, self.steps * dt)
        end = jnp.where(fallen, first, self.steps)
        rpy = _quat_to_rpy(quat)
        contact = feet_z[1:] < (self._foot_radius + self.contact_margin)
        return Summary(
            torso_xyz=xyz[:: self.record_every], torso_rpy=rpy[:: self.record_every],
            final_xyz=xyz[end], start_yaw=rpy[0, 2], fallen=fallen, fall_time=fall_time,
            min_height=jnp.min(jnp.where(sane, xyz[:, 2], jnp.inf)), max_tilt=jnp.max(tilt),
            foot_contact=jnp.mean(contact, axis=0), unstable=unstable,
            duration=jnp.asarray(self.steps * dt, jnp.float32),
        )

    def record_qpos(self, params: jax.Array) -> np.ndarray:
        """Full qpos at every control step of one candidate (steps + 1, nq), for rendering.

        Runs native MuJoCo (bit-for-bit the physics of the native backend)."""
        ctrl = np.asarray(self._safe_ctrl(self.controls(jnp.asarray(params, jnp.float32)[None]))[0])[0]
        m = self.robot.model
        d = mujoco.MjData(m)
        d.qpos[:] = self.robot.qpos0
        d.ctrl[:] = self.robot.default_pose
        mujoco.mj_forward(m, d)
        out = [d.qpos.copy()]
        for u in ctrl:
            d.ctrl[:] = u
            mujoco.mj_step(m, d, nstep=self.robot.substeps)
            out.append(d.qpos.copy())
        return np.stack(out)


def _shard_batch(x: jax.Array) -> jax.Array:
    """Constrain the leading (candidate) axis to be split over all local devices, if several."""
    n_dev = jax.local_device_count()
    if n_dev > 1 and x.shape[0] % n_dev == 0:
        mesh = jax.sharding.Mesh(np.array(jax.local_devices()), ("batch",))
        spec = jax.sharding.PartitionSpec("batch", *([None] * (x.ndim - 1)))
        return jax.lax.with_sharding_constraint(x, jax.sharding.NamedSharding(mesh, spec))
    return x


_NATIVE_DATA: dict[int, list] = {}


def _native_rollout(sim: Simulator, variant_names, ctrl, qvel0, *variant_values):
    """Host side of the native backend: ctrl (..., steps, nu), qvel0 (..., nv) -> frames (..., steps + 1, F)."""
    from mujoco import rollout as mj_rollout

    m = sim.robot.model
    # Under vmap (expand_dims) an unbatched argument arrives with size-1 leading axes: broadcast all
    # to the common leading shape (..., n) and flatten it.
    field_ndim = [np.ndim(getattr(m, name)) for name in variant_names]
    values = [np.asarray(v) for v in variant_values]
    ctrl, qvel0 = np.asarray(ctrl, np.float64), np.asarray(qvel0, np.float64)
    lead = np.broadcast_shapes(ctrl.shape[:-2], qvel0.shape[:-1], *[v.shape[: v.ndim - k] for v, k in zip(values, field_ndim)])

    def rows(v, ndim):
        tail = v.shape[v.ndim - ndim:] if ndim else ()
        return np.broadcast_to(v, lead + tail).reshape((-1,) + tail)

    ctrl, qvel0 = rows(ctrl, 2), rows(qvel0, 1)
    values = [rows(v, k) for v, k in zip(values, field_ndim)]
    n = ctrl.shape[0]
    robot = sim.robot
    nthread = sim.native_threads or os.cpu_count() or 1
    key = id(m)
    if key not in _NATIVE_DATA or len(_NATIVE_DATA[key]) != nthread:
        _NATIVE_DATA[key] = [mujoco.MjData(m) for _ in range(nthread)]
    datas = _NATIVE_DATA[key]
    d = datas[0]
    d.qpos[:] = robot.qpos0
    d.qvel[:] = 0
    d.ctrl[:] = robot.default_pose
    mujoco.mj_forward(m, d)
    spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
    state0 = np.empty(mujoco.mj_stateSize(m, spec))
    mujoco.mj_getState(m, d, state0, spec)
    qpos0, sens0 = d.qpos.copy(), d.sensordata.copy()  # the rollout reuses d as thread data
    models = m
    if variant_names:
        models = []
        for i in range(n):
            mi = copy.copy(m)
            for name, vals in zip(variant_names, values):
                getattr(mi, name)[...] = vals[i]
            models.append(mi)
    initial = np.repeat(state0[None], n, axis=0)
    initial[:, 1 + m.nq : 1 + m.nq + m.nv] = qvel0  # state = time, qpos, qvel, ...
    controls = np.repeat(ctrl, robot.substeps, axis=1)
    # the warm start is given explicitly: otherwise each thread's last rollout would leak into the next
    state, sensordata = mj_rollout.rollout(models, datas, initial, controls, persistent_pool=True,
                                           initial_warmstart=d.qacc_warmstart.copy()[None])
    idx = np.arange(robot.substeps - 1, state.shape[1], robot.substeps)
    qpos = state[:, idx, 1 : 1 + m.nq]
    qpos = np.concatenate([np.broadcast_to(qpos0, (n, 1, m.nq)), qpos], axis=1)
    sens = np.concatenate([np.broadcast_to(sens0, (n, 1, m.nsensordata)), sensordata[:, idx]], axis=1)
    feet_z = sens[..., sim._foot_sensor_adr + 2]
    frames = np.concatenate([qpos[..., :7], feet_z], axis=-1).astype(np.float32)
    return frames.reshape(lead + frames.shape[1:])
