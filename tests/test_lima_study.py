"""The lima study on the study layer (mjxgait/papers/lima/study.py: budgets, arms, claims), its folder read back
(records.py) and the notebook's analysis (analysis.py: statistics, tables and verdicts), on small hand-made
arrays and the stored study folder notebooks/lima/ (no simulation outside the slow test, no Jupyter kernel)."""

import dataclasses
import pathlib

import numpy as np
import pytest

from mjxgait.config import ConfigError
from mjxgait.papers.lima import analysis, records, study
from mjxgait.papers.lima import config as lima_config
from mjxgait.papers.lima.config import LimaConfig
from mjxgait.papers.lima.experiment import control, ssa
from mjxgait.study import presets
from mjxgait.study.claims import VERDICTS

STORED = pathlib.Path(__file__).resolve().parent.parent / "notebooks" / "lima"
X0 = np.zeros(100, np.float32)


def _report(fallen=False, best_m=0.12):
    return repr({"x0": {"fallen": fallen, "walk_distance_m": 0.08},
                 "best": {"fallen": fallen, "walk_distance_m": best_m}})


def _runs(seeds=3, iterations=4, chains=2, n_solutions=(1, 2, 2), sa=True, f_x0=0.08, k=2):
    """A hand-made runs file's contents: best-so-far rising linearly from f(x0) to 0.12 m (SSA)
    and 0.10 m (SA), evaluations ``chains`` per iteration; re-simulations equal to the bests, the
    noisy walks 10 % lower, the native re-walks 1 mm higher, the rigid model 20 % lower."""
    ev = np.tile(chains * np.arange(1, iterations + 1, dtype=np.int32), (seeds, 1))
    arms_ = ["ssa", "sa"] if sa else ["ssa"]
    out = {"f_x0": np.float64(f_x0), "x0": X0, "lower": X0 - 2.0, "upper": X0 + 2.0, "seeds": np.int64(seeds),
           "chains": np.int64(chains), "iterations": np.int64(iterations), "steps": np.int64(2),
           "duration": np.float64(0.5), "noise_trials": np.int64(k), "device": np.array("cpu"),
           "backend": np.array("native"), "robot": np.array("simtwo_humanoid10_mipsd"), "interval": np.float64(0.4),
           "key": np.array([0, 12], np.uint32), "arms": np.array(arms_), "report": np.array(_report()),
           "world": np.array("shipped")}
    for a, top in (("ssa", 0.12), ("sa", 0.10))[: 2 if sa else 1]:
        best = np.tile(np.linspace(f_x0, top, iterations, dtype=np.float32), (seeds, 1))
        out.update({f"{a}_best": best, f"{a}_evaluations": ev, f"{a}_done": np.zeros((seeds, iterations), bool),
                    f"{a}_best_x": np.zeros((seeds, 100), np.float32), f"{a}_best_f": best[:, -1].copy(),
                    f"{a}_wall_s": np.float64(2.0)})
    # outer results: first at iteration 1 (x = 0), second at iteration 3 (x = 3 degrees away, 1 mm worse)
    end = np.zeros((seeds, iterations), bool)
    end[:, [1, 3]] = True
    ox = np.zeros((seeds, iterations, 100), np.float32)
    ox[:, 3, 0] = 3.0
    of = np.full((seeds, iterations), 0.12, np.float32)
    of[:, 3] = 0.119
    out.update(ssa_n_solutions=np.asarray(n_solutions, np.int32), ssa_outer=np.full(seeds, 2, np.int32),
               ssa_outer_end=end, ssa_outer_x=ox, ssa_outer_f=of, ssa_outer_added=end.copy(),
               ssa_stopped=np.array([True] + [False] * (seeds - 1)))
    g = np.concatenate([[f_x0]] + [out[f"{a}_best_f"] for a in arms_]).astype(np.float32)
    out.update(resim_f=g + 0.001, resim_fallen=np.zeros(len(g), bool), resim_fall_time=np.full(len(g), 0.5, np.float32),
               resim_support=g, resim_torso=g + 0.001, noisy_f=np.tile(0.9 * g, (k, 1)),
               noisy_fallen=np.zeros((k, len(g)), bool), rigid_f=0.8 * g, rigid_fallen=np.zeros(len(g), bool),
               transfer_f=g - 0.002, transfer_fallen=np.zeros(len(g), bool), transfer_backend=np.array("mjx"))
    return out


