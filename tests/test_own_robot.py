"""A robot of one's own: robots.from_mjcf on a quadruped no paper uses (tests/data/user_quadruped.xml),
the generic gaits (gaits.cpg_gait, gaits.keyframe_gait), terrain on it, and headless rendering in
either import order."""

import os
import pathlib
import subprocess
import sys
import textwrap
import warnings

import jax
import jax.numpy as jnp
import mujoco
import numpy as np
import pytest

import mjxgait as mg
from mjxgait import robots, terrain
from mjxgait.sim import channels

pytestmark = pytest.mark.filterwarnings("ignore::mjxgait.robots.MjcfWarning")  # pytest.warns still sees them

DATA = pathlib.Path(__file__).parent / "data"
USER_XML = DATA / "user_quadruped.xml"
LEGS = ("rf", "lf", "rh", "lh")
FEET = {"rf": "FR_calf", "lf": "FL_calf", "rh": "RR_calf", "lh": "RL_calf"}


def _load(source=USER_XML, **kw):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", robots.MjcfWarning)
        return robots.from_mjcf(source, **kw)


@pytest.fixture(scope="module")
def user():
    return _load()


# --- discovery -----------------------------------------------------------------------------------

def test_finds_trunk_feet_and_legs(user):
    r = user
    assert r.torso_body == "base_link" and r.source == "user_quadruped" and r.edits == () and r.rebuildable
    assert [c.name for c in r.chains] == list(LEGS)
    for c in r.chains:
        prefix = FEET[c.name][:2]
        assert c.foot_body == FEET[c.name]
        assert c.joints == (f"{prefix}_hip_joint", f"{prefix}_thigh_joint", f"{prefix}_calf_joint")  # trunk outwards
        assert [r.actuator_names[a] for a in c.actuators] == [f"{prefix}_hip", f"{prefix}_thigh", f"{prefix}_calf"]
        assert np.sign(c.foot_pos[0]) == (1 if c.name.endswith("f") else -1)
        assert np.sign(c.foot_pos[1]) == (1 if c.name.startswith("l") else -1) == c.side
    # the unnamed foot spheres were named and given the contact sensor a rollout reads
    assert r.foot_geoms == tuple(c.foot_geom for c in r.chains) == tuple(f"{FEET[leg]}_foot" for leg in LEGS)
    channels.foot_contact_sensor_check(r)
    for g in r.foot_geoms:
        assert r.model.geom_type[r.model.geom(g).id] == mujoco.mjtGeom.mjGEOM_SPHERE
    # MJX options, the control period, the joint limits
    assert r.model.opt.cone == mujoco.mjtCone.mjCONE_PYRAMIDAL
    assert r.control_period == pytest.approx(0.01) and r.substeps == 5
    np.testing.assert_allclose(r.joint_lower[:3], [-0.6, -1.2, -0.9])
    np.testing.assert_allclose(r.joint_upper[:3], [0.6, 1.2, 0.9])
    from mujoco import mjx

    mjx.put_model(r.model)


def test_the_settled_home_pose_stands_still(user):
    """No keyframe: the pose found by settling is a rest pose of the servos (the feet on the floor,
    the trunk level, nothing moving when the servos hold it)."""
    r, m = user, user.model
    assert 0.2 < r.stand_height < 0.3
    d = mujoco.MjData(m)
    d.qpos[:], d.ctrl[:] = r.qpos0, r.default_pose
    mujoco.mj_forward(m, d)
    for g in r.foot_geoms:  # each foot sphere on the floor
        assert d.geom(g).xpos[2] == pytest.approx(m.geom_size[m.geom(g).id, 0], abs=2e-3)
    for _ in range(500):  # 1 s
        mujoco.mj_step(m, d)
    assert np.linalg.norm(d.qpos[:3] - r.qpos0[:3]) < 2e-3
    assert np.abs(d.qpos[7:] - r.qpos0[7:]).max() < 0.01


