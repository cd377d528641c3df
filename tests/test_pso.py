"""PSO semantics against Rong et al. 2009 eq. 1-4, §4.1/4.3, Clerc's SPSO-2006/2007 and Kawai et al."""

import math

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import mjxgait as mg
from mjxgait.optim import PSO, Ask
from mjxgait.papers import kawai, rong2009

KEY = jax.random.PRNGKey


def _space(d=4, lo=-2.0, hi=6.0):
    return mg.ParamSpace([f"x{i}" for i in range(d)], [lo] * d, [hi] * d)


def _ask(opt, state, key=1):
    return opt.ask(KEY(key), state, opt.default_params)


def _tell(opt, state, ask, f):
    return opt.tell(KEY(0), state, ask, jnp.asarray(f, jnp.float32), opt.default_params)[0]


def test_rong2009_initialisation_and_velocity_distribution():
    space = _space(3)
    opt = rong2009.apso("eq7", swarm_size=4000)
    s = opt.init(KEY(0), space, opt.default_params)
    width = 8.0
    assert float(s.x.min()) >= -2.0 and float(s.x.max()) <= 6.0
    assert float(jnp.abs(s.x.mean() - 2.0)) < 0.1  # uniform in range
    # velocities uniform in a range half the parameter's width, U(-w/4, w/4): std (w/2)/sqrt(12), not clipped
    v = np.asarray(s.v)
    assert v.std() == pytest.approx(width / 2 / math.sqrt(12), rel=0.03)
    assert np.abs(v).max() <= width / 4 + 1e-6 and np.abs(v).max() > 0.99 * width / 4
    assert np.mean(np.abs(v) > 0.999 * width / 4) < 0.005  # no pile-up at a clip
    # the first ask returns the initial swarm unchanged
    ask, _ = _ask(opt, s)
    np.testing.assert_array_equal(ask.x, s.x)


def test_spso2006_initial_velocity_is_half_a_difference_of_uniforms():
    """v0 = (U(lo, hi) - x0) / 2 with x0 ~ U(lo, hi): triangular on [-w/2, w/2], std w / (2 sqrt 6)."""
    opt = PSO.spso2006(4000)
    s = opt.init(KEY(0), _space(3), opt.default_params)
    v = np.asarray(s.v)
    assert v.std() == pytest.approx(8.0 / (2 * math.sqrt(6)), rel=0.03)
    assert np.abs(v).max() > 0.45 * 8.0  # not clipped
    assert abs(np.corrcoef(v[:, 0], np.asarray(s.x)[:, 0])[0, 1] + 0.5**0.5) < 0.05  # -x/2 in it


def test_velocity_uses_fresh_random_numbers_per_component():
    """v_d = c1 r1_d (p_d - x_d) + c2 r2_d (g_d - x_d) with w = 0 and p - x = g - x = 1: if the
    random numbers were shared across components, every component would be equal."""
    space = _space(200, -100.0, 100.0)
    opt = PSO(swarm_size=50, inertia=0.0, c1=2.0, c2=2.0, vmax_fraction=None)
    s = opt.init(KEY(0), space, opt.default_params)
    s = s.replace(x=jnp.zeros_like(s.x), pbest_x=jnp.ones_like(s.x), pbest_f=jnp.zeros(50),
                  iteration=jnp.ones((), jnp.int32))
    _, s2 = _ask(opt, s, 3)
    v = np.asarray(s2.v)
    # c1 U(0,1) + c2 U(0,1): mean 2, variance 2 * 4/12
    assert v.mean() == pytest.approx(2.0, abs=0.02)
    assert v.std(axis=1).mean() == pytest.approx(math.sqrt(8 / 12), rel=0.05)  # within a particle
    assert v.std(axis=0).mean() == pytest.approx(math.sqrt(8 / 12), rel=0.05)  # across particles
    assert abs(np.corrcoef(v[:, 0], v[:, 1])[0, 1]) < 0.35


