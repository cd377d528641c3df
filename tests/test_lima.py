"""The lima reproduction's pieces: keyframe interpolation (hand values), the x0 mapping onto the
humanoid, the AX-12 model constants, walk_distance's fall rule, and a short SSA run end to end
(native MuJoCo on the CPU; short walks, few chains)."""

import math

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import mjxgait as mg
from mjxgait import robots
from mjxgait.gaits import keyframes as kf
from mjxgait.optim import StretchedSA
from mjxgait.papers import lima
from mjxgait.sim import Summary


def test_catmull_rom_hand_values_periodic_and_c1():
    p = jnp.array([[0.0], [1.0], [0.0], [-1.0]])
    for k in range(4):  # through every keyframe, and periodic
        assert float(kf.catmull_rom_periodic(p, jnp.asarray(k + 0.0))[0]) == pytest.approx(float(p[k, 0]), abs=1e-6)
        assert float(kf.catmull_rom_periodic(p, jnp.asarray(k + 4.0))[0]) == pytest.approx(float(p[k, 0]), abs=1e-5)
    # segment P0 = 0 -> P1 = 1 at u = 1/2, neighbours P-1 = -1 (periodic) and P2 = 0:
    # 0.5 (2 P0 + (P1 - P-1) u + (2 P-1 - 5 P0 + 4 P1 - P2) u^2 + (-P-1 + 3 P0 - 3 P1 + P2) u^3)
    # = 0.5 (0 + 1 + 0.5 - 0.25) = 0.625 (uniform Catmull-Rom; linear interpolation would give 0.5)
    assert float(kf.catmull_rom_periodic(p, jnp.asarray(0.5))[0]) == pytest.approx(0.625, abs=1e-6)
    # tangent at keyframe 1 is (P2 - P0) / 2 = 0 from both sides (C1)
    h = 1e-3
    left = (kf.catmull_rom_periodic(p, jnp.asarray(1.0)) - kf.catmull_rom_periodic(p, jnp.asarray(1.0 - h))) / h
    right = (kf.catmull_rom_periodic(p, jnp.asarray(1.0 + h)) - kf.catmull_rom_periodic(p, jnp.asarray(1.0))) / h
    assert abs(float(left[0])) < 5e-3 and abs(float(right[0])) < 5e-3
    # start pose: smoothstep from the start to keyframe 0 over one interval, then the cycle
    start = jnp.array([5.0])
    f = lambda t: float(kf.keyframe_angles(p, jnp.asarray(t), 0.3, start)[0])  # noqa: E731
    assert f(0.0) == pytest.approx(5.0) and f(0.15) == pytest.approx(2.5) and f(0.3) == pytest.approx(0.0, abs=1e-6)
    assert f(0.6) == pytest.approx(1.0, abs=1e-5) and f(0.3 + 4 * 0.3) == pytest.approx(0.0, abs=1e-5)


def test_x0_mapping_onto_the_humanoid():
    r = robots.load("simtwo_humanoid10_mipsd")
    assert mg.papers.lima.LIMA_X0.shape == (11, 10) and sorted(mg.papers.lima.LIMA_COLUMNS) == sorted(r.joint_names)
    sp = lima.space()
    assert sp.dim == 100 and sp.names[10 * 3 + 4] == "k3_left_ankle_pitch"
    x0 = lima.x0()
    assert x0[10 * 3 + 4] == mg.papers.lima.LIMA_X0[4, 4] == 5.0  # search index 10 k + c = eq. 3 row k + 1, column c
    np.testing.assert_allclose(sp.upper - x0, 2.0)
    np.testing.assert_allclose(x0 - sp.lower, 2.0)
    np.testing.assert_allclose(sp.init_upper - x0, 0.01, atol=1e-6)  # without a warm start: chains start at x0
    ctrl = lima.controller(r, 0.4)
    # t = 0: eq. 3 row 0 is the model's home (standing) pose
    np.testing.assert_allclose(np.asarray(ctrl(jnp.asarray(x0), 0.0)), r.default_pose, atol=1e-6)
    # keyframe k at t = 0.4 (k + 1): k = 4 (row 5): the right leg swings (knee -55) with its hip 45 degrees forward
    q = dict(zip(r.joint_names, np.rad2deg(np.asarray(ctrl(jnp.asarray(x0), 0.4 * 5)))))
    assert q["right_knee"] == pytest.approx(-55, abs=1e-3) and q["right_hip_pitch"] == pytest.approx(45, abs=1e-3)
    assert q["right_ankle_pitch"] == pytest.approx(25, abs=1e-3) and q["left_hip_pitch"] == pytest.approx(25, abs=1e-3)
    assert q["right_hip_roll"] == pytest.approx(-10, abs=1e-3) and q["right_ankle_roll"] == pytest.approx(10, abs=1e-3)


