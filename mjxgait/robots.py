"""Robot models: the MJCF files in ``models/`` and what the rest of mjxgait needs to know about them.

Every quadruped follows one convention (Rong et al. (2009) sec. 3, Fig. 1 and eq. 5; Hornby et al. (2005)
sec. II.A):

* legs in the order :data:`LEGS` = ``("rf", "lf", "rh", "lh")`` (right fore, left fore, right hind,
  left hind), everywhere;
* per leg three hinge joints, outer to inner: ``{leg}_rotator`` (pitch), ``{leg}_abductor`` (roll),
  ``{leg}_knee`` (pitch), driven by twelve position actuators of the same names, in the order
  ``rf_rotator, rf_abductor, rf_knee, lf_rotator, ..., lh_knee``;
* torso body ``torso`` with the free joint ``root``; a sphere geom ``{leg}_paw`` at each paw, a site
  ``{leg}_paw`` at the paw-sphere centre and a site ``{leg}_hip`` at the rotator-joint origin;
* SI units (m, rad, kg, s).

Canonical leg frame (the frame in which :mod:`mjxgait.kinematics` implements Rong et al. (2009) eq. 5):
origin at the rotator joint, ``x_c = sign_x * x_torso``, ``y_c = sign_y * y_torso``, ``z_c = z_torso`` (up), with
``sign_x = +1`` for fore and ``-1`` for hind legs and ``sign_y = +1`` for left and ``-1`` for right
legs. At zero joint angles the leg hangs straight down; positive rotator swings the paw towards
``+x_c``, positive abductor swings it outward, positive knee swings the lower limb towards ``+x_c``::

    x_c = l2 cos t1 sin t3 + l2 sin t1 cos t2 cos t3 + l1 sin t1 cos t2
    y_c = l1 sin t2 + l2 sin t2 cos t3
    z_c = l2 sin t1 sin t3 - l2 cos t1 cos t2 cos t3 - l1 cos t1 cos t2

Joint ranges in the files are therefore the same for all four legs (the hind-leg mirroring of the
Aibo's own joint convention is absorbed by ``sign_x``). ``tests/test_robots.py`` checks the model
against this formula numerically.

Everything here is derived from the MjModel (one source of truth): limb lengths from the body and site
positions, signs from the joint axes, limits from the joint ranges, the home pose from the ``home``
keyframe, the control period from the ``control_period`` custom numeric. Servo gains and torque
limits live only in the MJCF files; see ``models/README.md`` for the numbers and their sources.

Variants compose. A robot is its MJCF file plus an ordered tuple of :class:`Edit` s, each a named
function that changes a ``mujoco.MjSpec`` in place; :attr:`Robot.edits` records them and
:attr:`Robot.name` is derived from them (``"aibo_ers7+fast+wood"``). :func:`with_edits` appends edits:
it parses the file into a fresh spec, re-applies *all* the edits in order and compiles, so a second
variant of an already-varied robot keeps the first one (a physics setting of :func:`with_fidelity`,
a surface or obstacles of :mod:`mjxgait.terrain`, an :func:`option_edit`, any user :class:`Edit`)::

    r = with_fidelity(load("aibo_ers7"), "fast")
    r = mjxgait.terrain.on_surface(r, "wood")   # r.name == "aibo_ers7+fast+wood", torso still off
    r.spec()                                    # the file with both edits, compiles to r.model
"""

from __future__ import annotations

import dataclasses
import functools
import pathlib
from collections.abc import Callable

import mujoco
import numpy as np

from mjxgait.kinematics import LEG_SIGN_X, LEG_SIGN_Y, LEGS

__all__ = ["FIDELITIES", "JOINTS_PER_LEG", "LEGS", "Edit", "LegGeometry", "Robot", "available", "fidelity_edit",
           "from_model", "load", "models_dir", "option_edit", "with_edits", "with_fidelity"]

#: LEGS (right fore, left fore, right hind, left hind) and the leg signs are defined once, in
#: mjxgait.kinematics; every model is checked against them when loaded.
#: Joint names of one leg, outer to inner (Rong et al. (2009): rotator, abductor, knee).
JOINTS_PER_LEG: tuple[str, ...] = ("rotator", "abductor", "knee")


def _frozen(a: np.ndarray) -> np.ndarray:
    a = np.array(a, dtype=np.float64, copy=True)
    a.setflags(write=False)
    return a


