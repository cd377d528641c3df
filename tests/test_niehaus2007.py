"""niehaus2007: the KHR-1 model's leg chain, the 5-DoF leg IK, the Table I walking engine, the
acceleration walk's schedule and abort rules, the experiment config and omni-directional interpolation.

Physics checks run native MuJoCo (a 20 s KHR-1 walk takes well under a second on a CPU)."""

from __future__ import annotations

import functools

import jax
import jax.numpy as jnp
import mujoco
import numpy as np
import pytest

import mjxgait as mg
from mjxgait import kinematics, robots
from mjxgait.papers.niehaus2007 import gait
from mjxgait.papers import niehaus2007 as nh

L1, L2, H = 0.09, 0.09, 0.03


@pytest.fixture(scope="module")
def khr1():
    return robots.load("kondo_khr1")


# --- robot --------------------------------------------------------------------------------------

def test_khr1_published_figures(khr1):
    """sec. III: 17 DoF (5 per leg, 3 per arm, head), ~1.5 kg, leg 21 cm, feet 90 x 65 mm, 12 ms control."""
    m = khr1.model
    assert khr1.nu == 17 and khr1.legs is None
    assert float(m.body_mass.sum()) == pytest.approx(1.5, abs=1e-6)
    assert khr1.control_period == pytest.approx(0.012) and khr1.substeps == 3
    assert set(khr1.foot_geoms) == {"l_foot", "r_foot"}
    np.testing.assert_allclose(2 * m.geom("l_foot").size[:2], [0.090, 0.065])
    g = nh.geometry(khr1)
    assert g.l1 + g.l2 + g.h == pytest.approx(0.21)
    d = mujoco.MjData(m)
    d.qpos[:] = khr1.qpos0
    mujoco.mj_kinematics(m, d)
    top = max(d.geom_xpos[i][2] + m.geom_size[i][2] for i in range(m.ngeom) if m.geom_type[i] == mujoco.mjtGeom.mjGEOM_BOX)
    assert top == pytest.approx(0.38, abs=0.01)  # 38 cm tall standing
    # KRS-784ICS: 9 kgf cm stall torque, 0.14 s / 60 deg no-load speed (models/README.md)
    np.testing.assert_allclose(m.actuator_forcerange[:, 1], 0.88)
    assert 0.88 / m.dof_damping[m.jnt_dofadr[m.joint("l_knee").id]] == pytest.approx(np.deg2rad(60) / 0.14, rel=0.01)


def test_model_leg_chain_is_humanoid_leg_fk(khr1):
    """The MJCF leg (native mj_kinematics) equals mjxgait.kinematics.humanoid_leg_fk at random angles."""
    m, d = khr1.model, mujoco.MjData(khr1.model)
    g = nh.geometry(khr1)
    rng = np.random.default_rng(0)
    for side, sgn in (("l", 1.0), ("r", -1.0)):
        names = [f"{side}_{j}" for j in ("hip_roll", "hip_pitch", "knee", "ankle_pitch", "ankle_roll")]
        adr = [m.jnt_qposadr[m.joint(n).id] for n in names]
        for _ in range(20):
            q = rng.uniform(-0.6, 0.6, 5)
            d.qpos[:] = khr1.qpos0
            d.qpos[adr] = q
            mujoco.mj_kinematics(m, d)
            sole, rot = kinematics.humanoid_leg_fk(jnp.asarray(q), g.l1, g.l2, g.h)
            hip = d.xpos[m.body("torso").id] + np.array([0.0, sgn * g.hip_y, 0.0])
            np.testing.assert_allclose(d.site(f"{side}_sole").xpos - hip, sole, atol=1e-6)
            np.testing.assert_allclose(d.xmat[m.body(f"{side}_foot").id].reshape(3, 3), rot, atol=1e-6)


# --- kinematics ---------------------------------------------------------------------------------

