"""The MJX backend: rollouts in pure JAX (MuJoCo MJX), traced into the caller's jit.

One candidate's rollout is a ``lax.scan`` over control steps; each step calls the controller
(closed loop: with ``observe(data)``), applies its :class:`~mjxgait.sim.commands.Command` (targets,
equality switches ``eq_active``, servo gains by replacing the actuator parameters of this step's
model) and holds it over ``substeps`` physics steps. Candidates are vmapped, model-field variants
vmapped with them (``in_axes`` 0 on the varied fields only).

MJX's constraint solver ends its Newton/CG iterations with a ``lax.while_loop`` on a
data-dependent test (improvement or gradient below ``opt.tolerance``). On a GPU every iteration
of such a loop copies its predicate to the host and waits for it, so a physics step pays up to
``opt.iterations`` host round trips; at small batches that latency, not arithmetic, sets the
speed. With ``solver_loop="fixed"`` (the default) the rollout is traced with that loop as a
fixed-length scan of ``opt.iterations`` steps whose converged entries stop changing
(:func:`fixed_iteration_solver`): the same iterates entry by entry (the batched while loop also
runs until its slowest entry converges), and a loop with a known trip count, which needs no
predicate on the host.
"""

from __future__ import annotations

import contextlib
import io
from collections.abc import Mapping

import jax
import jax.numpy as jnp

with contextlib.redirect_stdout(io.StringIO()):
    from mujoco import mjx

from mujoco.mjx._src import solver as _mjx_solver

from mjxgait.sim import commands
from mjxgait.sim.channels import Layout
from mjxgait.sim.state import initial_state

SOLVER_LOOPS = ("fixed", "while")


class _Namespace:
    """``base`` (a module) with some attributes replaced."""

    def __init__(self, base, **replaced):
        self._base, self._replaced = base, replaced

    def __getattr__(self, name):
        return self._replaced[name] if name in self._replaced else getattr(self._base, name)


@contextlib.contextmanager
def fixed_iteration_solver(iterations: int):
    """While tracing inside this context, MJX's solver iterates a fixed ``iterations`` times.

    MJX's ``solver.solve`` is the one ``lax.while_loop`` of ``mjx.step``; inside the context its
    module sees a ``jax`` whose ``lax.while_loop(cond, body, init)`` is MJX's own scan-based
    ``_while_loop_scan(cond, body, init, iterations)`` (the form MJX already uses for the line
    search): ``iterations`` steps, each a no-op once ``cond`` is False. Only the solver module is
    affected, and only while tracing (what is already compiled is not)."""

    def while_loop(cond, body, init):
        return _mjx_solver._while_loop_scan(cond, body, init, iterations)

    original = _mjx_solver.jax
    _mjx_solver.jax = _Namespace(jax, lax=_Namespace(jax.lax, while_loop=while_loop))
    try:
        yield
    finally:
        _mjx_solver.jax = original


def frames(sim, params: jax.Array, ctrl_offset: jax.Array, variants: Mapping[str, jax.Array],
           qvel0: jax.Array, layout: Layout) -> jax.Array:
    """Frames (n, steps + 1, layout.width) of n candidates.

    Args:
      sim: the :class:`mjxgait.sim.Simulator`.
      params: (n, P); ctrl_offset: (n, nu); variants: model field -> (n, ...); qvel0: (n, nv).
    """
    base = sim.mjx_model
    robot = sim.robot
    if variants:
        in_axes = jax.tree.map(lambda _: None, base).tree_replace({k: 0 for k in variants})
        models = base.tree_replace(dict(variants))
    else:
        in_axes, models = None, base
    substeps, times = robot.substeps, sim.times()

    def one(mx, p, off, v0):
        d0 = initial_state(robot, mx, v0)
        kp0 = mx.actuator_gainprm[:, 0]

        def control_step(d, t):
            out = sim.controller(p, t) if sim.observe is None else sim.controller(p, t, sim.observe(d))
            cmd = commands.as_command(out)
            cmd, ok = commands.sanitize(cmd.replace(ctrl=cmd.ctrl + off), robot.default_pose, kp0)
            d = d.replace(ctrl=cmd.ctrl.astype(d.ctrl.dtype))
            if cmd.eq_active is not None:
                d = d.replace(eq_active=cmd.eq_active)
            m_t = mx
            if cmd.gain is not None:
                gainprm, biasprm = commands.with_gain(mx.actuator_gainprm, mx.actuator_biasprm, cmd.gain)
                m_t = mx.replace(actuator_gainprm=gainprm, actuator_biasprm=biasprm)
            d = jax.lax.fori_loop(0, substeps, lambda _, dd: mjx.step(m_t, dd), d)
            return d, layout.gather(d.qpos, d.sensordata, ok)

        _, fr = jax.lax.scan(control_step, d0, times)
        first = layout.gather(d0.qpos, d0.sensordata, jnp.ones((), bool))
        return jnp.concatenate([first[None], fr], axis=0)

    if sim.solver_loop == "fixed":
        with fixed_iteration_solver(int(base.opt.iterations)):
            return _batched_frames(one, in_axes, models, base, sim.max_batch, params, ctrl_offset, variants, qvel0)
    return _batched_frames(one, in_axes, models, base, sim.max_batch, params, ctrl_offset, variants, qvel0)


def _batched_frames(one, in_axes, models, base, chunk, params, ctrl_offset, variants, qvel0):
    """``vmap(one)`` over the candidates, in sequential chunks of ``chunk`` if set (``max_batch``)."""
    batched = jax.vmap(one, in_axes=(in_axes, 0, 0, 0))
    n = params.shape[0]
    if chunk is None or n <= chunk:
        return batched(models, params, ctrl_offset, qvel0)
    # memory-aware batching: ceil(n / chunk) sequential chunks of `chunk` rollouts (lax.map), the
    # last padded by repeating its final row; device memory then holds one chunk of rollout state
    k = -(-n // chunk)

    def split(a):
        a = jnp.concatenate([a, jnp.repeat(a[-1:], k * chunk - n, axis=0)], axis=0)
        return a.reshape((k, chunk) + a.shape[1:])

    varied = {f: split(v) for f, v in (variants or {}).items()}
    per_chunk = (varied, split(params), split(ctrl_offset), split(qvel0))

    def run_chunk(args):
        v, p, off, q = args
        return batched(base.tree_replace(v) if v else models, p, off, q)

    out = jax.lax.map(run_chunk, per_chunk)
    return out.reshape((k * chunk,) + out.shape[2:])[:n]
