"""Tests of the robot models (models/*.xml) and mjxgait.robots.

Native MuJoCo for the physics (fast on a 2-core CPU); MJX only for put_model and a few steps.
"""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from mjxgait import robots

NAMES = robots.available()
QUADRUPEDS = [n for n in NAMES if robots.load(n).legs is not None]


def test_models_present():
    assert {"aibo_ers7", "sony_openr", "sony_ers110"} <= set(NAMES)


def test_unknown_name_raises():
    with pytest.raises(ValueError, match="aibo_ers7"):
        robots.load("no_such_robot")


@pytest.mark.parametrize("name", NAMES)
def test_load_fields(name):
    r = robots.load(name)
    assert robots.load(name) is r  # cached
    m = r.model
    assert r.name == name
    assert len(r.joint_names) == len(r.actuator_names) == m.nu
    assert r.default_pose.shape == r.joint_lower.shape == r.joint_upper.shape == (m.nu,)
    assert r.qpos0.shape == (m.nq,)
    assert np.all(r.joint_lower < r.joint_upper)
    assert np.all((r.default_pose >= r.joint_lower) & (r.default_pose <= r.joint_upper))
    assert r.substeps >= 1
    assert r.substeps * m.opt.timestep == pytest.approx(r.control_period, abs=1e-12)
    assert r.stand_height > 0
    assert r.torso_body == "torso"
    for g in r.foot_geoms:
        assert mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, g) >= 0
    # Position servos: ctrlrange equals the joint range.
    np.testing.assert_allclose(m.actuator_ctrlrange[:, 0], r.joint_lower)
    np.testing.assert_allclose(m.actuator_ctrlrange[:, 1], r.joint_upper)
    assert np.all(m.actuator_forcelimited) and np.all(m.actuator_forcerange[:, 1] > 0)


@pytest.mark.parametrize("name", QUADRUPEDS)
def test_quadruped_naming(name):
    r = robots.load(name)
    expected = tuple(f"{leg}_{j}" for leg in robots.LEGS for j in robots.JOINTS_PER_LEG)
    assert r.actuator_names == expected
    assert r.joint_names == expected
    assert r.foot_geoms == tuple(f"{leg}_paw" for leg in robots.LEGS)
    lg = r.legs
    np.testing.assert_array_equal(lg.sign_x, [1, 1, -1, -1])
    np.testing.assert_array_equal(lg.sign_y, [-1, 1, -1, 1])
    assert lg.hip_pos.shape == (4, 3) and lg.l1.shape == lg.l2.shape == (4,)
    assert np.all(lg.l1 > 0.03) and np.all(lg.l2 > 0.03) and lg.paw_radius > 0


def _eq5(t1, t2, t3, l1, l2):
    """rong2009 eq. 5: paw position in the canonical leg frame."""
    x = l2 * np.cos(t1) * np.sin(t3) + l2 * np.sin(t1) * np.cos(t2) * np.cos(t3) + l1 * np.sin(t1) * np.cos(t2)
    y = l1 * np.sin(t2) + l2 * np.sin(t2) * np.cos(t3)
    z = l2 * np.sin(t1) * np.sin(t3) - l2 * np.cos(t1) * np.cos(t2) * np.cos(t3) - l1 * np.cos(t1) * np.cos(t2)
    return np.stack([x, y, z], axis=-1)


