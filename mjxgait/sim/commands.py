"""What a controller may command each control period: joint targets, equality switches, servo gains.

A controller returns either a joint-target array ``(nu,)`` (the common case) or a :class:`Command`.
``eq_active`` switches MuJoCo equality constraints on and off (``mjData.eq_active``, MuJoCo >= 3.0):
releasing a weld that holds a ball in a grip throws it. ``gain`` sets the position servos' stiffness
kp per step (a ``<position>`` actuator has ``gainprm[0] = kp`` and ``biasprm[1] = -kp``; its other
bias terms, e.g. the damping ``biasprm[2] = -kv``, are left as they are), as Hornby et al. (2005)
("Autonomous evolution of dynamic gaits with two quadruped robots") modulate gains over the gait
cycle.
"""

from __future__ import annotations

import chex
import jax
import jax.numpy as jnp


@chex.dataclass(frozen=True)
class Command:
    """One control period's command of one candidate (leading axes added by batching).

    Attributes:
      ctrl: (nu,) joint-angle targets of the position servos, rad.
      eq_active: (neq,) bool, or None: which equality constraints are active (None: unchanged).
      gain: (nu,) servo stiffness kp, Nm/rad, or None: the model's own (or a variant's) kp.
    """

    ctrl: jax.Array
    eq_active: jax.Array | None = None
    gain: jax.Array | None = None


def as_command(out) -> Command:
    """A controller's output (an array (nu,) or a :class:`Command`) as a :class:`Command`."""
    return out if isinstance(out, Command) else Command(ctrl=out)


def with_gain(gainprm: jax.Array, biasprm: jax.Array, kp: jax.Array) -> tuple[jax.Array, jax.Array]:
    """Position-servo parameters with stiffness ``kp`` (nu,): gainprm (nu, G) and biasprm (nu, B)
    with ``gainprm[:, 0] = kp``, ``biasprm[:, 1] = -kp``, everything else unchanged."""
    kp = kp.astype(gainprm.dtype)
    return gainprm.at[:, 0].set(kp), biasprm.at[:, 1].set(-kp)


def sanitize(cmd: Command, default_ctrl: jax.Array, default_gain: jax.Array | None) -> tuple[Command, jax.Array]:
    """Replace non-finite targets (and gains) by the default pose (and the model's kp); return the
    cleaned command and a bool flag (leading axes of ``ctrl`` without the last) that is False where
    anything was non-finite. MuJoCo would otherwise reset the state silently."""
    ok = jnp.all(jnp.isfinite(cmd.ctrl), axis=-1)
    if cmd.gain is not None:
        ok = ok & jnp.all(jnp.isfinite(cmd.gain), axis=-1)
    ctrl = jnp.where(ok[..., None], cmd.ctrl, jnp.asarray(default_ctrl, cmd.ctrl.dtype))
    gain = cmd.gain
    if gain is not None:
        gain = jnp.where(ok[..., None], gain, jnp.asarray(default_gain, gain.dtype))
    eq = None if cmd.eq_active is None else cmd.eq_active.astype(bool)
    return Command(ctrl=ctrl, eq_active=eq, gain=gain), ok
