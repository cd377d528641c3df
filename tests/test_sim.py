"""Batched rollouts on the CPU: real physics (stand, fall, slide), sanitising, backends, variants,
named channels, commands (equality switches, servo gains), contact-based foot contact, measures."""

import copy
import dataclasses
import json
import os
import pathlib
import subprocess
import sys

import jax
import jax.numpy as jnp
import mujoco
import numpy as np
import pytest

import mjxgait as mg
from mjxgait import fitness, robots, sim, terrain
from mjxgait.sim import native_backend
from mjxgait.papers.rong2009 import gait as rong

pytestmark = pytest.mark.slow  # the whole file is `make test-all` only


@pytest.fixture(scope="module")
def aibo():
    return robots.load("aibo_ers7")


def _stand(robot):
    pose = jnp.asarray(robot.default_pose, jnp.float32)
    return lambda p, t: pose + 0.0 * p[0]


def _random_gaits(n, seed=0):
    return jax.random.uniform(jax.random.PRNGKey(seed), (n, 17), minval=jnp.asarray(rong.RONG2009_LOWER),
                              maxval=jnp.asarray(rong.RONG2009_UPPER))


def test_standing_robot_stays_put(aibo):
    s = sim.Simulator(aibo, _stand(aibo), duration=2.0, backend="native").rollout(jnp.zeros((1, 1)))
    assert not bool(s.fallen[0]) and not bool(s.unstable[0])
    np.testing.assert_allclose(s.foot_contact[0], 1.0)  # all four paws on the ground throughout
    assert abs(float(fitness.forward_speed(s)[0])) < 0.1  # cm/s
    assert float(s.min_height[0]) > 0.9 * aibo.stand_height


def test_bad_pose_falls_and_scores_zero(aibo):
    q = np.array(aibo.qpos0)
    q[2] = 0.25
    q[3:7] = [np.cos(np.deg2rad(40)), np.sin(np.deg2rad(40)), 0, 0]  # rolled 80 degrees, dropped
    tipped = dataclasses.replace(aibo, qpos0=q)
    s = sim.Simulator(tipped, _stand(aibo), duration=1.5, backend="native").rollout(jnp.zeros((1, 1)))
    assert bool(s.fallen[0]) and float(s.fall_time[0]) < 0.1
    assert float(fitness.forward_speed(s)[0]) == fitness.FALL_SCORE


def test_push_small_recovers_big_falls(aibo):
    """Initial velocities as pushes: 0.3 m/s sideways is absorbed; 1.5 m/s sideways with a 10 rad/s
    roll throws the standing robot over (flagged, with the time it went over)."""
    q = np.zeros((2, aibo.model.nv), np.float32)
    q[0, 1] = 0.3
    q[1, 1], q[1, 3] = 1.5, 10.0
    s = sim.Simulator(aibo, _stand(aibo), duration=1.5, backend="native").rollout(jnp.zeros((2, 1)), qvel0=jnp.asarray(q))
    assert not bool(s.fallen[0]) and float(np.rad2deg(s.max_tilt[0])) < 10
    assert bool(s.fallen[1]) and 0.05 < float(s.fall_time[1]) < 1.0
    with pytest.raises(ValueError, match="qvel0"):
        sim.Simulator(aibo, _stand(aibo), duration=0.1).rollout(jnp.zeros((2, 1)), qvel0=jnp.zeros((2, 3)))


def test_nan_control_is_flagged_not_propagated(aibo):
    pose = jnp.asarray(aibo.default_pose, jnp.float32)
    ctrl = lambda p, t: jnp.where(t > 0.2, jnp.nan, 1.0) * pose
    s = sim.Simulator(aibo, ctrl, duration=0.5, backend="native").rollout(jnp.zeros((2, 1)))
    assert bool(s.unstable.all())
    for leaf in jax.tree.leaves(s):
        assert np.isfinite(np.asarray(leaf)).all()
    assert (np.asarray(fitness.forward_speed(s)) == fitness.FALL_SCORE).all()


