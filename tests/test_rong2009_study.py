"""The rong2009 study (mjxgait/papers/rong2009/study.py): the arms, the budget, the runs file, each
claim's verdict rule on hand-made runs, and the committed notebook showing what the study computes
from the stored runs. Fast (no simulation) except the one marked slow."""

import pathlib
import re

import matplotlib

matplotlib.use("Agg")

import nbformat  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

import mjxgait as mg  # noqa: E402
from mjxgait.papers.rong2009 import study  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parent.parent
STORED = ROOT / "notebooks" / "rong2009_runs.npz"
NOTEBOOK = ROOT / "notebooks" / "rong2009.ipynb"
ARMS = ("eq7", "eq8", "control")


def _runs(best=None, mean=None, best_f=None, best_x=None, *, seeds=20, iterations=60, lower=(0.0, 0.0),
          upper=(1.0, 10.0)) -> study.Runs:
    """Hand-made runs: ``best``/``mean``/``best_f``/``best_x`` as {arm: array}; what is missing is
    filled with a plain climb (the same for every arm)."""
    k = np.arange(iterations, dtype=np.float64)
    climb = np.tile(10.0 * (1.0 - np.exp(-k / 10.0)), (seeds, 1))
    best = best or {a: climb for a in ARMS}
    mean = mean or {a: 0.5 * best[a] for a in ARMS}
    best_f = best_f or {a: best[a][:, -1] for a in ARMS}
    lower, upper = np.asarray(lower), np.asarray(upper)
    best_x = best_x or {a: np.tile((lower + upper) / 2, (seeds, 1)) for a in ARMS}
    history = {a: {"best": best[a], "iteration_best": best[a], "mean": mean[a], "best_half_mean": (best[a] + mean[a]) / 2,
                   "evaluations": np.tile(10.0 * (k + 1), (seeds, 1)), "invalid": np.zeros((seeds, iterations))}
               for a in ARMS}
    return study.Runs(path=pathlib.Path("hand-made.npz"), arms=ARMS, history=history, best_f=best_f, best_x=best_x,
                      names=("a", "b")[:len(lower)], lower=lower, upper=upper, seeds=seeds, iterations=iterations,
                      duration=5.0, device="cpu", backend="native", wall_s=1.0)


def _gait(**kw) -> study.BestGait:
    base = dict(arm="eq8", seed=0, x=np.zeros(2), f=1.0, space=None, speed=1.0, fell=False, min_height_cm=10.0,
                max_tilt_deg=1.0, forward_cm=5.0, lateral_cm=0.0, heading_deg=0.0, period_s=0.1,
                paws=("rf", "lf"), contact=np.array([0.5, 0.5]), backend="native", other_backend=None,
                speed_other=None)
    return study.BestGait(**{**base, **kw})


# --- the arms -----------------------------------------------------------------------------------
def test_the_padded_knots_are_eq7_and_eq8_and_the_control_is_their_mean():
    k = np.arange(61)
    w = study.arm_inertia(k)
    np.testing.assert_allclose(w["eq7"], np.asarray(mg.papers.rong2009.inertia_eq7(k)), atol=1e-6)
    np.testing.assert_allclose(w["eq8"], np.asarray(mg.papers.rong2009.inertia_eq8(k)), atol=1e-6)
    np.testing.assert_allclose(w["control"], study.W_CONTROL)
    assert study.knots().shape == (3, 4, 2)
    m = study.mean_inertia()
    assert m == pytest.approx({"eq7": 0.3304, "eq8": 0.6608}, abs=1e-3)
    assert abs(np.mean(list(m.values())) - study.W_CONTROL) < 0.01
    assert "control w = 0.5" in study.inertia_text()


def test_figures_draw_every_arm():
    import matplotlib.pyplot as plt

    ax = study.plot_arm_inertia(60)
    assert len(ax.get_lines()) == 4 and len(ax.get_lines()[0].get_xdata()) == 60  # 3 arms + the k = 25 line
    runs = _runs(seeds=4, iterations=30)
    fig = study.plot_learning_curves(runs, seed=1)
    assert len(fig.axes) == 6
    ax = study.plot_iteration_best(runs)
    assert [line.get_color() for line in ax.get_lines()[:2]] == ["tab:green", "tab:green"]
    plt.close("all")


