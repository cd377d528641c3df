"""Loading robots: :func:`load` (a shipped model by name, or any MJCF file) and, for a robot of one's own,
:func:`from_mjcf`, which finds the trunk, feet, legs and a standing pose of any MJCF."""

from __future__ import annotations

import contextlib
import copy
import functools
import os
import pathlib
import warnings
from collections.abc import Sequence

import mujoco
import numpy as np

from mjxgait.robots.edits import (add_contact_sensors, name_body, option_edit, set_geom_names, set_home, set_numeric,
                                  to_position_servos)
from mjxgait.robots.model import (Edit, MjcfWarning, Origin, Robot, available, build, in_subtree, joint_limits,
                                  leg_chains, models_dir, object_name, substeps_of)

#: Control period chosen when an MJCF gives none (about 100 Hz, a whole number of physics steps).
DEFAULT_CONTROL_PERIOD = 0.01
#: Seconds a robot without a standing pose is let settle under its servos (:func:`from_mjcf`).
SETTLE_SECONDS = 2.0
#: Seconds a given home pose must hold under the model's own servos (:func:`from_mjcf`), judged by
#: the generic fall rule: the values of :data:`mjxgait.fitness.GENERIC_FALL_TILT_DEG` and
#: ``GENERIC_FALL_HEIGHT`` (restated here: :mod:`mjxgait.fitness` imports the simulator, which
#: imports the robots; tests/test_own_robot_contacts.py checks they are equal).
HOME_CHECK_SECONDS = 1.5
GENERIC_FALL_TILT_DEG = 45.0
GENERIC_FALL_HEIGHT = 0.5
#: Servo gain factors tried, in order, on a copy of a model whose home pose does not hold.
GAIN_FACTORS = (2.0, 4.0, 8.0, 16.0)


def _read_mjcf(source) -> tuple[mujoco.MjSpec, pathlib.Path | None, str | None, str]:
    """(spec, path, xml, label) of a file path, an XML string or a ``mujoco.MjSpec``."""
    if isinstance(source, mujoco.MjSpec):
        xml = source.to_xml()
        return mujoco.MjSpec.from_string(xml), None, xml, source.modelname or "robot"
    if isinstance(source, str) and source.lstrip().startswith("<"):
        try:
            spec = mujoco.MjSpec.from_string(source)
        except ValueError as e:
            raise ValueError(f"from_mjcf: MuJoCo cannot parse the MJCF string: {e}") from None
        return spec, None, source, spec.modelname or "robot"
    if not isinstance(source, str | os.PathLike):
        raise TypeError(f"from_mjcf takes an MJCF file path, an XML string or a mujoco.MjSpec, got {type(source).__name__}")
    path = pathlib.Path(source).expanduser().resolve()
    if not path.is_file():
        raise ValueError(f"from_mjcf: no such MJCF file {path}")
    try:
        spec = mujoco.MjSpec.from_file(str(path))
    except ValueError as e:
        raise ValueError(f"from_mjcf: MuJoCo cannot load {path}: {e}") from None
    return spec, path, None, path.stem


def _compile(spec: mujoco.MjSpec, label: str) -> mujoco.MjModel:
    try:
        return spec.compile()
    except ValueError as e:
        raise ValueError(f"from_mjcf: MuJoCo cannot compile {label}: {e}") from None


def _mjx_conversions(option) -> tuple[dict, list[str]]:
    """Option fields MJX (JAX) cannot simulate -> ({field: new value}, messages)."""
    fields, notes = {}, []
    if option.cone == mujoco.mjtCone.mjCONE_ELLIPTIC:
        fields["cone"] = mujoco.mjtCone.mjCONE_PYRAMIDAL
        notes.append("cone elliptic -> pyramidal")
    if option.solver == mujoco.mjtSolver.mjSOL_PGS:
        fields["solver"] = mujoco.mjtSolver.mjSOL_NEWTON
        notes.append("solver PGS -> Newton")
    fluid = option.density > 0 or option.viscosity > 0 or np.any(np.asarray(option.wind) != 0)
    if option.integrator == mujoco.mjtIntegrator.mjINT_IMPLICIT:
        fields["integrator"] = mujoco.mjtIntegrator.mjINT_EULER if fluid else mujoco.mjtIntegrator.mjINT_IMPLICITFAST
        notes.append(f"integrator implicit -> {'Euler (fluid forces)' if fluid else 'implicitfast'}")
    elif option.integrator == mujoco.mjtIntegrator.mjINT_IMPLICITFAST and fluid:
        fields["integrator"] = mujoco.mjtIntegrator.mjINT_EULER
        notes.append("integrator implicitfast -> Euler (MJX has no implicitfast with fluid forces)")
    if option.noslip_iterations > 0:
        fields["noslip_iterations"] = 0
        notes.append(f"noslip_iterations {option.noslip_iterations} -> 0 (MJX has no noslip solver)")
    return fields, notes


