"""SteadyStateEA (Hornby et al. 2005 §II-D): hand-traced mutation and recombination steps, ageing
and re-evaluation, the static initial phase with its draw count, seeding, and batch=1 vs batch=B
on a benchmark at equal evaluations."""

import dataclasses

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import mjxgait as mg
from mjxgait.optim import SteadyStateEA

SPACE = mg.ParamSpace(["a", "b", "c", "d"], [-10.0] * 4, [10.0] * 4, [-1.0, -2.0, 0.0, 1.0], [1.0, 2.0, 4.0, 3.0])
M = 0.05 * np.array([2.0, 4.0, 4.0, 2.0])  # 5 % of the initial ranges


def _filled(opt, x, f):
    """A state whose population is ``x`` with fitness ``f`` (past the initial phase)."""
    s = opt.init(jax.random.PRNGKey(0), SPACE, opt.default_params)
    p = x.shape[0]
    return s.replace(pop_x=jnp.asarray(x, jnp.float32), pop_f=jnp.asarray(f, jnp.float32),
                     filled=jnp.asarray(p, jnp.int32), draws=jnp.asarray(p, jnp.int32))


POP3 = np.array([[0.1, 0.2, 0.3, 0.4], [0.5, -1.0, 2.0, 1.5], [-0.5, 1.0, 1.0, 2.5]], np.float32)
F3 = np.array([1.0, 3.0, 2.0], np.float32)  # individual 1 best, 2 second, 0 worst


def test_one_recombination_step_by_hand():
    opt = SteadyStateEA(population=3, batch=1, p_mutation=0.0)
    params = opt.default_params
    state = _filled(opt, POP3, F3)
    ask, pend = opt.ask(jax.random.PRNGKey(5), state, params)
    # the tournament of three is the whole population: p1 = 1, p2 = 2, the worst (0) is replaced
    assert int(pend.target[0]) == 0 and pend.parents[0].tolist() == [1, 2] and not bool(pend.mutation[0])
    c = np.asarray(ask.x[0])
    alpha = (c - POP3[1]) / (POP3[1] - POP3[2])
    assert np.all(np.abs(alpha) <= 1.0) and np.std(alpha) > 0.05  # c = p1 + alpha (p1 - p2), alpha per gene
    # the alphas are the documented draw: key -> split(.., 2)[1] -> split(.., 6)[5]
    k_step = jax.random.split(jax.random.PRNGKey(5))[1]
    a = jax.random.uniform(jax.random.split(k_step, 6)[5], (1, 4), jnp.float32, -1.0, 1.0)[0]
    np.testing.assert_allclose(alpha, np.asarray(a), rtol=1e-5)
    assert ask.mask.tolist() == [True, False, False]  # no parent is old enough for re-evaluation
    # a better child (2.5 > 1.0) replaces individual 0; parents age by one
    new, met = opt.tell(jax.random.PRNGKey(6), pend, ask, jnp.array([2.5, 0.0, 0.0]), params)
    np.testing.assert_allclose(np.asarray(new.pop_x[0]), c)
    assert np.asarray(new.pop_f).tolist() == [2.5, 3.0, 2.0] and np.asarray(new.age).tolist() == [0, 1, 1]
    assert int(met.replaced) == 1 and int(new.evaluations) == 1
    # a worse child (0.5 < 1.0) replaces nothing
    new, met = opt.tell(jax.random.PRNGKey(6), pend, ask, jnp.array([0.5, 0.0, 0.0]), params)
    np.testing.assert_array_equal(np.asarray(new.pop_x), POP3)
    assert int(met.replaced) == 0 and np.asarray(new.age).tolist() == [0, 1, 1]


