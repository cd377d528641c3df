"""Surfaces, obstacles and robot variants.

* **Surfaces** (Hornby et al. (2005) Table VI: office carpet, RoboCup carpet, tatami, wood) differ in
  sliding friction and softness. The floor geom has contact priority 2 in every model, so the
  floor's friction and ``solref`` are those of a paw contact. A surface can be compiled into a
  robot (:func:`on_surface`) or, batched, given per rollout as model-field variants
  (:func:`surface_variants`) without recompiling.
* **The obstructed carpet** of Hornby et al. (2005) §V: six plastic rods laid across the path,
  spaced so that front and rear legs cross at least two in a 7 s trial (:func:`obstructed`).
* **Robot variants** (:func:`sample_variants`): per-rollout body masses, lower-limb lengths, servo
  gains and calibration offsets, as arrays of MJX model fields that :class:`mjxgait.sim.Simulator`
  vmaps over ("switching robots is a form of changing the environment", Hornby et al. (2005) §V).

Compiled terrain is a :class:`mjxgait.robots.Edit` of the robot's spec (:func:`surface_edit`,
:func:`rods_edit`) added with :func:`mjxgait.robots.with_edits`: it composes with a physics setting
(:func:`mjxgait.robots.with_fidelity`) and any other edit, in either order, and the robot's name
records it (``"aibo_ers7+fast+wood"``).

The friction and softness numbers are our estimates (the papers give none): rubber paws on a
pile carpet grip most, on polished wood least; tatami and RoboCup carpet sit in between.
"""

from __future__ import annotations

import dataclasses
import functools

import jax
import jax.numpy as jnp
import mujoco
import numpy as np

from mjxgait import robots as robots_lib
from mjxgait.robots import Robot


@dataclasses.dataclass(frozen=True)
class Surface:
    name: str
    friction: float  # sliding friction coefficient of a paw contact
    timeconst: float  # solref[0], s: larger = softer
    dampratio: float = 1.0


SURFACES: dict[str, Surface] = {
    s.name: s
    for s in [
        Surface("office_carpet", friction=1.0, timeconst=0.02),
        Surface("robocup_carpet", friction=0.9, timeconst=0.025),
        Surface("tatami", friction=0.7, timeconst=0.015),
        Surface("wood", friction=0.45, timeconst=0.01),
    ]
}


def _surface(name: str) -> Surface:
    if name not in SURFACES:
        raise ValueError(f"unknown surface {name!r}; choose from {sorted(SURFACES)}")
    return SURFACES[name]


def floor_id(model: mujoco.MjModel) -> int:
    """The floor: the geom named ``floor``, else the one plane geom of the worldbody (a robot of
    one's own, :func:`mjxgait.robots.from_mjcf`)."""
    gid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "floor")
    if gid >= 0:
        return gid
    planes = [g for g in range(model.ngeom) if model.geom_bodyid[g] == 0 and model.geom_type[g] == mujoco.mjtGeom.mjGEOM_PLANE]
    if len(planes) != 1:
        raise ValueError(f"the model has no geom named 'floor' and {len(planes)} plane geoms in its worldbody "
                         f"(a surface needs one floor: name it 'floor')")
    return planes[0]


def _spec_floor(spec: mujoco.MjSpec):
    """The floor geom of a spec (as :func:`floor_id`)."""
    floor = spec.geom("floor")
    if floor is not None:
        return floor
    planes = [g for g in spec.worldbody.geoms if g.type == mujoco.mjtGeom.mjGEOM_PLANE]
    if len(planes) != 1:
        raise ValueError(f"the model has no geom named 'floor' and {len(planes)} plane geoms in its worldbody "
                         f"(a surface needs one floor: name it 'floor')")
    return planes[0]


def surface_edit(surface: str) -> robots_lib.Edit:
    """The :class:`~mjxgait.robots.Edit` (named ``surface``) that sets the floor's sliding friction
    and ``solref`` to one of :data:`SURFACES`."""
    s = _surface(surface)
    return robots_lib.Edit(s.name, functools.partial(_set_surface, s))