def test_budget_presets_are_the_notebooks_budgets():
    paper, smoke = study.budget("paper"), study.budget("smoke")
    interval = lima_config.REIDENTIFIED_INTERVAL
    assert paper == study.Budget(seeds=32, chains=64, iterations=136, steps=45, duration=round(11 * interval, 6),
                                 control=True, noise_trials=8, world="converged",
                                 robot=lima_config.REIDENTIFIED_ROBOT, interval=interval)
    assert paper.chains * (paper.steps + 1) == 2944  # the first outer iteration: the paper's 2942 walks (§4)
    assert smoke == study.Budget(seeds=2, chains=4, iterations=3, steps=2, duration=0.5, control=True, noise_trials=2,
                                 **{k: study.REIDENTIFIED[k] for k in ("robot", "interval", "world")})
    stored = study.budget("paper6")
    assert study.overrides(stored) == {"chains": 64, "iterations": 46, "steps": 15, "duration": 4.4}
    assert study.overrides(dataclasses.replace(stored, world="converged"))["world"] == "converged"
    # the decisive budgets walk the re-identified robot at its own interval; the stored runs' robot stays the default
    assert {k: study.overrides(paper)[k] for k in ("robot", "interval", "duration", "world")} == {
        "robot": lima_config.REIDENTIFIED_ROBOT, "interval": interval, "duration": paper.duration, "world": "converged"}
    assert analysis.budget_line(paper) == (f"budget: 32 seeds x 136 iterations x 64 chains, 45 SA steps per outer "
                                           f"iteration, {paper.duration} s walks, control=True, 8 noisy re-walks")
    cfg = LimaConfig(**study.overrides(paper))
    assert (cfg.chains, cfg.iterations, cfg.steps, cfg.interval) == (paper.chains, paper.iterations, paper.steps,
                                                                     interval)
    assert (LimaConfig().chains, LimaConfig().iterations, LimaConfig().steps) == (64, 136, 45)
    assert 3 * paper.steps == paper.iterations - 1  # three outer iterations: the stopping rule (patience 2) can fire
    with pytest.raises(ConfigError, match="unknown lima budget"):
        study.budget("full")
    for bad in ({"chains": 0}, {"duration": 0.0}, {"world": "moon"}, {"steps": 50, "iterations": 40}):
        with pytest.raises(ConfigError, match=next(iter(bad)) if "steps" not in bad else "no whole outer iteration"):
            presets(study.Budget, bad=bad)


def test_every_outer_iteration_is_a_whole_anneal_of_the_papers_size():
    """Issue 39 item 3: SSA's outer iteration is one SA solve of the paper's 2942 walks (§3, §4), not a third of
    them; the stored runs keep their own layout (three 15-step anneals in 46 iterations)."""
    s = ssa(LimaConfig())
    assert s.steps == 45 and s.chains * (s.steps + 1) == 2944 and LimaConfig().iterations == 1 + 3 * s.steps
    assert study.BUDGETS["paper6"] == study.Budget(seeds=6, **study.LEGACY)
    for name in ("cpu20", "cpu20-fine", "paper-fine", "paper-ssa"):
        b = study.budget(name)
        assert b.iterations == 1 + study.OUTER * b.steps, name
        assert b.robot == lima_config.REIDENTIFIED_ROBOT, name
    p2p = study.budget("p2p")
    assert (p2p.chains, p2p.steps, p2p.iterations, p2p.control, p2p.world) == (1, 2942, 2943, False, "converged")
    cpu = study.budget("cpu20")
    assert cpu.world == "converged" and study.budget("cpu20-fine").world == "fine"
    assert study.budget("paper-fine").world == "fine"
    assert study.STUDY.walks("cpu20") == 2 * 20 * 8 * 100  # 32000 walks of 4.9 s: about 2 h on 2 cores


def test_ssa_vs_sa_is_an_equivalence_claim_with_a_fixed_margin_and_enough_seeds():
    c = study.CLAIM_SA
    assert (c.test, c.alternative, c.source) == ("equivalence", "two-sided", "ours")
    assert c.margin == pytest.approx(0.05 * 0.089202) and c.effect == pytest.approx(c.margin / study.SD_GUESS_M)
    needed = study.seeds_needed()
    assert needed is not None and study.SEEDS >= max(20, needed) and study.budget("cpu20").seeds == study.SEEDS
    assert study.tost_power(needed) >= 0.8 > study.tost_power(needed - 1)
    assert study.tost_power(6) < 0.5 < 0.8 <= study.tost_power(study.SEEDS)
    assert study.budget("paper").seeds >= study.SEEDS


