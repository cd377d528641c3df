"""The hornby2005 study (mjxgait/papers/hornby2005/: study.py's budgets, steps and claims, records.py, the
analysis of analysis.py): the budgets, the study folder read back, the claims' statistics, tables and verdicts, on
small hand-made arrays and the stored study folder notebooks/hornby2005/ (no simulation, no Jupyter kernel)."""

import pathlib

import nbformat
import numpy as np
import pytest

from mjxgait.config import ConfigError
from mjxgait.papers.hornby2005 import analysis as A
from mjxgait.papers.hornby2005 import records, steps, study
from mjxgait.study import Step, presets
from mjxgait.study import arms as arms_

ROOT = pathlib.Path(__file__).resolve().parent.parent
STORED = ROOT / "notebooks" / "hornby2005"
#: the decisive study folder (the ``cpu`` budget), which the page's block and the notebook are made from
DECISIVE = ROOT / A.DECISIVE
NOTEBOOK = ROOT / "notebooks" / "hornby2005.ipynb"


def _run(best, evaluations, filled_t=None, population=3):
    """A hand-made run: per-iteration best so far and counted evaluations, (seeds, iterations)."""
    best = np.asarray(best, np.float32)
    return {"best": best, "evaluations": np.asarray(evaluations, np.int32),
            "filled_t": np.full(best.shape, population, np.int32) if filled_t is None else np.asarray(filled_t, np.int32),
            "population": np.int64(population)}


def test_budget_presets_are_the_stored_runs_budgets():
    """"paper" is what every experiment of the stored study folder records (its seeds, walk, EA, evaluations
    budget and loop length); the steps are the budget record, the five experiments, Table VI and the batch
    comparison where the budget has one; bad presets and names are refused by name."""
    paper = study.budget("paper")
    assert study.budget() == study.budget("") == paper and study.STUDY.default == "paper"
    exps = A.experiment_runs(records.load_runs(STORED))
    for e in A.EXPS:
        d, p = exps[A.SHORT[e]], paper.part(e)
        assert d["best"].shape[0] == p["seeds"] and int(d["evaluations_budget"]) == p["evaluations"], e
        assert (float(d["duration"]), float(d["switch_s"]), int(d["trials"]), int(d["population"]), int(d["batch"])) == (
            p["duration"], p["switch_s"], p["trials"], p["population"], p["batch"]), e
        ov = steps.overrides(p["duration"], p["switch_s"], p["trials"], p["population"], p["batch"], p["evaluations"])
        assert int(d["iterations"]) == ov["iterations"], e
        assert bool(d["gain_dip"]) == ("ers110" in e or paper.openr_gain_dip), e
    assert steps.iterations_for(40, 12, 4) == 8 and steps.iterations_for(500, 30, 10) == 44
    for s in study.steps(paper)[1:6]:  # each experiment step's params are what its stored run records
        d = exps[s.name]
        assert (s.params["seeds"], s.params["evaluations"], s.params["gain_dip"]) == (
            d["best"].shape[0], int(d["evaluations_budget"]), bool(d["gain_dip"])), s.name
    names = [s.name for s in study.steps(paper)]
    assert names == ["budget", *A.SHORT.values(), "table6", "batch"]
    smoke = study.budget("smoke")
    assert [s.name for s in study.steps(smoke)] == [*names[:6], "falls", "table6"]  # claim 6's falls, no batch comparison
    assert steps.overrides(0.3, 0.2, 1, 6, 2, smoke.ers_evaluations) == dict(duration=0.3, switch_s=0.2, trials=1,
                                                                           population=6, batch=2, iterations=2)
    assert study.budget("full").part("openr-pace")["seeds"] == 100 and study.budget("full").ers_seeds == 10
    assert study.budget("gpu330").part("openr-trot")["evaluations"] == 330
    with pytest.raises(ConfigError, match="unknown hornby2005 budget"):
        study.budget("huge")
    with pytest.raises(ConfigError, match="ers_seeds"):
        presets(study.Budget, bad={"ers_seeds": 0})
    with pytest.raises(ConfigError, match="only"):  # parts run as steps of a resumed study folder now
        presets(study.Budget, bad={"only": ("ers110",)})
    assert study.STUDY.walks("smoke") < study.STUDY.walks("tiny") < study.STUDY.walks("paper")


def _fake_step(inputs: dict, *, value: float) -> dict:
    """A step of the hand-made study folder below: its arrays."""
    return {"best": np.full((2, 3), value, np.float32), "device": np.array("cpu")}


def _fake_budget(inputs: dict, *, value: float) -> dict:
    return {"device": np.array("here"), "duration": np.float64(value), "trials": np.int64(3), "population": np.int64(30),
            "batch": np.int64(10), "evaluations_budget": np.int64(40), "ers_evaluations_budget": np.int64(500)}


def _fake_batch(inputs: dict, *, value: float) -> dict:
    return {"batch1/best": np.zeros((2, 3)), "batchB/best": np.ones((2, 3))}


