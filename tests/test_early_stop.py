"""Early stop (``Simulator.early_stop``): a fallen rollout stops costing, and nothing the fitness reads
changes. On the native backend a fallen candidate is not simulated past the chunk it fell in; its
record is frozen at its fall on every backend; the record up to the fall, every never-fallen record,
and the papers' scores are bit for bit the full-length rollout's (STUDY_RULES rules 7, 9, 11).

The physics tests are small native rollouts of the robot's own experiment (niehaus2007's KHR-1
acceleration walk, rong2009's Aibo trot): a few candidates, a few seconds of walk."""

from __future__ import annotations

import dataclasses
import importlib

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from mjxgait import experiments
from mjxgait.sim import Simulator, native_backend

niehaus = importlib.import_module("mjxgait.papers.niehaus2007.experiment")
rong_fitness = importlib.import_module("mjxgait.papers.rong2009.fitness")

WALK_S = 4.0  # s: long enough for random KHR-1 walks to fall (and 8 early-stop chunks)


def _summary_equal(a, b, where=None) -> dict:
    """field -> whether the two summaries (leading axis n) agree bit for bit (on rows ``where``)."""
    out = {}
    for f in dataclasses.fields(a):
        x, y = getattr(a, f.name), getattr(b, f.name)
        leaves_x, leaves_y = jax.tree.leaves(x), jax.tree.leaves(y)
        pick = (lambda v: np.asarray(v)) if where is None else (lambda v: np.asarray(v)[where])
        out[f.name] = all(np.array_equal(pick(u), pick(v), equal_nan=True) for u, v in zip(leaves_x, leaves_y))
    return out


@pytest.fixture(scope="module")
def khr1_walks():
    """niehaus2007 (native, 4 s): 8 random Table I sets and 2 copies of the Table II forward set,
    recorded and summarised in full and with early stop."""
    exp = experiments.get("niehaus2007", backend="native", duration=WALK_S)
    full = exp.simulator
    early = dataclasses.replace(full, early_stop=True)
    space = exp.problem.space
    rand = space.expand(space.sample(jax.random.PRNGKey(0), 8))
    walk = jnp.asarray(np.repeat(niehaus.table2(0)[None], 2, axis=0))
    params = jnp.concatenate([rand, walk])
    return dict(full=full, early=early, params=params, frames_full=np.asarray(full.record(params)),
                frames_early=np.asarray(early.record(params)), s_full=full.rollout(params),
                s_early=early.rollout(params))


@pytest.mark.slow
def test_the_batch_has_falls_and_walkers(khr1_walks):
    fallen = np.asarray(khr1_walks["s_full"].fallen)
    assert fallen[:8].sum() >= 2 and not fallen[8:].any(), fallen  # the test below needs both


@pytest.mark.slow
def test_early_stop_record_is_the_full_record_frozen_at_each_fall(khr1_walks):
    full, fr_full, fr_early = khr1_walks["full"], khr1_walks["frames_full"], khr1_walks["frames_early"]
    frozen = np.asarray(jax.vmap(full.freeze_at_fall)(jnp.asarray(fr_full)))
    assert np.array_equal(frozen, fr_early, equal_nan=True)
    walkers = ~np.asarray(khr1_walks["s_full"].fallen)
    assert np.array_equal(fr_full[walkers], fr_early[walkers])  # a walker's whole record


@pytest.mark.slow
def test_niehaus2007_scores_and_summaries_equal_the_full_rollout(khr1_walks):
    full, early, params = khr1_walks["full"], khr1_walks["early"], khr1_walks["params"]
    s_full, s_early = khr1_walks["s_full"], khr1_walks["s_early"]
    f_full = np.asarray(niehaus.walk_fitness(full, s_full, params, 0.0))
    f_early = np.asarray(niehaus.walk_fitness(early, s_early, params, 0.0))
    assert np.array_equal(f_full, f_early) and (f_full > 0).any()
    same = _summary_equal(s_full, s_early)
    for name in ("fallen", "fall_time", "final_xyz", "start_yaw", "duration", "unstable"):
        assert same[name], name
    walkers = ~np.asarray(s_full.fallen)
    assert all(_summary_equal(s_full, s_early, walkers).values())  # every field of a walker


