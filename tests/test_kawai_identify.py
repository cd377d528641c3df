"""The kawai identification (issue 38): the world vector and its controller, the screening points,
the fitted targets' loss, the uncertainty worlds, the tie-correct claims and the climber's centre
on a plateau. Pure functions on hand-made arrays (no physics)."""

import jax.numpy as jnp
import numpy as np
import pytest

from mjxgait.landscape import grid_points
from mjxgait.papers.kawai import claims, gait, identify, landscapes

POINTS = grid_points(landscapes.space())


def test_throw_command_with_the_as_built_world_is_throw_timing():
    grip = 0.45
    w = gait.world_vector({})
    ts = jnp.arange(0.0, 1.2, 0.004)
    for timing in [(-5, -5, -5), (-1, -1, 1), (2, -3, 0)]:
        p = jnp.asarray(list(timing) + list(w), jnp.float32)
        for t in ts[::7]:
            a, b = gait.throw_timing(jnp.asarray(timing, jnp.float32), t, grip, 0.0293), gait.throw_command(p, t, grip)
            np.testing.assert_allclose(np.asarray(a.ctrl), np.asarray(b.ctrl), atol=1e-6)
            assert bool(a.eq_active[0]) == bool(b.eq_active[0])


def test_world_constants_move_the_ramps_and_the_release():
    grip = 0.45
    t_mid = gait.THROW_START + (gait.ELBOW_STEP - 1 + 1.5) * gait.STEP  # 1.5 steps after t_s = -1 starts
    base = np.array([-1, -1, 1] + list(gait.world_vector({})), np.float32)
    late = base.copy()
    late[3 + gait.WORLD_FIELDS.index("delay_s")] = 1.0  # the shoulder starts a step later
    s0, s1 = (float(gait.throw_command(jnp.asarray(p), t_mid, grip).ctrl[0]) for p in (base, late))
    assert s1 > s0  # it has come down less far from 200 deg
    t_rel = gait.THROW_START + gait.ELBOW_STEP * gait.STEP + 0.05
    slow = base.copy()
    slow[3] = 0.08
    assert not bool(gait.throw_command(jnp.asarray(base), t_rel, grip).eq_active[0])
    assert bool(gait.throw_command(jnp.asarray(slow), t_rel, grip).eq_active[0])  # still held at 50 ms


def test_world_vector_refuses_unknown_and_implausible_constants():
    with pytest.raises(ValueError, match="unknown"):
        gait.world_vector({"ramp_x": 3.0})
    with pytest.raises(ValueError, match="ramp_s"):
        gait.world_vector({"ramp_s": 1.0})
    with pytest.raises(ValueError, match="release_delay_s"):
        gait.world_vector({"release_delay_s": -0.01})
    assert gait.world_vector({})[gait.WORLD_FIELDS.index("ramp_k")] == gait.MOVE_STEPS


def test_screen_points_hold_the_neighbourhood_then_a_coarse_grid():
    p = identify.screen_points()
    near = identify.near_mask(p)
    assert near[:27].all() and not near[27:].any() and len({tuple(x) for x in p}) == len(p) == 53


def test_loss_is_zero_only_where_every_target_is_met():
    p = identify.screen_points()
    d = np.where(identify.near_mask(p), 40.0, 20.0)[None].repeat(3, 0)
    d[:, 13] = [59.0, 59.0, 70.0]  # index 13 = (-1, -1, 1)
    assert tuple(p[13]) == (-1, -1, 1)
    d[1, -1] = 80.0  # a rival far away
    loss, meets = identify.loss(p, d, np.array([0.05, 0.05, 0.05]))
    assert meets.tolist() == [True, False, False] and loss[0] == 0.0
    assert loss[1] == pytest.approx(((80 - 59) / 5) ** 2) and loss[2] == pytest.approx((11 / 5) ** 2)
    loss, meets = identify.loss(p, d[:1], np.array([0.3]))
    assert not meets[0] and loss[0] == pytest.approx(4.0)  # 30 % falls: (0.3 - 0.1) / 0.1 = 2


