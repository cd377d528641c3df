"""Robot models: the record (:class:`Robot`, :class:`LegGeometry`, :class:`LegChain`, :class:`Edit`), the
shipped MJCF files (:func:`load`, :func:`available`, :func:`models_dir`) and what is derived from a compiled
model (:func:`from_model`). The conventions are in :mod:`mjxgait.robots`."""

from __future__ import annotations

import dataclasses
import pathlib
from collections.abc import Callable, Sequence

import mujoco
import numpy as np

from mjxgait.kinematics import LEG_SIGN_X, LEG_SIGN_Y, LEGS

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


@dataclasses.dataclass(frozen=True, eq=False)
class LegChain:
    """One leg found from the kinematic tree: the bodies and actuated joints from the trunk to a foot.

    Found for every robot whose feet are known (:func:`from_model`, :func:`from_mjcf`); read by the
    generic gaits (:mod:`mjxgait.gaits`). Positions and axes are in the trunk frame, in the home pose.

    Attributes
    ----------
    name : str
        ``"rf", "lf", "rh", "lh"`` for four legs (right fore, ..., as :data:`LEGS`), ``"r", "l"`` for
        two, ``"leg0", "leg1", ...`` otherwise.
    foot_geom : str
        The geom that touches the floor.
    foot_body : str
        Its body (a leaf of the kinematic tree, or the lowest body of the leg).
    joints : tuple[str, ...]
        Actuated joints on the chain, trunk outwards.
    actuators : tuple[int, ...]
        Index of each joint's actuator into ``ctrl`` (same order as ``joints``).
    hip_pos : np.ndarray
        (3,) anchor of the first joint, m.
    foot_pos : np.ndarray
        (3,) centre of the foot geom, m.
    axes : np.ndarray
        (J, 3) unit axis of each joint.
    """

    name: str
    foot_geom: str
    foot_body: str
    joints: tuple[str, ...]
    actuators: tuple[int, ...]
    hip_pos: np.ndarray
    foot_pos: np.ndarray
    axes: np.ndarray

    @property
    def side(self) -> float:
        """+1 for a left leg (foot at +y), -1 for a right one."""
        return 1.0 if self.foot_pos[1] >= 0 else -1.0


@dataclasses.dataclass(frozen=True, eq=False)
class Origin:
    """Where a :func:`from_mjcf` robot's spec comes from: a file (``path``) or MJCF text (``xml``),
    then ``base`` edits (the sensors, keyframe, option conversions from_mjcf added), and what
    :func:`from_model` is told (``torso``, ``feet``)."""

    path: pathlib.Path | None
    xml: str | None
    base: tuple[Edit, ...]
    torso: str
    feet: tuple[str, ...]

    def spec(self) -> mujoco.MjSpec:
        spec = mujoco.MjSpec.from_file(str(self.path)) if self.path is not None else mujoco.MjSpec.from_string(self.xml)
        for e in self.base:
            e.apply(spec)
        return spec

    @property
    def label(self) -> str:
        return self.path.name if self.path is not None else "<MJCF in memory>"


class MjcfWarning(UserWarning):
    """:func:`from_mjcf` changed the model (an MJX-incompatible option converted, an actuator made
    a position servo) or guessed something (the standing pose, the control period)."""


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
        (nu,) joint targets of the ``home`` keyframe (standing pose), rad. Equal to the keyframe's
        joint angles, except for a :func:`from_mjcf` robot whose pose was found by settling: there
        they are the servo targets it settled under, and the joints rest a little below them.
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
    path : pathlib.Path | None
        The MJCF file (None for a :func:`from_mjcf` robot made from an XML string or a spec).
    source : str
        Name of the unedited model (the file stem, ``"aibo_ers7"``).
    edits : tuple[Edit, ...]
        The edits applied to the file's spec, in order (``()`` for a shipped model).
    chains : tuple[LegChain, ...]
        The legs found from the kinematic tree, one per foot geom, in the order of
        :attr:`foot_geoms` (``()`` where a foot is not below the torso in the tree).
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
    path: pathlib.Path | None
    source: str = ""
    edits: tuple[Edit, ...] = ()
    chains: tuple[LegChain, ...] = ()
    # a from_mjcf robot's file or XML text and its base edits (None: the shipped-model path)
    _origin: Origin | None = dataclasses.field(default=None, repr=False)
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
        return _spec(self._origin or self.path, self.edits)

    def _require_rebuildable(self) -> None:
        if not self.rebuildable:
            raise ValueError(
                f"robot {self.name!r}: its model is not {self._label} with its edits {self.edit_names} (it was "
                f"swapped in memory, e.g. by dataclasses.replace, or built by from_model): its changes cannot be "
                f"replayed; express them as robots.Edit s and use robots.with_edits")

    @property
    def _label(self) -> str:
        return self._origin.label if self._origin is not None else (self.path.name if self.path else "its MJCF")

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
    here = pathlib.Path(__file__).resolve().parent.parent  # mjxgait/
    packaged = here / "models"
    return packaged if packaged.is_dir() and any(packaged.glob("*.xml")) else here.parent / "models"


