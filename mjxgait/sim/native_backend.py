"""The native backend: multithreaded native MuJoCo (``mujoco.rollout``) behind a ``jax.pure_callback``.

For open-loop controllers: the commands of every control step are computed in JAX (vmapped over
candidates and times), the physics runs in C++ on the host, and the frames come back with the
same :class:`~mjxgait.sim.channels.Layout` (and the same gather) as the MJX backend's. MJX on a CPU
is about 10x slower than native MuJoCo, so this is the fast path on a CPU.

Commands: joint targets (``mjSTATE_CTRL``), equality switches (``mjSTATE_EQ_ACTIVE``, which
``mujoco.rollout``'s ``control_spec`` accepts in MuJoCo 3.17) and servo gains (``Command.gain``).
A rollout cannot change model fields between its steps, so a controller that commands gains runs
on a *gain model* (:func:`gain_model`) where the gain is a control: each position servo
``f = clip(kp (u - q), +-f_max)`` becomes the servo ``f_B = u_B - kv qdot`` plus an added actuator
of affine gain ``f_A = -q u_A`` on the same joint, driven with ``u_B = kp clip(u, ctrlrange)`` and
``u_A = kp``, and the force clip moved to the joint (``actuatorfrcrange``, which clips the sum):
the same force (for a servo without kv, as every shipped model's, the same products and one
commutative sum: the frames are bit for bit those of a rewrite of ``gainprm``/``biasprm`` before
every control period; with kv the sum is taken in another order, equal to rounding), in one
``mujoco.rollout`` call per walk or early-stop chunk. A robot whose servos are not of that form (or that cannot be rebuilt
from its MJCF, or whose variants change actuator fields) is simulated one control period per
``mujoco.rollout`` call instead: before each call the worker rewrites its own model copy's
position-servo parameters (``gainprm[:, 0] = kp``, ``biasprm[:, 1] = -kp``,
:func:`mjxgait.sim.commands.with_gain`, as the MJX backend does for its step's model), and the next
call continues from the full physics state and ``qacc_warmstart`` of the last, exactly as the
early-stop chunks below do (the same worker pool, so the threads stay busy). Each worker owns a copy
of the model (with variants: each candidate's own copy), so no thread sees another's gains.

Determinism: each rollout starts from an explicit warm start (``qacc_warmstart`` of the initial
state), so a candidate's result does not depend on what its thread simulated before. With variants
one ``MjModel`` copy per candidate is made on the host (a Python loop over models, not over steps).

Early stop (``Simulator.early_stop``, STUDY_RULES rules 7, 9, 11): each candidate is simulated in
chunks of :data:`EARLY_STOP_CHUNK_S` (a whole number of control periods), one ``mujoco.rollout``
call per chunk on a pool of ``native_threads`` workers that take the next candidate as soon as one
is done, so the threads stay busy while the batch thins out. After each chunk a candidate that has
fallen (the simulator's fall rule, checked with a safety margin so that a stop is never earlier
than :meth:`Simulator.summarize` would see the fall) is not carried into the next chunk. A chunk
continues from the previous chunk's full physics state and its ``qacc_warmstart`` read back from
the worker's ``MjData``, and a MuJoCo warning (which makes ``mujoco.rollout`` hold the state for
the rest of a rollout) holds it for the rest of the walk as well, so every simulated frame is bit
for bit the frame of the one-call rollout. The frames after the last simulated chunk are filled
with its last frame; the simulator then freezes every fallen record at its fall
(:meth:`Simulator.freeze_at_fall`), which overwrites them.
"""

from __future__ import annotations

import collections
import concurrent.futures
import copy
import functools
import os
import queue
import threading

import jax
import jax.numpy as jnp
import mujoco
import numpy as np

from mjxgait.sim import commands
from mjxgait.sim.channels import Layout
from mjxgait.sim.state import initial_state

EARLY_STOP_CHUNK_S = 0.5
"""Simulated seconds per early-stop chunk, on both backends (rounded to whole control periods, at
least one): a fallen candidate costs at most this much simulation after its fall (on MJX: after
the last fall of its batch); shorter chunks cost more calls (more loop iterations)."""
_EARLY_STOP_HEIGHT_MARGIN = 1e-5  # m: the host stops a candidate only when it is this far below the fall height
_EARLY_STOP_TILT_MARGIN = 1e-4  # rad: ... or tilted this far beyond the fall tilt (float32 rounding is ~1e-7)

