"""The rong2009 study (mjxgait/papers/rong2009/study.py) on the study layer: the arms, the budgets, each
claim's verdict on hand-made runs, the stored study folder, and the committed notebook showing what the
study computes from it. Fast (no simulation) except the ones marked slow."""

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
STORED = ROOT / "notebooks" / "rong2009"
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
    return study.Runs(path=pathlib.Path("hand-made"), arms=ARMS, history=history, best_f=best_f, best_x=best_x,
                      names=("a", "b")[:len(lower)], lower=lower, upper=upper, seeds=seeds, iterations=iterations,
                      duration=5.0, device="cpu", backend="native", wall_s=1.0)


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


# --- the budgets and the arms ---------------------------------------------------------------------
def test_budget_presets_and_the_three_fused_arms():
    assert study.STUDY.budget() == study.STUDY.budget("paper") == study.Budget(100, 60, 5.0)
    assert study.STUDY.budget("smoke") == study.Budget(seeds=2, iterations=3, duration=0.5)
    with pytest.raises(mg.ConfigError, match="choose one of paper, smoke"):
        study.STUDY.budget("huge")
    with pytest.raises(mg.ConfigError, match="seeds must be >= 1"):
        mg.study.presets(study.Budget, bad={"seeds": 0})
    arms = study.arms(study.STUDY.budget("paper"))
    assert [a.name for a in arms] == list(ARMS) and len(mg.study.arms.fuse(arms)) == 1  # one compiled sweep
    assert {a.seeds for a in arms} == {100} and {a.key for a in arms} == {study.KEY}
    np.testing.assert_allclose(arms[0].params["inertia_w"], [1.0, 0.1, 0.0, 0.0], atol=1e-7)


# --- the claims ---------------------------------------------------------------------------------
def _verdicts(runs):
    return {v.claim.id: v.verdict for v in study.verdicts(runs)}


def test_claim1_is_a_paired_test_of_the_final_bests():
    rng = np.random.default_rng(0)
    base = rng.normal(50.0, 2.0, 20)
    up = {"eq7": base, "eq8": base + 1.0 + rng.normal(0, 0.1, 20), "control": base}
    assert _verdicts(_runs(best_f=up))["1"] == "holds"
    down = {"eq7": base, "eq8": base - 1.0 + rng.normal(0, 0.1, 20), "control": base}
    assert _verdicts(_runs(best_f=down))["1"] == "fails"
    v = study.verdicts(_runs(best_f={"eq7": base, "eq8": base + rng.normal(0, 1.0, 20), "control": base}))[0]
    if v.verdict == "inconclusive":  # the power statement at the claimed 0.3 SD
        assert 0.0 < v.power < 1.0 and "power" in v.why


def test_claim2_is_the_share_of_the_gain_after_25_and_needs_40_iterations():
    k = np.arange(60, dtype=np.float64)
    flat = np.tile(np.minimum(k, 20.0), (20, 1))  # the best found at 20, nothing after 25
    late = np.tile(k, (20, 1))  # still climbing at the end
    v = _verdicts(_runs(best={"eq7": flat, "eq8": late, "control": late}))
    assert (v["2a"], v["2b"]) == ("holds", "fails")
    assert _verdicts(_runs(iterations=30))["2a"] == "not testable"


def test_claim3_judges_the_two_roughness_measures_apart():
    rng = np.random.default_rng(1)
    best = {a: np.tile(np.linspace(1.0, 10.0, 30), (20, 1)) for a in ARMS}
    smooth = 0.9 * best["eq7"]
    wobbly = 0.5 * best["eq8"] + rng.uniform(0.0, 0.5, (20, 30))  # further below the best, and it falls
    v = _verdicts(_runs(best=best, mean={"eq7": smooth, "eq8": wobbly, "control": smooth}, iterations=30))
    assert (v["3a"], v["3b"]) == ("holds", "holds")
    v = _verdicts(_runs(best=best, mean={"eq7": wobbly, "eq8": smooth, "control": smooth}, iterations=30))
    assert (v["3a"], v["3b"]) == ("fails", "fails")
    assert _verdicts(_runs(iterations=12))["3a"] == "not testable"