def test_records_key_a_study_folder_as_the_flat_record_and_old_runs_fall_back_to_the_top_level(tmp_path):
    """Every step's arrays keyed as the earlier runs file: the budget step's at the top level, an experiment's
    under its name, the batch comparison's by its own keys; a field an experiment lacks falls back to the top
    level (``ers_evaluations_budget`` for an ERS-110 run)."""
    out = tmp_path / "study"
    items = [Step("budget", _fake_budget, {"value": 7.0})]
    items += [Step(n, _fake_step, {"value": float(i)}) for i, n in enumerate(A.SHORT.values())]
    items.append(Step("batch", _fake_batch, {"value": 0.0}))
    assert arms_.run(items, out, log=lambda line: None).complete
    back = records.load_runs(out)
    assert str(back["device"]) == "here" and float(back["duration"]) == 7.0
    assert "batch1/best" in back and "batch/batch1/best" not in back and "budget/device" not in back
    np.testing.assert_array_equal(back["openr-trot/best"], np.full((2, 3), 1.0, np.float32))
    assert back["openr-trot/best"].dtype == np.float32
    exps = A.experiment_runs(back)
    assert list(exps) == list(A.SHORT.values())
    assert float(exps["openr-trot"]["duration"]) == 7.0 and str(exps["ers110"]["device"]) == "cpu"
    assert int(exps["openr-trot"]["evaluations_budget"]) == 40 and int(exps["ers110"]["evaluations_budget"]) == 500


def test_at_budget_and_initial_best():
    d = _run([[1, 2, 5, 6], [3, 3, 4, 4]], [[10, 20, 30, 40], [10, 15, 18, 19]],
             filled_t=[[1, 3, 3, 3], [0, 1, 2, 2]])
    # seed 0 first reaches 25 evaluations at iteration 2; seed 1 never does: its last iteration
    np.testing.assert_array_equal(A.at_budget(d, 25), [5.0, 4.0])
    np.testing.assert_array_equal(A.at_budget(d, 10), [1.0, 3.0])
    # seed 0's population first stands complete at iteration 1; seed 1's never
    ib = A.initial_best(d)
    assert ib[0] == 2.0 and np.isnan(ib[1])


def test_comparisons_give_numbers_beside_the_verdicts_and_overall_combines_parts():
    """The fitness statistics beside a verdict carry no verdict word of their own (the study rules decide); their
    Mann-Whitney p is the layer's exact test; a claim of several parts fails where one fails, holds where all hold,
    is not testable where a part is (none failing), else inconclusive."""
    hi, lo = np.arange(10.0, 20.0), np.arange(0.0, 10.0)
    c = A.compare(hi, lo)
    assert c.diff == 10.0 and c.lo > 0 and c.p < 0.05 and not hasattr(c, "verdict")
    assert A.compare(lo, hi).p > 0.99
    # 3 vs 3 seeds: the smallest one-sided p is 1/20 = 0.05 (exact)
    assert A.mwu(np.array([4.0, 5.0, 6.0]), np.array([1.0, 2.0, 3.0])) == pytest.approx(0.05)
    assert np.isnan(A.mwu([1.0, 1.0], [1.0, 1.0])) and np.isnan(A.mwu([1.0], [0.0, 2.0]))
    assert A.fmt(np.nan) == "n/a" and A.fmt(0.0123) == "0.012"
    assert A.diff_ci(hi, lo) == A.diff_ci(hi, lo)  # a fixed bootstrap seed
    from mjxgait.study import Verdict

    v = {w: Verdict(A.C.CLAIM_3, w, "") for w in ("holds", "fails", "inconclusive", "not testable")}
    assert A.overall([v["holds"]] * 4) == "holds"
    assert A.overall([v["holds"], v["fails"], v["not testable"]]) == "fails"
    assert A.overall([v["holds"], v["not testable"]]) == A.overall([v["inconclusive"], v["not testable"]]) == "not testable"
    assert A.overall([v["holds"], v["inconclusive"]]) == "inconclusive"