def _is_position_servo(model: mujoco.MjModel, a: int) -> bool:
    kp = model.actuator_gainprm[a, 0]
    return (model.actuator_gaintype[a] == mujoco.mjtGain.mjGAIN_FIXED
            and model.actuator_biastype[a] == mujoco.mjtBias.mjBIAS_AFFINE
            and kp > 0 and np.isclose(model.actuator_biasprm[a, 1], -kp) and model.actuator_biasprm[a, 0] == 0
            and model.actuator_dyntype[a] == mujoco.mjtDyn.mjDYN_NONE)


def _subtree(model: mujoco.MjModel, root: int) -> list[int]:
    return [b for b in range(model.nbody) if in_subtree(model, b, root) is not None and b != root] + [root]


def _pair_geoms(model: mujoco.MjModel) -> set[int]:
    """Geoms named in an explicit ``<contact><pair>`` (they collide whatever their contype/conaffinity)."""
    return {int(g) for g in np.concatenate([model.pair_geom1, model.pair_geom2])}


def _collides(model: mujoco.MjModel, g: int, paired: set[int] = frozenset()) -> bool:
    """Whether geom ``g`` can touch anything: a nonzero contype/conaffinity or an explicit ``<pair>``."""
    return bool(model.geom_contype[g] or model.geom_conaffinity[g]) or g in paired


def _find_torso(model: mujoco.MjModel, torso: str | None, label: str) -> int:
    if torso is not None:
        tid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, torso)
        if tid < 0:
            raise ValueError(f"{label}: no body named {torso!r} (torso=)")
        j = int(model.body_jntadr[tid])
        if j < 0 or model.jnt_type[j] != mujoco.mjtJoint.mjJNT_FREE:
            raise ValueError(f"{label}: the trunk {torso!r} has no free joint (<freejoint/>): the robot must float")
        return tid
    free = [b for b in range(1, model.nbody) if model.body_jntadr[b] >= 0
            and model.jnt_type[model.body_jntadr[b]] == mujoco.mjtJoint.mjJNT_FREE]
    if not free:
        raise ValueError(f"{label}: no free-floating body (a body with <freejoint/>): give the robot's trunk one, "
                         f"or pass torso=")
    actuated = {int(model.jnt_bodyid[model.actuator_trnid[a, 0]]) for a in range(model.nu)}
    score = [sum(b in actuated for b in _subtree(model, f)) for f in free]
    best = int(np.argmax(score))
    if score.count(score[best]) > 1:
        names = [object_name(model, mujoco.mjtObj.mjOBJ_BODY, f) for f, s in zip(free, score, strict=True) if s == score[best]]
        raise ValueError(f"{label}: several free bodies could be the trunk ({names}): pass torso=")
    return free[best]


def _floor_geoms(model: mujoco.MjModel, label: str) -> list[int]:
    planes = [g for g in range(model.ngeom) if model.geom_bodyid[g] == 0 and model.geom_type[g] == mujoco.mjtGeom.mjGEOM_PLANE]
    if not planes:
        raise ValueError(f"{label}: no floor: the model needs a plane geom in the worldbody for the robot to stand on")
    return planes


def _bottom(model: mujoco.MjModel, d: mujoco.MjData, geoms: list[int]) -> float:
    """Lowest point (world z) of ``geoms``' bounding boxes."""
    low = np.inf
    for g in geoms:
        c, h = model.geom_aabb[g, :3], model.geom_aabb[g, 3:]
        rot = d.geom_xmat[g].reshape(3, 3)
        low = min(low, d.geom_xpos[g, 2] + rot[2] @ c - np.abs(rot[2]) @ h)
    return float(low)


def _tilt_deg(d: mujoco.MjData, body: int) -> float:
    up = d.xmat[body].reshape(3, 3)[:, 2]
    return float(np.degrees(np.arccos(np.clip(up[2], -1.0, 1.0))))