def _ankle_x(q, side, r):
    """The ankle's position ahead of the hip in thigh lengths' units (torso frame, pitch joints only)."""
    h, k = np.deg2rad(q[f"{side}_hip_pitch"]), np.deg2rad(q[f"{side}_knee"])
    return np.sin(h) + np.sin(h + k)


def test_each_lifted_leg_swings_forward():
    """The column reading makes x0 a forward walk: while a leg's knee is bent most (its swing), its
    ankle moves forward relative to the hip; while it carries the robot it moves backward (the
    committed hip-first reading swung the lifted leg backwards)."""
    r = robots.load("simtwo_humanoid10_mipsd")
    rows = [dict(zip(mg.papers.lima.LIMA_COLUMNS, row)) for row in mg.papers.lima.LIMA_X0[1:]]
    right = [_ankle_x(q, "right", r) for q in rows]
    # the right leg's swing: rows 4-6 (keyframes 3-5, knee -40 / -55 / -30): ankle from behind to ahead
    assert right[3] < 0 < right[5] and right[5] - right[3] > 1.0
    # its stance, keyframes 6 .. 9, 0 .. 2: the ankle moves back under and behind the hip
    stance = right[6:] + right[:3]
    assert stance[0] > stance[-1] + 0.9
    left = [_ankle_x(q, "left", r) for q in rows]
    assert left[1] - left[8] > 0.9  # the left leg swings (keyframes 9, 0) from behind to ahead


def _settle(m, d, target, seconds):
    import mujoco

    d.ctrl[:] = target
    for _ in range(int(round(seconds / m.opt.timestep))):
        mujoco.mj_step(m, d)


@pytest.mark.parametrize("k", range(10))
def test_every_keyframe_pose_stands(k):
    """§2.3: x0 is a "stable walking motion": every keyframe pose (eq. 3 rows 1-10), reached
    slowly from the start pose and held 1.5 s on the MIPSD model, stands: the torso never tilts
    beyond 30 degrees (the pose's own lean is up to 25), it comes to rest with a sole flat on the floor."""
    import mujoco

    r = robots.load("simtwo_humanoid10_mipsd")
    m = r.model
    d = mujoco.MjData(m)
    d.qpos[:] = r.qpos0
    d.ctrl[:] = r.default_pose
    mujoco.mj_forward(m, d)
    perm = np.array([mg.papers.lima.LIMA_COLUMNS.index(j) for j in r.joint_names])
    key = np.deg2rad(mg.papers.lima.LIMA_X0[k + 1, perm])
    worst = 0.0
    for u in np.linspace(0, 1, 126)[1:]:  # 1 s smoothstep ramp in 8 ms control periods
        _settle(m, d, r.default_pose + (3 * u**2 - 2 * u**3) * (key - r.default_pose), 0.008)
        worst = max(worst, np.degrees(np.arccos(np.clip(1 - 2 * (d.qpos[4] ** 2 + d.qpos[5] ** 2), -1, 1))))
    for _ in range(15):
        _settle(m, d, key, 0.1)
        worst = max(worst, np.degrees(np.arccos(np.clip(1 - 2 * (d.qpos[4] ** 2 + d.qpos[5] ** 2), -1, 1))))
    feet = [m.geom(g).id for g in r.foot_geoms]
    low = min(feet, key=lambda g: d.geom_xpos[g][2])
    assert worst < 30.0
    assert np.degrees(np.arccos(d.geom_xmat[low][8])) < 5.0 and np.linalg.norm(d.qvel[:3]) < 0.02


@pytest.fixture(scope="module")
def x0_walk():
    """x0 walked natively on the headline (MIPSD) model and on the rigid control, the default walk
    and three cycles longer."""
    out = {}
    for robot in ("simtwo_humanoid10_mipsd", "simtwo_humanoid10"):
        exp = mg.experiments.get("lima", robot=robot, backend="native")
        long = mg.experiments.get("lima", robot=robot, backend="native", duration=exp.config.duration + 3 * 10 * 0.4)
        x = exp.problem.space.expand(jnp.asarray(lima.x0())[None])
        out[robot] = (exp, exp.simulator.rollout(x), long.simulator.rollout(x))
    return out