def test_conversions_and_guesses_are_warned():
    with pytest.warns(robots.MjcfWarning) as rec:
        robots.from_mjcf(USER_XML)
    text = " | ".join(str(w.message) for w in rec)
    assert "cone elliptic -> pyramidal" in text
    assert "settling" in text and "control_period 0.01" in text


def test_string_spec_and_file_give_the_same_robot(user):
    xml = USER_XML.read_text()
    spec = mujoco.MjSpec.from_file(str(USER_XML))
    for r in (_load(xml), _load(spec)):
        assert r.foot_geoms == user.foot_geoms and r.torso_body == user.torso_body and r.path is None
        np.testing.assert_allclose(r.qpos0, user.qpos0, atol=1e-5)
    # feet given by body or geom name, and the control period
    by_body = _load(feet=[FEET[leg] for leg in LEGS], control_period=0.02)
    assert by_body.foot_geoms == user.foot_geoms
    assert by_body.control_period == pytest.approx(0.02) and by_body.substeps == 10


def test_a_shipped_model_through_from_mjcf_is_the_shipped_robot():
    shipped = robots.load("aibo_ers7")
    path = robots.models_dir() / "aibo_ers7.xml"
    for r in (_load(path), _load(path, feet=["lf_paw", "rh_paw", "rf_paw", "lh_paw"])):
        assert r.torso_body == "torso" and r.foot_geoms == shipped.foot_geoms  # ordered rf, lf, rh, lh
        np.testing.assert_array_equal(r.qpos0, shipped.qpos0)
        np.testing.assert_array_equal(r.default_pose, shipped.default_pose)
        assert r.control_period == shipped.control_period


def test_a_robot_of_ones_own_pickles_and_rebuilds(user):
    import pickle

    again = pickle.loads(pickle.dumps(terrain.on_surface(_load(USER_XML.read_text()), "tatami")))
    assert again.name == "user_quadruped+tatami" and again.rebuildable and again.foot_geoms == user.foot_geoms
    assert robots.with_fidelity(again, "fast").name == "user_quadruped+tatami+fast"


def test_in_memory_changes_are_kept_by_terrain_and_fidelity():
    """A spec changed in memory (never written to a file) keeps its change through every variant."""
    spec = mujoco.MjSpec.from_file(str(USER_XML))
    spec.body("base_link").geoms[0].mass = 5.0  # heavier trunk
    r = _load(spec, name="heavy")
    trunk = r.model.body("base_link").id
    assert r.model.body_mass[trunk] == pytest.approx(5.2)
    for v in (terrain.on_surface(r, "wood"), robots.with_fidelity(terrain.obstructed(r, n_rods=2), "fast")):
        m = v.model
        assert m.body_mass[trunk] == pytest.approx(5.2) and v.foot_geoms == r.foot_geoms
        assert m.opt.cone == mujoco.mjtCone.mjCONE_PYRAMIDAL and v.rebuildable
        channels.foot_contact_sensor_check(v)
    wood = terrain.on_surface(r, "wood").model
    floor = wood.geom("ground").id  # the floor is found though it is not named "floor"
    assert wood.geom_friction[floor, 0] == pytest.approx(terrain.SURFACES["wood"].friction)
    assert wood.geom_priority[floor] > wood.geom_priority[wood.geom(r.foot_geoms[0]).id]
    assert terrain.on_surface(r, "wood").name == "heavy+wood"


def test_load_and_simulator_take_a_path(user):
    r = robots.load(str(USER_XML))
    assert r.foot_geoms == user.foot_geoms
    s = mg.sim.Simulator(str(USER_XML), lambda p, t: jnp.asarray(user.default_pose), duration=0.05)
    assert s.robot.torso_body == "base_link"


@pytest.mark.parametrize("name", ["aibo_ers7", "sony_ers110", "kondo_khr1", "simtwo_humanoid10"])
def test_shipped_models_without_their_keyframe_stand_on_the_same_feet(name):
    """Discovery by settling alone (the keyframe deleted) finds the feet the conventions name."""
    spec = mujoco.MjSpec.from_file(str(robots.models_dir() / f"{name}.xml"))
    for k in list(spec.keys):
        spec.delete(k)
    r, shipped = _load(spec), robots.load(name)
    assert sorted(r.foot_geoms) == sorted(shipped.foot_geoms) and r.torso_body == "torso"
    assert [c.name for c in r.chains] == (list(LEGS) if len(r.chains) == 4 else ["r", "l"])
    assert 0.8 * shipped.stand_height < r.stand_height < 1.5 * shipped.stand_height