@dataclasses.dataclass(frozen=True, eq=False)
class LegGeometry:
    """Leg geometry of a 3-DoF-per-leg quadruped, legs in :data:`LEGS` order.

    Attributes
    ----------
    hip_pos : np.ndarray
        (4, 3) rotator-joint origin (site ``{leg}_hip``) in the torso frame, m.
    l1 : np.ndarray
        (4,) upper limb: rotator origin to knee axis, m (Rong et al. (2009) Fig. 1 ``l_1``).
    l2 : np.ndarray
        (4,) lower limb: knee axis to the paw-sphere centre, m (Rong et al. (2009) Fig. 1 ``l_2``).
    sign_x : np.ndarray
        (4,) +1 for fore legs, -1 for hind legs (canonical ``x_c = sign_x * x``).
    sign_y : np.ndarray
        (4,) +1 for left legs, -1 for right legs (canonical ``y_c = sign_y * y``).
    paw_radius : float
        Radius of the paw spheres, m (the paw centre is ``paw_radius`` above the ground in contact).
    """

    hip_pos: np.ndarray
    l1: np.ndarray
    l2: np.ndarray
    sign_x: np.ndarray
    sign_y: np.ndarray
    paw_radius: float

    def to_canonical(self, p_torso: np.ndarray) -> np.ndarray:
        """Map paw positions (4, 3) in the torso frame to each leg's canonical frame."""
        p = np.asarray(p_torso, dtype=np.float64) - self.hip_pos
        return p * np.stack([self.sign_x, self.sign_y, np.ones(4)], axis=-1)

    def from_canonical(self, p_c: np.ndarray) -> np.ndarray:
        """Map paw positions (4, 3) in the canonical leg frames to the torso frame."""
        s = np.stack([self.sign_x, self.sign_y, np.ones(4)], axis=-1)
        return np.asarray(p_c, dtype=np.float64) * s + self.hip_pos


@dataclasses.dataclass(frozen=True)
class Edit:
    """One named change of a robot's ``mujoco.MjSpec``, a step of a robot variant.

    Attributes
    ----------
    name : str
        Short label, recorded in :attr:`Robot.name` (``"fast"``, ``"wood"``, ``"rods6"``): non-empty,
        no ``+`` and no whitespace. Give different changes different names.
    apply : Callable[[mujoco.MjSpec], None]
        Changes the spec in place. It is called again on a fresh spec each time a variant of the
        robot is built, so it must depend only on its arguments (no state of its own) and must not
        keep the spec. The built-in edits are ``functools.partial`` s of module functions, so a
        robot variant pickles.
    """

    name: str
    apply: Callable[[mujoco.MjSpec], None]

    def __post_init__(self):
        if not isinstance(self.name, str) or not self.name or "+" in self.name or any(c.isspace() for c in self.name):
            raise ValueError(f"Edit.name must be a non-empty label without '+' or whitespace, got {self.name!r}")
        if not callable(self.apply):
            raise TypeError(f"Edit.apply must be callable as apply(spec), got {type(self.apply).__name__}")