def _set_surface(s: Surface, spec: mujoco.MjSpec) -> None:
    floor = _spec_floor(spec)
    floor.friction = [s.friction, floor.friction[1], floor.friction[2]]
    floor.solref = [s.timeconst, s.dampratio]
    # the floor's friction and softness are the contact's only if it outranks the robot's geoms in
    # priority (the shipped floors have 2; a robot of one's own may have none)
    robot_priority = max((int(g.priority) for b in spec.bodies[1:] for g in b.geoms), default=0)
    floor.priority = max(int(floor.priority), 1 + robot_priority)


def on_surface(robot: Robot, surface: str) -> Robot:
    """The robot on one of :data:`SURFACES` (a new compiled model, with the robot's earlier edits;
    the given one is untouched): ``with_edits(robot, surface_edit(surface))``."""
    return robots_lib.with_edits(robot, surface_edit(surface))


def surface_variants(robot: Robot, surfaces: list[str]) -> dict[str, jax.Array]:
    """Model-field variants, one row per entry of ``surfaces``: ``geom_friction`` and
    ``geom_solref`` with the floor set to that surface."""
    m = robot.model
    fid = floor_id(m)
    friction = np.repeat(m.geom_friction[None], len(surfaces), axis=0).astype(np.float32)
    solref = np.repeat(m.geom_solref[None], len(surfaces), axis=0).astype(np.float32)
    for i, name in enumerate(surfaces):
        s = _surface(name)
        friction[i, fid, 0] = s.friction
        solref[i, fid] = (s.timeconst, s.dampratio)
    return {"geom_friction": jnp.asarray(friction), "geom_solref": jnp.asarray(solref)}


_RODS_DEFAULTS = {"first": 0.15, "spacing": 0.12, "radius": 0.006, "length": 1.2}


def rods_edit(n_rods: int = 6, first: float = 0.15, spacing: float = 0.12, radius: float = 0.006,
              length: float = 1.2) -> robots_lib.Edit:
    """The :class:`~mjxgait.robots.Edit` that lays ``n_rods`` capsule rods of ``radius`` and
    ``length`` (m) across the walking direction (+x) on the floor, at ``first, first + spacing, ...``
    m ahead of the start. The rods grip like the floor as the spec has it when the edit runs (its
    sliding friction; apply a :func:`surface_edit` first to choose it). Named ``rods{n_rods}``, with
    each non-default argument appended (``rods6_spacing0.1``)."""
    if n_rods < 1 or spacing <= 0 or radius <= 0 or length <= 0:
        raise ValueError("rods (obstructed) need n_rods >= 1, spacing > 0, radius > 0 and length > 0")
    args = {"first": first, "spacing": spacing, "radius": radius, "length": length}
    name = "_".join([f"rods{n_rods}"] + [f"{k}{v:g}" for k, v in args.items() if v != _RODS_DEFAULTS[k]])
    return robots_lib.Edit(name, functools.partial(_add_rods, n_rods, first, spacing, radius, length))


def _add_rods(n_rods: int, first: float, spacing: float, radius: float, length: float, spec: mujoco.MjSpec) -> None:
    friction = float(_spec_floor(spec).friction[0])
    half = np.sqrt(0.5)
    for i in range(n_rods):
        spec.worldbody.add_geom(
            name=f"rod{i}", type=mujoco.mjtGeom.mjGEOM_CAPSULE, size=[radius, length / 2, 0],
            pos=[first + i * spacing, 0.0, radius], quat=[half, half, 0.0, 0.0],
            contype=0, conaffinity=1, priority=2, friction=[friction, 0.005, 0.0001],
            rgba=[0.9, 0.9, 0.95, 1.0],
        )


def obstructed(robot: Robot, n_rods: int = 6, first: float = 0.15, spacing: float = 0.12,
               radius: float = 0.006, length: float = 1.2, surface: str = "office_carpet") -> Robot:
    """Hornby et al. (2005) §V's obstructed carpet: the floor set to ``surface``, then ``n_rods``
    rods of ``radius`` (m) laid across the walking direction (+x) at ``first, first + spacing, ...``
    m ahead of the start, gripping like that surface. With the defaults a robot walking 40-70 cm in
    a 7 s trial (Hornby et al. (2005) Table VI speeds) crosses two to five rods.

    Two edits, ``with_edits(robot, surface_edit(surface), rods_edit(n_rods, ...))``, after the
    robot's own (name ``"sony_ers110+office_carpet+rods6"``)."""
    return robots_lib.with_edits(robot, surface_edit(surface), rods_edit(n_rods, first, spacing, radius, length))


