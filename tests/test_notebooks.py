"""The committed notebooks are executed results: every code cell ran, none raised; and the rong2009
notebook runs top to bottom at a tiny budget (slow: starts a Jupyter kernel)."""

import os
import pathlib

import nbformat
import pytest

pytestmark = pytest.mark.slow  # the whole file is `make test-all` only


ROOT = pathlib.Path(__file__).resolve().parent.parent
NOTEBOOKS = sorted((ROOT / "notebooks").glob("*.ipynb"))
RONG2009 = ROOT / "notebooks" / "rong2009.ipynb"


def _execute_copy(path, folder, monkeypatch, env: dict, timeout: int = 600):
    """Execute a copy of the notebook ``path`` in ``folder`` (the committed one is not touched) with
    the budget ``env``; the kernel inherits this environment and this checkout's mjxgait. Returns
    the executed notebook (raises CellExecutionError naming a failing cell)."""
    nbclient = pytest.importorskip("nbclient")
    pytest.importorskip("ipykernel")
    from jupyter_client.kernelspec import KernelSpecManager, NoSuchKernel

    try:
        KernelSpecManager().get_kernel_spec("python3")
    except NoSuchKernel:
        pytest.skip("no python3 Jupyter kernel installed")
    folder.mkdir(parents=True, exist_ok=True)
    nb = nbformat.read(path, as_version=4)
    nbformat.write(nb, folder / path.name)
    base = {"MPLBACKEND": "Agg",
            "JAX_COMPILATION_CACHE_DIR": os.environ.get("JAX_COMPILATION_CACHE_DIR", str(ROOT / ".jax_cache")),
            "PYTHONPATH": os.pathsep.join([str(ROOT), *filter(None, [os.environ.get("PYTHONPATH")])])}
    for k, v in {**base, **env}.items():
        monkeypatch.setenv(k, v)
    nbclient.NotebookClient(nb, timeout=timeout, kernel_name="python3",
                            resources={"metadata": {"path": str(folder)}}).execute()
    return nb


def _mtime(path):
    """The file's modification time (ns), or None if it does not exist: a notebook test checks
    that the committed runs file is left as it was."""
    return path.stat().st_mtime_ns if path.exists() else None


def _markdown(nb) -> str:
    """Every Markdown output of the executed notebook, joined."""
    return "".join(o.get("data", {}).get("text/markdown", "") for c in nb.cells for o in c.get("outputs", []))


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_notebook_was_executed_without_errors(path):
    nb = nbformat.read(path, as_version=4)
    nbformat.validate(nb)
    code = [c for c in nb.cells if c.cell_type == "code"]
    assert code and all(c.get("execution_count") for c in code), "a code cell was never run"
    errors = [o for c in code for o in c.get("outputs", []) if o.get("output_type") == "error"]
    assert not errors, errors[0].get("ename")
    assert any("image/png" in o.get("data", {}) for c in code for o in c.get("outputs", []))


@pytest.mark.slow
def test_rong2009_notebook_executes_at_a_tiny_budget(tmp_path, monkeypatch):
    stored = ROOT / "notebooks" / "rong2009" / "study.toml"
    before = _mtime(stored)
    runs = tmp_path / "runs"
    work = tmp_path / "notebooks"  # a temporary copy: the committed notebook is not touched
    nb = _execute_copy(RONG2009, work, monkeypatch, {"MJXGAIT_BUDGET": "smoke", "MJXGAIT_RUN": "1",
                                                     "MJXGAIT_RUNS": str(runs)})
    from mjxgait.papers.rong2009 import study

    r = study.load_runs(runs)  # the smoke budget: 2 seeds x 3 iterations x 0.5 s walks, a result folder per arm
    assert r.arms == ("eq7", "eq8", "control") and r.seeds == 2 and r.iterations == 3 and r.duration == 0.5
    assert r.best_x["eq7"].shape == (2, 17)
    assert _mtime(stored) == before, "the notebook overwrote notebooks/rong2009"
    assert not list(work.iterdir()) or {p.name for p in work.iterdir()} == {"rong2009.ipynb"}, "stray files"
    text = _markdown(nb)
    assert "| 1 | eq. 8 ends with a better gait than eq. 7 |" in text
    assert text.count("**not testable**") == 4  # 3 iterations: claims 2 and 3 say so instead of a verdict