def _settle(model: mujoco.MjModel, qpos: np.ndarray, ctrl: np.ndarray, seconds: float,
            body: int | None = None) -> tuple[mujoco.MjData, float, float]:
    """Simulate ``seconds`` natively from ``qpos`` with the servos holding ``ctrl``: (data, the
    lowest height and the largest tilt, degrees, of ``body`` at any step; NaN without one)."""
    d = mujoco.MjData(model)
    d.qpos[:] = qpos
    d.ctrl[:] = ctrl
    mujoco.mj_forward(model, d)
    low, tilt = (np.inf, 0.0) if body is not None else (np.nan, np.nan)
    for _ in range(int(round(seconds / model.opt.timestep))):
        mujoco.mj_step(model, d)
        if body is not None:
            low, tilt = min(low, float(d.xpos[body, 2])), max(tilt, _tilt_deg(d, body))
    mujoco.mj_forward(model, d)
    return d, low, tilt


def scale_servos(factor: float, spec: mujoco.MjSpec) -> None:
    """Multiply every position servo's stiffness ``kp`` and damping ``kv`` by ``factor`` (the
    ``servo_gain=`` edit of :func:`from_mjcf`)."""
    for act in spec.actuators:
        gain, bias = np.array(act.gainprm), np.array(act.biasprm)
        gain[0] *= factor
        bias[1:3] *= factor
        act.gainprm, act.biasprm = gain, bias


def _scaled_model(model: mujoco.MjModel, factor: float) -> mujoco.MjModel:
    m = copy.deepcopy(model)
    m.actuator_gainprm[:, 0] *= factor
    m.actuator_biasprm[:, 1:3] *= factor
    return m


def _falls(low: float, tilt: float, start_height: float) -> bool:
    """The generic fall rule (:mod:`mjxgait.fitness`) over a settle: tilted beyond
    ``GENERIC_FALL_TILT_DEG`` or sunk below ``GENERIC_FALL_HEIGHT`` x the starting height, or blown up."""
    return not (np.isfinite(low) and np.isfinite(tilt)) or tilt > GENERIC_FALL_TILT_DEG \
        or low < GENERIC_FALL_HEIGHT * start_height


def _touching(model: mujoco.MjModel, d: mujoco.MjData, floor: list[int], robot_geoms: set[int]) -> dict[int, float]:
    """Robot geom -> the deepest contact distance with a floor geom."""
    out: dict[int, float] = {}
    for c in d.contact[: d.ncon]:
        for a, b in ((c.geom1, c.geom2), (c.geom2, c.geom1)):
            if a in floor and b in robot_geoms and c.dist < 1e-3:
                out[int(b)] = min(out.get(int(b), np.inf), float(c.dist))
    return out


def _warn(label: str, what: str, notes: list[str]) -> None:
    if notes:
        warnings.warn(f"from_mjcf({label}): {what}: " + "; ".join(notes), MjcfWarning, stacklevel=3)