def test_one_mutation_step_by_hand():
    opt = SteadyStateEA(population=3, batch=1, p_mutation=1.0)
    params = opt.default_params
    state = _filled(opt, POP3, F3)
    for seed in range(12):
        ask, pend = opt.ask(jax.random.PRNGKey(seed), state, params)
        parent, target = int(pend.parents[0, 0]), int(pend.target[0])
        assert bool(pend.mutation[0]) and int(pend.parents[0, 1]) == -1 and parent != target
        assert F3[parent] > F3[target]  # the winner of the two is the parent, the loser is replaced
        diff = np.asarray(ask.x[0]) - POP3[parent]
        changed = np.abs(diff) > 0
        assert 1 <= changed.sum() <= 4  # 1..8 genes, capped at D = 4
        assert np.all(np.abs(diff) <= M + 1e-6)  # delta * m, |delta| <= 1, m = 5 % of the initial range
    # the gene count is uniform in 1..min(8, D): all of 1..4 occur over keys
    counts = set()
    for seed in range(40):
        ask, pend = opt.ask(jax.random.PRNGKey(seed), state, params)
        counts.add(int((np.abs(np.asarray(ask.x[0]) - POP3[int(pend.parents[0, 0])]) > 0).sum()))
    assert counts == {1, 2, 3, 4}


def test_age_four_triggers_reevaluation_and_resets_the_age():
    opt = SteadyStateEA(population=3, batch=1, p_mutation=0.0)
    params = opt.default_params
    state = _filled(opt, POP3, F3)
    for i in range(4):  # the worse child never replaces: p1 = 1 and p2 = 2 age every step
        ask, state = opt.ask(jax.random.PRNGKey(i), state, params)
        expect = [True, False, False] if i < 3 else [True, True, True]
        assert ask.mask.tolist() == expect
        if i == 3:  # the re-evaluation slots hold the two parents
            np.testing.assert_array_equal(np.asarray(ask.x[1:]), POP3[[1, 2]])
        state, met = opt.tell(jax.random.PRNGKey(i), state, ask, jnp.array([0.0, 0.7, 0.9]), params)
    # re-evaluation replaces the stored fitness (the population best can drop: 3.0 -> 0.7)
    assert np.asarray(state.pop_f).tolist() == pytest.approx([1.0, 0.7, 0.9])
    assert np.asarray(state.age).tolist() == [0, 0, 0] and int(met.reevaluated) == 2
    assert float(met.best) == pytest.approx(1.0) and int(state.evaluations) == 4 + 2


def test_fewer_reeval_slots_defer_the_younger_due_individual():
    opt = SteadyStateEA(population=3, batch=1, p_mutation=0.0, reeval_slots=1)
    params = opt.default_params
    state = _filled(opt, POP3, F3)
    picked = []
    for i in range(5):  # worse children; re-evaluations return the stored scores, so p1 = 1, p2 = 2 always
        ask, state = opt.ask(jax.random.PRNGKey(i), state, params)
        picked.append(int(state.reeval[0]))
        state, _ = opt.tell(jax.random.PRNGKey(i), state, ask, jnp.array([0.0, F3[max(picked[-1], 0)]]), params)
    # both reach age 4 at step 4: one slot -> the lower index (1) now, individual 2 (age 5) at step 5
    assert picked == [-1, -1, -1, 1, 2] and opt.population_size == 2
    assert np.asarray(state.age).tolist() == [0, 1, 0]


def test_initial_phase_replaces_fallers_and_counts_draws():
    # a "falls" problem: fitness 0 (the fall score) when a < 0, else 1 + a; viable_min = 0
    opt = SteadyStateEA(population=6, batch=1, viable_min=0.0)
    problem = mg.Problem(SPACE, lambda k, x: jnp.where(x[:, 0] < 0, 0.0, 1.0 + x[:, 0]))
    r = mg.run(problem, opt, key=jax.random.PRNGKey(2), iterations=30)
    s = r.state
    assert int(s.filled) == 6 and (np.asarray(s.pop_x)[:, 0] >= 0).all()
    # the draws up to the 6th standing one: recount them from the draws in the run
    keys = jax.random.split(jax.random.split(jax.random.PRNGKey(2))[1], 30)
    st = opt.init(None, SPACE, opt.default_params)
    seq = []
    for k in keys:
        if int(st.filled) >= 6:
            break
        ask, st2 = opt.ask(jax.random.split(k, 3)[0], st, opt.default_params)
        seq += (np.asarray(ask.x)[:, 0] >= 0).tolist()
        st, _ = opt.tell(None, st2, ask, problem.evaluate(None, ask.x), opt.default_params)
    n_draws = int(np.flatnonzero(np.cumsum(seq) == 6)[0]) + 1
    assert int(s.draws) == n_draws > 6  # about half the draws fall (a < 0 on [-1, 1])
    assert int(np.asarray(r.history.metrics.filled)[-1]) == 6


