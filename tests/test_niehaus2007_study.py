"""The niehaus2007 study on the study layer (mjxgait.papers.niehaus2007.study: budgets, arms, claims), its
``after`` stage (.evaluation: the robust bests' select part, the evaluation plan), the analysis over a study folder
(.analysis: claims 1-4, robustness, OmniWalk) on small hand-made arrays, and the README's niehaus2007 numbers
recomputed from the committed study folders."""

import pathlib
import re

import jax
import numpy as np
import pytest

from mjxgait.config import ConfigError
from mjxgait.papers.niehaus2007 import DIRECTIONS, analysis, evaluation, space, study, table2

ROOT = pathlib.Path(__file__).resolve().parent.parent
STORED = ROOT / "notebooks" / "niehaus2007"
CLAIM1 = ROOT / "notebooks" / "niehaus2007_claim1"


def _stored(evaluation_file="evaluation.npz"):
    return analysis.load_runs(STORED, evaluation_file)


def _readme_section() -> str:
    from docs_text import page
    return page("papers/niehaus2007")  # the README's niehaus2007 section lives there


# --- budgets and arms ---------------------------------------------------------------------------------

def test_paper_budget_is_the_issue_23_budget():
    b = study.STUDY.budget("paper")
    assert b is study.STUDY.budget(None) is study.BUDGETS["paper"]
    assert b.duration == 20.0 and b.iterations == b.study_iterations == 25  # sec. VI-B
    assert b.study_seeds >= 30 and b.seeds >= 10 and b.reruns == 30 and b.directions == DIRECTIONS
    assert {22.5, 67.5} <= set(b.omni_directions) and 0.1 in b.noise_levels
    assert [a.name for a in study.arms(b)] == ["full-12", "krandom-12", "full-20", "krandom-20", "dir0", "dir90",
                                               "dir180", "dir-45", "dir-135"]


def test_smoke_budget_and_errors():
    b = study.STUDY.budget("smoke")
    assert b.iterations * b.seeds <= 2 and b.duration <= 1.0
    with pytest.raises(ConfigError, match="smoke"):
        study.STUDY.budget("tiny")
    with pytest.raises(ConfigError, match="directions"):
        study.presets(study.Budget, bad={"directions": (45.0,)})
    with pytest.raises(ConfigError, match="reruns"):
        study.presets(study.Budget, bad={"reruns": 0})
    with pytest.raises(ConfigError, match="noise_levels"):
        study.presets(study.Budget, bad={"noise_levels": 0.1})
    with pytest.raises(ConfigError, match="direction arms"):
        study.presets(study.Budget, bad={"seeds": 0, "study_seeds": 0})
    assert study.presets(study.Budget, ok={"noise_levels": [0, 1]})["ok"].noise_levels == (0.0, 1.0)


def test_claim1_arms_are_the_paired_2x2_cells_of_the_committed_folder():
    a = study.STUDY.arms_of("claim1")
    assert [x.name for x in a] == ["full-12", "krandom-12", "full-20", "krandom-20"]
    assert {x.seeds for x in a} == {60} and {x.key for x in a} == {study.KEY}  # paired seeds
    assert [(x.overrides["swarm_size"], x.overrides["topology"]) for x in a] == list(study.CELLS)
    assert all(x.overrides["duration"] == 20.0 and x.overrides["noise_deg"] == 0.0 for x in a)
    assert study.BUDGETS["paper"].study_seeds == 30 and study.CLAIM_1A.margin == study.MARGIN_CM == 15.0
    assert study.CLAIM_1A.test == "noninferiority" and study.CLAIM_1B.test == "noninferiority"
    from mjxgait.study.arms import _check_same_arms
    from mjxgait.study.paper import _on_backend
    _check_same_arms(CLAIM1, [_on_backend(x, "native") for x in a])  # it ran with `--backend native`: that resumes it


def test_direction_arms_record_every_evaluation_under_the_noise():
    b = study.BUDGETS["cpu10"]
    a = study.direction_arms(b, margins={90.0: 10.0})
    assert [x.name for x in a] == ["dir0", "dir90", "dir180", "dir-45", "dir-135"]
    assert all(x.overrides["record_candidates"] and x.overrides["noise_deg"] == 0.1 for x in a)
    assert a[1].overrides["margin_mm"] == 10.0 and "margin_mm" not in a[0].overrides
    assert study.arms(b) == study.direction_arms(b)  # cpu10: no 2 x 2 study
    exp = a[1].experiment()
    assert exp.config.step_margin_mm == 10.0 and exp.optimizer.population_size == 12
    assert type(exp.optimizer).__name__ == "Candidates"


