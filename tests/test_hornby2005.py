"""hornby2005: the locomotion modules (Tables I/II, eq. 1), the §II-C trial, the experiments, and
the paper's best ERS-110 gait walking in simulation at the paper's speed (0.5-2x)."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import mjxgait as mg
from mjxgait import kinematics
from mjxgait.papers.hornby2005 import gait as g
from mjxgait.papers import hornby2005 as H
from mjxgait.sim.simulator import Summary

OPENR = g.hornby_body(mg.robots.load("sony_openr"))
ERS110 = g.hornby_body(mg.robots.load("sony_ers110"))
NO = list(g.HORNBY_OPENR_NAMES)
NE = list(g.HORNBY_ERS110_NAMES)


def _calm(names, base, **kw):
    """A parameter vector with every body oscillation and the pitch at 0."""
    p = np.array(base, np.float32)
    for n in ("body_pitch", "ampl_body_x", "ampl_body_y", "ampl_body_z", "ampl_yaw", "ampl_pitch", "ampl_roll",
              "body_center_z"):
        p[names.index(n)] = 0.0
    for k, v in kw.items():
        p[names.index(k)] = v
    return jnp.asarray(p)


def test_eq1_gain_dip():
    # min 100, shift 60, length 120: max outside [60, 180), min at the middle (120), eq. 1 in between
    gain = lambda ph: float(g.hornby_gain(jnp.float32(ph), 100.0, 60.0, 120.0))
    assert gain(30.0) == gain(200.0) == 255.0
    assert gain(60.0) == pytest.approx(255.0)
    assert gain(120.0) == pytest.approx(100.0)
    assert gain(90.0) == pytest.approx(100.0 + 155.0 * (1.0 - np.sin(np.pi / 4)), rel=1e-5)
    assert float(g.hornby_gain(jnp.float32(10.0), 100.0, 300.0, 120.0)) == pytest.approx(100.0 + 155.0 * (1 - np.sin(np.deg2rad(105.0))), rel=1e-5)  # wraps at 360


def test_leg_cycle_swing_fraction_and_phase():
    # swing 200 ms, mult 2: T = 0.6 s, swing 1/3 of it; phase 0-180 deg over the swing
    sw, u, ph = g.hornby_leg_cycle(jnp.float32(0.1), 0.6, 1.0 / 3.0, jnp.array([0.0, 0.5, 0.0, 0.5]))
    assert sw.tolist() == [True, False, True, False]
    np.testing.assert_allclose(np.asarray(ph), [90.0, 180.0 + 180.0 * (0.1 / 0.6 + 0.5 - 1 / 3) / (2 / 3), 90.0,
                                                180.0 + 180.0 * (0.1 / 0.6 + 0.5 - 1 / 3) / (2 / 3)], rtol=1e-5)


def test_pace_lifts_the_same_side_and_ik_reaches_the_paw_path():
    p = _calm(NO, H.BEST_OPENR_PACE, step_length=60.0, front_legs_z=10.0, rear_legs_z=10.0, swing_time=200.0,
              swing_mult=2.0, switch_time=0.0, swing_height=20.0)
    t = jnp.float32(0.1)  # T = 0.6 s, right legs mid-swing (pace: rf and rh start at 0)
    rel, period, phase = g.hornby_paw_targets({n: p[i] for i, n in enumerate(NO)} | {
        "swing_height_front": p[NO.index("swing_height")], "swing_height_rear": p[NO.index("swing_height")],
        "posture_center_x": 0.0}, t, OPENR, g.hornby_leg_phases(0.5, 0.0))
    rel = np.asarray(rel)
    depth = 0.0892 - OPENR.paw_radius
    assert float(period) == pytest.approx(0.6)
    np.testing.assert_allclose(rel[:, 2], [-depth + 0.020, -depth, -depth + 0.020, -depth], atol=1e-6)
    np.testing.assert_allclose(rel[[0, 2], 0], [0.010, -0.010], atol=1e-6)  # mid-swing: path centre
    joints, kp = g.hornby_openr(p, t, OPENR, "pace")
    fk = kinematics.leg_fk(np.asarray(joints).reshape(4, 3), OPENR.l1, OPENR.l2)
    np.testing.assert_allclose(np.asarray(fk), np.asarray(kinematics.quadruped_body_to_leg_frames(rel)), atol=1e-5)


def test_readings_default_is_the_stored_runs_and_the_conditioned_ik_caps_the_pace_abductor():
    """The readings of the module's unstated semantics (``config.reading``): the default ``"plain"``
    is the stored runs' module (the same targets as the default :class:`gait.HornbyReading`); an
    unknown name is refused; the conditioned IK keeps the Table I pace's abductors within 60 deg at
    its swing apex (t = 1.88 s), where the plain IK hits the asin clip at 90 deg; ``"-sin"`` reverses
    the lateral sway only; ``"half-stride"`` halves the stance travel."""
    assert g.HORNBY_READINGS["plain"][0] == g.HornbyReading()
    with pytest.raises(Exception, match="reading"):
        mg.experiments.get("hornby2005-openr-pace", reading="nonsense")
    with pytest.raises(ValueError, match="reading"):
        H.controller(mg.robots.load("sony_openr"), "openr-pace", True, "nonsense")
    p, t = jnp.asarray(H.BEST_OPENR_PACE), jnp.float32(1.888)
    plain = np.asarray(g.hornby_openr(p, t, OPENR, "pace")[0]).reshape(4, 3)
    ik60 = np.asarray(g.hornby_openr(p, t, OPENR, "pace", g.HORNBY_READINGS["swing-mult/sin/ik60"][0])[0]).reshape(4, 3)
    assert np.rad2deg(plain[:, 1]).max() > 89.0 and np.rad2deg(np.abs(ik60[:, 1])).max() <= 60.0 + 1e-3
    p = _calm(NO, H.BEST_OPENR_PACE, ampl_body_y=5.1)  # no rotations: the sway stays lateral
    q = {n: p[i] for i, n in enumerate(NO)} | {"swing_height_front": p[NO.index("swing_height")],
                                               "swing_height_rear": p[NO.index("swing_height")], "posture_center_x": 0.0}
    starts = g.hornby_leg_phases(0.5, 0.0)
    rel = {k: np.asarray(g.hornby_paw_targets(q, jnp.float32(0.1), OPENR, starts, g.HORNBY_READINGS[k][0])[0])
           for k in ("swing-mult/sin", "swing-mult/-sin", "half-stride/sin/ik60")}
    sway = rel["swing-mult/sin"] - rel["swing-mult/-sin"]
    assert np.abs(sway[:, 1]).min() > 1e-3 and np.abs(sway[:, [0, 2]]).max() < 1e-6
    cx = np.asarray(q["front_legs_z"]) * 1e-3  # the fore paws' path centre ahead of the shoulder
    np.testing.assert_allclose(rel["half-stride/sin/ik60"][:2, 0] - cx, 0.5 * (rel["swing-mult/sin"][:2, 0] - cx), atol=1e-6)


def test_stance_paw_moves_back_one_stride_and_the_ramp_starts_at_home():
    p = _calm(NE, H.BEST_ERS110, step_length=80.0, swing_time=500.0, swing_mult=3.0, switch_time=800.0,
              lr=0.5, fh=0.5)
    q = {n: p[i] for i, n in enumerate(NE)}
    starts = g.hornby_leg_phases(0.5, 0.5)
    x_at = lambda t: np.asarray(g.hornby_paw_targets(q, jnp.float32(t), ERS110, starts)[0])[0, 0]
    # rf: swing 0-0.5 s, stance 0.5-2.0 s: +S/2 at touchdown to -S/2 at lift-off
    assert x_at(0.5) - x_at(2.0 - 1e-4) == pytest.approx(0.080, abs=1e-4)
    np.testing.assert_allclose(np.asarray(g.hornby_ers110(p, jnp.float32(0.0), ERS110)), ERS110.home, atol=1e-7)
    # trot: rf and lh swing together, lf and rh half a period later
    sw, _, _ = g.hornby_leg_cycle(jnp.float32(0.25), 2.0, 0.25, starts)
    assert sw.tolist() == [True, False, False, True]


@pytest.mark.slow
def test_openr_controller_commands_eq1_gains():
    exp = mg.experiments.get("hornby2005-openr-trot", duration=0.8, switch_s=0.0)
    cmd = exp.simulator.commands(jnp.asarray(H.BEST_OPENR_TROT)[None])
    kp = np.asarray(cmd.gain[0])  # (steps, 12)
    assert kp.shape == (100, 12)
    np.testing.assert_allclose(kp[0], OPENR.kp)  # maximum during the 0.8 s ramp (switch time 799 ms)
    # after the ramp: every joint of a leg shares its leg's eq. 1 gain, between min/255 and 1 of kp
    ratio = kp / OPENR.kp
    assert ratio.min() >= 103 / 255 - 1e-6 and np.allclose(ratio[:, 0], ratio[:, 2])
    steps = exp.simulator.steps
    assert exp.simulator.resolve_backend(20) == ("native" if jax.default_backend() == "cpu" else "mjx") and steps == 100


def _summary(xy, yaw, fallen=False, dt=0.04):
    r = len(xy)
    xyz = np.concatenate([np.asarray(xy, np.float32) / 100.0, np.full((r, 1), 0.1, np.float32)], axis=1)
    rpy = np.zeros((r, 3), np.float32)
    rpy[:, 2] = np.deg2rad(yaw)
    return Summary(torso_xyz=jnp.asarray(xyz), torso_rpy=jnp.asarray(rpy), final_xyz=jnp.asarray(xyz[-1]),
                   start_yaw=jnp.asarray(rpy[0, 2]), fallen=jnp.asarray(fallen), fall_time=jnp.asarray(7.0),
                   min_height=jnp.asarray(0.1), max_tilt=jnp.asarray(0.0), foot_contact=jnp.zeros(4),
                   unstable=jnp.asarray(False), duration=jnp.asarray(dt * (r - 1)), measures={})


EXACT = dict(psd_noise_cm=0.0, heading_noise_deg=0.0, start_heading_deg=0.0)


def test_trial_score_straight_turned_early_stop_and_fall():
    k = jax.random.PRNGKey(0)
    t = np.arange(176) * 0.04  # 7 s
    straight = _summary(np.stack([5.0 * t, 0 * t], 1), 0 * t)  # 5 cm/s straight at the strip
    assert float(mg.papers.hornby2005.fitness.hornby_trial(k, straight, d_start_cm=100.0, **EXACT)) == pytest.approx(300.0, rel=1e-4)
    # ends heading 45 deg off at d_stop = 45 cm: s = 0.75 (Table V)
    xy = np.stack([55.0 * t / 7.0, 0 * t], 1)
    turned = _summary(xy, np.where(t > 6.9, 45.0, 0.0))
    v = 55.0 / 7.0
    assert float(mg.papers.hornby2005.fitness.hornby_trial(k, turned, d_start_cm=100.0, **EXACT)) == pytest.approx(60 * v * 0.75, rel=1e-3)
    # 20 cm/s: within 20 cm of the wall after (100 - 20) / 20 = 4 s, the trial ends there
    fast = _summary(np.stack([20.0 * t, 0 * t], 1), 0 * t)
    score = float(mg.papers.hornby2005.fitness.hornby_trial(k, fast, d_start_cm=100.0, **EXACT))
    assert score == pytest.approx(60 * 20.0, rel=0.02)
    # a 1 s gait switch before the timed walk: distance and time both count from its end (30 cm / 6 s),
    # also when the stop rule ends the trial (60 cm / 3 s, not the 80 cm walked since t = 0)
    assert float(mg.papers.hornby2005.fitness.hornby_trial(k, straight, d_start_cm=100.0, start_time=1.0, **EXACT)) == \
        pytest.approx(300.0, rel=1e-4)
    assert float(mg.papers.hornby2005.fitness.hornby_trial(k, fast, d_start_cm=100.0, start_time=1.0, **EXACT)) == \
        pytest.approx(60 * 20.0, rel=0.02)
    fell = _summary(np.stack([5.0 * t, 0 * t], 1), 0 * t, fallen=True)
    assert float(mg.papers.hornby2005.fitness.hornby_trial(k, fell, d_start_cm=100.0, **EXACT)) == 0.0
    lost = _summary(np.stack([5.0 * t, 0 * t], 1), np.where(t > 6.9, 120.0, 0.0))
    assert float(mg.papers.hornby2005.fitness.hornby_trial(k, lost, d_start_cm=100.0, **EXACT)) == 0.0


@pytest.mark.slow
def test_trial_noise_is_unbiased_with_the_stated_spread():
    t = np.arange(176) * 0.04
    straight = _summary(np.stack([5.0 * t, 0 * t], 1), 0 * t)
    keys = jax.random.split(jax.random.PRNGKey(1), 2000)
    f = jax.vmap(lambda k: mg.papers.hornby2005.fitness.hornby_trial(k, straight, d_start_cm=100.0, psd_noise_cm=2.0,
                                                   heading_noise_deg=0.0, start_heading_deg=0.0))(keys)
    f = np.asarray(f)
    # v = (d0 - d1) / 7 with both readings' noise 2 / sqrt(7): sd of the score = 60 * sqrt(2) * 2 / sqrt(7) / 7
    assert f.mean() == pytest.approx(300.0, abs=0.5)
    assert f.std() == pytest.approx(60 * np.sqrt(2) * 2 / np.sqrt(7) / 7, rel=0.08)


def test_experiments_registered_and_configs_checked():
    for name in H.EXPERIMENTS:
        exp = mg.experiments.get(name)
        assert isinstance(exp.optimizer, mg.optim.SteadyStateEA) and exp.optimizer.population == 30
        assert exp.problem.space.dim == (21 if "ers110" in name else 20) and exp.simulator.duration == 8.0  # 1 s switch + 7 s walk
        assert float(exp.optimizer.default_params.viable_min) == 0.0
    assert mg.experiments.get("hornby2005-ers110-seeded").x0 is not None
    assert mg.experiments.get("hornby2005-ers110-obstructed").simulator.robot.model.ngeom > \
        mg.experiments.get("hornby2005-ers110").simulator.robot.model.ngeom  # the rods
    with pytest.raises(mg.ConfigError, match="fixes gait"):
        mg.experiments.get("hornby2005-openr-pace", gait="openr-trot")
    with pytest.raises(mg.ConfigError, match="batch"):
        mg.experiments.get("hornby2005-ers110", batch=11)
    with pytest.raises(mg.ConfigError, match="surface"):
        mg.experiments.get("hornby2005-ers110", surface="ice")
    with pytest.raises(mg.ConfigError, match="psd_noise_cm"):
        mg.experiments.get("hornby2005-ers110", psd_noise_cm=-1.0)


@pytest.fixture(scope="module")
def ers110_short():
    return mg.experiments.get("hornby2005-ers110", duration=3.0, psd_noise_cm=0.0, heading_noise_deg=0.0,
                              start_heading_deg=0.0)


@pytest.mark.slow
def test_paper_best_ers110_gait_walks_at_the_papers_speed(ers110_short):
    exp = ers110_short
    v = H.speed_cm_min(exp.simulator, H.BEST_ERS110[None], switch_s=exp.config.switch_s)[0]
    # the paper: 387 cm/min on office carpet (Table VI); the simulated robot within 0.5-2x of it
    assert 0.5 * 387 < v < 2 * 387, v
    f = float(exp.problem.evaluate(jax.random.PRNGKey(0), jnp.asarray(H.BEST_ERS110)[None])[0])
    assert 0.8 * v < f < 1.2 * v  # straight: the score is close to the forward speed


@pytest.mark.slow
def test_a_tiny_ers110_evolution_runs(ers110_short):
    exp = mg.experiments.get("hornby2005-ers110", duration=0.4, switch_s=0.2, population=6, batch=2, iterations=2,
                              trials=1)
    r = exp.run(seeds=2, key=jax.random.PRNGKey(0))
    assert np.isfinite(np.asarray(r.best_f)).all() and r.history.best.shape == (2, 2)
    assert (np.asarray(r.state.draws) >= np.minimum(np.asarray(r.state.filled), 6)).all()


@pytest.mark.slow
def test_assess_straightness_of_the_papers_ers110_gait(ers110_short):
    a = H.assess(ers110_short.config, ers110_short.simulator, jax.random.PRNGKey(0), H.BEST_ERS110[None])
    assert a["speed"][0] > 0 and not a["fallen"][0]
    # it walks nearly straight (heading change a few degrees): s close to 1 (Table V: s(0, d) = 1)
    assert abs(a["heading_deg"][0]) < 15 and 0.9 < a["straightness"][0] <= 1.0


def test_trial_variants_vary_the_walk_per_trial_and_keep_given_variants():
    """§II-C's scatter comes from the walk itself: every trial its own servo offsets (within
    +-servo_noise_deg) and floor friction (within +-friction_jitter); Table VI's variants are kept."""
    exp = mg.experiments.get("hornby2005-ers110")
    robot, cfg = exp.simulator.robot, exp.config
    m = robot.model
    fid = m.geom("floor").id
    a = H.trial_variants(jax.random.PRNGKey(0), robot, 8, cfg)
    b = H.trial_variants(jax.random.PRNGKey(1), robot, 8, cfg)
    off = np.asarray(a["ctrl_offset"])
    assert off.shape == (8, m.nu) and np.abs(off).max() <= np.deg2rad(cfg.servo_noise_deg) + 1e-7
    assert np.abs(off).max() > 0.5 * np.deg2rad(cfg.servo_noise_deg)
    assert not np.allclose(off, np.asarray(b["ctrl_offset"]))
    assert len({tuple(r) for r in off.round(6)}) == 8  # every trial (row) its own
    fr = np.asarray(a["geom_friction"])[:, fid, 0] / m.geom_friction[fid, 0]
    assert np.all(np.abs(fr - 1) <= cfg.friction_jitter + 1e-6) and fr.std() > 0.01
    others = np.delete(np.asarray(a["geom_friction"]), fid, axis=1)
    np.testing.assert_allclose(others, np.broadcast_to(np.delete(m.geom_friction, fid, 0), others.shape), rtol=1e-6)
    given = {"ctrl_offset": jnp.full((8, m.nu), 0.1), "geom_friction": jnp.full((8,) + m.geom_friction.shape, 0.5)}
    c = H.trial_variants(jax.random.PRNGKey(0), robot, 8, cfg, given)
    np.testing.assert_allclose(np.asarray(c["ctrl_offset"]), 0.1 + off, rtol=1e-6)
    np.testing.assert_allclose(np.asarray(c["geom_friction"])[:, fid, 0], 0.5 * fr, rtol=1e-5)
    quiet = mg.experiments.get("hornby2005-ers110", servo_noise_deg=0.0, friction_jitter=0.0)
    q = H.trial_variants(jax.random.PRNGKey(0), robot, 8, quiet.config)
    assert set(q) == {"ctrl_offset"} and not np.any(np.asarray(q["ctrl_offset"]))
    with pytest.raises(mg.ConfigError, match="d_start_min_cm"):
        mg.experiments.get("hornby2005-ers110", d_start_min_cm=70.0, d_start_max_cm=60.0)
    with pytest.raises(mg.ConfigError, match="d_start_max_cm"):
        mg.experiments.get("hornby2005-ers110", d_start_max_cm=120.0)  # beyond the PSD's 80 cm


