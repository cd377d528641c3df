"""niehaus2007's agreement of backends and batch compositions over small perturbations (issue 40, item 5):
mjxgait.papers.niehaus2007.agreement on hand-made scores, and one short walk of the whole check (slow)."""

import numpy as np
import pytest

from mjxgait.papers.niehaus2007 import DIRECTIONS, agreement, space

N = 11  # the best and 10 perturbed copies


def _scores() -> dict:
    """0 deg: the backends agree within 0.5 cm; 90 deg: MJX 75 cm short, the batch moves MJX by 5 cm at most;
    -45 deg: MJX 20 cm long, but walking alone or in the batch alone moves MJX by 30 cm."""
    base = np.linspace(80.0, 120.0, N)
    wobble = np.tile([1.0, -1.0], N)[:N]
    native = {0.0: base, 90.0: base, -45.0: base}
    mjx_batch = {0.0: base + 0.5, 90.0: base - 75.0, -45.0: base + 20.0}
    mjx_alone = {0.0: base + 0.5, 90.0: base - 75.0 + 5.0 * wobble, -45.0: base + 20.0 + 30.0 * wobble}
    return {"scores": {"native": {"alone": native, "batch": dict(native)},
                       "mjx": {"alone": mjx_alone, "batch": mjx_batch}}}


def test_agreement_summary_names_the_different_worlds():
    s = agreement.agreement_summary(_scores())
    assert agreement.different_worlds(s) == [90.0]
    assert s[90.0]["backend"]["median"] == pytest.approx(-75.0, abs=2.5)
    assert s[90.0]["backend_batch"]["median"] == pytest.approx(-75.0) and s[90.0]["backend"]["n"] == 2 * N
    assert s[0.0]["backend"]["median"] == pytest.approx(0.5)  # under the 2 cm tolerance: agreement
    assert s[-45.0]["within_mjx"]["q3"] == pytest.approx(30.0) and s[-45.0]["within_native"]["median"] == 0.0
    assert s[-45.0]["scores_native"]["q1"] == pytest.approx(90.0) and s[-45.0]["scores_native"]["q3"] == pytest.approx(110.0)
    assert not s[-45.0]["different_world"]  # 20 cm, inside what the batch alone moves MJX
    table = agreement.agreement_markdown(s).splitlines()
    assert len(table) == 2 + 3 and "| 90° |" in table[3] and table[3].endswith("**yes** |") and table[2].endswith("no |")


def test_different_world_rule():
    assert agreement.different_world([-75.0, -70.0, -80.0], [5.0, -5.0, 0.0])
    assert not agreement.different_world([1.5, -1.5, 1.0], [0.0, 0.0])  # within the tolerance
    assert agreement.different_world([1.5, -1.5, 1.0], [0.0, 0.0], tol=0.5)
    assert not agreement.different_world([20.0, 25.0], [30.0, -30.0, 30.0, -30.0])
    assert not agreement.different_world([np.nan], [1.0])  # nothing walked: no claim of a different world


def _runs(directions=(0.0, 90.0)) -> dict:
    rng = np.random.default_rng(0)
    sp = space()
    r = {"directions": np.array(directions), "margins": np.array([20.0, 5.0])[:len(directions)],
         "duration": np.float64(1.0)}
    for d in directions:
        r[f"dir{d:g}_best_x"] = rng.uniform(sp.full_lower, sp.full_upper, (2, 22)).astype(np.float32)
        r[f"dir{d:g}_best_f"] = np.array([1.0, 2.0])
    return r


def test_agreement_sets_are_the_best_and_its_perturbations():
    import jax
    r = _runs()
    sets = agreement.agreement_sets(r, jax.random.PRNGKey(0), perturbations=3)
    assert list(sets) == [0.0, 90.0] and sets[0.0].shape == (4, 24)
    np.testing.assert_array_equal(sets[90.0][0, :22], r["dir90_best_x"][1])  # the reported best first
    assert np.all(sets[90.0][:, 22] == 90.0) and np.all(sets[90.0][:, 23] == 5.0)  # the runs' margin
    rel = (sets[0.0][1:, :22] - sets[0.0][0, :22]) / np.maximum(space().full_upper - space().full_lower, 1e-9)
    assert 0.0 < np.abs(rel).max() < 0.05  # 1 % of each range (clipped at the bounds)
    assert set(DIRECTIONS) >= set(sets)


@pytest.mark.slow
def test_agreement_walks_both_backends_and_compositions():
    """1 s walks, 2 perturbations, two directions (2-5 min on a 2-core CPU: two MJX compilations of 35-50 s each)."""
    res = agreement.agreement(_runs(), perturbations=2, duration=1.0, log=lambda m: None)
    s = res["scores"]
    assert set(s) == {"native", "mjx"} and set(s["mjx"]) == {"alone", "batch"} and s["mjx"]["alone"][0.0].shape == (3,)
    # a native walk ignores its batch (the score's float32 reduction may round differently per batch shape)
    np.testing.assert_allclose(s["native"]["alone"][90.0], s["native"]["batch"][90.0], rtol=1e-6)
    np.testing.assert_allclose(s["mjx"]["batch"][0.0], s["native"]["batch"][0.0], atol=2.0)  # 1 s: both barely move
    summary = agreement.agreement_summary(res)
    assert set(summary) == {0.0, 90.0} and summary[0.0]["backend"]["n"] == 6
    assert all(w["alone"] > 0 and w["batch"] > 0 for w in res["walls"].values())