# --- the budget ---------------------------------------------------------------------------------
def test_budget_presets_and_when_to_run(tmp_path):
    assert study.budget() == study.budget("") == study.budget("paper") == study.Budget(100, 60, 5.0)
    assert study.budget("paper").walks == 180_000
    assert study.budget("smoke") == study.Budget(seeds=2, iterations=3, duration=0.5)
    with pytest.raises(ValueError, match="choose one of"):
        study.budget("huge")
    with pytest.raises(ValueError, match="seeds must be >= 1"):
        study.Budget(seeds=0)
    with pytest.raises(ValueError, match="duration"):
        study.Budget(duration=0.0)
    runs = tmp_path / "r.npz"
    assert study.should_run(runs, None) and study.should_run(runs, "") and study.should_run(runs, "1")
    with pytest.raises(FileNotFoundError, match="does not exist"):
        study.should_run(runs, "0")
    runs.write_bytes(b"")
    assert not study.should_run(runs, None) and not study.should_run(runs, "0") and study.should_run(runs, "1")
    with pytest.raises(ValueError, match="MJXGAIT_RUN must be 0, 1 or unset"):
        study.should_run(runs, "yes")
    smoke = study.budget("smoke")
    assert "budget: 2 seeds x 3 iterations x 0.5 s walks per arm (180 walks)" in study.budget_text(smoke, True, runs)
    assert "no sweep" in study.budget_text(smoke, False, runs)


# --- the runs file ------------------------------------------------------------------------------
def _record(p=3, s=4, k=5, d=2):
    rng = np.random.default_rng(0)
    best = np.maximum.accumulate(rng.uniform(0, 10, (p, s, k)), axis=-1)
    return dict(arms=np.array(list(ARMS[:p])), knots=study.knots(), best=best, iteration_best=best, mean=best / 2,
                best_half_mean=best * 0.75, evaluations=np.tile(10 * np.arange(1, k + 1), (p, s, 1)),
                invalid=np.zeros((p, s, k), np.int32), inertia=np.zeros((p, s, k)), best_x=rng.uniform(size=(p, s, d)),
                best_f=best[..., -1], seeds=np.int64(s), iterations=np.int64(k), duration=np.float64(0.5),
                swarm_size=np.int64(10), key=np.array([0, 7], np.uint32), device=np.array("cpu"),
                backend=np.array("native"), wall_s=np.float64(2.0), param_names=np.array(["a", "b"][:d]),
                lower=np.zeros(d), upper=np.ones(d))


def test_runs_file_round_trip_is_atomic(tmp_path):
    path = study.save_runs(tmp_path / "sub" / "runs.npz", _record())
    assert sorted(p.name for p in path.parent.iterdir()) == ["runs.npz"]  # no temporary file left
    assert path.stat().st_mode & 0o777 == 0o644
    runs = study.load_runs(path)
    assert runs.arms == ARMS and runs.names == ("a", "b") and (runs.seeds, runs.iterations) == (4, 5)
    assert runs.history["eq8"]["best"].dtype == np.float64 and runs.best_x["control"].shape == (4, 2)
    assert "600 walks of 0.5 s in 2.0 s wall" in study.sweep_text(_record(), path)
    assert study.final_table_markdown(runs).count("\n") == 4

    class Unsaveable:
        def __array__(self, *args, **kwargs):
            raise RuntimeError("cannot be written")

    with pytest.raises(RuntimeError, match="cannot be written"):
        study.save_runs(tmp_path / "sub" / "other.npz", {"x": Unsaveable()})
    assert sorted(p.name for p in path.parent.iterdir()) == ["runs.npz"]

    bad = _record()
    bad["seeds"] = np.int64(5)
    study.save_runs(tmp_path / "bad.npz", bad)
    with pytest.raises(ValueError, match="do not match"):
        study.load_runs(tmp_path / "bad.npz")


def test_pairing_measures_how_far_the_identical_initial_swarms_scored_apart():
    runs = _runs(seeds=4, iterations=30)
    assert study.pairing(runs) == {"median": 0.0, "max": 0.0, "share": 0.0}
    runs.history["eq8"]["mean"] = runs.history["eq8"]["mean"].copy()
    runs.history["eq8"]["mean"][:, 0] += [0.0, 0.0, 0.5, 2.0]
    p = study.pairing(runs)
    assert p["max"] == 2.0 and p["share"] == pytest.approx(2 / 8)


# --- claim 1 ------------------------------------------------------------------------------------
def _finals(eq8_minus_eq7: float, seeds=30, noise=0.5, seed=0):
    rng = np.random.default_rng(seed)
    f7 = 60.0 + rng.normal(0, 3, seeds)
    return {"eq7": f7, "eq8": f7 + eq8_minus_eq7 + rng.normal(0, noise, seeds), "control": f7 + 1.0}


