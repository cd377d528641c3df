"""The kawai notebook's study functions (mjxgait/papers/kawai/study.py): budgets, the runs file,
the landscape statistics, tables and verdicts, on small hand-made arrays and the stored runs file
(no simulation, no Jupyter kernel)."""

import dataclasses
import pathlib

import numpy as np
import pytest

from mjxgait.landscape import grid_points
from mjxgait.papers.kawai import study

STORED = pathlib.Path(__file__).resolve().parent.parent / "notebooks" / "kawai_runs.npz"
POINTS = grid_points(study.space())  # (512, 3), C order


def _fitness(opt=(-1, -4, -4), peak=60.0):
    """A hand-made landscape: a cone around ``opt``, zero far from it, float32 as recorded."""
    d = np.abs(POINTS - np.asarray(opt, np.float64)).sum(axis=1)
    return np.maximum(peak - 10.0 * d, 0.0).astype(np.float32)


def _bar(evaluations, best_f, best_x=None, done=None):
    n = len(evaluations)
    return {"evaluations": np.asarray(evaluations, np.int32), "best_f": np.asarray(best_f, np.float32),
            "best_x": np.zeros((n, 3), np.float32) if best_x is None else np.asarray(best_x, np.float32),
            "done": np.ones(n, bool) if done is None else np.asarray(done, bool)}


def test_budget_presets_are_the_notebooks_budgets():
    paper, smoke = study.budget("paper"), study.budget("smoke")
    assert (paper.trials, paper.iterations, paper.pso_runs, paper.random_starts, paper.live_iterations) == (2, 40, 10, 80, 25)
    assert paper.sensitivity and paper.sync_stage and paper.repeat and paper.bars is None and paper.backend == "auto"
    assert len(study.selected_bars(paper)) == len(study.FIG6_BARS)
    assert [b[0] for b in study.selected_bars(smoke)] == ["HC", "FR-HC knee", "PSO N=8"]  # Fig. 6's order
    assert study.study_config(smoke).trials == 1
    with pytest.raises(ValueError, match="unknown kawai budget"):
        study.budget("full")
    with pytest.raises(ValueError, match="bars"):
        dataclasses.replace(paper, bars=("HC", "no such bar"))
    with pytest.raises(ValueError, match="pso_runs"):
        dataclasses.replace(paper, pso_runs=0)


def test_should_run_follows_mjxgait_run(tmp_path):
    path = tmp_path / "runs.npz"
    assert study.should_run(path, None) and study.should_run(path, "") and study.should_run(path, "1")
    with pytest.raises(FileNotFoundError):
        study.should_run(path, "0")
    path.write_bytes(b"")
    assert not study.should_run(path, None) and not study.should_run(path, "0") and study.should_run(path, "1")
    with pytest.raises(ValueError, match="MJXGAIT_RUN"):
        study.should_run(path, "yes")


def test_runs_file_round_trip_and_groups(tmp_path):
    runs = {"trials": 2, "device": "cpu", "fig6/HC/best_f": np.array([1.0, 2.0], np.float32),
            "fig6/HC/done": np.array([True, False]), "fig6/PSO N=8/best_f": np.array([3.0], np.float32),
            "sensitivity/no-load speed 7.0 rad/s": np.arange(8.0), "sensitivity_unstable": 0}
    path = study.write_runs(tmp_path / "runs.npz", runs)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["runs.npz"]  # the temporary file was renamed
    back = study.read_runs(path)
    assert list(back) == list(runs) and int(back["trials"]) == 2 and str(back["device"]) == "cpu"
    fig6 = study.group(back, "fig6")
    assert list(fig6) == ["HC", "PSO N=8"] and list(fig6["HC"]) == ["best_f", "done"]
    np.testing.assert_array_equal(fig6["HC"]["best_f"], [1.0, 2.0])
    sens = study.group(back, "sensitivity", fields=False)
    assert list(sens) == ["no-load speed 7.0 rad/s"]  # the "/" in the label survives; sensitivity_unstable is not a case
    assert study.group(back, "live") == {}