@dataclasses.dataclass(frozen=True, eq=False)
class Robot:
    """A robot model: ``models/{source}.xml`` with :attr:`edits` applied in order.

    The MjModel is shared (``load`` is cached): do not modify it in place. Build variants with
    :func:`with_edits` (or :func:`with_fidelity`, :func:`mjxgait.terrain.on_surface`, ...), which
    compile a new model. A robot whose ``model`` was swapped in memory (``dataclasses.replace``) has
    changes that are no edits: :func:`with_edits` and :meth:`spec` refuse it rather than drop them.

    Attributes
    ----------
    name : str
        Derived from the edits: the source name, then each edit's name, joined by ``+``
        (e.g. ``"aibo_ers7"``, ``"aibo_ers7+fast+wood"``).
    model : mujoco.MjModel
        The compiled model (native MuJoCo; ``mujoco.mjx.put_model`` it for MJX).
    joint_names : tuple[str, ...]
        Actuated joints, in actuator order.
    actuator_names : tuple[str, ...]
        Position actuators (servos), same order; ``ctrl`` holds joint-angle targets in rad.
    default_pose : np.ndarray
        (nu,) joint targets of the ``home`` keyframe (standing pose), rad.
    qpos0 : np.ndarray
        (nq,) ``home`` keyframe qpos (free joint position + quaternion, then joints).
    joint_lower, joint_upper : np.ndarray
        (nu,) joint limits of the actuated joints, rad (equal to the actuators' ctrlrange).
    control_period : float
        Servo-target update period, s (8 ms on the Aibos: Rong et al. (2009) sec. 4, Hornby et al. (2005)
        sec. II.A).
    substeps : int
        Physics steps per control period, ``control_period / model.opt.timestep`` (an integer).
    torso_body : str
        Name of the floating base body (``"torso"``).
    foot_geoms : tuple[str, ...]
        Paw sphere geoms in :data:`LEGS` order (the only leg geoms that collide, with the floor).
    stand_height : float
        Height of the torso origin above the floor in the home pose, m.
    legs : LegGeometry | None
        Leg geometry in the canonical convention; ``None`` for robots without 3-DoF legs.
    path : pathlib.Path
        The MJCF file.
    source : str
        Name of the unedited model (the file stem, ``"aibo_ers7"``).
    edits : tuple[Edit, ...]
        The edits applied to the file's spec, in order (``()`` for a shipped model).
    """

    name: str
    model: mujoco.MjModel
    joint_names: tuple[str, ...]
    actuator_names: tuple[str, ...]
    default_pose: np.ndarray
    qpos0: np.ndarray
    joint_lower: np.ndarray
    joint_upper: np.ndarray
    control_period: float
    substeps: int
    torso_body: str
    foot_geoms: tuple[str, ...]
    stand_height: float
    legs: LegGeometry | None
    path: pathlib.Path
    source: str = ""
    edits: tuple[Edit, ...] = ()
    # the model compiled from path + edits (None: not built from edits); compared with `model` by
    # identity to detect a model swapped in memory
    _edited_model: mujoco.MjModel | None = dataclasses.field(default=None, repr=False)

    @property
    def rebuildable(self) -> bool:
        """Whether :attr:`model` is exactly the file with :attr:`edits` (so :meth:`spec` and
        :func:`with_edits` can rebuild it)."""
        return self._edited_model is not None and self._edited_model is self.model

    def spec(self) -> mujoco.MjSpec:
        """A fresh, editable ``mujoco.MjSpec``: the MJCF file with :attr:`edits` applied in order
        (``spec().compile()`` gives a model equal to :attr:`model`).

        Raises
        ------
        ValueError
            If the robot is not :attr:`rebuildable`.
        """
        self._require_rebuildable()
        return _spec(self.path, self.edits)

    def _require_rebuildable(self) -> None:
        if not self.rebuildable:
            raise ValueError(
                f"robot {self.name!r}: its model is not {self.path.name} with its edits {self.edit_names} (it was "
                f"swapped in memory, e.g. by dataclasses.replace, or built by from_model): its changes cannot be "
                f"replayed; express them as robots.Edit s and use robots.with_edits")

    @property
    def edit_names(self) -> tuple[str, ...]:
        """Names of :attr:`edits`, in order."""
        return tuple(e.name for e in self.edits)

    @property
    def nu(self) -> int:
        """Number of actuators."""
        return len(self.actuator_names)

    @property
    def timestep(self) -> float:
        """Physics timestep, s."""
        return float(self.model.opt.timestep)

    def joint_qpos_adr(self) -> np.ndarray:
        """(nu,) qpos addresses of the actuated joints."""
        return np.array(
            [self.model.jnt_qposadr[self.model.joint(j).id] for j in self.joint_names], dtype=np.int64
        )

    def joint_dof_adr(self) -> np.ndarray:
        """(nu,) qvel addresses of the actuated joints."""
        return np.array(
            [self.model.jnt_dofadr[self.model.joint(j).id] for j in self.joint_names], dtype=np.int64
        )


def models_dir() -> pathlib.Path:
    """The MJCF folder: ``mjxgait/models`` in an installed wheel (the repository's ``models/`` is
    packaged there, see pyproject.toml), else the repository's ``models/`` (``mjxgait/../models``)."""
    here = pathlib.Path(__file__).resolve().parent
    packaged = here / "models"
    return packaged if packaged.is_dir() and any(packaged.glob("*.xml")) else here.parent / "models"


def available() -> tuple[str, ...]:
    """Names of the robot models (stems of ``models/*.xml``), sorted."""
    return tuple(sorted(p.stem for p in models_dir().glob("*.xml")))


def _name(model: mujoco.MjModel, obj: mujoco.mjtObj, i: int) -> str:
    return mujoco.mj_id2name(model, obj, i) or ""


