"""Simulated annealing and stretched simulated annealing (Lima et al. §3, eq. 1-2): the stretching
formula against hand values, hand-checkable Metropolis steps, and the multilocal property on
negated Himmelblau (four global maxima, f = 0)."""

import math

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import mjxgait as mg
from mjxgait.optim import SimulatedAnnealing, StretchedSA, stretch

HIMMELBLAU_MAXIMA = np.array([[3.0, 2.0], [-2.805118, 3.131312], [-3.779310, -3.283186], [3.584428, -1.848126]])


def _himmelblau(key, x):
    a, b = x[:, 0], x[:, 1]
    return -((a**2 + b - 11) ** 2 + (a + b**2 - 7) ** 2)


SPACE = mg.ParamSpace(["x", "y"], [-5.0, -5.0], [5.0, 5.0])
PROBLEM = mg.Problem(SPACE, _himmelblau, name="himmelblau")
SCHEDULE = dict(chains=16, steps=60, t0=3.0, t_final=1e-3, step0=0.1, step_final=0.005, start="x0")


def test_stretch_matches_hand_values():
    # one known solution x^1 = (0, 0) with f = 1; eq. 1-2 with delta1 = 100, delta2 = 1, kappa = 1e-3
    sx, sf = jnp.array([[0.0, 0.0], [9.0, 9.0]]), jnp.array([1.0, -jnp.inf])
    x = jnp.array([[0.3, 0.4], [0.3, 0.4], [3.0, 4.0], [0.0, 0.0]])
    f = jnp.array([0.5, 1.5, 0.5, 0.25])
    out = np.asarray(stretch(x, f, sx, sf, jnp.asarray(1), delta1=100.0, delta2=1.0, kappa=1e-3, epsilon=1.0))
    # inside, worse: fbar = 0.5 - 50 * 0.5 * 2 = -49.5; f_1 = fbar - 1 * 2 / (2 tanh(5e-4))
    assert out[0] == pytest.approx(-49.5 - 1.0 / math.tanh(5e-4), rel=1e-5)
    assert out[1] == pytest.approx(1.5)  # better than the solution: not lowered (sign + 1 = 0)
    assert out[2] == pytest.approx(0.5)  # outside V_eps (distance 5 > 1): f unchanged
    assert out[3] == pytest.approx(0.25 - 1.0 / math.tanh(7.5e-4), rel=1e-5)  # at x^1: no distance term
    # the unused second row (n_solutions = 1) is ignored even though x[2] is nearer to it... (9, 9) is far anyway;
    # with n_solutions = 0 nothing is stretched
    none = stretch(x, f, sx, sf, jnp.asarray(0), delta1=100.0, delta2=1.0, kappa=1e-3, epsilon=1.0)
    np.testing.assert_array_equal(np.asarray(none), np.asarray(f))
    # equal fitness: eq. 1 is infinite there; ours is a huge finite penalty, never NaN
    eq = stretch(x[:1], jnp.array([1.0]), sx, sf, jnp.asarray(1), delta1=100.0, delta2=1.0, kappa=1e-3, epsilon=1.0)
    assert np.isfinite(np.asarray(eq)).all() and float(eq[0]) < -1e20


def test_metropolis_step_by_hand():
    """T0 = 1: a proposal 1 worse is accepted with probability exp(-1), a better one always."""
    opt = SimulatedAnnealing(chains=4000, steps=10, t0=1.0, t_final=1.0)
    sp = mg.ParamSpace(["a"], [0.0], [1.0])
    p = opt.default_params
    st = opt.init(jax.random.PRNGKey(0), sp, p)
    ask, st = opt.ask(jax.random.PRNGKey(1), st, p)
    np.testing.assert_array_equal(ask.x, st.start_x)  # the first ask evaluates the starting points
    st, _ = opt.tell(jax.random.PRNGKey(2), st, ask, jnp.zeros(4000), p)
    ask, st = opt.ask(jax.random.PRNGKey(3), st, p)
    worse, _ = opt.tell(jax.random.PRNGKey(4), st, ask, -jnp.ones(4000), p)
    moved = np.mean(np.any(np.asarray(worse.x) != np.asarray(st.x), axis=1))
    assert moved == pytest.approx(math.exp(-1.0), abs=0.025)
    better, m = opt.tell(jax.random.PRNGKey(4), st, ask, jnp.ones(4000), p)
    np.testing.assert_array_equal(better.x, ask.x)
    assert float(m.acceptance) == 1.0 and float(better.best_f) == 1.0
    # geometric cooling: T_k = t0 (t_final / t0) ** (k / (steps - 1))
    sched = SimulatedAnnealing(steps=5, t0=8.0, t_final=0.5)
    np.testing.assert_allclose([float(sched.temperature(k, sched.default_params)) for k in range(6)],
                               [8.0, 4.0, 2.0, 1.0, 0.5, 0.5], rtol=1e-5)