def test_committed_directions_folder_is_its_budget():
    from mjxgait.study.arms import _check_same_arms, read_spec
    meta = read_spec(STORED)["study"]
    b = study.STUDY.budget(meta["budget"])
    _check_same_arms(STORED, study.direction_arms(b))  # the cpu10 re-run of issue 40: 90 deg at 5 mm
    r = _stored()
    assert float(r["duration"]) == b.duration == 20.0 and int(r["seeds"]) == b.seeds
    assert float(r["noise_deg"]) == b.noise_deg and r["margins"].tolist() == [20.0, 5.0, 15.0, 15.0, 10.0]
    assert r["dir0_best"].shape == (b.seeds, int(r["iterations"])) and r["eval_rerun_0"].shape == (b.reruns,)
    assert r["dir0_all_x"].shape == (b.seeds, b.iterations, 12, 22)
    for d in DIRECTIONS:  # the best-ever record ends at each seed's best and never falls
        np.testing.assert_array_equal(r[f"dir{d:g}_best"][:, -1], r[f"dir{d:g}_best_f"])
        assert np.all(np.diff(r[f"dir{d:g}_best"], axis=1) >= 0)
    # the best of every seed is its best evaluation
    f = r["dir0_all_f"].reshape(b.seeds, -1)
    np.testing.assert_array_equal(r["dir0_best_f"], f.max(1))
    np.testing.assert_array_equal(r["dir0_best_x"], r["dir0_all_x"].reshape(b.seeds, -1, 22)[np.arange(b.seeds),
                                                                                             f.argmax(1)])


# --- the evaluation plan ---------------------------------------------------------------------------

def _best_runs(seeds=3):
    rng = np.random.default_rng(0)
    r = {}
    for d in DIRECTIONS:
        r[f"dir{d:g}_best_x"] = rng.uniform(space().full_lower, space().full_upper, (seeds, 22)).astype(np.float32)
        r[f"dir{d:g}_best_f"] = rng.uniform(0, 100, seeds).astype(np.float32)
    r["directions"] = np.array(DIRECTIONS)
    return r


def test_evaluation_plan_groups():
    b = study.STUDY.budget("smoke")
    runs = _best_runs()
    walks, noise, groups = evaluation.evaluation_plan(b, runs, jax.random.PRNGKey(0))
    assert walks.shape == (len(noise), 24) and sum(s.stop - s.start for s in groups.values()) == len(walks)
    best0 = runs["dir0_best_x"][np.argmax(runs["dir0_best_f"])]
    r0 = walks[groups["rerun_0"]]
    np.testing.assert_array_equal(r0[:, :22], np.repeat(best0[None], b.reruns, 0))
    assert np.all(r0[:, 22] == 0.0) and np.all(r0[:, 23] == 20.0) and np.all(noise[groups["rerun_0"]] == b.noise_deg)
    assert noise[groups["alone_0"]].tolist() == [0.0]
    np.testing.assert_array_equal(walks[groups["noise_tab90_0.5"]][0, :22], table2(90))
    assert noise[groups["noise_tab90_0.5"]].tolist() == [0.5] * b.reruns
    om = walks[groups["omni_22.5"]][0]
    np.testing.assert_allclose(om[:22], 0.5 * (runs["dir0_best_x"][np.argmax(runs["dir0_best_f"])]
                                               + runs["dir-45_best_x"][np.argmax(runs["dir-45_best_f"])]), rtol=1e-5)
    assert om[22] == 22.5 and om[23] == pytest.approx(17.5)
    np.testing.assert_array_equal(walks[groups["omninear_22.5"]][0, :22], best0)  # the 0 deg set unchanged


def _robust_runs(seeds=3, k=2):
    r = _best_runs(seeds)
    rng = np.random.default_rng(1)
    for d in DIRECTIONS:
        r[f"dir{d:g}_robust_x"] = rng.uniform(space().full_lower, space().full_upper, (seeds, 22)).astype(np.float32)
        r[f"dir{d:g}_robust_f"] = rng.uniform(50, 100, seeds).astype(np.float32)
        r[f"dir{d:g}_robust_mean"] = rng.uniform(0, 100, seeds).astype(np.float32)
        r[f"dir{d:g}_best"] = np.zeros((seeds, 2), np.float32)  # the optimisation's record (stored_directions)
    r["directions"], r["margins"] = np.array(DIRECTIONS), np.array([20.0, 10.0, 15.0, 15.0, 10.0])
    return r


