"""The warp backend (MuJoCo Warp through MJX, ``impl="warp"``) on the CPU: it agrees with native
MuJoCo and MJX-JAX on a trot, a humanoid walk and the ball release (eq_active), and refuses what
MJX 3.17 cannot give it (per-step servo gains, model variants) with a message before compiling.
Slow: each Warp model compiles its kernels once per process (about 10-20 s on 2 cores)."""

import importlib.util

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import mjxgait as mg

# find_spec, not import: collecting this file must not initialise Warp in every test process
pytestmark = [pytest.mark.slow,
              pytest.mark.skipif(importlib.util.find_spec("warp") is None, reason="warp-lang is not installed")]


def _on(backend, name, **kw):
    return mg.experiments.get(name, backend=backend, **kw)


def test_a_trot_walks_the_same_on_all_three_backends_with_a_converged_solver():
    """Four random trots, 1 s, the reference solver setting: forward distance within 0.1 cm.
    (With the shipped 4-iteration Newton solver the iteration-limited steps differ between the
    implementations: up to 0.9 cm over 1 s between MuJoCo Warp and MJX-JAX, see docs/performance.md.)"""
    x = None
    dist = {}
    for b in ("warp", "mjx", "native"):
        exp = _on(b, "rong2009", duration=1.0, fidelity="reference")
        if x is None:
            x = jnp.asarray(exp.problem.space.expand(exp.problem.space.sample(jax.random.PRNGKey(0), 4)))
        dist[b] = np.asarray(mg.fitness.forward_speed(exp.simulator.rollout(x))) * 1.0  # cm over 1 s
    assert np.abs(dist["warp"] - dist["native"]).max() < 0.1
    assert np.abs(dist["warp"] - dist["mjx"]).max() < 0.1


def test_a_humanoid_walk_and_the_ball_release_agree_with_native_mujoco():
    lima = mg.papers.lima
    walk, throw = {}, {}
    for b in ("warp", "native"):
        s = _on(b, "lima", duration=1.0).simulator.rollout(jnp.asarray(lima.x0())[None])
        walk[b] = 100 * float(lima.fitness.walk_distance(s)[0])
        exp = _on(b, "kawai")
        s = exp.simulator.rollout(jnp.asarray(exp.problem.space.expand(jnp.array([[-1.0, -1.0, 1.0]]))))
        throw[b] = float(mg.papers.kawai.fitness.throw_distance(s)[0])
    assert abs(walk["warp"] - walk["native"]) < 0.1  # cm over 1 s
    assert throw["native"] > 10.0 and abs(throw["warp"] - throw["native"]) < 0.1  # cm: the grip opens (eq_active)


def test_what_the_warp_model_cannot_take_is_refused_by_name():
    exp = _on("warp", "hornby2005-openr-pace", duration=0.1, switch_s=0.0)
    x = jnp.asarray(exp.problem.space.expand(exp.problem.space.sample(jax.random.PRNGKey(0), 1)))
    with pytest.raises(ValueError, match="servo gains"):
        exp.simulator.rollout(x)
    exp = _on("warp", "rong2009", duration=0.1)
    x = jnp.asarray(exp.problem.space.expand(exp.problem.space.sample(jax.random.PRNGKey(0), 2)))
    m = exp.simulator.robot.model
    with pytest.raises(ValueError, match="cannot vary model fields"):
        exp.simulator.rollout(x, variants={"geom_friction": jnp.repeat(jnp.asarray(m.geom_friction)[None], 2, 0)})


def test_a_large_batch_keeps_every_worlds_contacts():
    """MuJoCo Warp shares one contact buffer among the vmapped worlds (MJX's default holds one
    world's, 48 contacts for the Aibo): 64 rollouts (8 gaits, tiled) must score as the native
    ones, tile by tile. With the default buffer the feet lost their contacts and every gait fell
    (an H200 study of 2 x 100 seeds scored 0.00 cm/s)."""
    x = None
    v = {}
    for b in ("warp", "native"):
        exp = _on(b, "rong2009", duration=0.5)
        if x is None:
            x = jnp.tile(jnp.asarray(exp.problem.space.expand(exp.problem.space.sample(jax.random.PRNGKey(1), 8))), (8, 1))
        v[b] = np.asarray(mg.fitness.forward_speed(exp.simulator.rollout(x)))
    assert np.abs(v["warp"] - v["native"]).max() < 0.1
    assert np.allclose(v["warp"].reshape(8, 8), v["warp"][:8], atol=1e-3)


def test_run_seeds_sizes_the_contact_buffer_for_every_run():
    """run_seeds vmaps the swarm's rollout over its seeds: MuJoCo Warp's shared contact buffer must
    hold seeds x particles worlds (before, it held one seed's and the other seeds lost contacts).
    The first iteration (the same random swarm on both backends) must score as native MuJoCo."""
    out = {}
    for b in ("warp", "native"):
        exp = _on(b, "rong2009", duration=0.5, swarm_size=2, iterations=1)
        out[b] = exp.run(seeds=16)  # 32 worlds: one seed's buffer (2 x 48 contacts) holds 96 of their ~130
    assert int(np.sum(out["warp"].history.invalid)) == 0
    np.testing.assert_allclose(out["warp"].history.iteration_best[:, 0], out["native"].history.iteration_best[:, 0], atol=0.2)


def test_contacts_beyond_the_buffer_flag_the_rollout_unstable():
    """A contact buffer too small for the batch (one contact for 4 worlds) drops contacts: the
    rollouts must come back unstable (invalid), not scored as if the feet had no contact."""
    exp = _on("warp", "rong2009", duration=0.2)
    sim = mg.sim.Simulator(exp.simulator.robot, exp.simulator.controller, duration=0.2, backend="warp")
    sim.__dict__["warp_contacts_per_world"] = 1  # (a cached property) 4 contacts for 4 worlds on 4 feet each
    x = jnp.asarray(exp.problem.space.expand(exp.problem.space.sample(jax.random.PRNGKey(0), 4)))
    assert bool(np.all(np.asarray(sim.rollout(x).unstable)))
    assert not bool(np.any(np.asarray(exp.simulator.rollout(x).unstable)))
