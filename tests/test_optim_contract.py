"""The contract every optimizer keeps, over every composition the package promises: every family
bare, every wrapper (with_patience, restarts, with_memory, freeze_and_release) over every family,
nested wrappers, and evosax's distribution- and population-based strategies.

Checked on one compiled trajectory per composition (shared with tests/test_optim_properties.py):
static shapes, bounds respected, same key -> same result, other key -> other result, NaN fitness
never reaches a best, ``state.evaluations`` is the sum of the masks, ``best`` is the best counted
finite fitness told, ``metrics.mean`` is the mean of the counted finite fitness of the iteration.
Bare families and the nested compositions also run in the real compiled loop (mg.run_seeds).

Kept CPU-cheap: D = 3, populations <= 8, 5 iterations, one compilation per composition."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import mjxgait as mg
from mjxgait.optim import HillClimb, freeze_and_release, restarts, with_memory, with_patience
from optim_cases import (COMPOSITIONS, FAMILIES, IN_THE_LOOP, NESTED, SEEDS, SPACE, STEPS, TARGET, WRAPPERS, landscape,
                         optimizer, run_in_space, tiered)


@pytest.fixture(scope="module", params=tiered(sorted(COMPOSITIONS)))
def runs(request):
    name = request.param
    return name, [run_in_space(name, s) for s in range(SEEDS)]


def test_protocol_and_static_population(runs):
    name, _ = runs
    opt = optimizer(name)
    mg.optim.check_composable(opt)
    p = opt.default_params
    state = jax.eval_shape(lambda k: opt.init(k, SPACE, p), jax.random.PRNGKey(0))
    ask, _ = jax.eval_shape(lambda k, s: opt.ask(k, s, p), jax.random.PRNGKey(1), state)
    assert ask.x.shape == (opt.population_size, SPACE.dim) and ask.mask.shape == (opt.population_size,)
    assert ask.mask.dtype == jnp.bool_ and jnp.issubdtype(ask.x.dtype, jnp.floating)


def test_bounds_respected(runs):
    _, trajs = runs
    for t in trajs:
        assert (t.x >= SPACE.lower - 1e-6).all() and (t.x <= SPACE.upper + 1e-6).all()


def test_same_key_same_result_other_key_other_result(runs):
    name, trajs = runs
    again = run_in_space(name, 0)
    np.testing.assert_array_equal(trajs[0].x, again.x)
    np.testing.assert_array_equal(trajs[0].best_f, again.best_f)
    assert not np.array_equal(trajs[0].x, trajs[1].x)


def test_evaluations_are_the_sum_of_the_masks(runs):
    """The base's counter: after every tell, state.evaluations == the cumulative sum of ask.mask."""
    _, trajs = runs
    for t in trajs:
        np.testing.assert_array_equal(t.evaluations, np.cumsum(t.mask.sum(axis=1)))


def test_best_is_the_best_counted_finite_fitness_and_nan_never_reaches_it(runs):
    _, trajs = runs
    assert any(np.isnan(t.f).any() for t in trajs)  # NaNs really were told
    for t in trajs:
        counted = np.where(t.mask & np.isfinite(t.f), t.f, -np.inf)
        np.testing.assert_allclose(t.best_f, np.maximum.accumulate(counted.max(axis=1)), rtol=1e-6)
        ok = np.isfinite(t.best_f)
        assert ok[-1] and np.isfinite(t.best_x[ok]).all()
        # the reported best x really scores the best f
        np.testing.assert_allclose(t.best_f[ok], landscape(t.best_x[ok], TARGET, jnp.maximum(SPACE.upper - SPACE.lower, 1.0)),
                                   rtol=1e-5, atol=1e-6)


