"""Beyond one machine (mjxgait.cluster): a sweep as Ray tasks on a local Ray instance gives the
numbers of ``mjxgait sweep``, skips finished cells and names a failed one; the seed axis split over
two ``jax.distributed`` CPU processes gathers to a one-process ``run_seeds`` (tiny runs, CPU)."""

import json
import os
import pathlib
import socket
import subprocess
import sys
import textwrap

import jax
import numpy as np
import pytest

import mjxgait as mg
from mjxgait import cli, runs, cluster, results

pytestmark = pytest.mark.slow  # the whole file is `make test-all` only


GRID = '[set]\nduration = 0.1\nswarm_size = 3\niterations = 2\nbackend = "native"\n[grid]\nschedule = ["eq7", "eq8"]\n'


def _spec(tmp_path, out: str):
    path = tmp_path / f"{out}.toml"
    path.write_text(f'experiment = "rong2009"\nseeds = 2\nkey = 3\nout = "{tmp_path / out}"\n' + GRID)
    return path


def _best(folder):
    return json.loads((folder / "summary.json").read_text())["best_fitness_per_seed"]


@pytest.fixture(scope="module")
def ray():
    ray = pytest.importorskip("ray")
    ray.init(num_cpus=2, include_dashboard=False)
    yield ray
    ray.shutdown()


def test_a_ray_sweep_equals_the_plain_sweep_and_skips_finished_cells(ray, tmp_path, capsys):
    runs.sweep(_spec(tmp_path, "plain"), progress=False)
    root = cluster.ray_sweep(_spec(tmp_path, "ray"))
    cells = ("schedule=eq7", "schedule=eq8")
    assert all(results.is_complete(root / c) for c in cells)
    for c in cells:  # the same key: the same numbers as the cells run one after another here
        assert _best(root / c) == _best(tmp_path / "plain" / c)
    table, plain = ([line.split(",", 1)[1] for line in (r / "sweep.csv").read_text().splitlines()]
                    for r in (root, tmp_path / "plain"))  # every column but the folder's
    assert len(table) == 3 and table == plain
    stamps = [(root / c / "summary.json").stat().st_mtime_ns for c in cells]
    capsys.readouterr()
    assert cli.main(["sweep", str(_spec(tmp_path, "ray")), "--ray"]) == 0  # again, through the CLI
    assert capsys.readouterr().out.count("complete: skipped") == 2
    assert [(root / c / "summary.json").stat().st_mtime_ns for c in cells] == stamps


class _UninitialisedRay:
    """Stands in for ``ray`` where none is running: records what ray_sweep asks of it."""

    def __init__(self, real, reachable=True):
        self.exceptions, self.calls, self.reachable = real.exceptions, [], reachable

    def is_initialized(self):
        return False

    def init(self, address=None):
        self.calls.append(("init", address))
        if not self.reachable:
            raise ConnectionError("Could not find any running Ray instance.")

    def remote(self, **resources):
        self.calls.append(("remote", resources))
        return lambda fn: fn

    def shutdown(self):
        self.calls.append(("shutdown",))


def test_ray_address_and_resources_reach_ray(tmp_path, monkeypatch, capsys):
    spec = _spec(tmp_path, "done")
    for c in ("schedule=eq7", "schedule=eq8"):  # every cell complete: nothing is submitted
        (tmp_path / "done" / c).mkdir(parents=True)
        (tmp_path / "done" / c / "summary.json").write_text("{}")
    monkeypatch.setattr(runs, "write_sweep_table", lambda root: root / "sweep.csv")
    fake = _UninitialisedRay(pytest.importorskip("ray"))
    monkeypatch.setitem(sys.modules, "ray", fake)
    assert cli.main(["sweep", str(spec), "--ray", "ray://head:10001", "--gpus-per-cell", "0.5"]) == 0
    assert fake.calls == [("init", "ray://head:10001"), ("remote", {"num_cpus": 1, "num_gpus": 0.5}), ("shutdown",)]
    monkeypatch.setitem(sys.modules, "ray", _UninitialisedRay(fake, reachable=False))
    capsys.readouterr()
    assert cli.main(["sweep", str(spec), "--ray", "auto"]) == 2  # no Ray there: one line
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "cannot connect to Ray at 'auto'" in err[0]


def test_a_failed_cell_is_named_and_the_others_are_kept(ray, tmp_path):
    spec = _spec(tmp_path, "broken")
    (tmp_path / "broken").mkdir()
    (tmp_path / "broken" / "schedule=eq8").write_text("a file where the cell's folder goes")
    failed = r"1 of 2 sweep cell\(s\) failed: schedule=eq8 \(ConfigError: .* is a file"
    with pytest.raises(cluster.SweepCellsFailed, match=failed) as e:
        cluster.ray_sweep(spec)
    assert list(e.value.failed) == ["schedule=eq8"] and e.value.__cause__ is not None
    assert results.is_complete(tmp_path / "broken" / "schedule=eq7")
    assert not (tmp_path / "broken" / "sweep.csv").exists()