_DATA_MODELS = 8  # models whose thread-local MjData are kept (least recently used dropped first)
_DATA: collections.OrderedDict[mujoco.MjModel, list[mujoco.MjData]] = collections.OrderedDict()
_DATA_LOCK = threading.Lock()


def _thread_datas(model: mujoco.MjModel, nthread: int) -> list[mujoco.MjData]:
    """The ``nthread`` MjData of ``mujoco.rollout`` for ``model``, reused between rollouts.

    Keyed by the model object itself (MjModel hashes and compares by identity), not by ``id()``: the
    cache holds the model, so no cached model is collected and its id handed to another model that
    would then be served MjData of the wrong model (an ``id()`` key is only safe while something
    else keeps the model alive). A WeakKeyDictionary would never free an entry, as each MjData
    holds its model; instead the cache keeps the :data:`_DATA_MODELS` most recently used models,
    so building many robot variants does not accumulate MjData.
    """
    with _DATA_LOCK:
        datas = _DATA.pop(model, None)
        if datas is None or len(datas) != nthread:
            datas = [mujoco.MjData(model) for _ in range(nthread)]
        _DATA[model] = datas  # most recently used last
        while len(_DATA) > _DATA_MODELS:
            _DATA.popitem(last=False)
        return datas


_NO_RESET: "collections.OrderedDict[mujoco.MjModel, mujoco.MjModel]" = collections.OrderedDict()


def _no_autoreset(model: mujoco.MjModel) -> mujoco.MjModel:
    """A copy of ``model`` with MuJoCo's auto-reset disabled (``mjDSBL_AUTORESET``): a diverging
    simulation then keeps its NaN/huge state, which :meth:`Simulator.summarize` flags unstable,
    instead of being silently reset to the start pose and looking like a robot that stood still
    (MJX never resets, so both backends now agree). Cached per model like the thread data."""
    with _DATA_LOCK:
        mi = _NO_RESET.pop(model, None)
        if mi is None:
            mi = copy.copy(model)
            mi.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_AUTORESET)
        _NO_RESET[model] = mi
        while len(_NO_RESET) > _DATA_MODELS:
            _NO_RESET.popitem(last=False)
        return mi


_GAIN: "collections.OrderedDict[mujoco.MjModel, tuple | None]" = collections.OrderedDict()
_SERVO_SENSORS = (mujoco.mjtSensor.mjSENS_ACTUATORPOS, mujoco.mjtSensor.mjSENS_ACTUATORVEL,
                  mujoco.mjtSensor.mjSENS_ACTUATORFRC)


def _servos_are_plain(m: mujoco.MjModel) -> bool:
    """Whether every actuator of ``m`` is a position servo on its own hinge or slide joint (gear 1, no
    dynamics, gain ``kp``, bias ``-kp q - kv qdot``, no actuator damping or armature) and no sensor
    reads an actuator: the form :func:`gain_model` can rewrite with the same forces."""
    j = m.actuator_trnid[:, 0]
    gear = np.zeros_like(m.actuator_gear)
    gear[:, 0] = 1.0
    return bool(m.nu and m.na == 0
                and np.all(m.actuator_trntype == mujoco.mjtTrn.mjTRN_JOINT) and len(set(j.tolist())) == m.nu
                and np.all(np.isin(m.jnt_type[j], (mujoco.mjtJoint.mjJNT_HINGE, mujoco.mjtJoint.mjJNT_SLIDE)))
                and not np.any(m.jnt_actfrclimited[j]) and np.array_equal(m.actuator_gear, gear)
                and np.all(m.actuator_dyntype == mujoco.mjtDyn.mjDYN_NONE)
                and np.all(m.actuator_gaintype == mujoco.mjtGain.mjGAIN_FIXED)
                and np.all(m.actuator_biastype == mujoco.mjtBias.mjBIAS_AFFINE)
                and not np.any(m.actuator_gainprm[:, 1:]) and not np.any(m.actuator_biasprm[:, 0])
                and np.array_equal(m.actuator_biasprm[:, 1], -m.actuator_gainprm[:, 0])
                and not np.any(m.actuator_biasprm[:, 3:]) and not np.any(m.actuator_damping)
                and not np.any(m.actuator_armature) and not np.any(m.actuator_delay)
                and not np.any(np.isin(m.sensor_type, _SERVO_SENSORS)))