def test_local_maxima_of_the_synchronised_curve():
    # §5.1: the paper's curve has local maxima at -1 and -5
    assert study.local_maxima(np.array([9, 1, 3, 2, 5, 5, 0, 0.0])) == [-5, -3, -1]
    assert study.local_maxima(np.array([4, 30, 41, 46, 18, 0, 0, 0.0])) == [-2]
    assert study.local_maxima(np.zeros(8)) == []  # a flat zero plateau is no maximum
    assert study.local_maxima(np.arange(8.0)) == [2]  # the right end


def test_landscape_stats_on_a_hand_made_landscape():
    f = _fitness()
    st = study.landscape_stats(POINTS, f, f)
    assert st.best_x == (-1, -4, -4) and st.best_f == pytest.approx(60.0)
    assert st.paper_opt == 0.0 and st.second == pytest.approx(50.0)  # (-1, -1, 1) is 8 steps away
    assert study.landscape_stats(POINTS, _fitness(peak=100.0), _fitness()).paper_opt == pytest.approx(20.0)
    np.testing.assert_allclose(st.sync, study.grid(f)[np.arange(8), np.arange(8), np.arange(8)])
    assert st.best_sync == -4 and st.sync.max() == pytest.approx(30.0)  # 60 - 10 (|t + 1| + 2 |t + 4|)
    assert not st.repeat
    rng = np.random.default_rng(0)
    f2 = (f + rng.normal(0, 2.0, f.shape)).astype(np.float32)
    st2 = study.landscape_stats(POINTS, f, f2)
    assert st2.repeat and st2.noise_sd == pytest.approx(np.std(f - f2) / np.sqrt(2)) and 0.9 < st2.r_repeat < 1.0
    text = study.landscape_text(st2, 2, 19.16, None)
    assert "invalid: not recorded" in text and "repeatability: sd of one table entry" in text
    assert "global optimum (-1, -4, -4) = 60.0 cm" in text
    assert "repeatability" not in study.landscape_text(st, 2, 1.0, 0) and "invalid: 0" in study.landscape_text(st, 2, 1.0, 0)


def test_fig6_table_counts_optimum_bound_and_stops():
    lo, hi = study.space().lower, study.space().upper
    res = {"HC": _bar([10, 30], [60.0, 40.0], [[-1, -4, -4], [2, 0, 0]], [True, False])}
    row = study.fig6_table(res, 60.0, lo, hi).splitlines()[2]
    assert row == "| HC | 2 | 20.0 ± 10.0 | 50.0 ± 10.0 | 50% | 50% | 50% |"


def _res(fr_trials=40, fr_f=60.0, hc_f=(60.0, 60.0), p8_f=43.0, p20_f=55.0):
    return {"HC": _bar([50, 50], hc_f), **{f"FR-HC {k}": _bar([fr_trials, fr_trials], [fr_f, fr_f])
                                          for k in ("shoulder", "waist", "knee")},
            "PSO N=8": _bar([45], [p8_f]), "PSO N=20": _bar([120], [p20_f]),
            "FR-PSO knee": _bar([120], [60.0])}