def test_leg_ik_fk_round_trip_foot_flat():
    rng = np.random.default_rng(1)
    p = np.stack([rng.uniform(-0.04, 0.04, 500), rng.uniform(-0.04, 0.04, 500), rng.uniform(-0.19, -0.13, 500)], -1)
    theta, ok = kinematics.humanoid_leg_ik(jnp.asarray(p), L1, L2, H)
    assert bool(ok.all())
    sole, rot = kinematics.humanoid_leg_fk(theta, L1, L2, H)
    np.testing.assert_allclose(sole, p, atol=1e-6)
    np.testing.assert_allclose(rot, np.broadcast_to(np.eye(3), rot.shape), atol=1e-6)  # sole parallel to the ground
    # pitched torso, no roll: still exact in the ground frame
    p0 = p.copy()
    p0[:, 1] = 0.0
    theta, ok = kinematics.humanoid_leg_ik(jnp.asarray(p0), L1, L2, H, pitch=0.08)
    sole, rot = kinematics.humanoid_leg_fk(theta, L1, L2, H)
    ry = np.asarray(kinematics._ry(jnp.asarray(0.08)))  # torso -> ground
    np.testing.assert_allclose(np.einsum("ij,nj->ni", ry, sole), p0, atol=1e-6)
    np.testing.assert_allclose(np.einsum("ij,njk->nik", ry, rot), np.broadcast_to(np.eye(3), rot.shape), atol=1e-6)


def test_leg_ik_out_of_reach_is_flagged_and_finite():
    theta, ok = kinematics.humanoid_leg_ik(jnp.array([[0.0, 0.0, -0.30], [0.0, 0.0, -0.18]]), L1, L2, H)
    assert ok.tolist() == [False, True] and bool(jnp.isfinite(theta).all())
    assert float(theta[0, 2]) == pytest.approx(0.0, abs=0.01)  # stretched knee


# --- Table I / walking engine -------------------------------------------------------------------

def test_table1_space():
    sp = nh.space()
    assert sp.full_dim == 22 and sp.dim == 14
    assert gait.NIEHAUS2007_CONSTANTS == {
        "stepHeightAirPick": 0.5, "stepHeightAirLength": 0.0, "stepHeightGround": 0.0, "stepHeightGroundPick": 0.5,
        "stepHeightGroundLength": 0.0, "bodyShiftOrigin": 0.0, "bodyShiftPause": 0.0, "armRollOrigin": -1.0}
    b = dict(zip(sp.search_names, zip(sp.lower.tolist(), sp.upper.tolist())))
    assert b["stepDuration"] == (1000.0, 2000.0) and b["stepOriginZ"] == (-190.0, -170.0)
    assert b["bodyTiltScale"] == (pytest.approx(-0.005), 0.0) and b["bodyShiftFootDiff"] == (-15.0, 15.0)
    for direction in (0, 90):  # Table II lies inside Table I
        z = np.asarray(sp.reduce(jnp.asarray(nh.table2(direction))))
        assert np.all((z >= sp.lower - 1e-6) & (z <= sp.upper + 1e-6))


def test_acceleration_step_is_a_fixed_20mm_per_level():
    """sec. VI-B: the step grows by the margin (forward 20 mm) every two walk cycles from 0, whatever the cycle."""
    t = jnp.array([0.0, 2.79, 2.81, 5.61, 19.7])
    np.testing.assert_allclose(gait.niehaus2007_acceleration_step(t, 1.4, 20.0), [0, 0, 20, 40, 140], atol=1e-4)
    # a 1.0 s cycle climbs faster: 9 levels by 19.9 s = 180 mm (the former rule fixed 120 mm and shrank the margin)
    np.testing.assert_allclose(gait.niehaus2007_acceleration_step(jnp.array([1.99, 2.01, 19.9]), 1.0, 20.0),
                               [0, 20, 180], atol=1e-4)
    assert float(gait.niehaus2007_acceleration_step(19.9, 1.0, 20.0, 120.0)) == 120.0  # an optional cap
    assert nh.MARGIN_MM[0.0] == 20.0  # the paper's forward margin


def _feet(params, ts, command):
    return jax.vmap(lambda t: gait.niehaus2007_feet(params, t, command)[0])(ts)


def test_stance_foot_moves_back_one_step_per_half_cycle():
    x = jnp.asarray(nh.table2(0))
    T = 1.39952
    ts = jnp.linspace(0.0, 4 * T, 4001)
    feet = np.asarray(_feet(x, ts, jnp.array([40.0, 0.0, 0.0])))  # (N, 2, 3) mm
    z = feet[..., 2]
    on_ground = np.isclose(z, float(x[3]), atol=1e-3)
    assert on_ground.mean() == pytest.approx(0.5 + 0.062, abs=0.01)  # stance = 0.5 + doubleSupport
    assert z.max() == pytest.approx(float(x[3]) + 21.42, abs=0.05)  # stepHeightAir
    vx = np.diff(feet[..., 0], axis=0) / np.diff(np.asarray(ts))[:, None]
    stance = on_ground[1:] & on_ground[:-1]
    stance[1:-1] &= on_ground[:-3] & on_ground[3:]  # not at lift-off or touchdown (height 0 at both ends)
    stance[0] = stance[-1] = False
    np.testing.assert_allclose(vx[stance], -2 * 40.0 / T, rtol=1e-3)  # body speed 2 L / T
    # front / rear of the stance = stepRearFrontRatio
    left = feet[:, 0, 0] - float(x[1])
    assert left.max() / -left.min() == pytest.approx(1.703, rel=0.01)