def test_falls_split_before_and_after_landing():
    th = {"fell": np.array([[[True, True, False, True]]]), "fall_time": np.array([[[0.9, 0.5, 1.2, 0.9]]]),
          "landed": np.array([[[True, True, True, False]]]), "landing_time": np.array([[[0.7, 0.7, 0.7, 0.0]]])}
    f = identify.falls(th)
    assert f["after"].tolist() == [0.25] and f["before"].tolist() == [0.5]


def test_uncertainty_worlds_span_release_ramps_and_delays_within_bounds():
    w = identify.as_dict(np.array(list(gait.world_vector({"ramp_s": 4.5, "delay_k": 0.2})) + [1.0]))
    u = identify.uncertainty_worlds(w)
    assert len(u) == 7 and "identified" in u
    i = gait.WORLD_FIELDS.index
    assert u["ramps +1 step"][i("ramp_s")] == 5.0  # clipped to the bound
    assert u["delays -0.5 step"][i("delay_k")] == 0.0 and u["release +10 ms"][0] == pytest.approx(w["release_delay_s"] + 0.01)


def _cone(opt, peak=60.0):
    d = np.abs(POINTS - np.asarray(opt, np.float64)).sum(axis=1)
    return np.maximum(peak - 10.0 * d, 0.0)


def test_tied_pair_orders_read_every_optimum_of_a_plateau():
    t = _cone((-1, -1, 1))
    assert claims.optima(t) == [(-1, -1, 1)] and claims.tied_pair_orders(t) == ["knee"]
    t2 = t.copy()
    t2[np.flatnonzero((POINTS == (0, -1, 1)).all(1))[0]] = 60.0  # a plateau: (-1,-1,1) and (0,-1,1)
    assert len(claims.optima(t2)) == 2 and claims.tied_pair_orders(t2) == []


def _bars(knee=20, other=30, hc=40, pso=50, fr_pso=20, waist=None):
    r = np.arange(8.0)
    bars = {"HC": {"evaluations": hc + r, "evaluations_all": 2 * hc + r, "best_f": np.full(8, 60.0)}}
    for k in claims.ORDERS:
        ev = (knee if k == "knee" else (waist if k == "waist" and waist is not None else other)) + r
        bars[f"FR-HC {k}"] = {"evaluations": ev, "evaluations_all": 2 * ev, "best_f": np.full(8, 60.0)}
    rng = np.random.default_rng(0)
    bars["PSO N=8"] = {"evaluations": pso + rng.integers(0, 5, 80), "best_f": 50.0 + rng.normal(0, 5, 80)}
    bars["PSO N=20"] = {"evaluations": 90 + rng.integers(0, 5, 80), "best_f": np.full(80, 60.0)}
    for k in claims.ORDERS:
        bars[f"FR-PSO {k}"] = {"evaluations": fr_pso + rng.integers(0, 5, 80), "best_f": 59.0 + rng.normal(0, 0.5, 80)}
    return bars


