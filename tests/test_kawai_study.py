"""The kawai study on the study layer (mjxgait/papers/kawai/: study.py its budgets, steps and claims,
landscapes.py the steps, analysis.py the tables and verdicts): budgets, the study folder read back, the
landscape statistics, tables and verdicts, on small hand-made arrays and the stored study folder (no
simulation, no Jupyter kernel, in the fast tier); the smoke budget through ``mjxgait study`` (slow)."""

import dataclasses
import pathlib

import numpy as np
import pytest

from mjxgait.config import ConfigError
from mjxgait.landscape import grid_points
from mjxgait.papers.kawai import analysis, landscapes, study
from mjxgait.study import arms as arms_

STORED = pathlib.Path(__file__).resolve().parent.parent / "notebooks" / "kawai"
POINTS = grid_points(landscapes.space())  # (512, 3), C order


def _fitness(opt=(-1, -4, -4), peak=60.0):
    """A hand-made landscape: a cone around ``opt``, zero far from it, float32 as recorded."""
    d = np.abs(POINTS - np.asarray(opt, np.float64)).sum(axis=1)
    return np.maximum(peak - 10.0 * d, 0.0).astype(np.float32)


def test_budget_presets_and_steps():
    paper, smoke = study.budget("paper"), study.budget("smoke")
    assert (paper.trials, paper.iterations, paper.pso_runs, paper.random_starts, paper.live_iterations) == (2, 40, 10, 80, 25)
    assert paper.landscapes == paper.seeds >= 5 and paper.openings == list(landscapes.RELEASE_SWEEP) and 0.0 in paper.openings
    assert paper.sensitivity and paper.sync_stage and paper.falls and paper.bars == "all" and paper.backend == "auto"
    assert len(landscapes.bar_rows(paper.bars)) == len(landscapes.FIG6_BARS)
    assert [b[0] for b in landscapes.bar_rows(smoke.bars)] == ["HC", "FR-HC knee", "PSO N=8"]  # Fig. 6's order
    assert smoke.trials == 1 and smoke.landscapes == 1 and smoke.openings == []
    assert [s.name for s in study.steps(paper)] == list(landscapes.STEPS)
    assert [s.name for s in study.steps(smoke)] == ["landscapes", "bars"]
    # the layer lists it with the cost of every budget: the landscapes' throws (the bars read the tables)
    assert study.STUDY.walks("smoke") == 512 and study.STUDY.walks("paper") > 5 * 512 * 2
    assert "CPU" in study.STUDY.timings["smoke"] and "CPU" in study.STUDY.timings["paper"]  # measured
    with pytest.raises(ConfigError, match="unknown kawai budget"):
        study.budget("full")
    for bad, match in (({"bars": "HC,no such bar"}, "bars"), ({"pso_runs": 0}, "pso_runs"), ({"seeds": 0}, "seeds"),
                       ({"release_sweep": "90"}, "release_sweep"), ({"release_sweep": "ten"}, "release_sweep|could not"),
                       ({"backend": "gpu"}, "backend")):
        with pytest.raises(ConfigError, match=match):
            study.presets(study.Budget, bad=bad)
    assert dataclasses.replace(paper, bars="HC").bars == "HC"


def test_stored_folder_is_the_paper_budgets_study(tmp_path):
    """``mjxgait study kawai --budget paper --out notebooks/kawai --resume`` goes on with the stored folder
    (its steps are the paper budget's) and finds every step complete (on a copy of it)."""
    import shutil

    spec = arms_.read_spec(STORED)
    assert spec["study"]["name"] == "kawai" and spec["study"]["budget"] == "paper"
    copy = shutil.copytree(STORED, tmp_path / "kawai")
    r = study.STUDY.run("paper", copy, progress=False, log=lambda s: None)  # refused if the steps differed
    assert r.complete and r.ran == () and r.skipped == tuple(landscapes.STEPS)
    with pytest.raises(ConfigError, match="other arms"):
        study.STUDY.run("smoke", copy, progress=False, log=lambda s: None)