@pytest.mark.slow
def test_no_foot_jumps_in_the_acceleration_walk():
    x = jnp.asarray(nh.table2(0))
    cmd = nh.acceleration_command(0.0, 1.39952, 20.0)
    ts = jnp.arange(0.0, 20.0, 0.012)
    feet = np.asarray(_feet(x, ts, cmd))
    jumps = np.abs(np.diff(feet, axis=0)).max()
    assert jumps < 5.0, jumps  # mm per 12 ms (the fastest swing at 120 mm steps moves ~3 mm per period)
    assert np.abs(feet[-100:, :, 0]).max() > 60  # and the steps did grow


def test_body_shift_moves_the_body_over_the_stance_foot():
    x = jnp.asarray(nh.table2(0)).at[15].set(0.0)  # bodyShiftPhaseShift = 0
    T, s = 1.39952, 0.5 - 0.062
    mid_left_swing = s / 2 * T
    feet = np.asarray(gait.niehaus2007_feet(x, mid_left_swing, None)[0])
    # the right (stance) foot is under the hip point + footDiff: y_right = -Y + (Y + diff) = diff
    assert feet[1, 1] == pytest.approx(8.06, abs=1e-3)
    assert feet[0, 2] > feet[1, 2] + 20  # the left foot is up


# --- fitness: acceleration walk abort rules (sec. VI-B) ---------------------------------------------

DT, T = 0.1, 1.0  # samples every 0.1 s; a 1 s walk cycle: segments (levels) of 2 s = 20 samples


def _score(feet_xy, yaw=None, tilt_deg=None, fallen=False, fall_time=20.0, direction=0.0, unstable=False, **kw):
    xy = jnp.asarray(feet_xy, jnp.float32)
    r = xy.shape[0]
    rpy = np.zeros((r, 3), np.float32)
    if yaw is not None:
        rpy[:, 2] = yaw
    if tilt_deg is not None:
        rpy[:, 1] = np.deg2rad(tilt_deg)
    return float(_jit_score(xy, jnp.asarray(rpy), direction, fallen, fall_time, unstable, tuple(sorted(kw.items()))))


@functools.partial(jax.jit, static_argnums=6)
def _jit_score(xy, rpy, direction, fallen, fall_time, unstable, kw):
    return nh.fitness.acceleration_walk_score(xy, rpy, DT, direction, T, fallen, fall_time, unstable, **dict(kw))


def _path(*legs, n=100):
    """Piecewise-straight feet track through the corner points ``legs`` (m), ``n`` samples per leg."""
    pts = [np.zeros(2)] + [np.asarray(p, float) for p in legs]
    out = [np.linspace(a, b, n, endpoint=False) for a, b in zip(pts[:-1], pts[1:])]
    return np.concatenate(out + [pts[-1][None]])


def test_walked_distance_along_the_desired_direction():
    assert _score(_path([1.0, 0.0])) == pytest.approx(100.0, abs=1e-3)
    assert _score(_path([0.0, 1.0]), direction=90.0) == pytest.approx(100.0, abs=1e-3)
    assert _score(_path([1.0, 0.5])) == pytest.approx(100.0, abs=1e-3)  # 27 deg off: no abort, distance along 0 deg
    assert _score(_path([-1.0, 0.0]), direction=180.0) == pytest.approx(100.0, abs=1e-3)


def test_no_movement_in_the_desired_direction_scores_zero():
    assert _score(_path([-1.0, 0.0])) == 0.0  # backwards (and it drifted: every segment points away)
    assert _score(np.zeros((201, 2))) == 0.0  # stood still