def gain_model(robot) -> tuple[mujoco.MjModel, np.ndarray, np.ndarray] | None:
    """The robot's model with each servo's gain as a control (see the module docstring), auto-reset
    off, and the original servos' ctrlrange (lower, upper) (nu,) to clip the targets with; None where
    the servos are not plain (:func:`_servos_are_plain`) or the robot is not
    :attr:`~mjxgait.robots.Robot.rebuildable`. Actuators ``0..nu-1`` are the servos (control
    ``kp u``), ``nu..2nu-1`` the added ones (control ``kp``); every other model field is the
    robot's. Cached per model."""
    m = robot.model
    with _DATA_LOCK:
        if m in _GAIN:
            _GAIN.move_to_end(m)
            return _GAIN[m]
    out = None
    if robot.rebuildable and _servos_are_plain(m):
        spec = robot.spec()
        for i, a in enumerate(list(spec.actuators)):
            joint = spec.joint(a.target)
            if m.actuator_forcelimited[i]:
                joint.actfrclimited = mujoco.mjtLimited.mjLIMITED_TRUE
                joint.actfrcrange = m.actuator_forcerange[i]
            a.gainprm[:3], a.biasprm[:3] = [1.0, 0.0, 0.0], [0.0, 0.0, m.actuator_biasprm[i, 2]]  # u_B - kv qdot
            spec.add_actuator(trntype=mujoco.mjtTrn.mjTRN_JOINT, target=a.target, gaintype=mujoco.mjtGain.mjGAIN_AFFINE,
                              gainprm=[0.0, -1.0] + [0.0] * 8, biastype=mujoco.mjtBias.mjBIAS_NONE)
            for a2 in (a, spec.actuators[-1]):
                a2.ctrllimited = a2.forcelimited = mujoco.mjtLimited.mjLIMITED_FALSE
                a2.inheritrange = 0.0
        lo, hi = m.actuator_ctrlrange.T.copy()
        limited = m.actuator_ctrllimited.astype(bool)
        lo, hi = np.where(limited, lo, -np.inf), np.where(limited, hi, np.inf)
        kp = m.actuator_gainprm[:, 0]
        for k, key in zip(range(m.nkey), spec.keys):
            key.ctrl = np.concatenate([kp * np.clip(m.key_ctrl[k], lo, hi), kp])
        g = spec.compile()
        g.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_AUTORESET)
        full = mujoco.mjtState.mjSTATE_FULLPHYSICS
        out = (g, lo, hi) if mujoco.mj_stateSize(g, full) == mujoco.mj_stateSize(m, full) else None
    with _DATA_LOCK:
        _GAIN[m] = out
        while len(_GAIN) > _DATA_MODELS:
            _GAIN.popitem(last=False)
    return out


def frames(sim, params: jax.Array, ctrl_offset: jax.Array | None, variants, qvel0: jax.Array,
           layout: Layout) -> jax.Array:
    """Frames (n, steps + 1, layout.width) of n candidates (shapes as in the MJX backend)."""
    if sim.observe is not None:
        raise ValueError("the native backend runs open-loop controllers only; use backend='mjx' with observe")
    cmd = sim.commands(params, ctrl_offset)  # Command with (n, steps, ...) leaves
    kp0 = jnp.asarray(sim.robot.model.actuator_gainprm[:, 0], jnp.float32)
    if cmd.gain is not None and "actuator_gainprm" in variants:
        kp0 = variants["actuator_gainprm"][..., None, :, 0]  # a non-finite gain falls back to the variant's kp
    cmd, ok = commands.sanitize(cmd, sim.robot.default_pose, None if cmd.gain is None else kp0)
    n = params.shape[0]
    names = sorted(variants)
    out = jax.ShapeDtypeStruct((n, sim.steps + 1, layout.width), jnp.float32)
    eq = () if cmd.eq_active is None else (cmd.eq_active.astype(jnp.float32),)
    gain = () if cmd.gain is None else (cmd.gain.astype(jnp.float32),)
    fr = jax.pure_callback(
        functools.partial(_host_rollout, sim, layout, names, bool(eq), bool(gain), bool(sim.early_stop)), out,
        cmd.ctrl, *eq, *gain, qvel0, *[variants[k] for k in names], vmap_method="expand_dims",
    )
    ok = jnp.concatenate([jnp.ones(ok.shape[:-1] + (1,), bool), ok], axis=-1)
    return layout.set_ctrl_ok(fr, ok)