def test_metrics_mean_is_the_mean_of_the_counted_finite_fitness(runs):
    """One meaning of metrics.mean (History.mean) for every family and wrapper."""
    _, trajs = runs
    for t in trajs:
        ok = t.mask & np.isfinite(t.f)
        n = ok.sum(axis=1)
        expect = np.where(n > 0, np.where(ok, t.f, 0.0).sum(axis=1) / np.maximum(n, 1), np.nan)
        np.testing.assert_allclose(t.mean, expect, rtol=1e-5, atol=1e-6)


# --- in the real compiled loop ------------------------------------------------------------------
def _nan_sphere(key, x):
    return jnp.where(jax.random.uniform(key, x.shape[:1]) < 0.2, jnp.nan, landscape(x, TARGET, 1.0))


PROBLEM = mg.Problem(SPACE, _nan_sphere, name="nan_sphere")


@pytest.mark.parametrize("name", [n if n in NESTED else pytest.param(n, marks=pytest.mark.slow) for n in IN_THE_LOOP])
def test_in_the_loop(name):
    """Every family in the compiled loop (the nested compositions in the fast tier, the rest in
    ``make test-all``; the trajectory-level contract above runs every composition in both)."""
    opt = optimizer(name)
    keys = jax.random.split(jax.random.PRNGKey(11), SEEDS)
    a = mg.run_seeds(PROBLEM, opt, seeds=keys, iterations=STEPS)
    b = mg.run_seeds(PROBLEM, opt, seeds=keys, iterations=STEPS)
    np.testing.assert_array_equal(a.best_x, b.best_x)
    best_f, best_x = np.asarray(a.best_f), np.asarray(a.best_x)
    assert np.isfinite(best_f).all() and (best_x >= SPACE.lower - 1e-6).all() and (best_x <= SPACE.upper + 1e-6).all()
    assert int(np.asarray(a.history.invalid).sum()) > 0  # NaNs really were injected
    np.testing.assert_allclose(best_f, np.asarray(landscape(jnp.asarray(best_x), TARGET, 1.0)), rtol=1e-5, atol=1e-6)
    assert (np.diff(np.asarray(a.history.best), axis=1) >= 0).all()
    ev = np.asarray(a.history.evaluations)
    steps = np.diff(np.concatenate([np.zeros((SEEDS, 1), int), ev], axis=1), axis=1)
    assert (steps >= 0).all() and (steps <= opt.population_size).all()
    np.testing.assert_array_equal(a.evaluations, ev[:, -1])
    assert (steps[np.asarray(a.history.done)] == 0).all()  # nothing counted once converged
    # the loop's count and the optimizer's own agree (nothing counted after done: the state is frozen)
    np.testing.assert_array_equal(np.asarray(a.state.evaluations), ev[:, -1])


# --- memory across restarts and stages; the base's count -----------------------------------------
GRID = mg.ParamSpace(["x", "y"], [0.0, 0.0], [2.0, 2.0], integer=["x", "y"])  # 9 lattice points
FLAT = mg.Problem(GRID, lambda k, x: jnp.zeros(x.shape[0]), name="flat")


@pytest.mark.parametrize("opt", [
    restarts(with_memory(HillClimb(dim=2, integer=True, memory=0), 16)),
    restarts(HillClimb(dim=2, integer=True)),  # the built-in memory
    with_patience(restarts(freeze_and_release(with_memory(HillClimb(dim=2, integer=True, memory=0), 16),
                                              [["x", "y"]], ["x"], space=GRID)), 50),
], ids=["restarts(with_memory(hillclimb))", "restarts(hillclimb)", "with_patience(restarts(freeze_and_release(...)))"])
def test_a_point_is_never_counted_again_after_a_restart(opt):
    """A flat landscape: every climb stops at once and restarts from a random lattice point. The
    grid has 9 points, so with the memory carried across restarts (and stages) at most 9 are ever
    counted; a wrapper that dropped the memory would count every restart's 4-9 points again."""
    r = mg.run(FLAT, opt, key=jax.random.PRNGKey(3), iterations=8)
    restarting = r.state if hasattr(r.state, "restart") else r.state.inner
    assert int(restarting.restart) >= 3
    assert int(r.evaluations) <= 9 and int(r.evaluations) == int(r.state.evaluations)


