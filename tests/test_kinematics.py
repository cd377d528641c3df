"""rong2009 eq. 5/6 leg kinematics."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from mjxgait import kinematics as K

L1, L2 = 0.0695, 0.0765  # ERS-7 hind leg (m)


def _random_reachable_points(key, n, l1=L1, l2=L2):
    """FK of random angles in the t3 > 0 branch: reachable by construction."""
    lo = jnp.array([-2.5, -1.3, 0.05])
    hi = jnp.array([2.5, 1.3, 2.9])
    theta = jax.random.uniform(key, (n, 3), minval=lo, maxval=hi)
    return theta, K.leg_fk(theta, l1, l2)


def test_fk_zero_is_straight_down():
    np.testing.assert_allclose(K.leg_fk(jnp.zeros(3), L1, L2), [0.0, 0.0, -(L1 + L2)],
                               atol=1e-7)


def test_fk_matches_rotation_composition():
    # p = R_pitch(t1) R_roll(t2) (u + R_pitch(t3) w), zero angles = straight down.
    def rp(a):  # pitch: (0, 0, -1) -> (sin a, 0, -cos a)
        c, s = np.cos(a), np.sin(a)
        return np.array([[c, 0, -s], [0, 1, 0], [s, 0, c]])

    def rr(a):  # roll: (0, 0, -1) -> (0, sin a, -cos a)
        c, s = np.cos(a), np.sin(a)
        return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])

    rng = np.random.default_rng(0)
    for _ in range(20):
        t = rng.uniform(-2, 2, 3)
        ref = rp(t[0]) @ rr(t[1]) @ (np.array([0, 0, -L1]) + rp(t[2]) @ np.array([0, 0, -L2]))
        np.testing.assert_allclose(K.leg_fk(jnp.array(t, jnp.float32), L1, L2), ref,
                                   atol=1e-6)


def test_fk_ik_round_trip_jit_and_vmap():
    theta, p = _random_reachable_points(jax.random.PRNGKey(0), 1000)
    th_jit, ok = jax.jit(K.leg_ik)(p, L1, L2)
    th_vmap, ok_v = jax.jit(jax.vmap(K.leg_ik, in_axes=(0, None, None)))(p, L1, L2)
    assert bool(ok.all()) and bool(ok_v.all())
    for th in (th_jit, th_vmap):
        np.testing.assert_allclose(K.leg_fk(th, L1, L2), p, atol=2e-6)  # 2 µm of 146 mm
        assert bool((th[:, 2] >= 0).all())
    # Same branch as the generating angles: t3 matches and (t1, t2) too (t2 in the asin range).
    np.testing.assert_allclose(th_jit, theta, atol=2e-3)


def test_ik_per_leg_lengths_broadcast():
    l1 = jnp.array([0.0695] * 4)
    l2 = jnp.array([0.0715, 0.0715, 0.0765, 0.0765])
    theta = jnp.array([[0.2, 0.1, 0.8]] * 4)
    p = jax.jit(K.leg_fk)(theta, l1, l2)
    assert not np.allclose(p[0], p[2])  # different lower limbs
    th, ok = jax.jit(K.leg_ik)(p, l1, l2)
    np.testing.assert_allclose(th, theta, atol=1e-4)
    assert bool(ok.all())


def test_ik_knee_branch_is_positive():
    # Straight-down point 100 mm below: knee bends forward-positive, paw stays below.
    th, ok = K.leg_ik(jnp.array([0.0, 0.0, -0.10]), L1, L2)
    assert bool(ok) and float(th[2]) > 0.5
    # The paper's other branch (negative knee) also reaches the point but is not chosen.
    mirrored = jnp.array([th[0], th[1], -th[2]])
    assert not np.allclose(K.leg_fk(mirrored, L1, L2), [0, 0, -0.10], atol=1e-4)


@pytest.mark.parametrize(
    "p",
    [
        [0.0, 0.0, 0.0],
        [0.0, 0.0, -1.0],
        [0.3, 0.2, -0.1],
        [0.001, 0.0, -0.002],  # inside the inner shell |l1 - l2| = 7 mm
        [0.0, 0.2, 0.0],  # straight sideways, far
    ],
)
def test_ik_projects_unreachable(p):
    p = jnp.array(p, jnp.float32)
    th, ok = jax.jit(K.leg_ik)(p, L1, L2)
    assert bool(jnp.isfinite(th).all())
    assert not bool(ok)
    q = K.leg_fk(th, L1, L2)
    r = float(jnp.linalg.norm(q))
    # Result on the workspace boundary (outer or inner shell).
    assert min(abs(r - (L1 + L2)), abs(r - abs(L1 - L2))) < 1e-4
    if float(jnp.linalg.norm(p)) > L1 + L2:
        # Outer projection keeps the direction of p when it is reachable sideways.
        if abs(float(p[1])) < 0.5 * float(jnp.linalg.norm(p)):
            np.testing.assert_allclose(q / r, p / jnp.linalg.norm(p), atol=1e-3)


def test_ik_sideways_unreachable_is_flagged_and_finite():
    # |p| = 60 mm lies inside the radial shell, but straight outward needs |y| <= l1 + l2 cos t3
    # = 18.5 mm at that radius: only the asin clip applies.
    p = jnp.array([0.0, 0.06, 0.0])
    th, ok = K.leg_ik(p, L1, L2)
    assert bool(jnp.isfinite(th).all()) and not bool(ok)
    np.testing.assert_allclose(abs(float(th[1])), np.pi / 2, atol=1e-3)  # abducted fully
    q = K.leg_fk(th, L1, L2)
    np.testing.assert_allclose(float(jnp.linalg.norm(q)), 0.06, atol=1e-6)  # radius kept
    # A strongly abducted but reachable point is not flagged.
    p = K.leg_fk(jnp.array([0.3, 1.4, 0.9]), L1, L2)
    th, ok = K.leg_ik(p, L1, L2)
    assert bool(ok)
    np.testing.assert_allclose(K.leg_fk(th, L1, L2), p, atol=2e-6)


def test_ik_gradient_finite():
    p = jnp.array([0.02, 0.01, -0.10])
    grad = jax.jit(jax.jacobian(lambda q: K.leg_ik(q, L1, L2)[0]))
    g = grad(p)
    assert bool(jnp.isfinite(g).all()) and float(jnp.abs(g).max()) > 0
    # The Jacobian inverts the FK Jacobian at a reachable point.
    th = K.leg_ik(p, L1, L2)[0]
    j_fk = jax.jacobian(lambda t: K.leg_fk(t, L1, L2))(th)
    np.testing.assert_allclose(g @ j_fk, np.eye(3), atol=1e-3)
    # Also at the degenerate origin and far away (projected): finite, never NaN.
    for q in (jnp.zeros(3), jnp.array([1.0, 0.0, -1.0])):
        assert bool(jnp.isfinite(grad(q)).all())


def test_body_leg_frame_signs():
    p = jnp.array([[0.01, 0.02, -0.1]] * 4)
    pc = K.quadruped_body_to_leg_frames(p)
    np.testing.assert_allclose(pc[:, 0], [0.01, 0.01, -0.01, -0.01])  # hind x mirrored
    np.testing.assert_allclose(pc[:, 1], [-0.02, 0.02, -0.02, 0.02])  # right y mirrored
    np.testing.assert_allclose(pc[:, 2], -0.1)
    np.testing.assert_allclose(K.quadruped_leg_to_body_frames(pc), p)
    np.testing.assert_allclose(K.leg_to_body_frame(K.body_to_leg_frame(p[0], -1, -1), -1, -1),
                               p[0])


def test_quadruped_joint_targets_layout():
    l1 = jnp.full(4, L1)
    l2 = jnp.array([0.0715, 0.0715, 0.0765, 0.0765])
    theta = jnp.array([[0.1, 0.2, 0.3], [0.4, 0.5, 0.6], [-0.1, 0.05, 1.0], [0.3, -0.1, 0.7]])
    paw = K.leg_fk(theta, l1, l2)
    paw = paw.at[3].set(jnp.array([0.5, 0.0, -0.5]))  # lh unreachable
    targets, ok = jax.jit(K.quadruped_joint_targets)(paw, l1, l2)
    assert targets.shape == (12,)
    np.testing.assert_allclose(targets[:9], theta[:3].reshape(-1), atol=1e-4)
    np.testing.assert_array_equal(ok, [True, True, True, False])


def test_ik_both_branches_computed_branch0_returned():
    """eq. 6 has two solutions (the paper's +-): both are built and reach the target, they are
    different (knee -t3), and leg_ik returns branch 0 (t3 >= 0), never branch 1."""
    theta, p = _random_reachable_points(jax.random.PRNGKey(3), 256)
    both, ok = jax.jit(K.leg_ik_branches)(p, L1, L2)
    assert both.shape == (256, 2, 3) and bool(ok.all())
    for b in range(2):
        np.testing.assert_allclose(K.leg_fk(both[:, b], L1, L2), p, atol=2e-6)
    np.testing.assert_allclose(both[:, 1, 2], -both[:, 0, 2], atol=1e-6)  # mirrored knee
    assert bool((both[:, 0, 2] > 0.04).all()) and bool((both[:, 1, 2] < -0.04).all())
    assert float(jnp.abs(both[:, 0, 0] - both[:, 1, 0]).min()) > 1e-3  # rotator swings the other way
    th, ok1 = jax.jit(K.leg_ik)(p, L1, L2)
    np.testing.assert_allclose(th, both[:, 0], atol=1e-4)
    assert float(jnp.abs(th - both[:, 1]).max(axis=-1).min()) > 0.08  # not branch 1 anywhere
    assert bool(ok1.all())


def test_folded_leg_conditioning_bounds_the_abductor_and_keeps_the_direction():
    """``max_abduction``: a folded leg's paw path passing near the hip (the OPEN-R's 74/74 mm leg,
    the Table I pace's swing apex, 48-65 mm from the hip, 13-17 mm outward) no longer drives the
    abductor to the asin clip at 90 deg; the conditioned target lies on the same ray from the hip,
    no closer; the abductor steps along the path stay small where the plain IK jumps; and targets
    away from the fold are solved exactly as without it."""
    l = 0.074
    cap = np.deg2rad(60.0)
    s = np.linspace(0.0, 1.0, 41)[:, None]
    a, apex, b = np.array([-0.030, 0.0134, -0.056]), np.array([0.005, 0.0156, -0.0451]), np.array([0.025, 0.0167, -0.041])
    path = np.concatenate([(1 - s) * a + s * apex, (1 - s[1:]) * apex + s[1:] * b])  # through the fold
    th_plain, _ = K.leg_ik(jnp.asarray(path, jnp.float32), l, l)
    th, ok = K.leg_ik(jnp.asarray(path, jnp.float32), l, l, max_abduction=cap)
    th, th_plain = np.asarray(th), np.asarray(th_plain)
    assert np.rad2deg(th_plain[:, 1]).max() > 89.0  # the plain IK saturates
    assert np.abs(th[:, 1]).max() <= cap + 1e-5 and bool(np.all(ok))
    assert np.abs(np.diff(th[:, 1])).max() < 0.5 * np.abs(np.diff(th_plain[:, 1])).max()
    paw = np.asarray(K.leg_fk(jnp.asarray(th), l, l))
    r, r_paw = np.linalg.norm(path, axis=1), np.linalg.norm(paw, axis=1)
    assert np.all(r_paw >= r - 1e-6)
    np.testing.assert_allclose(paw / r_paw[:, None], path / r[:, None], atol=1e-4)
    stance = jnp.asarray([[0.02, 0.01, -0.12], [-0.03, 0.02, -0.10], [0.0, -0.01, -0.13]], jnp.float32)
    np.testing.assert_allclose(np.asarray(K.leg_ik(stance, l, l, max_abduction=cap)[0]), np.asarray(K.leg_ik(stance, l, l)[0]))
