"""Issue 41: every file failure of the command line is one line naming the file, exit 2, with no
temporary file left and the run resumable once the cause is gone; damaged result files, malformed
sweep files, stale sweep cells, shared checkpoint paths, repeated --set keys, unsafe folder names
and long values (a benchmark experiment, tests/fault_bench.py: no physics, second-long compiles).

A full disk is ``os.replace`` raising ENOSPC for one file; a read-only folder is every open for
writing under it raising EROFS (the suite may run as root, where chmod does not stop a write)."""

import builtins
import errno
import io
import json
import os
import pathlib
import re
import subprocess
import sys

import jax
import numpy as np
import pytest

import fault_bench
import mjxgait as mg
from mjxgait import checkpoint, cli, experiments, registry, results, runs

RUN = ["--quiet", "--no-video"]
HERE = pathlib.Path(__file__).resolve().parent


@pytest.fixture(scope="module")
def bench():
    experiments.register(fault_bench.ENTRY)
    yield fault_bench.NAME
    registry._REGISTRY.pop(fault_bench.NAME, None)


@pytest.fixture(scope="module")
def reference(bench, tmp_path_factory):
    """An uninterrupted run: the numbers every resumed run must give."""
    out = tmp_path_factory.mktemp("ref") / "ref"
    assert cli.main(["run", bench, "--seeds", "2", "--out", str(out), "--checkpoint-every", "2", *RUN]) == 0
    return out


def per_seed(folder):
    return json.loads((folder / "summary.json").read_text())["best_fitness_per_seed"]


def one_error_line(capsys) -> str:
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("mjxgait: error: "), err
    return err[0]


def temp_files(folder):
    return sorted(p.name for p in pathlib.Path(folder).rglob(".tmp-*"))


def full_disk_at(monkeypatch, name: str):
    """``os.replace`` onto a file called ``name`` fails as on a full disk (ENOSPC)."""
    real = os.replace

    def replace(src, dst, *a, **k):
        if pathlib.Path(dst).name == name:
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), str(src))
        return real(src, dst, *a, **k)

    monkeypatch.setattr(os, "replace", replace)


def read_only(monkeypatch, folder):
    """Every open for writing, every rename and every removal under ``folder`` fails (EROFS)."""
    folder = str(pathlib.Path(folder).resolve())
    inside = lambda p: os.path.abspath(os.fspath(p)).startswith(folder)  # noqa: E731
    fail = lambda p: OSError(errno.EROFS, os.strerror(errno.EROFS), os.fspath(p))  # noqa: E731
    real_open, real_os_open, real_replace, real_unlink = builtins.open, os.open, os.replace, os.unlink

    def open_(file, mode="r", *a, **k):
        if isinstance(file, (str, os.PathLike)) and inside(file) and any(c in mode for c in "wax+"):
            raise fail(file)
        return real_open(file, mode, *a, **k)

    def os_open(path, flags, *a, **k):
        if inside(path) and flags & (os.O_WRONLY | os.O_RDWR | os.O_CREAT):
            raise fail(path)
        return real_os_open(path, flags, *a, **k)

    def replace(src, dst, *a, **k):
        if inside(dst):
            raise fail(dst)
        return real_replace(src, dst, *a, **k)

    def unlink(path, *a, **k):
        if inside(path):
            raise fail(path)
        return real_unlink(path, *a, **k)

    for obj, name, f in ((builtins, "open", open_), (io, "open", open_), (os, "open", os_open),
                         (os, "replace", replace), (os, "unlink", unlink)):
        monkeypatch.setattr(obj, name, f)