def test_shipped_robots_have_leg_chains():
    aibo = robots.load("aibo_ers7")
    assert [c.name for c in aibo.chains] == list(robots.LEGS)
    assert [c.joints for c in aibo.chains] == [tuple(f"{leg}_{j}" for j in robots.JOINTS_PER_LEG) for leg in robots.LEGS]
    khr = robots.load("kondo_khr1")
    assert sorted(c.name for c in khr.chains) == ["l", "r"] and all(len(c.joints) == 5 for c in khr.chains)


# --- errors ----------------------------------------------------------------------------------------

_BASE = """<mujoco><option {opt}/><worldbody>{floor}
<body name="b" pos="0 0 {z}">{free}<geom type="box" size=".1 .05 .02" {trunk}/>
{legs}</body></worldbody><actuator>{act}</actuator></mujoco>"""
_LEG = """<body pos="{x} {y} 0"><joint name="j{i}" axis="0 1 0" range="-1 1"/>
<geom type="capsule" size=".01" fromto="0 0 0 0 0 -.1" contype="0" conaffinity="0"/>
<geom type="sphere" size=".015" pos="0 0 -.1"/>{toe}</body>"""
_TOE = '<body name="toe{i}" pos=".025 0 -.1"><geom type="sphere" size=".015"/></body>'


def _toy(opt="", floor='<geom type="plane" size="1 1 .1"/>', z=0.2, free="<freejoint/>", trunk="",
         act_kind='position kp="5"', toes=False):
    corners = [(0.08, -0.05), (0.08, 0.05), (-0.08, -0.05), (-0.08, 0.05)]
    legs = "".join(_LEG.format(x=x, y=y, i=i, toe=_TOE.format(i=i) if toes else "") for i, (x, y) in enumerate(corners))
    act = "".join(f'<{act_kind} joint="j{i}" name="a{i}"/>' for i in range(4))
    return _BASE.format(opt=opt, floor=floor, z=z, free=free, trunk=trunk, legs=legs, act=act)


def test_the_toy_robot_loads():
    r = _load(_toy())
    assert [c.name for c in r.chains] == list(LEGS) and r.torso_body == "b"


def test_a_foot_is_the_end_of_a_leg():
    """Leg body and its toe body both touch the floor: the toe (the leaf) is the foot, four feet."""
    r = _load(_toy(toes=True))
    assert [c.name for c in r.chains] == list(LEGS)
    assert sorted(c.foot_body for c in r.chains) == [f"toe{i}" for i in range(4)]
    assert [c.joints for c in r.chains] == [("j0",), ("j1",), ("j2",), ("j3",)]


@pytest.mark.parametrize("xml, kw, message", [
    (_toy(floor=""), {}, "no floor"),
    (_toy(free=""), {}, "no free-floating body"),
    (_toy(opt='gravity="0 0 0"', z=0.5), {"home": np.r_[0, 0, 0.5, 1, 0, 0, 0, np.zeros(4)]},
     "no body touches the floor in the standing pose: pass feet="),
    (_toy(act_kind="motor"), {}, "not position servos"),
    (_toy(), {"feet": ["nonesuch"]}, "no geom or body"),
    (_toy(), {"feet": "b"}, "list of geom or body names"),
    (_toy(), {"home": "crouch"}, "no keyframe named 'crouch'"),
    (_toy(), {"home": np.zeros(3)}, "home= must be"),
    (_toy(), {"control_period": 0.003}, "not an integer multiple"),
    (_toy(), {"torso": "nonesuch"}, "no body named 'nonesuch'"),
    (_toy(z=0.05), {"home": np.r_[0, 0, 0.05, 1, 0, 0, 0, np.full(4, 1.0)]}, "does not stand"),
])
def test_clear_errors(xml, kw, message):
    with pytest.raises(ValueError, match=message):
        _load(xml, **kw)