def test_top_candidates_and_the_reported_best():
    """Issue 40: a run's best is chosen among its top noisy evaluations by their re-walks' mean."""
    f = np.array([[[1.0, 9.0], [5.0, 7.0]], [[3.0, 2.0], [8.0, 4.0]]])  # (seeds 2, iterations 2, n 2)
    x = np.arange(2 * 2 * 2 * 22, dtype=np.float32).reshape(2, 2, 2, 22)
    cx, cf = evaluation.top_candidates(x, f, 3)
    np.testing.assert_array_equal(cf, [[9.0, 7.0, 5.0], [8.0, 4.0, 3.0]])
    np.testing.assert_array_equal(cx[0, 0], x[0, 0, 1]) and np.testing.assert_array_equal(cx[1, 1], x[1, 1, 1])
    with pytest.raises(ValueError, match="top_candidates"):
        evaluation.top_candidates(x, f, 5)
    r = _robust_runs()
    r["dir90_robust_mean"], r["dir90_robust_f"] = np.array([1.0, 50.0, 2.0]), np.array([90.0, 10.0, 80.0])
    seed = 1  # the highest re-walk mean, not the highest noisy optimisation fitness
    np.testing.assert_array_equal(analysis.reported_best(r, 90.0), r["dir90_robust_x"][seed])
    assert analysis.reported_best_fitness(r, 90.0) == pytest.approx(float(r["dir90_robust_f"][seed]))
    old = _best_runs()  # runs before issue 40: the single noisy maximum
    np.testing.assert_array_equal(analysis.reported_best(old, 0.0), old["dir0_best_x"][np.argmax(old["dir0_best_f"])])
    assert analysis.run_margin(r, 90.0) == 10.0 and analysis.run_margin(old, 90.0) == 5.0  # stored margin, else MARGIN_MM


def test_evaluation_plan_walks_the_robust_bests_with_the_runs_margins():
    b = study.STUDY.budget("smoke")
    r = _robust_runs()
    walks, noise, groups = evaluation.evaluation_plan(b, r, jax.random.PRNGKey(0))
    w = walks[groups["rerun_90"]]
    np.testing.assert_array_equal(w[0, :22], analysis.reported_best(r, 90.0))
    assert np.all(w[:, 23] == 10.0)  # the margin the runs optimised 90 deg with, not today's MARGIN_MM
    sr = walks[groups["seedrerun_90"]]
    assert sr.shape == (3 * b.reruns, 24) and np.all(noise[groups["seedrerun_90"]] == b.noise_deg)
    np.testing.assert_array_equal(sr[b.reruns, :22], r["dir90_robust_x"][1])
    assert noise[groups["seedalone_90"]].tolist() == [0.0] * 3


def test_claim3_per_seed_is_an_equivalence_over_seeds():
    r = _robust_runs(seeds=10)
    rng = np.random.default_rng(3)
    for d in DIRECTIONS:
        best = r[f"dir{d:g}_robust_f"]
        scale = 0.9 if d != 90.0 else 0.3  # 90 deg re-runs at 30 % of the best: outside the band
        r[f"eval_seedrerun_{d:g}"] = best[:, None] * (scale + 0.02 * rng.standard_normal((10, 30)))
        r[f"eval_seedalone_{d:g}"] = best.copy()
    r.update(eval_reruns=np.int64(30), noise_deg=np.float64(0.1))
    t3 = analysis.table3_per_seed(r)
    assert t3[0.0]["median"] == pytest.approx(0.9, abs=0.02) and t3[0.0]["ci"][0] < 0.9 < t3[0.0]["ci"][1]
    v = {x.claim.id: x.verdict for x in analysis.claim3_verdicts(r)}
    assert v["3 (0°)"] == "holds" and v["3 (90°)"] == "fails"
    assert "per seed" in analysis.claim3_verdict(r) and "| 90° | 9 |" in analysis.table3_per_seed_markdown(t3)


@pytest.mark.slow
def test_select_part_rewalks_the_top_candidates(tmp_path):
    b = study.STUDY.budget("smoke")
    rng = np.random.default_rng(4)
    runs = {"duration": np.float64(1.0), "directions": np.array([0.0]), "margins": np.array([20.0]),
            "dir0_best": np.zeros((1, 2)), "dir0_all_f": rng.uniform(0, 9, (1, 2, 3)),
            "dir0_all_x": np.repeat(table2(0)[None, None, None], 6, 2).reshape(1, 2, 3, 22)}
    rec = evaluation.select_part(b, runs, jax.random.PRNGKey(0), "test", "native", log=lambda m: None)
    assert rec["sel0_walks"].shape == (1, b.top_candidates, b.select_walks)
    pick = int(np.argmax(rec["sel0_walks"].mean(2)[0]))
    assert rec["dir0_robust_mean"][0] == pytest.approx(rec["sel0_walks"][0, pick].mean())
    assert rec["dir0_robust_f"][0] == rec["sel0_f"][0, pick] == np.sort(runs["dir0_all_f"].ravel())[::-1][pick]


