"""The lima world: the integration setting of the MIPSD-like model, and the checks of the world the
verdicts rest on (issue 39; ``scripts/lima_world.py`` prints the tables).

**The model** (``models/simtwo_humanoid10_mipsd.xml``) is *MIPSD-like*: a P servo (AX-12 torque-speed
line) driving a motor rotor coupled to the link by a series spring-damper gearbox joint
(Lima et al. §2.2's motor inertia plus spring-damper). **No backlash and no omega_ref servo loop**:
the paper's gearbox backlash and its speed-reference loop are not modelled.

**Worlds** (:data:`WORLDS`, ``LimaConfig.world``):

* ``"shipped"``: the model as stored. For ``simtwo_humanoid10_mipsd``, ``implicitfast`` at 2 ms: MuJoCo's
  implicit integrators treat only velocity derivatives implicitly, so the gearbox springs (joint ``stiffness``)
  are integrated explicitly, and at 2 ms they are not converged: f(x0) = 0.1148 m, against 0.0818 m at 1 ms and
  0.0807 m at 0.5 ms (native MuJoCo). The study's stored runs were made here;
* ``"converged"``: ``implicitfast`` at 1 ms (8 physics steps per 8 ms control period, twice the
  shipped cost): f(x0) changes by 1.3 % between 1 ms and 0.5 ms (``tests/test_lima_world.py``).
  MJX steps it (Euler, RK4 and implicitfast are MJX's integrators). MuJoCo's ``discrete``
  integrator (implicit stiffness, ``M + hD + h^2 K``) is converged already at 2 ms (f(x0) 0.0814 m)
  but native only: MJX's ``step`` raises for it, so it is a cross-check, not a world;
* ``"fine"``: ``implicitfast`` at 0.5 ms, the convergence check's other timestep (a verdict that differs
  between it and ``"converged"`` is dt-dependent).

**The re-identified robot** (``simtwo_humanoid10_mipsd_1ms``, :data:`.config.REIDENTIFIED_ROBOT`): the same
model with the geometry, torso mass, gearbox stiffness and keyframe interval searched at 1 ms
(``scripts/lima_reidentify_probe.py``), its own timestep 1 ms (so ``"shipped"`` and ``"converged"`` are one
world for it); the decisive budgets run it.

Plain-MuJoCo checks (:func:`walk_record`, :func:`stand_time`, :func:`unloaded_share`): how long x0
stands, and how much of each sole's forward travel happens while the sole carries (almost) no
weight, i.e. in a step rather than a slide.
"""

from __future__ import annotations

import dataclasses

import mujoco
import numpy as np

from mjxgait import robots
from mjxgait.terrain import floor_id

#: the converged timestep, s (implicitfast; see the module docstring)
CONVERGED_TIMESTEP = 0.001
#: the convergence check's other timestep, s: half the converged one
FINE_TIMESTEP = CONVERGED_TIMESTEP / 2
#: a world's name -> the edit that makes it from the stored model (None: the model as stored)
WORLDS = {
    "shipped": None,
    "converged": robots.option_edit("converged", timestep=CONVERGED_TIMESTEP,
                                    integrator=mujoco.mjtIntegrator.mjINT_IMPLICITFAST),
    "fine": robots.option_edit("fine", timestep=FINE_TIMESTEP, integrator=mujoco.mjtIntegrator.mjINT_IMPLICITFAST),
}
#: a sole is unloaded when its floor contact carries less than this share of the robot's weight
UNLOADED_SHARE_OF_WEIGHT = 0.05


def in_world(robot: robots.Robot, world: str) -> robots.Robot:
    """The robot in one of :data:`WORLDS` (a new model; ``robot`` itself for ``"shipped"``)."""
    if world not in WORLDS:
        raise ValueError(f"unknown lima world {world!r}; choose from {tuple(WORLDS)}")
    edit = WORLDS[world]
    return robot if edit is None else robots.with_edits(robot, edit)


def floor_friction_edit(mu: float) -> robots.Edit:
    """The floor's sliding friction set to ``mu`` (the floor has contact priority, so its friction
    is the foot contacts')."""
    if not mu > 0:
        raise ValueError(f"floor_friction_edit: mu must be > 0, got {mu!r}")

    def edit(spec: mujoco.MjSpec) -> None:
        g = spec.geom("floor")
        g.friction = [mu, g.friction[1], g.friction[2]]

    return robots.Edit(f"floor_mu{mu:g}", edit)


def stiffness_edit(scale: float) -> robots.Edit:
    """Every gearbox spring's stiffness (joint ``stiffness`` > 0) scaled by ``scale``."""
    if not scale > 0:
        raise ValueError(f"stiffness_edit: scale must be > 0, got {scale!r}")

    def edit(spec: mujoco.MjSpec) -> None:
        for j in spec.joints:
            if j.name.endswith("_gearbox"):
                j.stiffness = j.stiffness * scale

    return robots.Edit(f"gearbox_k_x{scale:g}", edit)