def test_friction_presets_order_sliding_distance(aibo):
    """On an 'incline' (gravity tilted so that tan(slope) = 0.8) the robot, legs splayed and belly
    down, slides further the lower the surface's friction: office carpet (mu 1.0) < RoboCup carpet
    (0.9) < tatami (0.7) < wood (0.45)."""
    m = copy.copy(aibo.model)
    m.opt.gravity[:] = [0.8 * 9.81 / np.sqrt(1.64), 0.0, -9.81 / np.sqrt(1.64)]
    slope = dataclasses.replace(aibo, model=m)
    pose = np.array(aibo.default_pose)
    pose[0::3], pose[1::3], pose[2::3] = 0.0, 1.3, 0.3
    pose = jnp.asarray(pose, jnp.float32)
    names = ["office_carpet", "robocup_carpet", "tatami", "wood"]
    s = sim.Simulator(slope, lambda p, t: pose, duration=1.5, fall_height=0.0, backend="native").rollout(
        jnp.zeros((4, 1)), variants=terrain.surface_variants(slope, names))
    slide = np.asarray(s.final_xyz[:, 0] - s.torso_xyz[:, 0, 0])
    assert (np.diff(slide) > 0.1).all(), dict(zip(names, slide))


def test_native_rollout_is_deterministic_and_batch_independent(aibo):
    S = sim.Simulator(aibo, mg.papers.rong2009.controller(aibo), duration=1.0, backend="native")
    x = _random_gaits(6)
    a = S.rollout(x)
    b = S.rollout(x[::-1])
    np.testing.assert_array_equal(np.asarray(a.final_xyz), np.asarray(b.final_xyz)[::-1])


def test_native_backend_under_vmap_with_unbatched_arguments(aibo):
    """run_seeds vmaps the rollout over seeds: variants (and the default pushes) shared by every
    seed arrive unbatched in the host callback and must be broadcast, not mis-reshaped."""
    S = sim.Simulator(aibo, mg.papers.rong2009.controller(aibo), duration=0.3, backend="native")
    x = _random_gaits(6).reshape(2, 3, 17)
    v = terrain.surface_variants(aibo, ["wood", "tatami", "office_carpet"])
    batched = jax.vmap(lambda p: S.rollout(p, variants=v))(x)
    for i in range(2):
        one = S.rollout(x[i], variants=v)
        # (a direct call is jitted, the vmapped one runs op by op: the controls may differ by an ulp)
        np.testing.assert_allclose(np.asarray(batched.final_xyz[i]), np.asarray(one.final_xyz), atol=1e-6)


def test_variants_change_the_physics(aibo):
    S = sim.Simulator(aibo, _stand(aibo), duration=1.0, backend="native")
    mass = np.repeat(aibo.model.body_mass[None], 2, axis=0)
    mass[1, aibo.model.body("torso").id] *= 3.0
    s = S.rollout(jnp.zeros((2, 1)), variants={"body_mass": jnp.asarray(mass)})
    assert float(s.min_height[1]) < float(s.min_height[0]) - 5e-4  # the heavier robot sags more
    v = terrain.sample_variants(jax.random.PRNGKey(0), aibo, 3)
    s = S.rollout(jnp.zeros((3, 1)), variants=v)
    assert not bool(s.fallen.any())
    assert len(set(np.asarray(s.final_xyz[:, 2]).round(6))) == 3  # three different robots


def test_backends_agree(aibo):
    """MJX and native MuJoCo on the same candidates agree: torso within 1 cm after 0.6 s, tilt
    within 0.05 rad, contact fractions within 0.1 (scripts/backend_agreement.py measures the
    speed differences over many gaits). The MJX side goes through the closed-loop path (an
    observation the controller ignores)."""
    gait = mg.papers.rong2009.controller(aibo)
    native_sim = sim.Simulator(aibo, gait, duration=0.6, backend="native")
    closed_loop = sim.Simulator(aibo, lambda p, t, obs: gait(p, t) + 0.0 * jnp.sum(obs), duration=0.6,
                                backend="mjx", observe=lambda d: d.qpos[:7])
    x = _random_gaits(3, seed=3)
    native = native_sim.rollout(x)
    mjx_ = jax.jit(closed_loop.rollout)(x)
    np.testing.assert_allclose(mjx_.final_xyz, native.final_xyz, atol=0.01)
    np.testing.assert_allclose(mjx_.max_tilt, native.max_tilt, atol=0.05)
    np.testing.assert_array_equal(mjx_.fallen, native.fallen)
    # the same contact sensors on both backends: the paws touch in the same control steps, up to
    # the few steps where millimetre differences of the two solvers decide a touch-down
    np.testing.assert_allclose(mjx_.foot_contact, native.foot_contact, atol=0.1)
    with pytest.raises(ValueError, match="open-loop"):
        closed_loop.rollout(x, backend="native")