def test_group_reads_the_flat_runs_keys():
    runs = {"trials": 2, "device": "cpu", "fig6/HC/best_f": np.array([1.0, 2.0], np.float32),
            "fig6/HC/done": np.array([True, False]), "fig6/PSO N=8/best_f": np.array([3.0], np.float32),
            "sensitivity/no-load speed 7.0 rad/s": np.arange(8.0), "sensitivity_unstable": 0}
    fig6 = analysis.group(runs, "fig6")
    assert list(fig6) == ["HC", "PSO N=8"] and list(fig6["HC"]) == ["best_f", "done"]
    np.testing.assert_array_equal(fig6["HC"]["best_f"], [1.0, 2.0])
    sens = analysis.group(runs, "sensitivity", fields=False)
    assert list(sens) == ["no-load speed 7.0 rad/s"]  # the "/" in the label survives; sensitivity_unstable is not a case
    assert analysis.group(runs, "live") == {}
    assert [landscapes.step_of(k) for k in runs] == ["landscapes", "landscapes", "bars", "bars", "bars", "sensitivity",
                                                     "sensitivity"]


def test_local_maxima_of_the_synchronised_curve():
    # §5.1: the paper's curve has local maxima at -1 and -5
    assert analysis.local_maxima(np.array([9, 1, 3, 2, 5, 5, 0, 0.0])) == [-5, -3, -1]
    assert analysis.local_maxima(np.array([4, 30, 41, 46, 18, 0, 0, 0.0])) == [-2]
    assert analysis.local_maxima(np.zeros(8)) == []  # a flat zero plateau is no maximum
    assert analysis.local_maxima(np.arange(8.0)) == [2]  # the right end


def test_landscape_stats_on_a_hand_made_landscape():
    f = _fitness()
    st = analysis.landscape_stats(POINTS, f, f)
    assert st.best_x == (-1, -4, -4) and st.best_f == pytest.approx(60.0)
    assert st.paper_opt == 0.0 and st.second == pytest.approx(50.0)  # (-1, -1, 1) is 8 steps away
    assert st.nonpositive == int(np.sum(f <= 0)) > 0 and st.negative == 0  # the cone is clipped at 0
    assert analysis.landscape_stats(POINTS, _fitness(peak=100.0), _fitness()).paper_opt == pytest.approx(20.0)
    np.testing.assert_allclose(st.sync, analysis.grid(f)[np.arange(8), np.arange(8), np.arange(8)])
    assert st.best_sync == -4 and st.sync.max() == pytest.approx(30.0)  # 60 - 10 (|t + 1| + 2 |t + 4|)
    assert not st.repeat
    rng = np.random.default_rng(0)
    f2 = (f + rng.normal(0, 2.0, f.shape)).astype(np.float32)
    st2 = analysis.landscape_stats(POINTS, f, f2)
    assert st2.repeat and st2.noise_sd == pytest.approx(np.std(f - f2) / np.sqrt(2)) and 0.9 < st2.r_repeat < 1.0
    text = analysis.landscape_text(st2, 2, 19.16, None)
    assert "invalid: not recorded" in text and "repeatability: sd of one table entry" in text
    assert "global optimum (-1, -4, -4) = 60.0 cm" in text
    assert "repeatability" not in analysis.landscape_text(st, 2, 1.0, 0) and "invalid: 0" in analysis.landscape_text(st, 2, 1.0, 0)



def _lbar(ev, ea, f, runs=2):
    """A bar over L landscapes: per-landscape constants (lists of length L) repeated over ``runs``;
    ``f`` may be (L, runs)."""
    f = np.asarray(f, np.float32)
    f = np.repeat(f[:, None], runs, 1) if f.ndim == 1 else f
    n_l, runs = f.shape
    rep = lambda a: np.repeat(np.asarray(a, np.float32)[:, None], runs, 1)  # noqa: E731
    return {"evaluations": rep(ev), "evaluations_all": rep(ea), "best_f": f, "best_x": np.zeros((n_l, runs, 3)),
            "done": np.ones((n_l, runs), bool)}