def test_arms_are_ssa_and_the_paired_plain_sa_control():
    a = study.arms(study.budget("smoke"))
    assert [x.name for x in a] == ["ssa", "sa"] and {x.key for x in a} == {study.KEY_SEED} and {x.seeds for x in a} == {2}
    assert a[1].overrides == {**a[0].overrides, "optimizer": "sa"}
    e = a[1].experiment()
    assert type(e.optimizer).__name__ == "SimulatedAnnealing" and e.optimizer.steps == 3 and e.optimizer.chains == 4
    assert type(a[0].experiment().optimizer).__name__ == "StretchedSA"
    np.testing.assert_array_equal(e.x0, analysis.load_runs(STORED)["x0"])  # every chain starts exactly at x0
    assert [x.name for x in study.arms(study.budget("paper-ssa"))] == ["ssa"]
    assert study.STUDY.walks("smoke") == 2 * 2 * 3 * 4


def test_the_stored_runs_were_made_at_a_preset_budget_on_the_mipsd_model():
    runs = records.load_runs(STORED)
    assert analysis.recorded_budget(runs) == study.BUDGETS["paper6"]
    assert str(runs["robot"]) == "simtwo_humanoid10_mipsd" and str(runs["world"]) == "shipped"
    assert analysis.recorded_budget(_runs(sa=False)).control is False
    assert records.load_runs(STORED, rewalks=None).keys() < runs.keys()  # without the after stage: the arms alone
    assert "resim_f" not in records.load_runs(STORED, rewalks=None)


def test_control_is_plain_sa_with_the_ssa_schedule_over_the_whole_budget():
    s = ssa(LimaConfig(chains=5, t0=0.02, step0=0.2))
    c = control(s, iterations=7)
    assert (c.chains, c.steps, c.t0, c.t_final, c.step0, c.step_final, c.start) == (5, 7, 0.02, s.t_final, 0.2,
                                                                                     s.step_final, "x0")


def test_ssa_state_is_rederived_from_the_recorded_outer_iterations():
    """records re-derives SSA's final state from its history: the solutions are the added outer results,
    the stopping rule fires after `patience` outer ends without an addition (or at max_solutions)."""
    end = np.array([[0, 1, 0, 1, 1], [0, 1, 0, 1, 0], [0, 1, 1, 1, 1]], bool)
    added = np.array([[0, 1, 0, 0, 0], [0, 1, 0, 1, 0], [0, 1, 1, 1, 1]], bool)
    assert records.no_new(end, added).tolist() == [2, 0, 0]
    ox = np.arange(3 * 5 * 2, dtype=np.float32).reshape(3, 5, 2)
    h = {"done": np.zeros((3, 5), bool), "metrics.outer_end": end, "metrics.outer_added": added, "metrics.outer_x": ox,
         "metrics.outer_f": np.ones((3, 5), np.float32), "metrics.n_solutions": np.cumsum(added, 1).astype(np.int32),
         "metrics.outer": np.cumsum(end, 1).astype(np.int32)}
    st = records._ssa_state(h, np.zeros((3, 2)), {"max_solutions": 4, "patience": 2})
    assert st["ssa_stopped"].tolist() == [True, False, True]  # seed 0: two ends without a new one; seed 2: 4 of 4
    assert st["ssa_n_solutions"].tolist() == [1, 2, 4] and st["ssa_outer"].tolist() == [3, 2, 4]
    np.testing.assert_array_equal(st["ssa_solutions_x"][1, :2], ox[1, [1, 3]])
    assert st["ssa_solutions_f"][1].tolist() == [1, 1, -np.inf, -np.inf]
    h["done"][0, 4] = True  # after the stop the loop repeats the last record: masked out
    assert not records._ssa_state(h, np.zeros((3, 2)), {"max_solutions": 4, "patience": 2})["ssa_outer_end"][0, 4]


