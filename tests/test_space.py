import jax
import jax.numpy as jnp
import numpy as np
import pytest

import mjxgait as mg


def test_validation_names_the_parameter():
    with pytest.raises(ValueError, match="'b'.*lower < upper"):
        mg.ParamSpace(["a", "b"], [0, 2], [1, 1])
    with pytest.raises(ValueError, match="'a' appears twice"):
        mg.ParamSpace(["a", "a"], [0, 0], [1, 1])
    with pytest.raises(ValueError, match="'c'.*non-finite"):
        mg.ParamSpace(["a", "c"], [0, 0], [1, np.inf])
    with pytest.raises(ValueError, match="3 entries but there are 2"):
        mg.ParamSpace(["a", "b"], [0, 0, 0], [1, 1])
    with pytest.raises(ValueError, match="'a'.*init_lower"):
        mg.ParamSpace(["a"], [0], [1], init_lower=[-1], init_upper=[0.5])
    with pytest.raises(ValueError, match="constant 'z'"):
        mg.ParamSpace(["a"], [0], [1], constants={"z": 1.0})


def test_clip_sample_and_dict():
    s = mg.ParamSpace(["a", "b"], [0, -1], [1, 1], init_lower=[0.2, 0.0], init_upper=[0.4, 0.5])
    assert s.dim == 2
    np.testing.assert_allclose(s.clip(jnp.array([[2.0, -3.0]])), [[1.0, -1.0]])
    x = s.sample(jax.random.PRNGKey(0), 4000)
    assert x.shape == (4000, 2)
    assert float(x[:, 0].min()) >= 0.2 and float(x[:, 0].max()) <= 0.4
    assert abs(float(x[:, 1].mean()) - 0.25) < 0.01  # uniform in the init range, not the bounds
    assert s.to_dict(jnp.array([0.5, 0.25])) == {"a": 0.5, "b": 0.25}


def test_constants_ties_and_integers():
    s = mg.ParamSpace(
        ["ts", "tw", "tk", "gain"], [-5, -5, -4, 0], [2, 2, 2, 10],
        constants={"gain": 3.0}, tied=[("ts", "tw", "tk")], integer=["ts", "tw", "tk"],
    )
    assert s.dim == 1 and s.search_names == ("ts=tw=tk",)
    np.testing.assert_allclose(s.lower, [-4]) and np.testing.assert_allclose(s.upper, [2])
    full = s.expand(jnp.array([[-1.4], [1.6]]))
    np.testing.assert_allclose(full, [[-1, -1, -1, 3], [2, 2, 2, 3]])
    assert s.to_dict(jnp.array([-2.2])) == {"ts": -2.0, "tw": -2.0, "tk": -2.0, "gain": 3.0}
    np.testing.assert_allclose(s.reduce(jnp.array([-2.0, -2.0, -2.0, 3.0])), [-2.0])
    released = s.with_tied([("tw", "tk")])
    assert released.dim == 2 and released.search_names == ("ts", "tw=tk")
    np.testing.assert_allclose(released.expand(jnp.array([-3.0, 1.0])), [-3, 1, 1, 3])
