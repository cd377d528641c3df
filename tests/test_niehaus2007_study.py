"""niehaus2007 study functions (mjxgait.papers.niehaus2007.study): budgets, the runs file, and the notebook's
analysis (Table II/III, bounds, cluster, verdicts) on small hand-made arrays and the committed runs file. No
simulation, no Jupyter kernel."""

import pathlib

import numpy as np
import pytest

from mjxgait.papers.niehaus2007 import gait, space, study

ROOT = pathlib.Path(__file__).resolve().parent.parent
STORED = ROOT / "notebooks" / "niehaus2007_runs.npz"
N_FREE = len(gait.NIEHAUS2007_FREE)


def _study(f12_final=10.0, other_final=9.0, at200=9.5, iterations=25):
    """A hand-made 2 x 2 study: 3 seeds, full-12 reaching ``at200`` by 200 evaluations and ``f12_final`` at the end."""
    out = {}
    for name, size in [("full-12", 12), ("k_random-12", 12), ("full-20", 20), ("k_random-20", 20)]:
        e = size * np.arange(1, iterations + 1)
        final = f12_final if name == "full-12" else other_final
        b = np.where(e <= 200, at200 if name == "full-12" else final, final)
        out[name] = (np.tile(b.astype(np.float32), (3, 1)), e)
    return out


# --- budgets and switches -------------------------------------------------------------------------

def test_paper_budget_is_the_budget_of_the_stored_runs():
    b, r = study.BUDGETS["paper"], study.load_runs(STORED)
    for d in b.directions:
        t = f"dir{d:g}"
        assert (int(r[t + "_seeds"]), int(r[t + "_iterations"]), float(r[t + "_duration"])) == (b.seeds, b.iterations, b.duration)
    assert (int(r["study_seeds"]), int(r["study_iterations"]), float(r["study_duration"])) == \
        (b.study_seeds, b.study_iterations, b.study_duration)
    assert r["dir0_rerun"].shape == (b.reruns,) and float(r["rerun_noise_deg"]) == b.noise_deg
    assert int(r["robust0_trials"]) == b.trials and set(b.parts) == set(study.PARTS)


def test_smoke_budget_is_tiny_and_skips_the_study():
    b = study.budget("smoke")
    assert b.iterations * b.seeds <= 2 and b.directions == (0.0,) and "study" not in b.parts
    assert study.budget(None) is study.budget("") is study.BUDGETS["paper"]
    with pytest.raises(ValueError, match="smoke"):
        study.budget("tiny")
    with pytest.raises(ValueError, match="parts"):
        study.Budget(parts=("directions", "fig9"))
    with pytest.raises(ValueError, match="directions"):
        study.Budget(directions=(45.0,))


@pytest.mark.parametrize("flag,exists,expect", [(None, True, False), (None, False, True), ("", False, True),
                                                ("0", False, False), ("1", True, True)])
def test_run_now(flag, exists, expect):
    assert study.run_now(flag, exists) is expect


def test_run_now_rejects_other_values():
    with pytest.raises(ValueError, match="MJXGAIT_RUN"):
        study.run_now("yes", True)


# --- the runs file --------------------------------------------------------------------------------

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
    assert sorted(study.load_runs(path)) == ["a", "b", "c"]  # the old file is intact
    assert [p.name for p in path.parent.iterdir()] == ["runs.npz"]  # no temporary file left


# --- reading the runs -----------------------------------------------------------------------------

def _runs(best_f0=(5.0, 30.0), best_f90=(12.0,)):
    rng = np.random.default_rng(0)
    r = {}
    for d, fs in [(0.0, best_f0), (90.0, best_f90)]:
        t = f"dir{d:g}"
        x = rng.uniform(space().full_lower, space().full_upper, (len(fs), 22)).astype(np.float32)
        r.update({t + "_best": np.zeros((len(fs), 4)), t + "_best_f": np.array(fs, np.float32), t + "_best_x": x})
    return r


def test_stored_directions_and_best_sets():
    r = _runs()
    assert study.stored_directions(r) == [0.0, 90.0]
    best, bestf = study.best_sets(r, [0.0, 90.0])
    np.testing.assert_array_equal(best[0.0], r["dir0_best_x"][1])  # the seed with 30 cm, not the first
    assert bestf == {0.0: 30.0, 90.0: 12.0}
    assert study.study_curves(r) == {}


