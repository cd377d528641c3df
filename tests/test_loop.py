import jax
import jax.numpy as jnp
import numpy as np
import pytest

import mjxgait as mg


@pytest.fixture(scope="module")
def sphere_runs():
    problem = mg.problems.sphere(5)
    opt = mg.optim.PSO.spso2006()
    keys = jax.random.split(jax.random.PRNGKey(7), 8)
    return problem, opt, keys, mg.run_seeds(problem, opt, seeds=keys, iterations=60)


def test_run_equals_the_matching_row_of_run_seeds(sphere_runs):
    problem, opt, keys, many = sphere_runs
    one = mg.run(problem, opt, key=keys[3], iterations=60)
    np.testing.assert_allclose(one.history.best, many.history.best[3], rtol=1e-6)
    np.testing.assert_allclose(one.best_x, many.best_x[3], rtol=1e-6)


def test_history_semantics(sphere_runs):
    problem, opt, keys, r = sphere_runs
    h = r.history
    assert h.best.shape == (8, 60)
    assert (np.diff(np.asarray(h.best), axis=1) >= 0).all()  # gbest never decreases
    assert (np.asarray(h.best) >= np.asarray(h.iteration_best) - 1e-6).all()
    assert (np.asarray(h.best_half_mean) >= np.asarray(h.mean) - 1e-3).all()
    np.testing.assert_array_equal(np.asarray(h.evaluations)[0], 14 * np.arange(1, 61))  # N = 10 + floor(2 sqrt(5)) = 14
    np.testing.assert_allclose(r.best_f, h.best[:, -1])
    # SPSO-2006 on a 5-D sphere of radius 100 gets close to the optimum in 840 evaluations
    assert float(jnp.median(r.best_f)) > -1e-2


def test_nan_fitness_is_sanitised_and_counted():
    space = mg.ParamSpace(["a", "b"], [-1, -1], [1, 1])
    problem = mg.Problem(space, lambda k, x: jnp.where(x[:, 0] > 0, jnp.nan, -jnp.sum(x**2, -1)),
                         invalid_fitness=-10.0, name="nan")
    r = mg.run(problem, mg.optim.PSO.rong2009(), key=jax.random.PRNGKey(0), iterations=5)
    assert np.isfinite(np.asarray(r.history.mean)).all()
    assert int(r.history.invalid.sum()) > 0
    assert float(r.best_x[0]) <= 0.0 and np.isfinite(float(r.best_f))


def test_small_spso2006_parity_on_rastrigin():
    """A small version of scripts/parity_spso2006.py: D = 10, 5000 evaluations, 16 seeds.
    SPSO-2006 reaches a mean rastrigin error of a few units here (about 5-15 in the published
    literature for D = 10); a broken velocity update gives 30 or more."""
    problem = mg.problems.rastrigin(10)
    opt = mg.optim.PSO.spso2006(topology="k_random")
    r = mg.run_seeds(problem, opt, seeds=16, iterations=5000 // 16, key=jax.random.PRNGKey(1))
    err = -np.asarray(r.best_f)
    assert 1.0 < err.mean() < 20.0


def test_bad_input():
    with pytest.raises(ValueError, match="iterations"):
        mg.run(mg.problems.sphere(2), mg.optim.PSO(), iterations=0)
    with pytest.raises(TypeError, match="Problem"):
        mg.run(lambda k, x: x, mg.optim.PSO(), iterations=3)
    with pytest.raises(ValueError, match="seeds"):
        mg.run_seeds(mg.problems.sphere(2), mg.optim.PSO(), seeds=0, iterations=3)