def test_roughness_is_scale_free():
    runs = _runs(seeds=5, iterations=30)
    u1 = study.roughness(runs.history["eq7"])
    scaled = {f: 7.0 * v for f, v in runs.history["eq7"].items()}
    u2 = study.roughness(scaled)
    for m in ("falls", "gap"):
        np.testing.assert_allclose(u1[m], u2[m])


def test_bounds_counts_parameters_within_one_percent_of_a_bound():
    x = {a: np.array([[0.0, 5.0], [0.5, 9.95], [1.0, 10.0], [0.5, 5.0]]) for a in ARMS}
    share, table = study.bounds(_runs(seeds=4, best_x=x))
    assert share["eq7"] == pytest.approx(4 / 8)
    assert "| a | 0 - 1 | 25 % / 25 %" in table


# --- the stored study and the notebook ------------------------------------------------------------
def test_the_stored_study_is_three_result_folders_that_report_reads(tmp_path):
    runs = study.load_runs(STORED)
    assert runs.arms == ARMS and runs.seeds == 100 and runs.iterations == 60 and "H100" in runs.device
    assert study.pairing(runs)["max"] > 0  # made on a GPU: batch position changes the rounding
    for a in ARMS:
        from mjxgait import runs as app

        text = app.report(_copy(STORED / a, tmp_path / a))
        assert f"{np.median(runs.best_f[a]):.5g}" in text


def _copy(src, dst):
    import shutil

    shutil.copytree(src, dst)
    return dst


def test_the_committed_notebook_shows_what_the_study_computes_from_the_stored_runs():
    """Every table and verdict of the committed notebook is the study's, recomputed here from the
    stored folders (the best gait's walk excepted: it simulates)."""
    nb = nbformat.read(NOTEBOOK, as_version=4)
    shown = "\n".join(o.get("text", "") + o.get("data", {}).get("text/markdown", "")
                      for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", []))
    runs = study.load_runs(STORED)
    vs = study.verdicts(runs)
    for text in (study.final_table_markdown(runs), study.inertia_text(), study.markdown(vs),
                 study.details_markdown(runs), study.bounds(runs)[1]):
        assert text in shown, text[:200]
    assert [v.verdict for v in vs] == ["inconclusive", "fails", "fails", "inconclusive", "holds"]


def test_the_notebook_is_a_thin_caller_of_the_study():
    nb = nbformat.read(NOTEBOOK, as_version=4)
    code = "\n".join(c.source for c in nb.cells if c.cell_type == "code")
    assert "def " not in code and "import numpy" not in code and "jax" not in code
    assert set(re.findall(r"MJXGAIT_\w+", code)) == {"MJXGAIT_BUDGET", "MJXGAIT_RUNS", "MJXGAIT_RUN"}
    assert len(code.splitlines()) < 60


def test_the_study_module_keeps_to_budgets_arms_claims_and_figures():
    src = (ROOT / "mjxgait" / "papers" / "rong2009" / "study.py").read_text()
    assert len(src.splitlines()) < 400
    for banned in ("scipy", "np.load", "savez", "argparse"):
        assert banned not in src, banned


@pytest.mark.slow
def test_the_smoke_study_runs_paired_and_its_best_gait_walks_again(tmp_path):
    r = study.STUDY.run("smoke", tmp_path / "s", backend="native", progress=False)
    assert r.complete and r.ran == ARMS
    runs = study.load_runs(tmp_path / "s")
    np.testing.assert_allclose([runs.history[a]["inertia"][0, 1] for a in ARMS], [0.94, 1.18, study.W_CONTROL],
                               atol=1e-6)  # each arm's w(1)
    assert study.pairing(runs)["max"] == 0.0  # same keys, same initial swarm, same scores on a CPU
    g = study.best_gait(runs, backend="native")
    assert g.f == max(float(runs.best_f[a].max()) for a in ARMS)
    assert g.speed == pytest.approx(g.f, abs=1e-3) and len(g.paws) == 4
