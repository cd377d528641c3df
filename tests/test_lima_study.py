"""The lima notebook's study functions (mjxgait/papers/lima/study.py): budgets, the runs file, the
statistics, tables and verdicts, on small hand-made arrays and the stored runs file (no simulation,
no Jupyter kernel)."""

import dataclasses
import pathlib

import numpy as np
import pytest

from mjxgait.papers.lima import study
from mjxgait.papers.lima.config import LimaConfig
from mjxgait.papers.lima.experiment import ssa

STORED = pathlib.Path(__file__).resolve().parent.parent / "notebooks" / "lima_runs.npz"
X0 = np.zeros(100, np.float32)


def _report(fallen=True, best_m=0.12):
    return repr({"x0": {"fallen": fallen, "walk_distance_m": 0.08},
                 "best": {"fallen": fallen, "walk_distance_m": best_m}})


def _runs(seeds=3, iterations=4, chains=2, n_solutions=(1, 2, 2), sa=True, f_x0=0.08):
    """A hand-made runs file's contents: best-so-far rising linearly from f(x0) to 0.12 m (SSA)
    and 0.10 m (SA), evaluations ``chains`` per iteration."""
    ev = np.tile(chains * np.arange(1, iterations + 1, dtype=np.int32), (seeds, 1))
    out = {"f_x0": np.float64(f_x0), "x0": X0, "lower": X0 - 2.0, "upper": X0 + 2.0, "seeds": np.int64(seeds),
           "chains": np.int64(chains), "iterations": np.int64(iterations), "steps": np.int64(2),
           "duration": np.float64(0.5), "device": np.array("cpu"), "backend": np.array("native"),
           "key": np.array([0, 12], np.uint32), "arms": np.array(["ssa", "sa"] if sa else ["ssa"]),
           "report": np.array(_report())}
    for a, top in (("ssa", 0.12), ("sa", 0.10))[: 2 if sa else 1]:
        best = np.tile(np.linspace(f_x0, top, iterations, dtype=np.float32), (seeds, 1))
        out.update({f"{a}_best": best, f"{a}_evaluations": ev, f"{a}_done": np.zeros((seeds, iterations), bool),
                    f"{a}_best_x": np.zeros((seeds, 100), np.float32), f"{a}_best_f": best[:, -1].copy(),
                    f"{a}_wall_s": np.float64(2.0)})
    out.update(ssa_n_solutions=np.asarray(n_solutions, np.int32), ssa_outer=np.full(seeds, 2, np.int32))
    return out


def test_budget_presets_are_the_notebooks_budgets():
    paper, smoke = study.budget("paper"), study.budget("smoke")
    assert paper == study.Budget(seeds=32, chains=32, iterations=100, steps=40, duration=3.3, control=True)
    assert smoke == study.Budget(seeds=2, chains=4, iterations=3, steps=2, duration=0.5, control=True)
    assert study.overrides(smoke) == {"chains": 4, "iterations": 3, "steps": 2, "duration": 0.5}
    assert study.budget_line(paper) == ("budget: 32 seeds x 100 iterations x 32 chains, 40 SA steps per outer "
                                        "iteration, 3.3 s walks, control=True")
    with pytest.raises(ValueError, match="unknown lima budget"):
        study.budget("full")
    with pytest.raises(ValueError, match="chains"):
        dataclasses.replace(paper, chains=0)
    with pytest.raises(ValueError, match="duration"):
        dataclasses.replace(paper, duration=0.0)


def test_the_paper_budget_is_the_one_the_stored_runs_were_made_at():
    runs = study.read_runs(STORED)
    assert study.recorded_budget(runs) == study.budget("paper")
    assert study.recorded_budget(_runs(sa=False)).control is False


