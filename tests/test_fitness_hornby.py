"""hornby2005 straightness (eq. 4-5, Table V) and score (eq. 2-3)."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import mjxgait as mg

TABLE_V = [
    (90.0, 80.0, 0.0),
    (90.0, 45.0, 0.5),
    (90.0, 10.0, 1.0),
    (45.0, 80.0, 0.5),
    (45.0, 45.0, 0.75),
    (45.0, 10.0, 1.0),
    (0.0, 80.0, 1.0),
    (0.0, 45.0, 1.0),
    (0.0, 10.0, 1.0),
]


@pytest.mark.parametrize("theta, d, s", TABLE_V)
@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_table_v(theta, d, s, sign):
    assert float(mg.papers.hornby2005.fitness.hornby_straightness(sign * theta, d)) == pytest.approx(s, abs=1e-6)


def test_table_v_vectorised_under_jit():
    th, d, s = (jnp.array(c) for c in zip(*TABLE_V))
    np.testing.assert_allclose(jax.jit(mg.papers.hornby2005.fitness.hornby_straightness)(th, d), s, atol=1e-6)


def test_beyond_90_is_zero_and_distance_clipped():
    assert float(mg.papers.hornby2005.fitness.hornby_straightness(90.5, 10.0)) == 0.0
    assert float(mg.papers.hornby2005.fitness.hornby_straightness(-120.0, 45.0)) == 0.0
    # PSD range [10, 80]: closer / farther readings are clipped.
    assert float(mg.papers.hornby2005.fitness.hornby_straightness(45.0, 2.0)) == pytest.approx(1.0)
    assert float(mg.papers.hornby2005.fitness.hornby_straightness(45.0, 200.0)) == pytest.approx(0.5)
    # monotone: straighter and closer is better
    assert float(mg.papers.hornby2005.fitness.hornby_straightness(30.0, 40.0)) > float(
        mg.papers.hornby2005.fitness.hornby_straightness(60.0, 40.0))


def test_score():
    # 70 cm in 7 s = 10 cm/s, straightness 0.75 at (45 deg, 45 cm... d_stop = 45)
    assert float(mg.papers.hornby2005.fitness.hornby_score(115.0, 45.0, 7.0, 45.0)) == pytest.approx(10.0 * 0.75)
    assert float(mg.papers.hornby2005.fitness.hornby_score(80.0, 45.0, 7.0, 0.0)) == pytest.approx(5.0)
    assert float(mg.papers.hornby2005.fitness.hornby_score(80.0, 45.0, 7.0, 0.0, fallen=True)) == 0.0
    assert float(mg.papers.hornby2005.fitness.hornby_score(80.0, 45.0, 7.0, 0.0, target_lost=True)) == 0.0
    assert float(mg.papers.hornby2005.fitness.hornby_score(80.0, 45.0, 7.0, 100.0)) == 0.0
    f = jax.jit(jax.vmap(mg.papers.hornby2005.fitness.hornby_score))
    out = f(jnp.array([80.0, 80.0]), jnp.array([45.0, 45.0]), jnp.array([7.0, 7.0]),
            jnp.array([0.0, 0.0]), jnp.array([False, True]), jnp.array([False, False]))
    np.testing.assert_allclose(out, [5.0, 0.0], atol=1e-6)