def _host_rollout(sim, layout: Layout, variant_names, has_eq: bool, has_gain: bool, early_stop: bool, ctrl, *rest):
    """Host side: ctrl (..., steps, nu), [eq_active (..., steps, neq)], [gain (..., steps, nu)],
    qvel0 (..., nv), variants -> frames (..., steps + 1, width) float32 (with ``early_stop`` or
    gains: see the module docstring)."""
    from mujoco import rollout as mj_rollout

    m, robot = sim.robot.model, sim.robot
    rest = list(rest)
    eq = np.asarray(rest.pop(0), np.float64) if has_eq else None
    gain = np.asarray(rest.pop(0), np.float64) if has_gain else None
    qvel0, values = np.asarray(rest[0], np.float64), [np.asarray(v) for v in rest[1:]]
    ctrl = np.asarray(ctrl, np.float64)
    # Under vmap (expand_dims) an unbatched argument arrives with size-1 leading axes: broadcast all
    # to the common leading shape (..., n) and flatten it.
    field_ndim = [np.ndim(getattr(m, name)) for name in variant_names]
    lead = np.broadcast_shapes(ctrl.shape[:-2], qvel0.shape[:-1], *(() if eq is None else (eq.shape[:-2],)),
                               *(() if gain is None else (gain.shape[:-2],)),
                               *[v.shape[: v.ndim - k] for v, k in zip(values, field_ndim)])

    def rows(v, ndim):
        tail = v.shape[v.ndim - ndim:] if ndim else ()
        return np.broadcast_to(v, lead + tail).reshape((-1,) + tail)

    ctrl, qvel0 = rows(ctrl, 2), rows(qvel0, 1)
    values = [rows(v, k) for v, k in zip(values, field_ndim)]
    n = ctrl.shape[0]
    nthread = sim.native_threads or os.cpu_count() or 1
    datas = _thread_datas(m, nthread)

    def copies(base):  # each candidate's own copy of ``base`` with its variant fields
        out = []
        for i in range(n):
            mi = copy.copy(base)
            for name, vals in zip(variant_names, values):
                getattr(mi, name)[...] = vals[i]
            out.append(mi)
        return out

    models = copies(_no_autoreset(m)) if variant_names else _no_autoreset(m)
    sim_models, sim_datas = models, datas  # what the rollout steps (frame 0 is read from `models`)
    gm = None if gain is None or any(k.startswith("actuator_") for k in variant_names) else gain_model(robot)
    if gm is not None:  # the gain as a control: [kp clip(u), kp] (module docstring)
        g, lo, hi = gm
        kp = rows(gain, 2)
        ctrl, gain = np.concatenate([kp * np.clip(ctrl, lo, hi), kp], axis=-1), None
        sim_models, sim_datas = (copies(g) if variant_names else g), _thread_datas(g, nthread)

    spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
    d = initial_state(robot, m, np.zeros(m.nv), datas[0])
    state0 = np.empty(mujoco.mj_stateSize(m, spec))
    mujoco.mj_getState(m, d, state0, spec)
    warmstart = d.qacc_warmstart.copy()[None]
    initial = np.repeat(state0[None], n, axis=0)
    initial[:, 1 + m.nq: 1 + m.nq + m.nv] = qvel0  # state = time, qpos, qvel, ...
    # frame 0: each candidate's own initial state (its model variant, its qvel0)
    if variant_names or np.any(qvel0):
        first = np.empty((n, layout.width))
        for i in range(n):
            di = initial_state(robot, models[i] if variant_names else m, qvel0[i], datas[0])
            first[i] = layout.gather(di.qpos, di.sensordata, 1.0)
    else:
        first = np.broadcast_to(layout.gather(d.qpos.copy(), d.sensordata.copy(), 1.0), (n, layout.width))

    control_spec = mujoco.mjtState.mjSTATE_CTRL
    controls = ctrl
    if eq is not None:
        control_spec = control_spec | mujoco.mjtState.mjSTATE_EQ_ACTIVE
        controls = np.concatenate([ctrl, rows(eq, 2)], axis=-1)  # state order: ctrl, then eq_active
    controls = np.repeat(controls, robot.substeps, axis=1)
    if early_stop or gain is not None:
        fell = None
        chunk = sim.steps
        if early_stop:
            fell = functools.partial(_host_fell, layout, sim.fall_height * robot.stand_height,
                                     float(np.deg2rad(sim.fall_tilt_deg)))
            chunk = max(1, round(EARLY_STOP_CHUNK_S / robot.control_period))
        fr = _rollout_until_fallen(sim_models, sim_datas, initial, warmstart, controls, int(control_spec), robot.substeps,
                                   chunk, layout, fell, None if gain is None else rows(gain, 2))
    else:
        # the warm start is given explicitly: otherwise each thread's last rollout would leak into the next
        state, sensordata = mj_rollout.rollout(sim_models, sim_datas, initial, controls, control_spec=int(control_spec),
                                               persistent_pool=True, initial_warmstart=warmstart)
        idx = np.arange(robot.substeps - 1, state.shape[1], robot.substeps)
        fr = layout.gather(state[:, idx, 1: 1 + m.nq], sensordata[:, idx], 1.0)
    fr = np.concatenate([first[:, None], fr], axis=1).astype(np.float32)
    return fr.reshape(lead + fr.shape[1:])