@pytest.mark.slow
def test_the_smoke_study_writes_the_stored_record_and_resumes_without_running_again(tmp_path, monkeypatch):
    """`mjxgait study lima --budget smoke` (the re-identified robot at 1 ms): both arms and the after stage into one
    folder, read back as the stored study's record but for the rigid-joint control (the stored robot's twin alone);
    run again, nothing is simulated."""
    r = study.STUDY.run("smoke", tmp_path / "s", progress=False)
    assert r.complete and r.ran == ("ssa", "sa") and (tmp_path / "s" / records.REWALKS).exists()
    runs = records.load_runs(tmp_path / "s")
    # the stored (2 ms) study's record, less the rigid control (the stored robot's twin alone), plus the walks at
    # half the timestep (a converged-world run's)
    stored = {k for k in records.load_runs(STORED) if not k.startswith("rigid_")}
    assert set(runs) == stored | {"fine_f", "fine_fallen"}
    assert (str(runs["robot"]), float(runs["interval"]), str(runs["world"])) == (
        lima_config.REIDENTIFIED_ROBOT, lima_config.REIDENTIFIED_INTERVAL, "converged")
    assert runs["ssa_best"].shape == runs["sa_best"].shape == (2, 3) and runs["noisy_f"].shape == (2, 5)
    assert (runs["ssa_best_f"] >= float(runs["f_x0"]) - 1e-7).all()  # x0 is evaluated first: never worse
    from mjxgait.papers.lima import rewalks

    monkeypatch.setattr(rewalks, "rewalk", lambda *a, **k: pytest.fail("the after stage ran again"))
    again = study.STUDY.run("smoke", tmp_path / "s", progress=False)
    assert again.complete and again.ran == () and again.skipped == ("ssa", "sa")


def test_improvement_and_evaluations_to_gain():
    # §4: 0.089202 -> 0.174153 m is the paper's +95 %
    assert analysis.improvement(np.float32(analysis.PAPER_BEST), analysis.PAPER_F_X0) == pytest.approx(95.2, abs=0.05)
    best = np.array([[1.0, 1.1, 1.3, 1.3], [1.0, 1.2, 1.2, 1.5], [1.0, 1.0, 1.26, 1.4]])
    ev = np.array([[2, 4, 6, 8]] * 3)
    assert analysis.evaluations_to_gain(best, ev, 1.0) == 6  # median seed: 1.0, 1.1, 1.26, 1.4
    assert analysis.evaluations_to_gain(best, ev, 1.0, gain=0.1) == 4
    assert analysis.evaluations_to_gain(best, ev, 1.0, gain=0.5) is None  # the median never gets there


def test_on_bound_counts_coordinates_within_the_tolerance():
    lo, hi = X0 - 2.0, X0 + 2.0
    bx = np.zeros((2, 100), np.float32)
    bx[0, :3] = -2.0  # three on the lower bound
    bx[0, 3] = 1.995  # within 0.01 degree of the upper one
    bx[1, 4] = 1.98  # not within 0.01
    ob = analysis.on_bound(bx, lo, hi, X0)
    assert (ob.seeds, ob.n) == (1, 2)
    assert ob.lower == pytest.approx(3 / 200) and ob.upper == pytest.approx(1 / 200) and ob.share == pytest.approx(4 / 200)
    assert ob.mean_deviation == pytest.approx((6 + 1.995 + 1.98) / 200)
    assert analysis.on_bound_line("sa", ob).startswith("SA: share of best coordinates on a bound 2.0 % (lower 1.5 %, upper 0.5 %)")


def test_walks_to_best_and_best_within_on_hand_made_histories():
    best = np.array([[1.0, 2.0, 2.0, 3.0, 3.0], [1.0, 1.0, 1.0, 1.0, 1.0], [0.0, 5.0, 5.0, 5.0, 5.0]])
    ev = np.array([[2, 4, 6, 8, 10]] * 3)
    assert analysis.walks_to_best(best, ev).tolist() == [8, 2, 4]  # first reached, not last improved
    assert analysis.best_within(best, ev, 5).tolist() == [2.0, 1.0, 5.0]  # iterations with <= 5 walks
    assert analysis.best_within(best, ev, 1).tolist() == [1.0, 1.0, 0.0]  # none: the first iteration
    assert analysis.best_within(best, ev, 100).tolist() == [3.0, 1.0, 5.0]
    runs = _runs()  # best-so-far rises every iteration: the final best is reached at the last one (8 walks)
    assert analysis.walks_to_best_text(runs) == ("walks to the final best per seed: SSA median 8 [8, 8] of 8 "
                                                 "(0 of 3 seeds inside the first outer iteration, 6 walks); "
                                                 "SA median 8 [8, 8] of 8")


