"""Trust the best (issue 45): the loop ranks on validity first in every optimizer family, callable
inertia runs like its knots and checkpoints, and the generic fall rule is checked past the window."""

import dataclasses
import json
import pathlib

import jax
import jax.numpy as jnp
import numpy as np
import pytest
from optim_cases import FAMILIES

import mjxgait as mg
from mjxgait import fitness, sim
from mjxgait.experiments import gait_problem, walk_problem
from mjxgait.papers.rong2009 import INERTIA_KNOTS, inertia_eq7

GAIN_LIMIT = 0.45  # a "servo gain" above this blows the stand-in rollout up


class _GainStudy:
    """A stand-in simulator of a gain study: parameter 0 scales the servo gain, and a rollout whose
    gain exceeds GAIN_LIMIT blows up (unstable); the others walk backwards, so that under the fall
    score 0 a blown-up rollout would outscore every valid one."""

    def rollout(self, params, variants=None):
        return type("S", (), {"unstable": params[:, 0] > GAIN_LIMIT,
                              "speed": -1.0 - jnp.sum((params - 0.3) ** 2, axis=1)})()


SPACE = mg.ParamSpace(["gain", "b", "c"], [0.0, 0.0, 0.0], [1.0, 1.0, 1.0])


@pytest.mark.parametrize("family", sorted(FAMILIES))
def test_no_family_reports_a_blown_up_best(family):
    """Under the default invalid score (the fall score 0) a blow-up was every family's best with a
    finite score 0.0; now the loop ranks valid candidates first: a valid best is never a blow-up,
    and a seed without a valid candidate reports -inf with best_valid False."""
    problem = gait_problem(SPACE, _GainStudy(), lambda s: s.speed)  # invalid_fitness: the fall score
    assert problem.invalid_fitness == fitness.FALL_SCORE
    # warm-started on a blow-up (gain 0.5), as a study starting from a hand-made gait would
    r = mg.run_seeds(problem, FAMILIES[family](), seeds=3, iterations=4, key=jax.random.PRNGKey(1),
                     x0=jnp.array([0.5, 0.5, 0.5]))
    assert int(np.sum(r.history.invalid)) > 0, "the study must blow some rollouts up"
    valid, best_f, gain = np.asarray(r.best_valid), np.asarray(r.best_f), np.asarray(r.best_x)[:, 0]
    assert valid.any()
    assert np.all(gain[valid] <= GAIN_LIMIT) and np.all(best_f[valid] < 0)  # walks backwards: a real score
    assert np.all(best_f[~valid] == -np.inf)  # never an unstable best with a finite score
    assert np.all(np.asarray(r.history.best)[valid] < 0) and np.all(np.asarray(r.history.iteration_best) <= 0)


def test_a_run_that_only_blows_up_has_no_valid_best():
    problem = gait_problem(SPACE, _GainStudy(), lambda s: s.speed)
    x0 = jnp.array([0.9, 0.5, 0.5])
    r = mg.run(problem, mg.optim.HillClimb(dim=3, neighbourhood="axis", step=0.01), x0=x0, iterations=2)
    assert not bool(r.best_valid) and float(r.best_f) == -np.inf
    assert int(np.sum(r.history.invalid)) > 0


def test_callable_inertia_equals_its_knots():
    """PSO(inertia=rong2009.inertia_eq7) failed with "params.inertia_w holds NaN"; it runs the same
    swarm as the knots of eq. 7 (float32 rounding of the two formulas apart)."""
    problem = mg.benchmarks.sphere(4)
    runs = [mg.run_seeds(problem, mg.optim.PSO(swarm_size=8, inertia=w), seeds=3, iterations=30)
            for w in (inertia_eq7, INERTIA_KNOTS["eq7"])]
    a, b = runs
    np.testing.assert_allclose(a.history.metrics.inertia, b.history.metrics.inertia, rtol=1e-6, atol=1e-7)
    np.testing.assert_allclose(a.history.best, b.history.best, rtol=1e-4, atol=1e-6)
    np.testing.assert_allclose(a.best_x, b.best_x, rtol=1e-3, atol=1e-5)