@pytest.mark.parametrize("schedule", ["eq7", "eq8"])
def test_inertia_applied_at_move_k_is_schedule_k(schedule):
    """With c1 = c2 = 0 and no clamp, the move of iteration k is v <- w(k) v exactly."""
    fn = mg.papers.rong2009.INERTIA[schedule]
    opt = rong2009.apso(schedule, swarm_size=3)
    params = opt.default_params.replace(c1=jnp.float32(0), c2=jnp.float32(0), vmax_fraction=jnp.float32(jnp.inf))
    s = opt.init(KEY(0), _space(2, -1e6, 1e6), params)
    s = s.replace(x=jnp.zeros_like(s.x))  # far from the bounds: no confinement
    for k in [1, 5, 10, 12, 15, 16, 20, 23, 25, 26, 29]:
        sk = s.replace(iteration=jnp.asarray(k, jnp.int32))
        _, moved = opt.ask(KEY(k), sk, params)
        np.testing.assert_allclose(moved.v, float(fn(k)) * s.v, rtol=1e-5, atol=1e-7 * float(jnp.abs(s.v).max()))


def test_informant_best_follows_a_hand_built_link_matrix():
    """links[i, j]: particle i informs particle j. A transposed reading gives other answers."""
    opt = PSO(swarm_size=4, topology="ring")
    s = opt.init(KEY(0), _space(2), opt.default_params)
    links = jnp.array([[1, 1, 0, 0],
                       [0, 1, 0, 0],
                       [0, 1, 1, 1],
                       [0, 0, 0, 1]], bool)
    s = s.replace(links=links, pbest_f=jnp.array([5.0, 1.0, 3.0, 0.0]))
    # j=0: informed by {0} -> 0; j=1: by {0,1,2} -> 0; j=2: by {2} -> 2; j=3: by {2,3} -> 2
    np.testing.assert_array_equal(opt.informant_best(s), [0, 0, 2, 2])


def test_clamp_and_zero_touches_only_the_component_that_left():
    opt = PSO(swarm_size=2, inertia=1.0, c1=0.0, c2=0.0, vmax_fraction=None)
    s = opt.init(KEY(0), _space(3, 0.0, 1.0), opt.default_params)
    s = s.replace(x=jnp.full((2, 3), 0.5), v=jnp.array([[0.7, 0.1, -0.2], [-0.9, 0.2, 0.3]]),
                  iteration=jnp.ones((), jnp.int32))
    ask, s2 = _ask(opt, s)
    np.testing.assert_allclose(ask.x, [[1.0, 0.6, 0.3], [0.0, 0.7, 0.8]], atol=1e-6)
    np.testing.assert_allclose(s2.v, [[0.0, 0.1, -0.2], [0.0, 0.2, 0.3]], atol=1e-6)


@pytest.mark.parametrize("variant,expect_social", [("spso2006", True), ("spso2007", False)])
def test_social_term_when_a_particle_is_its_own_best_informant(variant, expect_social):
    """Clerc's 2006 program always adds the social term; SPSO-2007 drops it when lbest = pbest."""
    opt = getattr(PSO, variant)(3, topology="ring")
    params = opt.default_params.replace(c1=jnp.float32(0.0))
    s = opt.init(KEY(0), _space(50, -100.0, 100.0), params)
    s = s.replace(x=jnp.zeros_like(s.x), v=jnp.zeros_like(s.v), pbest_x=jnp.ones_like(s.x),
                  pbest_f=jnp.array([3.0, 1.0, 0.0]), iteration=jnp.ones((), jnp.int32))
    _, s2 = opt.ask(KEY(1), s, params)
    # particle 0 is its own best informant (ring: 2, 0, 1 inform it; it has the best pbest)
    v0 = np.asarray(s2.v[0])
    if expect_social:
        assert v0.mean() == pytest.approx((0.5 + math.log(2)) / 2, rel=0.2)
    else:
        np.testing.assert_array_equal(v0, 0.0)


@pytest.mark.parametrize("preset", ["rong2009", "spso2006_k_random"])
def test_bounds_vmax_and_monotone_best(preset):
    problem = mg.benchmarks.sphere(4)
    shifted = mg.Problem(problem.space, lambda k, x: -jnp.sum((x - 150.0) ** 2, -1), name="corner")
    opt = rong2009.apso("eq8") if preset == "rong2009" else PSO.spso2006(dim=4)
    params = opt.default_params
    state = opt.init(KEY(0), shifted.space, params)
    ask_fn, tell_fn = jax.jit(opt.ask), jax.jit(opt.tell)
    prev_best = -np.inf
    for i in range(25):
        ask, state = ask_fn(KEY(i), state, params)
        x = ask.x
        assert float(x.min()) >= -100.0 and float(x.max()) <= 100.0
        if preset == "rong2009":
            assert float(jnp.max(jnp.abs(state.v))) <= 50.0 + 1e-4  # Vmax = 200 / 4
        state, _ = tell_fn(KEY(i), state, ask, shifted.evaluate(None, x), params)
        best = float(opt.best(state)[1])
        assert best >= prev_best
        prev_best = best
    assert float(jnp.sum(state.pbest_x == 100.0)) > 0  # it did reach the bound