def test_obstructed_carpet_has_rods_the_paws_touch(aibo):
    rods = terrain.obstructed(aibo)
    names = [rods.model.geom(i).name for i in range(rods.model.ngeom)]
    assert sum(n.startswith("rod") for n in names) == 6
    with pytest.raises(ValueError, match="surface"):
        terrain.on_surface(aibo, "ice")


_SHARDED = r"""
import json, jax, jax.numpy as jnp, numpy as np
import mjxgait as mg
from mjxgait import cache, experiments, robots, sim
cache.enable()
r = mg.run_seeds(mg.benchmarks.rastrigin(4), mg.optim.PSO.spso2006(dim=4), seeds=8, iterations=20)
aibo = robots.load("aibo_ers7")
S = sim.Simulator(aibo, mg.papers.rong2009.controller(aibo), duration=0.1, backend="mjx")
x = jax.random.uniform(jax.random.PRNGKey(0), (6, 17), minval=jnp.asarray(mg.papers.rong2009.gait.RONG2009_LOWER),
                       maxval=jnp.asarray(mg.papers.rong2009.gait.RONG2009_UPPER))
s = S.rollout(x)  # direct call: 6 candidates padded to 8, sharded over the devices, unpadded
assert s.final_xyz.shape == (6, 3)
print(json.dumps({"devices": jax.local_device_count(), "best": np.asarray(r.best_f).tolist(),
                  "xyz": np.asarray(s.final_xyz).tolist()}))
"""


def test_sharding_over_host_devices_gives_the_same_results():
    outs = []
    for n in (1, 4):
        env = dict(os.environ, XLA_FLAGS=f"--xla_force_host_platform_device_count={n}", JAX_PLATFORMS="cpu")
        p = subprocess.run([sys.executable, "-c", _SHARDED], env=env, capture_output=True, text=True, timeout=600)
        assert p.returncode == 0, p.stderr[-3000:]
        outs.append(json.loads(p.stdout.strip().splitlines()[-1]))
    assert [o["devices"] for o in outs] == [1, 4]
    np.testing.assert_allclose(outs[0]["best"], outs[1]["best"], rtol=1e-5)
    np.testing.assert_allclose(outs[0]["xyz"], outs[1]["xyz"], atol=1e-5)


# --- named channels, one physics path for recording -------------------------------------------------

def test_frames_are_read_by_channel_name(aibo):
    S = sim.Simulator(aibo, mg.papers.rong2009.controller(aibo), duration=0.4, backend="native")
    lay = S.layout
    assert lay.names[:4] == ("torso_pos", "torso_quat", "foot_contact", "ctrl_ok")
    assert lay.get(np.zeros((5, lay.width)), "foot_contact").shape == (5, 4)
    fr = np.asarray(S.record(_random_gaits(2), qpos=True))
    q = S.layout_with_qpos.get(fr, "qpos")
    np.testing.assert_array_equal(S.layout_with_qpos.get(fr, "torso_pos"), q[..., :3])
    np.testing.assert_array_equal(S.layout_with_qpos.get(fr, "torso_quat"), q[..., 3:7])
    with pytest.raises(ValueError, match="no channel or sensor"):
        sim.Simulator(aibo, _stand(aibo), measures=(sim.path_length("nonexistent"),))


def test_record_qpos_follows_the_rollout_with_pushes_and_variants(aibo):
    """record_qpos goes through the rollout's physics path: its last torso position is the
    rollout's, with an initial push and a heavier torso honoured."""
    S = sim.Simulator(aibo, mg.papers.rong2009.controller(aibo), duration=0.5, backend="native")
    x = _random_gaits(1, seed=5)
    push = np.zeros(aibo.model.nv, np.float32)
    push[1] = 0.6
    mass = np.array(aibo.model.body_mass)
    mass[aibo.model.body("torso").id] *= 2.0
    v = {"body_mass": jnp.asarray(mass[None], jnp.float32)}
    s = S.rollout(x, qvel0=jnp.asarray(push[None]), variants=v)
    q = S.record_qpos(x[0], variants={"body_mass": jnp.asarray(mass, jnp.float32)}, qvel0=jnp.asarray(push))
    assert q.shape == (S.steps + 1, aibo.model.nq) and isinstance(q, np.ndarray)
    np.testing.assert_allclose(q[-1, :3], np.asarray(s.final_xyz[0]), atol=1e-6)
    plain = S.record_qpos(x[0])
    assert abs(q[-1, 1] - plain[-1, 1]) > 0.003  # the push moved it sideways