def _host_fell(layout: Layout, fall_height_m: float, fall_tilt_rad: float, frames: np.ndarray) -> bool:
    """Whether frames (k, width) (float64, host) hold a fall by the simulator's rule
    (:meth:`Simulator.summarize`) beyond doubt: read in float32 as the simulator reads them, a
    non-finite or exploded (|torso| >= 1e3 m) frame, or a torso lower than ``fall_height_m`` or
    tilted beyond ``fall_tilt_rad`` by more than a safety margin. A stop is therefore never
    earlier than the fall the simulator finds; a fall within the margin is simulated on (harmless:
    the record is frozen at the fall the simulator finds)."""
    f = frames.astype(np.float32)
    pos = layout.get(f, "torso_pos")
    if not np.all(np.isfinite(f)) or np.any(np.abs(pos) >= 1e3):
        return True
    q = layout.get(f, "torso_quat").astype(np.float64)
    q = q / np.maximum(np.linalg.norm(q, axis=-1, keepdims=True), 1e-9)
    tilt = np.arccos(np.clip(1 - 2 * (q[:, 1] ** 2 + q[:, 2] ** 2), -1.0, 1.0))
    return bool(np.any((pos[:, 2] < fall_height_m - _EARLY_STOP_HEIGHT_MARGIN)
                       | (tilt > fall_tilt_rad + _EARLY_STOP_TILT_MARGIN)))


