"""Batched rollouts on the CPU: real physics (stand, fall, slide), sanitising, backends, variants."""

import copy
import dataclasses
import json
import os
import subprocess
import sys

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from mjxgait import experiments, fitness, robots, sim, terrain
from mjxgait.gaits import rong2009 as rong


@pytest.fixture(scope="module")
def aibo():
    return robots.load("aibo_ers7")


def _stand(robot):
    pose = jnp.asarray(robot.default_pose, jnp.float32)
    return lambda p, t: pose + 0.0 * p[0]


def _random_gaits(n, seed=0):
    return jax.random.uniform(jax.random.PRNGKey(seed), (n, 17), minval=jnp.asarray(rong.RONG2009_LOWER),
                              maxval=jnp.asarray(rong.RONG2009_UPPER))


def test_standing_robot_stays_put(aibo):
    s = sim.Simulator(aibo, _stand(aibo), duration=2.0, backend="native").rollout(jnp.zeros((1, 1)))
    assert not bool(s.fallen[0]) and not bool(s.unstable[0])
    np.testing.assert_allclose(s.foot_contact[0], 1.0)  # all four paws on the ground throughout
    assert abs(float(fitness.forward_speed(s)[0])) < 0.1  # cm/s
    assert float(s.min_height[0]) > 0.9 * aibo.stand_height


def test_bad_pose_falls_and_scores_zero(aibo):
    q = np.array(aibo.qpos0)
    q[2] = 0.25
    q[3:7] = [np.cos(np.deg2rad(40)), np.sin(np.deg2rad(40)), 0, 0]  # rolled 80 degrees, dropped
    tipped = dataclasses.replace(aibo, qpos0=q)
    s = sim.Simulator(tipped, _stand(aibo), duration=1.5, backend="native").rollout(jnp.zeros((1, 1)))
    assert bool(s.fallen[0]) and float(s.fall_time[0]) < 0.1
    assert float(fitness.forward_speed(s)[0]) == fitness.FALL_SCORE


def test_push_small_recovers_big_falls(aibo):
    """Initial velocities as pushes: 0.3 m/s sideways is absorbed; 1.5 m/s sideways with a 10 rad/s
    roll throws the standing robot over (flagged, with the time it went over)."""
    q = np.zeros((2, aibo.model.nv), np.float32)
    q[0, 1] = 0.3
    q[1, 1], q[1, 3] = 1.5, 10.0
    s = sim.Simulator(aibo, _stand(aibo), duration=1.5, backend="native").rollout(jnp.zeros((2, 1)), qvel0=jnp.asarray(q))
    assert not bool(s.fallen[0]) and float(np.rad2deg(s.max_tilt[0])) < 10
    assert bool(s.fallen[1]) and 0.05 < float(s.fall_time[1]) < 1.0
    with pytest.raises(ValueError, match="qvel0"):
        sim.Simulator(aibo, _stand(aibo), duration=0.1).rollout(jnp.zeros((2, 1)), qvel0=jnp.zeros((2, 3)))


def test_nan_control_is_flagged_not_propagated(aibo):
    pose = jnp.asarray(aibo.default_pose, jnp.float32)
    ctrl = lambda p, t: jnp.where(t > 0.2, jnp.nan, 1.0) * pose
    s = sim.Simulator(aibo, ctrl, duration=0.5, backend="native").rollout(jnp.zeros((2, 1)))
    assert bool(s.unstable.all())
    for leaf in jax.tree.leaves(s):
        assert np.isfinite(np.asarray(leaf)).all()
    assert (np.asarray(fitness.forward_speed(s)) == fitness.FALL_SCORE).all()


def test_friction_presets_order_sliding_distance(aibo):
    """On an 'incline' (gravity tilted so that tan(slope) = 0.8) the robot, legs splayed and belly
    down, slides further the lower the surface's friction: office carpet (mu 1.0) < RoboCup carpet
    (0.9) < tatami (0.7) < wood (0.45)."""
    m = copy.copy(aibo.model)
    m.opt.gravity[:] = [0.8 * 9.81 / np.sqrt(1.64), 0.0, -9.81 / np.sqrt(1.64)]
    slope = dataclasses.replace(aibo, model=m)
    pose = np.array(aibo.default_pose)
    pose[0::3], pose[1::3], pose[2::3] = 0.0, 1.3, 0.3
    pose = jnp.asarray(pose, jnp.float32)
    names = ["office_carpet", "robocup_carpet", "tatami", "wood"]
    s = sim.Simulator(slope, lambda p, t: pose, duration=1.5, fall_height=0.0, backend="native").rollout(
        jnp.zeros((4, 1)), variants=terrain.surface_variants(slope, names))
    slide = np.asarray(s.final_xyz[:, 0] - s.torso_xyz[:, 0, 0])
    assert (np.diff(slide) > 0.1).all(), dict(zip(names, slide))


