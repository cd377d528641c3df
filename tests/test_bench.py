"""scripts/bench.py: every shipped robot has its paper experiment, the naive loop simulates what the
simulator does, and a tiny run of the driver (a humanoid and a quadruped) gives unskipped rows whose
physics-step counts are the exact product seeds x population x trials x iterations x steps."""

import importlib.util
import json
import os
import pathlib
import subprocess
import sys

import numpy as np
import pytest

from mjxgait import experiments, robots

pytestmark = pytest.mark.slow  # the whole file is `make test-all` only


ROOT = pathlib.Path(__file__).resolve().parents[1]
SCRIPT = ROOT / "scripts" / "bench.py"
TINY = ["--batches", "4", "--native-batches", "4", "--duration", "0.1", "--iterations", "1", "--cache"]


@pytest.fixture(scope="module")
def bench():
    spec = importlib.util.spec_from_file_location("bench", SCRIPT)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_every_robot_is_benchmarked_in_its_papers_experiment(bench):
    assert set(bench.ROBOT_EXPERIMENT) == set(robots.available())
    for robot, entry in bench.ROBOT_EXPERIMENT.items():
        assert entry.name in experiments.available()
        exp, fidelity = bench.build(robot, "native", 0.1, "fast")
        assert exp.name == entry.name and exp.simulator.robot.name.split("+")[0] == robot
        assert exp.config.backend == "native" and exp.simulator.backend == "native"
        assert fidelity == ("fast" if entry.name == "rong2009" else "shipped")
        want = bench.KAWAI_MIN_DURATION if entry.name == "kawai" else 0.1  # the throw must land
        assert abs(exp.simulator.duration - want) < 1e-9, robot


def test_naive_loop_applies_the_ball_release_as_the_simulator_does(bench):
    """kawai's throw releases a weld (eq_active): the naive mj_step loop ends where native MuJoCo does."""
    exp, _ = bench.build("vision4g_throw", "native", 0.8)
    s = exp.simulator
    params = bench._candidates(exp.problem.space, 2)
    final = bench._naive(s, params)()
    ref = np.asarray(s.layout_with_qpos.get(s.record(params, qpos=True), "qpos")[:, -1])
    np.testing.assert_allclose(final, ref, atol=1e-5)
    eq = np.asarray(s.commands(params).eq_active)  # (2, steps, neq): the grip weld, held then released
    assert eq[:, 0].all() and not eq[:, -1].any()


def _run(*argv, out):
    return subprocess.Popen([sys.executable, str(SCRIPT), *argv, *TINY, "--out", str(out)], cwd=ROOT,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                            env={**os.environ, "PYTHONPATH": str(ROOT)})