def sample_variants(key: jax.Array, robot: Robot, n: int, *, mass_scale: float = 0.1,
                    limb_scale: float = 0.03, gain_scale: float = 0.15,
                    calibration_deg: float = 2.0, torque_scale: float = 0.1,
                    backemf_scale: float = 0.1) -> dict[str, jax.Array]:
    """``n`` random robot variants as model-field arrays for ``Simulator.rollout(variants=...)``.

    Each body mass is scaled by ``U(1 - mass_scale, 1 + mass_scale)``; each lower limb (the paw's
    position below the knee) by ``U(1 - limb_scale, 1 + limb_scale)``; each servo's gain kp (with the
    matching position bias) by ``U(1 - gain_scale, 1 + gain_scale)``; each servo gets a
    calibration offset ``U(-calibration_deg, calibration_deg)`` added to its targets.

    Servo strength (the DC-motor line of ``models/README.md``): each servo's torque limit (stall
    torque, ``actuator_forcerange``) is scaled by ``U(1 - torque_scale, 1 + torque_scale)`` and the
    back-EMF damping of its joint (``dof_damping``, = stall torque / no-load speed) by
    ``U(1 - backemf_scale, 1 + backemf_scale)``, independently: together they vary the stall torque
    and the no-load speed of every servo. The defaults (+-10 %) are our estimate of the unit-to-unit
    and battery-voltage spread of small DC servos (stall torque and no-load speed both scale with
    the supply voltage, which sags by ~10 % over a Li-ion discharge). Pass 0 to switch a factor off.
    """
    m = robot.model
    k_m, k_l, k_g, k_c, k_t, k_b = jax.random.split(key, 6)
    body_mass = jnp.asarray(m.body_mass, jnp.float32) * jax.random.uniform(
        k_m, (n, m.nbody), minval=1 - mass_scale, maxval=1 + mass_scale)
    out = {"body_mass": body_mass}
    if robot.legs is not None:
        scale = jax.random.uniform(k_l, (n, len(robots_lib.LEGS)), minval=1 - limb_scale, maxval=1 + limb_scale)
        geom_pos = jnp.broadcast_to(jnp.asarray(m.geom_pos, jnp.float32), (n,) + m.geom_pos.shape)
        site_pos = jnp.broadcast_to(jnp.asarray(m.site_pos, jnp.float32), (n,) + m.site_pos.shape)
        for i, leg in enumerate(robots_lib.LEGS):
            g = m.geom(f"{leg}_paw").id
            s = m.site(f"{leg}_paw").id
            geom_pos = geom_pos.at[:, g].multiply(scale[:, i, None])
            site_pos = site_pos.at[:, s].multiply(scale[:, i, None])
        out["geom_pos"], out["site_pos"] = geom_pos, site_pos
    kp = jax.random.uniform(k_g, (n, m.nu), minval=1 - gain_scale, maxval=1 + gain_scale)
    gain = jnp.asarray(m.actuator_gainprm, jnp.float32)
    bias = jnp.asarray(m.actuator_biasprm, jnp.float32)
    out["actuator_gainprm"] = jnp.broadcast_to(gain, (n,) + gain.shape).at[:, :, 0].multiply(kp)
    out["actuator_biasprm"] = jnp.broadcast_to(bias, (n,) + bias.shape).at[:, :, 1].multiply(kp)
    tau = jax.random.uniform(k_t, (n, m.nu), minval=1 - torque_scale, maxval=1 + torque_scale)
    out["actuator_forcerange"] = jnp.asarray(m.actuator_forcerange, jnp.float32)[None] * tau[:, :, None]
    emf = jnp.ones((n, m.nv), jnp.float32)
    servo_dofs = np.asarray(m.jnt_dofadr[m.actuator_trnid[:, 0]])  # the dof each servo drives
    emf = emf.at[:, servo_dofs].set(
        jax.random.uniform(k_b, (n, m.nu), minval=1 - backemf_scale, maxval=1 + backemf_scale))
    out["dof_damping"] = jnp.asarray(m.dof_damping, jnp.float32)[None] * emf
    out["ctrl_offset"] = jnp.deg2rad(calibration_deg) * jax.random.uniform(k_c, (n, m.nu), minval=-1.0, maxval=1.0)
    return out