def test_table2_markdown_lists_every_free_parameter_and_the_fitness():
    r = _runs()
    best, bestf = study.best_sets(r, [0.0, 90.0])
    text = study.table2_markdown(best, bestf, space().full_lower, space().full_upper)
    rows = text.splitlines()
    assert len(rows) == 2 + N_FREE + 1 and rows[0].endswith("ours 0° | ours 90° |")
    assert rows[2].startswith("| stepDuration | 1000 … 2000 | 1399.52 | 1154.03 | ")
    assert rows[-1] == "| **fitness (cm)** | | 150 | 96 | 30.0 | 12.0 |"


def test_bounds_counts_entries_within_one_percent_of_a_border():
    lo, hi = np.asarray(space().lower), np.asarray(space().upper)
    x = np.tile(np.asarray(space().full_lower, np.float32), (2, 1))
    idx = [list(gait.NIEHAUS2007_NAMES).index(n) for n in gait.NIEHAUS2007_FREE]
    x[:, idx] = 0.5 * (lo + hi)  # every free parameter mid-range
    x[0, idx[0]] = lo[0] + 0.005 * (hi[0] - lo[0])  # set 0: stepDuration within 1 % of its lower bound
    x[1, idx[2]] = hi[2]  # set 1: stepOriginY on its upper bound
    x[1, idx[3]] = lo[3] + 0.02 * (hi[3] - lo[3])  # 2 %: not on the bound
    bd = study.bounds(x, lo, hi)
    assert bd.on_lower[0] == 0.5 and bd.on_upper[2] == 0.5 and bd.on_lower[3] == 0.0
    assert bd.on_bound == pytest.approx(2 / (2 * N_FREE))
    assert "stepDuration on its lower bound (1000 ms) in 50 %" in study.bounds_line(bd)
    assert "| stepOriginY | 0 % | 50 % |" in study.bounds_markdown(bd)


def test_table3_markdown_mean_sd_and_ratio():
    f = np.array([90.0, 100.0, 110.0], np.float32)
    text = study.table3_markdown({0.0: f, 90.0: np.array([40.0], np.float32)}, {0.0: 125.0, 90.0: 50.0})
    rows = text.splitlines()
    assert rows[2] == "| 0° | 140.1 | 12.027 | 100–152 | 125.0 | 100.0 | 10.0 | 90.0–110.0 | 0.80 |"  # sd with ddof 1
    assert rows[3].split(" | ")[6] == "0.0"  # one re-run: sd 0


def test_cluster_lines_spread_of_the_better_half():
    idx = [list(gait.NIEHAUS2007_NAMES).index(n) for n in gait.NIEHAUS2007_FREE]
    lo, hi = np.zeros(N_FREE), np.ones(N_FREE)
    x = np.zeros((6, 22), np.float32)
    x[:, idx] = 0.5
    x[:3, idx[1]] = [0.1, 0.5, 0.9]  # the better three spread only in stepOriginX
    x[3:, idx] = np.random.default_rng(0).uniform(size=(3, N_FREE))  # the worse three anywhere
    r = {"dir0_best_x": x, "dir0_best_f": np.array([9, 8, 7, 1, 2, 3], np.float32),
         "dir90_best_x": x[:2], "dir90_best_f": np.ones(2, np.float32)}
    lines = study.cluster_lines(r, [0.0, 90.0], lo, hi)
    assert lines[0] == "     0 deg: spread of the better half of the best sets, median over parameters 0.00 (uniform: 0.29); " \
                       "narrowest stepDuration 0.00"
    assert lines[1] == "90 deg: 2 seed(s): too few best sets for a spread"


# --- verdicts -------------------------------------------------------------------------------------