def available() -> tuple[str, ...]:
    """Names of the robot models (stems of ``models/*.xml``), sorted."""
    return tuple(sorted(p.stem for p in models_dir().glob("*.xml")))


def object_name(model: mujoco.MjModel, obj: mujoco.mjtObj, i: int) -> str:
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


def joint_limits(model: mujoco.MjModel, joint_ids: list[int], actuator_ids: list[int], label) -> tuple[np.ndarray, np.ndarray]:
    """(nu,) lower and upper limit of each actuated joint: its range, else its actuator's ctrlrange,
    else (an unlimited hinge) one full turn, [-pi, pi]."""
    lower, upper = [], []
    for j, a in zip(joint_ids, actuator_ids, strict=True):
        if model.jnt_limited[j]:
            lo, hi = model.jnt_range[j]
        elif model.actuator_ctrllimited[a]:
            lo, hi = model.actuator_ctrlrange[a]
        elif model.jnt_type[j] == mujoco.mjtJoint.mjJNT_HINGE:
            lo, hi = -np.pi, np.pi
        else:
            raise ValueError(f"{label}: joint {object_name(model, mujoco.mjtObj.mjOBJ_JOINT, j)!r} has no range and its actuator "
                             f"no ctrlrange: give it one (the gaits' parameter bounds come from the joint ranges)")
        lower.append(lo)
        upper.append(hi)
    return np.asarray(lower, np.float64), np.asarray(upper, np.float64)


def _leg_names(foot_pos: np.ndarray) -> tuple[str, ...]:
    """Labels of feet at ``foot_pos`` (n, 3) in the trunk frame: :data:`LEGS` for four feet two
    fore (+x) and two hind, each pair one left (+y) and one right; ``"r", "l"`` for two; else
    ``"leg0", ...``."""
    n = len(foot_pos)
    c = foot_pos.mean(axis=0) if n else np.zeros(3)
    if n == 2 and foot_pos[0, 1] != foot_pos[1, 1]:
        return tuple("l" if p[1] > c[1] else "r" for p in foot_pos)
    if n == 4:
        order = np.argsort(-foot_pos[:, 0])  # fore first
        fore, hind = order[:2], order[2:]
        if foot_pos[fore, 0].min() > foot_pos[hind, 0].max():
            names = [""] * 4
            for pair, end in ((fore, "f"), (hind, "h")):
                a, b = pair
                if foot_pos[a, 1] == foot_pos[b, 1]:
                    break
                left, right = (a, b) if foot_pos[a, 1] > foot_pos[b, 1] else (b, a)
                names[left], names[right] = "l" + end, "r" + end
            else:
                return tuple(names)
    return tuple(f"leg{i}" for i in range(n))


def in_subtree(model: mujoco.MjModel, body: int, root: int) -> list[int] | None:
    """The bodies from ``root``'s child down to ``body`` (root excluded), or None if ``body`` is not
    below ``root``."""
    chain = []
    while body != root:
        if body == 0:
            return None
        chain.append(body)
        body = int(model.body_parentid[body])
    return chain[::-1]