def test_table6_rows_split_into_regular_obstructed_and_the_paper_gait():
    g, n_s, n_r, n_t = 6, len(A.SURFACES), 3, 3  # 2 regular + 3 obstructed seeds + the Table II gait
    speed = np.broadcast_to(np.arange(g, dtype=np.float32)[:, None, None, None] * 100, (g, n_s, n_r, n_t)).copy()
    fallen = np.zeros((g, n_s, n_r, n_t), bool)
    fallen[0, 1] = True  # the first regular best falls on every trial on the robocup carpet
    runs = {"table6/speed": speed, "table6/fallen": fallen, "table6/score": speed + 1}
    t = A.table6_stats(runs, 2, 3)
    np.testing.assert_array_equal(t.reg[:, 0], [0, 100])
    np.testing.assert_array_equal(t.obs[:, 0], [200, 300, 400])
    np.testing.assert_array_equal(t.paper_gait, [500] * n_s)
    text = A.table6_table(t)
    assert "| office_carpet | 50 (387) | 300 (600) | 500 | 0 % / 0 % |" in text
    assert "| robocup_carpet | 50 (369) | 300 (598) | 500 | 50 % / 0 % |" in text
    assert "regular 51, obstructed 301, Table II gait 501 cm/min" in A.table6_scores_text(t)
    r = A.speed_ratios({"openr-pace": {"best_speed": np.array([510.0, 1020.0])},
                            "openr-trot": {"best_speed": np.array([325.0])},
                            "ers110-seeded": {"best_f": np.array([450.0, 900.0, 1800.0])}}, t)
    assert r == {"pace": 1.0, "trot": 0.5, "ERS-110 regular": 50 / 387, "ERS-110 obstructed": 0.5,
                 "ERS-110 seeded (score)": 1.0}
    text = A.summary({"(1) pace faster than trot on the OPEN-R": "holds", "(4) over 10 m/min": "inconclusive"}, r, {}, "cpu")
    assert "Out of range: ERS-110 regular." in text and "| (4) over 10 m/min | **inconclusive** |" in text


def test_bounds_and_best_table():
    d = {"best_x": np.array([[0.0, 5.0], [10.0, 5.0], [5.0, 9.95]]), "best_f": np.array([1.0, 3.0, 2.0]),
         "lower": np.zeros(2), "upper": np.full(2, 10.0), "init_lower": np.array([1.0, 4.0]),
         "init_upper": np.array([9.0, 6.0]), "names": np.array(["a", "b"])}
    share, parts = A.bound_shares(d)
    assert share == pytest.approx(3 / 6) and parts == ["a low 33 %", "b high 33 %"]
    np.testing.assert_array_equal(A.near_bound(d["best_x"][2], d["lower"], d["upper"]), [False, True])
    t = A.best_table("x", d, [2.0, 5.0], "paper")
    assert t.startswith("**x**, seed 1, score 3 cm/min") and "| a | 1 – 9 | 2 | **10.0** | outside bound |" in t
    assert "- x: 50.0 % — a low 33 %, b high 33 %" in A.bounds_text({"x": d})


def test_on_grid_interpolates_each_seed_within_its_range():
    d = {"evaluations": np.array([[0, 10, 20], [0, 5, 10]]), "pop_best": np.array([[0.0, 10.0, 20.0], [1.0, 2.0, np.nan]]),
         "filled": np.array([3, 3])}
    y = A.on_grid(d, "pop_best", np.array([5.0, 15.0]))
    np.testing.assert_allclose(y[0], [5.0, 15.0])
    assert y[1, 0] == 2.0 and np.isnan(y[1, 1])  # the NaN entry is skipped, 15 lies beyond seed 1's range


def _markdown_outputs(path) -> list[str]:
    nb = nbformat.read(path, as_version=4)
    return [o["data"]["text/markdown"] for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", [])
            if "text/markdown" in o.get("data", {})]


def test_stored_runs_give_the_committed_notebooks_tables_and_verdicts():
    """Every table, claim section and the summary of the committed notebook, recomputed from its
    study folder (the ``cpu8000`` study) by the study's functions (the notebook's own cells are thin calls of them)."""
    runs = records.load_runs(DECISIVE)
    exps = A.experiment_runs(runs)
    t6 = A.table6_stats(runs, exps["ers110"]["best"].shape[0], exps["ers110-obstructed"]["best"].shape[0])
    c1, c2, c3 = A.claim1(exps), A.claim2(t6), A.claim3(exps)
    from mjxgait.papers import hornby2005 as H

    ours = [A.best_table("openr-pace", exps["openr-pace"], H.BEST_OPENR_PACE, "paper best pace"),
            A.best_table("openr-trot", exps["openr-trot"], H.BEST_OPENR_TROT, "paper best trot"),
            A.best_table("ers110-obstructed", exps["ers110-obstructed"], H.BEST_ERS110, "paper best (Table II)"),
            A.bounds_text(exps), A.table6_scores_text(t6), A.table6_table(t6), A.power_text(exps),
            A.claim1_text(exps, c1), A.claim2_text(c2), A.claim3_text(exps, c3, t6),
            A.other_claims_text(exps, runs),
            A.summary(A.all_verdicts(exps, runs, t6), A.speed_ratios(exps, t6), exps, str(runs["device"]))]
    assert ours == _markdown_outputs(NOTEBOOK)
    verdicts = A.all_verdicts(exps, runs, t6)
    assert verdicts["(1) pace faster than trot on the OPEN-R"] == "not testable"  # the world check (world.PACE_WALKS)
    assert "walks backward (-58 to -495 cm/min) on the OPEN-R model" in A.claim1_text(exps, c1)
    assert len(verdicts) == 10 and set(verdicts.values()) <= {"holds", "fails", "inconclusive", "not testable"}