@pytest.mark.parametrize("opt, field, want, says", [
    ('cone="elliptic"', "cone", mujoco.mjtCone.mjCONE_PYRAMIDAL, "cone elliptic -> pyramidal"),
    ('solver="PGS"', "solver", mujoco.mjtSolver.mjSOL_NEWTON, "solver PGS -> Newton"),
    ('integrator="implicit"', "integrator", mujoco.mjtIntegrator.mjINT_IMPLICITFAST, "integrator implicit -> implicitfast"),
    ('integrator="implicitfast" density="1.2"', "integrator", mujoco.mjtIntegrator.mjINT_EULER, "implicitfast -> Euler"),
    ('noslip_iterations="2"', "noslip_iterations", 0, "noslip_iterations 2 -> 0"),
])
def test_mjx_options_are_converted_with_a_warning(opt, field, want, says):
    from mujoco import mjx

    with pytest.warns(robots.MjcfWarning, match=says):
        r = robots.from_mjcf(_toy(opt=opt))
    assert getattr(r.model.opt, field) == want
    mjx.put_model(r.model)
    assert getattr(terrain.on_surface(r, "wood").model.opt, field) == want  # kept by every variant


def test_a_model_mjx_refuses_is_loaded_with_a_warning():
    xml = _toy().replace("</mujoco>", '<sensor><contact body1="b"/></sensor></mujoco>')  # body semantics
    with pytest.warns(robots.MjcfWarning, match="MJX cannot simulate this model"):
        robots.from_mjcf(xml)


def test_motors_become_servos_on_request():
    r = _load(_toy(act_kind="motor"), servo_kp=5.0)
    m = r.model
    assert np.all(m.actuator_biastype == mujoco.mjtBias.mjBIAS_AFFINE)
    np.testing.assert_allclose(m.actuator_gainprm[:, 0], 5.0)
    np.testing.assert_allclose(m.actuator_biasprm[:, 1], -5.0)


def test_from_model_errors_point_to_from_mjcf():
    m = mujoco.MjModel.from_xml_string(_toy())
    with pytest.raises(ValueError, match="from_mjcf"):
        robots.from_model("toy", m, None)


# --- generic gaits -------------------------------------------------------------------------------

def test_joint_signs_mirror_roll_but_not_pitch(user):
    s = mg.gaits.joint_signs(user)
    assert s["FL_hip_joint"] == 1.0 and s["FR_hip_joint"] == -1.0 and s["RL_hip_joint"] == 1.0
    assert all(s[f"{p}_{j}_joint"] == 1.0 for p in ("FR", "FL", "RR", "RL") for j in ("thigh", "calf"))
    aibo = mg.gaits.joint_signs(robots.load("aibo_ers7"))  # rotator axis (0, -sign_x, 0)
    assert aibo["rf_rotator"] == aibo["lf_rotator"] == -1.0 and aibo["rh_rotator"] == aibo["lh_rotator"] == 1.0


def test_cpg_space_comes_from_the_joint_ranges(user):
    g = mg.gaits.cpg_gait(user, "trot")
    sp = g.space
    assert sp.dim == 19 and sp.names[0] == "frequency" and g.kind == "cpg:trot"
    assert sp.names[1:4] == ("fore_j0_roll_offset", "fore_j0_roll_amplitude", "fore_j0_roll_lag")
    assert "hind_j2_pitch_amplitude" in sp.names
    amp = dict(zip(sp.names, sp.full_upper))
    assert amp["fore_j0_roll_amplitude"] == pytest.approx(0.25 * 1.2)  # a quarter of the abduction range
    assert amp["fore_j1_pitch_amplitude"] == pytest.approx(0.6)  # capped at max_amplitude
    assert sp.units["frequency"] == "Hz" and sp.units["fore_j0_roll_lag"] == "cycles"