def test_native_rollout_is_deterministic_and_batch_independent(aibo):
    S = sim.Simulator(aibo, experiments.rong2009_controller(aibo), duration=1.0, backend="native")
    x = _random_gaits(6)
    a = S.rollout(x)
    b = S.rollout(x[::-1])
    np.testing.assert_array_equal(np.asarray(a.final_xyz), np.asarray(b.final_xyz)[::-1])


def test_native_backend_under_vmap_with_unbatched_arguments(aibo):
    """run_seeds vmaps the rollout over seeds: variants (and the default pushes) shared by every
    seed arrive unbatched in the host callback and must be broadcast, not mis-reshaped."""
    S = sim.Simulator(aibo, experiments.rong2009_controller(aibo), duration=0.3, backend="native")
    x = _random_gaits(6).reshape(2, 3, 17)
    v = terrain.surface_variants(aibo, ["wood", "tatami", "office_carpet"])
    batched = jax.vmap(lambda p: S.rollout(p, variants=v))(x)
    for i in range(2):
        one = S.rollout(x[i], variants=v)
        np.testing.assert_array_equal(np.asarray(batched.final_xyz[i]), np.asarray(one.final_xyz))


def test_variants_change_the_physics(aibo):
    S = sim.Simulator(aibo, _stand(aibo), duration=1.0, backend="native")
    mass = np.repeat(aibo.model.body_mass[None], 2, axis=0)
    mass[1, aibo.model.body("torso").id] *= 3.0
    s = S.rollout(jnp.zeros((2, 1)), variants={"body_mass": jnp.asarray(mass)})
    assert float(s.min_height[1]) < float(s.min_height[0]) - 5e-4  # the heavier robot sags more
    v = terrain.sample_variants(jax.random.PRNGKey(0), aibo, 3)
    s = S.rollout(jnp.zeros((3, 1)), variants=v)
    assert not bool(s.fallen.any())
    assert len(set(np.asarray(s.final_xyz[:, 2]).round(6))) == 3  # three different robots


def test_backends_agree(aibo):
    """MJX and native MuJoCo on the same candidates: same physics to within solver tolerance.
    The MJX side goes through the closed-loop path (an observation the controller ignores)."""
    gait = experiments.rong2009_controller(aibo)
    native_sim = sim.Simulator(aibo, gait, duration=0.6, backend="native")
    closed_loop = sim.Simulator(aibo, lambda p, t, obs: gait(p, t) + 0.0 * jnp.sum(obs), duration=0.6,
                                backend="mjx", observe=lambda d: d.qpos[:7])
    x = _random_gaits(3, seed=3)
    native = native_sim.rollout(x)
    mjx_ = jax.jit(closed_loop.rollout)(x)
    np.testing.assert_allclose(mjx_.final_xyz, native.final_xyz, atol=0.01)
    np.testing.assert_allclose(mjx_.max_tilt, native.max_tilt, atol=0.05)
    np.testing.assert_array_equal(mjx_.fallen, native.fallen)
    with pytest.raises(ValueError, match="open-loop"):
        closed_loop.rollout(x, backend="native")


def test_obstructed_carpet_has_rods_the_paws_touch(aibo):
    rods = terrain.obstructed(aibo)
    names = [rods.model.geom(i).name for i in range(rods.model.ngeom)]
    assert sum(n.startswith("rod") for n in names) == 6
    with pytest.raises(ValueError, match="surface"):
        terrain.on_surface(aibo, "ice")


_SHARDED = r"""
import json, jax, jax.numpy as jnp, numpy as np
import mjxgait as mg
from mjxgait import cache, experiments, robots, sim
cache.enable()
r = mg.run_seeds(mg.problems.rastrigin(4), mg.optim.PSO.spso2006(), seeds=8, iterations=20)
aibo = robots.load("aibo_ers7")
S = sim.Simulator(aibo, experiments.rong2009_controller(aibo), duration=0.1, backend="mjx")
x = jax.random.uniform(jax.random.PRNGKey(0), (4, 17), minval=jnp.asarray(experiments.rong2009_gait.RONG2009_LOWER),
                       maxval=jnp.asarray(experiments.rong2009_gait.RONG2009_UPPER))
s = jax.jit(S.rollout)(x)
print(json.dumps({"devices": jax.local_device_count(), "best": np.asarray(r.best_f).tolist(),
                  "xyz": np.asarray(s.final_xyz).tolist()}))
"""


def test_sharding_over_host_devices_gives_the_same_results():
    outs = []
    for n in (1, 4):
        env = dict(os.environ, XLA_FLAGS=f"--xla_force_host_platform_device_count={n}", JAX_PLATFORMS="cpu")
        p = subprocess.run([sys.executable, "-c", _SHARDED], env=env, capture_output=True, text=True, timeout=600)
        assert p.returncode == 0, p.stderr[-3000:]
        outs.append(json.loads(p.stdout.strip().splitlines()[-1]))
    assert [o["devices"] for o in outs] == [1, 4]
    np.testing.assert_allclose(outs[0]["best"], outs[1]["best"], rtol=1e-5)
    np.testing.assert_allclose(outs[0]["xyz"], outs[1]["xyz"], atol=1e-5)
