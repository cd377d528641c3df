"""The kawai throw: the ball is held, released by the elbow, flies ballistically and lands; good
timings throw tens of centimetres; the synchronised curve has an interior optimum; the table
problem and the experiment's config. Native MuJoCo on the CPU (fast)."""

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
    release = int(np.ceil(gait.release_time() / dt)) + 3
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
    assert (d[t >= 0] < 5).all()  # starting after the release drops the ball behind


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