# --- a full disk at every file of a run -----------------------------------------------------------
@pytest.mark.parametrize("target", ["config.toml", "checkpoint.npz", "history.npz", "best.json", "summary.json"])
def test_a_full_disk_at_any_file_is_one_line_leaves_no_temp_file_and_resumes(target, reference, bench, tmp_path,
                                                                          capsys, monkeypatch):
    out = tmp_path / "run"
    argv = ["run", bench, "--seeds", "2", "--out", str(out), "--checkpoint-every", "2", *RUN]
    full_disk_at(monkeypatch, target)
    capsys.readouterr()
    assert cli.main(argv) == 2
    line = one_error_line(capsys)
    assert str(out / target) in line and "No space left on device" in line, line
    assert temp_files(out) == [] and not results.is_complete(out) and not (out / ".lock").exists()
    monkeypatch.undo()  # the disk has room again
    again = argv if target == "config.toml" else ["run", "--resume", str(out), *RUN]
    assert cli.main(again) == 0
    assert results.is_complete(out) and per_seed(out) == per_seed(reference)
    assert temp_files(out) == [] and not (out / "checkpoint.npz").exists()


@pytest.mark.slow  # a new Python process importing jax (and compiling, for the first)
def test_a_full_disk_in_a_new_process_prints_one_line_and_nothing_else(tmp_path):
    """The whole stderr of ``python -m mjxgait.cli`` (no traceback of any thread, no warning)."""
    out = tmp_path / "run"
    prelude = ("import errno, os, pathlib, sys\nreal = os.replace\n"
               "def replace(src, dst, *a, **k):\n"
               "    if pathlib.Path(dst).name == 'history.npz':\n"
               "        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), str(src))\n"
               "    return real(src, dst, *a, **k)\n"
               "os.replace = replace\nfrom mjxgait import cli\nsys.exit(cli.main(sys.argv[1:]))\n")
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(HERE.parent), str(HERE)]), "JAX_PLATFORMS": "cpu"}
    argv = ["--module", "fault_bench", "run", fault_bench.NAME, "--out", str(out), *RUN]
    p = subprocess.run([sys.executable, "-c", prelude, *argv], capture_output=True, text=True, env=env, timeout=300)
    assert p.returncode == 2, p.stderr
    assert p.stderr.strip().splitlines() == [f"mjxgait: error: {out / 'history.npz'}: No space left on device"]
    assert temp_files(out) == [] and (out / "checkpoint.npz").exists()
    p = subprocess.run([sys.executable, "-m", "mjxgait.cli", "--module", "fault_bench", "run", "--resume", str(out),
                        *RUN], capture_output=True, text=True, env=env, timeout=300)
    assert p.returncode == 0 and results.is_complete(out), p.stderr


def test_a_failed_write_removes_its_temp_file_and_temp_names_are_per_process(tmp_path, monkeypatch):
    assert str(os.getpid()) in checkpoint.temp_path(tmp_path / "a.json").name
    results.atomic_write(tmp_path / "a.json", "old")
    full_disk_at(monkeypatch, "a.json")
    with pytest.raises(OSError, match="No space left") as e:
        results.atomic_write(tmp_path / "a.json", "new")
    assert e.value.filename == str(tmp_path / "a.json")  # the file meant, not the temporary name
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.json"] and (tmp_path / "a.json").read_text() == "old"


def test_the_temp_files_of_a_killed_run_are_removed_by_the_next_owner(tmp_path):
    """Per-process temporary names are never reused: a run killed mid-write (SIGKILL) leaves one,
    and the next run that takes the folder's or the checkpoint path's lock removes it."""
    for name in (".tmp-4194999-history.npz", ".tmp-4194998-checkpoint.npz"):
        (tmp_path / name).write_bytes(b"part")
    (tmp_path / ".tmp-notes").write_text("not ours")
    with runs.FolderLock(tmp_path):
        pass
    assert sorted(p.name for p in tmp_path.iterdir()) == [".tmp-notes"]
    (tmp_path / ".tmp-4194999-c.npz").write_bytes(b"part")
    (tmp_path / ".tmp-4194999-d.npz").write_bytes(b"part")
    (tmp_path / ".tmp-4194999-old-c.npz").write_bytes(b"part")  # old-c.npz's, not c.npz's
    checkpoint.Checkpoint(tmp_path / "c.npz", "x").close()
    assert sorted(p.name for p in tmp_path.iterdir()) == [".tmp-4194999-d.npz", ".tmp-4194999-old-c.npz", ".tmp-notes"]