def _seeds(n=20, sd=0.001, seed=0):
    return np.random.default_rng(seed).normal(0.0, sd, n)


def test_ssa_vs_sa_verdicts_on_the_layer():
    runs = _runs(seeds=20, n_solutions=[1] * 20)
    runs["sa_best_f"] = runs["ssa_best_f"] + _seeds().astype(np.float32)  # within a quarter of the margin
    v = {x.claim.id: x for x in analysis.verdicts(runs)}
    assert v["SSA vs SA"].verdict == "holds" and v["SSA vs SA"].n == 20
    runs["sa_best_f"] = runs["ssa_best_f"] + 0.02 + _seeds().astype(np.float32)  # SA 20 mm better
    assert {x.claim.id: x for x in analysis.verdicts(runs)}["SSA vs SA"].verdict == "fails"
    few = _runs(seeds=6, n_solutions=[1] * 6)
    few["sa_best_f"] = few["ssa_best_f"] + 0.003 + _seeds(6, 0.004).astype(np.float32)
    w = {x.claim.id: x for x in analysis.verdicts(few)}["SSA vs SA"]
    assert w.verdict == "inconclusive" and w.power == pytest.approx(study.tost_power(6))
    ssa_only = {x.claim.id: x for x in analysis.verdicts(_runs(sa=False))}["SSA vs SA"]
    assert ssa_only.verdict == "not testable"


