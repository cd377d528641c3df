"""The researcher's workflow through the command line: list, run, re-run from config.toml, resume,
sweep, report, render, and one-line errors (tiny rong2009 runs: 0.1 s walks)."""

import csv
import json
import numpy as np
import pytest

from mjxgait import cli, runs, results
from mjxgait.study import comparison as studies

TINY = ["--set", "duration=0.1", "--set", "swarm_size=3", "--iterations", "2", "--no-video", "--quiet"]

@pytest.fixture(scope="module")
def first_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("runs") / "first"
    assert cli.main(["run", "rong2009", "--seeds", "2", "--key", "5", "--out", str(out), *TINY]) == 0
    return out

def test_list_names_experiments_keys_robots_and_optimizers(capsys):
    assert cli.main(["list"]) == 0
    text = capsys.readouterr().out
    assert "rong2009:" in text and "schedule='eq7'" in text and "aibo_ers7" in text and "PSO" in text

def test_run_help_lists_the_experiments_and_their_keys(capsys):
    with pytest.raises(SystemExit):
        cli.main(["run", "--help"])
    text = capsys.readouterr().out
    assert "rong2009: APSO" in text and "swarm_size" in text and "--checkpoint-every" in text

@pytest.mark.slow
def test_run_writes_a_complete_folder(first_run):
    assert results.is_complete(first_run) and not (first_run / "checkpoint.npz").exists()
    cfg = results.read_config(first_run)
    assert (cfg["seeds"], cfg["key"], cfg["iterations"], cfg["config"]["swarm_size"]) == (2, 5, 2, 3)
    assert np.asarray(results.load_history(first_run)["evaluations"])[:, -1].tolist() == [6, 6]
    # every seed's best, with units, not only the best seed's
    rows = list(csv.DictReader((first_run / "bests.csv").open()))
    summary = json.loads((first_run / "summary.json").read_text())
    assert [float(r["fitness"]) for r in rows] == pytest.approx(summary["best_fitness_per_seed"])
    assert "fore_height [mm]" in rows[0] and "step_length [x 8 ms]" in rows[0]
    best = json.loads((first_run / "best.json").read_text())
    assert float(rows[best["seed"]]["fore_height [mm]"]) == pytest.approx(best["params"]["fore_height"])


@pytest.mark.slow
def test_rerun_from_config_toml_gives_the_same_numbers(first_run, tmp_path):
    again = tmp_path / "again"
    assert cli.main(["run", "--from", str(first_run / "config.toml"), "--out", str(again), "--quiet",
                     "--no-video"]) == 0
    a = json.loads((first_run / "summary.json").read_text())["best_fitness_per_seed"]
    b = json.loads((again / "summary.json").read_text())["best_fitness_per_seed"]
    assert a == b

@pytest.mark.slow
def test_resume_finishes_an_interrupted_run(first_run, tmp_path, monkeypatch):
    out = tmp_path / "interrupted"
    real_write = results.write
    def killed(*a, **k):
        raise KeyboardInterrupt  # interrupted after the last checkpoint, before any result file

    monkeypatch.setattr(results, "write", killed)
    assert cli.main(["run", "rong2009", "--seeds", "2", "--key", "5", "--out", str(out), "--checkpoint-every", "1",
                     *TINY]) == 130
    assert (out / "checkpoint.npz").exists() and not results.is_complete(out)
    assert cli.main(["run", "rong2009", "--out", str(out), *TINY]) == 2  # refuses to overwrite it
    monkeypatch.setattr(results, "write", real_write)
    assert cli.main(["run", "--resume", str(out), "--quiet", "--no-video"]) == 0
    assert results.is_complete(out)
    a = json.loads((first_run / "summary.json").read_text())["best_fitness_per_seed"]
    assert json.loads((out / "summary.json").read_text())["best_fitness_per_seed"] == a

@pytest.mark.slow
def test_sweep_runs_each_cell_once_and_tabulates(tmp_path, capsys):
    spec = tmp_path / "grid.toml"
    spec.write_text(f'experiment = "rong2009"\nseeds = 6\nout = "{tmp_path / "sweep"}"\n'
                    '[set]\nduration = 0.1\nswarm_size = 3\niterations = 2\n[grid]\nschedule = ["eq7", "eq8"]\n')
    assert cli.main(["sweep", str(spec), "--quiet"]) == 0
    assert cli.main(["sweep", str(spec), "--quiet"]) == 0  # again: every cell is complete, nothing re-runs
    assert capsys.readouterr().out.count("complete: skipped") == 2
    rows = studies.load(tmp_path / "sweep" / "schedule=eq8")
    assert len(rows) == 6 and set(rows["config.schedule"]) == {"eq8"}
    table = (tmp_path / "sweep" / "sweep.csv").read_text().splitlines()
    assert len(table) == 3 and "config.schedule" in table[0] and "ci_low" in table[0]

@pytest.mark.slow
def test_report_redraws_from_the_folder(first_run):
    text = runs.report(first_run)
    assert "| step_length |" in text and "x 8 ms" in text and (first_run / "report.md").exists()