def leg_chains(model: mujoco.MjModel, torso_id: int, foot_geoms: Sequence[str], qpos0: np.ndarray,
                joint_ids: list[int], *, strict: bool = False, label="") -> tuple[LegChain, ...]:
    """The :class:`LegChain` of each foot geom (in the home pose ``qpos0``); ``()`` if a foot is not
    below the torso or hangs on no actuated joint (``strict``: a ValueError naming it)."""
    if not foot_geoms:
        return ()
    d = mujoco.MjData(model)
    d.qpos[:] = qpos0
    mujoco.mj_kinematics(model, d)
    rot, origin = d.xmat[torso_id].reshape(3, 3), d.xpos[torso_id]
    act = {j: i for i, j in enumerate(joint_ids)}
    found = []
    for g in foot_geoms:
        gid = model.geom(g).id
        body = int(model.geom_bodyid[gid])
        chain = in_subtree(model, body, torso_id)
        joints = [] if chain is None else [j for b in chain for j in range(model.body_jntadr[b],
                                                                            model.body_jntadr[b] + model.body_jntnum[b])
                                           if j in act]
        if not joints:
            if strict:
                where = "is not below the trunk" if chain is None else "hangs on no actuated joint"
                raise ValueError(f"{label}: foot geom {g!r} {where}: it cannot be a leg's foot")
            return ()
        found.append({
            "foot_geom": g, "foot_body": object_name(model, mujoco.mjtObj.mjOBJ_BODY, body),
            "joints": tuple(object_name(model, mujoco.mjtObj.mjOBJ_JOINT, j) for j in joints),
            "actuators": tuple(act[j] for j in joints),
            "hip_pos": _frozen(rot.T @ (d.xanchor[joints[0]] - origin)),
            "foot_pos": _frozen(rot.T @ (d.geom_xpos[gid] - origin)),
            "axes": _frozen(np.stack([rot.T @ d.xaxis[j] for j in joints])),
        })
    names = _leg_names(np.stack([f["foot_pos"] for f in found]))
    return tuple(LegChain(name=n, **f) for n, f in zip(names, found, strict=True))


def from_model(name: str, model: mujoco.MjModel, path: pathlib.Path | None, *, source: str | None = None,
               edits: tuple[Edit, ...] | None = None, torso: str = "torso", foot_geoms: Sequence[str] | None = None,
               origin: Origin | None = None) -> Robot:
    """A :class:`Robot` from a compiled model that follows the conventions above.

    Args:
      name: the robot's name.
      model: the compiled model.
      path: the MJCF file it came from (None: not from a file).
      source: name of the unedited model (default ``name``).
      edits: the edits that turn ``path`` into ``model``, in order (:func:`load` and
        :func:`with_edits` pass them). None (the default): the model's relation to the file is
        unknown, and the robot is not :attr:`Robot.rebuildable` (variants of it are refused).
      torso: the floating base body (the conventions name it ``"torso"``; :func:`from_mjcf` finds it).
      foot_geoms: the foot geoms (default: the ``{leg}_paw`` geoms of a canonical quadruped, else
        every geom named ``*_paw`` or ``*_foot``).
      origin: internal (a :func:`from_mjcf` robot's source).
    """
    label = path if path is not None else (origin.label if origin is not None else name)
    torso_id = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, torso)
    if torso_id < 0:
        hint = "" if origin is not None else " (a model of your own: robots.from_mjcf finds its trunk)"
        raise ValueError(f"{label}: no body named {torso!r}{hint}")
    actuator_names = tuple(object_name(model, mujoco.mjtObj.mjOBJ_ACTUATOR, i) for i in range(model.nu))
    joint_ids = []
    for i in range(model.nu):
        if model.actuator_trntype[i] != mujoco.mjtTrn.mjTRN_JOINT:
            raise ValueError(f"{label}: actuator {actuator_names[i]} does not drive a joint")
        joint_ids.append(int(model.actuator_trnid[i, 0]))
    joint_names = tuple(object_name(model, mujoco.mjtObj.mjOBJ_JOINT, j) for j in joint_ids)

    key = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_KEY, "home")
    if key < 0:
        raise ValueError(f"{label}: no keyframe named 'home' (a model of your own: robots.from_mjcf finds a standing pose)")
    qpos0 = np.array(model.key_qpos[key], dtype=np.float64)
    default_pose = np.array(model.key_ctrl[key], dtype=np.float64)
    qadr = np.array([model.jnt_qposadr[j] for j in joint_ids], dtype=np.int64)
    if origin is None and not np.allclose(default_pose, qpos0[qadr], atol=1e-6):  # (from_mjcf: a settled pose sags)
        raise ValueError(f"{label}: home keyframe ctrl differs from its joint qpos")

    lower, upper = joint_limits(model, joint_ids, list(range(model.nu)), label)
    if np.any(default_pose < lower) or np.any(default_pose > upper):
        raise ValueError(f"{label}: home pose outside the joint limits")

    cp_id = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_NUMERIC, "control_period")
    if cp_id < 0:
        raise ValueError(f"{label}: missing <custom><numeric name='control_period'> (robots.from_mjcf adds one)")
    control_period = float(model.numeric_data[model.numeric_adr[cp_id]])
    substeps = substeps_of(control_period, float(model.opt.timestep), label)

    torso_jnt = int(model.body_jntadr[torso_id])
    if torso_jnt < 0 or model.jnt_type[torso_jnt] != mujoco.mjtJoint.mjJNT_FREE:
        raise ValueError(f"{label}: torso must have a free joint")
    stand_height = float(qpos0[model.jnt_qposadr[torso_jnt] + 2])

    legs = _leg_geometry(model, torso_id) if torso == "torso" else None
    if foot_geoms is not None:
        foot_geoms = tuple(foot_geoms)
    elif legs is not None:
        foot_geoms = tuple(f"{leg}_paw" for leg in LEGS)
    else:
        foot_geoms = tuple(
            n
            for n in (object_name(model, mujoco.mjtObj.mjOBJ_GEOM, g) for g in range(model.ngeom))
            if n.endswith("_paw") or n.endswith("_foot")
        )
    chains = leg_chains(model, torso_id, foot_geoms, qpos0, joint_ids, strict=origin is not None, label=label)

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
        torso_body=torso,
        foot_geoms=foot_geoms,
        stand_height=stand_height,
        legs=legs,
        path=path,
        source=name if source is None else source,
        edits=() if edits is None else tuple(edits),
        chains=chains,
        _origin=origin,
        _edited_model=None if edits is None else model,
    )