def _leg_geometry(model: mujoco.MjModel, torso_id: int) -> LegGeometry | None:
    needed = [f"{leg}_{j}" for leg in LEGS for j in JOINTS_PER_LEG]
    for nm in needed:
        if mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, nm) < 0:
            return None
    for leg in LEGS:
        for obj in (mujoco.mjtObj.mjOBJ_SITE,):
            for s in (f"{leg}_hip", f"{leg}_paw"):
                if mujoco.mj_name2id(model, obj, s) < 0:
                    return None
        if mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, f"{leg}_paw") < 0:
            return None

    hip_pos, l1, l2, sx, sy, radii = [], [], [], [], [], []
    for leg in LEGS:
        rot = model.joint(f"{leg}_rotator")
        abd = model.joint(f"{leg}_abductor")
        knee = model.joint(f"{leg}_knee")
        hip_site = model.site(f"{leg}_hip")
        paw_site = model.site(f"{leg}_paw")
        paw_geom = model.geom(f"{leg}_paw")
        if int(hip_site.bodyid[0]) != torso_id:
            raise ValueError(f"site {leg}_hip must belong to the torso body")
        upper_body = int(rot.bodyid[0])
        lower_body = int(knee.bodyid[0])
        if int(abd.bodyid[0]) != upper_body or int(model.body_parentid[upper_body]) != torso_id:
            raise ValueError(f"{leg}: rotator and abductor must be on one child body of the torso")
        if int(model.body_parentid[lower_body]) != upper_body or int(paw_site.bodyid[0]) != lower_body:
            raise ValueError(f"{leg}: knee body must be the child of the upper limb and carry the paw")
        # Canonical convention: no rotated body frames; axes rotator/knee (0, -sign_x, 0), abductor (sign_y, 0, 0).
        for b in (upper_body, lower_body):
            if not np.allclose(model.body_quat[b], [1.0, 0.0, 0.0, 0.0], atol=1e-9):
                raise ValueError(f"{leg}: leg body frames must not be rotated")
        s_x = -float(np.round(model.jnt_axis[rot.id][1]))
        s_y = float(np.round(model.jnt_axis[abd.id][0]))
        if not (
            np.allclose(model.jnt_axis[rot.id], [0.0, -s_x, 0.0])
            and np.allclose(model.jnt_axis[knee.id], [0.0, -s_x, 0.0])
            and np.allclose(model.jnt_axis[abd.id], [s_y, 0.0, 0.0])
            and abs(s_x) == 1.0
            and abs(s_y) == 1.0
        ):
            raise ValueError(f"{leg}: joint axes do not follow the canonical leg convention")
        hp = np.array(model.site_pos[hip_site.id], dtype=np.float64)
        if not np.allclose(model.body_pos[upper_body], hp, atol=1e-9):
            raise ValueError(f"{leg}: site {leg}_hip must sit at the rotator joint origin")
        if not np.allclose(model.jnt_pos[rot.id], 0.0) or not np.allclose(model.jnt_pos[abd.id], 0.0):
            raise ValueError(f"{leg}: rotator/abductor must sit at the upper-limb body origin")
        if not np.allclose(model.jnt_pos[knee.id], 0.0):
            raise ValueError(f"{leg}: knee must sit at the lower-limb body origin")
        knee_pos = np.array(model.body_pos[lower_body], dtype=np.float64)
        paw_pos = np.array(model.site_pos[paw_site.id], dtype=np.float64)
        if not (np.allclose(knee_pos[:2], 0.0) and np.allclose(paw_pos[:2], 0.0)):
            raise ValueError(f"{leg}: the leg must hang straight down at zero joint angles")
        if np.sign(hp[0]) != s_x or np.sign(hp[1]) != s_y:
            raise ValueError(f"{leg}: hip position {hp} does not match fore/hind, left/right")
        hip_pos.append(hp)
        l1.append(-knee_pos[2])
        l2.append(-paw_pos[2])
        sx.append(s_x)
        sy.append(s_y)
        radii.append(float(model.geom_size[paw_geom.id][0]))
    if not np.allclose(radii, radii[0]):
        raise ValueError(f"paw radii differ between legs: {radii}")
    if not (np.array_equal(sx, LEG_SIGN_X) and np.array_equal(sy, LEG_SIGN_Y)):
        raise ValueError(f"leg signs read from the model (x {sx}, y {sy}) differ from the leg order "
                         f"{LEGS} of mjxgait.kinematics (x {LEG_SIGN_X.tolist()}, y {LEG_SIGN_Y.tolist()})")
    return LegGeometry(
        hip_pos=_frozen(np.stack(hip_pos)),
        l1=_frozen(l1),
        l2=_frozen(l2),
        sign_x=_frozen(sx),
        sign_y=_frozen(sy),
        paw_radius=float(radii[0]),
    )