def from_mjcf(source, *, torso: str | None = None, feet: Sequence[str] | None = None, home=None,
              control_period: float | None = None, servo_kp: float | None = None, servo_gain: float | None = None,
              name: str | None = None) -> Robot:
    """A :class:`Robot` from any MJCF: a file path, an XML string or a ``mujoco.MjSpec``.

    What the shipped models name by convention is found from the model instead:

    * **trunk** — ``torso``, else the body with a free joint (the one carrying the most actuated
      joints if there are several);
    * **standing pose** — ``home``: a keyframe name, a full ``qpos`` (nq,), or joint angles (nu,)
      to settle from; None: the ``home`` keyframe if the model has one, else the pose found by
      lowering the robot onto the floor from its default configuration and letting it settle for
      :data:`SETTLE_SECONDS` under its servos, which hold the start angles (a :class:`MjcfWarning`
      says so). A robot that does not stand (tilts beyond 30°, sinks to a third of its height, or
      touches the floor with its trunk) is refused: give ``home``. A given pose (a keyframe or a
      full ``qpos``) must hold :data:`HOME_CHECK_SECONDS` under the model's own servos by the
      generic fall rule (:mod:`mjxgait.fitness`: tilt beyond 45°, trunk below half its start
      height); one that falls is refused with the measured height and tilt and the servo gain
      factor of :data:`GAIN_FACTORS` that holds it (``servo_gain=``);
    * **feet** — ``feet``: geom or body names; None: the bodies of the trunk's subtree that touch
      the floor in the standing pose (through their contype/conaffinity or an explicit
      ``<contact><pair>``, as models that collide only through pairs, e.g. a collection's G1, do)
      and have no touching descendant (the leaf ends of the legs), each with its touching geom
      (unnamed geoms are named ``{body}_foot``);
    * **legs** — :attr:`Robot.chains`: per foot, the actuated joints on the chain from the trunk,
      labelled ``rf, lf, rh, lh`` for a quadruped, ``r, l`` for a biped;
    * **control period** — ``control_period``, else the model's ``control_period`` numeric, else
      the multiple of the timestep nearest :data:`DEFAULT_CONTROL_PERIOD` (warned).

    Added to the model (as base edits, replayed on every rebuild; the robot's :attr:`Robot.edits`
    stay empty): a ``<contact>`` sensor ``{foot}_contact`` per foot, the ``home`` keyframe, the
    ``control_period`` numeric, and, converted with a :class:`MjcfWarning` naming each, the options
    MJX cannot simulate (elliptic cones -> pyramidal, the PGS solver -> Newton, the implicit
    integrator -> implicitfast, noslip iterations -> 0). Actuators must be position servos
    (``<position>``: ``ctrl`` is a joint-angle target, as every mjxgait gait commands); ``servo_kp``
    (N m/rad) turns every other joint actuator into one (with damping ``0.05 * servo_kp``);
    ``servo_gain`` multiplies every servo's kp and kv (a base edit, warned).

    Args:
      source: the MJCF (a path, an XML string starting with ``<``, or a ``mujoco.MjSpec``, which is
        kept as its XML, ``spec.to_xml()``: later changes to it do not reach the robot). Assets
        (meshes, textures) of a string or spec are looked up from the working directory; give the
        file's path to keep them relative to the file.
      torso, feet, home, control_period, servo_kp, servo_gain: see above.
      name: the robot's name (default: the file stem or the model's name).

    Returns:
      A :class:`Robot` ready for :class:`mjxgait.sim.Simulator`, :mod:`mjxgait.terrain`,
      :func:`with_edits` and :func:`mjxgait.gaits.cpg_gait` / :func:`mjxgait.gaits.keyframe_gait`.

    Raises:
      ValueError: with what could not be found and the argument that supplies it (e.g. "no body
        touches the floor ...: pass feet=[...]").
    """
    spec, path, xml, stem = _read_mjcf(source)
    label = path.name if path is not None else f"<{stem}>"
    source_name = (name or stem).replace("+", "_").replace(" ", "_") or "robot"
    base: list[Edit] = []

    def add(edit: Edit) -> None:
        edit.apply(spec)
        base.append(edit)

    fields, converted = _mjx_conversions(spec.option)
    if fields:
        add(option_edit("mjx", **fields))
    model = _compile(spec, label)
    if model.nu == 0:
        raise ValueError(f"{label}: no actuators: mjxgait's gaits command position servos (<position joint=...>)")
    for a in range(model.nu):
        if model.actuator_trntype[a] != mujoco.mjtTrn.mjTRN_JOINT:
            raise ValueError(f"{label}: actuator {object_name(model, mujoco.mjtObj.mjOBJ_ACTUATOR, a) or a} does not drive a joint")
    not_servo = [a for a in range(model.nu) if not _is_position_servo(model, a)]
    if not_servo:
        names = tuple(object_name(model, mujoco.mjtObj.mjOBJ_ACTUATOR, a) for a in not_servo)
        if servo_kp is None:
            raise ValueError(f"{label}: actuators {list(names)} are not position servos (ctrl = joint-angle target, "
                             f"<position kp=...>), which mjxgait's gaits command: pass servo_kp=... to convert them")
        if not all(names):
            raise ValueError(f"{label}: unnamed actuators cannot be converted to position servos: name them")
        add(Edit("servos", functools.partial(to_position_servos, names, float(servo_kp), 0.05 * float(servo_kp))))
        converted.append(f"actuators {list(names)} -> position servos kp={servo_kp:g}")
        model = _compile(spec, label)
    if servo_gain is not None:
        if isinstance(servo_gain, bool) or not (isinstance(servo_gain, int | float) and np.isfinite(servo_gain)
                                                 and servo_gain > 0):
            raise ValueError(f"{label}: servo_gain= must be a factor > 0, got {servo_gain!r}")
        add(Edit("gain", functools.partial(scale_servos, float(servo_gain))))
        converted.append(f"servo kp and kv x{servo_gain:g} (servo_gain=)")
        model = _compile(spec, label)
    _warn(label, "changed for MJX and mjxgait's position-servo gaits", converted)
    notes: list[str] = []

    torso_id = _find_torso(model, torso, label)
    if not object_name(model, mujoco.mjtObj.mjOBJ_BODY, torso_id):
        add(Edit("trunk", functools.partial(name_body, torso_id, "trunk")))
        model = _compile(spec, label)
    torso_name = object_name(model, mujoco.mjtObj.mjOBJ_BODY, torso_id)
    free_adr = int(model.jnt_qposadr[model.body_jntadr[torso_id]])
    floor = _floor_geoms(model, label)
    body_set = set(_subtree(model, torso_id))
    paired = _pair_geoms(model)
    robot_geoms = [g for g in range(model.ngeom) if model.geom_bodyid[g] in body_set and _collides(model, g, paired)]
    if not robot_geoms:
        raise ValueError(f"{label}: no geom of the robot collides (contype/conaffinity 0 and no <contact><pair> names "
                         f"one): it cannot stand")
    act_joints = [int(model.actuator_trnid[a, 0]) for a in range(model.nu)]
    act_qadr = np.array([model.jnt_qposadr[j] for j in act_joints], dtype=np.int64)
    lower, upper = joint_limits(model, act_joints, list(range(model.nu)), label)

    # --- the standing pose ---
    key_id = -1
    if isinstance(home, str):
        key_id = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_KEY, home)
        if key_id < 0:
            keys = [object_name(model, mujoco.mjtObj.mjOBJ_KEY, k) for k in range(model.nkey)]
            raise ValueError(f"{label}: no keyframe named {home!r} (home=); keyframes: {keys or 'none'}")
    elif home is None:
        key_id = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_KEY, "home")
    if key_id >= 0:
        start = np.array(model.key_qpos[key_id], np.float64)
    elif home is not None:
        h = np.asarray(home, np.float64).reshape(-1)
        if h.shape[0] == model.nq:
            start = h.copy()
        elif h.shape[0] == model.nu:
            start = np.array(model.qpos0, np.float64)
            start[act_qadr] = h
        else:
            raise ValueError(f"{label}: home= must be a keyframe name, a qpos ({model.nq},) or joint angles "
                             f"({model.nu},), got shape {np.shape(home)}")
    else:
        start = np.array(model.qpos0, np.float64)
    given = key_id >= 0 or (home is not None and np.asarray(home).size == model.nq)
    if not np.all(np.isfinite(start)):
        raise ValueError(f"{label}: the home pose is not finite")
    targets = np.clip(start[act_qadr], lower, upper)
    if not given:  # lower the robot onto the floor (its lowest point 1 mm above the floor)
        d = mujoco.MjData(model)
        d.qpos[:] = start
        mujoco.mj_kinematics(model, d)
        floor_z = max(float(d.geom_xpos[g, 2]) for g in floor)
        start[free_adr + 2] += floor_z + 1e-3 - _bottom(model, d, robot_geoms)
    start_height = start[free_adr + 2]
    settle_s = SETTLE_SECONDS if not given else 0.5
    d, _, _ = _settle(model, start, targets, settle_s)  # the feet are those touching the floor after settle_s
    touching = _touching(model, d, floor, set(robot_geoms))
    tilt = _tilt_deg(d, torso_id)
    if given and np.all(np.isfinite(d.qpos)):  # a given pose must hold HOME_CHECK_SECONDS (generic fall rule)
        _, low, max_tilt = _settle(model, start, targets, HOME_CHECK_SECONDS, torso_id)
        if _falls(low, max_tilt, start_height):
            _refuse_weak_home(model, label, start, targets, torso_id, start_height, low, max_tilt)
    trunk_touch = [g for g in touching if model.geom_bodyid[g] == torso_id]
    problem = None
    if not np.all(np.isfinite(d.qpos)):
        problem = "blew up (NaN)"
    elif tilt > 30.0:
        problem = f"tilted {tilt:.0f} degrees"
    elif d.xpos[torso_id, 2] < start_height / 3:
        problem = f"sank from {start_height:.3f} m to {d.xpos[torso_id, 2]:.3f} m"
    elif trunk_touch and feet is None:
        problem = "touches the floor"
    if problem is not None:
        what = ("its home pose" if given else "the joint angles home=" if home is not None
                else "its default configuration (no 'home' keyframe)")
        raise ValueError(f"{label}: the robot does not stand from {what}: after {settle_s:g} s under its servos the "
                         f"trunk {problem}; give a standing pose with home=<keyframe name, qpos or joint angles>")

    # --- the feet ---
    def body_name(b: int) -> str:
        return object_name(model, mujoco.mjtObj.mjOBJ_BODY, b)

    def lowest(geoms: list[int]) -> int:
        return min(geoms, key=lambda g: touching.get(g, np.inf) if g in touching else _bottom(model, d, [g]) + 1.0)

    if feet is not None:
        if isinstance(feet, str):
            raise ValueError(f"{label}: feet= takes a list of geom or body names, got the string {feet!r}")
        foot_ids = []
        for f in feet:
            gid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, f)
            bid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, f)
            if gid >= 0:
                foot_ids.append(gid)
            elif bid >= 0:
                own = [g for g in robot_geoms if model.geom_bodyid[g] == bid]
                if not own:
                    raise ValueError(f"{label}: foot body {f!r} has no colliding geom")
                foot_ids.append(lowest(own))
            else:
                raise ValueError(f"{label}: feet= names {f!r}, which is no geom or body of the model")
    else:
        bodies = {int(model.geom_bodyid[g]) for g in touching} - {torso_id}
        ends = [b for b in sorted(bodies) if not any(o != b and in_subtree(model, o, b) is not None for o in bodies)]
        if not ends:
            raise ValueError(f"{label}: no body touches the floor in the standing pose: pass feet=[...] (geom or body names)")
        foot_ids = [lowest([g for g in touching if model.geom_bodyid[g] == b]) for b in ends]
    if len(set(foot_ids)) != len(foot_ids):
        raise ValueError(f"{label}: a foot geom is named twice in feet=")

    names, renames, used = [], [], {object_name(model, mujoco.mjtObj.mjOBJ_GEOM, g) for g in range(model.ngeom)}
    for g in foot_ids:
        n = object_name(model, mujoco.mjtObj.mjOBJ_GEOM, g)
        if not n:
            b = int(model.geom_bodyid[g])
            stem_ = f"{body_name(b) or 'body' + str(b)}_foot"
            n, k = stem_, 1
            while n in used:
                n, k = f"{stem_}{k}", k + 1
            used.add(n)
            renames.append((b, g - int(model.body_geomadr[b]), n))
        names.append(n)
    if renames:
        add(Edit("feet", functools.partial(set_geom_names, tuple(renames))))
    missing = []
    for n in names:
        sid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SENSOR, f"{n}_contact")
        if sid < 0:
            missing.append(n)
    if missing:
        add(Edit("contact", functools.partial(add_contact_sensors, tuple(missing))))

    # --- home keyframe and control period ---
    if key_id >= 0 and model.key_ctrl.size and np.allclose(model.key_ctrl[key_id], start[act_qadr], atol=1e-6) \
            and object_name(model, mujoco.mjtObj.mjOBJ_KEY, key_id) == "home":
        pass  # a proper home keyframe
    else:
        q = start.copy() if given else np.array(d.qpos, np.float64)
        if not given:
            q[free_adr:free_adr + 2] = start[free_adr:free_adr + 2]  # the settled pose where it started
            notes.append(f"standing pose found by settling {settle_s:g} s (no 'home' keyframe), trunk at "
                         f"{q[free_adr + 2]:.3f} m")
        q[act_qadr] = np.clip(q[act_qadr], lower, upper)
        # settled: the servos hold the start angles and the joints sag below them under gravity (the
        # home qpos is that rest state); a given pose: the servos hold its joint angles
        ctrl = targets if not given else q[act_qadr]
        add(Edit("home", functools.partial(set_home, tuple(q.tolist()), tuple(np.asarray(ctrl).tolist()))))
    dt = float(model.opt.timestep)
    cp_id = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_NUMERIC, "control_period")
    if control_period is not None:
        substeps_of(float(control_period), dt, label)
        add(Edit("period", functools.partial(set_numeric, "control_period", float(control_period))))
    elif cp_id < 0:
        cp = max(1, int(round(DEFAULT_CONTROL_PERIOD / dt))) * dt
        notes.append(f"control_period {cp:g} s ({int(round(cp / dt))} steps of {dt:g} s; pass control_period=)")
        add(Edit("period", functools.partial(set_numeric, "control_period", cp)))
    _warn(label, "guessed", notes)

    # order the feet by leg label (rf, lf, rh, lh / r, l)
    model = _compile(spec, label)
    home_q = np.array(model.key_qpos[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_KEY, "home")], np.float64)
    chains = leg_chains(model, torso_id, names, home_q, act_joints, strict=True, label=label)
    rank = {n: i for i, n in enumerate(("rf", "lf", "rh", "lh", "r", "l"))}
    order = sorted(range(len(chains)), key=lambda i: (rank.get(chains[i].name, 99), i))
    origin = Origin(path=path, xml=xml, base=tuple(base), torso=torso_name, feet=tuple(names[i] for i in order))
    robot = build(source_name, origin, ())
    _check_mjx(robot.model, label)
    return robot


