import jax
import jax.numpy as jnp
import numpy as np
import pytest

import mjxgait as mg
from mjxgait.optim import PSO, freeze_and_release, restarts, with_patience


@pytest.fixture(scope="module")
def sphere_runs():
    problem = mg.benchmarks.sphere(5)
    opt = PSO.spso2006(dim=5)
    keys = jax.random.split(jax.random.PRNGKey(7), 8)
    return problem, opt, keys, mg.run_seeds(problem, opt, seeds=keys, iterations=60)


def test_run_equals_the_matching_row_of_run_seeds(sphere_runs):
    problem, opt, keys, many = sphere_runs
    one = mg.run(problem, opt, key=keys[3], iterations=60)
    np.testing.assert_allclose(one.history.best, many.history.best[3], rtol=1e-4)  # rounding only
    np.testing.assert_allclose(one.best_x, many.best_x[3], rtol=1e-3, atol=1e-3)


def test_history_semantics(sphere_runs):
    problem, opt, keys, r = sphere_runs
    h = r.history
    assert h.best.shape == (8, 60)
    assert (np.diff(np.asarray(h.best), axis=1) >= 0).all()  # best ever never decreases
    assert (np.asarray(h.best) >= np.asarray(h.iteration_best) - 1e-6).all()
    assert (np.asarray(h.best_half_mean) >= np.asarray(h.mean) - 1e-3).all()
    np.testing.assert_array_equal(np.asarray(h.evaluations)[0], 14 * np.arange(1, 61))  # N = 10 + floor(2 sqrt(5)) = 14
    np.testing.assert_allclose(r.best_f, h.best[:, -1])
    np.testing.assert_allclose(r.best_f, np.max(np.asarray(h.iteration_best), axis=1))
    assert float(jnp.median(r.best_f)) > -1.0  # SPSO-2006 (k-random) on a 5-D sphere of radius 100, 840 evaluations


def test_loop_best_is_the_best_evaluated_even_if_the_optimizer_forgets_it():
    """An optimizer whose own best can drop (a re-evaluating EA): the loop keeps the best ever seen."""
    problem = mg.benchmarks.sphere(2)
    inner = PSO(swarm_size=4)

    class Forgetful:  # reports its current swarm as its best and forgets pbests after each tell
        population_size, default_params = inner.population_size, inner.default_params
        init, ask, done = inner.init, inner.ask, inner.done

        def tell(self, key, state, ask, f, params):
            s, m = inner.tell(key, state, ask, f, params)
            return s.replace(pbest_f=jnp.full_like(s.pbest_f, -jnp.inf)), m

        def best(self, state):
            return state.x[0], jnp.asarray(-1e9)

    r = mg.run(problem, Forgetful(), key=jax.random.PRNGKey(0), iterations=10)
    np.testing.assert_allclose(r.best_f, np.max(np.asarray(r.history.iteration_best)))
    np.testing.assert_allclose(r.best_f, problem.evaluate(None, r.best_x[None])[0], rtol=1e-6)


def test_nan_fitness_is_sanitised_and_counted():
    space = mg.ParamSpace(["a", "b"], [-1, -1], [1, 1])
    problem = mg.Problem(space, lambda k, x: jnp.where(x[:, 0] > 0, jnp.nan, -jnp.sum(x**2, -1)),
                         invalid_fitness=-10.0, name="nan")
    r = mg.run(problem, PSO(), key=jax.random.PRNGKey(0), iterations=5)
    assert np.isfinite(np.asarray(r.history.mean)).all()
    assert int(r.history.invalid.sum()) > 0
    assert float(r.best_x[0]) <= 0.0 and np.isfinite(float(r.best_f))


def test_a_rollout_traced_inside_run_seeds_knows_the_run_count():
    """MuJoCo Warp sizes its shared contact buffer for every world of a call: a fitness traced in
    run_seeds must see the seed count through the loop's named axis (1 outside the loop)."""
    import dataclasses

    seen = []
    base = mg.benchmarks.sphere(2)

    def evaluate(key, x):
        seen.append(mg.devices.runs_in_trace())
        return base.evaluate(key, x)

    mg.run_seeds(dataclasses.replace(base, evaluate=evaluate), PSO(swarm_size=2), seeds=3, iterations=1)
    assert seen and set(seen) == {3}
    assert mg.devices.runs_in_trace() == 1