@pytest.mark.slow
def test_x0_walks_without_falling_on_the_mipsd_model(x0_walk):
    """§2.3 "fully open-loop stable walking motion", §4 f(x0) = 0.089 m: on the identified MIPSD
    robot x0 walks forward at the feet, about the paper's distance, and does not fall in the walk
    nor in three more cycles."""
    exp, s, long = x0_walk["simtwo_humanoid10_mipsd"]
    f = float(lima.fitness.walk_distance(s)[0])
    assert not bool(s.fallen[0]) and not bool(long.fallen[0])
    assert float(long.max_tilt[0]) < np.deg2rad(30)
    assert 0.06 < f < 0.15  # paper 0.089 m; ours 0.115 m
    assert float(lima.fitness.walk_distance(long)[0]) > 2.5 * f  # it keeps walking: each cycle moves it on
    assert abs(float(long.final_xyz[0, 1])) < 0.1  # and does not veer off


@pytest.mark.slow
def test_x0_walks_the_same_on_mjx_as_natively(x0_walk):
    """The headline model's solver settings are converged enough that MJX and native MuJoCo walk x0 alike
    (at 4 Newton / 8 line-search iterations x0 fell on MJX at 1.7 s while it walked natively, and the
    optimised bests' gains were the unconverged solver's)."""
    exp, s, _ = x0_walk["simtwo_humanoid10_mipsd"]
    x = exp.problem.space.expand(jnp.asarray(lima.x0())[None])
    m = exp.simulator.rollout(x, backend="mjx")
    assert not bool(m.fallen[0])
    assert float(lima.fitness.walk_distance(m)[0]) == pytest.approx(float(lima.fitness.walk_distance(s)[0]), abs=2e-3)


@pytest.mark.slow
def test_the_rigid_model_is_a_labelled_control_not_the_default(x0_walk):
    assert mg.papers.lima.LimaConfig().robot == "simtwo_humanoid10_mipsd"
    exp, s, _ = x0_walk["simtwo_humanoid10_mipsd"]
    assert exp.simulator.robot.name == "simtwo_humanoid10_mipsd"
    assert mg.experiments.get("lima").simulator.robot.name == "simtwo_humanoid10_mipsd"
    assert mg.papers.lima.config.RIGID_ROBOT == "simtwo_humanoid10"
    _, rigid, _ = x0_walk["simtwo_humanoid10"]
    assert rigid.measures["support"].shape == (1, 3)  # the control runs the same fitness


def test_soles_cannot_pass_through_each_other():
    """Issue 23: the soles collide. Hung in the air, both hips roll the feet towards each other far
    beyond touching: the soles stop at contact instead of interpenetrating."""
    import mujoco

    r = robots.load("simtwo_humanoid10_mipsd")
    m = r.model
    d = mujoco.MjData(m)
    d.qpos[:] = r.qpos0
    d.qpos[2] = 1.0
    target = np.array(r.default_pose)
    target[r.joint_names.index("left_hip_roll")] = np.deg2rad(-30)  # left foot to the right
    target[r.joint_names.index("right_hip_roll")] = np.deg2rad(30)  # right foot to the left
    lf, rf = m.geom("left_foot").id, m.geom("right_foot").id
    worst = np.inf
    for _ in range(int(1.0 / m.opt.timestep)):
        d.ctrl[:] = target
        mujoco.mj_step(m, d)
        d.qpos[:3], d.qpos[3:7], d.qvel[:6] = [0, 0, 1.0], [1, 0, 0, 0], 0.0  # hold the torso
        worst = min(worst, mujoco.mj_geomDistance(m, d, lf, rf, 0.05, None))
    assert worst > -0.003  # at most a few mm of contact penetration (without the pair: -0.03 m and more)


def test_humanoid_is_ax12_class():
    """models/README.md: AX-12 stall torque 1.5 N m and no-load speed 59 rpm at 12 V, 10 leg servos."""
    r = robots.load("simtwo_humanoid10")
    m = r.model
    assert r.legs is None and r.nu == 10 and r.foot_geoms == ("left_foot", "right_foot")
    np.testing.assert_allclose(m.actuator_forcerange[:, 1], 1.5)
    dof = r.joint_dof_adr()
    np.testing.assert_allclose(m.actuator_forcerange[:, 1] / m.dof_damping[dof], 59 * 2 * math.pi / 60, rtol=0.01)
    assert float(np.sum(m.body_mass)) == pytest.approx(1.45, abs=1e-6)  # identified: torso 0.35 kg


