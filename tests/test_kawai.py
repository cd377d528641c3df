"""The kawai throw: the ball is held, released by the elbow, flies ballistically and lands; good
timings throw tens of centimetres; the synchronised curve has an interior optimum; the table
problem and the experiment's config. Native MuJoCo on the CPU (fast)."""

import copy
import dataclasses

import jax
import jax.numpy as jnp
import mujoco
import numpy as np
import pytest

import mjxgait as mg
from mjxgait import fitness, robots, sim
from mjxgait.papers.kawai import gait
from mjxgait.papers import kawai

ROBOT = robots.load("vision4g_throw")


@pytest.fixture(scope="module")
def thrower():
    return kawai.simulator(kawai.KawaiConfig(backend="native"))


def test_stands_holding_the_ball_5s():
    m = ROBOT.model
    d = mujoco.MjData(m)
    d.qpos[:] = ROBOT.qpos0
    d.ctrl[:] = ROBOT.default_pose
    ball, hand = m.body("ball").id, m.geom("l_hand").id
    mujoco.mj_forward(m, d)
    rel0 = d.xpos[ball] - d.geom_xpos[hand]
    floor = m.geom("floor").id
    for _ in range(int(5.0 / m.opt.timestep)):
        mujoco.mj_step(m, d)
        touching = any({c.geom1, c.geom2} == {floor, m.geom("ball").id} for c in d.contact[: d.ncon])
        assert not touching
    assert np.linalg.norm(d.xpos[ball] - d.geom_xpos[hand] - rel0) < 2e-3  # still in the hands
    assert d.xpos[ball][2] > 0.35 and d.qpos[2] > 0.9 * ROBOT.stand_height


def test_release_flies_ballistically_and_lands(thrower):
    good = jnp.array([[-1.0, -4.0, 0.0]])
    s = thrower.rollout(good)
    d_cm = float(mg.papers.kawai.fitness.throw_distance(s)[0])
    assert 30.0 < d_cm < 150.0  # tens of centimetres (Kawai et al.: 59 cm optimum)
    frames = thrower.record(good)[0]
    pos = np.asarray(thrower.layout.get(frames, "ball_pos"))
    hit = np.asarray(thrower.layout.get(frames, "ball_floor"))[:, 0] > 0.5
    dt = ROBOT.control_period
    release = int(np.ceil(gait.release_time(gait.opening_delay(ROBOT)) / dt)) + 3
    land = int(np.argmax(hit))
    assert land > release + 20 and not hit[:release].any()
    # free flight: the ball's vertical acceleration is gravity, its horizontal velocity constant
    t = np.arange(release, land - 2) * dt
    az = 2 * np.polyfit(t, pos[release:land - 2, 2], 2)[0]
    assert az == pytest.approx(-9.81, rel=0.03)
    vx = np.diff(pos[release:land - 2, 0]) / dt
    assert np.ptp(vx) < 0.05 and vx.mean() > 0.5  # m/s, thrown forward
    np.testing.assert_allclose(float(s.measures["ball_landing"][0, 0]) * 100, d_cm, rtol=1e-6)


def test_without_the_release_the_ball_is_never_thrown(thrower):
    r = ROBOT
    grip = float(r.default_pose[2])

    def never_release(p, t):
        return gait.throw_timing(p, t, grip).replace(eq_active=jnp.ones((1,), bool))

    s = sim.Simulator(r, never_release, duration=1.2, measures=[fitness.ball_landing()], backend="native")
    x = jnp.array([[-1.0, -4.0, 0.0]])
    held = s.rollout(x).measures["ball_landing"][0]
    thrown = thrower.rollout(x).measures["ball_landing"][0]
    # still in the hands, the ball reaches the floor only with the falling robot: an arm's length
    # ahead of the toe (< 30 cm), later than the thrown ball and far short of it
    assert float(held[0]) < 0.3 and float(held[0]) < float(thrown[0]) - 0.15