def test_bad_ray_sweeps_are_one_line_and_exit_2(tmp_path, capsys, monkeypatch):
    spec = _spec(tmp_path, "x")
    assert cli.main(["sweep", "missing.toml", "--ray"]) == 2
    assert cli.main(["sweep", str(spec), "--gpus-per-cell", "1"]) == 2  # only with --ray
    monkeypatch.setitem(sys.modules, "ray", None)  # as if Ray were not installed
    assert cli.main(["sweep", str(spec), "--ray"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 3 and "no sweep file" in err[0] and "with --ray" in err[1] and "mjxgait[cluster]" in err[2]
    assert not (tmp_path / "x").exists()  # nothing written
    with pytest.raises(SystemExit):
        cli.main(["sweep", "--help"])
    assert "--ray [ADDRESS]" in capsys.readouterr().out


def test_seed_slices_are_contiguous_and_padded():
    keys = np.arange(10).reshape(5, 2)
    parts = [np.asarray(cluster.local_rows(keys, 5, 2, i)) for i in range(2)]
    assert parts[0].tolist() == keys[:3].tolist() and parts[1].tolist() == [[6, 7], [8, 9], [8, 9]]
    assert cluster.seeds_per_process(5, 2) == 3 and cluster.seeds_per_process(1, 4) == 1
    assert cluster.process_checkpoint("a/run.npz", 1, 2).as_posix() == "a/run.process1of2.npz"


WORKER = textwrap.dedent("""
    import sys
    import numpy as np
    from mjxgait import cluster
    port, pid, out = sys.argv[1], int(sys.argv[2]), sys.argv[3]
    cluster.initialize(f"127.0.0.1:{port}", num_processes=2, process_id=pid, initialization_timeout=120)
    import jax, mjxgait as mg
    r = cluster.run_seeds_distributed(mg.benchmarks.sphere(3), mg.optim.PSO(swarm_size=4), seeds=5, iterations=4,
                                      key=jax.random.PRNGKey(7))
    np.savez(out, best_f=np.asarray(r.best_f), best=np.asarray(r.history.best), best_x=np.asarray(r.best_x))
""")


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_the_seed_axis_across_two_processes_gathers_to_the_one_process_run(tmp_path):
    port = _free_port()
    env = {**os.environ, "JAX_PLATFORMS": "cpu"}
    procs = [subprocess.Popen([sys.executable, "-c", WORKER, str(port), str(i), str(tmp_path / f"p{i}.npz")], env=env,
                              stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True) for i in range(2)]
    try:
        logs = [p.communicate(timeout=240)[0] for p in procs]
    finally:
        for p in procs:
            p.kill()
    assert [p.returncode for p in procs] == [0, 0], "\n".join(log[-3000:] for log in logs)
    problem, opt = mg.benchmarks.sphere(3), mg.optim.PSO(swarm_size=4)
    ref = mg.run_seeds(problem, opt, seeds=5, iterations=4, key=jax.random.PRNGKey(7))
    one = cluster.run_seeds_distributed(problem, opt, seeds=5, iterations=4, key=jax.random.PRNGKey(7))
    np.testing.assert_array_equal(np.asarray(one.history.best), np.asarray(ref.history.best))  # one process: run_seeds
    for i in range(2):  # every process holds the whole gathered result, padding cut off
        got = np.load(tmp_path / f"p{i}.npz")
        assert got["best_f"].shape == (5,)
        np.testing.assert_array_equal(got["best_f"], np.asarray(ref.best_f))
        np.testing.assert_array_equal(got["best"], np.asarray(ref.history.best))
        np.testing.assert_array_equal(got["best_x"], np.asarray(ref.best_x))


@pytest.mark.parametrize("entry", [[sys.executable, "-m", "mjxgait.cli"], [str(pathlib.Path(sys.executable).parent / "mjxgait")]],
                         ids=["python -m mjxgait.cli", "mjxgait"])
def test_both_entry_points_run_a_ray_sweep_in_a_new_process(tmp_path, entry):
    """``python -m mjxgait.cli`` runs cli.py as ``__main__``: the sweep plan must still be the
    ``mjxgait.runs.SweepPlan`` that cluster.ray_sweep checks for (it once crashed with TypeError)."""
    pytest.importorskip("ray")
    if not pathlib.Path(entry[0]).exists():
        pytest.skip("the mjxgait console script is not installed in this environment")
    spec = _spec(tmp_path, "sub")
    env = {k: v for k, v in os.environ.items() if k != "RAY_ADDRESS"}
    env["PYTHONPATH"] = str(pathlib.Path(__file__).resolve().parent.parent)
    r = subprocess.run([*entry, "sweep", str(spec), "--ray"], capture_output=True, text=True, env=env, timeout=900)
    assert r.returncode == 0 and "Traceback" not in r.stderr, r.stderr[-3000:]
    assert all(results.is_complete(tmp_path / "sub" / c) for c in ("schedule=eq7", "schedule=eq8"))