@pytest.mark.slow
def test_quickstart_notebook_executes_at_a_tiny_budget(tmp_path, monkeypatch):
    path = ROOT / "notebooks" / "quickstart.ipynb"
    nb = _execute_copy(path, tmp_path, monkeypatch, {"MJXGAIT_SEEDS": "2", "MJXGAIT_ITERATIONS": "2", "MJXGAIT_DURATION": "0.3"})
    text = "".join(o.get("text", "") + o.get("data", {}).get("text/markdown", "")
                   for c in nb.cells for o in c.get("outputs", []))
    assert "best speed per seed" in text and "| sine_trot | CMA-ES |" in text
    assert not list(tmp_path.glob("*.gif"))  # the rendered video is shown, not left behind


LIMA = ROOT / "notebooks" / "lima.ipynb"


@pytest.mark.slow
def test_lima_notebook_executes_at_a_tiny_budget(tmp_path, monkeypatch):
    """The lima notebook at the smoke budget: `mjxgait study lima --budget smoke` (both arms, the after stage's
    re-walks) into a fresh study folder, then every table, figure and verdict from it."""
    stored = ROOT / "notebooks" / "lima" / "study.toml"
    before = _mtime(stored)
    runs = tmp_path / "study"
    work = tmp_path / "notebooks"
    nb = _execute_copy(LIMA, work, monkeypatch, {"MJXGAIT_BUDGET": "smoke", "MJXGAIT_RUN": "1", "MJXGAIT_RUNS": str(runs)})

    from mjxgait.papers.lima import records

    z, paper = records.load_runs(runs), records.load_runs(ROOT / "notebooks" / "lima")
    # the committed study folder's record, less the rigid-joint control (its robot's twin alone), plus the walks
    # at half the timestep (a converged-world run's)
    assert set(z) == {k for k in paper if not k.startswith("rigid_")} | {"fine_f", "fine_fallen"}
    assert [str(a) for a in z["arms"]] == ["ssa", "sa"]
    assert z["ssa_best"].shape == z["sa_best"].shape == (2, 3)  # the smoke budget: 2 seeds x 3 iterations x 4 chains
    assert z["ssa_best_x"].shape == (2, 100) and z["ssa_solutions_x"].shape[0] == 2
    assert int(z["iterations"]) == 3 and float(z["duration"]) == 0.5
    assert (z["ssa_best_f"] >= float(z["f_x0"]) - 1e-7).all()  # x0 is evaluated first: never worse
    after = _mtime(stored)
    assert after == before, "the notebook overwrote notebooks/lima/"
    assert not list(work.glob("*.npz")) and not list(tmp_path.glob("*.tmp")), "stray runs files"
    text = _markdown(nb)
    assert "### Summary" in text and "Claim 1" in text and "Claim 2" in text
    assert "inconclusive at n = 2" in text and "partly" not in text  # 2 seeds: no test can decide (judge)


@pytest.mark.slow
def test_niehaus2007_notebook_executes_at_a_tiny_budget(tmp_path, monkeypatch):
    """The niehaus2007 notebook at the smoke budget: `mjxgait study niehaus2007 --budget smoke` (the 2 x 2 study,
    two directions, the after stage) into a fresh study folder, then every table, figure and verdict from it."""
    path = ROOT / "notebooks" / "niehaus2007.ipynb"
    stored = ROOT / "notebooks" / "niehaus2007" / "study.toml"
    before = _mtime(stored)
    runs = tmp_path / "study"
    work = tmp_path / "notebooks"
    nb = _execute_copy(path, work, monkeypatch, {"MJXGAIT_BUDGET": "smoke", "MJXGAIT_RUN": "1", "MJXGAIT_RUNS": str(runs)})

    from mjxgait import results
    from mjxgait.papers.niehaus2007 import analysis, study

    assert sorted(p.name for p in runs.iterdir() if p.is_dir()) == sorted(a.name for a in study.STUDY.arms_of("smoke"))
    assert all(results.is_complete(runs / a.name) for a in study.STUDY.arms_of("smoke"))
    r = analysis.load_runs(runs)
    assert r["dir0_best"].shape == (1, 2) and r["dir0_all_x"].shape == (1, 2, 12, 22) and r["eval_rerun_0"].shape == (2,)
    assert float(r["duration"]) == 1.0 and r["dir0_robust_x"].shape == (1, 22)
    assert [v.claim.id for v in analysis.claim1_verdicts(runs)] == ["1a (krandom-12)", "1a (full-20)", "1a (krandom-20)", "1b"]
    after = _mtime(stored)
    assert after == before, "the notebook overwrote notebooks/niehaus2007"
    assert not list(work.glob("*.npz")) and not list(tmp_path.glob("*.tmp")), "stray runs files"
    text = _markdown(nb)
    assert "### Summary" in text and "| 1b |" in text and "| 3 (0°) |" in text and "| 7a |" in text
    assert "partly" not in text.split("### Summary")[1]  # the layer's verdict words only