def test_claims_on_a_world_that_meets_the_targets():
    v = claims.judge_world(_cone((-1, -1, 1)), _bars(), {"targets": True})
    got = {k: x.verdict for k, x in v.items()}
    assert got["fr_hc_trials"] == "holds" and got["knee_fewest"] == "holds" and got["tied_pair_fewest"] == "holds"
    assert got["fr_pso_trials"] == "holds" and got["fr_pso_variance"] == "holds" and got["pso8_short"] == "holds"
    assert got["hc_optimum"] == "holds" and got["pso_trap"] == "not testable"
    # the PSO sentence's two readings part: FR-PSO 20-24 is not below 2/3 x FR-HC (13-25) ...
    assert got["pso_fewer_than_hc/fr"] == "fails" and got["pso_fewer_than_hc/existing"] == "fails"
    few = {k: x.verdict for k, x in claims.judge_world(_cone((-1, -1, 1)), _bars(fr_pso=5), {"targets": True}).items()}
    # ... FR-PSO 5-9 is (reading A holds), while the existing PSO's 50-54 is not (reading B fails)
    assert few["pso_fewer_than_hc/fr"] == "holds" and few["pso_fewer_than_hc/existing"] == "fails"
    # ties are ties: knee equal to the others start by start is no "fewest"
    tie = claims.judge_world(_cone((-1, -1, 1)), _bars(knee=30), {"targets": True})
    assert tie["knee_fewest"].verdict == "inconclusive" and tie["tied_pair_fewest"].verdict == "inconclusive"
    # "fewest" is against the fewer of the other two: knee between shoulder (30) and waist (45) is not the fewest
    mid = claims.judge_world(_cone((-1, -1, 1)), _bars(knee=35, waist=45), {"targets": True})
    assert mid["knee_fewest"].verdict == "fails"
    # an optimum plateau whose points keep different pairs tied: the tied-pair claim is not testable
    plateau = _cone((-1, -1, 1))
    plateau[np.flatnonzero((POINTS == (0, -1, 1)).all(1))[0]] = 60.0
    v = claims.judge_world(plateau, _bars(), {"targets": True})["tied_pair_fewest"]
    assert v.verdict == "not testable" and "0 release orders" in v.why


def test_a_claim_whose_bars_did_not_run_is_listed_not_testable():
    bars = {k: v for k, v in _bars().items() if not k.startswith("FR-PSO")}
    v = claims.judge_world(_cone((-1, -1, 1)), bars, {"targets": True})
    assert list(v) == [c.id for c in claims.CLAIMS]
    assert v["fr_pso_trials"].verdict == "not testable" and "were not run" in v["fr_pso_trials"].why
    assert v["fr_hc_trials"].verdict == "holds" and v["pso20_matches_hc"].verdict == "holds"


def test_claims_are_not_testable_on_a_world_that_misses_the_targets():
    v = claims.judge_world(_cone((-1, -3, -3)), _bars(), {"targets": False})
    assert {x.verdict for x in v.values()} == {"not testable"}
    assert "targets" in v["fr_hc_trials"].why


def test_world_table_and_robust_verdict():
    a = claims.judge_world(_cone((-1, -1, 1)), _bars(), {"targets": True})
    b = claims.judge_world(_cone((-1, -1, 1)), _bars(knee=30), {"targets": True})
    assert claims.robust([a["knee_fewest"], b["knee_fewest"]]) == "inconclusive"
    assert claims.robust([a["fr_hc_trials"], b["fr_hc_trials"]]) == "holds"
    md = claims.world_table({"w1": a, "w2": b})
    assert "| knee_fewest | holds | inconcl. | **inconclusive** |" in md


class _HC:  # a HillClimbState stand-in
    def __init__(self, centre):
        self.centre = centre


class _FR:  # a FreezeReleaseState stand-in
    def __init__(self, centre, maps, stage):
        self.inner, self.maps, self.stage = _HC(centre), maps, stage