def test_measures_reduce_named_channels(aibo):
    S = sim.Simulator(aibo, mg.papers.rong2009.controller(aibo), duration=1.0, backend="native",
                      measures=(sim.path_length("torso_pos", name="torso_path_length"),
                                sim.max_value("torso_pos", 2, name="max_torso_height"),
                                sim.Measure("max_rf_paw_height", ("rf_paw_pos",), lambda ch, dt: jnp.max(ch["rf_paw_pos"][:, 2]))))
    x = _random_gaits(2, seed=1)
    s = S.rollout(x)
    for i in range(2):
        q = S.record_qpos(x[i])
        np.testing.assert_allclose(s.measures["torso_path_length"][i],
                                   np.linalg.norm(np.diff(q[:, :3], axis=0), axis=-1).sum(), rtol=1e-5)
        np.testing.assert_allclose(s.measures["max_torso_height"][i], q[:, 2].max(), rtol=1e-6)
    assert (np.asarray(s.measures["max_rf_paw_height"]) > aibo.legs.paw_radius).all()  # paws lifted


# --- commands: equality switches and servo gains -------------------------------------------------

_TINY = """
<mujoco model="tiny">
  <option timestep="0.004"/>
  <custom><numeric name="control_period" data="0.008"/></custom>
  <worldbody>
    <geom name="floor" type="plane" size="2 2 0.1"/>
    <site name="hold_anchor" pos="0 0 0.3"/>
    <site name="grip_anchor" pos="1 0 0.6"/>
    <body name="torso" pos="0 0 0.3">
      <freejoint name="root"/>
      <geom name="torso" type="box" size="0.05 0.05 0.02" mass="1"/>
      <site name="torso"/>
      <body name="legs">
        <joint name="yaw" type="hinge" axis="0 0 1"/>
        <!-- a box foot pressed 1 mm into the floor and a paw hovering 1.5 mm above it -->
        <geom name="box_foot" type="box" size="0.02 0.02 0.01" pos="0.1 0 -0.291" mass="0.1"/>
        <geom name="hover_paw" type="sphere" size="0.01" pos="-0.1 0 -0.2885" mass="0.1"/>
      </body>
    </body>
    <body name="ball" pos="1 0 0.6">
      <freejoint name="ball"/>
      <geom name="ball" type="sphere" size="0.03" mass="0.05"/>
      <site name="ball"/>
    </body>
  </worldbody>
  <equality>
    <!-- site welds: a body weld to the world drifts here (its rotational error acts with the lever
         arm of the body's distance from the world origin) -->
    <weld name="hold" site1="torso" site2="hold_anchor"/>
    <weld name="grip" site1="ball" site2="grip_anchor"/>
  </equality>
  <actuator><position name="yaw" joint="yaw" kp="1"/></actuator>
  <keyframe><key name="home" qpos="0 0 0.3 1 0 0 0 0 1 0 0.6 1 0 0 0" ctrl="0"/></keyframe>
  <sensor>
    <framepos name="ball_pos" objtype="site" objname="ball"/>
    <contact name="box_foot_contact" geom1="box_foot" num="1" data="found"/>
    <contact name="hover_paw_contact" geom1="hover_paw" num="1" data="found"/>
  </sensor>
</mujoco>
"""


@pytest.fixture(scope="module")
def tiny():
    return robots.from_model("tiny", mujoco.MjModel.from_xml_string(_TINY), pathlib.Path("tiny.xml"))


def _release_at(p, t):
    """Hold the body (weld 'hold') throughout; release the ball (weld 'grip') at t = p[0]."""
    return sim.Command(ctrl=jnp.zeros(1) + 0.0 * p[0], eq_active=jnp.stack([jnp.ones((), bool), t < p[0]]))