@pytest.mark.parametrize("argv,needle", [
    (["run"], "name an experiment"),
    (["run", "rong2009", "--from", "x.toml"], "not both"),
    (["run", "--from", "missing.toml"], "no config file"),
    (["report", "nowhere"], "no finished run"),
    (["sweep", "missing.toml"], "no sweep file"),
])
def test_bad_commands_are_one_line_and_exit_2(argv, needle, capsys):
    assert cli.main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and needle in err[0]

@pytest.mark.slow
def test_compare_writes_the_table_and_the_plot(tmp_path):
    out = tmp_path / "cmp"
    assert cli.main(["compare", "--problems", "sphere3", "--budget", "60", "--seeds", "6", "--quiet",
                     "--methods", "SPSO-2006 (full),CMA-ES (evosax)", "--out", str(out)]) == 0
    lines = (out / "comparison.csv").read_text().splitlines()
    assert len(lines) == 3 and lines[0].startswith("problem,method,evaluations,n,invalid,median")
    assert (out / "comparison.png").stat().st_size > 1000 and "| sphere3 | CMA-ES (evosax) |" in (out / "comparison.md").read_text()
    seeds = list(csv.DictReader((out / "seeds.csv").open()))
    assert len(seeds) == 12 and {int(r["evaluations"]) for r in seeds} <= set(range(61))
    assert "p_wilcoxon" in lines[0] and json.loads((out / "compare.json").read_text())["reference"] == "CMA-ES (evosax)"
    assert cli.main(["compare", "--problems", "nothing7", "--out", str(out)]) == 2

