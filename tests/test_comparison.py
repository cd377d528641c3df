"""Seed statistics and the cross-method comparison (hand-made histories; a tiny benchmark study)."""

import types

import pytest

import jax.numpy as jnp
import numpy as np
from evosax.algorithms import CMA_ES

import mjxgait as mg
from mjxgait.study import comparison as studies
from mjxgait.study import runs_file, stats


def test_median_ci_is_the_binomial_order_statistics():
    assert stats.median_ci(np.arange(1, 101)) == (40.0, 61.0)  # the textbook ranks for n = 100
    assert stats.median_ci(np.arange(1, 7)) == (1.0, 6.0)
    assert np.isnan(stats.median_ci(np.arange(5))[0])
    st = studies.seed_statistics([1.0, 2.0, 3.0, 4.0, 100.0])
    assert (st["median"], st["q1"], st["q3"], st["best"], st["n"]) == (3.0, 2.0, 4.0, 100.0, 5)
    st = studies.seed_statistics([1.0, 2.0, -np.inf, 3.0, np.nan])  # blown-up seeds: counted, not in the median
    assert (st["median"], st["n"], st["invalid"]) == (2.0, 3, 2)
    assert np.isnan(studies.seed_statistics([-np.inf])["median"])


def test_best_at_budget_and_evaluations_to_reach():
    h = types.SimpleNamespace(evaluations=np.array([[10, 20, 30, 40], [25, 50, 75, 100]]),
                              best=np.array([[1.0, 2.0, 5.0, 6.0], [0.0, 3.0, 4.0, 9.0]]))
    np.testing.assert_array_equal(studies.best_at_budget(h, 30), [5.0, 0.0])
    np.testing.assert_array_equal(studies.best_at_budget(h, 24), [2.0, -np.inf])
    np.testing.assert_array_equal(studies.evaluations_to_reach(h, 4.0), [30.0, 75.0])
    assert np.isnan(studies.evaluations_to_reach(h, 7.0)[0])


@pytest.mark.slow
def test_compare_at_equal_budgets():
    problems = {"sphere4": mg.benchmarks.sphere(4)}
    methods = {"PSO": lambda p: mg.optim.PSO(swarm_size=8),
               "CMA-ES": lambda p: mg.optim.from_evosax(CMA_ES(population_size=6, solution=jnp.zeros(p.space.dim))),
               "not here": lambda p: None}
    rows, curves = studies.compare(problems, methods, evaluations=240, seeds=8)
    assert [r["method"] for r in rows] == ["PSO", "CMA-ES"]
    for r in rows:
        assert r["n"] == 8 and r["ci_low"] <= r["median"] <= r["ci_high"] and r["median"] <= 0
    ev, best = curves["sphere4"]["PSO"]
    assert ev[-1] == 240 and best.shape == (8, 30)
    ev, _ = curves["sphere4"]["CMA-ES"]
    assert ev[-1] == 240  # 40 iterations of 6: both methods get the same budget
    text = studies.comparison_markdown(rows)
    assert text.count("\n") == 3 and "| sphere4 | CMA-ES |" in text
    assert studies.plot_comparison(curves) is not None


def test_with_budget_counts_exactly_the_budget_in_the_order_asked():
    import jax

    opt = mg.optim.with_budget(mg.optim.PSO(swarm_size=8), 20)
    space = mg.benchmarks.sphere(2).space
    params = opt.default_params

    @jax.jit
    def three_iterations(key):
        state = opt.init(key, space, params)
        masks = []
        for i in range(3):
            ask, state = opt.ask(jax.random.fold_in(key, i), state, params)
            masks.append(ask.mask)
            state, _ = opt.tell(key, state, ask, -jnp.sum(ask.x ** 2, axis=1), params)
        return jnp.stack(masks), state.used, state.evaluations, opt.done(state, params)

    masks, used, evaluations, done = jax.device_get(three_iterations(jax.random.PRNGKey(0)))
    assert masks.sum(axis=1).tolist() == [8, 8, 4] and masks[2][:4].all()  # the first four of the third swarm
    assert int(used) == 20 and int(evaluations) == 20 and bool(done)