def test_callable_inertia_checkpoints_and_resumes(tmp_path):
    """A run with a callable inertia stopped after its first chunk (a past deadline) and run again
    goes on from its checkpoint to the uninterrupted result."""
    import time

    from mjxgait.checkpoint import TimeBudgetReached

    problem = mg.benchmarks.sphere(3)
    opt = mg.optim.PSO(swarm_size=6, inertia=inertia_eq7)
    plain = mg.run_seeds(problem, opt, seeds=2, iterations=8)
    ck = tmp_path / "run.npz"
    with pytest.raises(TimeBudgetReached):
        mg.run_seeds(problem, opt, seeds=2, iterations=8, checkpoint=ck, checkpoint_every=3, deadline=time.monotonic())
    assert ck.is_file()
    resumed = mg.run_seeds(problem, opt, seeds=2, iterations=8, checkpoint=ck, checkpoint_every=3)
    np.testing.assert_array_equal(resumed.history.best, plain.history.best)
    np.testing.assert_array_equal(resumed.history.metrics.inertia, plain.history.metrics.inertia)
    np.testing.assert_array_equal(resumed.best_x, plain.best_x)


def _collapse(robot):
    """A controller that stands until t = p[0], then drives every servo to its lower limit (the Aibo
    folds and sinks below half its standing height some 0.3 s later)."""
    pose, lo = jnp.asarray(robot.default_pose, jnp.float32), jnp.asarray(robot.joint_lower, jnp.float32)
    return lambda p, t: jnp.where(t >= p[0], lo, pose)


def test_a_fall_in_the_settle_period_scores_as_fallen():
    """Generic fitness (STUDY_RULES rule 7): a robot that starts to fall at the window's edge stands
    in the window (its speed is a score) but falls in the settle period: walk_problem scores it as
    fallen; one that keeps standing keeps its score."""
    robot = mg.robots.load("aibo_ers7")
    space = mg.ParamSpace(["collapse_at"], [0.0], [10.0])
    window = sim.Simulator(robot, _collapse(robot), duration=0.5, backend="native")
    x = jnp.array([[0.45], [5.0]])  # collapses at the window's edge; stands throughout
    key = jax.random.PRNGKey(0)
    in_window, _ = gait_problem(space, window, fitness.forward_speed).sanitized(key, x)
    settled, _ = walk_problem(space, window, settle=0.5).sanitized(key, x)
    assert np.all(np.asarray(in_window) != fitness.FALL_SCORE)  # the window alone does not see the fall
    assert float(settled[0]) == fitness.FALL_SCORE and float(settled[1]) != fitness.FALL_SCORE
    assert float(settled[1]) == pytest.approx(float(in_window[1]), abs=1e-4)  # the window's speed, cm/s
    s = dataclasses.replace(window, duration=1.0).rollout(x)
    np.testing.assert_allclose(np.asarray(s.max_tilt_deg), np.rad2deg(np.asarray(s.max_tilt)), rtol=1e-6)
    with pytest.raises(mg.ConfigError, match="settle"):
        walk_problem(space, window, settle=-1.0)