def test_margin_at_and_nearest_axis():
    assert analysis.margin_at(0.0) == 20.0 and analysis.margin_at(90.0) == 5.0 and analysis.margin_at(-90.0) == 5.0
    assert analysis.margin_at(45.0) == 15.0 and analysis.margin_at(22.5) == pytest.approx(17.5)
    assert analysis.margin_at(67.5) == pytest.approx(10.0) and analysis.margin_at(-135.0) == 10.0
    assert [analysis.nearest_axis(a) for a in (22.5, 67.5, -22.5, -67.5, 170.0)] == [0.0, 90.0, 0.0, -90.0, 180.0]


def test_perturb_moves_only_free_parameters_within_bounds():
    x = table2(0)
    p = evaluation.perturb(jax.random.PRNGKey(1), x, 50, 0.05)
    sp = space()
    const = sp.full_lower == sp.full_upper
    np.testing.assert_array_equal(p[:, const], np.repeat(x[None, const], 50, 0))
    assert np.all(p >= sp.full_lower) and np.all(p <= sp.full_upper)
    rel = (p - x)[:, ~const] / (sp.full_upper - sp.full_lower)[~const]
    assert 0.03 < rel.std() < 0.06


# --- analysis on hand-made arrays --------------------------------------------------------------------

def _verdicts(vs) -> dict:
    return {v.claim.id: v.verdict for v in vs}


def test_spearman_rho_and_rising_swarm_mean():
    assert analysis.spearman_rho([1, 2, 3, 4], [10, 20, 30, 40]) == pytest.approx(1.0)
    assert analysis.spearman_rho([1, 2, 3, 4], [4, 3, 2, 1]) == pytest.approx(-1.0)
    assert analysis.spearman_rho([1, 2, 3, 4], [1, 3, 2, 4]) == pytest.approx(0.8)  # 1 - 6 * 2 / (4 * 15)
    np.testing.assert_allclose(analysis.average_ranks([5.0, 1.0, 5.0, 3.0]), [3.5, 1.0, 3.5, 2.0])  # ties share
    assert analysis.spearman_rho([1, 2, 3], [7, 7, 7]) == 0.0
    mean = np.tile(np.arange(25.0), (10, 1)) + np.random.default_rng(0).normal(0, 0.5, (10, 25))
    assert analysis.rising(mean)["median_rho"] > 0.9
    assert abs(analysis.rising(np.random.default_rng(1).normal(0, 1, (10, 25)))["median_rho"]) < 0.3


def _forward_runs(slope: float, rerun_cm: float, seeds: int = 10) -> dict:
    rng = np.random.default_rng(5)
    it = np.arange(25.0)
    mean = slope * it + rng.normal(0, 3.0, (seeds, 25))  # slope 0: rho about 0 +- 0.2
    return {"dir0_mean": mean, "eval_seedrerun_0": rerun_cm + rng.normal(0, 5.0, (seeds, 30))}


def test_claim2_verdicts_rise_distance_and_speed():
    speeds = {"measured": 17.0 + np.random.default_rng(2).normal(0, 0.5, 10)}
    v = _verdicts(analysis.claim2_verdicts(_forward_runs(5.0, 200.0), speeds))
    assert v == {"2a": "holds", "2b": "holds", "2c": "holds"}
    # rho about 0 on every seed: significantly below the 0.5 margin (with the margin dropped: inconclusive);
    # 60 cm re-runs: below 0.8 x 140 cm; 30 cm/s: outside 17 +- 5
    v = _verdicts(analysis.claim2_verdicts(_forward_runs(0.0, 60.0), {"measured": speeds["measured"] + 13.0}))
    assert v == {"2a": "fails", "2b": "fails", "2c": "fails"}
    r = _forward_runs(-5.0, 112.0)  # falling mean; re-runs and speeds centred on their margins
    r["eval_seedrerun_0"] = 112.08 + np.linspace(-20, 20, 10)[:, None] + np.zeros((10, 30))
    v = {x.claim.id: x for x in analysis.claim2_verdicts(r, {"measured": np.linspace(15.0, 29.0, 10)})}
    assert v["2a"].verdict == "fails" and v["2b"].verdict == "inconclusive" and v["2c"].verdict == "inconclusive"
    assert np.isfinite(v["2b"].power) and "n = 10" in v["2b"].why
    nt = _verdicts(analysis.claim2_verdicts({"dir0_mean": r["dir0_mean"]}, None))
    assert nt["2b"] == nt["2c"] == "not testable"
    assert set(_verdicts(analysis.claim2_verdicts({}, None)).values()) == {"not testable"}
    assert study.CLAIM_2B.margin == pytest.approx(0.8 * analysis.PAPER_TABLE3[0.0][0])
    assert {d: m[0] for d, m in analysis.PAPER_TABLE3.items()} == study.PAPER_RERUN_MEAN_CM


