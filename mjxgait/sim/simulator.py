"""Batched rollouts: n candidates (x trials x variants) simulated in one jitted ``vmap(lax.scan)``.

A *controller* is a pure function ``controller(params, t) -> ctrl | Command`` (params: one
candidate's full parameter vector (P,), t: time in s; ctrl: (nu,) joint-angle targets of the
position servos, or a :class:`~mjxgait.sim.commands.Command` that also switches equality
constraints or sets servo gains), or, closed loop, ``controller(params, t, obs)`` with
``obs = observe(mjx_data)`` (MJX backend only). It is applied once per control period and held
over ``robot.substeps`` physics steps. A rollout returns a compact :class:`Summary`, read by
channel name from the recorded frames (:mod:`mjxgait.sim.channels`), never per-step MJX ``Data``.

Two backends produce frames of the same layout, from the same initial state
(:func:`mjxgait.sim.state.initial_state`):

* ``"mjx"`` (:mod:`mjxgait.sim.mjx_backend`) — MuJoCo MJX, pure JAX, traced into the caller's jit;
* ``"native"`` (:mod:`mjxgait.sim.native_backend`) — multithreaded native MuJoCo through a
  ``jax.pure_callback``, for open-loop controllers (servo gain commands become controls of a
  rebuilt model, :func:`mjxgait.sim.native_backend.gain_model`).

``backend="auto"`` (:meth:`Simulator.resolve_backend`) picks native MuJoCo on a CPU and MuJoCo Warp
(``"warp"``) on one GPU, and MJX-JAX (``"mjx"``) wherever the rollout needs what the chosen one cannot
do: a closed-loop ``observe`` (both), servo gains commanded during the rollout (MuJoCo Warp:
``Command.gain``, found with ``jax.eval_shape`` on the controller), model-field variants (MuJoCo Warp),
warp-lang not installed, several devices or a TPU (MuJoCo Warp is not sharded). MuJoCo Warp's CUDA
kernels compile on first use into its kernel cache: ``$MJXGAIT_WARP_CACHE`` when set
(:func:`warp_cache_dir`), else warp's own (``$WARP_CACHE_PATH``, else under the user's cache folder).

Robot variants are batched by vmapping over MJX model fields (``variants={"body_mass": (n, nbody),
...}``), not by recompiling one model per variant; a ``"ctrl_offset"`` entry (n, nu) adds servo
calibration offsets to the targets.

Sharding (the one policy of :mod:`mjxgait.devices`): inside a trace (the optimisation loop shards
its seed axis itself) a rollout adds no sharding constraint; called directly with concrete arrays
it pads the candidate axis to a multiple of the device count, shards it, runs one jitted rollout
and cuts the padding off. The native backend runs on the host and is not sharded.
"""

from __future__ import annotations

import dataclasses
import functools
from collections.abc import Callable, Mapping, Sequence

import chex
import jax
import jax.numpy as jnp
import mujoco
import numpy as np

from mjxgait import devices
from mjxgait.robots import Robot
from mjxgait.sim import channels as channels_lib
from mjxgait.sim import commands as commands_lib
from mjxgait.sim import mjx_backend, native_backend
from mjxgait.sim.channels import Layout
from mjxgait.sim.commands import Command
from mjxgait.sim.measures import Measure
from mjxgait.sim.state import mjx

Controller = Callable[..., jax.Array | Command]
BACKENDS = ("auto", "mjx", "warp", "native")
_PROBE_PARAMS = 1024  # parameter-vector length used to probe a controller's output when P is unknown