def _runs(fr_knee_all=(70, 70), fr_pso_ev=(20, 20)):
    """Two hand-made landscapes (optima (-1, -1, 1) = 60 cm and (0, -3, -3) = 80 cm) and bars on them."""
    lands = np.stack([_fitness((-1, -1, 1), 60.0), _fitness((0, -3, -3), 80.0)])
    best = [60.0, 80.0]
    bars = {"HC": _lbar([50, 50], [80, 80], best)}
    for k in ("shoulder", "waist"):
        bars[f"FR-HC {k}"] = _lbar([45, 45], [75, 75], best)
    bars["FR-HC knee"] = _lbar([40, 40], fr_knee_all, best)
    bars["PSO N=8"] = _lbar([40, 40], [45, 45], [[50.0, 60.0], [70.0, 80.0]])  # mean 55 / 75, sd 5
    bars["PSO N=20"] = _lbar([100, 100], [120, 120], best)
    for k in ("shoulder", "waist", "knee"):
        bars[f"FR-PSO {k}"] = _lbar(fr_pso_ev, [35, 35], [[55.0, 56.0], [75.0, 76.0]])  # sd 0.5
    runs = {"points": POINTS, "landscapes": lands, "device": "cpu", "backend": "native", "trials": 2, "pso_runs": 10,
            "random_starts": 80, "iterations": 40, "release_open_deg": 10.0, "release_delay_s": 0.0293}
    for label, v in bars.items():
        for f, a in v.items():
            runs[f"bars/{label}/{f}"] = a
    return runs


def test_verdicts_are_per_landscape_through_the_study_layer_and_need_the_targets():
    runs = _runs()
    runs.update({"falls/fell": np.zeros(512, bool), "falls/fall_time": np.full(512, 1.2), "falls/landing_time": np.full(512, 0.7),
                 "falls/landed": np.ones(512, bool), "falls/distance": runs["landscapes"][0]})
    per = analysis.verdicts(runs)
    assert list(per) == ["landscape 1", "landscape 2"]
    # landscape 2's optimum (0, -3, -3) misses the fitted targets: every claim is not testable there
    assert {v.verdict for v in per["landscape 2"].values()} == {"not testable"}
    assert "targets" in per["landscape 2"]["fr_hc_trials"].why
    # landscape 1 (optimum (-1, -1, 1) = 60 cm, no falls) meets them: its claims are tested (2 runs a bar)
    l1 = per["landscape 1"]
    assert l1["fr_hc_trials"].testable and l1["fr_hc_trials"].n == 6
    assert l1["tied_pair_fewest"].testable and l1["tied_pair_fewest"].numbers["order"] == "knee"
    assert l1["pso_trap"].verdict == "not testable"  # no stage-1 runs
    acr = analysis.across(per)
    assert acr["fr_hc_trials"][1] == [l1["fr_hc_trials"].verdict, "not testable"]
    text = analysis.summary(runs)
    assert text.startswith("### Summary (device: cpu; backend native; 2 landscapes x 512 timings x 2 trials")
    assert "| claim | landscape 1 | landscape 2 | across worlds |" in text and "29.3 ms after the elbow command" in text
    # without a fall record the targets check is not run: not testable either
    assert "not run" in analysis.verdicts(_runs())["landscape 1"]["fr_hc_trials"].why


def test_bars_table_gives_both_counts_and_the_start():
    runs = _runs()
    table = analysis.bars_table(analysis.group(runs, "bars"), [60.0, 80.0]).splitlines()
    assert table[2] == "| HC | t_init | 2 x 2 | 50.0 (50.0–50.0) | 80.0 (80.0–80.0) | 70.0 ± 10.0 | 0.0 | 100% | 100% |"
    assert table[6].startswith("| PSO N=8 | uniform (existing) | 2 x 2 | 40.0 (40.0–40.0) | 45.0 (45.0–45.0) | 65.0 ± 11.2 | 5.0 | 50% |")
    assert table[8].startswith("| FR-PSO shoulder | normal (proposed) |")


