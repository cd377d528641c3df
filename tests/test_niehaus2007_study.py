"""niehaus2007 study functions (mjxgait.papers.niehaus2007.study): budgets, the runs file, the fused
optimisation (slow), the evaluation plan and the notebook's analysis (claims 1-4, robustness, OmniWalk) on small
hand-made arrays, and the README's niehaus2007 numbers recomputed from the committed runs file."""

import pathlib
import re

import jax
import numpy as np
import pytest

from mjxgait.papers.niehaus2007 import DIRECTIONS, space, study, table2

ROOT = pathlib.Path(__file__).resolve().parent.parent
STORED = ROOT / "notebooks" / "niehaus2007_runs.npz"


def _stored():
    r = study.load_runs(STORED)
    if "optimise_device" not in r:
        pytest.skip("the committed runs file predates issue 23 (no fused optimisation stored)")
    return r


def _readme_section() -> str:
    from docs_text import page
    return page("papers/niehaus2007")  # the README's niehaus2007 section lives there


# --- budgets and switches -------------------------------------------------------------------------

def test_paper_budget_is_the_issue_23_budget():
    b = study.budget("paper")
    assert b.duration == 20.0 and b.iterations == b.study_iterations == 25  # sec. VI-B
    assert b.study_seeds >= 30 and b.seeds >= 10 and b.reruns == 30 and b.directions == DIRECTIONS
    assert {22.5, 67.5} <= set(b.omni_directions) and 0.1 in b.noise_levels
    assert study.detectable_effect(b.study_seeds) < 0.75  # the stated power: d = 0.74 at 30 seeds


def test_smoke_budget_and_errors():
    b = study.budget("smoke")
    assert b.iterations * b.seeds <= 2 and b.duration <= 1.0
    assert study.budget(None) is study.budget("") is study.BUDGETS["paper"]
    with pytest.raises(ValueError, match="smoke"):
        study.budget("tiny")
    with pytest.raises(ValueError, match="parts"):
        study.Budget(parts=("optimise", "fig9"))
    with pytest.raises(ValueError, match="directions"):
        study.Budget(directions=(45.0,))
    with pytest.raises(ValueError, match="reruns"):
        study.Budget(reruns=0)


@pytest.mark.parametrize("flag,exists,expect", [(None, True, False), (None, False, True), ("", False, True),
                                                ("0", False, False), ("1", True, True)])
def test_run_now(flag, exists, expect):
    assert study.run_now(flag, exists) is expect
    with pytest.raises(ValueError, match="MJXGAIT_RUN"):
        study.run_now("yes", True)


def test_save_runs_merges_atomically(tmp_path):
    path = tmp_path / "sub" / "runs.npz"
    assert study.load_runs(path) == {}
    study.save_runs(path, {"a": np.arange(3), "b": np.float64(1.5)})
    study.save_runs(path, {"b": np.float64(2.5), "c": np.array("x")})
    r = study.load_runs(path)
    assert sorted(r) == ["a", "b", "c"] and float(r["b"]) == 2.5 and r["a"].tolist() == [0, 1, 2]

    class Bad:
        def __array__(self, *a, **k):
            raise RuntimeError("no")

    with pytest.raises(RuntimeError):
        study.save_runs(path, {"d": Bad()})
    assert sorted(study.load_runs(path)) == ["a", "b", "c"]
    assert [p.name for p in path.parent.iterdir()] == ["runs.npz"]


# --- the fused optimisation (compiles: slow) -------------------------------------------------------