def _openr(speed, f, post=np.arange(0, 700, 50), seeds=10, contact=0.7, rng=None):
    """A hand-made OPEN-R run of ``seeds`` seeds: filled at once, ``post`` evaluations after the fill (default 650, past
    §III's 330 / 600), bests walked alone at ``speed`` (+ noise), stored fitness ``f``, the bests' paw contacts."""
    rng = np.random.default_rng(0) if rng is None else rng
    d = _filled_run(np.tile(np.linspace(300.0, f, post.size), (seeds, 1)), np.tile(post, (seeds, 1)))
    return {**d, "own_speed": speed + rng.normal(0, 20, seeds), "best_f": np.full(seeds, f), "draws": np.full(seeds, 40),
            "evaluations_budget": np.int64(200), "best_foot_contact": np.broadcast_to(contact, (seeds, 4)).copy()}


def test_one_sample_statistic_and_claim5_on_rewalked_speed(monkeypatch):
    """Beside claim 4: per-seed speeds against 1000 cm/min (Wilcoxon, bootstrap interval of the median), no verdict.
    Claim 5 (claims.CLAIM_5) per gait by judge on the re-walked bests against 600: holds above, fails below,
    inconclusive around it; the pace not testable by its world check, either gait where it evolved less than §III."""
    fast = np.linspace(1100.0, 1300.0, 12)
    o = A.one_sample(fast, 1000.0)
    assert o.share == 1.0 and o.lo > 1000 and o.p < 0.05 and o.p_rev > 0.99 and not hasattr(o, "verdict")
    assert A.one_sample(fast - 400.0, 1000.0).p_rev < 0.05  # 700-900: all below
    trot = lambda speed: {"openr-pace": _openr(1100.0, 900.0), "openr-trot": _openr(speed, 700.0)}
    pace5, trot5 = A.verdict_5(trot(700.0))
    assert pace5.verdict == "not testable" and "pace_walks" in pace5.why and trot5.verdict == "holds"
    assert pace5.numbers["statistic"].verdict == "holds" and trot5.numbers["fitness_median"] == 700.0
    assert A.verdict_5(trot(500.0))[1].verdict == "fails" and A.overall(A.verdict_5(trot(500.0))) == "fails"
    assert A.verdict_5(trot(600.0))[1].verdict == "inconclusive"  # 600 + noise: n = 10 cannot decide
    assert A.overall(A.verdict_5(trot(700.0))) == "not testable"  # the pace part is
    monkeypatch.setattr(A.world, "PACE_WALKS", True)
    assert A.overall(A.verdict_5(trot(700.0))) == "holds"
    short = {**trot(700.0), "openr-trot": _openr(700.0, 700.0, post=np.arange(0, 400, 50))}  # 350 < 600 after the fill
    assert "openr-trot median 350" in A.verdict_5(short)[1].why and A.verdict_5(short)[0].verdict == "holds"


def test_claims_7_and_8_steps_and_hybrids():
    """Claim 7 (claims.CLAIM_7): swing heights obstructed vs regular by judge (Mann-Whitney): higher holds, lower
    fails, equal inconclusive with its power. Claim 8 (claims.CLAIM_8): bests in the crawl-trot box against the
    prior share 0.24 of Table II's initial ranges (exact binomial)."""
    from mjxgait.papers.hornby2005 import gait as G

    names = np.array(list(G.HORNBY_ERS110_NAMES))
    lo, hi = G.HORNBY_ERS110_INIT_LOWER, G.HORNBY_ERS110_INIT_UPPER
    assert A.hybrid_share_prior(lo, hi, names) == pytest.approx(A.C.HYBRID_PRIOR)  # L-R 0.25-0.5, F-H 0.5-0.75
    sw = [list(names).index("swing_height_front"), list(names).index("swing_height_rear")]

    def run(swing, fh=None, n=10):
        x = np.tile(np.asarray(G.BEST_ERS110, float), (n, 1))  # the paper's gait: L-R 0.48, F-H 0.67, inside the box
        x[:, sw] = np.asarray(swing, float)[:, None]
        if fh is not None:
            x[:, list(names).index("fh")] = fh
        return {"best_x": x, "names": names, "init_lower": lo, "init_upper": hi}
    base = np.linspace(20.0, 30.0, 10)
    steps = lambda obs: {"ers110": run(base), "ers110-obstructed": run(obs)}
    assert A.verdict_7(steps(base + 15.0)).verdict == "holds"
    assert A.verdict_7(steps(base - 15.0)).verdict == "fails"
    v7 = A.verdict_7(steps(base + 0.5))
    assert v7.verdict == "inconclusive" and 0 < v7.power < 1 and v7.numbers["medians"].diff == pytest.approx(0.5)
    v8 = A.verdict_8({"ers110": run(base)})
    assert (round(v8.estimate * v8.n), v8.n) == (10, 10) and v8.verdict == "holds" and v8.p < 1e-5
    assert v8.numbers["prior_from_ranges"] == pytest.approx(0.24)
    assert A.verdict_8({"ers110": run(np.tile(base, 2), fh=0.5, n=20)}).verdict == "fails"  # pure trots: 0 of 20 vs 0.24
    mixed = run(base, n=10)
    mixed["best_x"][:7, list(names).index("fh")] = 0.5  # 3 of 10 inside: near the prior
    assert A.verdict_8({"ers110": mixed}).verdict == "inconclusive"