@pytest.mark.slow
def test_small_spso2006_parity_on_rastrigin():
    """A small version of scripts/parity_spso2006.py: D = 10, 5000 evaluations, 16 seeds.
    SPSO-2006 reaches a mean rastrigin error of a few units here (about 5-15 in the published
    literature for D = 10); a broken velocity update gives 30 or more."""
    problem = mg.benchmarks.rastrigin(10)
    r = mg.run_seeds(problem, PSO.spso2006(16), seeds=16, iterations=5000 // 16, key=jax.random.PRNGKey(1))
    err = -np.asarray(r.best_f)
    assert 1.0 < err.mean() < 20.0


@pytest.mark.slow
def test_sweep_over_inertia_is_one_compiled_call_and_matches_separate_runs():
    problem = mg.benchmarks.sphere(3)
    opt = PSO(swarm_size=5)
    ws = jnp.array([0.3, 0.7, 0.9])
    params = opt.default_params.replace(inertia_w=ws[:, None])
    before = mg.loop.TRACE_COUNT
    sweep = mg.run_sweep(problem, opt, params, seeds=4, iterations=15, key=jax.random.PRNGKey(2))
    assert mg.loop.TRACE_COUNT - before == 1
    assert sweep.best_f.shape == (3, 4)
    for i, w in enumerate([0.3, 0.7, 0.9]):
        one = mg.run_seeds(problem, PSO(swarm_size=5, inertia=w), seeds=4, iterations=15, key=jax.random.PRNGKey(2))
        np.testing.assert_allclose(sweep.best_f[i], one.best_f, rtol=1e-5)
    assert not np.allclose(sweep.best_f[0], sweep.best_f[2])  # the setting matters


def test_warm_start_per_seed():
    problem = mg.benchmarks.sphere(2)
    x0 = jnp.array([[50.0, 50.0], [-70.0, 20.0]])
    r = mg.run_seeds(problem, PSO(swarm_size=4), seeds=2, iterations=1, x0=x0)
    # iteration 0 evaluates particle 0 at x0: the best of seed i is at least as good as x0_i
    assert (np.asarray(r.best_f) >= -np.sum(np.asarray(x0) ** 2, axis=1) - 1e-3).all()
    np.testing.assert_allclose(r.state.x[:, 0], x0)


def test_freeze_and_release_runs_all_stages_of_100_seeds_in_one_scan():
    problem = mg.benchmarks.sphere(3)
    names = problem.space.search_names
    opt = freeze_and_release(with_patience(PSO.spso2006(dim=3), 4), [names], [names[0], names[1]])
    before = mg.loop.TRACE_COUNT
    r = mg.run_seeds(problem, opt, seeds=100, iterations=150)
    assert mg.loop.TRACE_COUNT - before == 1
    assert (np.asarray(r.state.stage) == 2).all() and np.asarray(r.history.done)[:, -1].all()
    assert float(np.median(r.best_f)) > -1.0


def test_freeze_and_release_ties_then_releases():
    space = mg.ParamSpace(["a", "b", "c"], [-5] * 3, [5] * 3)
    seen = []
    problem = mg.Problem(space, lambda k, x: -jnp.sum((x - jnp.array([1.0, -2.0, 3.0])) ** 2, -1))
    opt = freeze_and_release(with_patience(PSO(swarm_size=6), 2), [["a", "b", "c"]], ["a", ["b"]])
    p = opt.default_params
    s = opt.init(jax.random.PRNGKey(0), space, p)
    np.testing.assert_array_equal(s.maps, [[0, 0, 0], [0, 1, 1], [0, 1, 2]])
    for i in range(40):
        ask, s = opt.ask(jax.random.PRNGKey(i), s, p)
        x = np.asarray(ask.x)
        seen.append((int(s.stage), x))
        s, _ = opt.tell(jax.random.PRNGKey(100 + i), s, ask, problem.evaluate(None, ask.x), p)
    stages = {st for st, _ in seen}
    assert stages == {0, 1, 2}
    for st, x in seen:
        if st == 0:
            assert (x[:, 0] == x[:, 1]).all() and (x[:, 1] == x[:, 2]).all()
        if st == 1:
            assert (x[:, 1] == x[:, 2]).all() and not (x[:, 0] == x[:, 1]).all()


def test_bad_input():
    with pytest.raises(ValueError, match="iterations"):
        mg.run(mg.benchmarks.sphere(2), PSO(), iterations=0)
    with pytest.raises(ValueError, match="iterations"):
        mg.run(mg.benchmarks.sphere(2), PSO(), iterations=2.7)
    with pytest.raises(TypeError, match="Problem"):
        mg.run(lambda k, x: x, PSO(), iterations=3)
    with pytest.raises(ValueError, match="seeds"):
        mg.run_seeds(mg.benchmarks.sphere(2), PSO(), seeds=0, iterations=3)
    with pytest.raises(ValueError, match="x0"):
        mg.run(mg.benchmarks.sphere(2), PSO(), iterations=3, x0=jnp.zeros(3))
    r = mg.run_seeds(mg.benchmarks.sphere(2), PSO(), seeds=np.int64(2), iterations=2)
    assert r.best_f.shape == (2,)


class _Fixed(mg.optim.Strategy):
    """A stub family that always asks the same three candidates (all marked as counting): only its
    inner step is written; the base counts, keeps the best and the metrics."""

    population_size = 3
    default_params = None
    X = jnp.array([[0.0, 1.0, 2.0], [0.0, 5.0, 6.0], [1.0, 1.0, 1.0]])

    def _init(self, key, box, params, x0):
        return mg.optim.Record(**mg.optim.base.fresh_record(box))

    def ask(self, key, state, params):
        return mg.optim.Ask(x=self.X, mask=jnp.ones(3, bool)), state

    def _tell(self, key, state, ask, fitness, params):
        return state, {}


def test_tie_collapsed_duplicates_are_masked_and_not_counted():
    space = mg.ParamSpace(["a", "b", "c"], [-10] * 3, [10] * 3)
    problem = mg.Problem(space, lambda k, x: -jnp.sum(x**2, -1))
    opt = freeze_and_release(_Fixed(), [["a", "b", "c"]], ["b"], stage_iterations=2)
    r = mg.run(problem, opt, key=jax.random.PRNGKey(0), iterations=4)
    # stage 0 (2 iterations): all tied -> rows 0 and 1 both become (0, 0, 0): 2 distinct of 3
    # stage 1: b released (a = c tied): (0, 1, 0), (0, 5, 0), (1, 1, 1): 3 distinct
    np.testing.assert_array_equal(r.history.evaluations, [2, 4, 7, 10])
    np.testing.assert_allclose(r.history.metrics.mean[:2], [-1.5, -1.5])  # mean of (0,0,0) and (1,1,1) only


def test_patience_stops_after_exactly_n_iterations_without_improvement():
    """A flat landscape: iteration 0 improves on nothing-seen, iterations 1, 2, 3 do not -> done
    after 3 unchanged iterations (Kawai et al.: stop when gbest is unchanged for 3 iterations)."""
    problem = mg.Problem(mg.benchmarks.sphere(2).space, lambda k, x: jnp.zeros(x.shape[0]))
    r = mg.run(problem, with_patience(PSO(swarm_size=4), 3), key=jax.random.PRNGKey(0), iterations=8)
    np.testing.assert_array_equal(r.history.done, [False] * 4 + [True] * 4)
    assert int(r.evaluations) == 16


def test_restarts_start_the_inner_optimizer_afresh_until_the_budget_is_used():
    """Flat landscape, patience 2: each inner run lasts 3 iterations (one improving on nothing seen,
    two unchanged); two restarts -> three runs -> done from iteration 9 on."""
    problem = mg.Problem(mg.benchmarks.sphere(2).space, lambda k, x: jnp.zeros(x.shape[0]))
    opt = restarts(with_patience(PSO(swarm_size=4), 2), max_restarts=2)
    r = mg.run(problem, opt, key=jax.random.PRNGKey(0), iterations=12)
    np.testing.assert_array_equal(r.history.done, [False] * 9 + [True] * 3)
    assert int(r.state.restart) == 2 and int(r.evaluations) == 36
    assert int(r.state.inner.inner.iteration) == 3  # the last inner run started from scratch


def test_a_chunked_run_stops_once_every_run_is_done_with_the_one_call_result(tmp_path):
    """Flat landscape, patience 3: both runs done from iteration 4 on. In checkpointed chunks of 2 the loop
    stops after the third chunk (iteration 5 records every run done) and fills the 34 iterations left with
    the last record: history, best, counts and state equal the one compiled call's bit for bit."""
    problem = mg.Problem(mg.benchmarks.sphere(2).space, lambda k, x: jnp.zeros(x.shape[0]))
    opt = with_patience(PSO(swarm_size=4), 3)
    whole = mg.run_seeds(problem, opt, seeds=2, iterations=40)
    ck = tmp_path / "run.npz"
    chunked = mg.run_seeds(problem, opt, seeds=2, iterations=40, checkpoint=ck, checkpoint_every=2)
    with np.load(ck) as z:
        assert int(z["done"]) == 3
    assert np.asarray(whole.history.done)[:, 4:].all() and not np.asarray(whole.history.done)[:, :4].any()
    for (path, a), b in zip(jax.tree_util.tree_leaves_with_path(whole), jax.tree.leaves(chunked), strict=True):
        np.testing.assert_array_equal(a, b, err_msg=jax.tree_util.keystr(path))


@pytest.mark.parametrize("n", [8, 11, 70])  # 70: past the pairwise-rank size, the sort path
def test_population_metrics_better_half_of_the_counted_finite_entries(n):
    """mean and better-half mean count only masked-in finite entries; ties, NaN and -inf handled."""
    base = np.array([3.0, 1.0, 3.0, np.nan, 5.0, -np.inf, 2.0, 7.0], np.float32)
    mask = np.array([1, 1, 1, 1, 1, 1, 1, 0], bool)  # 7.0 is not counted
    f = np.concatenate([base, np.full(n - 8, np.nan, np.float32)])
    m = np.concatenate([mask, np.ones(n - 8, bool)])
    out = mg.optim.population_metrics(jnp.asarray(f), jnp.asarray(m))
    # counted finite: 3, 1, 3, 5, 2 -> mean 14/5; better half: the 2 largest, 5 and 3
    assert float(out.mean) == pytest.approx(14 / 5) and float(out.best_half_mean) == pytest.approx(4.0)
    one = mg.optim.population_metrics(jnp.asarray(f[:8]), jnp.asarray(np.eye(8, dtype=bool)[1]))
    assert float(one.best_half_mean) == 1.0  # one counted entry: the half is at least 1
    none = mg.optim.population_metrics(jnp.full((n,), jnp.nan))
    assert np.isnan(float(none.mean)) and np.isnan(float(none.best_half_mean))