@pytest.mark.parametrize("name", QUADRUPEDS)
def test_fk_matches_rong2009_eq5(name):
    """The MJCF leg chain, mapped to the canonical frame, is exactly rong2009 eq. 5 (what the IK inverts)."""
    r = robots.load(name)
    m, lg = r.model, r.legs
    d = mujoco.MjData(m)
    rng = np.random.default_rng(0)
    qadr = r.joint_qpos_adr()
    torso = m.body(r.torso_body).id
    sign = np.stack([lg.sign_x, lg.sign_y, np.ones(4)], axis=-1)
    for trial in range(50):
        q = rng.uniform(r.joint_lower, r.joint_upper)
        d.qpos[:] = r.qpos0
        if trial % 2:  # also with a displaced, rotated torso
            d.qpos[:3] += rng.normal(size=3) * 0.1
            quat = rng.normal(size=4)
            d.qpos[3:7] = quat / np.linalg.norm(quat)
        d.qpos[qadr] = q
        mujoco.mj_kinematics(m, d)
        rot = d.xmat[torso].reshape(3, 3)
        th = q.reshape(4, 3)
        expected = _eq5(th[:, 0], th[:, 1], th[:, 2], lg.l1, lg.l2)
        for i, leg in enumerate(robots.LEGS):
            paw = d.site(f"{leg}_paw").xpos
            hip = d.site(f"{leg}_hip").xpos
            p_torso = rot.T @ (paw - hip)
            np.testing.assert_allclose(p_torso * sign[i], expected[i], atol=1e-6, err_msg=f"{name} {leg}")
            # hip site is where LegGeometry says it is
            np.testing.assert_allclose(rot.T @ (hip - d.xpos[torso]), lg.hip_pos[i], atol=1e-9)
        # the paw geom is at the paw site
        for leg in robots.LEGS:
            np.testing.assert_allclose(d.geom(f"{leg}_paw").xpos, d.site(f"{leg}_paw").xpos, atol=1e-9)


@pytest.mark.parametrize("name", QUADRUPEDS)
def test_home_pose_paws_under_hips(name):
    r = robots.load(name)
    m, lg = r.model, r.legs
    d = mujoco.MjData(m)
    d.qpos[:] = r.qpos0
    mujoco.mj_kinematics(m, d)
    for leg in robots.LEGS:
        paw = d.site(f"{leg}_paw").xpos
        hip = d.site(f"{leg}_hip").xpos
        np.testing.assert_allclose(paw[:2], hip[:2], atol=1e-4)
        assert paw[2] == pytest.approx(lg.paw_radius, abs=2e-3)  # touching the floor
    depth = r.stand_height - lg.paw_radius - lg.hip_pos[:, 2]
    ratio = depth / (lg.l1 + lg.l2)
    assert np.all((ratio > 0.7) & (ratio < 0.9)), ratio


def _quat_tilt_deg(q):
    w, x, y, z = q / np.linalg.norm(q)
    up_z = 1.0 - 2.0 * (x * x + y * y)  # z component of the body z axis in the world
    return np.degrees(np.arccos(np.clip(up_z, -1.0, 1.0)))


@pytest.mark.parametrize("name", NAMES)
def test_stands_5s(name):
    r = robots.load(name)
    m = r.model
    d = mujoco.MjData(m)
    d.qpos[:] = r.qpos0
    d.ctrl[:] = r.default_pose
    torso = m.body(r.torso_body).id
    jnt = m.body_jntadr[torso]
    a = m.jnt_qposadr[jnt]
    xy0 = d.qpos[a : a + 2].copy()
    n = int(round(5.0 / m.opt.timestep))
    heights, tilts = [], []
    for _ in range(n):
        mujoco.mj_step(m, d)
        heights.append(d.qpos[a + 2])
        tilts.append(_quat_tilt_deg(d.qpos[a + 3 : a + 7]))
    assert np.all(np.isfinite(d.qpos))
    heights = np.asarray(heights)
    assert np.all(np.abs(heights - r.stand_height) < 0.1 * r.stand_height), (heights.min(), heights.max())
    assert np.linalg.norm(d.qpos[a : a + 2] - xy0) < 0.01
    assert max(tilts) < 5.0
    assert np.abs(d.qvel).max() < 0.05  # at rest


@pytest.mark.parametrize("name", NAMES)
def test_mjx_put_model(name):
    from mujoco import mjx

    mx = mjx.put_model(robots.load(name).model)
    assert mx.nu == robots.load(name).model.nu