def test_claim3_mean_over_best_and_noise_curve():
    runs = {"dir0_best_f": np.array([100.0, 150.0]), "eval_rerun_0": np.full(30, 135.0), "eval_reruns": np.int64(30),
            "noise_deg": np.float64(0.1), "dir0_best": np.zeros((2, 3)),
            "eval_noise_best0_0": np.full(30, 150.0), "eval_noise_best0_0.5": np.full(30, 75.0)}
    assert analysis.claim3(runs) == {0.0: pytest.approx(0.9)}
    assert list(analysis.noise_curve(runs)) == [("best0", 0.0), ("best0", 0.5)]
    # runs without the select part: the ratio against the noisy maximum is not testable, whatever it is
    assert _verdicts(analysis.claim3_verdicts(runs)) == {"3": "not testable"}
    assert "not testable" in analysis.claim3_verdict(runs) and "partly" not in analysis.claim3_verdict(runs)
    assert analysis.cv([1.0, 1.0, 1.0]) == 0.0 and analysis.cv([0.0, 0.0]) == np.inf


def test_bounds_and_cluster_spread():
    sp = space()
    x = np.repeat(table2(0)[None], 4, 0)
    assert analysis.on_bound_share(x) == 0.0
    assert analysis.on_bound_share(np.repeat(table2(90)[None], 2, 0)) == pytest.approx(4 / 14)  # the paper's 90 deg set
    assert analysis.PAPER_ON_BOUND == pytest.approx(analysis.on_bound_share(np.stack([table2(0), table2(90)])))
    rng = np.random.default_rng(0)
    wide = rng.uniform(sp.full_lower, sp.full_upper, (2, 25, 12, 22))
    f = rng.uniform(0, 1, (2, 25, 12))
    assert analysis.cluster_spread(wide, f) == pytest.approx([0.29, 0.29], abs=0.05)
    tight = wide.copy()
    best = np.argsort(f.reshape(2, -1), axis=1)[:, ::-1][:, :30]
    for s in range(2):
        flat = tight[s].reshape(-1, 22)
        flat[best[s]] = table2(0)
        tight[s] = flat.reshape(25, 12, 22)
    assert np.all(analysis.cluster_spread(tight, f) < 1e-6)


def _cluster_runs(spread, seeds: int = 10) -> dict:
    """Runs of one direction (0 deg) whose best 10 % evaluations spread ``spread`` x each range around table2(0)."""
    rng = np.random.default_rng(6)
    sp = space()
    x = np.repeat(table2(0)[None, None, None], seeds * 25 * 12, 0).reshape(seeds, 25, 12, 22)
    sd = np.broadcast_to(np.asarray(spread, np.float64), (seeds,))[:, None, None, None]  # per seed
    x = np.clip(x + sd * rng.standard_normal(x.shape) * (sp.full_upper - sp.full_lower), sp.full_lower, sp.full_upper)
    return {"dir0_best": np.zeros((seeds, 2)), "dir0_best_x": x[:, 0, 0], "dir0_best_f": np.ones(seeds),
            "dir0_all_x": x, "dir0_all_f": rng.uniform(0, 1, (seeds, 25, 12))}