def test_claim9_on_the_trot_bests_paw_contacts():
    """Claim 9 (claims.CLAIM_9): most trot bests (walked alone) keep a paw down >= 90 % of the control steps, by the
    exact binomial against one half: 10 of 10 holds, 0 of 10 fails, 5 of 10 inconclusive; the pace's count beside; not
    testable where the trot evolved less than §III after the fill or the run has no paw contacts."""
    def exps(k, post=np.arange(0, 700, 50)):
        contact = np.full((10, 4), 0.7)
        contact[:k, 2] = 0.95
        return {"openr-trot": {**_openr(700.0, 700.0, post=post), "best_foot_contact": contact},
                "openr-pace": _openr(900.0, 900.0)}
    v = A.verdict_9(exps(10))
    assert v.verdict == "holds" and v.numbers["pace"] == (0, 10) and v.p < 0.01
    assert A.verdict_9(exps(0)).verdict == "fails" and A.verdict_9(exps(5)).verdict == "inconclusive"
    short = A.verdict_9(exps(10, post=np.arange(0, 300, 50)))
    assert short.verdict == "not testable" and "openr-trot median 250" in short.why
    bare = exps(10)
    bare["openr-trot"].pop("best_foot_contact")
    assert A.verdict_9(bare).verdict == "not testable"


def test_claim10_batch_equivalence_and_power():
    """Claim 10 (ours, claims.CLAIM_10): batch B's final bests' re-walked speed within +-55 cm/min of batch 1's, paired
    TOST: a 2 cm/min shift holds, 200 cm/min worse fails, a spread too wide to decide is inconclusive with its power;
    not testable without the batch comparison. The Mann-Whitney power is the layer's."""
    rng = np.random.default_rng(1)
    base = np.full((20, 6), 500.0) + np.arange(20)[:, None] * 5
    runs = {"batch1/rescore_speed": base, "batchB/rescore_speed": base + 2.0 + rng.normal(0, 5, (20, 1)),
            "batch1/rescore": base - 10.0, "batchB/rescore": base - 8.0}
    v = A.verdict_10(runs)
    assert v.verdict == "holds" and v.numbers["fitness"].diff == 2.0 and abs(v.estimate - 2.0) < 5
    assert A.verdict_10({**runs, "batchB/rescore_speed": base - 200.0}).verdict == "fails"
    wide = base + rng.normal(0, 150, (20, 1))
    w = A.verdict_10({**runs, "batchB/rescore_speed": wide})
    assert w.verdict == "inconclusive" and 0 < w.power < 1
    assert A.verdict_10({}).verdict == "not testable"
    # 10 vs 10 seeds detect a 1.5 SD shift most of the time, 3 vs 3 never (smallest p = 0.05)
    assert A.mwu_power(10, 10, 1.5, sims=400) > 0.8 and A.mwu_power(3, 3, 3.0, sims=200) == 0.0


def test_cli_refuses_bad_input_and_the_module_is_the_study_command(tmp_path, capsys):
    """``mjxgait study hornby2005`` refuses an unknown budget by name before it writes anything;
    ``python -m mjxgait.papers.hornby2005`` is the same command."""
    import os
    import subprocess
    import sys

    from mjxgait.cli import main

    out = tmp_path / "h"
    assert main(["study", "hornby2005", "--budget", "huge", "--out", str(out)]) == 2 and not out.exists()
    assert "unknown hornby2005 budget 'huge'" in capsys.readouterr().err
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    r = subprocess.run([sys.executable, "-m", "mjxgait.papers.hornby2005", "--budget", "huge", "--out", str(out)],
                       capture_output=True, text=True, env=env, cwd=ROOT, timeout=120)
    assert r.returncode == 2 and "unknown hornby2005 budget 'huge'" in r.stderr and not out.exists()