def test_plateau_best_x_is_the_climbers_centre():
    t = _cone((-1, -1, 1))
    i = np.flatnonzero((POINTS == (0, -1, 1)).all(1))[0]
    t[i] = 60.0  # plateau
    tables = t[None]
    best_x = np.array([[[0, -1, 1], [0, -1, 1]]], np.float64)  # the first tied point asked
    best_f = np.array([[60.0, 60.0]])
    centre = np.array([[[-1, -1, 1], [-3, -3, -3]]], np.float64)  # run 2's centre is not at the best
    got = landscapes.plateau_best_x(_HC(centre), best_x, best_f, tables)
    assert got[0, 0].tolist() == [-1, -1, 1] and got[0, 1].tolist() == [0, -1, 1]
    maps = np.array([[[[0, 0, 0], [0, 1, 1], [0, 1, 2]]] * 2])  # (1, 2, stages, 3)
    fr = _FR(np.array([[[-1, 5, 5], [-1, -1, 1]]], np.float64), maps, np.array([[0, 2]]))  # run 1 still tied
    got = landscapes.plateau_best_x(fr, np.zeros((1, 2, 3)), np.array([[_cone((-1, -1, 1))[0], 60.0]]), tables)
    assert got[0, 1].tolist() == [-1, -1, 1]
    assert landscapes.climber_centre(fr)[0, 0].tolist() == [-1, -1, -1]


def test_the_identified_config_throws_the_identified_world():
    """KawaiConfig(world="identified") is the world identify.throw simulates from identified.json's row
    (constants in the controller, the hands' friction as a robot edit): the same distances (to float32
    rounding: the batched search passes the friction as a float32 model variant)."""
    import importlib

    from mjxgait.papers.kawai import KawaiConfig

    ex = importlib.import_module("mjxgait.papers.kawai.experiment")
    w = identify.identified_world()
    pts = np.array([[-1, -1, 1], [-1, -2, 1], [-5, -5, -5]], np.float32)
    cfg = KawaiConfig(backend="native", world="identified")
    s = ex.simulator(cfg).rollout(jnp.asarray(pts))
    ref = identify.throw(ex.world_simulator(cfg), np.array([list(w.values())]), pts)
    assert list(w) == list(gait.WORLD_FIELDS) + ["hand_friction"]
    np.testing.assert_allclose(np.asarray(landscapes.fitness.throw_distance(s)), ref["distance"][0, :, 0], rtol=1e-5)
    assert abs(float(landscapes.fitness.throw_distance(s)[0]) - identify.TARGET_CM) <= identify.TARGET_TOL_CM
    assert ex.simulator(cfg).robot.model.geom_friction[ex.simulator(cfg).robot.model.geom("l_hand").id, 0] == pytest.approx(
        w["hand_friction"])


def test_readme_kawai_section_has_the_identification_result():
    """The kawai page (docs/papers/kawai.md) reproduces identified.json (scripts/identify_kawai.py) verbatim."""
    import json
    import pathlib

    root = pathlib.Path(__file__).resolve().parent.parent
    result = json.loads((root / "mjxgait" / "papers" / "kawai" / "identified.json").read_text())
    from docs_text import page
    section = page("papers/kawai")
    assert identify.result_markdown(result) in section
    assert set(result["constants"]) == set(gait.WORLD_FIELDS) | {"hand_friction"} and "Fig. 5/6" in result["source"]


def test_stored_worlds_give_identified_json_numbers():
    """notebooks/kawai_worlds.npz holds every throw of every world (distance and its fall before /
    after landing, 2 trials); the world rows of identified.json are recomputed from it."""
    import json
    import pathlib

    root = pathlib.Path(__file__).resolve().parent.parent
    result = json.loads((root / "mjxgait" / "papers" / "kawai" / "identified.json").read_text())
    st = np.load(root / result["stored"])
    names = [str(n) for n in st["worlds/names"]]
    assert names == list(result["worlds"]) and st["worlds/distance"].shape == (len(names), 512, 2)
    fa = identify.falls({k: st[f"worlds/{k}"] for k in ("fell", "fall_time", "landed", "landing_time")})
    for i, n in enumerate(names):
        t = identify.targets(st["worlds/distance"][i].mean(-1), float(fa["after"][i]))
        assert json.loads(json.dumps(t)) == result["worlds"][n]["targets"]  # (a tuple is a JSON list)
        assert float(fa["before"][i]) == pytest.approx(result["worlds"][n]["falls_before_landing"])
    assert st["bars/HC/best_f"].shape == (len(names), 8)