@dataclasses.dataclass(frozen=True)
class WalkRecord:
    """One walk, sampled at every physics step (``k = 0 .. n``, time ``k * dt``).

    Attributes:
      dt: physics timestep, s.
      soles: (n + 1, 2, 3) the sole sites (left, right), world frame, m.
      load: (n + 1, 2) the normal force of each sole's floor contacts, N.
      tilt: (n + 1,) torso tilt from upright, rad.
      height: (n + 1,) torso height, m.
      weight: the robot's weight, N.
    """

    dt: float
    soles: np.ndarray
    load: np.ndarray
    tilt: np.ndarray
    height: np.ndarray
    weight: float


def walk_record(robot: robots.Robot, controls: np.ndarray) -> WalkRecord:
    """Walk ``controls`` ((steps, nu) servo targets, one row per control period, held for
    ``robot.substeps`` physics steps) from the rollout's initial state in a plain MuJoCo loop.
    Stops at the first non-finite state (the record then ends there)."""
    from mjxgait.sim.state import initial_state

    m = robot.model
    d = initial_state(robot, m, np.zeros(m.nv), mujoco.MjData(m))
    floor, feet = floor_id(m), [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, f) for f in ("left_foot", "right_foot")]
    sites = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, s) for s in ("left_sole", "right_sole")]
    torso = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "torso")
    n = controls.shape[0] * robot.substeps
    soles, load = np.zeros((n + 1, 2, 3)), np.zeros((n + 1, 2))
    tilt, height = np.zeros(n + 1), np.zeros(n + 1)
    f6 = np.zeros(6)

    def sample(k):
        soles[k] = d.site_xpos[sites]
        for i in range(d.ncon):
            c = d.contact[i]
            pair = {int(c.geom1), int(c.geom2)}
            if floor in pair:
                for s, g in enumerate(feet):
                    if g in pair:
                        mujoco.mj_contactForce(m, d, i, f6)
                        load[k, s] += f6[0]
        tilt[k] = np.arccos(np.clip(d.xmat[torso][8], -1.0, 1.0))
        height[k] = d.xpos[torso][2]

    # mj_step's forward pass computes positions and contact forces of the state it starts from:
    # sample them after it (the record of state k, under the servo targets applied in step k)
    k = 0
    for row in np.asarray(controls, np.float64):
        d.ctrl[:] = row
        for _ in range(robot.substeps):
            mujoco.mj_step(m, d)
            sample(k)
            k += 1
            if not np.all(np.isfinite(d.qpos)):
                return _record(m, soles[:k], load[:k], tilt[:k], height[:k])
    mujoco.mj_forward(m, d)
    sample(n)
    return _record(m, soles, load, tilt, height)


def _record(m, soles, load, tilt, height) -> WalkRecord:
    return WalkRecord(float(m.opt.timestep), soles, load, tilt, height, float(mujoco.mj_getTotalmass(m) * -m.opt.gravity[2]))


def stand_time(rec: WalkRecord, fall_tilt_deg: float, fall_height_m: float) -> float:
    """Seconds until the fall onset (torso tilt beyond ``fall_tilt_deg`` or lower than
    ``fall_height_m``; the simulator's rule), or the record's length when it never falls."""
    bad = (rec.tilt > np.deg2rad(fall_tilt_deg)) | (rec.height < fall_height_m)
    k = int(np.argmax(bad)) if bad.any() else len(bad) - 1
    return k * rec.dt


def support_distance(rec: WalkRecord, until_s: float) -> float:
    """Forward (x) displacement of the soles' midpoint from t = 0 to ``until_s`` (the fitness's
    centre of support before the fall rule; the walks start heading along +x)."""
    k = min(int(round(until_s / rec.dt)), len(rec.tilt) - 1)
    c = rec.soles[:, :, 0].mean(axis=1)
    return float(c[k] - c[0])


def unloaded_share(rec: WalkRecord, until_s: float, share_of_weight: float = UNLOADED_SHARE_OF_WEIGHT):
    """Per sole (left, right): the share of its forward travel (the sum of its positive x steps up
    to ``until_s``) made while its floor contact carries less than ``share_of_weight`` of the
    robot's weight, and the share made with no floor contact at all. (2,), (2,); nan for a sole that
    never moves forward."""
    k = min(int(round(until_s / rec.dt)), len(rec.tilt) - 1)
    dx = np.diff(rec.soles[: k + 1, :, 0], axis=0)  # (k, 2)
    fwd = np.clip(dx, 0.0, None)
    mid = 0.5 * (rec.load[:k] + rec.load[1: k + 1])  # the load over each step
    total = fwd.sum(axis=0)
    with np.errstate(invalid="ignore", divide="ignore"):
        light = (fwd * (mid < share_of_weight * rec.weight)).sum(axis=0) / total
        air = (fwd * (mid <= 0.0)).sum(axis=0) / total
    return light, air