@pytest.mark.slow
def test_fused_run_chunks_match_one_call_and_a_time_budget_labels_the_stop():
    cells = [study.Cell("a", 4, "full", 0.0, 2), study.Cell("b", 5, "k_random", 90.0, 1, 0.1, keep_all=True)]
    one = study.fused_run(cells, iterations=3, duration=0.3, chunk=3)
    chunked = study.fused_run(cells, iterations=3, duration=0.3, chunk=1)
    for c in "ab":
        np.testing.assert_allclose(one[c]["best"], chunked[c]["best"], rtol=1e-6)
        assert np.all(np.diff(one[c]["best"], axis=1) >= 0)  # best-ever never decreases
    assert one["a"]["evaluations"].tolist() == [4, 8, 12] and one["b"]["all_x"].shape == (1, 3, 5, 22)
    np.testing.assert_allclose(one["b"]["best_f"], one["b"]["all_f"].reshape(-1).max(), rtol=1e-6)
    stopped = study.fused_run(cells, iterations=3, duration=0.3, chunk=1, time_budget_s=1e-3)
    assert stopped["_iterations"] == 1 and stopped["a"]["best"].shape == (2, 1)


# --- the evaluation plan ---------------------------------------------------------------------------

def _best_runs(seeds=3):
    rng = np.random.default_rng(0)
    r = {}
    for d in DIRECTIONS:
        r[f"dir{d:g}_best_x"] = rng.uniform(space().full_lower, space().full_upper, (seeds, 22)).astype(np.float32)
        r[f"dir{d:g}_best_f"] = rng.uniform(0, 100, seeds).astype(np.float32)
    return r


def test_evaluation_plan_groups():
    b = study.budget("smoke")
    runs = _best_runs()
    walks, noise, groups = study.evaluation_plan(b, runs, jax.random.PRNGKey(0))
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
    cx, cf = study.top_candidates(x, f, 3)
    np.testing.assert_array_equal(cf, [[9.0, 7.0, 5.0], [8.0, 4.0, 3.0]])
    np.testing.assert_array_equal(cx[0, 0], x[0, 0, 1]) and np.testing.assert_array_equal(cx[1, 1], x[1, 1, 1])
    with pytest.raises(ValueError, match="top_candidates"):
        study.top_candidates(x, f, 5)
    r = _robust_runs()
    r["dir90_robust_mean"], r["dir90_robust_f"] = np.array([1.0, 50.0, 2.0]), np.array([90.0, 10.0, 80.0])
    seed = 1  # the highest re-walk mean, not the highest noisy optimisation fitness
    np.testing.assert_array_equal(study.reported_best(r, 90.0), r["dir90_robust_x"][seed])
    assert study.reported_best_fitness(r, 90.0) == pytest.approx(float(r["dir90_robust_f"][seed]))
    old = _best_runs()  # runs before issue 40: the single noisy maximum
    np.testing.assert_array_equal(study.reported_best(old, 0.0), old["dir0_best_x"][np.argmax(old["dir0_best_f"])])
    assert study.run_margin(r, 90.0) == 10.0 and study.run_margin(old, 90.0) == 5.0  # stored margin, else MARGIN_MM


def test_evaluation_plan_walks_the_robust_bests_with_the_runs_margins():
    b = study.budget("smoke")
    r = _robust_runs()
    walks, noise, groups = study.evaluation_plan(b, r, jax.random.PRNGKey(0))
    w = walks[groups["rerun_90"]]
    np.testing.assert_array_equal(w[0, :22], study.reported_best(r, 90.0))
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
    t3 = study.table3_per_seed(r)
    assert t3[0.0]["median"] == pytest.approx(0.9, abs=0.02) and t3[0.0]["ci"][0] < 0.9 < t3[0.0]["ci"][1]
    v = {x.claim.id: x.verdict for x in study.claim3_verdicts(r)}
    assert v["3 (0°)"] == "holds" and v["3 (90°)"] == "fails"
    assert "per seed" in study.claim3_verdict(r) and "| 90° | 9 |" in study.table3_per_seed_markdown(t3)