@pytest.mark.slow
def test_smoke_study_runs_every_step_into_a_folder_the_analysis_reads(tmp_path):
    """``mjxgait study hornby2005 --budget smoke`` on the CPU (native backend): every step's folder, read back
    into the flat record, at the budget's shapes; every best walked alone on MJX too (the transfer); the results
    block computes from it; a second call finds every step complete and runs nothing."""
    from mjxgait.cli import main

    out = tmp_path / "smoke"
    assert main(["study", "hornby2005", "--budget", "smoke", "--out", str(out)]) == 0
    runs = records.load_runs(out)
    b = study.budget("smoke")
    it = steps.iterations_for(b.ers_evaluations, b.ers_population, b.ers_batch)
    assert runs["ers110-seeded/best"].shape == (b.ers_seeds, it) and float(runs["ers110-seeded/duration"]) == 0.3
    assert runs["openr-pace/best_speed"].shape == (b.seeds,) and "best_speed" not in A.experiment_runs(runs)["ers110"]
    assert runs["table6/speed"].shape == (2 * b.ers_seeds + 1, len(A.SURFACES), 3, 3) and "batch1/best" not in runs
    assert list(runs["ers110-seeded/d_start_cm"]) == [40.0, 80.0]
    assert str(runs["ers110-seeded/backend"]) == "native" and str(runs["ers110-seeded/transfer_backend"]) == "mjx"
    assert np.isfinite(runs["ers110-seeded/transfer_speed"]).all()
    assert "`ers110-seeded`: mjx − native per best median" in A.transfer_text(A.experiment_runs(runs))
    assert A.readme_text(runs).count("\n| (") == 10
    r = study.STUDY.run("smoke", out, log=lambda line: None)
    assert r.complete and r.ran == () and len(r.skipped) == len(study.steps(b))


def test_readme_section_holds_the_stored_runs_results():
    """The hornby2005 page (docs/papers/hornby2005.md) carries the claims table generated from the stored runs
    (:func:`A.readme_text`), so its numbers and verdicts are those of the decisive study folder (:data:`A.DECISIVE`)."""
    from docs_text import page
    section = page("papers/hornby2005")
    block = A.readme_text(records.load_runs(DECISIVE))
    assert block in section
    assert block.count("\n| (") == 10  # every claim


@pytest.mark.slow
def test_draw_falls_counts_falls_not_non_positive_scores():
    """The §II-D fall test of random pace draws (eq. 1's dip, native): a draw counts as fallen exactly
    where its walk's ``fallen`` says so, and among 8 draws some score 0 without falling (walking
    backwards or losing the target), which the old count (score <= 0) took for falls."""
    import jax

    from mjxgait.experiment import build
    from mjxgait.papers.hornby2005.experiment import ENTRY, assess

    fell = steps.draw_falls("hornby2005-openr-pace", 8, jax.random.PRNGKey(0))
    exp = build(ENTRY["hornby2005-openr-pace"])
    k_draw, k_walk = jax.random.split(jax.random.PRNGKey(0))
    full = exp.problem.space.expand(exp.problem.space.sample(k_draw, 8))
    a = assess(exp.config, exp.simulator, k_walk, full)
    np.testing.assert_array_equal(fell, a["fallen"])
    assert 0 < fell.sum() < np.sum(a["score"] <= 0), (fell, a["score"])


def _filled_run(best, post, fill=30, population=3):
    """A hand-made run whose population stands from the first iteration on with ``fill`` evaluations, then
    ``post`` (per iteration, cumulative) evaluations after it, and its best so far ``best``."""
    best, post = np.atleast_2d(np.asarray(best, float)), np.atleast_2d(np.asarray(post))
    return _run(best, fill + post, population=population)


def test_fill_counts_post_fill_best_and_convergence_on_hand_made_histories():
    """The evaluations counted at and after the fill (from the history), the best after E post-fill evaluations,
    and the convergence report: the median best's change over the last 100 post-fill evaluations, < 10 converged;
    fewer than 100 after the fill: not converged."""
    post = np.arange(0, 260, 20)  # 0, 20, ..., 240 after the fill
    flat = np.minimum(500.0 + 2.0 * post, 760.0)  # climbs to 760 at 130 evaluations, flat after: +0 over 140..240
    climbing = 500.0 + 2.0 * post  # +200 over the last 100
    d = _filled_run([flat, flat + 5.0, flat - 5.0], [post] * 3)
    fill, after = A.fill_counts(d)
    assert fill.tolist() == [30] * 3 and after.tolist() == [240] * 3
    assert A.best_after(d, 100).tolist() == [700.0, 705.0, 695.0] and A.best_after(d, 119)[0] == 700.0
    c = A.convergence(d)
    assert c.e_end == 240 and c.change == 0.0 and c.converged and c.median_end == 760.0
    c = A.convergence(_filled_run([climbing] * 3, [post] * 3))
    assert c.change == pytest.approx(200.0) and not c.converged
    late = np.where(np.arange(post.size) < 3, 0, 3)  # seed 1 fills only at its 4th iteration
    d2 = _run(np.vstack([climbing, climbing]), np.vstack([30 + post, 90 + post]), filled_t=np.vstack([np.full(post.size, 3), late]))
    fill, after = A.fill_counts(d2)
    assert fill.tolist() == [30, 90 + 60] and after.tolist() == [240, 180]
    assert A.convergence(d2).e_end == 180  # the fewest post-fill evaluations of any seed
    assert A.post_fill_history(d2)[1, :5].tolist() == [0, 0, 0, 0, 20]  # nothing counted after a fill not yet made
    short = A.convergence(_filled_run([climbing[:4]], [post[:4]]))
    assert short.e_end == 60 and not short.converged and np.isnan(short.change)
    never = _run([[1.0, 2.0]], [[16, 32]], filled_t=[[1, 2]])
    assert A.fill_counts(never)[1].tolist() == [0] and np.isnan(A.best_after(never, 0)[0])