KAWAI = ROOT / "notebooks" / "kawai.ipynb"


@pytest.mark.slow
def test_kawai_notebook_executes_at_a_tiny_budget(tmp_path, monkeypatch):
    """The kawai notebook top to bottom: one-trial landscape, three Fig. 6 bars, no live runs (~50 s),
    into a study folder of its own (the stored notebooks/kawai/ untouched)."""
    from mjxgait.papers.kawai import landscapes

    stored = ROOT / "notebooks" / "kawai"
    before = {f: _mtime(f) for f in stored.rglob("*") if f.is_file()}
    runs = tmp_path / "kawai"
    work = tmp_path / "notebooks"
    nb = _execute_copy(KAWAI, work, monkeypatch, {"MJXGAIT_BUDGET": "smoke", "MJXGAIT_RUNS": str(runs)})

    z = landscapes.load_runs(runs)
    assert sorted(p.name for p in runs.iterdir() if p.is_dir()) == ["bars", "landscapes"]  # smoke: two steps
    assert z["landscape"].shape == (512,) and int(z["trials"]) == 1
    assert z["fig6/HC/evaluations"].shape == (8,) and z["fig6/PSO N=8/best_f"].shape == (4,)
    assert z["fig6/FR-HC knee/best_x"].shape == (8, 3)
    assert float(z["landscape"].max()) > 30.0  # tens of centimetres
    assert int(z["landscape_invalid"]) == 0 and "sensitivity/as built" not in z  # smoke: no sensitivity study
    after = {f: _mtime(f) for f in stored.rglob("*") if f.is_file()}
    assert after == before, "the notebook wrote into notebooks/kawai/"
    text = _markdown(nb)
    assert "### Summary" in text and "Freeze and release needs fewer trials" in text


HORNBY2005 = ROOT / "notebooks" / "hornby2005.ipynb"


@pytest.mark.slow
def test_hornby2005_notebook_executes_at_a_tiny_budget(tmp_path, monkeypatch):
    """Runs the "smoke" study (every step at a tiny budget, native backend) into a fresh study folder, then
    every analysis cell; the stored folder notebooks/hornby2005/ is not touched; the full path is what the
    committed notebook executed (MJXGAIT_RUN=0 over the stored folder)."""
    from mjxgait.papers.hornby2005 import records

    stored = ROOT / "notebooks" / "hornby2005"
    before = {f: _mtime(f) for f in stored.rglob("*") if f.is_file()}
    runs = tmp_path / "hornby2005-smoke"
    work = tmp_path / "notebooks"
    nb = _execute_copy(HORNBY2005, work, monkeypatch, {"MJXGAIT_BUDGET": "smoke", "MJXGAIT_RUNS": str(runs),
                                                       "MJXGAIT_RUN": "1"}, timeout=900)
    z, old = records.load_runs(runs), records.load_runs(stored)
    assert z["ers110-seeded/best"].shape == (2, 2) and float(z["ers110-seeded/duration"]) == 0.3
    assert z["openr-pace/best"].shape[0] == 2 and old["openr-pace/best"].shape[0] == 20
    assert z["table6/speed"].shape == (5,) + old["table6/speed"].shape[1:]
    assert {f: _mtime(f) for f in stored.rglob("*") if f.is_file()} == before, "the notebook wrote into notebooks/hornby2005/"
    text = _markdown(nb)
    assert "### Summary" in text and "pace faster than trot" in text