def test_synchronised_curve_has_an_interior_optimum(thrower):
    t = np.arange(-5, 3, dtype=np.float32)
    d = np.asarray(mg.papers.kawai.fitness.throw_distance(thrower.rollout(jnp.asarray(np.stack([t, t, t], 1)))))
    i = int(np.argmax(d))
    assert 0 < i < 7 and d[i] > 30.0  # a clear maximum inside [-5, 2], tens of cm
    assert d[i] > d[0] + 15 and d[i] > d[-1] + 15
    assert (d[t >= 0] < 5).all()  # starting after the release drops the ball near or behind the toe
    assert (d < 0).any()  # signed: a ball behind the toe scores negative (issue 25)


def test_release_is_a_hand_opening_in_every_throw():
    """The grip lets go when the hands have opened RELEASE_OPEN_DEG beyond the grip: the open-loop
    delay of gait.opening_delay matches the elbow's opening in full throws to one control period,
    and the weld holds until then."""
    m, dt = ROBOT.model, ROBOT.control_period
    grip = float(ROBOT.default_pose[2])
    el = m.jnt_qposadr[m.joint("l_elbow").id]
    delay = gait.opening_delay(ROBOT)
    assert 0.02 < delay < 0.04 and gait.opening_delay(ROBOT, 0.0) == 0.0
    assert gait.opening_delay(ROBOT, 30.0) > delay + 0.02  # a wider opening takes longer
    t0 = gait.release_time()
    sub = int(round(dt / m.opt.timestep))
    for x in [(-5, -5, -5), (-1, -4, -4), (2, 2, 2), (2, -5, 2)]:
        d = mujoco.MjData(m)
        d.qpos[:] = ROBOT.qpos0
        opened_at = released_at = None
        for k in range(int(0.5 / dt)):
            c = gait.throw_timing(jnp.array(x, jnp.float32), jnp.asarray(k * dt), grip, delay)
            d.ctrl[:] = np.asarray(c.ctrl)
            d.eq_active[0] = bool(np.asarray(c.eq_active)[0])
            if released_at is None and not d.eq_active[0]:
                released_at = k * dt
            for _ in range(sub):
                mujoco.mj_step(m, d)
            if opened_at is None and k * dt + dt > t0 and grip - d.qpos[el] >= np.deg2rad(gait.RELEASE_OPEN_DEG):
                opened_at = k * dt + dt
        assert abs(released_at - opened_at) <= dt + 1e-9, (x, released_at, opened_at)
    with pytest.raises(ValueError, match="open_deg"):
        gait.opening_delay(ROBOT, 60.0)
    with pytest.raises(ValueError, match="delay"):
        gait.release_time(-0.01)
    with pytest.raises(mg.ConfigError, match="release_open_deg"):
        mg.experiments.get("kawai", release_open_deg=-1.0)


def test_landing_distance_is_signed():
    """Behind the toe is negative, not 0 (Kawai et al. state no rule for it, §4); an unlanded ball or
    an unstable simulation scores the fall score."""
    class S:
        measures = {"ball_landing": jnp.array([[-0.2, 1.0, 0.5], [0.3, 1.0, 0.5], [0.0, 0.0, 0.0], [0.4, 1.0, 0.5]])}
        unstable = jnp.array([False, False, False, True])

    np.testing.assert_allclose(np.asarray(mg.papers.kawai.fitness.throw_distance(S)), [-20.0, 30.0, 0.0, 0.0], atol=1e-5)


def test_the_soles_collide_with_each_other():
    """Issue 23: every humanoid's feet collide; move the right sole onto the left one."""
    m = ROBOT.model
    lf, rf = m.geom("l_foot").id, m.geom("r_foot").id
    assert any({int(a), int(b)} == {lf, rf} for a, b in zip(m.pair_geom1, m.pair_geom2))
    m2 = copy.deepcopy(m)
    d = mujoco.MjData(m2)
    d.qpos[:] = ROBOT.qpos0
    m2.geom_pos[rf, 1] += 0.06  # 7 cm apart, 6 cm wide: 1 cm overlap
    mujoco.mj_forward(m2, d)
    assert any({d.contact[i].geom1, d.contact[i].geom2} == {lf, rf} for i in range(d.ncon))