@pytest.mark.parametrize("backend", ["native", "mjx"])
def test_weld_release_drops_the_ball_and_contacts_come_from_mujoco(tiny, backend):
    """eq_active commands on both backends: the ball released at 0.5 s drops, the one held stays.
    Foot contact is MuJoCo's: the box foot pressed into the floor touches throughout, the paw
    hovering 1.5 mm above never does (the old 'centre within radius + 3 mm' rule said it did)."""
    S = sim.Simulator(tiny, _release_at, duration=1.0, backend=backend,
                      measures=(sim.max_value("ball_pos", 2, name="ball_top"),
                                sim.Measure("ball_end", ("ball_pos",), lambda ch, dt: ch["ball_pos"][-1, 2])))
    assert tiny.foot_geoms == ("box_foot", "hover_paw")
    if jax.default_backend() == "cpu":  # native MuJoCo can switch equality constraints: 'auto' keeps it
        assert sim.Simulator(tiny, _release_at).resolve_backend(1) == "native"
    fr = np.asarray(S.record(jnp.array([[0.5], [10.0]])))
    ball_z = S.layout.get(fr, "ball_pos")[..., 2]
    t_half = int(round(0.5 / tiny.control_period))
    np.testing.assert_allclose(ball_z[:, t_half - 2], 0.6, atol=2e-3)  # both held until 0.5 s
    assert ball_z[0, -1] < 0.35 and abs(ball_z[1, -1] - 0.6) < 2e-3
    s = S.rollout(jnp.array([[0.5], [10.0]]))
    np.testing.assert_allclose(s.measures["ball_end"], ball_z[:, -1], atol=1e-6)
    np.testing.assert_allclose(s.foot_contact, [[1.0, 0.0], [1.0, 0.0]])
    hover = tiny.model.geom("hover_paw")
    # the paw's lowest point stays 0.5-3 mm above the floor (the torso is welded, unrotated): within
    # the old rule's radius + 3 mm, which counted it in contact
    gap = S.layout.get(fr[0], "torso_pos")[:, 2] - 0.2885 - float(tiny.model.geom_size[hover.id][0])
    assert 0.0005 < gap.min() and gap.max() < 0.003


def test_gain_command_zero_goes_limp_nominal_stands(aibo):
    """Command.gain sets the servo stiffness kp per step: with kp = 0 the legs fold (slowly: joint
    damping 0.2 Nm s/rad) and the torso sinks, the nominal kp stands; on MJX the sinking equals
    native MuJoCo's with kp = 0 compiled into the model fields (gainprm[0] = kp, biasprm[1] = -kp),
    and the native backend's per-step gain rewrite gives exactly the frames of that compiled model.
    'auto' picks native MuJoCo for gain commands on a CPU (one rollout call per control period)."""
    kp = jnp.asarray(aibo.model.actuator_gainprm[:, 0], jnp.float32)
    pose = jnp.asarray(aibo.default_pose, jnp.float32)
    S = sim.Simulator(aibo, lambda p, t: sim.Command(ctrl=pose, gain=p[0] * kp), duration=0.5, backend="mjx")
    s = jax.jit(S.rollout)(jnp.array([[1.0], [0.0]]))
    assert float(s.min_height[0]) > 0.98 * aibo.stand_height and not bool(s.fallen[0])
    assert float(s.min_height[1]) < float(s.min_height[0]) - 0.005  # limp: sank 5+ mm more in 0.5 s
    gain, bias = np.array(aibo.model.actuator_gainprm), np.array(aibo.model.actuator_biasprm)
    gain[:, 0], bias[:, 1] = 0.0, 0.0
    compiled = sim.Simulator(aibo, _stand(aibo), duration=0.5, backend="native")
    variant = {"actuator_gainprm": jnp.asarray(gain[None], jnp.float32), "actuator_biasprm": jnp.asarray(bias[None], jnp.float32)}
    limp = compiled.rollout(jnp.zeros((1, 1)), variants=variant)
    np.testing.assert_allclose(s.min_height[1], limp.min_height[0], atol=1e-3)
    native = dataclasses.replace(S, backend="native")
    np.testing.assert_array_equal(np.asarray(native.record(jnp.array([[0.0]]))),
                                  np.asarray(compiled.record(jnp.zeros((1, 1)), variants=variant)))
    s_native = native.rollout(jnp.array([[1.0], [0.0]]))
    np.testing.assert_allclose(s_native.min_height, s.min_height, atol=1e-4)
    if jax.default_backend() == "cpu":
        assert dataclasses.replace(S, backend="auto").resolve_backend(1) == "native"
    # on a GPU: MuJoCo Warp where it runs, else MJX-JAX (tests/test_auto_backend.py checks the choice)
    assert sim.Simulator(aibo, _stand(aibo)).resolve_backend(1) in (
        ("native",) if jax.default_backend() == "cpu" else ("warp", "mjx"))