@pytest.mark.slow
def test_a_batch_without_falls_is_identical_in_every_field(khr1_walks):
    """The walking batch (Table II copies): early stop changes nothing, measures and extremes included."""
    full, early = khr1_walks["full"], khr1_walks["early"]
    walk = khr1_walks["params"][8:]
    s_full, s_early = full.rollout(walk), early.rollout(walk)
    assert not np.asarray(s_full.fallen).any()
    assert all(_summary_equal(s_full, s_early).values())


@pytest.mark.slow
def test_the_record_does_not_depend_on_the_chunk_length(khr1_walks, monkeypatch):
    """Chunks of 3 control periods (many more chunk boundaries, each continuing from the carried state
    and warm start) give the same record bit for bit."""
    monkeypatch.setattr(native_backend, "EARLY_STOP_CHUNK_S", 3 * khr1_walks["full"].robot.control_period)
    short = dataclasses.replace(khr1_walks["full"], early_stop=True)  # a new simulator: traced afresh
    assert np.array_equal(np.asarray(short.record(khr1_walks["params"])), khr1_walks["frames_early"], equal_nan=True)


@pytest.mark.slow
def test_a_blown_up_rollout_is_unstable_in_both():
    """A candidate started at an absurd velocity blows up at once: unstable with and without early stop."""
    exp = experiments.get("rong2009", backend="native", duration=1.0)
    full = exp.simulator
    early = dataclasses.replace(full, early_stop=True)
    params = exp.problem.space.expand(exp.problem.space.sample(jax.random.PRNGKey(1), 3))
    qvel0 = np.zeros((3, full.robot.model.nv), np.float32)
    qvel0[1, :6] = 1e12
    s_full, s_early = full.rollout(params, qvel0=qvel0), early.rollout(params, qvel0=qvel0)
    assert np.asarray(s_full.unstable).tolist() == [False, True, False]
    for name in ("fallen", "fall_time", "final_xyz", "unstable"):
        assert _summary_equal(s_full, s_early)[name], name
    assert np.array_equal(np.asarray(rong_fitness.fitness(s_full)), np.asarray(rong_fitness.fitness(s_early)))


# --- the fall rule and the freeze on hand-made frames (no physics) ------------------------------

@pytest.fixture(scope="module")
def khr1_sim():
    return experiments.get("niehaus2007", backend="native", duration=0.12).simulator


def _frames(sim: Simulator, heights, tilts_rad) -> np.ndarray:
    """Frames (k, width) of a torso at these heights (m) tilted about x by these angles (rad)."""
    lay, k = sim.layout, len(heights)
    fr = np.zeros((k, lay.width), np.float32)
    a = lay.slices["torso_pos"][0]
    fr[:, a + 2] = heights
    a = lay.slices["torso_quat"][0]
    fr[:, a] = np.cos(np.asarray(tilts_rad) / 2)
    fr[:, a + 1] = np.sin(np.asarray(tilts_rad) / 2)
    fr[:, lay.ctrl_ok_column] = 1.0
    return fr


def test_freeze_at_fall_holds_the_first_fallen_frame(khr1_sim):
    stand = khr1_sim.robot.stand_height
    h = np.array([1.0, 0.9, 0.3, 0.8, 0.2]) * stand  # falls at frame 2 (below half the stand height)
    fr = _frames(khr1_sim, h, np.zeros(5))
    frozen = np.asarray(khr1_sim.freeze_at_fall(jnp.asarray(fr)))
    np.testing.assert_array_equal(frozen[:3], fr[:3])
    np.testing.assert_array_equal(frozen[3:], np.repeat(fr[2:3], 2, axis=0))
    upright = _frames(khr1_sim, np.full(4, stand), np.zeros(4))
    np.testing.assert_array_equal(np.asarray(khr1_sim.freeze_at_fall(jnp.asarray(upright))), upright)