def test_drift_is_judged_per_segment_not_from_the_start():
    """100 cm forward, then 60 cm sideways: from the start only 31 deg off, but the sideways segments drift."""
    assert _score(_path([1.0, 0.0], [1.0, 0.6])) == 0.0
    assert _score(_path([1.0, 0.0], [1.3, 0.25])) == pytest.approx(130.0, abs=1e-2)  # 40 deg per segment: no abort
    assert _score(_path([1.0, 0.0], [1.2, 0.25])) == 0.0  # 51 deg per segment
    # the former cumulative rule would have let a 46 deg sideways end pass after a long straight start
    assert _score(_path([1.0, 0.0], [1.1, 0.1035])) == 0.0


def test_a_short_last_piece_of_a_level_is_not_judged():
    """The time limit cuts the last level: under one walk cycle its displacement is mostly sway (the torque x1.25
    row of scripts/niehaus2007_sensitivity.py walked 156 cm and scored 0 from a 0.4 s, 2 cm sideways piece)."""
    walk = _path([1.0, 0.0])  # 201 samples = 20 s = 10 levels; add a piece of the 11th level
    piece = lambda n: np.stack([np.full(n, 1.0) + 0.002 * np.arange(1, n + 1), -0.025 * np.arange(1, n + 1) / n], -1)  # noqa: E731
    assert _score(np.concatenate([walk, piece(4)])) == pytest.approx(100.8, abs=1e-2)  # 0.4 s < T: not judged
    assert _score(np.concatenate([walk, piece(12)])) == 0.0  # 1.2 s >= T, 2.5 cm off at 46 deg: a drift


def test_stepping_in_place_sway_is_not_a_drift():
    """Segments that moved less than DRIFT_MIN_SEGMENT_CM are not judged (level 0 steps in place): a 1.5 cm
    sideways creep while stepping in place, then 1 m forward."""
    sway = np.stack([np.zeros(21), np.linspace(0.0, 0.015, 21) + 0.01 * np.sin(np.linspace(0, 6 * np.pi, 21))], -1)
    walk = _path([1.0, 0.0])[1:] + sway[-1]
    assert _score(np.concatenate([sway, walk])) == pytest.approx(100.0, abs=1e-2)
    # before issue 40 the in-place level was judged: with a 1 cm threshold the sway pointed sideways
    assert _score(np.concatenate([sway, walk]), min_segment_cm=1.0, in_place_levels=0) == 0.0


def test_the_in_place_level_is_not_judged_for_drift():
    """Issue 40: 3 cm of sideways sway during the first, stepping-in-place level (step 0, "the robot starts with
    zero speed"), then 300 cm straight ahead over the other nine levels, scores about 300; judging the first
    level (the former rule) scored it 0. A level after the first still drifts."""
    sway = np.stack([np.zeros(21), np.linspace(0.0, 0.03, 21)], -1)  # level 0: 2 s = 20 samples, 3 cm to the left
    walk = _path([3.0, 0.0], n=180)[1:] + sway[-1]  # 18 s, 9 levels, 300 cm forward
    track = np.concatenate([sway, walk])
    assert len(track) == 201  # 20 s
    assert _score(track) == pytest.approx(300.0, abs=0.5)
    assert _score(track, in_place_levels=0) == 0.0  # the former rule: level 0 moved 3 cm at 90 deg, a drift
    late = track.copy()
    late[21:41, 1] += np.linspace(0.0, 0.03, 21)[1:]  # level 1 also moves 3 cm sideways (and 33 cm forward)
    late[41:, 1] += 0.03
    assert _score(late) == pytest.approx(300.0, abs=0.5)  # 33 cm forward and 3 cm left: 5 deg, no drift
    side = track.copy()
    side[21:41, 0] = side[20, 0]  # level 1 stands still forward and moves 3 cm sideways: judged, a drift
    side[21:41, 1] += np.linspace(0.0, 0.03, 21)[1:]
    side[41:, 1] += 0.03
    assert _score(side) == 0.0


def test_a_fall_keeps_its_distance_at_the_onset_not_the_lunge():
    """The feet walk 30 cm in 6 s, then the robot topples forward (torso 0 -> 90 deg in 0.5 s) and its feet are
    dragged 20 cm further: the distance is taken at the onset (the last sample under 20 deg of tilt)."""
    xy = np.concatenate([np.stack([np.linspace(0, 0.3, 61), np.zeros(61)], -1),
                         np.stack([np.linspace(0.3, 0.5, 6), np.zeros(6)], -1)[1:]])
    tilt = np.r_[np.zeros(61), np.linspace(25, 90, 5)]
    assert _score(xy, tilt_deg=tilt, fallen=True, fall_time=6.4) == pytest.approx(30.0, abs=1e-3)
    # the lunge would have counted: 50 cm
    assert _score(xy, tilt_deg=np.zeros(len(xy)), fallen=True, fall_time=6.4) > 45.0
    # a fall within 10 cm scores 0; the strict control scores every fall 0
    short = np.stack([np.linspace(0, 0.08, 41), np.zeros(41)], -1)
    assert _score(short, tilt_deg=np.r_[np.zeros(40), 80.0], fallen=True, fall_time=4.0) == 0.0
    assert _score(xy, tilt_deg=tilt, fallen=True, fall_time=6.4, min_fall_distance_cm=np.inf) == 0.0


