"""evosax strategies through mg.optim.from_evosax: maximised, bounded, warm-started, in the compiled loop."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest
from evosax.algorithms import CMA_ES

import mjxgait as mg


@pytest.fixture(scope="module")
def cma():
    return mg.optim.from_evosax(CMA_ES(population_size=12, solution=jnp.zeros(5)))


def test_cma_es_maximises_a_shifted_sphere_inside_the_bounds(cma):
    space = mg.ParamSpace([f"x{i}" for i in range(5)], [-5.0] * 5, [5.0] * 5)
    target = jnp.array([4.0, -3.0, 1.0, 0.5, -4.5])
    problem = mg.Problem(space, lambda k, x: -jnp.sum((x - target) ** 2, axis=-1))
    r = mg.run_seeds(problem, cma, seeds=4, iterations=80)
    assert (np.asarray(r.best_f) > -1e-3).all()  # a sign error would run to a corner instead
    np.testing.assert_allclose(np.asarray(r.best_x), np.broadcast_to(target, (4, 5)), atol=0.05)
    assert int(r.evaluations[0]) == 80 * 12


def test_warm_start_is_the_initial_mean_and_the_box_is_respected(cma):
    space = mg.ParamSpace(["a", "b", "c", "d", "e"], [0.0] * 5, [1.0] * 5)
    x0 = jnp.array([0.9, 0.1, 0.9, 0.1, 0.5])
    params = cma.default_params.replace(std_init=jnp.asarray(1e-3))
    state = cma.init(jax.random.PRNGKey(0), space, params, x0=x0)
    ask, _ = cma.ask(jax.random.PRNGKey(1), state, params)
    np.testing.assert_allclose(np.asarray(ask.x).mean(axis=0), x0, atol=5e-3)
    wide = cma.default_params.replace(std_init=jnp.asarray(5.0))
    ask, _ = cma.ask(jax.random.PRNGKey(1), cma.init(jax.random.PRNGKey(0), space, wide), wide)
    assert float(ask.x.min()) == 0.0 and float(ask.x.max()) == 1.0  # clipped onto the bounds


def test_not_a_strategy_is_refused():
    with pytest.raises(TypeError, match="evosax strategy"):
        mg.optim.from_evosax(object())


def test_each_seed_starts_from_its_own_point_in_the_initial_range(cma):
    # the initial range [1, 2] is narrower than the box [-5, 5]: a start drawn from the box (or the
    # box's centre, the same for every seed) would fail
    space = mg.ParamSpace([f"x{i}" for i in range(5)], [-5.0] * 5, [5.0] * 5, init_lower=[1.0] * 5,
                          init_upper=[2.0] * 5)
    params = cma.default_params
    means = np.stack([np.asarray(cma.init(k, space, params).inner.mean)
                      for k in jax.random.split(jax.random.PRNGKey(0), 6)])
    x = -5.0 + 10.0 * means  # the strategy's mean lives in the unit box
    assert ((x >= 1.0) & (x <= 2.0)).all()
    assert np.unique(np.round(x, 6), axis=0).shape[0] == 6  # six seeds, six starts
    x0 = jnp.full(5, 3.0)  # a warm start is still the mean
    np.testing.assert_allclose(-5.0 + 10.0 * np.asarray(cma.init(jax.random.PRNGKey(1), space, params, x0).inner.mean),
                               x0, atol=1e-5)


def test_sigma_trace_evosax_metrics_and_convergence_reach_the_history():
    from mjxgait import results

    cma = mg.optim.from_evosax(CMA_ES(population_size=8, solution=jnp.zeros(2)), spread_tol=1e-4)
    problem = mg.benchmarks.sphere(2)
    r = mg.run_seeds(problem, cma, seeds=3, iterations=120)
    m = r.history.metrics
    sigma = np.asarray(m.sigma)
    assert sigma.shape == (3, 120) and np.isfinite(sigma).all()
    assert (sigma[:, -1] < 0.01 * sigma[:, 0]).all()  # CMA-ES's step size shrinks on a sphere
    assert "best_fitness" in m.evosax and np.asarray(m.evosax["best_fitness"]).shape == (3, 120)
    done = np.asarray(r.history.done)
    assert done[:, -1].all() and not done[:, 0].any()  # converged: the loop stopped counting
    ev = np.asarray(r.history.evaluations)
    first = done.argmax(axis=1)
    assert (ev[:, -1] == ev[np.arange(3), first]).all() and (ev[:, -1] < 120 * 8).all()
    assert (np.asarray(m.spread)[np.arange(3), first - 1] < 1e-4).all()  # because the spread fell below the tolerance
    flat = results._history_arrays(r.history)
    assert flat["metrics.sigma"].shape == (3, 120) and "metrics.evosax.best_fitness" in flat
    never = mg.run_seeds(problem, mg.optim.from_evosax(CMA_ES(population_size=8, solution=jnp.zeros(2)),
                                                       spread_tol=None), seeds=3, iterations=120)
    assert not np.asarray(never.history.done).any() and int(never.evaluations[0]) == 120 * 8