def test_the_host_never_stops_before_the_simulator_sees_the_fall(khr1_sim):
    """The native backend's stop rule is the simulator's fall rule with a safety margin: wherever it
    stops, :meth:`Simulator.summarize` finds a fall; within the margin it simulates on."""
    stand, sim = khr1_sim.robot.stand_height, khr1_sim
    fall_h, fall_tilt = sim.fall_height * stand, np.deg2rad(sim.fall_tilt_deg)
    fell = lambda fr: native_backend._host_fell(sim.layout, fall_h, fall_tilt, fr.astype(np.float64))  # noqa: E731
    rng = np.random.default_rng(0)
    heights = fall_h + rng.uniform(-3e-5, 3e-5, 400)
    tilts = fall_tilt + rng.uniform(-3e-4, 3e-4, 400)
    for h, t in zip(heights, tilts):
        fr = _frames(sim, [stand, h], [0.0, t])
        seen = bool(sim.summarize(jnp.asarray(np.concatenate([fr, fr[-1:]]))).fallen)
        assert not fell(fr) or seen, (h, t)
    assert fell(_frames(sim, [stand, fall_h - 1e-3], [0.0, 0.0]))  # clear falls stop
    assert fell(_frames(sim, [stand, stand], [0.0, fall_tilt + 1e-2]))
    assert not fell(_frames(sim, [stand, fall_h - 5e-6], [0.0, 0.0]))  # within the margin: on
    nan = _frames(sim, [stand, stand], [0.0, 0.0])
    nan[1, 0] = np.nan
    assert fell(nan)


def test_early_stop_must_be_a_bool(khr1_sim):
    with pytest.raises(TypeError, match="early_stop"):
        dataclasses.replace(khr1_sim, early_stop="yes")


# --- MJX: the scan stops once the whole batch has fallen ------------------------------------------

def test_scan_until_stops_after_the_chunk_that_met_the_rule():
    """A counting scan: outputs equal lax.scan's up to the end of the stopping chunk, zeros after; each
    vmapped member's carry stops with its own chunk; a rule never met runs to the end."""
    from mjxgait.sim.mjx_backend import scan_until

    step = lambda c, x: (c + 1, x * 2.0)  # noqa: E731  carry: steps run
    xs = jnp.arange(10, dtype=jnp.float32)
    ref = jax.lax.scan(step, 0, xs)[1]

    def run(threshold):
        return scan_until(step, 0, xs, 3, lambda y: jnp.any(y >= threshold))

    c, ys = run(8.0)  # first y >= 8 at step 4: the chunk [3, 6) ends the loop
    assert int(c) == 6
    np.testing.assert_array_equal(np.asarray(ys[:6]), np.asarray(ref[:6]))
    np.testing.assert_array_equal(np.asarray(ys[6:]), 0.0)
    c, ys = run(1e9)  # never: all 4 chunks, the last one past the end (cut off)
    assert int(c) == 12 and np.array_equal(np.asarray(ys), np.asarray(ref))
    c, ys = jax.vmap(run)(jnp.array([0.0, 8.0, 1e9]))
    assert np.asarray(c).tolist() == [3, 6, 12]


@pytest.mark.slow
def test_mjx_early_stop_record_is_the_full_record_frozen_at_each_fall():
    """rong2009 on MJX, three Aibo walks spun onto their backs (all fall at once, so the loop stops
    after its first chunk): the record equals the full-length one frozen at each fall, to float32
    rounding (STUDY_RULES rule 9; bit for bit on this CPU)."""
    exp = experiments.get("rong2009", backend="mjx", duration=2.0)
    full = exp.simulator
    early = dataclasses.replace(full, early_stop=True)
    params = exp.problem.space.expand(exp.problem.space.sample(jax.random.PRNGKey(0), 3))
    qvel0 = np.zeros((3, full.robot.model.nv), np.float32)
    qvel0[:, 2], qvel0[:, 3] = 3.0, 60.0  # up and rolling
    fr_full = full.record(params, qvel0=qvel0)
    assert np.asarray(jax.vmap(full.summarize)(fr_full).fallen).all()
    frozen = np.asarray(jax.vmap(full.freeze_at_fall)(fr_full))
    np.testing.assert_allclose(np.asarray(early.record(params, qvel0=qvel0)), frozen, rtol=1e-6, atol=1e-6)