def _targets(g, params, times):
    f = jax.jit(jax.vmap(g.controller, (None, 0)))
    return np.asarray(f(jnp.asarray(params, jnp.float32), jnp.asarray(times, jnp.float32)))


@pytest.mark.parametrize("pattern", ["trot", "pace", "bound"])
def test_cpg_patterns_lock_the_legs(user, pattern):
    g = mg.gaits.cpg_gait(user, pattern)
    x = np.array(g.space.expand(g.space.sample(jax.random.key(3), 1)))[0]
    x[0] = 2.0  # 2 Hz: half a period is 0.25 s
    idx = {c.name: np.asarray(c.actuators) for c in user.chains}
    t = np.linspace(1.0, 2.0, 9)  # after the ramp
    q = _targets(g, x, t)
    q_half = _targets(g, x, t + 0.25)
    home = user.default_pose
    pitch = slice(1, 3)  # thigh and knee: same sign on every leg
    d = {leg: (q - home)[:, idx[leg]][:, pitch] for leg in LEGS}
    d_half = {leg: (q_half - home)[:, idx[leg]][:, pitch] for leg in LEGS}
    psi = dict(zip(LEGS, mg.gaits.PATTERNS[pattern]))
    for a, b in (("rf", "lf"), ("rh", "lh")):  # the pair shares parameters: in phase, or half a cycle apart
        other = d[b] if psi[a] == psi[b] else d_half[b]
        np.testing.assert_allclose(d[a], other, atol=1e-5)
    same = "lh" if pattern == "trot" else ("rh" if pattern == "pace" else "lf")
    assert psi[same] == psi["rf"]
    assert not np.allclose(d["rf"], d_half["rf"], atol=1e-3)  # it moves
    # the mirrored roll joint: left and right move outward together (opposite joint angles)
    roll = {leg: (q - home)[:, idx[leg][0]] for leg in ("rf", "lf")}
    lf_roll = roll["lf"] if psi["rf"] == psi["lf"] else ((q_half - home)[:, idx["lf"][0]])
    np.testing.assert_allclose(roll["rf"], -lf_roll, atol=1e-5)


def test_cpg_rest_holds_home_and_targets_stay_in_limits(user):
    g = mg.gaits.cpg_gait(user, "trot")
    t = np.linspace(0, 3, 31)
    np.testing.assert_allclose(_targets(g, g.rest, t), np.broadcast_to(user.default_pose, (31, user.nu)), atol=1e-6)
    x = np.asarray(g.space.expand(jax.random.uniform(jax.random.key(0), (1, g.space.dim), minval=g.space.lower,
                                                     maxval=g.space.upper)))[0]
    q = _targets(g, x, t)
    assert np.all(q >= user.joint_lower - 1e-6) and np.all(q <= user.joint_upper + 1e-6)
    np.testing.assert_allclose(q[0], user.default_pose, atol=1e-6)  # the ramp starts at home


def test_cpg_gait_needs_a_quadruped():
    with pytest.raises(ValueError, match="needs a quadruped"):
        mg.gaits.cpg_gait(robots.load("kondo_khr1"))
    with pytest.raises(ValueError, match="unknown pattern"):
        mg.gaits.cpg_gait(robots.load("aibo_ers7"), "gallop")


def test_keyframe_gait_on_a_shipped_humanoid():
    r = robots.load("kondo_khr1")
    g = mg.gaits.keyframe_gait(r, keyframes=4)
    legs = tuple(j for c in r.chains for j in c.joints)
    assert g.joints == legs and g.space.dim == 1 + 4 * len(legs) and g.space.names[1] == f"k0_{legs[0]}"
    t = np.linspace(0, 2, 21)
    np.testing.assert_allclose(_targets(g, g.rest, t), np.broadcast_to(r.default_pose, (21, r.nu)), atol=1e-6)
    x = np.array(g.space.expand(g.space.sample(jax.random.key(1), 1)))[0]
    x[0] = 0.8  # keyframes 0.2 s apart; keyframe 0 is reached at t = 0.2 s and again a cycle later
    q = _targets(g, x, [0.0, 0.2, 1.0])
    want = r.default_pose.copy()
    want[[r.joint_names.index(j) for j in legs]] += x[1:1 + len(legs)]
    np.testing.assert_allclose(q[0], r.default_pose, atol=1e-6)
    np.testing.assert_allclose(q[1], want, atol=1e-5)
    np.testing.assert_allclose(q[2], want, atol=1e-5)
    arms = [i for i, j in enumerate(r.joint_names) if j not in legs]
    np.testing.assert_allclose(q[:, arms], np.broadcast_to(r.default_pose[arms], (3, len(arms))), atol=1e-6)
    with pytest.raises(ValueError, match="not distinct actuated joints"):
        mg.gaits.keyframe_gait(r, joints=["nonesuch"])