@pytest.mark.slow
@pytest.mark.parametrize("name", NAMES)
def test_mjx_step_matches_native(name):
    """A few jitted mjx.step calls on the CPU: finite and equal to native MuJoCo (~10 s compile each)."""
    jax = pytest.importorskip("jax")
    from mujoco import mjx

    r = robots.load(name)
    mx = mjx.put_model(r.model)
    d = mujoco.MjData(r.model)
    d.qpos[:] = r.qpos0
    d.ctrl[:] = r.default_pose
    dx = mjx.put_data(r.model, d)
    step = jax.jit(mjx.step)
    for _ in range(5):
        dx = step(mx, dx)
    qpos = np.asarray(dx.qpos)
    assert np.all(np.isfinite(qpos))
    # agrees with native MuJoCo over the same steps
    for _ in range(5):
        mujoco.mj_step(r.model, d)
    np.testing.assert_allclose(qpos, d.qpos, atol=1e-4)


def test_aibo_ers7_mass_and_limb_lengths():
    """Public ERS-7 figures (DESIGN.md §4, models/README.md): 1.60 kg, l1 = 69.5 mm,
    l2 = 71.5 mm fore / 76.5 mm hind."""
    r = robots.load("aibo_ers7")
    assert float(np.sum(r.model.body_mass)) == pytest.approx(1.60, abs=1e-6)
    np.testing.assert_allclose(r.legs.l1, [0.0695] * 4, atol=1e-9)
    np.testing.assert_allclose(r.legs.l2, [0.0715, 0.0715, 0.0765, 0.0765], atol=1e-9)


def test_fidelity_settings():
    r = robots.load("aibo_ers7")
    fast, ref = robots.with_fidelity(r, "fast"), robots.with_fidelity(r, "reference")
    torso, paw = r.model.geom("torso").id, r.model.geom("rf_paw").id
    assert r.model.geom_contype[torso] == 1 and fast.model.geom_contype[torso] == 0  # the shipped model untouched
    assert fast.model.geom_contype[paw] == 1 and fast.model.geom_conaffinity[r.model.geom("floor").id] == 1
    assert (ref.model.opt.iterations, ref.model.opt.ls_iterations, ref.model.opt.tolerance) == (30, 50, 1e-10)
    assert robots.with_fidelity(r, "shipped") is r
    with pytest.raises(ValueError, match="unknown fidelity"):
        robots.with_fidelity(r, "turbo")


# --- variants: ordered MjSpec edits that compose (robots.with_edits, with_fidelity, terrain) ---------------


def _model_fields(m: mujoco.MjModel) -> dict[str, np.ndarray]:
    """Every array field of a compiled model, and the simulation options."""
    out = {f: getattr(m, f) for f in dir(m) if not f.startswith("_") and isinstance(getattr(m, f, None), np.ndarray)}
    for f in dir(m.opt):
        v = getattr(m.opt, f)
        if not f.startswith("_") and isinstance(v, (int, float, np.ndarray)):
            out[f"opt.{f}"] = np.asarray(v)
    return out


def _differing(a: mujoco.MjModel, b: mujoco.MjModel) -> set[str]:
    fa, fb = _model_fields(a), _model_fields(b)
    assert fa.keys() == fb.keys()
    return {k for k in fa if fa[k].shape != fb[k].shape or not np.array_equal(fa[k], fb[k])}


def test_fast_on_surface_keeps_the_torso_contact_off():
    from mjxgait import terrain

    r = robots.load("aibo_ers7")
    fast = robots.with_fidelity(r, "fast")
    wood = terrain.SURFACES["wood"]
    for v in (terrain.on_surface(fast, "wood"), robots.with_fidelity(terrain.on_surface(r, "wood"), "fast")):
        m = v.model
        assert m.geom_contype[m.geom("torso").id] == 0  # the fast setting survives the surface
        assert m.geom_contype[m.geom("rf_paw").id] == 1
        floor = m.geom("floor").id
        assert m.geom_friction[floor, 0] == pytest.approx(wood.friction)  # and the surface the setting
        np.testing.assert_allclose(m.geom_solref[floor], [wood.timeconst, wood.dampratio])
        assert _differing(m, fast.model) == {"geom_friction", "geom_solref"}  # nothing else changed
    assert r.model.geom_contype[r.model.geom("torso").id] == 1  # the shipped model untouched