@pytest.mark.slow
def test_select_part_rewalks_the_top_candidates(tmp_path):
    b = study.budget("smoke")
    rng = np.random.default_rng(4)
    runs = {"duration": np.float64(1.0), "directions": np.array([0.0]), "margins": np.array([20.0]),
            "dir0_best": np.zeros((1, 2)), "dir0_all_f": rng.uniform(0, 9, (1, 2, 3)),
            "dir0_all_x": np.repeat(table2(0)[None, None, None], 6, 2).reshape(1, 2, 3, 22)}
    rec = study.select_part(b, runs, jax.random.PRNGKey(0), "test", log=lambda m: None)
    assert rec["sel0_walks"].shape == (1, b.top_candidates, b.select_walks)
    pick = int(np.argmax(rec["sel0_walks"].mean(2)[0]))
    assert rec["dir0_robust_mean"][0] == pytest.approx(rec["sel0_walks"][0, pick].mean())
    assert rec["dir0_robust_f"][0] == rec["sel0_f"][0, pick] == np.sort(runs["dir0_all_f"].ravel())[::-1][pick]


def test_margin_at_and_nearest_axis():
    assert study.margin_at(0.0) == 20.0 and study.margin_at(90.0) == 5.0 and study.margin_at(-90.0) == 5.0
    assert study.margin_at(45.0) == 15.0 and study.margin_at(22.5) == pytest.approx(17.5)
    assert study.margin_at(67.5) == pytest.approx(10.0) and study.margin_at(-135.0) == 10.0
    assert [study.nearest_axis(a) for a in (22.5, 67.5, -22.5, -67.5, 170.0)] == [0.0, 90.0, 0.0, -90.0, 180.0]


def test_perturb_moves_only_free_parameters_within_bounds():
    x = table2(0)
    p = study.perturb(jax.random.PRNGKey(1), x, 50, 0.05)
    sp = space()
    const = sp.full_lower == sp.full_upper
    np.testing.assert_array_equal(p[:, const], np.repeat(x[None, const], 50, 0))
    assert np.all(p >= sp.full_lower) and np.all(p <= sp.full_upper)
    rel = (p - x)[:, ~const] / (sp.full_upper - sp.full_lower)[~const]
    assert 0.03 < rel.std() < 0.06


# --- analysis on hand-made arrays --------------------------------------------------------------------

def _study_runs(seeds, shift=0.0, iterations=25):
    """A hand-made stored 2 x 2 study: every cell ~ N(100, 10) per seed, full-20 shifted by ``shift``."""
    rng = np.random.default_rng(5)
    r = {"study_cells": np.array(["full-12", "k_random-12", "full-20", "k_random-20"])}
    for name, size in [("full-12", 12), ("k_random-12", 12), ("full-20", 20), ("k_random-20", 20)]:
        final = rng.normal(100 + (shift if name == "full-20" else 0.0), 10, seeds)
        e = size * np.arange(1, iterations + 1)
        frac = np.minimum(1.0, e / 150.0)  # reaches its final value at 150 evaluations
        r[f"study_{name}_best"] = final[:, None] * frac[None]
        r[f"study_{name}_evaluations"] = e
    return r


def test_claim1_equal_evaluations_and_verdicts():
    c = study.claim1(_study_runs(30))
    assert c["evals_last"] == 300 and c["converged"] == pytest.approx(1.0)
    assert all(v["last"]["p_other_better"] > 0.05 for v in c["cells"].values())
    assert "holds" in study.claim1_verdict(c)
    worse = study.claim1(_study_runs(30, shift=20.0))  # full-20 two sd better at equal evaluations
    assert worse["cells"]["full-20"]["last"]["p_other_better"] < 1e-4
    assert "not reproduced: full-20" in study.claim1_verdict(worse)
    assert "inconclusive" in study.claim1_verdict(study.claim1(_study_runs(8)))
    # equal evaluations: at 200 evaluations a 20-particle cell has run 10 iterations, not 25
    np.testing.assert_array_equal(study.best_at(np.arange(50).reshape(2, 25), 20 * np.arange(1, 26), 200),
                                  [9, 34])