def test_a_turn_while_falling_is_not_a_drift():
    """Segments after the fall onset are not judged."""
    xy = np.concatenate([_path([0.6, 0.0], n=60), np.stack([np.full(10, 0.6), np.linspace(0.0, 0.3, 10)], -1)])
    tilt = np.r_[np.zeros(61), np.full(10, 70.0)]
    assert _score(xy, tilt_deg=tilt, fallen=True, fall_time=6.5) == pytest.approx(60.0, abs=1e-2)
    assert _score(xy, tilt_deg=np.zeros(len(xy))) == 0.0  # walked sideways upright: a drift


def test_distance_is_relative_to_the_start_heading_and_unstable_scores_zero():
    """A robot that starts turned by 90 deg and walks along world +y walked forward."""
    xy = np.stack([np.zeros(101), np.linspace(0, 0.5, 101)], -1)
    assert _score(xy, yaw=np.full(101, np.pi / 2)) == pytest.approx(50.0, abs=1e-3)
    assert _score(xy, yaw=np.full(101, np.pi / 2), unstable=True) == 0.0


@pytest.mark.slow
def test_feet_measure_is_the_sole_midpoint(khr1):
    """The distance is measured at the feet: the midpoint of the two sole sites, sampled with the torso track."""
    sim_ = nh.walk_simulator(khr1, 0.6, "native")
    s = sim_.rollout(nh.walk_vector(jnp.asarray(nh.table2(0))[None], 0.0))
    feet = np.asarray(s.measures[nh.fitness.FEET_MEASURE][0])
    assert feet.shape == (s.torso_xyz.shape[1], 2)
    m, d = khr1.model, mujoco.MjData(khr1.model)
    mujoco.mj_resetDataKeyframe(m, d, 0)
    mujoco.mj_forward(m, d)
    mid = 0.5 * (d.site("l_sole").xpos + d.site("r_sole").xpos)[:2]
    np.testing.assert_allclose(feet[0], mid, atol=2e-3)


# --- experiment ---------------------------------------------------------------------------------

def test_experiment_is_the_paper_setup():
    exp = mg.experiments.get("niehaus2007")
    opt, p = exp.optimizer, exp.optimizer.default_params
    assert (opt.swarm_size, opt.topology, exp.iterations) == (12, "full", 25)
    assert float(p.inertia_w[0]) == pytest.approx(1 / (2 * np.log(2)), rel=1e-6)  # SPSO-2006, sec. V
    assert float(p.c1) == float(p.c2) == pytest.approx(0.5 + np.log(2), rel=1e-6)
    assert exp.simulator.duration == 20.0 and exp.problem.space.dim == 14
    assert mg.experiments.get("niehaus2007", direction=-135.0, topology="k_random", swarm_size=20).optimizer.topology == "k_random"


@pytest.mark.parametrize("overrides,field", [
    (dict(direction=45.0), "direction"), (dict(topology="ring"), "topology"), (dict(swarm_size=1), "swarm_size"),
    (dict(duration=0.0), "duration"), (dict(noise_deg=-1.0), "noise_deg"), (dict(max_step_mm=500.0), "max_step_mm"),
    (dict(margin_mm=100.0), "margin_mm"),
])
def test_config_errors_name_the_field(overrides, field):
    with pytest.raises(mg.ConfigError, match=field):
        mg.experiments.get("niehaus2007", **overrides)


@pytest.mark.slow
def test_table2_forward_walks_over_a_metre_in_the_acceleration_walk():
    """The paper's best forward set (Table II, 150 cm on the real robot) in our simulation, 20 s, native MuJoCo."""
    exp = mg.experiments.get("niehaus2007", backend="native")
    rep = exp.report(nh.table2(0))
    assert rep["fitness_cm"] > 100.0 and abs(rep["left_cm"]) < 40.0, rep


