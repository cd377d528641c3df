"""The fault table of docs/faults.md: each bad input fails early with a message naming it, and a
numerical fault never reaches a result (the rows marked "found" were seen by a new user)."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import mjxgait as mg
from mjxgait import sim
from mjxgait.experiments import gait_problem


@pytest.fixture(scope="module")
def aibo():
    return mg.robots.load("aibo_ers7")


def test_space_constant_outside_its_bounds_is_refused():
    with pytest.raises(ValueError, match="constant 'b' = 5.0 lies outside"):
        mg.ParamSpace(["a", "b"], [0, 0], [1, 1], constants={"b": 5.0})
    s = mg.ParamSpace(["a", "b"], [0, 0], [1, 1], constants={"b": 1.0})  # on the bound: fine
    assert s.dim == 1


def test_simulator_bad_arguments_are_named(aibo):
    stand = lambda p, t: jnp.zeros(12)  # noqa: E731
    with pytest.raises(ValueError, match="shorter than one control period"):
        sim.Simulator(aibo, stand, duration=0.001)
    with pytest.raises(TypeError, match="must be a Robot"):
        sim.Simulator(3, stand)
    with pytest.raises(ValueError, match="unknown robot 'sony_ers111'"):
        sim.Simulator("sony_ers111", stand)
    assert sim.Simulator("sony_ers110", stand).robot.name == "sony_ers110"  # a name is loaded
    s = sim.Simulator(aibo, lambda p, t: jnp.zeros(5), duration=0.1)
    with pytest.raises(ValueError, match=r"ctrl of shape \(5,\); aibo_ers7 needs \(12,\)"):
        s.rollout(jnp.zeros((1, 3)))


def test_search_vector_without_expand_is_refused():
    exp = mg.experiments.get("rong2009", duration=0.1)
    space = exp.problem.space
    with pytest.raises(ValueError, match="space.expand"):
        exp.simulator.rollout(space.sample(jax.random.PRNGKey(0), 1)[:, :-1])


def test_malformed_mjcf_names_the_file(tmp_path, monkeypatch):
    (tmp_path / "broken.xml").write_text("<mujoco><worldbody><geom type='sphere'/></worldbody>")
    for module in (mg.robots.model, mg.robots.discover):  # where available() and load() look the folder up
        monkeypatch.setattr(module, "models_dir", lambda: tmp_path)
    mg.robots.load.cache_clear()
    try:
        with pytest.raises(ValueError, match=r"robot 'broken': MuJoCo cannot load .*broken.xml"):
            mg.robots.load("broken")
    finally:
        mg.robots.load.cache_clear()


def test_integer_fitness_is_ranked_as_float():
    space = mg.ParamSpace(["a"], [0], [1])
    p = mg.Problem(space, lambda k, x: (10 * x[:, 0]).astype(jnp.int32))
    r = mg.run(p, mg.optim.PSO(swarm_size=4), iterations=3)
    assert float(r.best_f) == pytest.approx(np.floor(10 * float(r.best_x[0])))


class _Blowup:
    """A stand-in simulator: candidate 0 of every batch blows up, the others walk backwards."""

    def rollout(self, params, variants=None):
        n = params.shape[0]
        return type("S", (), {"unstable": jnp.arange(n) == 0, "speed": -1.0 - params[:, 0]})()


def test_unstable_rollouts_are_invalid_and_get_the_invalid_score():
    space = mg.ParamSpace(["a"], [0], [1])
    p = gait_problem(space, _Blowup(), lambda s: s.speed, invalid_fitness=-jnp.inf)
    f, bad = p.sanitized(jax.random.PRNGKey(0), jnp.full((3, 1), 0.5))
    assert bad.tolist() == [True, False, False] and f[0] == -jnp.inf and f[1] == pytest.approx(-1.5)
    r = mg.run(p, mg.optim.PSO(swarm_size=3), iterations=2)
    assert int(np.sum(r.history.invalid)) == 2 and np.isfinite(r.best_f)  # an unstable never becomes the best


def test_a_converged_run_counts_each_invalid_evaluation_once():
    """A hill climber stuck next to a NaN point evaluates it once; the loop then repeats its last
    record, and the per-iteration invalid counts must still sum to 1 (summary.csv sums them)."""
    space = mg.ParamSpace(["x"], [-3.0], [3.0], integer=["x"])

    def f(key, x):
        return jnp.where(x[:, 0] == 1.0, jnp.nan, -x[:, 0] ** 2)

    r = mg.run(mg.Problem(space, f), mg.optim.HillClimb(dim=1, integer=True), key=jax.random.PRNGKey(0),
               iterations=8, x0=jnp.array([3.0]))
    assert bool(r.history.done[-1]) and float(r.best_x[0]) == 2.0
    assert int(jnp.sum(r.history.invalid)) == 1


def test_a_run_with_no_finite_candidate_reports_a_point_it_evaluated():
    space = mg.ParamSpace(["a", "b"], [1.0, 1.0], [2.0, 2.0])
    r = mg.run(mg.Problem(space, lambda k, x: jnp.full(x.shape[:1], jnp.nan)), mg.optim.PSO(swarm_size=4),
               key=jax.random.PRNGKey(0), iterations=2)
    assert float(r.best_f) == -np.inf and int(jnp.sum(r.history.invalid)) == 8
    assert bool(jnp.all((r.best_x >= 1.0) & (r.best_x <= 2.0)))  # not zeros: outside the box


def test_problem_refuses_a_plus_inf_invalid_score_and_complex_fitness():
    space = mg.ParamSpace(["a"], [0.0], [1.0])
    with pytest.raises(ValueError, match="invalid_fitness"):
        mg.Problem(space, lambda k, x: x[:, 0], invalid_fitness=float("inf"))
    with pytest.raises(ValueError, match="invalid_fitness"):
        mg.Problem(space, lambda k, x: x[:, 0], invalid_fitness=float("nan"))
    with pytest.raises(TypeError, match="complex"):
        mg.Problem(space, lambda k, x: x[:, 0] + 1j).sanitized(jax.random.PRNGKey(0), jnp.zeros((2, 1)))


def test_native_blow_ups_are_flagged_not_silently_reset():
    """MuJoCo resets a diverged simulation to its start pose unless auto-reset is disabled: a trot
    with servo gain and force range scaled by 1e4 and 1e8 blows up and must be flagged unstable
    (before the fix the native backend reported them as standing robots)."""
    exp = mg.experiments.get("rong2009", backend="native", duration=0.3)
    m = exp.simulator.robot.model
    x = np.asarray(exp.problem.space.expand(exp.problem.space.sample(jax.random.PRNGKey(0), 1)))
    gains = np.array([1.0, 1e4, 1e8])
    gp = np.repeat(m.actuator_gainprm[None], 3, 0)
    bp = np.repeat(m.actuator_biasprm[None], 3, 0)
    gp[:, :, 0] *= gains[:, None]
    bp[:, :, 1] *= gains[:, None]
    fr = np.repeat(m.actuator_forcerange[None], 3, 0) * gains[:, None, None]
    s = exp.simulator.rollout(jnp.repeat(jnp.asarray(x), 3, 0), variants={
        "actuator_gainprm": jnp.asarray(gp), "actuator_biasprm": jnp.asarray(bp), "actuator_forcerange": jnp.asarray(fr)})
    assert np.asarray(s.unstable).tolist() == [False, True, True]


@pytest.mark.parametrize("family,field,value", [
    ("pso", "c1", np.nan), ("pso", "inertia_w", np.nan), ("pso", "vmax_fraction", -1.0),
    ("sa", "t0", -1.0), ("ssa", "epsilon", 0.0), ("hillclimb", "step", 0.0),
    ("policy_gradient", "eta", 0.0), ("ssea", "p_mutation", 1.5),
])
def test_params_passed_to_run_are_validated_before_tracing(family, field, value):
    """The sweep path (``params=``, docs/optimizers.md) once ran NaN or out-of-range hyperparameters silently
    into NaN states; now each family's ranges are checked on concrete params."""
    opt = {"pso": lambda: mg.optim.PSO(swarm_size=4), "sa": lambda: mg.optim.SimulatedAnnealing(chains=2, steps=2),
           "ssa": lambda: mg.optim.StretchedSA(chains=2, steps=2), "hillclimb": lambda: mg.optim.HillClimb(dim=2),
           "policy_gradient": lambda: mg.optim.PolicyGradient(perturbations=2),
           "ssea": lambda: mg.optim.SteadyStateEA(population=6, batch=1)}[family]()
    leaf = getattr(opt.default_params, field)
    params = opt.default_params.replace(**{field: jnp.full(jnp.shape(leaf), value, jnp.asarray(leaf).dtype)})
    with pytest.raises(ValueError, match=field):
        mg.run(mg.benchmarks.sphere(2), opt, key=jax.random.PRNGKey(0), iterations=1, params=params)