def _rollout_until_fallen(models, datas: list[mujoco.MjData], initial: np.ndarray, warmstart: np.ndarray,
                          controls: np.ndarray, control_spec: int, substeps: int, chunk: int, layout: Layout,
                          fell=None, gains: np.ndarray | None = None) -> np.ndarray:
    """Frames (n, steps, width) float64 at control steps 1..steps of n candidates, each simulated in
    chunks of ``chunk`` control steps until ``fell(chunk frames)`` (``fell=None``: never) or a
    MuJoCo warning (see the module docstring); after its stop a candidate's frames repeat its last
    simulated frame.

    Args: models: one MjModel or n of them; datas: the worker MjData (one worker each);
    initial: (n, nstate) full physics states; warmstart: (1 or n, nv); controls: (n, steps *
    substeps, ncontrol); gains: (n, steps, nu) servo kp per control step, or None. With gains each
    chunk is simulated one control period per ``mujoco.rollout`` call, after rewriting the
    position-servo parameters of the worker's model copy (of candidate ``i``'s own model where
    ``models`` is a list: each candidate's copy is used by one task only).
    """
    from mujoco import rollout as mj_rollout

    n, nphys = controls.shape[:2]
    steps, nq = nphys // substeps, datas[0].qpos.shape[0]
    frames = np.empty((n, steps, layout.width))
    free = queue.SimpleQueue()  # the workers' MjData (and model copy): each task takes one and gives it back
    for d in datas:
        own = copy.copy(models) if gains is not None and not isinstance(models, list) else None
        free.put((d, own))
    runners = threading.local()  # one pool-less Rollout per worker thread (rolls out on that thread)

    def simulate(i: int) -> None:
        runner = getattr(runners, "rollout", None)
        if runner is None:
            runner = runners.rollout = mj_rollout.Rollout(nthread=0)
        d, own = free.get()
        model = models[i] if isinstance(models, list) else (own if own is not None else models)
        try:
            state, warm = initial[i: i + 1], warmstart[min(i, len(warmstart) - 1)][None]
            for a in range(0, steps, chunk):
                b = min(a + chunk, steps)
                if gains is None:  # one rollout call per chunk
                    ctrl = np.ascontiguousarray(controls[i: i + 1, a * substeps: b * substeps])
                    st, sd = runner.rollout(model, d, state, ctrl, control_spec=control_spec, initial_warmstart=warm)
                    held = any(w.number for w in d.warning)
                else:  # one call per control period, after rewriting the servo gains
                    st, sd, held = _rollout_with_gains(runner, model, d, state, warm, controls[i, a * substeps: b * substeps],
                                                       gains[i, a:b], control_spec, substeps)
                idx = np.arange(substeps - 1, st.shape[1], substeps)
                frames[i, a:b] = layout.gather(st[0, idx, 1: 1 + nq], sd[0, idx], 1.0)
                # a warning: mujoco.rollout holds the state from the next step on, to the end of the walk
                if held:
                    frames[i, b:] = frames[i, b - 1]
                    return
                state, warm = st[:, -1], d.qacc_warmstart.copy()[None]
                if fell is not None and fell(frames[i, a:b]):
                    frames[i, b:] = frames[i, b - 1]
                    return
        finally:
            free.put((d, own))

    with concurrent.futures.ThreadPoolExecutor(max_workers=len(datas)) as pool:
        list(pool.map(simulate, range(n)))  # list(): re-raises a worker's exception here
    return frames


def _rollout_with_gains(runner, model: mujoco.MjModel, d: mujoco.MjData, state: np.ndarray, warm: np.ndarray,
                        controls: np.ndarray, gains: np.ndarray, control_spec: int, substeps: int):
    """One candidate's chunk of k control periods, one ``mujoco.rollout`` call each (``skip_checks``,
    into preallocated outputs), the position servos of ``model`` set to ``gains[j]`` (nu,) before
    period j: ``gainprm[:, 0] = kp``, ``biasprm[:, 1] = -kp`` (:func:`mjxgait.sim.commands.with_gain`).
    Args: state (1, nstate), warm (1, nv), controls (k * substeps, ncontrol). Returns
    ``(state (1, k * substeps, nstate), sensordata (1, k * substeps, nsensordata), held)``; after a
    MuJoCo warning (``held``) the rest of the chunk repeats the last state, as one rollout would."""
    k = gains.shape[0]
    nstate = mujoco.mj_stateSize(model, mujoco.mjtState.mjSTATE_FULLPHYSICS)
    st = np.empty((1, k * substeps, nstate))
    sd = np.empty((1, k * substeps, model.nsensordata))
    ctrl = np.ascontiguousarray(controls, np.float64)[None]
    state, warm = np.ascontiguousarray(state), np.ascontiguousarray(warm)
    for j in range(k):
        model.actuator_gainprm[:, 0] = gains[j]
        model.actuator_biasprm[:, 1] = -gains[j]
        sl = slice(j * substeps, (j + 1) * substeps)
        runner.rollout([model], [d], state, ctrl[:, sl], control_spec=control_spec, skip_checks=True, nstep=substeps,
                       initial_warmstart=warm, state=st[:, sl], sensordata=sd[:, sl])
        if any(w.number for w in d.warning):
            st[:, sl.stop:], sd[:, sl.stop:] = st[:, sl.stop - 1: sl.stop], sd[:, sl.stop - 1: sl.stop]
            return st, sd, True
        state, warm = st[:, sl.stop - 1], d.qacc_warmstart.copy()[None]
    return st, sd, False