def test_verdicts_follow_the_claims():
    st = study.landscape_stats(POINTS, _fitness(), _fitness())
    v = study.verdicts(st, _res(), {})
    assert v == {"landscape": "not reproduced", "fr_hc": "holds", "hc_everywhere": "holds", "fr_pso": "partly",
                 "pso_trap": "partly"}
    assert study.verdicts(st, _res(fr_trials=60), {})["fr_hc"] == "not reproduced"  # more trials: no saving
    assert study.verdicts(st, _res(fr_f=50.0), {})["fr_hc"] == "partly"  # fewer trials, 10 cm worse
    assert study.verdicts(st, _res(hc_f=(60.0, 10.0)), {})["hc_everywhere"] == "not reproduced"  # half is not over half
    assert study.verdicts(st, _res(p8_f=55.0), {})["pso_trap"] == "not reproduced"
    on_paper = study.landscape_stats(POINTS, _fitness(opt=(-1, -1, 1)), _fitness(opt=(-1, -1, 1)))
    assert study.verdicts(on_paper, {}, {}) == {"landscape": "holds"}  # bars not run: no verdicts
    # the trap (§5.1): a local maximum at -5 and stage-1 PSO N = 8 ending there
    trap = dataclasses.replace(st, local_max=[-5, -1])
    ends = {"HC": {"t_init": np.array([-1.0])}, "PSO N=8": {"t_init": np.array([-5.0, -5.0, -1.0])}}
    assert study.verdicts(trap, _res(), ends)["pso_trap"] == "holds"


def test_summary_and_tables_name_verdicts_and_numbers():
    st = study.landscape_stats(POINTS, _fitness(), _fitness())
    sync = {"HC": {"x0": np.array([-5.0, 2.0]), "t_init": np.array([-4.0, 1.0]), "evaluations": np.array([3, 5])},
            "PSO N=8": {"x0": np.array([-5.0, -5.0]), "t_init": np.array([-5.0, -4.0]), "evaluations": np.array([30, 40])}}
    text = study.summary(st, _res(), sync, device_="cpu", backend="native", trials=2, pso_runs=10, random_starts=80,
                         iterations=40)
    assert text.startswith("### Summary (device: cpu; backend native; budget: 2 trials, PSO 10 runs per start")
    assert "hill climbing: holds.** Plain HC 50.0 trials, 60.0 cm; FR-HC shoulder first 40.0 trials" in text
    assert "Stage 1 alone ends at t_init = -5 in 50% of the N = 8 runs (50% at our best -4; HC 50%)" in text
    table = study.sync_stage_table(sync, st.best_sync).splitlines()
    assert table[2] == "| HC | 2 | 50% | 0% | 50% | 4.0 |" and table[3] == "| PSO N=8 | 2 | 50% | 50% | 0% | 35.0 |"
    assert study.sync_stage_ends(sync).splitlines()[1].startswith("PSO N=8 start -> end t_init: {-5: [-5, -4], -4: []")
    sens = {"as built": np.array([2, 29, 42, 45.4, 17, 0, 0, 0], np.float32)}
    assert study.sensitivity_table(sens).splitlines()[2] == "| as built | 2 / 29 / 42 / 45 / 17 / 0 / 0 / 0 | -2 | 45.4 |"
    assert study.sensitivity_text(sens, 2, 0).endswith("8 timings x 2 trials in one rollout; unstable simulations: 0")


def test_the_stored_runs_give_the_committed_verdicts():
    runs = study.read_runs(STORED)
    st = study.landscape_stats(runs["points"], runs["landscape"], runs["landscape2"])
    assert st.best_x == (-1, -4, -4) and round(st.best_f, 1) == 68.5 and st.local_max == [-2] and st.repeat
    res, sync = study.group(runs, "fig6"), study.group(runs, "sync_stage")
    assert list(res) == [b[0] for b in study.FIG6_BARS]
    assert study.verdicts(st, res, sync) == {"landscape": "not reproduced", "fr_hc": "holds",
                                             "hc_everywhere": "not reproduced", "fr_pso": "partly", "pso_trap": "partly"}
    table = study.fig6_table(res, st.best_f, study.space().lower, study.space().upper)
    assert "| FR-HC shoulder | 8 | 31.6 ± 9.5 | 51.3 ± 29.6 | 75% | 0% | 100% |" in table
    live = study.group(runs, "live")
    assert study.live_text(live).splitlines()[1].startswith("FR-HC knee   live: trials 48.4 ± 18.9, best 47.9 ± 27.7 cm")