def from_model(name: str, model: mujoco.MjModel, path: pathlib.Path, *, source: str | None = None,
               edits: tuple[Edit, ...] | None = None) -> Robot:
    """A :class:`Robot` from a compiled model that follows the conventions above.

    Args:
      name: the robot's name.
      model: the compiled model.
      path: the MJCF file it came from.
      source: name of the unedited model (default ``name``).
      edits: the edits that turn ``path`` into ``model``, in order (:func:`load` and
        :func:`with_edits` pass them). None (the default): the model's relation to the file is
        unknown, and the robot is not :attr:`Robot.rebuildable` (variants of it are refused).
    """
    torso_id = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "torso")
    if torso_id < 0:
        raise ValueError(f"{path}: no body named 'torso'")
    actuator_names = tuple(_name(model, mujoco.mjtObj.mjOBJ_ACTUATOR, i) for i in range(model.nu))
    joint_ids = []
    for i in range(model.nu):
        if model.actuator_trntype[i] != mujoco.mjtTrn.mjTRN_JOINT:
            raise ValueError(f"{path}: actuator {actuator_names[i]} does not drive a joint")
        joint_ids.append(int(model.actuator_trnid[i, 0]))
    joint_names = tuple(_name(model, mujoco.mjtObj.mjOBJ_JOINT, j) for j in joint_ids)

    key = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_KEY, "home")
    if key < 0:
        raise ValueError(f"{path}: no keyframe named 'home'")
    qpos0 = np.array(model.key_qpos[key], dtype=np.float64)
    default_pose = np.array(model.key_ctrl[key], dtype=np.float64)
    qadr = np.array([model.jnt_qposadr[j] for j in joint_ids])
    if not np.allclose(default_pose, qpos0[qadr], atol=1e-6):
        raise ValueError(f"{path}: home keyframe ctrl differs from its joint qpos")

    lower = np.array([model.jnt_range[j, 0] for j in joint_ids], dtype=np.float64)
    upper = np.array([model.jnt_range[j, 1] for j in joint_ids], dtype=np.float64)
    if np.any(default_pose < lower) or np.any(default_pose > upper):
        raise ValueError(f"{path}: home pose outside the joint limits")

    cp_id = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_NUMERIC, "control_period")
    if cp_id < 0:
        raise ValueError(f"{path}: missing <custom><numeric name='control_period'>")
    control_period = float(model.numeric_data[model.numeric_adr[cp_id]])
    ratio = control_period / float(model.opt.timestep)
    substeps = int(round(ratio))
    if substeps < 1 or abs(ratio - substeps) > 1e-6:
        raise ValueError(
            f"{path}: control_period {control_period} is not an integer multiple of timestep "
            f"{model.opt.timestep}"
        )

    torso_jnt = int(model.body_jntadr[torso_id])
    if torso_jnt < 0 or model.jnt_type[torso_jnt] != mujoco.mjtJoint.mjJNT_FREE:
        raise ValueError(f"{path}: torso must have a free joint")
    stand_height = float(qpos0[model.jnt_qposadr[torso_jnt] + 2])

    legs = _leg_geometry(model, torso_id)
    if legs is not None:
        foot_geoms = tuple(f"{leg}_paw" for leg in LEGS)
    else:
        foot_geoms = tuple(
            n
            for n in (_name(model, mujoco.mjtObj.mjOBJ_GEOM, g) for g in range(model.ngeom))
            if n.endswith("_paw") or n.endswith("_foot")
        )

    return Robot(
        name=name,
        model=model,
        joint_names=joint_names,
        actuator_names=actuator_names,
        default_pose=_frozen(default_pose),
        qpos0=_frozen(qpos0),
        joint_lower=_frozen(lower),
        joint_upper=_frozen(upper),
        control_period=control_period,
        substeps=substeps,
        torso_body="torso",
        foot_geoms=foot_geoms,
        stand_height=stand_height,
        legs=legs,
        path=path,
        source=name if source is None else source,
        edits=() if edits is None else tuple(edits),
        _edited_model=None if edits is None else model,
    )


def _spec(path: pathlib.Path, edits: tuple[Edit, ...]) -> mujoco.MjSpec:
    """The MJCF file parsed into a fresh spec, ``edits`` applied in order."""
    spec = mujoco.MjSpec.from_file(str(path))
    for e in edits:
        e.apply(spec)
    return spec