def test_ax12_no_load_speed_and_stall_torque():
    """One knee driven against a huge target error with the robot hung in the air: it turns at the
    no-load speed (torque = 1.5 - 0.243 qdot = 0 at 6.18 rad/s)."""
    import mujoco

    r = robots.load("simtwo_humanoid10")
    m = r.model
    d = mujoco.MjData(m)
    d.qpos[:] = r.qpos0
    d.qpos[2] = 1.0
    d.ctrl[:] = r.default_pose
    i = r.joint_names.index("left_knee")
    d.ctrl[i] = m.actuator_ctrlrange[i, 0]
    speeds = []
    for _ in range(60):
        mujoco.mj_step(m, d)
        d.qvel[:6] = 0.0  # hold the torso
        d.qpos[:3] = [0, 0, 1.0]
        speeds.append(-d.qvel[r.joint_dof_adr()[i]])
    assert max(speeds) == pytest.approx(6.18, rel=0.1)
    assert float(d.actuator_force[i]) == pytest.approx(-1.5, abs=1e-6)


def _summary(support_xy, torso_end_xy=None, yaw=0.0, onset=4.4, unstable=False):
    """A hand-made Summary of a 4.4 s walk: the centre of support moved ``support_xy`` up to the fall
    onset ``onset`` (4.4: no fall), the torso ``torso_end_xy``."""
    z = jnp.zeros(())
    t = support_xy if torso_end_xy is None else torso_end_xy
    fallen = onset < 4.4
    return Summary(torso_xyz=jnp.array([[0.0, 0.0, 0.2], [0.0, 0.0, 0.2]]), torso_rpy=jnp.zeros((2, 3)),
                   final_xyz=jnp.array([t[0], t[1], 0.2]), start_yaw=jnp.asarray(yaw), fallen=jnp.asarray(fallen),
                   fall_time=jnp.asarray(onset), min_height=z, max_tilt=z, foot_contact=jnp.zeros(2),
                   unstable=jnp.asarray(unstable), duration=jnp.asarray(4.4),
                   measures={"support": jnp.array([support_xy[0], support_xy[1], onset])})


def test_walk_distance_is_taken_at_the_feet_up_to_the_fall_onset():
    wd = mg.papers.lima.fitness.walk_distance
    assert float(wd(_summary((0.1, 0.05)))) == pytest.approx(0.1)
    assert float(wd(_summary((0.1, 0.05), yaw=math.pi / 2))) == pytest.approx(0.05)
    assert float(wd(_summary((-0.1, 0.0)))) == pytest.approx(-0.1)  # backwards is negative
    assert float(wd(_summary((0.1, 0.0), unstable=True))) == 0.0
    # a fall's lunge: the torso ends 0.16 m ahead, the feet had moved 0.02 m when the fall began at 2.2 s
    lunge = float(wd(_summary((0.02, 0.0), torso_end_xy=(0.16, 0.0), onset=2.2)))
    assert lunge == pytest.approx(0.02 * 2.2 / 4.4)  # the feet's distance, times the share stood
    assert lunge < float(wd(_summary((0.02, 0.0))))  # a fall scores less than walking as far upright
    assert float(wd(_summary((-0.02, 0.0), onset=2.2))) == pytest.approx(-0.02)  # no share bonus backwards


def test_support_measure_stops_at_the_fall_onset():
    """The measure reads the soles at the first frame the torso tilts beyond the onset angle."""
    m = mg.papers.lima.fitness.support_measure(30.0, 0.1)
    n = 11
    soles = jnp.stack([jnp.linspace(0, 0.1, n), jnp.zeros(n), jnp.zeros(n)], axis=1)
    ang = jnp.deg2rad(jnp.where(jnp.arange(n) >= 6, 60.0, 0.0))  # tilts over from frame 6
    quat = jnp.stack([jnp.cos(ang / 2), jnp.zeros(n), jnp.sin(ang / 2), jnp.zeros(n)], axis=1)
    pos = jnp.tile(jnp.array([0.0, 0.0, 0.2]), (n, 1))
    out = m.reduce({"left_sole_pos": soles, "right_sole_pos": soles, "torso_quat": quat, "torso_pos": pos}, 0.1)
    np.testing.assert_allclose(np.asarray(out), [0.06, 0.0, 0.6], atol=1e-6)
    upright = m.reduce({"left_sole_pos": soles, "right_sole_pos": soles, "torso_quat": quat.at[:].set(quat[0]),
                        "torso_pos": pos}, 0.1)
    np.testing.assert_allclose(np.asarray(upright), [0.1, 0.0, 1.0], atol=1e-6)
    with pytest.raises(ValueError, match="onset_tilt_deg"):
        mg.papers.lima.fitness.support_measure(0.0, 0.1)