def test_rising_swarm_mean_and_forward_claim():
    mean = np.tile(np.arange(25.0), (10, 1)) + np.random.default_rng(0).normal(0, 0.5, (10, 25))
    r = study.rising(mean)
    assert r["median_rho"] > 0.9 and r["p"] < 0.01
    flat = study.rising(np.random.default_rng(1).normal(0, 1, (10, 25)))
    assert abs(flat["median_rho"]) < 0.3 and flat["p"] > 0.05
    runs = {"dir0_best": np.maximum.accumulate(mean, 1), "dir0_mean": mean, "dir0_best_f": mean.max(1),
            "dir0_iteration_best": mean}
    speed = dict(measured=16.0, commanded=18.0, top_mm=180.0, T=1.0)
    assert "holds" in study.claim2_verdict(runs, speed)
    assert "partly" in study.claim2_verdict(runs, dict(speed, measured=30.0))


def test_claim3_mean_over_best_and_noise_curve():
    runs = {"dir0_best_f": np.array([100.0, 150.0]), "eval_rerun_0": np.full(30, 135.0), "eval_reruns": np.int64(30),
            "noise_deg": np.float64(0.1), "dir0_best": np.zeros((2, 3)),
            "eval_noise_best0_0": np.full(30, 150.0), "eval_noise_best0_0.5": np.full(30, 75.0)}
    assert study.claim3(runs) == {0.0: pytest.approx(0.9)}
    v = study.claim3_verdict(runs)
    assert "holds" in v and "0° 0.90" in v and "0.5°: 0.50" in v
    assert list(study.noise_curve(runs)) == [("best0", 0.0), ("best0", 0.5)]
    runs["eval_rerun_0"] = np.full(30, 60.0)
    assert "not reproduced" in study.claim3_verdict(runs)
    assert study.cv([1.0, 1.0, 1.0]) == 0.0 and study.cv([0.0, 0.0]) == np.inf


def test_bounds_and_cluster_spread():
    sp = space()
    x = np.repeat(table2(0)[None], 4, 0)
    assert study.on_bound_share(x) == 0.0
    assert study.on_bound_share(np.repeat(table2(90)[None], 2, 0)) == pytest.approx(4 / 14)  # the paper's 90 deg set
    assert study.PAPER_ON_BOUND == pytest.approx(study.on_bound_share(np.stack([table2(0), table2(90)])))
    rng = np.random.default_rng(0)
    wide = rng.uniform(sp.full_lower, sp.full_upper, (2, 25, 12, 22))
    f = rng.uniform(0, 1, (2, 25, 12))
    assert study.cluster_spread(wide, f) == pytest.approx([0.29, 0.29], abs=0.05)
    tight = wide.copy()
    best = np.argsort(f.reshape(2, -1), axis=1)[:, ::-1][:, :30]
    for s in range(2):
        flat = tight[s].reshape(-1, 22)
        flat[best[s]] = table2(0)
        tight[s] = flat.reshape(25, 12, 22)
    assert np.all(study.cluster_spread(tight, f) < 1e-6)


def test_robustness_and_omni_verdicts():
    runs = {"dir0_best": np.zeros((1, 2)), "dir0_best_f": np.array([100.0]), "eval_alone_0": np.array([90.0]),
            "eval_perturb_0": np.r_[np.full(6, 90.0), np.full(4, 10.0)], "eval_perturb_frac": np.float64(0.01)}
    rob = study.robustness(runs)
    assert rob[0.0]["collapse"] == pytest.approx(0.4) and rob[0.0]["median"] == 90.0
    assert "0° 40 %" in study.robustness_verdict(rob, 0.01)
    table = study.robustness_markdown(rob, ("mjx", {0.0: 88.5})).splitlines()
    assert "alone (mjx)" in table[0] and "| 88.5 |" in table[2]
    assert study.run_backend({"eval_device": np.array("1 x cpu (jax backend cpu), 2 CPU cores")}) == "native"
    assert study.run_backend({"eval_device": np.array("1 x H100 (jax backend gpu)"), "eval_backend": np.array("mjx")}) == "mjx"
    om = {"eval_omni": np.array([22.5]), "eval_omni_22.5": np.full(5, 50.0) + np.arange(5),
          "eval_omninear_22.5": np.full(5, 10.0) + np.arange(5)}
    res = study.omni(om)
    assert res[22.5]["p"] < 0.05 and "holds" in study.omni_verdict(res)
    om["eval_omni_22.5"] = np.zeros(5)
    assert "not reproduced" in study.omni_verdict(study.omni(om))