def test_claim4_verdicts_bounds_and_cluster():
    v = _verdicts(analysis.claim4_verdicts(_cluster_runs(0.02)))  # tight, and table2(0) has no value on a bound
    assert v == {"4a": "holds", "4b (0°)": "holds"}
    wide = _cluster_runs(0.3)  # about uniform: a spread over 0.1 (with the margin dropped, "holds" would stay)
    sp = space()
    wide["dir0_best_x"] = np.where(np.arange(22) % 2, sp.full_lower, sp.full_upper)[None].repeat(10, 0)
    v = _verdicts(analysis.claim4_verdicts(wide))
    assert v == {"4a": "fails", "4b (0°)": "fails"}
    mid = _cluster_runs(np.linspace(0.06, 0.16, 10))  # seeds on both sides of the margin: neither
    assert _verdicts(analysis.claim4_verdicts(mid))["4b (0°)"] == "inconclusive"
    del mid["dir0_all_x"]
    assert _verdicts(analysis.claim4_verdicts(mid))["4b (0°)"] == "not testable"
    assert analysis.on_bound_count(np.repeat(table2(90)[None], 2, 0)) == (8, 28)  # the paper's 90 deg set: 4 of 14


def test_claim5_every_direction_walks_half_the_papers_distance():
    rng = np.random.default_rng(7)
    r = {f"dir{d:g}_best": np.zeros((10, 2)) for d in DIRECTIONS}
    for d, cm in zip(DIRECTIONS, (100.0, 30.0, 42.0, 60.0, 80.0)):
        r[f"eval_seedrerun_{d:g}"] = cm + rng.normal(0, 1.0 if d != 180.0 else 20.0, (10, 30)) + (
            np.linspace(-15, 15, 10)[:, None] if d == 180.0 else 0.0)
    v = {x.claim.id: x for x in analysis.direction_verdicts(r)}
    assert {k: x.verdict for k, x in v.items()} == {"5 (0°)": "holds", "5 (90°)": "fails", "5 (180°)": "inconclusive",
                                                    "5 (-45°)": "holds", "5 (-135°)": "holds"}
    assert v["5 (90°)"].claim.margin == pytest.approx(0.5 * 89.1)  # 30 cm: under half the paper's 89.1
    del r["eval_seedrerun_0"]
    assert _verdicts(analysis.direction_verdicts(r))["5 (0°)"] == "not testable"


def test_claim6_robustness_under_perturbations():
    def runs(collapsed: int, ref: float = 100.0):
        return {"dir0_best": np.zeros((1, 2)), "dir0_best_f": np.array([100.0]), "eval_alone_0": np.array([90.0]),
                "eval_rerun_0": np.full(30, ref), "eval_perturb_frac": np.float64(0.01),
                "eval_perturb_0": np.r_[np.full(30 - collapsed, 90.0), np.full(collapsed, 10.0)]}
    assert analysis.robustness(runs(12))[0.0]["collapse"] == pytest.approx(0.4)
    assert analysis.robustness(runs(12))[0.0]["median"] == 90.0
    assert _verdicts(analysis.robustness_verdicts(runs(0))) == {"6 (0°)": "holds"}
    assert _verdicts(analysis.robustness_verdicts(runs(20))) == {"6 (0°)": "fails"}
    assert _verdicts(analysis.robustness_verdicts(runs(6))) == {"6 (0°)": "inconclusive"}  # 6 of 30: the rate itself
    assert _verdicts(analysis.robustness_verdicts(runs(0, ref=0.0))) == {"6 (0°)": "not testable"}
    assert _verdicts(analysis.robustness_verdicts({})) == {"6": "not testable"}
    table = analysis.robustness_markdown(analysis.robustness(runs(12)), ("mjx", {0.0: 88.5})).splitlines()
    assert "alone (mjx)" in table[0] and "| 88.5 |" in table[2]
    assert analysis.run_backend({"eval_device": np.array("1 x cpu (jax backend cpu), 2 CPU cores")}) == "native"
    assert analysis.run_backend({"eval_device": np.array("1 x H100 (jax backend gpu)"), "eval_backend": np.array("mjx")}) == "mjx"


def test_claim7_omni_directional_interpolation():
    spread = np.linspace(-5, 5, 30)
    om = {"eval_omni": np.array([22.5, 67.5]), "eval_omni_22.5": 100.0 + spread, "eval_omninear_22.5": 10.0 + spread,
          "eval_omni_67.5": 20.0 + spread, "eval_omninear_67.5": 80.0 + spread}
    res = analysis.omni(om)
    assert res[22.5]["p"] < 0.05 and res[22.5]["near_axis"] == 0.0 and res[67.5]["near_axis"] == 90.0
    v = _verdicts(analysis.omni_verdicts(om))
    # 20 cm at 67.5 deg: under the 35.4 cm bar (with the margin dropped it would hold), and behind the 90 deg set
    assert v == {"7a (22.5°)": "holds", "7b (22.5°)": "holds", "7a (67.5°)": "fails", "7b (67.5°)": "fails"}
    om["eval_omni_22.5"] = 35.435 + 3 * spread  # at the bar; and beside the nearest set's walks
    om["eval_omninear_22.5"] = om["eval_omni_22.5"][::-1] + 0.5
    v = _verdicts(analysis.omni_verdicts(om))
    assert v["7a (22.5°)"] == "inconclusive" and v["7b (22.5°)"] == "inconclusive"
    assert set(_verdicts(analysis.omni_verdicts({})).values()) == {"not testable"}


