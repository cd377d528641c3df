"""Variants of a robot as ordered :class:`~mjxgait.robots.model.Edit` s of its ``mujoco.MjSpec``:
:func:`with_edits` re-applies all of them on a fresh spec; :func:`option_edit` sets simulation options;
the spec changes :func:`mjxgait.robots.from_mjcf` adds as a robot's base edits."""

from __future__ import annotations

import functools

import mujoco

from mjxgait.robots.model import Edit, Robot, build


def with_edits(robot: Robot, *edits: Edit) -> Robot:
    """The robot with ``edits`` applied after its own (a new compiled model; ``robot`` is untouched).

    The MJCF file is parsed into a fresh spec (for a :func:`from_mjcf` robot: its file or XML text,
    then its base edits), ``robot.edits + edits`` are applied in that order and the spec is
    compiled: every earlier variant is kept. The name records the edits:
    ``with_edits(load("aibo_ers7"), a, b).name == "aibo_ers7+" + a.name + "+" + b.name``.
    Without edits, ``robot`` itself is returned.

    Raises
    ------
    TypeError
        If an argument is not an :class:`Edit`.
    ValueError
        If ``robot`` is not :attr:`Robot.rebuildable` (its model was swapped in memory), or MuJoCo
        cannot compile the edited spec.
    """
    for e in edits:
        if not isinstance(e, Edit):
            raise TypeError(f"with_edits takes robots.Edit s, got {type(e).__name__}")
    if not edits:
        return robot
    robot._require_rebuildable()  # a model swapped in memory would be dropped by the rebuild
    return build(robot.source, robot._origin or robot.path, robot.edits + tuple(edits))


def option_edit(name: str, **fields) -> Edit:
    """An :class:`Edit` that sets simulation options (``mjOption`` fields of ``spec.option``:
    ``iterations``, ``ls_iterations``, ``tolerance``, ``solver``, ``cone``, ...), e.g.
    ``option_edit("newton2", iterations=2, ls_iterations=4)``. Changing ``timestep`` must keep the
    control period an integer number of steps."""
    probe = mujoco.MjSpec().option
    unknown = sorted(k for k in fields if k.startswith("_") or not hasattr(probe, k))
    if unknown:
        raise ValueError(f"option_edit: no such simulation option(s) {unknown}")
    return Edit(name, functools.partial(set_options, tuple(fields.items())))


def set_options(items: tuple[tuple[str, object], ...], spec: mujoco.MjSpec) -> None:
    for k, v in items:
        setattr(spec.option, k, v)


def feet_only(feet: frozenset[str], spec: mujoco.MjSpec) -> None:
    """The fast setting: every geom but ``feet`` stops colliding, except those that others collide
    with (conaffinity != 0: the floor, obstacles)."""
    for g in spec.geoms:
        if g.name not in feet and g.conaffinity == 0:
            g.contype = 0


def to_position_servos(names: tuple[str, ...], kp: float, kv: float, spec: mujoco.MjSpec) -> None:
    for n in names:
        spec.actuator(n).set_to_position(kp=kp, kv=kv)


def set_geom_names(items: tuple[tuple[int, int, str], ...], spec: mujoco.MjSpec) -> None:
    """Name geoms: (body id, index among the body's geoms, new name); ``spec.bodies`` is in the
    compiled model's body order (depth first)."""
    for body, k, name in items:
        spec.bodies[body].geoms[k].name = name


def name_body(old_index: int, name: str, spec: mujoco.MjSpec) -> None:
    spec.bodies[old_index].name = name


def add_contact_sensors(geoms: tuple[str, ...], spec: mujoco.MjSpec) -> None:
    for g in geoms:
        spec.add_sensor(name=f"{g}_contact", type=mujoco.mjtSensor.mjSENS_CONTACT, objtype=mujoco.mjtObj.mjOBJ_GEOM,
                        objname=g, intprm=[1, 0, 1])  # data="found", no reduction, num=1


def set_home(qpos: tuple[float, ...], ctrl: tuple[float, ...], spec: mujoco.MjSpec) -> None:
    key = spec.key("home")
    if key is None:
        key = spec.add_key(name="home")
    key.qpos, key.ctrl = list(qpos), list(ctrl)
    if len(key.qvel):
        key.qvel = [0.0] * len(key.qvel)


def set_numeric(name: str, value: float, spec: mujoco.MjSpec) -> None:
    num = spec.numeric(name)
    if num is None:
        spec.add_numeric(name=name, data=[value])
    else:
        num.data = [value]