@pytest.mark.slow
def test_two_trials_of_one_gait_walk_differently():
    """Two §II-C trials of the paper's Table II gait (native MuJoCo): different walks (not one walk
    measured twice); the same key repeats a trial exactly."""
    exp = mg.experiments.get("hornby2005-ers110", duration=2.0, switch_s=0.5, backend="native", psd_noise_cm=0.0,
                              heading_noise_deg=0.0, start_heading_deg=0.0)
    two = np.repeat(H.BEST_ERS110[None], 2, axis=0)
    k = jax.random.PRNGKey(3)
    s = H.trial_rollout(exp.config, exp.simulator, k, two)
    xy = np.asarray(s.final_xyz)[:, :2]
    assert np.linalg.norm(xy[0] - xy[1]) > 1e-3, xy  # > 1 mm apart after 2 s
    again = H.trial_rollout(exp.config, exp.simulator, k, two)
    np.testing.assert_array_equal(np.asarray(again.final_xyz), np.asarray(s.final_xyz))
    f = np.asarray(H.trial_scores(exp.config, exp.simulator, k, two))
    assert f[0] != f[1] and np.all(f > 0)


@pytest.mark.slow
def test_openr_without_the_gain_dip_sends_the_same_targets():
    """``gain_dip=False`` (the stored runs' deviation): the OPEN-R controller sends joint targets only,
    the same targets as with the dip; the default keeps eq. 1's gains, which native MuJoCo now runs
    too (so 'auto' takes it on a CPU either way)."""
    off = mg.experiments.get("hornby2005-openr-trot", gain_dip=False, duration=0.2, switch_s=0.0)
    on = mg.experiments.get("hornby2005-openr-trot", duration=0.2, switch_s=0.0)
    if jax.default_backend() == "cpu":
        assert off.simulator.resolve_backend(20) == on.simulator.resolve_backend(20) == "native"
    p, t = jnp.asarray(H.BEST_OPENR_TROT), jnp.float32(0.5)
    np.testing.assert_allclose(np.asarray(off.simulator.controller(p, t)), np.asarray(on.simulator.controller(p, t).ctrl))