def test_sideways_margin_ends_under_the_step_at_which_the_soles_meet():
    """sec. VI-B: the margin brings the step "to end up at the theoretical maximum step size within the time limit";
    sideways that is where the soles meet (2 y + 10 mm - 65 mm at d = 0; 44.8 mm for the Table II 90 deg set)."""
    p = nh.gait.NIEHAUS2007_TABLE2[90]
    limit = float(gait.sole_meeting_step_mm(p["stepOriginY"], p["doubleSupport"]))
    assert limit == pytest.approx(2 * 49.88 + 10.0 - 65.0, abs=1e-3)
    assert float(gait.sole_meeting_step_mm(49.88, 0.2)) == pytest.approx(limit / 1.4, rel=1e-5)
    last = float(gait.niehaus2007_acceleration_step(19.99, p["stepDuration"] * 1e-3, nh.MARGIN_MM[90.0]))
    assert 0.8 * limit <= last <= limit  # 8 levels of 5 mm: 40 mm


@pytest.mark.slow
def test_table2_sets_walk_their_ways_noise_free():
    """Issue 40's world check: the paper's Table II sets, noise-free, native MuJoCo, one batch: the forward set
    >= 0.8 x 140 cm and the 90 deg set >= 0.5 x 89 cm (Table III means); 123.8 and 50.3 cm when written."""
    sim_ = nh.walk_simulator(robots.load("kondo_khr1"), 20.0, "native")
    walks = jnp.concatenate([nh.walk_vector(nh.table2(0)[None], 0.0), nh.walk_vector(nh.table2(90)[None], 90.0)])
    f = np.asarray(nh.walk_fitness(sim_, sim_.rollout(walks), walks))
    assert f[0] >= 0.8 * 140.1 and f[1] >= 0.5 * 89.1, f


# --- omni-directional walking -------------------------------------------------------------------

def test_omniwalk_main_directions_return_their_sets_and_interpolate():
    rng = np.random.default_rng(2)
    sets = {d: rng.uniform(nh.space().full_lower, nh.space().full_upper).astype(np.float32) for d in nh.DIRECTIONS}
    omni = gait.OmniWalk(sets)
    for d in nh.DIRECTIONS:
        np.testing.assert_allclose(omni.params_at(d), sets[d], rtol=1e-6)
    np.testing.assert_allclose(omni.params_at(45.0), sets[-45.0], rtol=1e-6)  # mirrored
    np.testing.assert_allclose(omni.params_at(-90.0), sets[90.0], rtol=1e-6)
    np.testing.assert_allclose(omni.params_at(135.0), sets[-135.0], rtol=1e-6)
    np.testing.assert_allclose(omni.params(jnp.array([1.0, 1.0 * np.tan(np.deg2rad(22.5)), 0.0])),
                               0.5 * (sets[0.0] + sets[-45.0]), rtol=1e-5)
    np.testing.assert_allclose(omni.params(jnp.array([0.0, 0.0, 0.3])), sets[0.0], rtol=1e-6)  # turn in place
    with pytest.raises(ValueError, match="-135"):
        gait.OmniWalk({d: v for d, v in sets.items() if d != -135.0})


def test_omni_controller_walks_each_segment_with_its_set(khr1):
    rng = np.random.default_rng(3)
    sets = {d: rng.uniform(nh.space().full_lower, nh.space().full_upper).astype(np.float32) for d in nh.DIRECTIONS}
    omni = gait.OmniWalk(sets)
    cmds = np.array([[30.0, 0, 0], [0, 20.0, 0]], np.float32)
    ctrl, dur = nh.omni_controller(khr1, omni, cmds, cycles=2)
    t0, t1 = 2 * sets[0.0][0] / 1000, 2 * sets[90.0][0] / 1000
    assert dur == pytest.approx(t0 + t1, rel=1e-6)
    geom = nh.geometry(khr1)
    t = 0.5 * t0 + 0.3  # inside segment 0, after the start ramp
    expect = gait.niehaus2007_walk(jnp.asarray(sets[0.0]), t, jnp.asarray(cmds[0]), geom)
    np.testing.assert_allclose(ctrl(jnp.zeros(22), t), expect, atol=1e-5)
    tau = 0.6 * t1  # segment 1, its own time
    expect = gait.niehaus2007_walk(jnp.asarray(sets[90.0]), tau, jnp.asarray(cmds[1]), geom)
    np.testing.assert_allclose(ctrl(jnp.zeros(22), t0 + tau), expect, atol=1e-4)