def _refuse_weak_home(model, label, start, targets, torso_id, start_height, low, tilt) -> None:
    """Raise: the given home pose falls (generic rule) under the model's own servos within
    :data:`HOME_CHECK_SECONDS`; the message gives the first factor of :data:`GAIN_FACTORS` whose
    servos (kp and kv scaled, on a copy of the model) hold it, if any."""
    holds = None
    for factor in GAIN_FACTORS:
        _, lo, ti = _settle(_scaled_model(model, factor), start, targets, HOME_CHECK_SECONDS, torso_id)
        if not _falls(lo, ti, start_height):
            holds = factor
            break
    measured = (f"within {HOME_CHECK_SECONDS:g} s under its own servos the trunk sank to {low:.3f} m (from "
                f"{start_height:.3f} m; a fall below {GENERIC_FALL_HEIGHT:g} x) and tilted up to {tilt:.0f} degrees "
                f"(a fall beyond {GENERIC_FALL_TILT_DEG:g})")
    remedy = (f"it holds with the servo gains x{holds:g}: pass servo_gain={holds:g} (kp and kv scaled) or stiffen "
              f"the model's <position> actuators" if holds is not None else
              f"not even servo gains x{GAIN_FACTORS[-1]:g} hold it: give a standing pose with home=")
    raise ValueError(f"{label}: the robot does not stand in its home pose: {measured}; {remedy}")