def test_counting_is_the_bases_and_only_the_bases():
    """A stub family that asks 4 points with a fixed mask [1, 0, 1, 1] and NaN for the last: the
    base counts 3 per tell, keeps the best of the counted finite ones (never the uncounted 10) and
    the mean of the counted finite ones."""

    class Stub(mg.optim.Strategy):
        population_size, default_params = 4, None

        def _init(self, key, box, params, x0):
            return mg.optim.Record(**mg.optim.base.fresh_record(box))

        def _ask(self, key, state, params):
            x = jnp.array([[0.0, 0.0], [1.0, 1.0], [2.0, 0.0], [0.0, 2.0]])
            return mg.optim.Ask(x=x, mask=jnp.array([True, False, True, True])), state

        def _tell(self, key, state, ask, fitness, params):
            return state, {}

    opt, f = Stub(), jnp.array([1.0, 10.0, 3.0, jnp.nan])
    state = opt.init(jax.random.PRNGKey(0), GRID, None)
    for i in range(1, 3):
        ask, state = opt.ask(None, state, None)
        state, m = opt.tell(None, state, ask, f, None)
        assert int(state.evaluations) == 3 * i
        assert float(opt.best(state)[1]) == 3.0 and np.asarray(opt.best(state)[0]).tolist() == [2.0, 0.0]
        assert float(m.mean) == 2.0 and float(m.best_half_mean) == 3.0


def test_the_base_confines_every_asked_point_and_reset_takes_a_space_or_its_bounds():
    """A family's ``_ask`` may propose points outside the box: ``ask`` clips them (once, in the base).
    ``reset`` into a ParamSpace is ``reset`` into its Bounds."""

    class Wide(mg.optim.Strategy):
        population_size, default_params = 2, None

        def _init(self, key, box, params, x0):
            return mg.optim.Record(**mg.optim.base.fresh_record(box))

        def _ask(self, key, state, params):
            return mg.optim.Ask(x=jnp.array([[-50.0, 0.5, 1.0], [0.5, 50.0, 1.0]]), mask=jnp.ones((2,), bool)), state

    opt = Wide()
    state = opt.init(jax.random.PRNGKey(0), SPACE, None)
    x = np.asarray(opt.ask(None, state, None)[0].x)
    b = SPACE.bounds()
    assert (x >= np.asarray(b.lower)).all() and (x <= np.asarray(b.upper)).all()
    assert x[0, 0] == float(b.lower[0]) and x[1, 1] == float(b.upper[1])
    narrow = mg.ParamSpace(SPACE.names, np.asarray(SPACE.lower) / 2, np.asarray(SPACE.upper) / 2)
    pso = FAMILIES["pso"]()
    s0 = pso.init(jax.random.PRNGKey(0), SPACE, pso.default_params)
    by_space = pso.reset(jax.random.PRNGKey(1), s0, pso.default_params, box=narrow)
    by_bounds = pso.reset(jax.random.PRNGKey(1), s0, pso.default_params, box=narrow.bounds())
    np.testing.assert_array_equal(np.asarray(by_space.x), np.asarray(by_bounds.x))
    assert type(by_space.bounds) is type(by_bounds.bounds)  # the state holds arrays, never the space
    assert (np.asarray(by_space.x) >= np.asarray(narrow.lower)).all() and (np.asarray(by_space.x) <= np.asarray(narrow.upper)).all()


def test_every_wrapper_state_is_a_public_record_of_its_inner_state():
    for name, make in WRAPPERS.items():
        opt = make(FAMILIES["pso"]())
        state = opt.init(jax.random.PRNGKey(0), SPACE, opt.default_params)
        assert isinstance(state, mg.optim.WrapperState), name
        assert state.inner_state is state.inner and int(state.evaluations) == 0, name
