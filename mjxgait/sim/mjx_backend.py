"""The MJX backend: rollouts in pure JAX (MuJoCo MJX), traced into the caller's jit.

One candidate's rollout is a ``lax.scan`` over control steps; each step calls the controller
(closed loop: with ``observe(data)``), applies its :class:`~mjxgait.sim.commands.Command` (targets,
equality switches ``eq_active``, servo gains by replacing the actuator parameters of this step's
model) and holds it over ``substeps`` physics steps. Candidates are vmapped, model-field variants
vmapped with them (``in_axes`` 0 on the varied fields only).

With ``Simulator.early_stop`` the scan runs in chunks of
:data:`~mjxgait.sim.native_backend.EARLY_STOP_CHUNK_S` inside a ``lax.while_loop`` that ends after
the chunk in which the candidate fell (:func:`scan_until`). Vmapped, the loop runs while any
candidate of the batch still stands, so a compiled rollout stops only once its whole batch has
fallen; the frames after each fall are then frozen by the simulator (``freeze_at_fall``).
"""

from __future__ import annotations

import contextlib
import functools
import io
from collections.abc import Mapping

import jax
import jax.numpy as jnp

with contextlib.redirect_stdout(io.StringIO()):
    from mujoco import mjx

from mjxgait import devices
from mjxgait.sim import commands
from mjxgait.sim.channels import Layout
from mjxgait.sim.native_backend import EARLY_STOP_CHUNK_S
from mjxgait.sim.state import initial_state


@functools.cache
def lost_physics_mask() -> int:
    """MuJoCo Warp's overflow bits that mean contacts or constraints were dropped: all but the
    solver's iteration limits (this project's normal case). Imports MuJoCo Warp (warp backend only)."""
    from mujoco.mjx.third_party.mujoco_warp._src.types import OverflowType

    return int(OverflowType(~0) & ~OverflowType.ITERATIONS & ~OverflowType.LS_ITERATIONS)


def scan_until(f, init, xs: jax.Array, chunk: int, stop):
    """``lax.scan(f, init, xs)`` run in chunks of ``chunk`` steps that ends after the first chunk whose
    outputs satisfy ``stop(ys_chunk) -> bool ()``; the outputs of the steps not run are zeros (and the
    last chunk may run up to ``chunk - 1`` steps past the end of ``xs``, repeating its last element,
    whose outputs are cut off). Returns ``(carry, ys)`` with ``ys`` of ``lax.scan``'s shape
    (``len(xs)`` leading). Under ``vmap`` the loop runs while any batch member has not stopped.
    """
    n = xs.shape[0]
    k = -(-n // chunk)
    xs = jnp.concatenate([xs, jnp.repeat(xs[-1:], k * chunk - n, axis=0)], axis=0).reshape((k, chunk) + xs.shape[1:])
    y = jax.eval_shape(lambda c, x: f(c, x)[1], init, xs[0, 0])
    ys0 = jnp.zeros((k, chunk) + y.shape, y.dtype)

    def cond(s):
        i, _, _, done = s
        return (i < k) & ~done

    def body(s):
        i, c, ys, _ = s
        c, y_chunk = jax.lax.scan(f, c, xs[i])
        return i + 1, c, ys.at[i].set(y_chunk), stop(y_chunk)

    _, carry, ys, _ = jax.lax.while_loop(cond, body, (jnp.int32(0), init, ys0, jnp.bool_(False)))
    return carry, ys.reshape((k * chunk,) + y.shape)[:n]


def frames(sim, params: jax.Array, ctrl_offset: jax.Array, variants: Mapping[str, jax.Array],
           qvel0: jax.Array, layout: Layout, impl: str = "jax") -> jax.Array:
    """Frames (n, steps + 1, layout.width) of n candidates.

    Args:
      sim: the :class:`mjxgait.sim.Simulator`.
      params: (n, P); ctrl_offset: (n, nu); variants: model field -> (n, ...); qvel0: (n, nv).
      impl: ``"jax"`` (MJX) or ``"warp"`` (MuJoCo Warp kernels, batched over the vmapped rollouts;
        its model is compiled once, so per-step servo gains and model variants are refused).
    """
    base = sim.mjx_model if impl == "jax" else sim.warp_model
    if impl == "warp" and variants:
        raise ValueError("the warp backend cannot vary model fields per rollout; use backend='mjx'")
    robot = sim.robot
    if variants:
        in_axes = jax.tree.map(lambda _: None, base).tree_replace({k: 0 for k in variants})
        models = base.tree_replace(dict(variants))
    else:
        in_axes, models = None, base
    substeps, times = robot.substeps, sim.times()
    early_chunk = max(1, round(EARLY_STOP_CHUNK_S / robot.control_period))
    n, chunk = params.shape[0], sim.max_batch
    # MuJoCo Warp shares one contact buffer among all vmapped worlds: size it for this call's rollouts
    # (an outer vmap multiplies the worlds: the loop's vmap over runs is the named axis
    # mjxgait.devices.RUNS_AXIS; Simulator.warp_worlds covers a user's own vmap)
    worlds = min(n, chunk or n) * sim.warp_worlds * devices.runs_in_trace()
    naconmax = None if impl == "jax" else sim.warp_contacts_per_world * worlds

    def one(mx, p, off, v0):
        d0 = initial_state(robot, mx, v0, naconmax=naconmax)
        kp0 = mx.actuator_gainprm[:, 0]

        def control_step(d, t):
            out = sim.controller(p, t) if sim.observe is None else sim.controller(p, t, sim.observe(d))
            cmd = commands.as_command(out)
            cmd, ok = commands.sanitize(cmd.replace(ctrl=cmd.ctrl + off), robot.default_pose, kp0)
            d = d.replace(ctrl=cmd.ctrl.astype(d.ctrl.dtype))
            if cmd.eq_active is not None:
                d = d.replace(eq_active=cmd.eq_active)
            m_t = mx
            if cmd.gain is not None and impl == "warp":
                raise ValueError("the warp backend cannot change servo gains during a rollout (Command.gain): "
                                 "MJX 3.17 compiles the Warp model from its values once; use backend='mjx'")
            if cmd.gain is not None:
                gainprm, biasprm = commands.with_gain(mx.actuator_gainprm, mx.actuator_biasprm, cmd.gain)
                m_t = mx.replace(actuator_gainprm=gainprm, actuator_biasprm=biasprm)
            d = jax.lax.fori_loop(0, substeps, lambda _, dd: mjx.step(m_t, dd), d)
            if impl == "warp":  # contacts or constraints beyond MuJoCo Warp's buffers: physics lost -> unstable
                ok = ok & ((d._impl.overflow & lost_physics_mask()) == 0)
            return d, layout.gather(d.qpos, d.sensordata, ok)

        if sim.early_stop:  # the scan ends after the chunk the candidate fell in (the simulator's rule)
            fell = lambda fr_chunk: jnp.any(sim._fall_rule(fr_chunk, layout)[-1])  # noqa: E731
            _, fr = scan_until(control_step, d0, times, early_chunk, fell)
        else:
            _, fr = jax.lax.scan(control_step, d0, times)
        first = layout.gather(d0.qpos, d0.sensordata, jnp.ones((), bool))
        return jnp.concatenate([first[None], fr], axis=0)

    batched = jax.vmap(one, in_axes=(in_axes, 0, 0, 0))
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