def _at_paper_walks(runs: dict) -> dict:
    """``runs`` as if each seed made the paper's walks (x0's and 2943 more, as ``paper6``) in outer iterations of one
    step (so a run holds several)."""
    for a in analysis.arms(runs):
        runs[f"{a}_evaluations"] = runs[f"{a}_evaluations"] * (study.PAPER_WALKS // int(runs[f"{a}_evaluations"][0, -1]))
    runs["steps"] = np.int64(1)
    return runs


def test_paper_claims_are_judged_with_the_four_words():
    runs = _runs(seeds=8, n_solutions=[1] * 7 + [2])
    v = {x.claim.id: x for x in analysis.verdicts(runs)}
    # 8 walks per seed, in one outer iteration of 2 steps: neither claim is about such a run
    assert v["1"].verdict == v["2"].verdict == "not testable" and "8 walks per seed" in v["1"].why
    assert "+50.0 %" in v["1"].why and "one outer iteration" in v["2"].why
    runs = _at_paper_walks(runs)
    v = {x.claim.id: x for x in analysis.verdicts(runs)}
    assert v["1"].verdict == "fails" and v["1"].estimate == pytest.approx(50.0)  # +50 % every seed: below +95 %
    assert v["2"].verdict == "inconclusive" and v["2"].estimate == pytest.approx(7 / 8)  # binomial: p = 0.07
    runs["ssa_best"][:, -1] = runs["ssa_best"][:, 0] * 2.0  # +100 % at the last iteration (2944 walks)
    runs["ssa_best"] += _seeds(8, 1e-3)[:, None].astype(np.float32)
    assert {x.claim.id: x for x in analysis.verdicts(runs)}["1"].verdict == "holds"
    runs["ssa_n_solutions"] = np.ones(8, np.int32) * 2
    assert {x.claim.id: x for x in analysis.verdicts(runs)}["2"].verdict == "fails"
    assert {x.verdict for x in analysis.verdicts(runs)} <= set(VERDICTS)


def test_noise_verdict_is_a_curve_of_the_retained_gain():
    runs = _runs(seeds=8, n_solutions=[1] * 8, k=3)
    n = 1 + 2 * 8
    g = np.concatenate([[0.08], np.full(8, 0.12), np.full(8, 0.10)])  # x0, SSA bests (gain 40 mm), SA bests
    levels = np.array([0.1, 1.0])
    keep = np.array([0.9, -0.5])  # the bests keep 90 % of their gain at 0.1 deg, fall 20 mm under x0 at 1 deg
    f = np.empty((2, 3, n))
    for i, share in enumerate(keep):
        f[i] = 0.07 + (g - 0.08) * share + _seeds(n, 1e-4, i)  # x0 walks 0.07 m under noise
    runs.update(curve_deg=levels, curve_f=f)
    lv, r = analysis.retained_curve(runs)
    np.testing.assert_allclose(lv, levels)
    np.testing.assert_allclose(r, keep, atol=0.02)
    v = [x for x in analysis.verdicts(runs) if x.claim.id.startswith("noise")]
    assert [x.claim.id for x in v] == ["noise (0.1°)", "noise (1°)"] and [x.verdict for x in v] == ["holds", "fails"]
    assert all(x.claim.source == "ours" for x in v)
    assert analysis.noise_curve_text(runs).endswith("0.1° 90 %, 1° -50 %")
    del runs["curve_f"], runs["curve_deg"]  # a folder without the curve: the re-walks' one level
    assert [x.claim.id for x in analysis.verdicts(runs) if x.claim.id.startswith("noise")] == ["noise (0.5°)"]


def test_a_verdict_that_differs_between_the_timesteps_is_dt_dependent():
    from mjxgait.study import Verdict

    def v(cid, word):
        return Verdict(dataclasses.replace(study.CLAIM1, id=cid), word, "")

    labels = analysis.dt_labels({"shipped": [v("1", "fails"), v("2", "holds")],
                                 "converged": [v("1", "fails"), v("2", "inconclusive")]})
    assert labels == {"1": "fails", "2": "dt-dependent (shipped: holds, converged: inconclusive)"}
    assert analysis.dt_labels({"shipped": [v("1", "holds")], "converged": []}) == {
        "1": "dt-dependent (shipped: holds, converged: not run)"}
    converged = {**_runs(), "world": np.array("converged")}
    block = analysis.results_block({"shipped": _runs(), "converged": converged})
    assert "**shipped world, simtwo_humanoid10_mipsd**" in block and "**converged world, simtwo_humanoid10_mipsd**" in block
    assert "dt-dependent" not in block and block.count("Labels on ") == 1
    assert "over its worlds (shipped, converged)" in block
    # two robots, or one robot in two chain layouts (the p2p folder): each is labelled apart (a verdict is
    # dt-dependent only between the timesteps of one robot and layout)
    other = {**converged, "robot": np.array(lima_config.REIDENTIFIED_ROBOT), "interval": np.float64(0.45)}
    two = analysis.results_block({"shipped": _runs(), "converged": other})
    assert two.count("Labels on ") == 2 and two.count("(one world run: no verdict can be called dt-dependent yet)") == 2
    p2p = {**converged, "chains": np.int64(1), "steps": np.int64(5)}
    layouts = analysis.results_block({"converged": converged, "p2p": p2p})
    assert "**p2p: converged world, simtwo_humanoid10_mipsd** (3 seeds" in layouts
    assert layouts.count("Labels on ") == 2 and "at 1 chains x 5 steps over its worlds (converged)" in layouts


def test_recount_applies_the_counting_rule_to_the_recorded_results():
    runs = _runs()
    e, x, f = runs["ssa_outer_end"], runs["ssa_outer_x"], runs["ssa_outer_f"]
    assert analysis.recount(e, x, f, 2.0, 0.01).tolist() == [2, 2, 2]  # 3 degrees apart, 1 mm worse: distinct
    assert analysis.recount(e, x, f, 5.0, 0.01).tolist() == [1, 1, 1]  # within epsilon: the same solution
    assert analysis.recount(e, x, f, 2.0, 0.0005).tolist() == [1, 1, 1]  # 1 mm worse than the best: not accepted
    table = analysis.sensitivity_table(runs, epsilons=(2.0, 5.0), tolerances=(0.0005, 0.01)).splitlines()
    assert table[0] == "| ε (deg) | tol 0.0005 m | tol 0.01 m |"
    assert table[2] == "| 2 | 100 % (1) | 0 % (2) |" and table[3] == "| 5 | 100 % (1) | 100 % (1) |"
    np.testing.assert_allclose(analysis.outer_distances(runs), [3.0, 3.0, 3.0])


def test_the_bests_at_half_the_timestep_are_counted_within_two_percent():
    """Issue 39 item 1 on the optimised gaits: a run in the converged world walks x0 and every best again at half
    the timestep; the text counts the bests whose walk moves by less than 2 %."""
    runs = _runs()
    assert analysis.convergence_text(runs) == "" and "half the timestep" not in analysis.transfer_text(runs)
    fine = runs["resim_f"].copy()
    fine[1] *= 1.05  # one SSA best moves 5 %, the rest 1 %
    fine[2:] *= 1.01
    runs["fine_f"] = fine
    text = analysis.convergence_text(runs)
    assert text.startswith("at half the timestep (natively): x0 +0.0 %")
    assert "SSA bests 2 of 3 within 2 % (median 1.0 %, largest 5.0 %)" in text
    assert "SA bests 3 of 3 within 2 %" in text and text in analysis.transfer_text(runs)
    assert text in analysis.results_block({"converged": runs})


def test_a_verdict_that_moves_when_the_bests_are_walked_at_half_the_timestep_is_dt_dependent():
    """The converged world's bests walked at half the timestep are judged again (claim 1, SSA vs SA): the control's
    bests raised to SSA's there turn SSA vs SA from "fails" into "holds", so its label is dt-dependent, while the
    claims not walked again (2, noise) keep their one verdict."""
    runs = _at_paper_walks({**_runs(seeds=10, n_solutions=(1,) * 10), "world": np.array("converged")})
    fine = runs["resim_f"].copy()
    fine[11:] = fine[1:11] + np.random.default_rng(0).normal(0, 0.001, 10)
    runs["fine_f"] = fine
    assert {v.claim.id: v.verdict for v in analysis.verdicts(runs)}["SSA vs SA"] == "fails"
    assert [(v.claim.id, v.verdict) for v in analysis.fine_verdicts(runs)] == [("1", "fails"), ("SSA vs SA", "holds")]
    block = analysis.results_block({"converged": runs})
    assert "SSA vs SA: **dt-dependent (converged: fails, converged bests at half dt: holds)**" in block
    assert "1: **fails**" in block and "2: **holds**" in block and "noise (0.5°): **holds**" in block


def test_resim_slices_x0_and_each_arms_bests():
    runs = _runs(seeds=3)
    assert analysis.resim(runs, "resim_f") == pytest.approx(0.081)
    np.testing.assert_allclose(analysis.resim(runs, "resim_f", "ssa"), 0.121, rtol=1e-6)
    np.testing.assert_allclose(analysis.resim(runs, "resim_f", "sa"), 0.101, rtol=1e-6)
    assert analysis.resim(runs, "noisy_f", "sa").shape == (2, 3)


def test_tables_and_summary_on_hand_made_runs():
    runs = _runs()
    table = analysis.numbers_table(runs).splitlines()
    assert table[3] == "| SSA (ours, 3 seeds) | 0.0800 | 0.1200 [0.1200, 0.1200] | +50 % [+50, +50] | 8 | 2.0 s for all seeds, cpu |"
    assert table[4].startswith("| SA (ours, 3 seeds) | 0.0800 | 0.1000 [0.1000, 0.1000] | +25 % [+25, +25] | 8 |")
    speed = analysis.speed_text(runs).splitlines()
    assert speed[0].startswith("SSA: 83.33 ms per walk of 0.5 s")  # 2 s / (3 seeds x 8 walks)
    assert speed[1] == "median seed reaches +25 % after 6 evaluations"  # 0.08, 0.093, 0.107, 0.12
    text = analysis.summary(runs)
    assert "**f(x0) = 0.080 m** (paper 0.089 m) on the simtwo_humanoid10_mipsd model in the shipped world, without falling" in text
    assert ("improves x0 by 95 % (2942 iterations): **1: not testable** (8 walks per seed, fewer than the claim's "
            "2942 after x0's (here SSA's median improvement +50.0 %))") in text
    assert "Median SSA improvement +50 % (+50 … +50 %) with 8 walks per seed" in text
    assert "**SSA vs SA (ours): inconclusive** (inconclusive at n = 3: +0.02 [" in text
    assert "SSA − SA per seed median +20.0 mm." in text
    assert "walks to the final best per seed: SSA median 8" in text
    assert "**2: not testable**" in text and "counts [0, 1, 2], stopping rule fired in 1 of 3 runs" in text
    assert "0.5° **inconclusive** (gain +36.0 mm, p = 0.25, n = 3)" in text  # 0.9 x (0.12 - 0.08)
    assert "share of the noiseless gain kept by the bests' noisy walks over x0's, 0.5° 90 %" in text
    assert "**Falls:** 0 of 3 SSA bests fall" in text and "0.120 m in 0.5 s (24.0 cm/s)" in text
    assert "rarely binding" in text
    falls = analysis.falls_text(runs).splitlines()
    assert falls[0] == "x0: does not fall in the 0.5 s walk; feet 0.080 m, torso 0.081 m"
    assert falls[1] == "SSA bests: 0 of 3 fall; torso - feet distance median +1.0 mm [+1.0, +1.0]"
    tr = analysis.transfer_text(runs).splitlines()
    assert tr[0].startswith("SSA: mjx - native per best median -2.0 mm") and "on the rigid-joint control +50 %" in tr[0]
    old = {k: v for k, v in runs.items() if not k.startswith("transfer_")}  # a file from before: re-walked natively
    assert analysis.transfer_text(old).startswith("SSA: native - native per best median +1.0 mm")
    ssa_only = analysis.summary(_runs(sa=False, n_solutions=(1, 1, 1)))
    assert "; SA median" not in ssa_only and " SA median +" not in ssa_only and "**SSA vs SA (ours): not testable** (this folder holds no control arm)" in ssa_only
    lines = analysis.runs_text(runs, "r.npz").splitlines()
    assert lines[0] == analysis.budget_line(study.Budget(seeds=3, chains=2, iterations=4, steps=2, duration=0.5, noise_trials=2))
    assert lines[2] == ("ssa: 3 seeds x 4 iterations x 2 chains = 24 walks of 0.5 s in 2.0 s wall (compilation included) "
                        "on cpu, backend native")
    assert lines[4] == "runs file: r.npz | arms: ['ssa', 'sa'] | recorded on: cpu | backend: native"


def test_figures_draw_every_seed_and_the_median():
    pytest.importorskip("matplotlib")
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig = analysis.progress_figure(_runs())
    assert len(fig.axes[0].lines) == 2 * (3 + 1) + 4  # per arm 3 seeds and the median; 3 horizontal and 1 vertical line
    plt.close(fig)
    fig = analysis.deviation_figure(np.zeros((2, 100)), np.zeros(100))
    assert [t.get_text() for t in fig.axes[0].get_xticklabels()][0] == analysis.LIMA_COLUMNS[0].replace("_", "\n")
    plt.close(fig)


def test_the_stored_runs_give_the_readme_numbers():
    """The lima page (docs/papers/lima.md) quotes the stored runs: its results block is :func:`analysis.results_block`
    of the stored folder, and its other numbers are recomputed from it."""
    runs = records.load_runs(STORED)
    from docs_text import page
    sec = page("papers/lima")
    import importlib.util

    spec = importlib.util.spec_from_file_location("lima_results_block", STORED.parent.parent / "scripts" / "lima_results_block.py")
    gen = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(gen)
    block = sec.split(gen.START)[1].split(gen.END)[0]
    assert gen.replaced(sec, gen.block()) == sec  # the page holds the generated block
    if gen.folders() == {"shipped": STORED}:
        assert block == analysis.results_block({"shipped": runs})
    f_x0 = float(runs["f_x0"])
    assert f"f(x0) = {f_x0:.3f} m" in sec
    imp = analysis.improvement(runs["ssa_best_f"], f_x0)
    assert f"+{np.median(imp):.0f} %" in sec
    b = analysis.recorded_budget(runs)
    assert f"{b.seeds} seeds" in sec and f"{b.chains} chains" in sec
    for w in ("partly", "not reproduced", "no significant difference"):
        assert w not in block


def test_the_stored_noise_curve_reuses_the_rewalks_offsets():
    """notebooks/lima/noise_curve.npz: at 0.5 deg the curve's walks are the re-walks' noisy walks (the same unit
    draws scaled), so the curve and the re-walks agree where they meet."""
    runs = records.load_runs(STORED)
    i = list(runs["curve_deg"]).index(study.NOISE_DEG)
    np.testing.assert_array_equal(runs["curve_f"][i], runs["noisy_f"])
    assert runs["curve_f"].shape == (4, int(runs["noise_trials"]), 13)
    import jax

    from mjxgait.papers.lima import rewalks

    unit = np.asarray(jax.random.normal(jax.random.PRNGKey(7), (2, 3, 4)))  # the stored re-walks' key
    np.testing.assert_allclose(rewalks.noise_offsets(study.NOISE_DEG, 2, 3, 4), np.deg2rad(0.5) * unit, rtol=1e-6)
    np.testing.assert_allclose(rewalks.noise_offsets(1.0, 2, 3, 4), 2 * rewalks.noise_offsets(0.5, 2, 3, 4), rtol=1e-6)