def test_control_is_plain_sa_with_the_ssa_schedule_over_the_whole_budget():
    s = ssa(LimaConfig(chains=5, t0=0.02, step0=0.2))
    c = study.control(s, iterations=7)
    assert (c.chains, c.steps, c.t0, c.t_final, c.step0, c.step_final, c.start) == (5, 7, 0.02, s.t_final, 0.2,
                                                                                     s.step_final, "x0")


def test_should_run_follows_mjxgait_run(tmp_path):
    path = tmp_path / "runs.npz"
    assert study.should_run(path, None) and study.should_run(path, "") and study.should_run(path, "1")
    with pytest.raises(FileNotFoundError):
        study.should_run(path, "0")
    path.write_bytes(b"")
    assert not study.should_run(path, None) and not study.should_run(path, "0") and study.should_run(path, "1")
    with pytest.raises(ValueError, match="MJXGAIT_RUN"):
        study.should_run(path, "yes")


def test_runs_file_round_trip_is_atomic(tmp_path, monkeypatch):
    runs = _runs()
    path = study.write_runs(tmp_path / "sub" / "runs.npz", runs)
    assert sorted(p.name for p in path.parent.iterdir()) == ["runs.npz"]  # the temporary file was renamed
    back = study.read_runs(path)
    assert list(back) == list(runs) and str(back["device"]) == "cpu" and study.arms(back) == ["ssa", "sa"]
    np.testing.assert_array_equal(back["ssa_best"], runs["ssa_best"])
    assert study.report(back)["best"]["walk_distance_m"] == 0.12

    def fail(*a, **k):
        raise OSError("disk full")

    monkeypatch.setattr(study.np, "savez_compressed", fail)
    with pytest.raises(OSError, match="disk full"):
        study.write_runs(path, {"f_x0": 1.0})
    assert sorted(p.name for p in path.parent.iterdir()) == ["runs.npz"]  # no temporary file left
    assert list(study.read_runs(path)) == list(runs)  # the old file is intact


def test_improvement_and_evaluations_to_gain():
    # §4: 0.089202 -> 0.174153 m is the paper's +95 %
    assert study.improvement(np.float32(study.PAPER_BEST), study.PAPER_F_X0) == pytest.approx(95.2, abs=0.05)
    best = np.array([[1.0, 1.1, 1.3, 1.3], [1.0, 1.2, 1.2, 1.5], [1.0, 1.0, 1.26, 1.4]])
    ev = np.array([[2, 4, 6, 8]] * 3)
    assert study.evaluations_to_gain(best, ev, 1.0) == 6  # median seed: 1.0, 1.1, 1.26, 1.4
    assert study.evaluations_to_gain(best, ev, 1.0, gain=0.1) == 4
    assert study.evaluations_to_gain(best, ev, 1.0, gain=0.5) is None  # the median never gets there


def test_on_bound_counts_coordinates_within_the_tolerance():
    lo, hi = X0 - 2.0, X0 + 2.0
    bx = np.zeros((2, 100), np.float32)
    bx[0, :3] = -2.0  # three on the lower bound
    bx[0, 3] = 1.995  # within 0.01 degree of the upper one
    bx[1, 4] = 1.98  # not within 0.01
    ob = study.on_bound(bx, lo, hi, X0)
    assert (ob.seeds, ob.n) == (1, 2)
    assert ob.lower == pytest.approx(3 / 200) and ob.upper == pytest.approx(1 / 200) and ob.share == pytest.approx(4 / 200)
    assert ob.mean_deviation == pytest.approx((6 + 1.995 + 1.98) / 200)
    assert study.on_bound_line("sa", ob).startswith("SA: share of best coordinates on a bound 2.0 % (lower 1.5 %, upper 0.5 %)")


def test_verdict_thresholds():
    assert [study.claim1_verdict(m) for m in (95, 80, 79.9, 25, 24.9)] == ["holds", "holds", "partly", "partly",
                                                                           "not reproduced"]
    assert study.claim2_verdict(np.array([1, 1, 2, 0])) == ("holds", 0.5)
    assert study.claim2_verdict(np.array([1, 2, 2])) == ("partly", pytest.approx(1 / 3))
    assert study.claim2_verdict(np.array([2, 2, 0]))[0] == "not reproduced"