def test_native_gain_commands_follow_each_step_and_keep_threads_apart(aibo, monkeypatch):
    """Native gain commands: kp changing mid-walk (limp for the first 0.25 s, stiff after) differs
    from both constant gains; the result does not depend on the thread count or the batch, nor on
    early stop; the gain model (the gain as a control, one rollout call per walk) gives the frames
    of the per-period rewrite of the servo parameters bit for bit, with early stop and with
    variants (floor friction, targets offset beyond the joint range); a non-finite gain falls back to the model's kp and flags the walk unstable."""
    kp = jnp.asarray(aibo.model.actuator_gainprm[:, 0], jnp.float32)
    pose = jnp.asarray(aibo.default_pose, jnp.float32)
    ctrl = lambda p, t: sim.Command(ctrl=pose, gain=jnp.where(t < p[0], p[1], 1.0) * kp)  # noqa: E731
    S = sim.Simulator(aibo, ctrl, duration=0.5, backend="native", native_threads=1)
    x = jnp.array([[0.25, 0.0], [0.0, 0.0], [1.0, 0.0], [0.25, 0.0]])
    h = np.asarray(S.rollout(x).min_height)
    assert h[1] > h[0] + 0.002 and h[0] > h[2] + 0.001, h  # switched: between stiff and limp
    assert h[0] == h[3]
    many = dataclasses.replace(S, native_threads=3)
    np.testing.assert_array_equal(np.asarray(many.record(x)), np.asarray(S.record(x)))
    np.testing.assert_array_equal(np.asarray(many.record(x[:1])), np.asarray(S.record(x))[:1])
    stop = dataclasses.replace(S, early_stop=True)
    np.testing.assert_array_equal(np.asarray(stop.rollout(x).min_height), h)
    assert bool(S.rollout(jnp.array([[0.25, jnp.nan]])).unstable[0])  # a NaN gain: flagged, not simulated
    floor = aibo.model.geom("floor").id
    fr = np.repeat(aibo.model.geom_friction[None], 5, axis=0)
    fr[:, floor, 0] = [0.4, 0.7, 1.0, 1.3, 1.0]
    off = np.zeros((5, aibo.nu), np.float32)
    off[4] = 3.0  # targets beyond every joint's range at 5 % of kp (no force clip): the ctrlrange clips them
    variant = {"geom_friction": jnp.asarray(fr, jnp.float32), "ctrl_offset": jnp.asarray(off)}
    x5 = jnp.concatenate([x, jnp.array([[1.0, 0.05]])])
    runs = [(S, x, None), (stop, x, None), (stop, x5, variant)]
    fast = [np.asarray(s.record(xs, variants=v)) for s, xs, v in runs]
    assert native_backend.gain_model(aibo) is not None
    monkeypatch.setattr(native_backend, "gain_model", lambda robot: None)  # the per-period rewrite
    for (s, xs, v), f in zip(runs, fast):
        np.testing.assert_array_equal(np.asarray(s.record(xs, variants=v)), f)


# --- foot contact agrees with MuJoCo's own contact list ---------------------------------------------

def test_foot_contact_equals_mujoco_contacts_on_a_trot(aibo):
    """For random rong2009 trots the contact fractions equal those of MuJoCo's contact list
    (native mj_step; a paw is in contact when a contact involving its geom has distance < 0)."""
    S = sim.Simulator(aibo, mg.papers.rong2009.controller(aibo), duration=1.5, backend="native")
    x = _random_gaits(3, seed=7)
    s = S.rollout(x)
    ctrl = np.asarray(S.controls(x), np.float64)
    m = aibo.model
    feet = [m.geom(g).id for g in aibo.foot_geoms]
    ref = np.zeros((3, 4))
    for i in range(3):
        d = sim.initial_state(aibo, m, np.zeros(m.nv), mujoco.MjData(m))
        for u in ctrl[i]:
            d.ctrl[:] = u
            mujoco.mj_step(m, d, nstep=aibo.substeps)
            c = d.contact
            ref[i] += [bool(np.any(((c.geom1 == g) | (c.geom2 == g)) & (c.dist < 0))) for g in feet]
    ref /= ctrl.shape[1]
    np.testing.assert_allclose(np.asarray(s.foot_contact), ref, atol=0.02)
    assert (ref < 0.95).any() and (ref > 0.05).all()  # a trot: paws lift off and touch down