def test_release_table_and_falls_text():
    f0, f1 = _fitness((-1, -4, -4), 60.0), _fitness((1, -2, -2), 90.0) - 5.0
    runs = {"points": POINTS, "release/open_deg": np.array([0.0, 10.0]), "release/delay_s": np.array([0.0, 0.0293]),
            "release/fitness": np.stack([f0, f1])}
    rows = analysis.release_rows(runs)
    assert rows[0]["best_x"] == (-1, -4, -4) and rows[1]["best_x"] == (1, -2, -2) and rows[1]["delay_ms"] == pytest.approx(29.3)
    assert rows[1]["negative"] == int(np.sum(f1 < 0)) > 0 and rows[0]["negative"] == 0
    assert rows[1]["paper_opt"] == pytest.approx(90.0 - 10.0 * 6 - 5.0)  # (-1, -1, 1) is 6 steps from (1, -2, -2)
    table = analysis.release_table(rows, 10.0).splitlines()
    assert table[2].startswith("| 0 (release at the command) | 0.0 | (-1, -4, -4) | 60.0 |")
    assert table[3].startswith("| 10 (ours) | 29.3 | (1, -2, -2) | 85.0 | 25.0 |")
    falls = {"falls/fell": np.array([True, True, False]), "falls/fall_time": np.array([0.9, 0.5, 1.2]),
             "falls/landing_time": np.array([0.7, 0.7, 0.7])}
    assert analysis.falls_text(falls).startswith("the robot falls in 2 of 3 noiseless throws within the rollout: 1 after the "
                                              "ball's first landing (33.3 % of throws), 1 before it")
    assert analysis.falls_text({}).startswith("falls not recorded")


@pytest.mark.slow
def test_fig6_tables_give_both_counts_on_one_path_per_table():
    """Each bar runs once with a memory (distinct timings) and once without (all evaluations): on a
    deterministic table the two follow one path; every table is one batch of the same compilation
    and gives what run_seeds on that table alone gives."""
    import jax

    from mjxgait import loop
    from mjxgait.landscape import table_problem

    def signed_cone(opt, peak):
        return (peak - 10.0 * np.abs(POINTS - np.asarray(opt, np.float64)).sum(axis=1)).astype(np.float32)

    tables = np.stack([signed_cone((-1, -1, 1), 60.0), signed_cone((0, -3, -3), 80.0)])
    bars = tuple(b for b in landscapes.FIG6_BARS if b[0] in ("HC", "PSO N=8", "FR-PSO knee"))
    res = landscapes.fig6_tables(tables, iterations=15, pso_runs=2, random_starts=4, bars=bars, key=jax.random.PRNGKey(3))
    for k, v in res.items():
        assert v["same_path"].all(), k
        assert (v["evaluations_all"] >= v["evaluations"]).all() and v["evaluations"].shape == v["best_f"].shape
    hc = res["HC"]
    np.testing.assert_array_equal(hc["best_f"], np.repeat(tables.max(1)[:, None], 8, 1))  # a cone: HC always climbs to the top
    assert (hc["evaluations_all"][:, 0] > hc["evaluations"][:, 0]).all()  # from (-5, -5, -5) it re-visits points
    assert (res["PSO N=8"]["evaluations_all"] % 8 == 0).all()  # the existing PSO counts every particle of every iteration
    assert (res["PSO N=8"]["evaluations"] < res["PSO N=8"]["evaluations_all"]).any()
    # landscape 2's batch = run_seeds on that table alone (same keys, same starts)
    label, method, release, n, runs = bars[0]
    keys = jax.random.split(jax.random.fold_in(jax.random.split(jax.random.fold_in(jax.random.PRNGKey(3), 0))[1], 1), 8)
    r = loop.run_seeds(table_problem(landscapes.space(), tables[1]), landscapes.optimizer(method), seeds=keys, iterations=15,
                       x0=hc["x0"][1])
    np.testing.assert_array_equal(np.asarray(r.evaluations), hc["evaluations"][1])