@pytest.mark.slow
def test_gain_dip_native_and_mjx_rollouts_agree():
    """Eq. 1's gain dip sent natively (the actuator gains rewritten each 8 ms control step) walks the
    paper's trot as MJX does: the torso within 1 mm of MJX's at every control step over 2 s (measured:
    2e-7 m), while the dip itself moves it by more than 5 mm (measured: 13 mm), so a native backend
    that ignored the gains would fail."""
    robot = mg.robots.load("sony_openr")
    p = jnp.asarray(H.BEST_OPENR_TROT)[None]
    sims = {(dip, b): mg.sim.Simulator(robot, H.controller(robot, "openr-trot", dip), duration=2.0, backend=b)
            for dip, b in ((True, "native"), (True, "mjx"), (False, "native"))}
    pos = {k: s.layout.get(np.asarray(s.record(p))[0], "torso_pos") for k, s in sims.items()}
    assert np.abs(pos[True, "native"] - pos[True, "mjx"]).max() < 1e-3
    assert np.linalg.norm(pos[True, "native"] - pos[False, "native"], axis=-1).max() > 5e-3


@pytest.mark.slow
def test_no_reading_makes_the_table1_pace_walk():
    """The world check behind claim 1's "not testable" (``world.PACE_WALKS``): under every reading of §II-B the
    paper's Table I pace misses the bar (>= 510 cm/min, |heading| < 15 deg, no fall) on the OPEN-R model,
    while the paper's trot walks forward under the stored runs' reading (about 780 cm/min with the dip)."""
    from mjxgait.papers.hornby2005 import world

    rows = world.readings()
    assert len(rows) >= 10 and not any(r["passes"] for r in rows) and world.PACE_WALKS is False
    assert all(r["pace"]["fell"] or r["pace"]["speed"] < 0.0 for r in rows)  # it falls or walks backward
    plain = next(r for r in rows if r["reading"] == "swing-mult/sin")
    assert plain["trot"]["speed"] > 0.5 * world.TROT_PAPER_CM_MIN and not plain["trot"]["fell"]