@chex.dataclass(frozen=True)
class Summary:
    """What a rollout returns, per candidate (leading batch axes added by batching).

    Positions are in m, angles in rad, times in s; R = steps // record_every + 1.
    """

    torso_xyz: jax.Array  # (R, 3) torso position every `record_every` control steps, t = 0 first
    torso_rpy: jax.Array  # (R, 3) roll, pitch, yaw at the same instants
    final_xyz: jax.Array  # (3,) torso position at the end (or at the fall)
    start_yaw: jax.Array  # () heading at t = 0
    fallen: jax.Array  # () bool: torso too low or tilted beyond the threshold at some instant
    fall_time: jax.Array  # () first time fallen, = duration if never
    min_height: jax.Array  # () lowest torso height
    max_tilt: jax.Array  # () largest angle between the torso's up axis and the vertical, rad (max_tilt_deg: degrees)
    foot_contact: jax.Array  # (n_feet,) fraction of control steps each foot touched something
    unstable: jax.Array  # () bool: the simulation produced NaN/Inf (or exploded)
    duration: jax.Array  # () s
    measures: dict  # name -> array: the Simulator's measures (Measure.reduce outputs)

    @property
    def max_tilt_deg(self) -> jax.Array:
        """``max_tilt`` in degrees, the unit of the fall rule (``Simulator.fall_tilt_deg``), the docs
        and every result folder (``max_tilt`` itself stays in rad, as every angle of a Summary)."""
        return jnp.rad2deg(self.max_tilt)


def quat_to_rpy(q: jax.Array) -> jax.Array:
    """(..., 4) unit quaternions (w, x, y, z) -> (..., 3) roll, pitch, yaw."""
    w, x, y, z = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    roll = jnp.arctan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    pitch = jnp.arcsin(jnp.clip(2 * (w * y - z * x), -1.0, 1.0))
    yaw = jnp.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
    return jnp.stack([roll, pitch, yaw], axis=-1)


def tilt(q: jax.Array) -> jax.Array:
    """(..., 4) unit quaternions -> (...) angle between the body z axis and the world z axis."""
    cos = 1 - 2 * (q[..., 1] ** 2 + q[..., 2] ** 2)
    return jnp.arccos(jnp.clip(cos, -1.0, 1.0))


WARP_CACHE_ENV = "MJXGAIT_WARP_CACHE"


@functools.cache
def warp_available() -> bool:
    """warp-lang imports (the ``warp`` extra): ``backend="auto"`` may pick MuJoCo Warp."""
    import importlib.util

    return importlib.util.find_spec("warp") is not None


def warp_cache_dir() -> str | None:
    """The folder MuJoCo Warp's compiled CUDA kernels are cached in: ``$MJXGAIT_WARP_CACHE`` when set
    (None: warp's own default, ``$WARP_CACHE_PATH`` or under the user's cache folder)."""
    import os

    path = os.environ.get(WARP_CACHE_ENV)
    return os.path.abspath(os.path.expanduser(path)) if path else None


def configure_warp_cache(warp) -> None:
    """Point warp's kernel cache at :func:`warp_cache_dir` (a no-op when unset), before or after
    ``warp.init()``."""
    path = warp_cache_dir()
    if path is None:
        return
    warp.config.kernel_cache_dir = path
    from warp._src import build  # warp 1.18: the cache is resolved at init; re-resolve it if already started

    if getattr(build, "_resolved_kernel_cache_dir", None) is not None:
        build.init_kernel_cache(path)


def _is_tracer(tree) -> bool:
    return any(isinstance(a, jax.core.Tracer) for a in jax.tree.leaves(tree))


