"""The fault table of the README: each bad input fails early with a message naming it, and a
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
    monkeypatch.setattr(mg.robots, "models_dir", lambda: tmp_path)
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