def test_claim1_verdicts_follow_the_rule():
    c = study.claim1(_runs(best_f=_finals(+2.0), seeds=30))
    assert c.verdict == "holds" and c.stats[("eq8", "eq7")]["lo"] > 0 and c.stats[("eq8", "eq7")]["p"] < 0.05
    assert "Verdict: **holds**" in c.markdown and "| eq. 8 − eq. 7 | **+2." in c.markdown
    c = study.claim1(_runs(best_f=_finals(0.0, noise=1.0), seeds=30))
    assert c.verdict == "not reproduced" and "not clearly above 0" in c.why
    c = study.claim1(_runs(best_f=_finals(-2.0), seeds=30))
    assert c.verdict == "not reproduced" and c.why.startswith("eq. 7 ends better")
    assert set(c.stats) == {("eq8", "eq7"), ("control", "eq7"), ("control", "eq8")}


def test_paired_statistics_helpers():
    assert np.isnan(study.wilcoxon_p(np.zeros(10))) and study.fmt_p(np.nan) == "n/a"
    assert study.wilcoxon_p(np.arange(1.0, 21.0), "greater") < 1e-4
    med, lo, hi = study.bootstrap_median_ci(np.arange(101.0))
    assert med == 50.0 and lo < 50.0 < hi
    assert study.bootstrap_median_ci(np.arange(101.0)) == (med, lo, hi)  # seeded


# --- claim 2 ------------------------------------------------------------------------------------
def _plateau_at(k_stop: int, seeds=20, iterations=60, seed=0):
    """Best-so-far curves that climb linearly until ``k_stop`` (with a little seed noise) and stay."""
    rng = np.random.default_rng(seed)
    k = np.arange(iterations)
    stop = k_stop + rng.integers(-2, 3, seeds)
    return np.minimum(k[None, :], stop[:, None]).astype(np.float64) + rng.uniform(0, 0.1, (seeds, 1))


def test_plateau_finds_the_first_visit_of_the_final_best():
    p = study.plateau(np.array([[0.0] * 10 + [1.0] * 20 + [3.0] * 30, [0.0] * 60]))
    assert list(p["found"]) == [30, 0] and list(p["after"]) == [2.0, 0.0]
    assert p["share"][0] == pytest.approx(2 / 3) and np.isnan(p["share"][1]) and list(p["improving"]) == [True, False]


def test_claim2_verdicts_follow_the_rule():
    at25, at55 = _plateau_at(25), _plateau_at(55)
    c = study.claim2(_runs(best={"eq7": at25, "eq8": at25, "control": at55}))
    assert c.verdict == "holds" and c.stats["plateau"]["eq7"]["near"] and c.stats["plateau"]["eq8"]["stalls"]
    c = study.claim2(_runs(best={"eq7": at25, "eq8": at25, "control": _plateau_at(25, seed=1)}))
    assert c.verdict == "not reproduced" and "so does the constant-w control" in c.why
    c = study.claim2(_runs(best={"eq7": at25, "eq8": at55, "control": at55}))
    assert c.verdict == "partly" and c.why == "only eq. 7 peaks near 25 and stalls after it"
    c = study.claim2(_runs(best={"eq7": at55, "eq8": at55, "control": at55}))
    assert c.verdict == "not reproduced" and "keep improving" in c.why
    c = study.claim2(_runs(iterations=30))
    assert c.verdict == "not testable" and not c.testable and c.stats == {} and "at least 40" in c.markdown


# --- claim 3 ------------------------------------------------------------------------------------
def test_roughness_is_scale_free():
    h = {"mean": np.array([[0.0, 1.0, 0.5, 2.0, 3.0]]), "best": np.full((1, 5), 4.0)}
    r = study.roughness(h, 0, 5)
    assert r["falls"][0] == 0.25 and r["gap"][0] == pytest.approx(np.mean([1, 0.75, 0.875, 0.5, 0.25]))
    assert r["tv"][0] == pytest.approx(4.0 / 3.0)
    r10 = study.roughness({k: 10 * v for k, v in h.items()}, 0, 5)
    assert all(np.allclose(r[k], r10[k]) for k in r)


def test_claim3_verdicts_follow_the_rule():
    rng = np.random.default_rng(0)
    seeds, k = 20, 60
    best = np.tile(np.linspace(10, 60, k), (seeds, 1))
    smooth = best - 10.0                                            # climbs every move, 10 below the best
    rough = best - 20.0 + rng.normal(0, 3, (seeds, k))              # falls half the time, further below
    c = study.claim3(_runs(best={a: best for a in ARMS}, mean={"eq7": smooth, "eq8": rough, "control": smooth}))
    assert c.verdict == "holds" and c.stats["window"] == (10, 30)
    assert c.stats["tests"][("falls", "eq8")][1] < 0.05 and "Verdict: **holds**" in c.markdown
    lagging = best - 20.0                                           # further below, but never falls
    c = study.claim3(_runs(best={a: best for a in ARMS}, mean={"eq7": smooth, "eq8": lagging, "control": smooth}))
    assert c.verdict == "partly" and "by the gap to the best but not by the share of falls" in c.why
    c = study.claim3(_runs(best={a: best for a in ARMS}, mean={a: smooth for a in ARMS}))
    assert c.verdict == "not reproduced"
    c = study.claim3(_runs(iterations=12))
    assert c.verdict == "not testable" and "at least 13" in c.why