def test_every_claim_is_judged_with_the_layers_words():
    from mjxgait.study.claims import VERDICTS
    r = {**_cluster_runs(0.02), **_forward_runs(5.0, 200.0), "eval_reruns": np.int64(30), "noise_deg": np.float64(0.1)}
    r.update({"directions": np.array([0.0]), "margins": np.array([20.0]), "dir0_robust_f": np.full(10, 220.0),
              "dir0_robust_mean": np.full(10, 200.0), "dir0_robust_x": r["dir0_best_x"], "eval_seedalone_0": np.full(10, 200.0)})
    vs = analysis.verdicts(r)
    ids = [v.claim.id for v in vs]
    assert ids[:5] == ["1a", "1b", "2a", "2b", "2c"] and "4b (0°)" in ids and "5 (0°)" in ids and "7a" in ids
    assert {v.verdict for v in vs} <= set(VERDICTS)
    assert {c.id for c in study.CLAIMS} == {"1a", "1b", "2a", "2b", "2c", "3", "4a", "4b", "5", "6", "7a", "7b"}
    text = analysis.summary(r)
    assert "partly" not in text and "not reproduced" not in text and "| 2b |" in text
    block = analysis.results_block(r, folder="x")
    assert block.startswith(analysis.RESULTS_BEGIN) and block.endswith(analysis.RESULTS_END) and "`x`" in block
    page = f"a\n{analysis.RESULTS_BEGIN}\nold\n{analysis.RESULTS_END}\nb"
    assert analysis.replace_results_block(page, block) == f"a\n{block}\nb"


# --- the committed runs and the README -----------------------------------------------------------------

def readme_numbers(r: dict) -> dict[str, str]:
    """The numbers the README's niehaus2007 section quotes, recomputed from the stored runs (formatted)."""
    out = {}
    quoted = ("1a (krandom-12)", "1a (full-20)", "1a (krandom-20)", "1b")
    for v in analysis.claim1_verdicts(CLAIM1):
        if v.claim.id in quoted:
            out[f"{v.claim.id} estimate"] = f"{v.estimate:+.3g} cm".lstrip("+")
            out[f"{v.claim.id} p"] = f"p = {v.p:.2g}"
            out[f"{v.claim.id} verdict"] = f"{v.claim.id} {v.verdict}" + (f" at n = {v.n}" if v.verdict == "inconclusive" else "")
    for d in analysis.stored_directions(r):
        out[f"best {d:g}"] = f"{float(np.max(r[f'dir{d:g}_best_f'])):.0f} cm"
    for d, v in analysis.claim3(r).items():
        out[f"ratio {d:g}"] = f"{v:.2f}"
    return out


def test_docs_page_holds_the_generated_results_block(monkeypatch):
    """docs/papers/niehaus2007.md's results block is :func:`analysis.folder_results` of the study folder its header
    names (regenerate it with ``analysis.replace_results_block(page, analysis.folder_results(FOLDER, CLAIM1))``)."""
    page = (ROOT / "docs" / "papers" / "niehaus2007.md").read_text()
    block = page[page.index(analysis.RESULTS_BEGIN):page.index(analysis.RESULTS_END) + len(analysis.RESULTS_END)]
    folder, claim1 = analysis.results_source(block)
    monkeypatch.chdir(ROOT)  # the header names the folders relative to the repository root
    assert block == analysis.folder_results(folder, claim1), "regenerate the docs results block (see the docstring)"
    assert "partly" not in block and "not reproduced" not in block


def test_readme_quotes_the_stored_runs():
    r = _stored()
    section = re.sub(r"\s+", " ", _readme_section().replace("\u2212", "-").replace("**", ""))
    missing = {k: v for k, v in readme_numbers(r).items() if v not in section}
    assert not missing, f"README niehaus2007 section lacks (recomputed from the runs file): {missing}"
    device = str(r["optimise_device"])
    if "cpu" in device:
        assert "2-core CPU" in section
    else:
        assert re.search(r"H100|H200", section)
    if int(r["iterations"]) < int(r["planned_iterations"]):
        assert "shortened" in section


