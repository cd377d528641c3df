"""The native backend: multithreaded native MuJoCo (``mujoco.rollout``) behind a ``jax.pure_callback``.

For open-loop controllers: the commands of every control step are computed in JAX (vmapped over
candidates and times), the physics runs in C++ on the host, and the frames come back with the
same :class:`~mjxgait.sim.channels.Layout` (and the same gather) as the MJX backend's. MJX on a CPU
is about 10x slower than native MuJoCo, so this is the fast path on a CPU.

Commands: joint targets (``mjSTATE_CTRL``), equality switches (``mjSTATE_EQ_ACTIVE``, which
``mujoco.rollout``'s ``control_spec`` accepts in MuJoCo 3.17) and servo gains (``Command.gain``).
A rollout cannot change model fields between its steps, so a controller that commands gains is
simulated one control period per ``mujoco.rollout`` call: before each call the worker rewrites its
own model copy's position-servo parameters (``gainprm[:, 0] = kp``, ``biasprm[:, 1] = -kp``,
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


def _no_autoreset(model: mujoco.MjModel, cached: bool = True) -> mujoco.MjModel:
    """A copy of ``model`` with MuJoCo's auto-reset disabled (``mjDSBL_AUTORESET``): a diverging
    simulation then keeps its NaN/huge state, which :meth:`Simulator.summarize` flags unstable,
    instead of being silently reset to the start pose and looking like a robot that stood still
    (MJX never resets, so both backends now agree). Cached per model like the thread data."""
    with _DATA_LOCK:
        mi = _NO_RESET.pop(model, None) if cached else None
        if mi is None:
            mi = copy.copy(model)
            mi.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_AUTORESET)
        if cached:
            _NO_RESET[model] = mi
            while len(_NO_RESET) > _DATA_MODELS:
                _NO_RESET.popitem(last=False)
        return mi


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
    models = _no_autoreset(m)
    if variant_names:
        models = []
        for i in range(n):
            mi = _no_autoreset(m, cached=False)
            for name, vals in zip(variant_names, values):
                getattr(mi, name)[...] = vals[i]
            models.append(mi)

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
        fr = _rollout_until_fallen(models, datas, initial, warmstart, controls, int(control_spec), robot.substeps,
                                   chunk, layout, fell, None if gain is None else rows(gain, 2))
    else:
        # the warm start is given explicitly: otherwise each thread's last rollout would leak into the next
        state, sensordata = mj_rollout.rollout(models, datas, initial, controls, control_spec=int(control_spec),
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