def test_an_error_that_is_not_the_files_keeps_its_own_name(tmp_path):
    """A library failing while the file is drawn (ctypes: OSError without errno) is not a full disk,
    and a file-system error about another file keeps that file's name."""
    with pytest.raises(OSError, match="libEGL") as e, checkpoint.atomic_path(tmp_path / "a.gif"):
        raise OSError("libEGL.so.1: cannot open shared object file")
    assert e.value.filename is None
    with pytest.raises(OSError) as e, checkpoint.atomic_path(tmp_path / "a.gif"):
        open(tmp_path / "missing" / "asset.png")
    assert e.value.filename == str(tmp_path / "missing" / "asset.png")
    assert list(tmp_path.iterdir()) == []


# --- a read-only folder ---------------------------------------------------------------------------
def test_a_read_only_result_folder_is_refused_before_anything_compiles(bench, tmp_path, capsys, monkeypatch):
    out = tmp_path / "ro"
    out.mkdir()

    def never(*a, **k):
        raise AssertionError("compiled in a folder it cannot write")

    monkeypatch.setattr(experiments.Experiment, "run", never)
    read_only(monkeypatch, out)
    assert cli.main(["run", bench, "--out", str(out), *RUN]) == 2
    line = one_error_line(capsys)
    assert str(out) in line and "Read-only file system" in line, line


def test_a_read_only_comparison_folder_is_refused_before_anything_compiles(tmp_path, capsys, monkeypatch):
    out = tmp_path / "ro"
    out.mkdir()

    def never(*a, **k):
        raise AssertionError("compared in a folder it cannot write")

    monkeypatch.setattr(runs.studies, "compare", never)
    read_only(monkeypatch, out)
    assert cli.main(["compare", "--problems", "sphere2", "--budget", "20", "--seeds", "2", "--quiet",
                     "--method", "SA (16 chains)", "--out", str(out)]) == 2
    line = one_error_line(capsys)
    assert str(out) in line and "Read-only file system" in line, line


def test_the_lock_files_removal_never_hides_the_error(bench, tmp_path, capsys, monkeypatch):
    """A full disk at history.npz, and the .lock cannot be removed either: the disk is reported."""
    out = tmp_path / "run"
    full_disk_at(monkeypatch, "history.npz")
    real_unlink = pathlib.Path.unlink

    def unlink(self, missing_ok=False):
        if self.name.endswith(".lock"):
            raise OSError(errno.EROFS, os.strerror(errno.EROFS), str(self))
        return real_unlink(self, missing_ok=missing_ok)

    monkeypatch.setattr(pathlib.Path, "unlink", unlink)
    assert cli.main(["run", bench, "--out", str(out), *RUN]) == 2
    line = one_error_line(capsys)
    assert "history.npz" in line and "No space left" in line and ".lock" not in line, line
    monkeypatch.undo()
    assert cli.main(["run", "--resume", str(out), *RUN]) == 0  # the left .lock is not held: resumable


def test_report_of_a_read_only_folder_is_one_line(reference, capsys, monkeypatch):
    before = (reference / "learning_curve.png").read_bytes()
    read_only(monkeypatch, reference)
    capsys.readouterr()
    assert cli.main(["report", str(reference)]) == 2
    line = one_error_line(capsys)
    assert str(reference) in line and "Read-only" in line, line
    monkeypatch.undo()
    assert (reference / "learning_curve.png").read_bytes() == before and temp_files(reference) == []


