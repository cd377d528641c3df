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
    r = robots.load("simtwo_humanoid10")
    assert mg.papers.lima.LIMA_X0.shape == (11, 10) and sorted(mg.papers.lima.LIMA_COLUMNS) == sorted(r.joint_names)
    sp = lima.space()
    assert sp.dim == 100 and sp.names[10 * 3 + 4] == "k3_right_hip_pitch"
    x0 = lima.x0()
    assert x0[10 * 3 + 4] == mg.papers.lima.LIMA_X0[4, 4] == 5.0  # search index 10 k + c = eq. 3 row k + 1, column c
    np.testing.assert_allclose(sp.upper - x0, 2.0)
    np.testing.assert_allclose(x0 - sp.lower, 2.0)
    np.testing.assert_allclose(sp.init_upper - x0, 0.01, atol=1e-6)  # without a warm start: chains start at x0
    ctrl = lima.controller(r, 0.3)
    # t = 0: eq. 3 row 0 is the model's home (standing) pose
    np.testing.assert_allclose(np.asarray(ctrl(jnp.asarray(x0), 0.0)), r.default_pose, atol=1e-6)
    # keyframe k at t = 0.3 (k + 1): e.g. k = 4 (row 5): left knee -55, left ankle pitch 45, right hip roll 10
    q = dict(zip(r.joint_names, np.rad2deg(np.asarray(ctrl(jnp.asarray(x0), 0.3 * 5)))))
    assert q["left_knee"] == pytest.approx(-55, abs=1e-3) and q["left_ankle_pitch"] == pytest.approx(45, abs=1e-3)
    assert q["right_hip_roll"] == pytest.approx(10, abs=1e-3) and q["right_ankle_roll"] == pytest.approx(-10, abs=1e-3)


def test_humanoid_is_ax12_class():
    """models/README.md: AX-12 stall torque 1.5 N m and no-load speed 59 rpm at 12 V, 10 leg servos."""
    r = robots.load("simtwo_humanoid10")
    m = r.model
    assert r.legs is None and r.nu == 10 and r.foot_geoms == ("left_foot", "right_foot")
    np.testing.assert_allclose(m.actuator_forcerange[:, 1], 1.5)
    dof = r.joint_dof_adr()
    np.testing.assert_allclose(m.actuator_forcerange[:, 1] / m.dof_damping[dof], 59 * 2 * math.pi / 60, rtol=0.01)
    assert float(np.sum(m.body_mass)) == pytest.approx(1.65, abs=1e-6)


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


def _summary(end_xy, yaw=0.0, fallen=False, fall_time=3.0, unstable=False):
    z = jnp.zeros(())
    return Summary(torso_xyz=jnp.array([[0.0, 0.0, 0.2], [0.0, 0.0, 0.2]]), torso_rpy=jnp.zeros((2, 3)),
                   final_xyz=jnp.array([end_xy[0], end_xy[1], 0.2]), start_yaw=jnp.asarray(yaw), fallen=jnp.asarray(fallen),
                   fall_time=jnp.asarray(fall_time), min_height=z, max_tilt=z, foot_contact=jnp.zeros(2),
                   unstable=jnp.asarray(unstable), duration=jnp.asarray(3.0), measures={})


def test_walk_distance_fall_rule():
    assert float(mg.papers.lima.fitness.walk_distance(_summary((0.1, 0.05)))) == pytest.approx(0.1)
    assert float(mg.papers.lima.fitness.walk_distance(_summary((0.1, 0.05), yaw=math.pi / 2))) == pytest.approx(0.05)
    assert float(mg.papers.lima.fitness.walk_distance(_summary((0.1, 0.0), fallen=True, fall_time=1.5))) == pytest.approx(0.05)
    assert float(mg.papers.lima.fitness.walk_distance(_summary((-0.1, 0.0)))) == pytest.approx(-0.1)
    assert float(mg.papers.lima.fitness.walk_distance(_summary((0.1, 0.0), unstable=True))) == 0.0


@pytest.fixture(scope="module")
def short_lima():
    exp = mg.experiments.get("lima", chains=8, steps=3, iterations=8, max_solutions=2, patience=1)
    x0 = jnp.asarray(lima.x0())
    return exp, exp.run(seeds=2, key=jax.random.PRNGKey(5), x0=x0), float(exp.problem.evaluate(jax.random.PRNGKey(0), x0[None])[0])


def test_x0_walks_forward_like_the_paper(short_lima):
    _, _, f_x0 = short_lima
    assert 0.04 < f_x0 < 0.15  # paper: 0.089 m; ours 0.080 m (a 3.3 s walk; x0 falls at 1.6 s, see the notebook)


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
    assert abs(spring[knee]) > 0.05 and np.all(m.jnt_stiffness[g] == 30.0)