def test_k_random_links_redrawn_only_after_a_non_improving_iteration():
    opt = PSO.spso2006(12)
    s = opt.init(KEY(0), _space(3), opt.default_params)
    links = np.asarray(s.links)
    assert links.diagonal().all()  # each particle informs itself
    assert (links.sum(axis=1) <= 4).all()  # ... and at most K = 3 others
    ask, s = _ask(opt, s)
    s = _tell(opt, s, ask, jnp.arange(12.0))  # improvement (from -inf)
    ask, s_keep = _ask(opt, s, 2)
    np.testing.assert_array_equal(s_keep.links, links)
    s_stall = _tell(opt, s_keep, ask, jnp.full(12, -1.0))  # no improvement
    assert not bool(s_stall.improved)
    _, s_new = _ask(opt, s_stall, 3)
    assert (np.asarray(s_new.links) != links).any()


def test_masked_candidates_never_update_a_personal_best():
    opt = PSO(swarm_size=3)
    s = opt.init(KEY(0), _space(2), opt.default_params)
    ask, s = _ask(opt, s)
    ask = Ask(x=ask.x, mask=jnp.array([True, False, True]))
    s2 = _tell(opt, s, ask, [1.0, 100.0, 2.0])
    np.testing.assert_array_equal(s2.pbest_f, [1.0, -np.inf, 2.0])
    assert int(s2.evaluations) == 2


def test_spso_swarm_size_and_constants():
    assert PSO.spso2006(dim=30).population_size == 20 and PSO.spso2006(dim=14).population_size == 17
    p = PSO.spso2006(dim=2).default_params
    assert float(p.inertia_w[0]) == pytest.approx(0.7213, abs=1e-4) and float(p.c1) == pytest.approx(1.1931, abs=1e-4)
    with pytest.raises(ValueError, match="swarm_size or dim"):
        PSO.spso2006()


def test_kawai_pso_starts_around_x0_converges_and_stops_counting():
    space = mg.ParamSpace(["ts", "tw", "tk"], [-5] * 3, [2] * 3, integer=["ts", "tw", "tk"])
    target = jnp.array([-1.0, -1.0, 1.0])
    problem = mg.Problem(space, lambda k, x: 59.0 - jnp.sum((space.expand(x) - target) ** 2, -1), name="toy")
    opt = kawai.pso()
    s = opt.init(KEY(0), space, opt.default_params, x0=jnp.array([-3.0, -3.0, -3.0]))
    assert float(jnp.abs(s.inner.x.mean() + 3.0)) < 1.5  # normal around x0 (clipped to the bounds)
    r = mg.run(problem, opt, key=KEY(4), iterations=40, x0=jnp.zeros(3))
    ev, done = np.asarray(r.history.evaluations), np.asarray(r.history.done)
    assert done[-1] and not done[0]
    first_done = int(np.argmax(done))
    assert (ev[first_done:] == ev[first_done - 1]).all()  # no evaluation counted once converged
    assert int(r.evaluations) == ev[first_done - 1] == 8 * first_done
    assert (np.asarray(r.history.best)[first_done:] == float(r.best_f)).all()


def test_bad_arguments_are_refused():
    with pytest.raises(ValueError, match="topology"):
        PSO(topology="star")
    with pytest.raises(ValueError, match="schedule"):
        rong2009.apso("eq9")
    for bad in [dict(swarm_size=1), dict(swarm_size=2.5), dict(c1=-1.0), dict(c2=float("nan")),
                dict(inertia=-0.5), dict(inertia=[(0, 1.0), (0, 0.5)])]:
        with pytest.raises(ValueError):
            PSO(**bad)
    with pytest.raises(ValueError, match="variance"):
        kawai.pso(variance=-1)