def test_existing_pso_starts_uniformly_and_the_proposed_around_the_start():
    """§2.2: the existing PSO places its initial particles at random; the modified one draws them
    from N(x0, 3) around the initial value."""
    x0 = jnp.array([-5.0, -5.0, -5.0])
    spread = {}
    for method in ("pso", "fr_pso"):
        opt = kawai.optimizer(method, "knee", swarm_size=20)
        p = opt.default_params
        state = opt.init(jax.random.PRNGKey(0), kawai.space(), p, x0)
        ask, _ = opt.ask(jax.random.PRNGKey(1), state, p)
        spread[method] = float(np.mean(np.asarray(ask.x)[:, 0]))
    assert spread["pso"] > -3.0 and spread["fr_pso"] < -3.5  # uniform on [-5, 2] (mean -1.5) vs near -5
    assert kawai.pso(start="uniform").inner.init_positions == "uniform" and kawai.pso().inner.init_positions == "normal"
    with pytest.raises(ValueError, match="start"):
        kawai.pso(start="random")


def test_problem_trials_and_noise():
    cfg = kawai.KawaiConfig(backend="native")
    p = kawai.problem(cfg)
    x = jnp.array([[-1.0, -4.0, 0.0]] * 2)
    a = p.evaluate(jax.random.PRNGKey(0), x)
    b = p.evaluate(jax.random.PRNGKey(0), x)
    c = p.evaluate(jax.random.PRNGKey(1), x)
    np.testing.assert_array_equal(a, b)  # same key, same trials
    assert float(a[0]) != float(a[1]) and not np.array_equal(np.asarray(a), np.asarray(c))  # trial noise
    quiet = kawai.problem(dataclasses.replace(cfg, noise_deg=0.0)).evaluate(jax.random.PRNGKey(0), x)
    assert float(quiet[0]) == float(quiet[1])


def test_table_problem_and_exhaustive_on_a_known_function():
    space = mg.ParamSpace(["a", "b"], [-1, 0], [1, 3], integer=["a", "b"])
    prob = mg.Problem(space, lambda k, x: 10 * x[:, 0] + x[:, 1])
    land = mg.landscape.exhaustive(prob)
    assert land.points.shape == (12, 2) and land.grid().shape == (3, 4)
    np.testing.assert_array_equal(land.grid()[2], [10, 11, 12, 13])
    np.testing.assert_array_equal(land.argmax()[0], [1, 3])
    t = mg.landscape.table_problem(space, land.fitness)
    np.testing.assert_array_equal(t.evaluate(None, jnp.array([[0.2, 2.6], [-1.0, 0.0], [5.0, 9.0]])), [3, -10, 13])
    with pytest.raises(ValueError, match="integer"):
        mg.landscape.exhaustive(mg.Problem(mg.ParamSpace(["a"], [0], [1]), lambda k, x: x[:, 0]))
    with pytest.raises(ValueError, match="shape"):
        mg.landscape.table_problem(space, np.zeros(5))


def test_experiment_config():
    exp = mg.experiments.get("kawai")
    assert exp.problem.space.search_names == ("t_s", "t_w", "t_k")
    assert exp.config.trials == 2 and exp.problem.space.integer_mask.all()
    assert isinstance(exp.optimizer, mg.optim.wrappers.FreezeRelease)
    assert exp.optimizer.order == ((2,), (0,))  # names resolved at construction: t_k, then t_s
    with pytest.raises(mg.ConfigError, match="method"):
        mg.experiments.get("kawai", method="ga")
    with pytest.raises(mg.ConfigError, match="release"):
        mg.experiments.get("kawai", release="elbow")
    with pytest.raises(mg.ConfigError, match="noise_deg"):
        mg.experiments.get("kawai", noise_deg=-1.0)
    with pytest.raises(mg.ConfigError, match="world"):
        mg.experiments.get("kawai", world="paper")
    pso = kawai.optimizer("pso", swarm_size=20)
    assert pso.population_size == 20 and pso.patience == 3


def test_experiment_hill_climber_starts_on_the_integer_lattice():
    """Without x0 (e.g. from the CLI) the climber's random start is rounded: every asked point is
    an integer timing, so distinct points are distinct timings."""
    opt = kawai.optimizer("fr_hc", "knee")
    p = opt.default_params
    state = opt.init(jax.random.PRNGKey(3), kawai.space(), p)
    ask, _ = opt.ask(jax.random.PRNGKey(4), state, p)
    np.testing.assert_array_equal(ask.x, np.round(ask.x))