def test_reference_on_surface_keeps_the_reference_solver():
    from mjxgait import terrain

    r = robots.load("aibo_ers7")
    ref = robots.with_fidelity(r, "reference")
    for v in (terrain.on_surface(ref, "tatami"), terrain.obstructed(ref, surface="tatami"),
              robots.with_fidelity(terrain.on_surface(r, "tatami"), "reference")):
        assert (v.model.opt.iterations, v.model.opt.ls_iterations, v.model.opt.tolerance) == (30, 50, 1e-10)
        assert v.model.geom_friction[v.model.geom("floor").id, 0] == pytest.approx(terrain.SURFACES["tatami"].friction)
    assert r.model.opt.iterations == 4


def test_fast_edit_matches_the_compiled_model_rule():
    """The fast setting as a spec edit switches off exactly the geoms the compiled-model rule does
    (every geom but the feet whose conaffinity is 0), on every shipped robot, and nothing else but
    what the compiler derives from geom_contype (the body's contype and the collision tree, which
    leaves out geoms that cannot collide; MJX and native MuJoCo find the same contacts either way)."""
    for name in NAMES:
        r = robots.load(name)
        fast = robots.with_fidelity(r, "fast")
        feet = {r.model.geom(g).id for g in r.foot_geoms}
        expected = np.array([0 if (g not in feet and r.model.geom_conaffinity[g] == 0) else r.model.geom_contype[g]
                             for g in range(r.model.ngeom)])
        np.testing.assert_array_equal(fast.model.geom_contype, expected, err_msg=name)
        derived = {"body_contype", "body_bvhadr", "body_bvhnum", "bvh_aabb", "bvh_child", "bvh_depth", "bvh_nodeid"}
        assert _differing(fast.model, r.model) <= {"geom_contype"} | derived, name


@pytest.mark.parametrize("fidelity", ["fast", "reference"])
def test_variants_compose_in_any_order(fidelity):
    import itertools
    import pickle

    from mjxgait import terrain

    steps = {
        "wood": lambda r: terrain.on_surface(r, "wood"),
        "rods": lambda r: terrain.obstructed(r, n_rods=4, spacing=0.1, surface="wood"),
        fidelity: lambda r: robots.with_fidelity(r, fidelity),
    }
    labels = {"wood": ["wood"], "rods": ["wood", "rods4_spacing0.1"], fidelity: [fidelity]}
    base = robots.load("sony_ers110")
    built = {}
    for order in itertools.permutations(steps):
        r = base
        for step in order:
            r = steps[step](r)
        assert r.name == "+".join(["sony_ers110"] + [lab for step in order for lab in labels[step]])  # in order
        assert r.edit_names == tuple(r.name.split("+")[1:]) and r.source == "sony_ers110"
        built[order] = r
    first, *others = built.values()
    assert sum(first.model.geom(i).name.startswith("rod") for i in range(first.model.ngeom)) == 4
    for r in others:
        assert _differing(r.model, first.model) == set(), r.name
    again = pickle.loads(pickle.dumps(first))  # a variant pickles (its edits too) and still composes
    assert again.name == first.name and again.rebuildable and _differing(again.spec().compile(), first.model) == set()
    # each variant's own change is in the composed model
    m = first.model
    assert m.geom_friction[m.geom("floor").id, 0] == pytest.approx(terrain.SURFACES["wood"].friction)
    assert m.geom_friction[m.geom("rod0").id, 0] == pytest.approx(terrain.SURFACES["wood"].friction)
    if fidelity == "fast":
        assert m.geom_contype[m.geom("torso").id] == 0 and m.geom_conaffinity[m.geom("rod0").id] == 1
    else:
        assert m.opt.iterations == 30