def test_a_warm_start_with_nan_is_refused():
    with pytest.raises(ValueError, match="x0 holds NaN"):
        mg.run(mg.benchmarks.sphere(2), mg.optim.PSO(swarm_size=4), key=jax.random.PRNGKey(0), iterations=1,
               x0=jnp.array([0.0, jnp.nan]))


def test_an_integer_parameter_stays_an_integer_inside_its_bounds():
    """Issue 27 item 9: bounds holding no integer are refused; rounding never leaves the bounds
    (before, [0.4, 1.6] clipped 0.45 to 0.45 and rounded it to 0, outside the box)."""
    with pytest.raises(ValueError, match="no integer in its bounds"):
        mg.ParamSpace(["n"], [0.2], [0.8], integer=["n"])
    s = mg.ParamSpace(["n", "r"], [0.4, 0.4], [1.6, 1.6], integer=["n"])
    z = np.asarray(s.clip(jnp.array([[0.45, 0.45], [1.59, 1.59], [-3.0, 9.0]])))
    np.testing.assert_array_equal(z[:, 0], [1.0, 1.0, 1.0])
    np.testing.assert_allclose(z[:, 1], [0.45, 1.59, 1.6])


def test_typed_prng_keys_run_like_legacy_keys(tmp_path):
    """Issue 27 item 9: jax.random.key works in run, run_seeds and a checkpointed run, with the
    numbers of the legacy PRNGKey of the same seed."""
    space = mg.ParamSpace(["a", "b"], [-1, -1], [1, 1])
    p = mg.Problem(space, lambda k, x: -jnp.sum(x**2, axis=1))
    opt = mg.optim.PSO(swarm_size=4)
    legacy = mg.run_seeds(p, opt, seeds=3, iterations=2, key=jax.random.PRNGKey(5))
    typed = mg.run_seeds(p, opt, seeds=3, iterations=2, key=jax.random.key(5))
    np.testing.assert_array_equal(legacy.best_f, typed.best_f)
    keys = jax.random.split(jax.random.key(5), 3)
    np.testing.assert_array_equal(mg.run_seeds(p, opt, seeds=keys, iterations=2).best_f, legacy.best_f)
    one = mg.run(p, opt, key=jax.random.key(7), iterations=2, checkpoint=tmp_path / "c.npz", checkpoint_every=1)
    assert one.best_f == mg.run(p, opt, key=jax.random.PRNGKey(7), iterations=2).best_f
    with pytest.raises(ValueError, match="one PRNG key"):
        mg.run(p, opt, key=keys, iterations=2)


def test_a_candidate_rescored_alone_matches_its_in_batch_score_on_the_cpu():
    """Issue 27 item 10: ``Experiment.rescore_alone`` simulates one candidate per call (the canonical
    batch against which in-batch scores are compared). On a CPU the arithmetic is the same at every
    batch position, so it must equal the batched score (to float rounding of the fitness's
    vectorised arithmetic); the GPU spread is measured by
    scripts/batch_position.py (docs/performance.md)."""
    exp = mg.experiments.get("rong2009", duration=0.2, backend="native")
    x = exp.problem.space.sample(jax.random.PRNGKey(3), 3)
    batch = np.asarray(exp.problem.sanitized(jax.random.PRNGKey(0), jnp.concatenate([x, x[::-1]]))[0])
    alone = exp.rescore_alone(x)
    np.testing.assert_allclose(alone, batch[:3], atol=1e-4)
    np.testing.assert_allclose(alone[::-1], batch[3:], atol=1e-4)
    assert len(set(alone.round(4))) == 3  # three different gaits, not one repeated