def test_tiny_bench_of_a_humanoid_and_a_quadruped(bench, tmp_path):
    # the two runs side by side (2 cores): the native rows of both robots, one MJX rollout row
    native = _run("--robots", "kondo_khr1,sony_ers110", "--backends", "loop_native,naive", "--markdown",
                  out=tmp_path / "native")
    mjx = _run("--robots", "sony_ers110", "--backends", "mjx_rollout", out=tmp_path / "mjx")
    text = native.communicate(timeout=600)[0]
    mjx_text = mjx.communicate(timeout=600)[0]
    assert native.returncode == 0, text[-2000:]
    assert mjx.returncode == 0, mjx_text[-2000:]
    rows = json.loads((tmp_path / "native" / "bench.json").read_text())
    rows += json.loads((tmp_path / "mjx" / "bench.json").read_text())
    assert sorted((r["robot"], r["backend"]) for r in rows) == [
        ("kondo_khr1", "loop_native"), ("kondo_khr1", "naive"),
        ("sony_ers110", "loop_native"), ("sony_ers110", "mjx_rollout"), ("sony_ers110", "naive")]
    for r in rows:
        assert not r.get("skipped"), r
        exp = experiments.get(r["experiment"], **bench.ROBOT_EXPERIMENT[r["robot"]].duration(0.1), backend="native")
        steps = exp.simulator.physics_steps
        assert r["physics_steps_per_rollout"] == steps
        if r["backend"] == "loop_native":
            pop, trials = exp.optimizer.population_size, exp.config.trials  # hornby2005: 3 trials
            assert (r["population_size"], r["trials"], r["iterations"]) == (pop, trials, 1)
            assert r["seeds"] == max(4 // (pop * trials), 1)
            assert r["physics_steps"] == r["seeds"] * pop * trials * 1 * steps
        else:
            assert r["physics_steps"] == 4 * steps
        assert r["sim_s_per_s"] == pytest.approx(r["steps_per_s"] * exp.simulator.robot.timestep)
    assert {r["trials"] for r in rows if r["robot"] == "sony_ers110" and "trials" in r} == {3}
    md = (tmp_path / "native" / "bench.md").read_text()
    assert md.strip() in text
    table = [line for line in md.splitlines() if line.startswith("| `")]
    assert [line.split("`")[1] for line in table] == ["sony_ers110", "kondo_khr1"]  # ROBOT_EXPERIMENT order
    assert "cpu (" in md.splitlines()[0]  # the caption names the device


def test_a_row_without_cpu_progress_is_killed_as_stalled_and_a_busy_one_is_not(bench):
    """The deadlock guard: a process that only waits (the wedged XLA pool) is killed after stall_s; one
    that computes runs to its end; the wall-clock timeout still applies."""
    asleep = [sys.executable, "-c", "import time; time.sleep(60)"]
    code, _, _, why = bench._run_watched(asleep, timeout=60, stall_s=3)
    assert why.startswith("stalled") and code != 0
    busy = [sys.executable, "-c", "import time; t = time.time()\nwhile time.time() - t < 5: pass\nprint('BENCHROW {}')"]
    code, out, _, why = bench._run_watched(busy, timeout=60, stall_s=3)
    assert why is None and code == 0 and "BENCHROW" in out
    _, _, _, why = bench._run_watched(asleep, timeout=2, stall_s=None)
    assert why == "timeout after 2 s"


def test_native_early_stop_row_times_the_walking_batch_and_checks_the_scores(bench):
    """The early-stop row (niehaus2007, 8 random sets walking 4 s, some of which fall): the same
    scores as the full-length rollout, the walking batch (Table II copies) and the full-length batch
    timed beside it, and ratios that are what they say."""
    row = bench.measure("kondo_khr1", 8, "native_early_stop", 4.0, 1, 1)
    assert row["scores_identical"] is True
    assert 0 < row["fallen_fraction"] < 1 and 0 < row["after_fall_fraction"] < 1
    assert row["cost_vs_walking"] == pytest.approx(row["wall_s"] / row["walking_wall_s"])
    assert row["speedup"] == pytest.approx(row["full_wall_s"] / row["wall_s"])
    assert row["cpu_cost_vs_walking"] == pytest.approx(row["cpu_s"] / row["walking_cpu_s"])
    assert row["physics_steps"] == 8 * row["physics_steps_per_rollout"]  # counted at full length
    assert row["device"].startswith("cpu (")


def test_native_gain_rewrite_row_times_both_paths_and_checks_the_frames(bench):
    """The servo-gain row (hornby2005's OPEN-R trot, gain dip every control period): the per-period
    rewrite and the gain model timed in one process with the same frames bit for bit; an experiment
    that commands no gains is refused, naming why."""
    row = bench.measure("sony_openr", 4, "native_gain_rewrite", 0.6, 1, 1)
    assert row["frames_identical"] is True
    assert row["speedup"] == pytest.approx(row["wall_s"] / row["gain_model_wall_s"])
    with pytest.raises(bench.Unsupported, match="no servo gains"):
        bench.measure("aibo_ers7", 4, "native_gain_rewrite", 0.4, 1, 1)