def _build(source: str, path: pathlib.Path, edits: tuple[Edit, ...]) -> Robot:
    """Compile ``path`` with ``edits`` into a robot named ``source+edit+edit...``."""
    name = "+".join((source, *(e.name for e in edits)))
    try:
        spec = _spec(path, edits)
        model = spec.compile()
    except ValueError as e:  # malformed MJCF or an edit MuJoCo refuses: MuJoCo's message, with the file
        raise ValueError(f"robot {name!r}: MuJoCo cannot load {path}: {e}") from None
    return from_model(name, model, path, source=source, edits=edits)


@functools.lru_cache(maxsize=None)
def load(name: str) -> Robot:
    """Load ``models/{name}.xml`` as a :class:`Robot` (cached: the same object for the same name).

    Raises
    ------
    ValueError
        If ``name`` is not one of :func:`available`, or the file breaks the conventions above.
    """
    names = available()
    if name not in names:
        raise ValueError(f"unknown robot {name!r}; available: {', '.join(names) or '(none)'}")
    return _build(name, models_dir() / f"{name}.xml", ())


def with_edits(robot: Robot, *edits: Edit) -> Robot:
    """The robot with ``edits`` applied after its own (a new compiled model; ``robot`` is untouched).

    The MJCF file is parsed into a fresh spec, ``robot.edits + edits`` are applied in that order
    and the spec is compiled: every earlier variant is kept. The name records the edits:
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
    return _build(robot.source, robot.path, robot.edits + tuple(edits))


def option_edit(name: str, **fields) -> Edit:
    """An :class:`Edit` that sets simulation options (``mjOption`` fields of ``spec.option``:
    ``iterations``, ``ls_iterations``, ``tolerance``, ``solver``, ``cone``, ...), e.g.
    ``option_edit("newton2", iterations=2, ls_iterations=4)``. Changing ``timestep`` must keep the
    control period an integer number of steps."""
    probe = mujoco.MjSpec().option
    unknown = sorted(k for k in fields if k.startswith("_") or not hasattr(probe, k))
    if unknown:
        raise ValueError(f"option_edit: no such simulation option(s) {unknown}")
    return Edit(name, functools.partial(_set_options, tuple(fields.items())))


def _set_options(items: tuple[tuple[str, object], ...], spec: mujoco.MjSpec) -> None:
    for k, v in items:
        setattr(spec.option, k, v)


def _feet_only(feet: frozenset[str], spec: mujoco.MjSpec) -> None:
    """The fast setting: every geom but ``feet`` stops colliding, except those that others collide
    with (conaffinity != 0: the floor, obstacles)."""
    for g in spec.geoms:
        if g.name not in feet and g.conaffinity == 0:
            g.contype = 0


#: Physics settings a robot can be simulated with (:func:`with_fidelity`).
FIDELITIES = ("shipped", "fast", "reference")


def fidelity_edit(robot: Robot, fidelity: str) -> Edit | None:
    """The :class:`Edit` of a physics setting of :data:`FIDELITIES` for ``robot`` (None for
    ``"shipped"``, which changes nothing); see :func:`with_fidelity`."""
    if fidelity not in FIDELITIES:
        raise ValueError(f"unknown fidelity {fidelity!r}; choose from {FIDELITIES}")
    if fidelity == "shipped":
        return None
    if fidelity == "reference":
        return option_edit("reference", iterations=30, ls_iterations=50, tolerance=1e-10)
    return Edit("fast", functools.partial(_feet_only, frozenset(robot.foot_geoms)))


def with_fidelity(robot: Robot, fidelity: str) -> Robot:
    """The robot under another physics setting (a new model; the given one is not touched).

    * ``"shipped"`` — no edit: the robot as given (``robot`` itself is returned);
    * ``"fast"`` — only the foot geoms collide (the torso's and every other body's contacts with
      the floor are switched off): for walking gaits the forward speed is unchanged against the
      converged reference (``scripts/fidelity.py``) and MJX steps faster. Falls are still detected
      (they are read from the torso's height and tilt, not from contacts), but a gait that drags
      its body along the floor is no longer stopped by it;
    * ``"reference"`` — a converged solver: 30 Newton iterations, 50 line-search iterations,
      tolerance 1e-10 (the yardstick of the fidelity study; slow).

    The setting is an :class:`Edit` (:func:`fidelity_edit`) added to the robot's others
    (:func:`with_edits`): a surface or obstacles applied before or after are kept.
    """
    edit = fidelity_edit(robot, fidelity)
    return robot if edit is None else with_edits(robot, edit)
