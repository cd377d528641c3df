"""PSO semantics against rong2009 eq. 1-4, §4.1/4.3, SPSO-2006 and kawai."""

import math

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import mjxgait as mg
from mjxgait.optim import PSO


def _space(d=4, lo=-2.0, hi=6.0):
    return mg.ParamSpace([f"x{i}" for i in range(d)], [lo] * d, [hi] * d)


def test_rong2009_initialisation():
    space = _space(3)
    opt = PSO.rong2009("eq7", swarm_size=4000)
    s = opt.init(jax.random.PRNGKey(0), space)
    width = 8.0
    assert float(s.x.min()) >= -2.0 and float(s.x.max()) <= 6.0
    assert float(jnp.abs(s.x.mean() - 2.0)) < 0.1  # uniform in range
    # velocities uniform in a range half the parameter's width: U(-w/4, w/4)
    assert float(jnp.abs(s.v).max()) <= width / 4 + 1e-6
    assert float(jnp.abs(s.v).max()) > 0.95 * width / 4
    np.testing.assert_allclose(s.vmax, [width / 4] * 3)
    # the first ask returns the initial swarm unchanged
    x, _ = opt.ask(jax.random.PRNGKey(1), s)
    np.testing.assert_array_equal(x, s.x)


def test_velocity_uses_fresh_random_numbers_per_component():
    """v_d = c1 r1_d (p_d - x_d) + c2 r2_d (g_d - x_d) with w = 0 and p - x = g - x = 1: if the
    random numbers were shared across components, every component would be equal."""
    space = _space(200, -100.0, 100.0)
    opt = PSO(swarm_size=50, inertia=0.0, c1=2.0, c2=2.0, vmax_fraction=None)
    s = opt.init(jax.random.PRNGKey(0), space)
    s = s.replace(x=jnp.zeros_like(s.x), pbest_x=jnp.ones_like(s.x), pbest_f=jnp.zeros(50),
                  iteration=jnp.ones((), jnp.int32))
    x, s2 = opt.ask(jax.random.PRNGKey(3), s)
    v = np.asarray(s2.v)
    # c1 U(0,1) + c2 U(0,1): mean 2, variance 2 * 4/12
    assert v.mean() == pytest.approx(2.0, abs=0.02)
    assert v.std(axis=1).mean() == pytest.approx(math.sqrt(8 / 12), rel=0.05)  # within a particle
    assert v.std(axis=0).mean() == pytest.approx(math.sqrt(8 / 12), rel=0.05)  # across particles
    assert abs(np.corrcoef(v[:, 0], v[:, 1])[0, 1]) < 0.35


@pytest.mark.parametrize("preset", ["rong2009", "spso2006_k_random"])
def test_bounds_vmax_and_monotone_best(preset):
    problem = mg.problems.sphere(4)  # optimum at 0, inside [-100, 100]
    # shift the optimum to a corner so that particles push against the bounds
    shifted = mg.Problem(problem.space, lambda k, x: -jnp.sum((x - 150.0) ** 2, -1), name="corner")
    opt = PSO.rong2009("eq8") if preset == "rong2009" else PSO.spso2006(topology="k_random")
    state = opt.init(jax.random.PRNGKey(0), shifted.space)
    ask, tell = jax.jit(opt.ask), jax.jit(opt.tell)
    prev_best = -np.inf
    for i in range(25):
        old_x = state.x
        x, state = ask(jax.random.PRNGKey(i), state)
        assert float(x.min()) >= -100.0 and float(x.max()) <= 100.0
        if preset == "rong2009":
            assert float(jnp.max(jnp.abs(state.v))) <= 50.0 + 1e-4  # Vmax = 200 / 4
        # clamp-and-zero: a component sitting on the bound after an overshoot has zero velocity
        on_bound = (x == 100.0) & (old_x + state.v != 100.0)
        assert float(jnp.abs(jnp.where(on_bound, state.v, 0.0)).max()) == 0.0
        state = tell(state, x, shifted.evaluate(None, x))
        best = float(opt.best(state)[1])
        assert best >= prev_best
        prev_best = best
    assert float(jnp.sum(state.pbest_x == 100.0)) > 0  # it did reach the bound


def test_k_random_links_redrawn_only_after_a_non_improving_iteration():
    opt = PSO.spso2006(swarm_size=12, topology="k_random")
    space = _space(3)
    s = opt.init(jax.random.PRNGKey(0), space)
    links = np.asarray(s.links)
    assert links.diagonal().all()  # each particle informs itself
    assert (links.sum(axis=1) <= 4).all()  # ... and at most K = 3 others
    x, s = opt.ask(jax.random.PRNGKey(1), s)
    s = opt.tell(s, x, jnp.arange(12.0))  # improvement (from -inf)
    x, s_keep = opt.ask(jax.random.PRNGKey(2), s)
    np.testing.assert_array_equal(s_keep.links, links)
    s_stall = opt.tell(s_keep, x, jnp.full(12, -1.0))  # no improvement
    assert not bool(s_stall.improved)
    _, s_new = opt.ask(jax.random.PRNGKey(3), s_stall)
    assert (np.asarray(s_new.links) != links).any()


def test_spso2006_swarm_size_and_constants():
    opt = PSO.spso2006()
    assert opt.resolved_swarm_size(30) == 20 and opt.resolved_swarm_size(14) == 17
    assert opt.inertia == pytest.approx(0.7213, abs=1e-4) and opt.c1 == pytest.approx(1.1931, abs=1e-4)


def test_kawai_preset_converges_and_stops_counting():
    space = mg.ParamSpace(["ts", "tw", "tk"], [-5] * 3, [2] * 3, integer=["ts", "tw", "tk"])
    target = jnp.array([-1.0, -1.0, 1.0])
    problem = mg.Problem(space, lambda k, x: 59.0 - jnp.sum((space.expand(x) - target) ** 2, -1), name="toy")
    opt = PSO.kawai(x0=[0.0, 0.0, 0.0])
    r = mg.run(problem, opt, key=jax.random.PRNGKey(4), iterations=40)
    ev = np.asarray(r.history.evaluations)
    done = np.asarray(r.history.done)
    assert done[-1] and not done[0]
    first_done = int(np.argmax(done))
    assert (ev[first_done:] == ev[first_done - 1]).all()  # no evaluation counted once converged
    assert int(r.evaluations) == ev[first_done - 1] == 8 * first_done
    assert (np.asarray(r.history.best)[first_done:] == float(r.best_f)).all()


def test_bad_arguments_are_refused():
    with pytest.raises(ValueError, match="topology"):
        PSO(topology="star")
    with pytest.raises(ValueError, match="schedule"):
        PSO.rong2009("eq9")
    with pytest.raises(ValueError, match="swarm_size"):
        PSO(swarm_size=1)