def test_claims_on_rewalked_speed_and_falls_by_the_study_rules():
    """Claims 1-4 and 6 (claims.py) by :func:`mjxgait.study.judge`: on the bests walked again alone, not on the
    noisy fitness; claim 1 and 4 not testable while the pace world check fails or the runs evolved less than §III
    after the fill; claim 6 on falls where a falls step ran, else not testable; four verdict words only."""
    rng = np.random.default_rng(0)
    post = np.arange(0, 700, 50)
    def openr(speed, f):
        d = _filled_run(np.tile(np.linspace(300.0, f, post.size), (10, 1)), np.tile(post, (10, 1)))
        return {**d, "own_speed": speed + rng.normal(0, 20, 10), "best_f": np.full(10, f), "draws": np.full(10, 40),
                "evaluations_budget": np.int64(200)}
    ers = lambda speed, f: {**openr(speed, f), "evaluations_budget": np.int64(200)}
    exps = {"openr-pace": openr(1100.0, 900.0), "openr-trot": openr(650.0, 700.0),
            "ers110-seeded": ers(380.0, 500.0), "ers110-obstructed": ers(380.0, 430.0)}
    v3 = A.verdict_3(exps)
    assert v3.verdict == "inconclusive" and v3.numbers["fitness"].diff > 0  # the fitness says faster, the walks don't
    assert A.verdict_3({**exps, "ers110-seeded": ers(600.0, 500.0)}).verdict == "holds"
    assert A.verdict_3({**exps, "ers110-seeded": ers(200.0, 500.0)}).verdict == "fails"
    v1 = A.verdict_1(exps)
    assert v1.verdict == "not testable" and "pace_walks" in v1.why and "needs the re-run" not in v1.why
    assert v1.numbers["statistic"].verdict == "holds"  # the statistic is kept beside
    half = 30 + (exps["openr-trot"]["evaluations"] - 30) // 2  # the trot evolved 325 after its fill
    shorter = {**exps, "openr-trot": {**exps["openr-trot"], "evaluations": half}}
    assert "openr-trot median 325, fewest 325 < 600" in A.verdict_1(shorter).why
    assert "needs" not in A.verdict_4(shorter).why  # claim 4 reads the pace alone
    assert "world check failed" in A.verdict_4(exps).why
    assert A.overall([v3, v3]) == "inconclusive" and A.overall([v3, A.verdict_3({**exps, "ers110-seeded": ers(
        200.0, 500.0)})]) == "fails"
    assert A.verdict_6(exps, {}).verdict == "not testable"
    falls = {"falls/pace_fallen": np.arange(100) < 44, "falls/trot_fallen": np.arange(100) < 19}
    v6 = A.verdict_6({**exps, "openr-trot": {**exps["openr-trot"], "draws": np.full(10, 30)}}, falls)
    assert v6.verdict == "holds" and v6.numbers["shares"] == (0.44, 0.19) and v6.p < 0.001


def test_stored_verdicts_on_rewalked_speed():
    """On the stored folder: claim 3 was "holds" on the noisy fitness, the same bests walked alone are inconclusive
    (issue 37); claims 1 and 4 are not testable (the pace world check, and 70 pace evaluations after the fill
    against §III's 330); claim 6 needs the re-run (no falls step), claims 5 and 9 the trot's evolution."""
    runs = records.load_runs(STORED)
    exps = A.experiment_runs(runs)
    assert A.claim3(exps).p < 0.05 and A.verdict_3(exps).verdict == "inconclusive"
    assert "fewest 30 < 330" in A.verdict_1(exps).why and A.verdict_4(exps).verdict == "not testable"
    assert A.verdict_6(exps, runs).verdict == "not testable"
    assert np.median(A.fill_counts(exps["openr-pace"])[1]) == 70.5 and not A.convergence(exps["openr-trot"]).converged
    # claims 5 and 9 need the trot's §III evolution (159 < 600 after the fill); 8 holds, 7 and 10 cannot decide
    v5 = A.verdict_5(exps)
    assert [v.verdict for v in v5] == ["not testable"] * 2 and "fewest 146 < 600" in v5[1].why
    assert v5[1].numbers["statistic"].verdict == "holds"  # the trot's re-walked bests beat 600 at its short evolution
    assert A.verdict_9(exps).verdict == "not testable" and A.verdict_9(exps).numbers["pace"] == (0, 20)
    assert A.verdict_8(exps).verdict == "holds" and A.verdict_7(exps).verdict == "inconclusive"
    v10 = A.verdict_10(runs)
    assert v10.verdict == "inconclusive" and v10.n == 20 and v10.claim.margin == 55.0