# --- damaged result files -------------------------------------------------------------------------
def test_a_damaged_summary_json_is_not_complete_and_resume_rewrites_it(reference, bench, tmp_path, capsys):
    out = tmp_path / "copy"
    assert cli.main(["run", bench, "--seeds", "2", "--out", str(out), "--checkpoint-every", "2", *RUN]) == 0
    (out / "summary.json").write_text('{"best_fitness": ')  # cut short
    assert not results.is_complete(out)
    (out / "summary.json").write_text("[1, 2]")  # JSON, but not the summary's object
    assert not results.is_complete(out)
    capsys.readouterr()
    assert cli.main(["report", str(out)]) == 2 and "no finished run" in one_error_line(capsys)
    assert cli.main(["run", "--resume", str(out), *RUN]) == 0
    assert results.is_complete(out) and per_seed(out) == per_seed(reference)


@pytest.mark.parametrize("name,text", [("history.npz", b"PK\x03\x04 cut short"), ("best.json", b'{"fitness": '),
                                       ("config.toml", b"\xff\xfe\x00binary")])
def test_a_damaged_result_file_is_one_line_naming_it(name, text, reference, tmp_path, capsys):
    import shutil

    folder = tmp_path / "damaged"
    shutil.copytree(reference, folder)
    (folder / name).write_bytes(text)
    capsys.readouterr()
    assert cli.main(["report", str(folder)]) == 2
    assert str(folder / name) in one_error_line(capsys)
    assert temp_files(folder) == []


# --- sweep files ------------------------------------------------------------------------------------
BAD_SWEEPS = {
    "out_number": "out = 5\n",
    "out_empty": 'out = ""\n',
    "string_for_a_number": '[set]\nc1 = "1.5"\n',
    "string_in_the_grid": '[grid]\nswarm_size = ["4", "6"]\n',
    "checkpoint_every_false": "checkpoint_every = false\n",
    "experiment_number": None,
}


@pytest.mark.parametrize("case", sorted(BAD_SWEEPS) + ["folder", "binary"])
def test_a_malformed_sweep_file_is_one_line_naming_it_and_runs_nothing(case, bench, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)  # out = "" would be this folder
    path = tmp_path / "s.toml"
    if case == "folder":
        path.mkdir()
    elif case == "binary":
        path.write_bytes(b"\x89PNG\r\n\x1a\n\x00\xff\xfe")
    elif case == "experiment_number":
        path.write_text('experiment = 5\nout = "sweep"\n')
    else:
        head = f'experiment = "{bench}"\n'
        path.write_text(head + BAD_SWEEPS[case] if BAD_SWEEPS[case].startswith("out") else
                        head + 'out = "sweep"\n' + BAD_SWEEPS[case])
    before = sorted(p.name for p in tmp_path.iterdir())
    assert cli.main(["sweep", str(path), "--quiet"]) == 2
    assert str(path) in one_error_line(capsys)
    assert sorted(p.name for p in tmp_path.iterdir()) == before  # nothing written, nothing run


def test_a_finished_sweep_cell_runs_again_when_its_config_changed(bench, tmp_path, capsys):
    spec = tmp_path / "grid.toml"
    root = tmp_path / "sweep"
    head = f'experiment = "{bench}"\nseeds = 2\nout = "{root}"\n[grid]\nc1 = [1.0, 2.0]\n'
    spec.write_text(head + "[set]\ninertia = 0.7\n")
    assert cli.main(["sweep", str(spec), "--quiet"]) == 0
    first = {c: per_seed(root / c) for c in ("c1=1.0", "c1=2.0")}
    spec.write_text(head + "[set]\ninertia = 0.4\n")  # edited: both finished cells are stale
    capsys.readouterr()
    assert cli.main(["sweep", str(spec), "--quiet"]) == 0
    out = capsys.readouterr().out
    assert out.count("differs from the sweep file (inertia 0.7 -> 0.4)") == 2 and "complete: skipped" not in out, out
    for c in first:
        assert results.read_config(root / c)["config"]["inertia"] == 0.4 and per_seed(root / c) != first[c]
    assert len(list((root / ".stale").iterdir())) == 2  # the old runs are kept, out of the table
    assert len((root / "sweep.csv").read_text().splitlines()) == 1 + 2  # a row per cell
    assert cli.main(["sweep", str(spec), "--quiet"]) == 0  # unchanged: nothing re-runs
    assert capsys.readouterr().out.count("complete: skipped") == 2