@dataclasses.dataclass(frozen=True, eq=False)
class Simulator:
    """Batched rollouts of one robot (and terrain) under a controller.

    Args:
      robot: from :func:`mjxgait.robots.load` (or a terrain variant of it, :mod:`mjxgait.terrain`),
        or a robot name.
        Each foot geom ``g`` needs a MuJoCo sensor ``<contact name="{g}_contact" geom1="{g}"
        num="1" data="found"/>``: foot contact is read from MuJoCo's contacts.
      controller: ``controller(params (P,), t) -> (nu,) targets | Command``, pure JAX; with
        ``observe`` set, ``controller(params, t, observe(data))`` (closed loop, MJX backend only).
      duration: simulated time per rollout, s.
      record_every: keep the torso trajectory every this many control steps.
      fall_height: fallen when the torso is lower than this fraction of ``robot.stand_height``.
      fall_tilt_deg: fallen when the torso's up axis tilts more than this from the vertical.
      backend: ``"auto"``, ``"mjx"`` (MJX's JAX implementation), ``"warp"`` (MuJoCo Warp through
        MJX, ``mjx.put_model(m, impl="warp")``; needs the ``warp`` extra) or ``"native"``.
      native_threads: threads for the native backend (default: all cores).
      observe: ``observe(data: mjx.Data) -> obs`` for closed-loop controllers, or None.
      measures: extra per-problem :class:`~mjxgait.sim.measures.Measure` s, in ``Summary.measures``.
      warp_worlds: MuJoCo Warp only: the factor by which a user's own outer ``vmap`` s multiply a
        rollout's candidates. MuJoCo Warp shares one contact buffer among all worlds of a batched
        call, sized as one world's capacity x candidates x ``warp_worlds`` x the run count of an
        enclosing :func:`mjxgait.run_seeds` / ``run_sweep`` (the size of its vmap over runs, the
        named axis :data:`mjxgait.devices.RUNS_AXIS`). A rollout whose contacts or constraints overflowed
        MuJoCo Warp's buffers is flagged ``unstable`` (invalid), never scored.
      max_batch: the most rollouts the MJX backend simulates at once; a larger batch runs as
        sequential chunks of this size (``lax.map``) with the same result, so population x trials x
        variants beyond device memory still runs (None: all at once).
      n_params: P, the full parameter-vector length the controller takes (optional): a rollout of
        vectors of another length is refused (a search vector passed without ``space.expand``
        would otherwise be read at clamped indices); also used to probe the controller's output.
      early_stop: freeze a fallen rollout's record at its fall (:meth:`freeze_at_fall`; the fall
        rule is this simulator's: ``fall_height``, ``fall_tilt_deg``, or a blown-up state); the
        native backend stops simulating it, MJX stops its compiled loop once the whole batch has
        fallen (chunks of :data:`mjxgait.sim.native_backend.EARLY_STOP_CHUNK_S` on both; STUDY_RULES
        rules 7, 9, 11). The
        record up to the fall is bit for bit the full rollout's, so every :class:`Summary` field that
        reads only up to the fall (``fallen``, ``fall_time``, ``final_xyz``, ``start_yaw``,
        ``duration``, the samples of ``torso_xyz`` / ``torso_rpy`` up to the fall) is unchanged,
        and so is a never-fallen rollout's whole record. Fields that read past the fall
        (``min_height``, ``max_tilt``, ``foot_contact``, the samples after the fall, ``measures``
        and ``unstable``: a walk that blows up only after its fall is no longer unstable) read the
        frozen record. Off by default: turn it on where the fitness reads nothing past the fall,
        never where a measure runs past it (a thrown ball still in flight).
    """

    robot: Robot
    controller: Controller
    duration: float = 5.0
    record_every: int = 5
    fall_height: float = 0.5
    fall_tilt_deg: float = 60.0
    backend: str = "auto"
    warp_worlds: int = 1
    native_threads: int | None = None
    observe: Callable | None = None
    measures: Sequence[Measure] = ()
    n_params: int | None = None
    max_batch: int | None = None
    early_stop: bool = False

    def __post_init__(self):
        if isinstance(self.robot, str):  # a robot name: load it
            from mjxgait import robots

            object.__setattr__(self, "robot", robots.load(self.robot))
        if not isinstance(self.robot, Robot):
            raise TypeError(f"Simulator.robot must be a Robot (mjxgait.robots.load(name)) or a robot name, "
                            f"got {type(self.robot).__name__}")
        if not callable(self.controller):
            raise TypeError("Simulator.controller must be callable as controller(params, t)")
        if self.backend not in BACKENDS:
            raise ValueError(f"unknown backend {self.backend!r}; choose from {BACKENDS}")
        if not self.duration > 0:
            raise ValueError(f"duration must be positive, got {self.duration}")
        if self.steps < 1:
            raise ValueError(f"duration {self.duration} s is shorter than one control period "
                             f"({self.robot.control_period} s of {self.robot.name})")
        if self.max_batch is not None and (isinstance(self.max_batch, bool) or int(self.max_batch) != self.max_batch
                                           or self.max_batch < 1):
            raise ValueError(f"max_batch must be a positive integer or None, got {self.max_batch!r}")
        if not isinstance(self.early_stop, bool | np.bool_):
            raise TypeError(f"early_stop must be a bool, got {self.early_stop!r}")
        if int(self.record_every) < 1:
            raise ValueError(f"record_every must be >= 1, got {self.record_every}")
        m = self.robot.model
        if m.nq < 7 or m.jnt_type[0] != mujoco.mjtJoint.mjJNT_FREE:
            raise ValueError(f"{self.robot.name}: the first joint must be the torso's free joint")
        channels_lib.foot_contact_sensor_check(self.robot)
        object.__setattr__(self, "measures", tuple(self.measures))
        names = [ms.name for ms in self.measures]
        if len(set(names)) != len(names):
            raise ValueError(f"measure names must be unique, got {names}")
        self.layout  # noqa: B018  (unknown channel names fail here, not inside a trace)

    # --- static facts ---------------------------------------------------------------------------
    @property
    def steps(self) -> int:
        """Control steps per rollout."""
        return int(round(self.duration / self.robot.control_period))

    @property
    def physics_steps(self) -> int:
        return self.steps * self.robot.substeps

    @functools.cached_property
    def layout(self) -> Layout:
        """The frame layout of :meth:`rollout` (built-in channels plus those the measures need)."""
        return Layout.build(self.robot, [c for ms in self.measures for c in ms.channels])

    @functools.cached_property
    def _qpos_layout(self) -> Layout:
        return Layout.build(self.robot, [c for ms in self.measures for c in ms.channels], qpos=True)

    def command_shape(self, n_params: int | None = None) -> Command:
        """The controller's output for one step as a :class:`Command` of ``jax.ShapeDtypeStruct``
        (``jax.eval_shape``; the parameter-vector length is ``n_params``, else a probe)."""
        p = jax.ShapeDtypeStruct((n_params or self.n_params or _PROBE_PARAMS,), jnp.float32)
        t = jax.ShapeDtypeStruct((), jnp.float32)
        if self.observe is not None:
            return Command(ctrl=jax.ShapeDtypeStruct((self.robot.nu,), jnp.float32))
        return commands_lib.as_command(jax.eval_shape(self.controller, p, t))

    def resolve_backend(self, n_params: int | None = None, variants: Mapping | None = None) -> str:
        """The backend a rollout of parameter vectors of length ``n_params`` (with these
        ``variants``) runs on: the Simulator's, or for ``"auto"`` (the module docstring) native
        MuJoCo on a CPU, MuJoCo Warp on one GPU, MJX-JAX where the rollout needs it."""
        if self.backend != "auto":
            return self.backend
        if self.observe is not None:
            return "mjx"
        try:
            gains = self.command_shape(n_params).gain is not None
        except Exception:  # noqa: BLE001  (a controller that cannot take the probe length)
            gains = False
        platform = jax.default_backend()
        if platform == "cpu":
            return "native"
        model_variants = set(variants or ()) - {"ctrl_offset"}
        if gains or model_variants or platform != "gpu" or devices.count() > 1 or not warp_available():
            return "mjx"
        return "warp"

    @property
    def resolved_backend(self) -> str:
        """:meth:`resolve_backend` for ``n_params`` (or a probe length)."""
        return self.resolve_backend()

    @functools.cached_property
    def mjx_model(self) -> mjx.Model:
        with jax.ensure_compile_time_eval():  # may be first asked for inside a trace
            return mjx.put_model(self.robot.model)

    @functools.cached_property
    def warp_model(self) -> mjx.Model:
        """The model for the ``"warp"`` backend (MuJoCo Warp kernels behind MJX's API)."""
        try:
            import warp
        except ImportError:
            raise ImportError("backend='warp' needs warp-lang: pip install 'mjxgait[warp]'") from None
        warp.config.quiet = True  # no per-kernel load messages
        configure_warp_cache(warp)
        with jax.ensure_compile_time_eval():
            mw = mjx.put_model(self.robot.model, impl="warp")
        # an iteration-limited solver step is this model's normal case (few Newton iterations by
        # design, see mjxgait.robots.FIDELITIES): no printed warning for it; every other overflow
        # (contacts above the buffer, constraints above njmax) still prints
        from mujoco.mjx.third_party.mujoco_warp._src.types import OverflowType

        quiet = int(mw.opt._impl.warn_overflow) & ~int(OverflowType.ITERATIONS)
        return mw.replace(opt=mw.opt.replace(_impl=mw.opt._impl.replace(warn_overflow=quiet)))

    @functools.cached_property
    def warp_contacts_per_world(self) -> int:
        """MJX's default contact capacity of one world of this model (MuJoCo Warp)."""
        return int(mjx.make_data(self.robot.model, impl="warp")._impl.naconmax)

    def times(self) -> jax.Array:
        """(steps,) the instants the controller is called at, s."""
        return jnp.arange(self.steps, dtype=jnp.float32) * self.robot.control_period

    def commands(self, params: jax.Array, ctrl_offset: jax.Array | None = None) -> Command:
        """The open-loop commands of n candidates: a :class:`Command` with ctrl (n, steps, nu)
        (plus ``ctrl_offset`` (n, nu)), eq_active (n, steps, neq) and gain (n, steps, nu) or None."""
        cmd = jax.vmap(lambda p: jax.vmap(lambda t: commands_lib.as_command(self.controller(p, t)))(self.times()))(params)
        if ctrl_offset is not None:
            cmd = cmd.replace(ctrl=cmd.ctrl + ctrl_offset[:, None, :])
        return cmd

    def controls(self, params: jax.Array, ctrl_offset: jax.Array | None = None) -> jax.Array:
        """(n, steps, nu) servo targets of n candidates (the open-loop control sequence)."""
        return self.commands(params, ctrl_offset).ctrl

    # --- the physics path -----------------------------------------------------------------------
    def _check(self, params, variants, qvel0):
        params = jnp.asarray(params, jnp.float32)
        if params.ndim != 2:
            raise ValueError(f"rollout takes params of shape (n, P), got {params.shape}")
        if self.n_params is not None and params.shape[1] != self.n_params:
            raise ValueError(f"rollout takes full parameter vectors of length {self.n_params}, got "
                             f"{params.shape[1]} (search vectors? pass space.expand(x))")
        if self.observe is None:
            out = self.command_shape(params.shape[1])
            for field, want in (("ctrl", (self.robot.nu,)),):
                got = tuple(getattr(out, field).shape)
                if got != want:
                    raise ValueError(f"the controller returns {field} of shape {got}; {self.robot.name} "
                                     f"needs {want} (one target per actuator)")
        n, nv = params.shape[0], self.robot.model.nv
        qvel0 = jnp.zeros((n, nv), jnp.float32) if qvel0 is None else jnp.asarray(qvel0, jnp.float32)
        if qvel0.shape != (n, nv):
            raise ValueError(f"qvel0 must have shape ({n}, {nv}), got {qvel0.shape}")
        variants = dict(variants or {})
        if self.backend == "warp" and set(variants) - {"ctrl_offset"}:
            raise ValueError(f"the warp backend cannot vary model fields per rollout ({sorted(set(variants) - {'ctrl_offset'})}): "
                             "MJX 3.17 compiles the Warp model from its values once; use backend='mjx' or 'native'")
        for k, v in variants.items():
            if k != "ctrl_offset" and not hasattr(self.mjx_model, k):
                raise ValueError(f"unknown model field {k!r} in variants")
            if v.shape[0] != n:
                raise ValueError(f"variant {k!r} has {v.shape[0]} rows for {n} candidates")
        return params, variants, qvel0

    def _frames(self, params, variants, qvel0, backend: str, layout: Layout) -> jax.Array:
        """Frames (n, steps + 1, layout.width) on ``backend`` (traceable)."""
        variants = dict(variants)
        offset = variants.pop("ctrl_offset", None)
        if backend in ("mjx", "warp"):
            off = jnp.zeros((params.shape[0], self.robot.nu)) if offset is None else offset
            fr = mjx_backend.frames(self, params, off, variants, qvel0, layout, impl="jax" if backend == "mjx" else "warp")
        elif backend == "native":
            fr = native_backend.frames(self, params, offset, variants, qvel0, layout)
        else:
            raise ValueError(f"unknown backend {backend!r}; choose from {BACKENDS}")
        return jax.vmap(lambda f: self.freeze_at_fall(f, layout))(fr) if self.early_stop else fr

    def _run(self, fn, backend: str, params, variants, qvel0):
        """``fn(params, variants, qvel0)`` under the sharding policy (see the module docstring)."""
        if _is_tracer((params, variants, qvel0)):
            return fn(params, variants, qvel0)
        n = params.shape[0]
        args = (params, variants, qvel0)
        if backend == "mjx":
            args = devices.shard(devices.pad(args, n))
        return devices.unpad(self._jit(fn, backend)(*args), n)

    @functools.cached_property
    def _jitted(self) -> dict:
        return {}

    def _jit(self, fn, key):
        key = (fn.__name__, key)
        if key not in self._jitted:
            self._jitted[key] = jax.jit(fn)
        return self._jitted[key]

    # --- public ---------------------------------------------------------------------------------
    def rollout(self, params: jax.Array, *, variants: Mapping[str, jax.Array] | None = None,
                qvel0: jax.Array | None = None, backend: str | None = None) -> Summary:
        """Simulate n candidates.

        Args:
          params: (n, P) full parameter vectors.
          variants: optional per-candidate model fields (n, ...) (e.g. ``geom_friction``,
            ``body_mass``, ``actuator_gainprm``) and ``"ctrl_offset"`` (n, nu).
          qvel0: optional (n, nv) initial velocities (a push; default: at rest).
          backend: overrides the Simulator's backend for this call.

        Returns:
          A :class:`Summary` with leading axis n. Jittable.
        """
        params, variants, qvel0 = self._check(params, variants, qvel0)
        backend = backend or self.resolve_backend(params.shape[1], variants)

        def summaries(p, v, q):
            return jax.vmap(self.summarize)(self._frames(p, v, q, backend, self.layout))

        summaries.__name__ = "rollout"
        return self._run(summaries, backend, params, variants, qvel0)

    def record(self, params: jax.Array, *, variants=None, qvel0=None, backend: str | None = None,
               qpos: bool = False) -> jax.Array:
        """Frames (n, steps + 1, width) of n candidates (same arguments as :meth:`rollout`), in the
        layout :attr:`layout` (or, with ``qpos=True``, the same plus the ``qpos`` channel:
        ``self.layout_with_qpos``)."""
        params, variants, qvel0 = self._check(params, variants, qvel0)
        backend = backend or self.resolve_backend(params.shape[1], variants)
        layout = self._qpos_layout if qpos else self.layout

        def frames(p, v, q):
            return self._frames(p, v, q, backend, layout)

        frames.__name__ = f"record_qpos={qpos}"
        return self._run(frames, backend, params, variants, qvel0)

    @property
    def layout_with_qpos(self) -> Layout:
        """:attr:`layout` plus the ``qpos`` (nq) channel (:meth:`record` with ``qpos=True``)."""
        return self._qpos_layout

    def record_qpos(self, params: jax.Array, variants: Mapping[str, jax.Array] | None = None,
                    qvel0: jax.Array | None = None, backend: str | None = None) -> np.ndarray:
        """Full qpos (steps + 1, nq) at every control step of one candidate, for rendering.

        The same physics path as :meth:`rollout`. Args: params (P,); variants: one candidate's
        model fields (field shape, or with a leading axis of 1) and ``"ctrl_offset"`` (nu,);
        qvel0: (nv,) or None."""
        params = jnp.asarray(params, jnp.float32)[None]
        m = self.robot.model
        one = {}
        for k, v in dict(variants or {}).items():
            v = jnp.asarray(v)
            shape = (self.robot.nu,) if k == "ctrl_offset" else np.shape(getattr(m, k))
            one[k] = v[None] if v.shape == tuple(shape) else v
        q = None if qvel0 is None else jnp.asarray(qvel0, jnp.float32).reshape(1, -1)
        fr = self.record(params, variants=one, qvel0=q, backend=backend, qpos=True)
        return np.asarray(self._qpos_layout.get(fr, "qpos")[0])

    def _fall_rule(self, frames: jax.Array, layout: Layout):
        """The fall rule on frames (steps + 1, width) of one rollout: ``(sane, zeroed frames, xyz,
        unit quat, tilt, fallen)``, each per frame. A frame is *sane* when finite, its command was
        finite and the torso within 1e3 m; *fallen* when the torso is lower than ``fall_height`` x
        ``robot.stand_height``, tilted beyond ``fall_tilt_deg``, or the frame is not sane."""
        pos = layout.get(frames, "torso_pos")
        finite = jnp.all(jnp.isfinite(frames), axis=-1) & (layout.get(frames, "ctrl_ok")[:, 0] > 0.5)
        sane = finite & jnp.all(jnp.abs(pos) < 1e3, axis=-1)
        frames = jnp.where(sane[:, None], frames, 0.0)
        xyz, quat = layout.get(frames, "torso_pos"), layout.get(frames, "torso_quat")
        quat = quat / jnp.maximum(jnp.linalg.norm(quat, axis=-1, keepdims=True), 1e-9)
        tilt_t = tilt(quat)
        low = xyz[:, 2] < self.fall_height * self.robot.stand_height
        fallen_t = low | (tilt_t > jnp.deg2rad(self.fall_tilt_deg)) | ~sane
        return sane, frames, xyz, quat, tilt_t, fallen_t

    def freeze_at_fall(self, frames: jax.Array, layout: Layout | None = None) -> jax.Array:
        """Frames (steps + 1, width) of one rollout with every frame after its first fallen one
        (:meth:`summarize`'s fall rule) replaced by that frame: the record frozen at its fall, as
        ``early_stop`` returns it (unchanged when it never falls). Pure JAX."""
        fallen_t = self._fall_rule(frames, layout or self.layout)[-1]
        first = jnp.argmax(fallen_t)
        after = jnp.any(fallen_t) & (jnp.arange(frames.shape[0]) > first)
        return jnp.where(after[:, None], frames[first], frames)

    def summarize(self, frames: jax.Array, layout: Layout | None = None) -> Summary:
        """Frames (steps + 1, width) of one rollout in ``layout`` (default :attr:`layout`) ->
        :class:`Summary` (pure JAX)."""
        layout = layout or self.layout
        dt = self.robot.control_period
        sane, frames, xyz, quat, tilt_t, fallen_t = self._fall_rule(frames, layout)
        unstable = ~jnp.all(sane)
        fallen = jnp.any(fallen_t)
        first = jnp.argmax(fallen_t)
        fall_time = jnp.where(fallen, first * dt, self.steps * dt)
        end = jnp.where(fallen, first, self.steps)
        rpy = quat_to_rpy(quat)
        contact = layout.get(frames, "foot_contact")[1:] > 0.5  # control steps 1..steps
        measures = {ms.name: ms.reduce(layout.view(frames, ms.channels), dt) for ms in self.measures}
        return Summary(
            torso_xyz=xyz[:: self.record_every], torso_rpy=rpy[:: self.record_every],
            final_xyz=xyz[end], start_yaw=rpy[0, 2], fallen=fallen, fall_time=fall_time,
            min_height=jnp.min(jnp.where(sane, xyz[:, 2], jnp.inf)), max_tilt=jnp.max(tilt_t),
            foot_contact=jnp.mean(contact, axis=0), unstable=unstable,
            duration=jnp.asarray(self.steps * dt, jnp.float32), measures=measures,
        )
