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

A robot of one's own: :func:`from_mjcf` takes any MJCF (a file, an XML string or a
``mujoco.MjSpec``) and finds what the conventions above would have named: the trunk (the body with
the free joint), the feet (leaf bodies of the trunk's subtree that touch the floor when the robot
stands) and the legs (:class:`LegChain`: the actuated joints on the chain from the trunk to each
foot); a standing pose from a ``home`` keyframe or found by letting the robot settle under its
servos; and it adds what a rollout reads (a contact sensor per foot, the ``home`` keyframe, the
``control_period``) and converts options MJX cannot simulate, with a :class:`MjcfWarning` naming
each. These additions are the robot's *base* edits, replayed before its :attr:`Robot.edits` on every
rebuild, so :func:`with_edits`, :func:`with_fidelity` and :mod:`mjxgait.terrain` work on it as on a
shipped model (an XML string or spec is kept in memory, never re-read from a file).
"""

from __future__ import annotations

import contextlib
import dataclasses
import functools
import os
import pathlib
import warnings
from collections.abc import Callable, Sequence

import mujoco
import numpy as np

from mjxgait.kinematics import LEG_SIGN_X, LEG_SIGN_Y, LEGS

__all__ = ["FIDELITIES", "JOINTS_PER_LEG", "LEGS", "Edit", "LegChain", "LegGeometry", "MjcfWarning", "Robot",
           "available", "describe", "fidelity_edit", "from_mjcf", "from_model", "load", "models_dir", "option_edit",
           "with_edits", "with_fidelity"]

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
class _Origin:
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
    _origin: _Origin | None = dataclasses.field(default=None, repr=False)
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


def _limits(model: mujoco.MjModel, joint_ids: list[int], actuator_ids: list[int], label) -> tuple[np.ndarray, np.ndarray]:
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
            raise ValueError(f"{label}: joint {_name(model, mujoco.mjtObj.mjOBJ_JOINT, j)!r} has no range and its actuator "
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


def _in_subtree(model: mujoco.MjModel, body: int, root: int) -> list[int] | None:
    """The bodies from ``root``'s child down to ``body`` (root excluded), or None if ``body`` is not
    below ``root``."""
    chain = []
    while body != root:
        if body == 0:
            return None
        chain.append(body)
        body = int(model.body_parentid[body])
    return chain[::-1]


def _leg_chains(model: mujoco.MjModel, torso_id: int, foot_geoms: Sequence[str], qpos0: np.ndarray,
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
        chain = _in_subtree(model, body, torso_id)
        joints = [] if chain is None else [j for b in chain for j in range(model.body_jntadr[b],
                                                                            model.body_jntadr[b] + model.body_jntnum[b])
                                           if j in act]
        if not joints:
            if strict:
                where = "is not below the trunk" if chain is None else "hangs on no actuated joint"
                raise ValueError(f"{label}: foot geom {g!r} {where}: it cannot be a leg's foot")
            return ()
        found.append({
            "foot_geom": g, "foot_body": _name(model, mujoco.mjtObj.mjOBJ_BODY, body),
            "joints": tuple(_name(model, mujoco.mjtObj.mjOBJ_JOINT, j) for j in joints),
            "actuators": tuple(act[j] for j in joints),
            "hip_pos": _frozen(rot.T @ (d.xanchor[joints[0]] - origin)),
            "foot_pos": _frozen(rot.T @ (d.geom_xpos[gid] - origin)),
            "axes": _frozen(np.stack([rot.T @ d.xaxis[j] for j in joints])),
        })
    names = _leg_names(np.stack([f["foot_pos"] for f in found]))
    return tuple(LegChain(name=n, **f) for n, f in zip(names, found, strict=True))


def from_model(name: str, model: mujoco.MjModel, path: pathlib.Path | None, *, source: str | None = None,
               edits: tuple[Edit, ...] | None = None, torso: str = "torso", foot_geoms: Sequence[str] | None = None,
               origin: _Origin | None = None) -> Robot:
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
    actuator_names = tuple(_name(model, mujoco.mjtObj.mjOBJ_ACTUATOR, i) for i in range(model.nu))
    joint_ids = []
    for i in range(model.nu):
        if model.actuator_trntype[i] != mujoco.mjtTrn.mjTRN_JOINT:
            raise ValueError(f"{label}: actuator {actuator_names[i]} does not drive a joint")
        joint_ids.append(int(model.actuator_trnid[i, 0]))
    joint_names = tuple(_name(model, mujoco.mjtObj.mjOBJ_JOINT, j) for j in joint_ids)

    key = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_KEY, "home")
    if key < 0:
        raise ValueError(f"{label}: no keyframe named 'home' (a model of your own: robots.from_mjcf finds a standing pose)")
    qpos0 = np.array(model.key_qpos[key], dtype=np.float64)
    default_pose = np.array(model.key_ctrl[key], dtype=np.float64)
    qadr = np.array([model.jnt_qposadr[j] for j in joint_ids], dtype=np.int64)
    if origin is None and not np.allclose(default_pose, qpos0[qadr], atol=1e-6):  # (from_mjcf: a settled pose sags)
        raise ValueError(f"{label}: home keyframe ctrl differs from its joint qpos")

    lower, upper = _limits(model, joint_ids, list(range(model.nu)), label)
    if np.any(default_pose < lower) or np.any(default_pose > upper):
        raise ValueError(f"{label}: home pose outside the joint limits")

    cp_id = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_NUMERIC, "control_period")
    if cp_id < 0:
        raise ValueError(f"{label}: missing <custom><numeric name='control_period'> (robots.from_mjcf adds one)")
    control_period = float(model.numeric_data[model.numeric_adr[cp_id]])
    substeps = _substeps(control_period, float(model.opt.timestep), label)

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
            for n in (_name(model, mujoco.mjtObj.mjOBJ_GEOM, g) for g in range(model.ngeom))
            if n.endswith("_paw") or n.endswith("_foot")
        )
    chains = _leg_chains(model, torso_id, foot_geoms, qpos0, joint_ids, strict=origin is not None, label=label)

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


def _substeps(control_period: float, timestep: float, label) -> int:
    ratio = control_period / timestep
    substeps = int(round(ratio))
    if substeps < 1 or abs(ratio - substeps) > 1e-6:
        raise ValueError(f"{label}: control_period {control_period} is not an integer multiple of timestep {timestep}")
    return substeps


def _spec(origin: pathlib.Path | _Origin, edits: tuple[Edit, ...]) -> mujoco.MjSpec:
    """The MJCF parsed into a fresh spec (a from_mjcf robot's base edits first), ``edits`` applied in order."""
    spec = origin.spec() if isinstance(origin, _Origin) else mujoco.MjSpec.from_file(str(origin))
    for e in edits:
        e.apply(spec)
    return spec


def _build(source: str, origin: pathlib.Path | _Origin, edits: tuple[Edit, ...]) -> Robot:
    """Compile ``origin`` with ``edits`` into a robot named ``source+edit+edit...``."""
    name = "+".join((source, *(e.name for e in edits)))
    label = origin.label if isinstance(origin, _Origin) else origin
    try:
        spec = _spec(origin, edits)
        model = spec.compile()
    except ValueError as e:  # malformed MJCF or an edit MuJoCo refuses: MuJoCo's message, with the file
        raise ValueError(f"robot {name!r}: MuJoCo cannot load {label}: {e}") from None
    if isinstance(origin, _Origin):
        return from_model(name, model, origin.path, source=source, edits=edits, torso=origin.torso,
                          foot_geoms=origin.feet, origin=origin)
    return from_model(name, model, origin, source=source, edits=edits)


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
    return _build(name, models_dir() / f"{name}.xml", ())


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
    return _build(robot.source, robot._origin or robot.path, robot.edits + tuple(edits))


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


# --------------------------------------------------------------------------------------------
# A robot of one's own: any MJCF
# --------------------------------------------------------------------------------------------

#: Control period chosen when an MJCF gives none (about 100 Hz, a whole number of physics steps).
DEFAULT_CONTROL_PERIOD = 0.01
#: Seconds a robot without a standing pose is let settle under its servos (:func:`from_mjcf`).
SETTLE_SECONDS = 2.0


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


def _to_position_servos(names: tuple[str, ...], kp: float, kv: float, spec: mujoco.MjSpec) -> None:
    for n in names:
        spec.actuator(n).set_to_position(kp=kp, kv=kv)


def _subtree(model: mujoco.MjModel, root: int) -> list[int]:
    return [b for b in range(model.nbody) if _in_subtree(model, b, root) is not None and b != root] + [root]


def _collides(model: mujoco.MjModel, g: int) -> bool:
    return bool(model.geom_contype[g] or model.geom_conaffinity[g])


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
        names = [_name(model, mujoco.mjtObj.mjOBJ_BODY, f) for f, s in zip(free, score, strict=True) if s == score[best]]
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


def _settle(model: mujoco.MjModel, qpos: np.ndarray, ctrl: np.ndarray, seconds: float) -> mujoco.MjData:
    d = mujoco.MjData(model)
    d.qpos[:] = qpos
    d.ctrl[:] = ctrl
    mujoco.mj_forward(model, d)
    for _ in range(int(round(seconds / model.opt.timestep))):
        mujoco.mj_step(model, d)
    mujoco.mj_forward(model, d)
    return d


def _touching(model: mujoco.MjModel, d: mujoco.MjData, floor: list[int], robot_geoms: set[int]) -> dict[int, float]:
    """Robot geom -> the deepest contact distance with a floor geom."""
    out: dict[int, float] = {}
    for c in d.contact[: d.ncon]:
        for a, b in ((c.geom1, c.geom2), (c.geom2, c.geom1)):
            if a in floor and b in robot_geoms and c.dist < 1e-3:
                out[int(b)] = min(out.get(int(b), np.inf), float(c.dist))
    return out


def _set_names(items: tuple[tuple[int, int, str], ...], spec: mujoco.MjSpec) -> None:
    """Name geoms: (body id, index among the body's geoms, new name); ``spec.bodies`` is in the
    compiled model's body order (depth first)."""
    for body, k, name in items:
        spec.bodies[body].geoms[k].name = name


def _name_body(old_index: int, name: str, spec: mujoco.MjSpec) -> None:
    spec.bodies[old_index].name = name


def _add_contact_sensors(geoms: tuple[str, ...], spec: mujoco.MjSpec) -> None:
    for g in geoms:
        spec.add_sensor(name=f"{g}_contact", type=mujoco.mjtSensor.mjSENS_CONTACT, objtype=mujoco.mjtObj.mjOBJ_GEOM,
                        objname=g, intprm=[1, 0, 1])  # data="found", no reduction, num=1


def _set_home(qpos: tuple[float, ...], ctrl: tuple[float, ...], spec: mujoco.MjSpec) -> None:
    key = spec.key("home")
    if key is None:
        key = spec.add_key(name="home")
    key.qpos, key.ctrl = list(qpos), list(ctrl)
    if len(key.qvel):
        key.qvel = [0.0] * len(key.qvel)


def _set_numeric(name: str, value: float, spec: mujoco.MjSpec) -> None:
    num = spec.numeric(name)
    if num is None:
        spec.add_numeric(name=name, data=[value])
    else:
        num.data = [value]


def _warn(label: str, what: str, notes: list[str]) -> None:
    if notes:
        warnings.warn(f"from_mjcf({label}): {what}: " + "; ".join(notes), MjcfWarning, stacklevel=3)


def from_mjcf(source, *, torso: str | None = None, feet: Sequence[str] | None = None, home=None,
              control_period: float | None = None, servo_kp: float | None = None, name: str | None = None) -> Robot:
    """A :class:`Robot` from any MJCF: a file path, an XML string or a ``mujoco.MjSpec``.

    What the shipped models name by convention is found from the model instead:

    * **trunk** — ``torso``, else the body with a free joint (the one carrying the most actuated
      joints if there are several);
    * **standing pose** — ``home``: a keyframe name, a full ``qpos`` (nq,), or joint angles (nu,)
      to settle from; None: the ``home`` keyframe if the model has one, else the pose found by
      lowering the robot onto the floor from its default configuration and letting it settle for
      :data:`SETTLE_SECONDS` under its servos, which hold the start angles (a :class:`MjcfWarning`
      says so). A robot that does not stand (tilts beyond 30°, sinks to a third of its height, or
      touches the floor with its trunk) is refused: give ``home``;
    * **feet** — ``feet``: geom or body names; None: the bodies of the trunk's subtree that touch
      the floor in the standing pose and have no touching descendant (the leaf ends of the legs),
      each with its touching geom (unnamed geoms are named ``{body}_foot``);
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
    (N m/rad) turns every other joint actuator into one (with damping ``0.05 * servo_kp``).

    Args:
      source: the MJCF (a path, an XML string starting with ``<``, or a ``mujoco.MjSpec``, which is
        kept as its XML, ``spec.to_xml()``: later changes to it do not reach the robot). Assets
        (meshes, textures) of a string or spec are looked up from the working directory; give the
        file's path to keep them relative to the file.
      torso, feet, home, control_period, servo_kp: see above.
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
            raise ValueError(f"{label}: actuator {_name(model, mujoco.mjtObj.mjOBJ_ACTUATOR, a) or a} does not drive a joint")
    not_servo = [a for a in range(model.nu) if not _is_position_servo(model, a)]
    if not_servo:
        names = tuple(_name(model, mujoco.mjtObj.mjOBJ_ACTUATOR, a) for a in not_servo)
        if servo_kp is None:
            raise ValueError(f"{label}: actuators {list(names)} are not position servos (ctrl = joint-angle target, "
                             f"<position kp=...>), which mjxgait's gaits command: pass servo_kp=... to convert them")
        if not all(names):
            raise ValueError(f"{label}: unnamed actuators cannot be converted to position servos: name them")
        add(Edit("servos", functools.partial(_to_position_servos, names, float(servo_kp), 0.05 * float(servo_kp))))
        converted.append(f"actuators {list(names)} -> position servos kp={servo_kp:g}")
        model = _compile(spec, label)
    _warn(label, "changed for MJX and mjxgait's position-servo gaits", converted)
    notes: list[str] = []

    torso_id = _find_torso(model, torso, label)
    if not _name(model, mujoco.mjtObj.mjOBJ_BODY, torso_id):
        add(Edit("trunk", functools.partial(_name_body, torso_id, "trunk")))
        model = _compile(spec, label)
    torso_name = _name(model, mujoco.mjtObj.mjOBJ_BODY, torso_id)
    free_adr = int(model.jnt_qposadr[model.body_jntadr[torso_id]])
    floor = _floor_geoms(model, label)
    body_set = set(_subtree(model, torso_id))
    robot_geoms = [g for g in range(model.ngeom) if model.geom_bodyid[g] in body_set and _collides(model, g)]
    if not robot_geoms:
        raise ValueError(f"{label}: no geom of the robot collides (contype/conaffinity 0): it cannot stand")
    act_joints = [int(model.actuator_trnid[a, 0]) for a in range(model.nu)]
    act_qadr = np.array([model.jnt_qposadr[j] for j in act_joints], dtype=np.int64)
    lower, upper = _limits(model, act_joints, list(range(model.nu)), label)

    # --- the standing pose ---
    key_id = -1
    if isinstance(home, str):
        key_id = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_KEY, home)
        if key_id < 0:
            keys = [_name(model, mujoco.mjtObj.mjOBJ_KEY, k) for k in range(model.nkey)]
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
    d = _settle(model, start, targets, settle_s)
    touching = _touching(model, d, floor, set(robot_geoms))
    up = d.xmat[torso_id].reshape(3, 3)[:, 2]
    tilt = float(np.degrees(np.arccos(np.clip(up[2], -1.0, 1.0))))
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
        return _name(model, mujoco.mjtObj.mjOBJ_BODY, b)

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
        ends = [b for b in sorted(bodies) if not any(o != b and _in_subtree(model, o, b) is not None for o in bodies)]
        if not ends:
            raise ValueError(f"{label}: no body touches the floor in the standing pose: pass feet=[...] (geom or body names)")
        foot_ids = [lowest([g for g in touching if model.geom_bodyid[g] == b]) for b in ends]
    if len(set(foot_ids)) != len(foot_ids):
        raise ValueError(f"{label}: a foot geom is named twice in feet=")

    names, renames, used = [], [], {_name(model, mujoco.mjtObj.mjOBJ_GEOM, g) for g in range(model.ngeom)}
    for g in foot_ids:
        n = _name(model, mujoco.mjtObj.mjOBJ_GEOM, g)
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
        add(Edit("feet", functools.partial(_set_names, tuple(renames))))
    missing = []
    for n in names:
        sid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SENSOR, f"{n}_contact")
        if sid < 0:
            missing.append(n)
    if missing:
        add(Edit("contact", functools.partial(_add_contact_sensors, tuple(missing))))

    # --- home keyframe and control period ---
    if key_id >= 0 and model.key_ctrl.size and np.allclose(model.key_ctrl[key_id], start[act_qadr], atol=1e-6) \
            and _name(model, mujoco.mjtObj.mjOBJ_KEY, key_id) == "home":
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
        add(Edit("home", functools.partial(_set_home, tuple(q.tolist()), tuple(np.asarray(ctrl).tolist()))))
    dt = float(model.opt.timestep)
    cp_id = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_NUMERIC, "control_period")
    if control_period is not None:
        _substeps(float(control_period), dt, label)
        add(Edit("period", functools.partial(_set_numeric, "control_period", float(control_period))))
    elif cp_id < 0:
        cp = max(1, int(round(DEFAULT_CONTROL_PERIOD / dt))) * dt
        notes.append(f"control_period {cp:g} s ({int(round(cp / dt))} steps of {dt:g} s; pass control_period=)")
        add(Edit("period", functools.partial(_set_numeric, "control_period", cp)))
    _warn(label, "guessed", notes)

    # order the feet by leg label (rf, lf, rh, lh / r, l)
    model = _compile(spec, label)
    home_q = np.array(model.key_qpos[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_KEY, "home")], np.float64)
    chains = _leg_chains(model, torso_id, names, home_q, act_joints, strict=True, label=label)
    rank = {n: i for i, n in enumerate(("rf", "lf", "rh", "lh", "r", "l"))}
    order = sorted(range(len(chains)), key=lambda i: (rank.get(chains[i].name, 99), i))
    origin = _Origin(path=path, xml=xml, base=tuple(base), torso=torso_name, feet=tuple(names[i] for i in order))
    robot = _build(source_name, origin, ())
    _check_mjx(robot.model, label)
    return robot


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