# --- checkpoint paths -------------------------------------------------------------------------------
@pytest.mark.slow  # a new Python process importing jax (and compiling, for the first)
def test_two_runs_in_two_processes_cannot_share_a_checkpoint_path(tmp_path):
    path = tmp_path / "shared.npz"
    holder = subprocess.Popen([sys.executable, "-c", "import sys; from mjxgait.checkpoint import Checkpoint\n"
                               f"c = Checkpoint({str(path)!r}, 'another run'); print('held', flush=True); "
                               "sys.stdin.read()"], stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True,
                              env={**os.environ, "PYTHONPATH": str(HERE.parent), "JAX_PLATFORMS": "cpu"})
    try:
        assert holder.stdout.readline().strip() == "held"
        run = lambda: mg.run(mg.benchmarks.sphere(2), mg.optim.PSO(swarm_size=4), key=jax.random.PRNGKey(0),  # noqa: E731
                             iterations=2, checkpoint=path, checkpoint_every=1)
        with pytest.raises(checkpoint.CheckpointError, match=re.escape(f"checkpoint {path} is in use by another run")):
            run()
        assert not path.exists()  # refused before anything is written
    finally:
        holder.stdin.close()
        holder.wait(timeout=60)
    r = run()  # released when the other process ended
    assert np.isfinite(float(r.best_f)) and not (tmp_path / ".shared.npz.lock").exists()


def test_a_checkpoint_lock_is_shared_within_one_process_and_released(tmp_path):
    a = checkpoint.Checkpoint(tmp_path / "c.npz", "x")
    b = checkpoint.Checkpoint(tmp_path / "c.npz", "x")  # e.g. a notebook re-running an interrupted cell
    assert (tmp_path / ".c.npz.lock").exists()
    a.close()
    assert (tmp_path / ".c.npz.lock").exists()
    del b
    assert not (tmp_path / ".c.npz.lock").exists()


# --- arguments, names and messages ------------------------------------------------------------------
@pytest.mark.parametrize("argv,needle", [
    (["--set", "duration=0.1", "--set", "duration=0.2"], "--set duration is given twice"),
    (["--set", "iterations=3", "--iterations", "4"], "both given"),
])
def test_a_repeated_set_key_is_refused(argv, needle, tmp_path, capsys):
    assert cli.main(["run", "rong2009", *argv, "--out", str(tmp_path / "o")]) == 2
    assert needle in one_error_line(capsys) and not (tmp_path / "o").exists()


def test_names_that_reach_folder_names_stay_inside_their_folder(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    folder = runs.fresh_folder("../../escape/me")
    assert folder.parent == pathlib.Path("results") and folder.name.startswith("_._.._escape_me-")
    plan = runs.SweepPlan("x", {}, (), 1, 0, None, tmp_path / "sweep")
    for cell in ({"robot": "../../etc"}, {"robot": ".hidden"}, {"robot": "a\nb"}, {"robot": "r" * 400}):
        assert plan.folder(cell).parent == tmp_path / "sweep" and not plan.folder(cell).name.startswith(".")
        assert "\n" not in plan.folder(cell).name and len(plan.folder(cell).name.encode()) <= runs.MAX_NAME
    assert runs.cell_name({"robot": "r" * 400}) != runs.cell_name({"robot": "r" * 399})
    assert runs.cell_name({"schedule": "eq7", "duration": 0.1}) == "schedule=eq7,duration=0.1"  # unchanged


@pytest.mark.parametrize("argv", [["--set", "robot=" + "x" * 10_000], ["--set", "k" * 10_000 + "=1"],
                                  ["--set", "duration=" + "9" * 10_000 + "x"]])
def test_long_values_are_cut_in_messages(argv, tmp_path, capsys):
    assert cli.main(["run", "rong2009", *argv, "--out", str(tmp_path / "o")]) == 2
    line = one_error_line(capsys)
    assert len(line) < 1500 and "characters)" in line, line[:300]