@pytest.fixture(scope="module")
def gain_study():
    """A real gain study on the Aibo (native MuJoCo, 0.2 s walks): search vector (log10 servo gain
    scale, fore / hind step height as fractions of their range) over one fixed random trot. Scaling
    the servo gain and force range by 1e4 or more blows the simulation up (the native backend flags
    it, test_faults::test_native_blow_ups_are_flagged_not_silently_reset). The score is the forward
    speed minus 100 cm/s, so every valid walk scores below the fall score 0 that a blow-up gets."""
    exp = mg.experiments.get("rong2009", backend="native", duration=0.2)
    sp, simulator = exp.problem.space, exp.simulator
    m = simulator.robot.model
    base = jnp.asarray(sp.expand(sp.sample(jax.random.PRNGKey(0), 1))[0])
    i_f, i_h = sp.names.index("fore_step_height"), sp.names.index("hind_step_height")
    lo, hi = jnp.asarray(sp.full_lower), jnp.asarray(sp.full_upper)
    gp, bp, fr = (jnp.asarray(a) for a in (m.actuator_gainprm, m.actuator_biasprm, m.actuator_forcerange))

    def evaluate(key, x):
        n = x.shape[0]
        full = jnp.broadcast_to(base, (n, base.shape[0]))
        for col, i in ((1, i_f), (2, i_h)):
            full = full.at[:, i].set(lo[i] + x[:, col] * (hi[i] - lo[i]))
        g = 10.0 ** x[:, 0]
        variants = {"actuator_gainprm": jnp.broadcast_to(gp, (n,) + gp.shape).at[:, :, 0].multiply(g[:, None]),
                    "actuator_biasprm": jnp.broadcast_to(bp, (n,) + bp.shape).at[:, :, 1].multiply(g[:, None]),
                    "actuator_forcerange": jnp.broadcast_to(fr, (n,) + fr.shape) * g[:, None, None]}
        s = simulator.rollout(full, variants=variants)
        return jnp.where(s.unstable, jnp.nan, fitness.forward_speed(s) - 100.0)

    space = mg.ParamSpace(["log10_gain", "fore_step", "hind_step"], [0.0, 0.0, 0.0], [8.0, 1.0, 1.0])
    return mg.Problem(space, evaluate, invalid_fitness=fitness.FALL_SCORE, name="aibo_gain_study")


@pytest.mark.slow  # a native rollout inside each family's compiled loop
@pytest.mark.parametrize("family", sorted(FAMILIES))
def test_a_real_gain_study_reports_no_unstable_best(gain_study, family):
    r = mg.run_seeds(gain_study, FAMILIES[family](), seeds=2, iterations=3, key=jax.random.PRNGKey(2),
                     x0=jnp.array([6.0, 0.5, 0.5]))  # warm-started on a blow-up
    assert int(np.sum(r.history.invalid)) > 0
    valid, best_f = np.asarray(r.best_valid), np.asarray(r.best_f)
    assert np.all(best_f[~valid] == -np.inf)
    assert np.all(best_f[valid] < 0)  # a walk's score, never the blow-up's 0
    if valid.any():  # the reported bests walk again without blowing up
        again, bad = gain_study.sanitized(jax.random.PRNGKey(0), jnp.asarray(r.best_x)[valid])
        assert not bool(jnp.any(bad)) and np.allclose(np.asarray(again), best_f[valid], atol=1e-3)


@pytest.mark.slow  # a native loop and a result folder of one's own robot
def test_an_own_robot_folder_walks_its_best_again(tmp_path):
    """The own-robot path (docs/own-robot.md) with the generic problem: the result folder
    records the best walked again at twice the duration, its tilt in degrees and the gait measures,
    and `report` shows them."""
    import warnings

    from mjxgait import results, runs

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", mg.robots.MjcfWarning)
        robot = mg.robots.from_mjcf(pathlib.Path(__file__).parent / "data" / "user_quadruped.xml")
    gait = mg.gaits.cpg_gait(robot, "trot")
    simulator = gait.simulator(duration=0.5)
    problem = walk_problem(gait.space, simulator, settle=0.3, name="user_trot")
    opt = mg.optim.PSO.spso2006(swarm_size=4)
    res = mg.run_seeds(problem, opt, seeds=2, iterations=2)

    @dataclasses.dataclass(frozen=True)
    class UserTrot:
        robot: str = "user_quadruped.xml"

    exp = mg.experiments.Experiment(name="user_trot", config=UserTrot(), problem=problem, optimizer=opt, iterations=2,
                                    simulator=simulator, fitness_label="forward speed (cm/s)", fitness_unit="cm/s")
    summary = results.write(exp, res, tmp_path, wall_s=1.0, seeds=2, key=0, video=False)
    walk = json.loads((tmp_path / "best.json").read_text())["walk"]
    assert walk["rewalk"]["duration_s"] == pytest.approx(1.0) and summary["best_valid"] is True
    assert set(walk["window"]["gait"]["swing_clearance_m"]) == set(robot.foot_geoms)
    text = runs.report(tmp_path)
    assert "| window | 0.5 s |" in text and "| FR_calf_foot |" in text