def test_claim1_holds_partly_and_undecided():
    assert ": holds — median final best full-12 10.0 cm vs k_random-12 9.0" in study.claim1_verdict(_study(), 3, 25, 3.0)
    assert "95 % of its final median at 200 evaluations" in study.claim1_verdict(_study(), 3, 25, 3.0)
    assert ": partly —" in study.claim1_verdict(_study(at200=5.0), 3, 25, 3.0)  # as good, but slow
    assert ": partly —" in study.claim1_verdict(_study(f12_final=8.0, at200=8.0), 3, 25, 3.0)  # fast, but behind
    assert ": not reproduced —" in study.claim1_verdict(_study(f12_final=8.0, at200=2.0), 3, 25, 3.0)
    short = study.claim1_verdict(_study(iterations=10), 3, 10, 3.0)  # full-12 ends at 120 evaluations
    assert "undecided at this budget (full-12 as good as the rest" in short and "ends at 120 evaluations" in short


def test_claim2_needs_a_rising_mean_and_the_speed():
    best, mean = np.full((2, 3), 100.0), np.array([[10.0, 50, 90], [20, 60, 80]])
    assert "(rising); top speed 20.0 cm/s measured vs ~17: holds" in study.claim2_verdict(best, mean, 120.0, 20.0, 124.0)
    assert ": partly" in study.claim2_verdict(best, mean, 120.0, 40.0, 124.0)
    assert "(not rising)" in study.claim2_verdict(best, mean[:, ::-1], 120.0, 20.0, 124.0)


def test_claim3_ratio_thresholds():
    reruns = {0.0: np.array([90.0, 90.0]), 90.0: np.array([20.0, 20.0])}
    assert "mean/best 0° 0.90, 90° 0.20" in study.claim3_verdict(reruns, {0.0: 100.0, 90.0: 100.0}, 1.0)
    assert ": partly." in study.claim3_verdict(reruns, {0.0: 100.0, 90.0: 100.0}, 1.0)
    assert ": holds." in study.claim3_verdict(reruns, {0.0: 100.0, 90.0: 22.0}, 1.0)
    assert "not reproduced" in study.claim3_verdict(reruns, {0.0: 200.0, 90.0: 100.0}, 1.0)


def test_claim4_directions_and_omni_verdicts():
    assert ": holds." in study.claim4_verdict(0.04) and "not reproduced" in study.claim4_verdict(0.05)
    assert study.directions_verdict({0.0: 30.0, 90.0: 25.0}).endswith("every optimised direction moves its way")
    assert "did not move" in study.directions_verdict({0.0: 30.0, 90.0: 15.0})
    square = {"legs": np.array([[30.0, 1], [1, 10], [-20, 0], [2, -10]]), "fallen": False, "heading": 10.0}
    assert "4 of 4" in study.omni_verdict(square) and "(holds;" in study.omni_verdict(square)
    assert "(partly;" in study.omni_verdict({**square, "fallen": True})
    assert "3 of 4" in study.omni_verdict({**square, "legs": square["legs"] * [[1, 1], [1, 1], [-1, 1], [1, 1]]})


def test_summary_of_the_stored_runs():
    """The committed runs file's verdicts that need no simulation (claims 1, 3, 4, the controls)."""
    r = study.load_runs(STORED)
    dirs = study.stored_directions(r)
    _, bestf = study.best_sets(r, dirs)
    bd = study.bounds(study.pooled_best_x(r, dirs), space().lower, space().upper)
    text = study.summary(r, bestf, bd, speed={"measured": 24.3}, table2_cm=124.3)
    assert text.startswith("### Summary\n- **Claim 1 (full-12 at least as good, converges in ~200 evaluations)**: partly "
                           "— median final best full-12 6.9 cm vs k_random-12 6.9, full-20 7.8, k_random-20 7.7; "
                           "full-12 has 94 % of its final median at 200 evaluations (50 seeds per cell")
    assert "mean/best 0° 0.43, 90° 0.47, 180° 0.14, -45° 0.34, -135° 0.17" in text
    assert "best (trial mean) 137.5 cm, re-runs 36.0 +- 52.7 cm (min 0, max 142); mean / best 0.26." in text
    assert "14 % of the best-set entries lie on a bound" in text and "best 248 cm, fallen: False" in text
    assert "0° 257 cm, 90° 84 cm, 180° 90 cm, -45° 174 cm, -135° 114 cm" in text and "Omni" not in text