def test_with_candidates_records_every_told_candidate_and_changes_nothing_else():
    import jax

    inner = mg.optim.PSO(swarm_size=4)
    opt = mg.optim.with_candidates(inner)
    space = mg.benchmarks.sphere(2).space
    params = opt.default_params
    assert opt.population_size == 4 and float(opt.default_params.c1) == float(inner.default_params.c1)

    def two(o, key):
        state = o.init(key, space, params)
        recs = []
        for i in range(2):
            ask, state = o.ask(jax.random.fold_in(key, i), state, params)
            state, m = o.tell(key, state, ask, -jnp.sum(ask.x ** 2, axis=1), params)
            recs.append((ask.x, m))
        return recs, o.best(state)

    (r1, r2), best = jax.device_get(jax.jit(lambda k: two(opt, k))(jax.random.PRNGKey(0)))
    (p1, p2), pbest = jax.device_get(jax.jit(lambda k: two(inner, k))(jax.random.PRNGKey(0)))
    np.testing.assert_array_equal(r2[1].candidates_x, r2[0]) and np.testing.assert_array_equal(r2[0], p2[0])
    np.testing.assert_allclose(r2[1].candidates_f, -np.sum(r2[0] ** 2, axis=1), rtol=1e-6)
    assert float(r2[1].mean) == float(p2[1].mean) and float(r2[1].inner.inertia) == float(p2[1].inertia)
    np.testing.assert_array_equal(best[1], pbest[1])  # the same search: the wrapper only records
    assert float(best[1]) == max(float(r1[1].candidates_f.max()), float(r2[1].candidates_f.max()))


def test_paired_tests_wilcoxon_median_difference_and_holm():
    ref = np.zeros(20)
    values = {"ref": ref, "better": np.arange(1.0, 21.0), "same": ref.copy(), "noise": np.tile([-1.0, 1.0], 10)}
    t = studies.paired_tests(values, "ref")
    assert t["better"]["median_diff"] == 10.5 and t["better"]["diff_ci_low"] <= 10.5 <= t["better"]["diff_ci_high"]
    assert t["better"]["p_wilcoxon"] < 1e-3 and t["same"]["p_wilcoxon"] == 1.0 and t["noise"]["p_wilcoxon"] > 0.5
    assert t["better"]["p_holm"] == pytest.approx(min(1.0, 3 * t["better"]["p_wilcoxon"]))  # smallest of 3: x3
    assert all(t[m]["p_holm"] >= t[m]["p_wilcoxon"] for m in ("better", "same", "noise"))
    assert np.isnan(t["ref"]["p_wilcoxon"])
    with pytest.raises(ValueError, match="not paired"):
        studies.paired_tests({"ref": ref, "short": ref[:5]}, "ref")


@pytest.mark.slow
def test_compare_fuses_one_family_scores_at_the_exact_budget_and_reports_seeds():
    problems = {"sphere3": mg.benchmarks.sphere(3)}
    spso = lambda p: mg.optim.PSO.spso2006(dim=3, topology="full")  # noqa: E731 (swarm 13)

    def gbest(p):
        opt = spso(p)
        return opt, opt.default_params.replace(c1=jnp.asarray(1.5, jnp.float32), c2=jnp.asarray(1.5, jnp.float32))

    methods = {"SPSO": spso, "gbest": gbest, "SA": lambda p: mg.optim.SimulatedAnnealing(chains=7, steps=5)}
    logged = []
    rows, curves, seed_rows = studies.compare(problems, methods, evaluations=30, seeds=6, return_seeds=True,
                                              log=logged.append)
    assert logged == ["sphere3: fused into one compiled call: SPSO, gbest"]
    by = {r["method"]: r for r in rows}
    assert by["SPSO"]["fused_with"] == "gbest" and by["SA"]["fused_with"] == ""
    assert by["SPSO"]["reference"] == "SPSO" and np.isnan(by["SPSO"]["p_wilcoxon"]) and "p_holm" in by["SA"]
    for m, (ev, best) in curves["sphere3"].items():  # 13 and 7 do not divide 30: scored at exactly 30
        assert ev[-1] == 30, m
        assert by[m]["budget_reached"] == 1.0 and (by[m]["evals_to_90"] <= 30 or np.isnan(by[m]["evals_to_90"]))
    assert len(seed_rows) == 18 and {r["evaluations"] for r in seed_rows} == {30}
    # the fused run of "gbest" is the run it gets alone
    alone, _ = studies.compare(problems, {"gbest": gbest}, evaluations=30, seeds=6)
    assert alone[0]["median"] == by["gbest"]["median"] and alone[0]["mean"] == by["gbest"]["mean"]
    scores = [r["score"] for r in seed_rows if r["method"] == "SPSO"]
    assert np.median(scores) == by["SPSO"]["median"]


def test_should_run_follows_mjxgait_run(tmp_path):
    """Every study notebook's MJXGAIT_RUN (the paper study modules re-export studies.should_run)."""
    path = tmp_path / "runs.npz"
    assert runs_file.should_run(path, None) and runs_file.should_run(path, "") and runs_file.should_run(path, "1")
    with pytest.raises(FileNotFoundError):
        runs_file.should_run(path, "0")
    path.write_bytes(b"")
    assert not runs_file.should_run(path, None) and not runs_file.should_run(path, "0") and runs_file.should_run(path, "1")
    with pytest.raises(ValueError, match="MJXGAIT_RUN"):
        runs_file.should_run(path, "yes")