@pytest.mark.parametrize("name", __import__("mjxgait").experiments.available())
def test_every_experiment_refuses_a_bad_key_and_a_bad_value_in_one_line(name, capsys, tmp_path):
    assert cli.main(["run", name, "--set", "no_such_key=1", "--out", str(tmp_path / "x")]) == 2
    assert cli.main(["run", name, "--iterations", "0", "--out", str(tmp_path / "y")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 2 and "no_such_key" in err[0] and "iterations" in err[1]
    assert not (tmp_path / "x").exists() and not (tmp_path / "y").exists()  # nothing written

SWEEPS = {
    "seeds0": 'experiment = "rong2009"\nseeds = 0\n',
    "seeds_text": 'experiment = "rong2009"\nseeds = "abc"\n',
    "set_list": 'experiment = "rong2009"\nset = [1, 2]\n',
    "negative_checkpoint": 'experiment = "rong2009"\ncheckpoint_every = -5\n',
    "repeated_value": 'experiment = "rong2009"\n[grid]\nschedule = ["eq7", "eq7"]\n',
    "same_run_twice": 'experiment = "rong2009"\n[grid]\nswarm_size = [3, "3"]\n',
    "huge_grid": 'experiment = "rong2009"\n[grid]\nswarm_size = ' + str(list(range(2, 200))) + "\niterations = "
                 + str(list(range(1, 100))) + "\n",
}
FAULTS = {
    "key_too_large": lambda d: ["run", "rong2009", "--key", str(2**70), "--out", str(d / "o")],
    "out_not_creatable": lambda d: ["run", "rong2009", "--out", "/proc/no/such/folder"],
    "shorter_than_a_control_period": lambda d: ["run", "rong2009", "--set", "duration=0.001", "--out", str(d / "o")],
    "infinite_duration": lambda d: ["run", "rong2009", "--set", "duration=inf", "--out", str(d / "o")],
    "resume_with_options": lambda d: ["run", "--resume", str(d / "o"), "--iterations", "3"],
    **{f"sweep_{k}": (lambda k: lambda d: ["sweep", str(d / f"{k}.toml")])(k) for k in SWEEPS},
}

@pytest.mark.parametrize("fault", sorted(FAULTS))
def test_every_refused_input_is_one_line_exit_2_and_writes_nothing(fault, tmp_path, capsys):
    for name, text in SWEEPS.items():  # top-level keys first: the out folder, then the sweep's own text
        (tmp_path / f"{name}.toml").write_text(f'out = "{tmp_path / "sweep"}"\n' + text)
    capsys.readouterr()
    assert cli.main(FAULTS[fault](tmp_path)) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("mjxgait: error:"), err
    assert not (tmp_path / "o").exists() and not (tmp_path / "sweep").exists()

def test_a_result_folder_is_locked_while_a_run_owns_it(tmp_path):
    with runs.FolderLock(tmp_path):
        with pytest.raises(cli.ConfigError, match="in use by another run"):
            with runs.FolderLock(tmp_path):
                pass
    with runs.FolderLock(tmp_path):  # released: the folder can be taken again
        pass
    assert not (tmp_path / ".lock").exists()


# --- a benchmark experiment: sweeps and compares without physics (cheap compiles) ------------------
import dataclasses as _dc  # noqa: E402

from mjxgait import experiments as _experiments  # noqa: E402
from mjxgait import registry as _registry  # noqa: E402
from mjxgait.config import BaseConfig, param  # noqa: E402


@_dc.dataclass(frozen=True)
class BenchConfig(BaseConfig):
    iterations: int = 6
    robot: str = "aibo_ers7"  # unused: a table problem
    dim: int = param(3, ge=1)
    swarm_size: int = param(6, ge=2)
    c1: float = param(1.5, ge=0.0)
    inertia: float = param(0.7, ge=0.0)
    shift: float = param(0.0)  # moves the optimum: another problem in the same box


def _bench(config):
    mg = __import__("mjxgait")
    base = mg.benchmarks.rastrigin(config.dim)
    problem = mg.Problem(base.space, lambda k, x: base.evaluate(k, x - config.shift), name="shifted rastrigin")
    opt = __import__("mjxgait").optim.PSO(swarm_size=config.swarm_size, inertia=config.inertia, c1=config.c1, c2=1.5)
    return _experiments.Experiment("test-bench-pso", config, problem, opt, config.iterations,
                                   fitness_label="negated rastrigin")


@pytest.fixture
def bench_experiment():
    entry = _experiments.Entry("test-bench-pso", BenchConfig, _bench, "PSO on rastrigin (a test)")
    _experiments.register(entry)
    yield entry.name
    _registry._REGISTRY.pop(entry.name, None)


@pytest.mark.slow
def test_sweep_fuses_cells_that_differ_only_in_optimizer_params(bench_experiment, tmp_path, capsys):
    head = f'experiment = "{bench_experiment}"\nseeds = 4\nkey = 3\ncheckpoint_every = 0\n'
    (tmp_path / "fused.toml").write_text(f'out = "{tmp_path / "fused"}"\n' + head +
                                         '[grid]\nc1 = [1.0, 2.0]\ninertia = [0.4, 0.7]\nswarm_size = [4, 6]\n')
    assert cli.main(["sweep", str(tmp_path / "fused.toml"), "--quiet"]) == 0
    out = capsys.readouterr().out
    # c1 and inertia are optimizer params: two groups of four (swarm_size is the static structure)
    fused = [line for line in out.splitlines() if "] fused: " in line]
    assert len(fused) == 2 and all(line.count("c1=") == 4 for line in fused), out
    assert "swarm_size=6" not in fused[0] and "swarm_size=4" not in fused[1]
    # cells of both groups run one by one: identical results
    (tmp_path / "alone.toml").write_text(f'out = "{tmp_path / "alone"}"\n' + head +
                                         '[grid]\nc1 = [1.0, 2.0]\ninertia = [0.4]\nswarm_size = [4, 6]\n')
    runs.sweep(tmp_path / "alone.toml", progress=False, fuse=False)
    cells = sorted(p.name for p in (tmp_path / "alone").iterdir() if p.is_dir())
    assert len(cells) == 4
    for name in cells:
        a, b = tmp_path / "fused" / name, tmp_path / "alone" / name
        sa, sb = (json.loads((f / "summary.json").read_text()) for f in (a, b))
        assert sa["best_fitness_per_seed"] == sb["best_fitness_per_seed"], name
        ha, hb = results.load_history(a), results.load_history(b)
        for k in hb:
            np.testing.assert_array_equal(ha[k], hb[k], err_msg=f"{name}: {k}")
        assert (a / "bests.csv").read_text() == (b / "bests.csv").read_text()
        assert results.read_config(a)["config"] == results.read_config(b)["config"]
    assert len((tmp_path / "fused" / "sweep.csv").read_text().splitlines()) == 9
    assert not list((tmp_path / "fused").glob(".fused-*"))  # the group checkpoint is removed


def test_sweep_does_not_fuse_cells_whose_problems_differ(bench_experiment, tmp_path):
    # shift changes the problem, not the box or the optimizer: only the problem's jaxpr tells
    (tmp_path / "s.toml").write_text(f'out = "{tmp_path / "s"}"\nexperiment = "{bench_experiment}"\n'
                                     '[grid]\nc1 = [1.0, 2.0]\nshift = [0.0, 1.0]\n')
    groups = runs.fusable_groups(runs.plan_sweep(tmp_path / "s.toml"), log=lambda s: None)  # traced, not run
    assert sorted(sorted(c["c1"] for c in g) + [g[0]["shift"]] for g in groups) == [[1.0, 2.0, 0.0], [1.0, 2.0, 1.0]]


def test_methods_with_commas_are_selectable(tmp_path, capsys):
    assert cli.split_names(r"PSO (gbest\, w=0.7\, c=1.5),SA (16 chains)") == ["PSO (gbest, w=0.7, c=1.5)",
                                                                             "SA (16 chains)"]
    assert cli.main(["compare", "--problems", "sphere2", "--methods", "PSO (gbest, w=0.7, c=1.5)",
                     "--out", str(tmp_path / "x")]) == 2
    assert "write it \\, in --methods" in capsys.readouterr().err
    assert cli.main(["compare", "--problems", "sphere2", "--method", "SA (16 chains)", "--reference", "nothing",
                     "--out", str(tmp_path / "y")]) == 2
    assert "--reference 'nothing'" in capsys.readouterr().err