# --- the committed runs and the README -----------------------------------------------------------------

def test_stored_runs_are_their_budget():
    r = _stored()
    b = study.budget(str(r["budget"]) if "budget" in r else "paper")
    assert float(r["duration"]) == b.duration == 20.0 and int(r["study_seeds"]) == b.study_seeds
    assert int(r["seeds"]) == b.seeds and float(r["noise_deg"]) == b.noise_deg
    if b.study_seeds:
        assert r["study_full-12_best"].shape == (b.study_seeds, int(r["study_iterations"]))
    assert r["dir0_best"].shape == (b.seeds, int(r["iterations"])) and r["eval_rerun_0"].shape == (b.reruns,)


def readme_numbers(r: dict) -> dict[str, str]:
    """The numbers the README's niehaus2007 section quotes, recomputed from the stored runs (formatted)."""
    c1 = study.claim1(r)
    out = {}
    if c1:
        out["full-12 median"] = f"{c1['median_last']:.0f} cm"
        for name, v in c1["cells"].items():
            out[f"{name} median"] = f"{v['last']['median']:.0f}"
            out[f"{name} p"] = f"p = {v['last']['p_other_better']:.2f}"
        out["converged"] = f"{100 * c1['converged']:.0f} %"
    for d in study.stored_directions(r):
        out[f"best {d:g}"] = f"{float(np.max(r[f'dir{d:g}_best_f'])):.0f} cm"
    for d, v in study.claim3(r).items():
        out[f"ratio {d:g}"] = f"{v:.2f}"
    for a, v in study.omni(r).items():
        out[f"omni {a:g}"] = f"{np.mean(v['interp']):.0f} vs {np.mean(v['near']):.0f} cm"
    for d, v in study.robustness(r).items():
        if np.isfinite(v["collapse"]):
            out[f"collapse {d:g}"] = f"{100 * v['collapse']:.0f} %"
    return out


def test_readme_quotes_the_stored_runs():
    r = _stored()
    section = _readme_section()
    missing = {k: v for k, v in readme_numbers(r).items() if v not in section}
    assert not missing, f"README niehaus2007 section lacks (recomputed from the runs file): {missing}"
    device = str(r["optimise_device"])
    if "cpu" in device:
        assert "2-core CPU" in section
    else:
        assert re.search(r"H100|H200", section)
    if int(r["iterations"]) < int(r["planned_iterations"]):
        assert "shortened" in section


# --- claim 1 on the study layer (mjxgait.papers.niehaus2007.claim1) --------------------------------------------