def test_tables_and_summary_on_hand_made_runs():
    runs = _runs()
    table = study.numbers_table(runs).splitlines()
    assert table[3] == "| SSA (ours, 3 seeds) | 0.0800 | 0.1200 [0.1200, 0.1200] | +50 % [+50, +50] | 8 | 2.0 s for all seeds, cpu |"
    assert table[4].startswith("| SA (ours, 3 seeds) | 0.0800 | 0.1000 [0.1000, 0.1000] | +25 % [+25, +25] | 8 |")
    speed = study.speed_text(runs).splitlines()
    assert speed[0].startswith("SSA: 83.33 ms per walk of 0.5 s")  # 2 s / (3 seeds x 8 walks)
    assert speed[1] == "median seed reaches +25 % after 6 evaluations"  # 0.08, 0.093, 0.107, 0.12
    text = study.summary(runs)
    assert "improves x0 by 95 % (2942 iterations): partly** at this budget. Median over 3 seeds of best / f(x0) - 1 = +50 %" in text
    assert "median +25 %; SSA − SA per seed (paired) median +20.0 mm (too few seeds for a test)." in text
    assert "**Claim 2, one solution: partly** (33 % of seeds found exactly one; counts [0, 1, 2])" in text
    assert "x0 falls within the 0.5 s walk" in text and "0.120 m-equivalent in 0.5 s (24.0 cm/s)" in text
    assert "rarely binding" in text
    ssa_only = study.summary(_runs(sa=False, n_solutions=(1, 1, 1)))
    assert "Control" not in ssa_only and "one solution: holds" in ssa_only
    lines = study.runs_text(runs, "r.npz").splitlines()
    assert lines[0] == study.budget_line(study.Budget(seeds=3, chains=2, iterations=4, steps=2, duration=0.5))
    assert lines[2] == ("ssa: 3 seeds x 4 iterations x 2 chains = 24 walks of 0.5 s in 2.0 s wall (compilation included) "
                        "on cpu, backend native")
    assert lines[4] == "runs file: r.npz | arms: ['ssa', 'sa'] | recorded on: cpu | backend: native"


def test_figures_draw_every_seed_and_the_median():
    pytest.importorskip("matplotlib")
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig = study.progress_figure(_runs())
    assert len(fig.axes[0].lines) == 2 * (3 + 1) + 4  # per arm 3 seeds and the median; 3 horizontal and 1 vertical line
    plt.close(fig)
    fig = study.deviation_figure(np.zeros((2, 100)), np.zeros(100))
    assert [t.get_text() for t in fig.axes[0].get_xticklabels()][0] == study.LIMA_COLUMNS[0].replace("_", "\n")
    plt.close(fig)


def test_the_stored_runs_give_the_committed_numbers():
    runs = study.read_runs(STORED)
    table = study.numbers_table(runs)
    assert "| SSA (ours, 32 seeds) | 0.0818 | 0.1210 [0.1175, 0.1267] | +48 % [+44, +55] | 3200 |" in table
    assert "| SA (ours, 32 seeds) | 0.0818 | 0.1227 [0.1192, 0.1285] | +50 % [+46, +57] | 3200 |" in table
    assert study.speed_text(runs).splitlines()[1] == "median seed reaches +25 % after 64 evaluations"
    assert study.solutions_text(runs).splitlines()[0].startswith("distinct solutions per seed: [0, 1, 31]")
    text = study.summary(runs)
    assert "(2942 iterations): partly** at this budget" in text and "median -1.6 mm, Wilcoxon p = 0.00066." in text
    assert "**Claim 2, one solution: partly** (3 % of seeds found exactly one; counts [0, 1, 31])" in text
    assert "0.127 m-equivalent in 3.3 s (3.8 cm/s)" in text