# --- claim 1 on the study layer ------------------------------------------------------------------------------

def _claim1_folder(tmp_path, cells: dict):
    """Result folders holding only what claim1.verdicts reads: history.npz + summary.json per arm."""
    tmp_path.mkdir(exist_ok=True)
    for name, best in cells.items():
        f = tmp_path / name
        f.mkdir()
        size = int(name.split("-")[1])
        its = best.shape[1]
        np.savez(f / "history.npz", best=best, evaluations=np.tile(size * (np.arange(its) + 1.0), (len(best), 1)))
        (f / "summary.json").write_text("{}")
    return tmp_path


def test_claim1_verdicts_compare_at_equal_evaluations(tmp_path):
    rng = np.random.default_rng(0)
    seeds = 12
    climb = lambda top, its: np.sort(rng.uniform(0, 1, (seeds, its)), axis=1) * top[:, None]  # noqa: E731
    top = rng.uniform(200, 260, seeds)
    b12 = climb(top, 25)
    b12[:, 15:] = b12[:, 15:16]  # full-12 flat after 192 evaluations (16 iterations of 12: the last within 200)
    far = np.tile(np.linspace(0, 100, 25), (seeds, 1))  # a much worse cell
    out = _claim1_folder(tmp_path, {"full-12": b12, "krandom-12": b12 - 1.0, "full-20": far})
    v = {x.claim.id: x for x in analysis.claim1_verdicts(out)}
    assert v["1a (krandom-12)"].verdict == "holds"  # 1 cm worse: within the 15 cm margin
    assert v["1a (full-20)"].verdict == "holds"  # full-12 far better
    assert v["1a (krandom-20)"].verdict == "not testable" and "not finished" in v["1a (krandom-20)"].why
    assert v["1b"].verdict == "holds" and v["1b"].numbers["median_200"] == pytest.approx(v["1b"].numbers["median_300"])
    # the 20-particle arm is read at 300 evaluations (its iteration 15), not at its end
    np.testing.assert_array_equal(analysis.best_after({"best": far, "evaluations": np.tile(20.0 * np.arange(1, 26), (seeds, 1))},
                                                 300), far[:, 14])
    worse = _claim1_folder(tmp_path / "w", {"full-12": b12 - 60.0, "krandom-12": b12})  # 60 cm worse: beyond 15
    assert {x.claim.id: x.verdict for x in analysis.claim1_verdicts(worse)}["1a (krandom-12)"] == "fails"
    assert study.seeds_needed() is None or study.seeds_needed() > 30  # 15 cm of a ~140 cm pair sd: hundreds


def test_readme_quotes_the_robust_bests():
    """Issue 40: the stored runs with the select part and the per-seed Table III (the README's numbers)."""
    r = analysis.load_runs(STORED)  # evaluation.npz: the robust bests' select part and their evaluation
    section = _readme_section()
    missing = [f"{d:g}° {v:.1f}" for d, (alone, mean, _) in analysis.robust_best_check(r).items()
               for v in (alone, mean) if f"{v:.1f}" not in section]
    missing += [f"{d:g}° median {t['median']:.2f}" for d, t in analysis.table3_per_seed(r).items()
                if f"{t['median']:.2f}" not in section]
    assert not missing, f"README niehaus2007 section lacks (recomputed from {STORED.name}/evaluation.npz): {missing}"
    assert int(r["select_top"]) >= 5 and int(r["select_walks"]) >= 5  # issue 40: >= 5 re-walks of the top candidates


@pytest.mark.slow
def test_evaluation_in_chunks_walks_the_numbers_of_one_batch():
    from mjxgait import robots
    from mjxgait.papers.niehaus2007 import walk_evaluate, walk_simulator, walk_vector
    sim_ = walk_simulator(robots.load("kondo_khr1"), 1.0, "native")
    walks = np.asarray(walk_vector(np.repeat(table2(0)[None], 3, 0), 0.0))
    noise = np.array([0.0, 0.5, 0.5], np.float32)
    one = np.asarray(walk_evaluate(sim_, jax.random.PRNGKey(3), walks, noise))
    chunked = evaluation.evaluate_in_chunks(sim_, jax.random.PRNGKey(3), walks, noise, chunk=2)
    np.testing.assert_allclose(chunked, one, atol=1e-5)  # the same walks (float32 rounding of the score only)
    assert one[1] != one[2]  # the two noisy walks differ: the chunks did not reuse offsets