def test_stretched_sa_finds_several_himmelblau_maxima_plain_sa_one():
    """All chains start at the maximum (3, 2) at a temperature too low to cross the barriers: plain
    SA stays there; SSA's stretching pushes its later outer iterations to other maxima."""
    x0 = jnp.array([3.0, 2.0])
    ssa = StretchedSA(max_solutions=6, patience=3, epsilon=0.5, accept_tol=1.0, **SCHEDULE)
    r = mg.run(PROBLEM, ssa, key=jax.random.PRNGKey(0), iterations=600, x0=x0)
    xs, fs = StretchedSA.solutions(r.state)
    near = np.linalg.norm(xs[:, None, :] - HIMMELBLAU_MAXIMA[None], axis=-1)  # (n, 4)
    assert (near.min(axis=1) < 0.1).all() and (fs > -0.05).all()  # every solution is a global maximum
    assert len(set(near.argmin(axis=1))) >= 3  # ... and several distinct ones
    assert bool(np.asarray(r.history.done[-1]))  # stopped by patience / capacity inside the run
    assert float(r.best_f) == pytest.approx(float(fs.max()), abs=1e-6)  # best is the raw, unstretched best
    # plain SA from the same start: one answer, and every chain ends at the same maximum
    r2 = mg.run(PROBLEM, SimulatedAnnealing(**SCHEDULE), key=jax.random.PRNGKey(0), iterations=61, x0=x0)
    ends = np.linalg.norm(np.asarray(r2.state.x)[:, None, :] - HIMMELBLAU_MAXIMA[None], axis=-1).argmin(axis=1)
    assert set(ends) == {0} and np.linalg.norm(np.asarray(r2.best_x) - HIMMELBLAU_MAXIMA[0]) < 0.1


def test_bad_hyperparameters_name_the_field():
    with pytest.raises(ValueError, match="epsilon"):
        StretchedSA(epsilon=0.0)
    with pytest.raises(ValueError, match="chains"):
        SimulatedAnnealing(chains=0)
    with pytest.raises(ValueError, match="start"):
        SimulatedAnnealing(start="middle")
    with pytest.raises(ValueError, match="max_solutions"):
        StretchedSA(max_solutions=1.5)


def test_outer_metrics_record_each_sa_result_and_the_recount_matches():
    """SSAMetrics.outer_end / outer_x / outer_f / outer_added: at the end of every outer iteration
    the SA result the counting rule judged; re-applying the rule to them (the lima study's
    sensitivity table) gives the run's own solutions."""
    from mjxgait.papers.lima import analysis

    x0 = jnp.array([3.0, 2.0])
    ssa = StretchedSA(max_solutions=6, patience=3, epsilon=0.5, accept_tol=1.0, **SCHEDULE)
    r = mg.run(PROBLEM, ssa, key=jax.random.PRNGKey(0), iterations=600, x0=x0)
    m = r.history.metrics
    ends = np.asarray(m.outer_end) & ~np.asarray(r.history.done)  # after the stop the loop repeats the last record
    assert ends.sum() == int(r.state.outer) >= 3
    added = np.asarray(m.outer_added) & ~np.asarray(r.history.done)
    assert added.sum() == int(r.state.n_solutions) and not (added & ~ends).any()
    xs, fs = StretchedSA.solutions(r.state)
    np.testing.assert_allclose(np.asarray(m.outer_x)[added], xs, atol=1e-6)
    np.testing.assert_allclose(np.asarray(m.outer_f)[added], fs, atol=1e-6)
    n = analysis.recount(ends[None], np.asarray(m.outer_x)[None], np.asarray(m.outer_f)[None], 0.5, 1.0)
    assert int(n[0]) == int(r.state.n_solutions)
    # a huge epsilon calls every later result the first one
    assert int(analysis.recount(ends[None], np.asarray(m.outer_x)[None], np.asarray(m.outer_f)[None], 1e9, 1.0)[0]) == 1