def test_claim1_arms_are_the_paired_2x2_cells_and_the_margin_is_fixed():
    from mjxgait.papers.niehaus2007 import claim1
    a = claim1.arms(claim1.BUDGETS["cpu"])
    assert [x.name for x in a] == ["full-12", "krandom-12", "full-20", "krandom-20"]
    assert {x.seeds for x in a} == {10} and {x.key for x in a} == {claim1.KEY}  # paired seeds
    assert [(x.overrides["swarm_size"], x.overrides["topology"]) for x in a] == list(claim1.CELLS)
    assert all(x.overrides["duration"] == 20.0 and x.overrides["noise_deg"] == 0.0 for x in a)
    assert claim1.BUDGETS["paper"].seeds == 30 and claim1.CLAIM_1A.margin == claim1.MARGIN_CM == 15.0
    assert claim1.CLAIM_1A.test == "noninferiority" and claim1.CLAIM_1B.test == "noninferiority"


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
    from mjxgait.papers.niehaus2007 import claim1
    rng = np.random.default_rng(0)
    seeds = 12
    climb = lambda top, its: np.sort(rng.uniform(0, 1, (seeds, its)), axis=1) * top[:, None]  # noqa: E731
    top = rng.uniform(200, 260, seeds)
    b12 = climb(top, 25)
    b12[:, 15:] = b12[:, 15:16]  # full-12 flat after 192 evaluations (16 iterations of 12: the last within 200)
    far = np.tile(np.linspace(0, 100, 25), (seeds, 1))  # a much worse cell
    out = _claim1_folder(tmp_path, {"full-12": b12, "krandom-12": b12 - 1.0, "full-20": far})
    v = {x.claim.id: x for x in claim1.verdicts(out)}
    assert v["1a (krandom-12)"].verdict == "holds"  # 1 cm worse: within the 15 cm margin
    assert v["1a (full-20)"].verdict == "holds"  # full-12 far better
    assert v["1a (krandom-20)"].verdict == "not testable" and "not finished" in v["1a (krandom-20)"].why
    assert v["1b"].verdict == "holds" and v["1b"].numbers["median_200"] == pytest.approx(v["1b"].numbers["median_300"])
    # the 20-particle arm is read at 300 evaluations (its iteration 15), not at its end
    np.testing.assert_array_equal(claim1.best_at({"best": far, "evaluations": np.tile(20.0 * np.arange(1, 26), (seeds, 1))},
                                                 300), far[:, 14])
    worse = _claim1_folder(tmp_path / "w", {"full-12": b12 - 60.0, "krandom-12": b12})  # 60 cm worse: beyond 15
    assert {x.claim.id: x.verdict for x in claim1.verdicts(worse)}["1a (krandom-12)"] == "fails"
    assert claim1.seeds_needed() is None or claim1.seeds_needed() > 30  # 15 cm of a ~140 cm pair sd: hundreds


ROBUST = ROOT / "notebooks" / "niehaus2007_robust_runs.npz"


def test_readme_quotes_the_robust_bests():
    """Issue 40: the stored runs with the select part and the per-seed Table III (the README's numbers)."""
    if not ROBUST.exists():
        pytest.skip("no robust-best runs stored")
    r = study.load_runs(ROBUST)
    section = _readme_section()
    missing = [f"{d:g}° {v:.1f}" for d, (alone, mean, _) in study.robust_best_check(r).items()
               for v in (alone, mean) if f"{v:.1f}" not in section]
    missing += [f"{d:g}° median {t['median']:.2f}" for d, t in study.table3_per_seed(r).items()
                if f"{t['median']:.2f}" not in section]
    assert not missing, f"README niehaus2007 section lacks (recomputed from {ROBUST.name}): {missing}"
    assert int(r["select_top"]) >= 5 and int(r["select_walks"]) >= 5  # issue 40: >= 5 re-walks of the top candidates


@pytest.mark.slow
def test_evaluation_in_chunks_walks_the_numbers_of_one_batch():
    from mjxgait import robots
    from mjxgait.papers.niehaus2007 import walk_evaluate, walk_simulator, walk_vector
    sim_ = walk_simulator(robots.load("kondo_khr1"), 1.0, "native")
    walks = np.asarray(walk_vector(np.repeat(table2(0)[None], 3, 0), 0.0))
    noise = np.array([0.0, 0.5, 0.5], np.float32)
    one = np.asarray(walk_evaluate(sim_, jax.random.PRNGKey(3), walks, noise))
    chunked = study.evaluate_in_chunks(sim_, jax.random.PRNGKey(3), walks, noise, chunk=2)
    np.testing.assert_allclose(chunked, one, atol=1e-5)  # the same walks (float32 rounding of the score only)
    assert one[1] != one[2]  # the two noisy walks differ: the chunks did not reuse offsets