def test_backends_agree_on_5s_forward_speed(aibo):
    """The rong2009 fitness on both backends: over 8 random trots the median |Δ| of the 5 s forward
    speed is under 1 cm/s (gaits near a fall
    differ more, see scripts/backend_agreement.py and docs/robots.md)."""
    gait = mg.papers.rong2009.controller(aibo)
    x = _random_gaits(8, seed=5)
    v = {b: np.asarray(fitness.forward_speed(sim.Simulator(aibo, gait, duration=5.0, backend=b).rollout(x)))
         for b in ("native", "mjx")}
    assert np.median(np.abs(v["mjx"] - v["native"])) < 1.0, v
    assert np.ptp(v["native"]) > 5.0  # the gaits really differ in speed


def test_a_gait_walked_over_the_rods_touches_them(aibo):
    """The reference trot (tests/test_gaits.py) walked for 4 s over hornby2005's obstructed carpet:
    MuJoCo reports contacts between paws and the rods (this fast, low trot then high-centres on
    the second rod: its torso box comes to rest on it)."""
    from reference_gait import REFERENCE_GAIT

    import mujoco

    rods = terrain.obstructed(aibo)
    S = sim.Simulator(rods, mg.papers.rong2009.controller(rods), duration=4.0, backend="native")
    ctrl = np.asarray(S.controls(jnp.asarray([REFERENCE_GAIT], jnp.float32)))[0]
    m, d = rods.model, mujoco.MjData(rods.model)
    d.qpos[:], d.ctrl[:] = rods.qpos0, rods.default_pose
    rod_ids = {i for i in range(m.ngeom) if m.geom(i).name.startswith("rod")}
    paw_ids = {m.geom(g).id for g in rods.foot_geoms}
    touched = set()
    for u in ctrl:
        d.ctrl[:] = u
        mujoco.mj_step(m, d, nstep=rods.substeps)
        for c in d.contact[: d.ncon]:
            pair = {int(c.geom1), int(c.geom2)}
            if pair & rod_ids and pair & paw_ids:
                touched |= pair & rod_ids
    assert len(touched) >= 1, touched


def test_backends_agree_on_a_torque_saturated_optimised_trot(aibo):
    """The reference trot (tests/test_gaits.py) saturates its servos in more than half of the steps.
    Both backends walk it at the same speed to 0.1 cm/s; with an actuator kv (which MJX keeps in
    the implicit derivative of a force-clamped actuator and native MuJoCo drops) it walked
    66.7 cm/s natively and fell on MJX."""
    from reference_gait import REFERENCE_GAIT

    gait = mg.papers.rong2009.controller(aibo)
    x = jnp.asarray([REFERENCE_GAIT], jnp.float32)
    v = {b: float(fitness.forward_speed(sim.Simulator(aibo, gait, duration=5.0, backend=b).rollout(x))[0])
         for b in ("native", "mjx")}
    assert v["native"] > 60 and abs(v["mjx"] - v["native"]) < 0.1, v


def test_max_batch_splits_a_rollout_into_chunks_with_the_same_result(tiny):
    """Memory-aware batching: 5 rollouts (with per-candidate mass variants) run as chunks of 2
    (the last padded) give the same frames as one batch of 5."""
    release = jnp.array([[0.02], [0.04], [10.0], [0.03], [0.01]])
    mass = np.tile(tiny.model.body_mass, (5, 1)).astype(np.float32)
    mass[:, tiny.model.body("ball").id] *= np.array([1.0, 2.0, 3.0, 0.5, 1.5])
    variants = {"body_mass": jnp.asarray(mass)}
    ball = (sim.max_value("ball_pos", 2, name="ball_top"),)  # records the ball's position channel
    whole = sim.Simulator(tiny, _release_at, duration=0.08, backend="mjx", measures=ball)
    split = sim.Simulator(tiny, _release_at, duration=0.08, backend="mjx", max_batch=2, measures=ball)
    a = np.asarray(whole.record(release, variants=variants))
    b = np.asarray(split.record(release, variants=variants))
    np.testing.assert_allclose(a, b, rtol=1e-5, atol=1e-6)
    z = whole.layout.get(a, "ball_pos")[:, -1, 2]
    assert z[2] == pytest.approx(0.6, abs=1e-3) and z[4] < z[0] < 0.599  # released early drops further; held stays
    with pytest.raises(ValueError, match="max_batch"):
        sim.Simulator(tiny, _release_at, max_batch=0)