def test_post_fill_budget_counts_only_evaluations_after_the_fill():
    """With ``post_fill_budget`` = E every seed evolves E to E + population_size - 1 evaluations after its
    initial population stood complete, however many draws its fill took (here: about half fall, and
    the seeds' fills differ); its counted evaluations stop there (done) while the loop goes on."""
    opt = SteadyStateEA(population=6, batch=2, viable_min=0.0, post_fill_budget=20)
    problem = mg.Problem(SPACE, lambda k, x: jnp.where(x[:, 0] < 0, 0.0, 1.0 + x[:, 0]))
    r = mg.run_seeds(problem, opt, seeds=6, key=jax.random.PRNGKey(3), iterations=40)
    ev, filled = np.asarray(r.history.evaluations), np.asarray(r.history.metrics.filled)
    fill = ev[np.arange(6), np.argmax(filled >= 6, axis=1)]  # counted when the population first stood
    post = ev[:, -1] - fill
    np.testing.assert_array_equal(post, np.asarray(r.state.evolved))
    assert (post >= 20).all() and (post < 20 + opt.population_size).all() and len(set(fill.tolist())) > 1
    assert np.asarray(r.history.done)[:, -1].all() and (ev[:, -1] == ev[:, -5]).all()  # stopped counting
    free = mg.run_seeds(problem, dataclasses.replace(opt, post_fill_budget=None), seeds=6, key=jax.random.PRNGKey(3),
                        iterations=40)
    assert (np.asarray(free.state.evolved) > 20 + opt.population_size).all()  # without the budget it goes on
    with pytest.raises(ValueError, match="post_fill_budget"):
        SteadyStateEA(post_fill_budget=0)


def test_seeding_perturbs_one_individual():
    opt = SteadyStateEA(population=9, batch=3)
    x0 = jnp.array([0.5, 0.5, 2.0, 2.0])
    state = opt.init(jax.random.PRNGKey(0), SPACE, opt.default_params, x0=x0)
    ask, _ = opt.ask(jax.random.PRNGKey(1), state, opt.default_params)
    d = np.asarray(ask.x) - np.asarray(x0)
    np.testing.assert_array_equal(d[0], 0.0)  # the seed itself is the first draw
    assert np.all(np.abs(d) <= M + 1e-6) and np.abs(d[1:]).min() > 0


def test_bad_settings_raise():
    with pytest.raises(ValueError, match="batch"):
        SteadyStateEA(population=30, batch=11)
    with pytest.raises(ValueError, match="p_mutation"):
        SteadyStateEA(p_mutation=1.5)
    with pytest.raises(ValueError, match="max_genes"):
        SteadyStateEA(max_genes=0)


def _best_at(result, budget):
    """Best fitness of each seed at the first iteration with >= budget counted evaluations."""
    ev, best = np.asarray(result.history.evaluations), np.asarray(result.history.best)
    i = np.argmax(ev >= budget, axis=1)
    assert (ev[np.arange(len(i)), i] >= budget).all()
    return best[np.arange(len(i)), i]


@pytest.mark.slow
def test_batch_one_and_batch_ten_reach_the_same_quality_per_evaluation():
    problem = mg.benchmarks.sphere(4)
    budget, seeds = 600, 64
    one = mg.run_seeds(problem, SteadyStateEA(batch=1), seeds=seeds, iterations=560, key=jax.random.PRNGKey(0))
    ten = mg.run_seeds(problem, SteadyStateEA(batch=10), seeds=seeds, iterations=56, key=jax.random.PRNGKey(1))
    l1, l10 = np.log10(-_best_at(one, budget)), np.log10(-_best_at(ten, budget))
    init = np.log10(-np.asarray(one.history.best)[:, 9])  # best of the 30 random initial individuals
    assert np.median(init) - np.median(l1) > 1.0  # the EA really optimises (10x lower than random)
    se = np.sqrt(l1.var() / seeds + l10.var() / seeds)
    print("log10 error at 600 evaluations: batch 1", l1.mean(), "batch 10", l10.mean(), "se", se)
    assert abs(l1.mean() - l10.mean()) < 3 * se + 0.1, (l1.mean(), l10.mean(), se)