def test_with_edits_records_and_replays_edits():
    calls = []

    def heavier(spec):
        calls.append(spec)
        spec.geom("torso").mass = spec.geom("torso").mass * 1.5

    r = robots.load("aibo_ers7")
    heavy = robots.Edit("heavy_torso", heavier)
    a = robots.with_edits(r, heavy)
    b = robots.with_edits(a, robots.option_edit("newton2", iterations=2, ls_iterations=4))
    assert (r.name, a.name, b.name) == ("aibo_ers7", "aibo_ers7+heavy_torso", "aibo_ers7+heavy_torso+newton2")
    assert b.edits == (heavy, b.edits[1]) and b.edit_names == ("heavy_torso", "newton2")
    torso = r.model.body("torso").id
    extra = 0.5 * 0.8  # the torso box of models/aibo_ers7.xml weighs 0.8 kg
    assert b.model.body_mass[torso] == pytest.approx(r.model.body_mass[torso] + extra)  # the first edit replayed
    assert len(calls) == 2 and calls[0] is not calls[1]  # once per build, each time on a fresh spec
    assert (b.model.opt.iterations, b.model.opt.ls_iterations) == (2, 4)
    assert _differing(b.spec().compile(), b.model) == set()  # spec() rebuilds the model
    assert _differing(r.spec().compile(), r.model) == set() and r.edits == () and r.rebuildable
    assert robots.with_edits(r) is r and robots.load("aibo_ers7") is r
    with pytest.raises(ValueError, match="label"):
        robots.Edit("a+b", heavier)
    with pytest.raises(TypeError, match="Edit"):
        robots.with_edits(r, heavier)
    with pytest.raises(ValueError, match="no such simulation option"):
        robots.option_edit("bad", iterationz=3)


def test_a_model_swapped_in_memory_is_not_silently_dropped():
    import copy
    import dataclasses

    from mjxgait import terrain

    r = robots.load("aibo_ers7")
    m = copy.deepcopy(r.model)
    m.opt.iterations = 2
    swapped = dataclasses.replace(r, model=m, name="aibo_ers7+newton2")
    assert not swapped.rebuildable
    with pytest.raises(ValueError, match="replayed"):
        terrain.on_surface(swapped, "wood")
    with pytest.raises(ValueError, match="replayed"):
        robots.with_fidelity(swapped, "fast")


def test_native_data_cache_is_keyed_by_the_model():
    """Two models never share cached MjData (not even two copies of one model, which a cache keyed
    by sizes or by a recycled ``id()`` could confuse), and the cache does not keep models forever."""
    import copy
    import gc
    import weakref

    from mjxgait.sim import native_backend

    def xml(k):
        return "<mujoco><worldbody>" + '<body><freejoint/><geom size=".1"/></body>' * k + "</worldbody></mujoco>"

    a = mujoco.MjModel.from_xml_string(xml(1))
    twin = copy.copy(a)
    da, dt = native_backend._thread_datas(a, 2), native_backend._thread_datas(twin, 2)
    assert all(d.model is a for d in da) and all(d.model is twin for d in dt)
    assert native_backend._thread_datas(a, 2) is da  # reused for the same model
    dropped = []
    for i in range(3 * native_backend._DATA_MODELS):  # models created and let go, as variants are
        m = mujoco.MjModel.from_xml_string(xml(1 + i % 3))
        datas = native_backend._thread_datas(m, 2)
        assert len(datas) == 2 and all(d.model is m and d.qpos.shape == (m.nq,) for d in datas)
        dropped.append(weakref.ref(m))
        del m, datas
    gc.collect()
    assert len(native_backend._DATA) <= native_backend._DATA_MODELS
    assert sum(w() is not None for w in dropped) <= native_backend._DATA_MODELS  # the rest were freed