# --- optimising a forward trot (slow: compiles the loop around native rollouts) --------------------

@pytest.mark.slow
def test_optimise_a_forward_trot_of_a_robot_of_ones_own(user):
    g = mg.gaits.cpg_gait(user, "trot")
    sim = g.simulator(duration=2.0)
    problem = mg.experiments.gait_problem(g.space, sim, mg.fitness.forward_speed, name="user_trot")
    res = mg.run(problem, mg.optim.PSO.spso2006(swarm_size=12), key=jax.random.key(0), iterations=6)
    best = np.asarray(res.history.best)
    assert best[-1] > best[0] + 3.0, best  # better than the initial swarm's best (cm/s)
    assert best[-1] > 10.0
    again = sim.rollout(jnp.asarray(g.space.expand(jnp.asarray(res.best_x)[None])))
    assert not bool(again.fallen[0]) and float(mg.fitness.forward_speed(again)[0]) == pytest.approx(best[-1], rel=1e-3)
    contact = np.asarray(again.foot_contact[0])
    assert np.all((contact > 0.05) & (contact < 0.9)), contact  # every foot steps: on the floor, and off it


@pytest.mark.slow
def test_keyframe_gait_simulates_on_a_humanoid():
    r = robots.load("kondo_khr1")
    g = mg.gaits.keyframe_gait(r, keyframes=4)
    s = g.simulator(duration=1.0, backend="native")
    out = s.rollout(jnp.stack([jnp.asarray(g.rest, jnp.float32), g.space.expand(g.space.sample(jax.random.key(0), 1))[0]]))
    assert not bool(out.fallen[0]) and abs(float(mg.fitness.forward_speed(out)[0])) < 1.0  # standing still


# --- headless rendering in either import order -------------------------------------------------------

@pytest.mark.slow  # a fresh Python process importing mjxgait
def test_headless_rendering_after_importing_mujoco_first(tmp_path):
    """``import mujoco`` before ``import mjxgait`` (MuJoCo then chooses GLFW, which needs a display):
    render_frames still renders (or says what to set)."""
    code = textwrap.dedent("""
        import mujoco
        import mjxgait as mg
        r = mg.robots.load("aibo_ers7")
        try:
            f = mg.viz.render_frames(r, r.qpos0[None], width=32, height=24)
            print("OK", f.shape, float(f.std()))
        except RuntimeError as e:
            print("ERR", e)
    """)
    env = {k: v for k, v in os.environ.items() if k not in ("MUJOCO_GL", "DISPLAY", "WAYLAND_DISPLAY", "PYOPENGL_PLATFORM")}
    out = subprocess.run([sys.executable, "-c", code], check=False, env=env, capture_output=True, text=True, timeout=300)
    lines = [ln for ln in out.stdout.splitlines() if ln.startswith(("OK", "ERR"))]
    assert lines, out.stdout + out.stderr
    import ctypes.util

    if not (ctypes.util.find_library("EGL") or ctypes.util.find_library("OSMesa")):  # no OpenGL at all here
        assert lines[0].startswith("ERR") and "MUJOCO_GL" in lines[0], lines[0]  # the message says what to do
    else:  # a machine that can render must render: a message is a failure
        assert lines[0].startswith("OK (1, 24, 32, 3)") and float(lines[0].split()[-1]) > 1.0, lines[0]