def _check_mjx(model: mujoco.MjModel, label: str) -> None:
    """Warn (a :class:`MjcfWarning`) if MJX refuses the model (a collision pair, sensor or
    actuator type it does not implement): the native backend still simulates it."""
    import io

    with contextlib.redirect_stdout(io.StringIO()):  # MJX prints a notice when its warp backend is absent
        from mujoco import mjx
    try:
        with _jax_cpu():
            mjx.put_model(model)
    except NotImplementedError as e:
        warnings.warn(f"from_mjcf({label}): MJX cannot simulate this model ({e}); the native backend can "
                      f"(Simulator(backend='native'), the default on a CPU)", MjcfWarning, stacklevel=3)


@contextlib.contextmanager
def _jax_cpu():
    """Place arrays on the host CPU (MJX's model check need not occupy an accelerator)."""
    import jax

    with jax.default_device(jax.devices("cpu")[0]):
        yield


@functools.lru_cache(maxsize=None)
def load(name: str) -> Robot:
    """Load ``models/{name}.xml`` as a :class:`Robot` (cached: the same object for the same name).

    A path to an MJCF file of one's own (``"my/robot.xml"``, anything ending in ``.xml`` or an
    existing file) is loaded with :func:`from_mjcf` and its defaults, so
    ``Simulator("my/robot.xml", ...)`` works too (cached by the path: after editing the file, call
    :func:`from_mjcf` or ``load.cache_clear()``).

    Raises
    ------
    ValueError
        If ``name`` is not one of :func:`available` nor an MJCF file, or the file breaks the
        conventions above.
    """
    names = available()
    if name not in names and (str(name).endswith(".xml") or os.path.isfile(str(name))):
        return from_mjcf(name)
    if name not in names:
        raise ValueError(f"unknown robot {name!r}; available: {', '.join(names) or '(none)'} "
                         f"(or a path to an MJCF file: robots.from_mjcf)")
    return build(name, models_dir() / f"{name}.xml", ())
