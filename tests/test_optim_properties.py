"""Property tests (hypothesis) for every composition of the contract registry (every family, every
wrapper over every family, nested wrappers, evosax strategies): over random boxes, landscapes and
keys, every proposal lies inside the box, the optimizer's own best never decreases, and the same key
gives the same proposals while another key gives others.

The box and the landscape are data, not shapes: ``init`` takes the ParamSpace and ``reset(...,
box=Bounds)`` moves the optimizer into the drawn box, so each composition compiles once (the very
function tests/test_optim_contract.py uses) and hypothesis varies the numbers. Nothing is skipped:
a composition that fails to trace fails its test."""

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import jax

from optim_cases import COMPOSITIONS, DIM, tiered, trajectory

#: (anchor, widths, offsets, where, seed): coordinate d spans [anchor - offset_d width_d, + width_d], so
#: every box contains the anchor and a tied group (freeze-and-release) has a non-empty intersection
boxes = st.tuples(
    st.floats(-100, 100),
    st.lists(st.floats(0.01, 200), min_size=DIM, max_size=DIM),
    st.lists(st.floats(0.05, 0.95), min_size=DIM, max_size=DIM),
    st.lists(st.floats(0, 1), min_size=DIM, max_size=DIM),
    st.integers(0, 2**31 - 1),
)


@pytest.mark.parametrize("name", tiered(sorted(COMPOSITIONS)))
@settings(max_examples=6, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(box=boxes)
def test_proposals_stay_in_the_box_and_the_best_never_decreases(name, box):
    anchor, width, offset, where, seed = box
    run = trajectory(name)
    w = np.asarray(width, np.float32)
    lo = np.float32(anchor) - np.asarray(offset, np.float32) * w
    centre = lo + np.asarray(where, np.float32) * w

    def go(key):
        t = run(key, lo, w, centre, 0.01, 0.0)  # a noisy landscape
        return np.asarray(t.x), np.asarray(t.best_f)

    key = jax.random.PRNGKey(seed)
    xs, best = go(key)
    tol = 1e-5 * (1 + np.abs(lo) + w)
    assert (xs >= lo - tol).all() and (xs <= lo + w + tol).all(), "a proposal left the box"
    assert np.isfinite(xs).all()
    assert (np.diff(best) >= 0).all(), f"own best decreased: {best}"
    xs2, _ = go(key)
    np.testing.assert_array_equal(xs, xs2)
    xs3, _ = go(jax.random.PRNGKey(seed ^ 0x5A5A5))
    assert not np.array_equal(xs, xs3)