@pytest.fixture(scope="module")
def short_lima():
    exp = mg.experiments.get("lima", chains=8, steps=3, iterations=8, max_solutions=2, patience=1, epsilon=2.0)
    x0 = jnp.asarray(lima.x0())
    return exp, exp.run(seeds=2, key=jax.random.PRNGKey(5), x0=x0), float(exp.problem.evaluate(jax.random.PRNGKey(0), x0[None])[0])


@pytest.mark.slow
def test_x0_walks_forward_like_the_paper(short_lima):
    _, _, f_x0 = short_lima
    assert 0.06 < f_x0 < 0.15  # paper: 0.089 m; ours 0.116 m at the feet, without a fall (4.4 s walk)


@pytest.mark.slow
def test_ssa_improves_on_x0_in_one_compiled_run(short_lima):
    exp, r, f_x0 = short_lima
    assert (np.asarray(r.history.best[:, 0]) == pytest.approx(f_x0, abs=1e-6))  # iteration 0 evaluates x0
    assert (np.asarray(r.best_f) > f_x0).all()
    again = exp.problem.evaluate(jax.random.PRNGKey(0), r.best_x)  # the best is reproducible and raw
    np.testing.assert_allclose(again, r.best_f, rtol=1e-5)
    assert (np.asarray(r.state.n_solutions) >= 1).all()
    xs, fs = StretchedSA.solutions(jax.tree.map(lambda a: a[0], r.state))
    assert xs.shape[1] == 100 and (np.abs(xs - lima.x0()) <= 2.0 + 1e-5).all()
    per_seed = StretchedSA.solutions(r.state)  # batched state: one (x, f) pair per seed
    assert len(per_seed) == 2 and [len(f) for _, f in per_seed] == np.asarray(r.state.n_solutions).tolist()
    np.testing.assert_array_equal(per_seed[0][1], fs)
    assert max(f.max() for _, f in per_seed) <= float(np.max(r.best_f)) + 1e-7  # solutions are raw, told points


def test_lima_config_errors_name_the_field():
    with pytest.raises(mg.ConfigError, match="alpha"):
        mg.experiments.get("lima", alpha=-1.0)
    with pytest.raises(mg.ConfigError, match="chains"):
        mg.experiments.get("lima", chains=0)
    with pytest.raises(mg.ConfigError, match="robot"):
        mg.experiments.get("lima", robot="aibo_ers7")
    exp = mg.experiments.get("lima")
    assert (exp.optimizer.delta1, exp.optimizer.delta2, exp.optimizer.kappa) == (100.0, 1.0, 1e-3)


def test_mipsd_gearbox_carries_the_servo_torque():
    """simtwo_humanoid10_mipsd: the servo drives the motor side, the link hangs behind a spring, so
    standing still every servo's torque is the spring's k * deflection (and the knees visibly wind up)."""
    import mujoco

    r = robots.load("simtwo_humanoid10_mipsd")
    m = r.model
    assert r.joint_names == robots.load("simtwo_humanoid10").joint_names  # the gait maps unchanged
    d = mujoco.MjData(m)
    d.qpos[:] = r.qpos0
    d.ctrl[:] = r.default_pose
    for _ in range(int(2.0 / m.opt.timestep)):
        mujoco.mj_step(m, d)
    g = [m.joint(j + "_gearbox").id for j in r.joint_names]
    spring = m.jnt_stiffness[g] * d.qpos[m.jnt_qposadr[g]]
    np.testing.assert_allclose(d.actuator_force, -spring, atol=2e-3)
    knee = r.joint_names.index("left_knee")
    assert abs(spring[knee]) > 0.05 and np.all(m.jnt_stiffness[g] == 40.0)  # identified (scripts/identify_lima.py)