def test_cpu_and_gpu_presets_count_the_budget_after_the_fill_and_fit_the_estimate():
    """``cpu``: both OPEN-R arms 600 evaluations after the fill with the dip, the falls step, the ERS-110 runs and
    Table VI copied from the stored folder, no batch comparison; its seeds are at least claim 1's power-calculated
    seeds; ``cpu4000`` (the same at 4000 after the fill) is estimated within 2 h, the decisive ``cpu8000`` (8000) not,
    and its measured time says so. ``gpu``: the paper's 100 seeds, the same evolution."""
    import dataclasses as dc

    cpu, gpu = study.budget("cpu"), study.budget("gpu")
    assert steps.iterations_post_fill(600, 320, 30, 10) == 20 + 60 and steps.iterations_post_fill(605, 330, 30, 10) == 21 + 61
    by = {s.name: s for s in study.steps(cpu)}
    assert list(by) == ["budget", "openr-pace", "openr-trot", "ers110", "ers110-obstructed", "ers110-seeded", "falls",
                        "table6"]
    assert (by["openr-pace"].params["post_fill"], by["openr-pace"].params["fill_draws"], by["openr-trot"].params["fill_draws"],
            by["openr-pace"].params["gain_dip"], by["openr-pace"].params["backend"]) == (600, 320, 120, True, "native")
    assert all(by[n].fn is steps.copy_step and by[n].walks == 0 for n in ("ers110", "ers110-seeded", "table6"))
    assert by["openr-pace"].walks == cpu.seeds * (80 * 16 * 3 + 3) and by["falls"].params["draws"] == 100
    hours = lambda b: study.estimated_cpu_s(b) / 3600  # noqa: E731
    fits, decisive = study.budget("cpu4000"), study.budget("cpu8000")
    assert dc.replace(decisive, openr_post_fill=600) == cpu and hours(cpu) < hours(fits)
    assert hours(fits) <= study.CPU_HOURS < hours(decisive) and "over" in study.STUDY.timings["cpu8000"]
    need = study.seeds_for_claims()
    assert need["1"] <= cpu.seeds and need["4"] > 100  # claim 4's 0.2 SD needs some 200 seeds
    assert study.power_at(cpu.seeds)["1"] > 0.9 and study.power_at(cpu.seeds)["4"] < 0.1
    assert gpu.seeds == 100 and gpu.openr_post_fill == 600 and gpu.openr_gain_dip and not gpu.ers_from
    ov = steps.overrides(7.0, 1.0, 3, 30, 10, 200, True, 600, 320)
    assert ov["iterations"] == 80 and ov["post_fill"] == 600
    assert "post_fill" not in steps.overrides(7.0, 1.0, 3, 30, 10, 200)
    assert "estimated" in study.STUDY.timings["cpu"] and "quiet" in study.STUDY.timings["cpu-long"]


def test_copy_step_keeps_a_stored_steps_arrays():
    """A budget's copied step holds the stored step's arrays unchanged and names where they came from."""
    from mjxgait.study.runs_file import read_runs

    got = steps.copy_step({}, folder="notebooks/hornby2005", step="ers110-seeded")
    want = read_runs(STORED / "ers110-seeded" / "arrays.npz")
    assert str(got.pop("copied_from")) == "notebooks/hornby2005/ers110-seeded" and got.keys() == want.keys()
    for k in want:
        np.testing.assert_array_equal(got[k], want[k])


def test_the_decisive_study_evolves_both_openr_arms_past_the_papers_post_fill_budget():
    """Issue 37 on the decisive folder (budget ``cpu8000``, 6 seeds): both OPEN-R arms evolve at least §III's
    evaluations after the fill (330 pace, 600 trot); the median best's change over the last 100 and over the last 1000
    is under the 10 cm/min bar for both; claim 6 counts torso falls of the draws, and claim 1 stays not testable on
    the pace's world check."""
    runs = records.load_runs(DECISIVE)
    exps = A.experiment_runs(runs)
    for arm, paper in (("openr-pace", 330), ("openr-trot", 600)):
        assert A.fill_counts(exps[arm])[1].min() >= max(paper, 8000), arm
        for window in (A.CONVERGED_WINDOW, A.LONG_WINDOW):
            c = A.convergence(exps[arm], window)
            assert c.converged and 0.0 <= c.change < 10.0 and c.window == window, (arm, window)
    v6 = A.verdict_6(exps, runs)
    assert v6.verdict == "holds" and v6.n == 100
    assert A.verdict_1(exps).verdict == "not testable" and A.verdict_4(exps).verdict == "not testable"
    assert A.verdict_5(exps)[1].verdict == "holds"  # the trot's re-walked bests beat the 600 cm/min crawl