def substeps_of(control_period: float, timestep: float, label) -> int:
    ratio = control_period / timestep
    substeps = int(round(ratio))
    if substeps < 1 or abs(ratio - substeps) > 1e-6:
        raise ValueError(f"{label}: control_period {control_period} is not an integer multiple of timestep {timestep}")
    return substeps


def _spec(origin: pathlib.Path | Origin, edits: tuple[Edit, ...]) -> mujoco.MjSpec:
    """The MJCF parsed into a fresh spec (a from_mjcf robot's base edits first), ``edits`` applied in order."""
    spec = origin.spec() if isinstance(origin, Origin) else mujoco.MjSpec.from_file(str(origin))
    for e in edits:
        e.apply(spec)
    return spec


def build(source: str, origin: pathlib.Path | Origin, edits: tuple[Edit, ...]) -> Robot:
    """Compile ``origin`` with ``edits`` into a robot named ``source+edit+edit...``."""
    name = "+".join((source, *(e.name for e in edits)))
    label = origin.label if isinstance(origin, Origin) else origin
    try:
        spec = _spec(origin, edits)
        model = spec.compile()
    except ValueError as e:  # malformed MJCF or an edit MuJoCo refuses: MuJoCo's message, with the file
        raise ValueError(f"robot {name!r}: MuJoCo cannot load {label}: {e}") from None
    if isinstance(origin, Origin):
        return from_model(name, model, origin.path, source=source, edits=edits, torso=origin.torso,
                          foot_geoms=origin.feet, origin=origin)
    return from_model(name, model, origin, source=source, edits=edits)


def describe(robot: Robot) -> str:
    """A few lines on what a robot is made of: trunk, feet, legs (joints trunk outwards), home
    height and control period (what :func:`from_mjcf` found)."""
    lines = [(f"{robot.name}: trunk {robot.torso_body!r}, {robot.nu} servos, stands at {robot.stand_height:.3f} m, "
              f"control period {robot.control_period:g} s ({robot.substeps} steps of {robot.timestep:g} s)")]
    for c in robot.chains:
        lines.append(f"  leg {c.name}: foot {c.foot_geom!r} (body {c.foot_body!r}), joints {', '.join(c.joints)}")
    if not robot.chains:
        lines.append(f"  feet {list(robot.foot_geoms)} (no leg chains)")
    return "\n".join(lines)