# --- bounds and the summary ---------------------------------------------------------------------
def test_bounds_counts_parameters_within_one_percent_of_a_bound():
    x = np.array([[0.0, 5.0], [0.5, 9.95], [1.0, 0.2], [0.5, 5.0]])  # lower; upper; upper and not (0.2 > 0.1); none
    b = study.bounds(_runs(best_x={a: x for a in ARMS}, seeds=4, iterations=30))
    assert list(b.on_lower["eq7"][:, 0]) == [True, False, False, False]
    assert list(b.on_upper["eq7"][:, 1]) == [False, True, False, False]
    assert b.share["eq7"] == pytest.approx(3 / 8)
    assert "| a | 0 - 1 | 25 % / 25 % |" in b.markdown and "75 % of runs have ≥ 1" in b.markdown


def test_summary_with_untestable_claims():
    runs = _runs(seeds=6, iterations=3)
    c1, c2, c3 = study.claim1(runs), study.claim2(runs), study.claim3(runs)
    text = study.summary_markdown(runs, c1, c2, c3, study.bounds(runs), _gait())
    assert text.startswith("### Summary") and "eq. 8 ends better than eq. 7: not reproduced" in text
    assert "when w reaches 0: not testable" in text and "less smooth after iteration 10: not testable" in text
    assert "paw contact fractions rf 0.50, lf 0.50." in text
    line, md = study.best_gait_text(runs, _gait())
    assert "backend of the re-run" not in line and "| contact fraction | 0.50 | 0.50 |" in md
    line, _ = study.best_gait_text(runs, _gait(other_backend="mjx", speed_other=0.9))
    assert "the same gait on the mjx backend: 0.90 cm/s" in line


# --- the stored runs and the committed notebook ---------------------------------------------------
def test_the_committed_notebook_shows_what_the_study_computes_from_the_stored_runs(monkeypatch):
    """Every table and verdict of the committed notebook is the study's, recomputed here from the
    stored runs (the best gait's walk excepted: it simulates)."""
    nb = nbformat.read(NOTEBOOK, as_version=4)
    shown = "\n".join(o.get("text", "") + o.get("data", {}).get("text/markdown", "")
                      for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", []))
    monkeypatch.chdir(STORED.parent)  # the notebook runs there and names the runs file as found there
    runs = study.load_runs("rong2009_runs.npz")
    c1, c2, c3 = study.claim1(runs), study.claim2(runs), study.claim3(runs)
    for text in (study.runs_text(runs), study.final_table_markdown(runs), study.inertia_text(), c1.markdown,
                 c2.markdown, c3.markdown, study.bounds(runs).markdown):
        assert text in shown, text[:200]
    assert (c1.verdict, c2.verdict, c3.verdict) == ("not reproduced", "not reproduced", "partly")


def test_the_notebook_is_a_thin_caller_of_the_study():
    nb = nbformat.read(NOTEBOOK, as_version=4)
    code = "\n".join(c.source for c in nb.cells if c.cell_type == "code")
    assert "def " not in code and "import numpy" not in code and "jax" not in code
    assert set(re.findall(r"MJXGAIT_\w+", code)) == {"MJXGAIT_BUDGET", "MJXGAIT_RUNS", "MJXGAIT_RUN"}
    assert len(code.splitlines()) < 60


@pytest.mark.slow
def test_a_tiny_sweep_is_paired_and_its_best_gait_walks_again(tmp_path):
    record = study.run_arms(study.Budget(seeds=2, iterations=2, duration=0.2), backend="native")
    assert [str(a) for a in record["arms"]] == list(ARMS) and record["best"].shape == (3, 2, 2)
    np.testing.assert_allclose(record["inertia"][:, 0, 1], [0.94, 1.18, study.W_CONTROL], atol=1e-6)  # each arm's w(1)
    runs = study.load_runs(study.save_runs(tmp_path / "runs.npz", record))
    assert study.pairing(runs)["max"] == 0.0  # same keys, same initial swarm, same scores on a CPU
    g = study.best_gait(runs, other_backend=False, backend="native")
    assert g.f == max(float(runs.best_f[a].max()) for a in ARMS)
    assert g.speed == pytest.approx(g.f, abs=1e-3) and len(g.paws) == 4
