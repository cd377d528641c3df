"""The native backend: multithreaded native MuJoCo (``mujoco.rollout``) behind a ``jax.pure_callback``.

For open-loop controllers: the commands of every control step are computed in JAX (vmapped over
candidates and times), the physics runs in C++ on the host, and the frames come back with the
same :class:`~mjxgait.sim.channels.Layout` (and the same gather) as the MJX backend's. MJX on a CPU
is about 10x slower than native MuJoCo, so this is the fast path on a CPU.

Commands: joint targets (``mjSTATE_CTRL``) and equality switches (``mjSTATE_EQ_ACTIVE``, which
``mujoco.rollout``'s ``control_spec`` accepts in MuJoCo 3.17) are supported; time-varying servo
gains are not (a rollout cannot change model fields between steps): use the MJX backend, or a
constant ``actuator_gainprm`` / ``actuator_biasprm`` variant.

Determinism: each rollout starts from an explicit warm start (``qacc_warmstart`` of the initial
state), so a candidate's result does not depend on what its thread simulated before. With variants
one ``MjModel`` copy per candidate is made on the host (a Python loop over models, not over steps).
"""

from __future__ import annotations

import collections
import copy
import functools
import os
import threading

import jax
import jax.numpy as jnp
import mujoco
import numpy as np

from mjxgait.sim import commands
from mjxgait.sim.channels import Layout
from mjxgait.sim.state import initial_state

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
    if cmd.gain is not None:
        raise ValueError("the native backend cannot change servo gains during a rollout (Command.gain); "
                         "use backend='mjx', or a constant actuator_gainprm/biasprm variant")
    cmd, ok = commands.sanitize(cmd, sim.robot.default_pose, None)
    n = params.shape[0]
    names = sorted(variants)
    out = jax.ShapeDtypeStruct((n, sim.steps + 1, layout.width), jnp.float32)
    eq = () if cmd.eq_active is None else (cmd.eq_active.astype(jnp.float32),)
    fr = jax.pure_callback(
        functools.partial(_host_rollout, sim, layout, names, bool(eq)), out, cmd.ctrl, *eq, qvel0,
        *[variants[k] for k in names], vmap_method="expand_dims",
    )
    ok = jnp.concatenate([jnp.ones(ok.shape[:-1] + (1,), bool), ok], axis=-1)
    return layout.set_ctrl_ok(fr, ok)


def _host_rollout(sim, layout: Layout, variant_names, has_eq: bool, ctrl, *rest):
    """Host side: ctrl (..., steps, nu), [eq_active (..., steps, neq)], qvel0 (..., nv), variants
    -> frames (..., steps + 1, width) float32."""
    from mujoco import rollout as mj_rollout

    m, robot = sim.robot.model, sim.robot
    rest = list(rest)
    eq = np.asarray(rest.pop(0), np.float64) if has_eq else None
    qvel0, values = np.asarray(rest[0], np.float64), [np.asarray(v) for v in rest[1:]]
    ctrl = np.asarray(ctrl, np.float64)
    # Under vmap (expand_dims) an unbatched argument arrives with size-1 leading axes: broadcast all
    # to the common leading shape (..., n) and flatten it.
    field_ndim = [np.ndim(getattr(m, name)) for name in variant_names]
    lead = np.broadcast_shapes(ctrl.shape[:-2], qvel0.shape[:-1], *(() if eq is None else (eq.shape[:-2],)),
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
    # the warm start is given explicitly: otherwise each thread's last rollout would leak into the next
    state, sensordata = mj_rollout.rollout(models, datas, initial, controls, control_spec=int(control_spec),
                                           persistent_pool=True, initial_warmstart=warmstart)
    idx = np.arange(robot.substeps - 1, state.shape[1], robot.substeps)
    fr = layout.gather(state[:, idx, 1: 1 + m.nq], sensordata[:, idx], 1.0)
    fr = np.concatenate([first[:, None], fr], axis=1).astype(np.float32)
    return fr.reshape(lead + fr.shape[1:])