#: the stored runs' optima (notebooks/kawai/, 2-core CPU, the world as built before issue 38)
STORED_OPTIMA = [(-1, -3, -3), (-1, -3, -3), (-1, -3, -3), (-1, -3, -1), (-1, -3, -1)]


def test_the_stored_runs_give_the_committed_verdicts():
    runs = landscapes.load_runs(STORED)
    stats = analysis.all_stats(runs)
    assert len(stats) >= 5 and np.asarray(runs["landscapes"]).shape == (len(stats), 512) and int(runs["trials"]) == 2
    assert [s.best_x for s in stats] == STORED_OPTIMA and float(runs["release_open_deg"]) == 10.0
    bars = analysis.group(runs, "bars")
    assert list(bars) == [b[0] for b in landscapes.FIG6_BARS]
    assert all(bool(v["same_path"].all()) for v in bars.values())  # both trial counts follow one path
    assert all(v["best_f"].shape[0] == len(stats) for v in bars.values())
    # the as-built world misses the fitted targets (optimum (-1, -3, -3), 85 % falls after landing):
    # every landscape claim is not testable on it (issue 38)
    per = analysis.verdicts(runs)
    assert len(per) == 5 and {v.verdict for vs in per.values() for v in vs.values()} == {"not testable"}
    live = analysis.group(runs, "live")
    assert set(live) == {"HC", "FR-HC knee"} and all(v["evaluations"].shape == (8,) for v in live.values())


def test_readme_kawai_section_matches_the_stored_runs():
    """The kawai page's numbers (docs/papers/kawai.md) are the stored runs': every table, the falls line,
    the live lines and the verdict list are recomputed from notebooks/kawai/ (analysis.readme_blocks)."""
    from docs_text import page

    section = page("papers/kawai")
    runs = landscapes.load_runs(STORED)
    for block in analysis.readme_blocks(runs):
        assert block in section, block
    assert f"records {len(analysis.landscapes(runs))} independent landscapes" in section
    assert f"{1000 * float(runs['release_delay_s']):.1f} ms after the elbow command" in section
    assert f"8 starts, {int(runs['live_iterations'])} iterations" in section


@pytest.mark.slow
def test_smoke_study_through_the_layer(tmp_path, capsys):
    """``mjxgait study kawai --budget smoke``: the two steps into their folders, read back as the runs
    the analysis reads (one landscape, three bars on it, both counts on one path), every verdict not
    testable (no fall record: the world check is not run); run again, nothing is redone (~50 s)."""
    from mjxgait import cli

    out = tmp_path / "smoke"
    assert cli.main(["study", "kawai", "--budget", "smoke", "--out", str(out)]) in (0, None)
    assert "study complete" in capsys.readouterr().out
    runs = landscapes.load_runs(out)
    assert runs["landscapes"].shape == (1, 512) and int(runs["trials"]) == 1 and int(runs["landscapes_invalid"][0]) == 0
    assert float(runs["landscape"].max()) > 30.0  # tens of centimetres
    bars = analysis.group(runs, "bars")
    assert list(bars) == ["HC", "FR-HC knee", "PSO N=8"] and bars["PSO N=8"]["best_f"].shape == (1, 4)
    assert all(bool(v["same_path"].all()) for v in bars.values())
    assert (bars["HC"]["best_f"] <= runs["landscape"].max() + 1e-4).all()
    per = analysis.verdicts(runs)
    assert {v.verdict for v in per["landscape 1"].values()} == {"not testable"}
    assert "### Summary" in analysis.summary(runs)
    r = study.STUDY.run("smoke", out, progress=False, log=lambda s: None)
    assert r.complete and r.ran == () and r.skipped == ("landscapes", "bars")
