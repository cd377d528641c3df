"""rong2009 rectangular-locus trot and hornby2005 leg phases."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from mjxgait import kinematics as K
from mjxgait.papers.hornby2005 import gait as hornby2005
from mjxgait.papers.rong2009 import gait as rong2009
from mjxgait.papers.rong2009.gait import RONG2009_NAMES as NAMES
import mjxgait as mg
from reference_gait import REFERENCE_GAIT, REFERENCE_SPEED_CM_S

L1 = jnp.asarray(rong2009.AIBO_ERS7_L1)
L2 = jnp.asarray(rong2009.AIBO_ERS7_L2)


def _params(**kw):
    base = dict(
        fore_height=90.0, hind_height=110.0, fore_width=10.0, hind_width=15.0,
        fore_length=20.0, hind_length=-15.0, step_length=50.0,
        fore_step_height=20.0, hind_step_height=25.0, fore_step_width=60.0,
        hind_step_width=50.0, fore_ground_time=0.5, hind_ground_time=0.4,
        fore_lift_time=0.1, hind_lift_time=0.15, fore_lowering_time=0.2,
        hind_lowering_time=0.1,
    )
    base.update(kw)
    return jnp.array([base[n] for n in NAMES], jnp.float32)


@jax.jit
def _locus_body_jit(params, phases):
    paw_c = jax.vmap(rong2009.rong2009_paw_locus, (None, 0))(params, phases)
    return K.quadruped_leg_to_body_frames(paw_c) * 1e3


def _locus_body(params, phases):
    """(P, 4, 3) paw positions in torso axes (mm) over the given phases."""
    phases = np.asarray(phases, np.float32)
    n = len(phases)
    padded = np.zeros(2048, np.float32)  # one compiled shape for every test
    padded[:n] = phases
    return np.asarray(_locus_body_jit(params, padded))[:n]


def test_names_and_ranges():
    assert len(NAMES) == 17 and len(set(NAMES)) == 17
    assert NAMES[6] == "step_length" and NAMES[-1] == "hind_lowering_time"
    assert rong2009.RONG2009_LOWER.shape == rong2009.RONG2009_UPPER.shape == (17,)
    assert (rong2009.RONG2009_LOWER < rong2009.RONG2009_UPPER).all()
    lo, up = rong2009.RONG2009_LOWER, rong2009.RONG2009_UPPER
    fh, hh = NAMES.index("fore_height"), NAMES.index("hind_height")
    # The lean is free (the paper's premise is tested, not enforced): the height ranges overlap,
    # so both hind < fore and hind > fore are in the box.
    assert lo[hh] < up[fh] and lo[fh] < up[hh]
    # No skimming shuffle: the step height clears carpet pile.
    for n in ("fore_step_height", "hind_step_height"):
        assert lo[NAMES.index(n)] == rong2009.RONG2009_MIN_STEP_HEIGHT_MM >= 10.0


def test_period():
    assert float(rong2009.rong2009_period(_params(step_length=50.0))) == pytest.approx(0.4)


def test_diagonal_pairs_in_phase_and_half_period_apart():
    params = _params(fore_ground_time=0.5, hind_ground_time=0.5)
    phases = np.linspace(0.0, 1.0, 97, endpoint=False)
    body = _locus_body(params, phases)  # (P, 4, 3), legs rf lf rh lh
    # Same locus left and right: rf and lf identical up to the y mirror, half a period apart.
    shifted = _locus_body(params, np.mod(phases + 0.5, 1.0))
    np.testing.assert_allclose(body[:, 1, [0, 2]], shifted[:, 0, [0, 2]], atol=1e-4)
    np.testing.assert_allclose(body[:, 1, 1], -shifted[:, 0, 1], atol=1e-4)
    np.testing.assert_allclose(body[:, 3, [0, 2]], shifted[:, 2, [0, 2]], atol=1e-4)
    # Diagonal partners share the phase: with identical fore/hind locus parameters their
    # canonical positions coincide at every phase.
    same = _params(hind_height=90.0, hind_width=10.0, hind_length=20.0, hind_step_height=20.0,
                   hind_step_width=60.0, hind_ground_time=0.5, hind_lift_time=0.1,
                   hind_lowering_time=0.2)
    body = _locus_body(same, phases)
    np.testing.assert_allclose(body[:, 0, [0, 2]], body[:, 3, [0, 2]], atol=1e-4)  # rf = lh
    np.testing.assert_allclose(body[:, 1, [0, 2]], body[:, 2, [0, 2]], atol=1e-4)  # lf = rh
    assert np.abs(body[:, 0, 2] - body[:, 1, 2]).max() > 5.0  # the two pairs differ


def test_trot_diagonal_joint_targets_identical():
    # Identical fore/hind parameters and lengths: diagonal joint targets are equal at every t.
    same = _params(hind_height=90.0, hind_width=10.0, hind_length=20.0, hind_step_height=20.0,
                   hind_step_width=60.0, hind_ground_time=0.5, hind_lift_time=0.1,
                   hind_lowering_time=0.2)
    # Compare in torso axes (canonical hind x is mirrored, so canonical angles differ).
    l = jnp.full(4, 0.0695)
    ts = jnp.linspace(0.0, 1.2, 61)
    trot = jax.jit(jax.vmap(rong2009.rong2009_trot, (None, 0, None, None)))
    q = trot(same, ts, l, l).reshape(-1, 4, 3)
    paw_c = jax.jit(K.leg_fk)(q, l, l)
    body = np.asarray(K.quadruped_leg_to_body_frames(paw_c))
    np.testing.assert_allclose(body[:, 0, [0, 2]], body[:, 3, [0, 2]], atol=2e-6)
    np.testing.assert_allclose(body[:, 1, [0, 2]], body[:, 2, [0, 2]], atol=2e-6)
    np.testing.assert_allclose(body[:, 0, 1], -body[:, 3, 1], atol=2e-6)


def test_ground_phase_flat_and_backward_over_stride():
    params = _params()
    g_f, g_h = 0.5, 0.4
    for leg, g, h, length, stride in (
        (0, g_f, 90.0, 20.0, 60.0),  # rf: fore, offset 0
        (3, g_h, 110.0, -15.0, 50.0),  # lh: hind, offset 0
    ):
        phases = np.linspace(0.0, g, 41)
        body = _locus_body(params, phases)[:, leg]
        np.testing.assert_allclose(body[:, 2], -h, atol=1e-3)  # z constant = -height
        x = body[:, 0]
        assert np.all(np.diff(x) < 0)  # moving backward in torso x
        np.testing.assert_allclose(np.diff(x), -stride / 40, atol=1e-3)  # constant speed
        np.testing.assert_allclose([x[0], x[-1]], [length + stride / 2, length - stride / 2],
                                   atol=1e-3)  # exactly the stride, centred on `length`
        # Off the ground (strictly inside lift/air/lowering) the paw is above -height.
        off = _locus_body(params, np.linspace(g + 0.01, 0.99, 30))[:, leg]
        assert np.all(off[:, 2] > -h + 0.1)


def test_lf_rh_ground_phase_starts_half_period_later():
    params = _params()
    body = _locus_body(params, np.linspace(0.5, 0.5 + 0.4, 21))
    np.testing.assert_allclose(body[:, 1, 2], -90.0, atol=1e-3)  # lf on the ground
    np.testing.assert_allclose(body[:, 2, 2], -110.0, atol=1e-3)  # rh on the ground


def test_rectangle_segments():
    params = _params()  # fore: g 0.5, lift 0.1, lowering 0.2, air 0.2
    b = lambda s: _locus_body(params, [s])[0, 0]  # noqa: E731  rf
    np.testing.assert_allclose(b(0.55), [20 - 30, 10 * -1, -90 + 10], atol=1e-3)  # mid lift
    np.testing.assert_allclose(b(0.7), [20.0, -10, -70], atol=1e-3)  # mid air, at the top
    np.testing.assert_allclose(b(0.9), [50.0, -10, -80], atol=1e-3)  # mid lowering


def test_periodicity_and_continuity():
    params = _params()
    T = float(rong2009.rong2009_period(params))
    ts = jnp.linspace(0.0, T, 400, endpoint=False)
    trot = jax.jit(jax.vmap(lambda t: rong2009.rong2009_trot(params, t, L1, L2)))
    np.testing.assert_allclose(trot(ts), trot(ts + T), atol=1e-4)
    np.testing.assert_allclose(trot(ts), trot(ts + 3 * T), atol=1e-4)
    # Continuous locus: no jumps larger than one step of the fastest segment.
    body = _locus_body(params, np.linspace(0, 1, 2001))
    assert np.abs(np.diff(body, axis=0)).max() < 60.0 / 0.1 / 2000 + 1e-3
    np.testing.assert_allclose(body[0], body[-1], atol=1e-3)


def test_fraction_normalisation():
    # 0.7 + 0.25 + 0.25 = 1.2 > 0.95: scaled by 0.95 / 1.2, air = 0.05.
    params = _params(fore_ground_time=0.7, fore_lift_time=0.25, fore_lowering_time=0.25)
    frac = np.asarray(rong2009.rong2009_fractions(params))
    np.testing.assert_allclose(frac[0], [0.7 * 0.95 / 1.2, 0.25 * 0.95 / 1.2,
                                         0.25 * 0.95 / 1.2, 0.05], atol=1e-6)
    np.testing.assert_allclose(frac[1], [0.4, 0.15, 0.1, 0.35], atol=1e-6)  # untouched
    np.testing.assert_allclose(frac.sum(-1), 1.0, atol=1e-6)
    # The ground phase of the locus really ends at the scaled fraction.
    g = 0.7 * 0.95 / 1.2
    body = _locus_body(params, [g - 0.01, g + 0.01])[:, 0, 2]
    assert body[0] == pytest.approx(-90.0, abs=1e-3) and body[1] > -90.0 + 0.1


def test_vmap_over_params_and_time_and_reachable():
    key = jax.random.PRNGKey(1)
    x = jax.random.uniform(key, (64, 17), minval=rong2009.RONG2009_LOWER,
                           maxval=rong2009.RONG2009_UPPER)
    ts = jnp.linspace(0.0, 1.0, 16)
    q = jax.jit(jax.vmap(jax.vmap(rong2009.rong2009_trot, (None, 0, None, None)),
                         (0, None, None, None)))(x, ts, L1, L2)
    assert q.shape == (64, 16, 12) and bool(jnp.isfinite(q).all())
    # The nominal gait is fully reachable.
    ph = np.linspace(0, 1, 64, endpoint=False)
    paws = K.quadruped_body_to_leg_frames(_locus_body(_params(), ph) * 1e-3)
    _, ok = jax.jit(K.leg_ik)(paws, L1, L2)
    assert bool(ok.all())


@pytest.mark.parametrize(
    "name, expected",
    [
        ("crawl", [0.0, 0.5, 0.75, 0.25]),
        ("trot", [0.0, 0.5, 0.5, 0.0]),
        ("pace", [0.0, 0.5, 0.0, 0.5]),
        ("skip", [0.0, 0.0, 0.5, 0.5]),
    ],
)
def test_hornby_leg_phases_table_iii(name, expected):
    lr, fh = hornby2005.HORNBY_GAIT_PATTERNS[name]
    np.testing.assert_allclose(hornby2005.hornby_leg_phases(lr, fh), expected, atol=1e-7)


def test_hornby_leg_phases_arrays_and_wrap():
    out = jax.jit(hornby2005.hornby_leg_phases)(jnp.array([0.3, 0.6]), jnp.array([0.6, 0.9]))
    np.testing.assert_allclose(out, [[0.0, 0.3, 0.6, 0.9], [0.0, 0.6, 0.9, 0.5]], atol=1e-6)
    np.testing.assert_allclose(rong2009.RONG2009_TROT_OFFSETS,
                               hornby2005.hornby_leg_phases(*hornby2005.HORNBY_GAIT_PATTERNS["trot"]))




def test_reference_gait_speed_pinned():
    """A fixed optimised trot walks 68.36 cm/s over 5 s (native MuJoCo): any change to the robot
    model, servo constants, gait generator, IK, controller or fitness that moves it shows here."""
    from mjxgait import fitness, robots, sim

    r = robots.load("aibo_ers7")
    s = sim.Simulator(r, mg.papers.rong2009.controller(r), duration=5.0, backend="native")
    summary = s.rollout(jnp.asarray([REFERENCE_GAIT], jnp.float32))
    assert not bool(summary.fallen[0])
    assert float(fitness.forward_speed(summary)[0]) == pytest.approx(REFERENCE_SPEED_CM_S, abs=0.5)
