"""Checkpoint and resume: a run killed with SIGKILL and resumed gives the uninterrupted result;
chunked runs (progress bar, checkpoints) follow the same random numbers as one compiled call."""

import importlib.util
import os
import pathlib
import signal
import subprocess
import sys
import time

import jax
import numpy as np
import pytest

import mjxgait as mg

ROOT = pathlib.Path(__file__).resolve().parent.parent

# one problem for this process and the child: rastrigin whose evaluation sleeps when SLOW is set
SETUP = '''
import os, time
import jax
import mjxgait as mg

def _nap(_):
    time.sleep(float(os.environ.get("SLOW", "0")))

_base = mg.benchmarks.rastrigin(4)

def evaluate(key, x):
    jax.debug.callback(_nap, x[0, 0])
    return _base.evaluate(key, x)

problem = mg.Problem(_base.space, evaluate, name="slow_rastrigin4")
opt = mg.optim.wrappers.with_patience(mg.optim.PSO(swarm_size=6), 50)
ITERATIONS, SEEDS = 24, 3
'''
CHILD = '''
import sys
sys.path.insert(0, sys.argv[2])
from setup_ck import problem, opt, ITERATIONS, SEEDS
import mjxgait as mg
mg.run_seeds(problem, opt, seeds=SEEDS, iterations=ITERATIONS, checkpoint=sys.argv[1], checkpoint_every=2)
print("FINISHED")
'''


def _same(a, b):
    """The trajectory (states, fitness, counters) bit for bit; the optimizer's diagnostic metrics to float32
    rounding, since they are reductions whose summation order XLA picks per compiled program (a chunk
    is another program) and nothing downstream of them feeds back into the run."""
    paths = jax.tree_util.tree_leaves_with_path(a)
    for (path, x), y in zip(paths, jax.tree.leaves(b), strict=True):
        name, x, y = jax.tree_util.keystr(path), np.asarray(x), np.asarray(y)
        if ".history.metrics." in name:
            np.testing.assert_allclose(x, y, rtol=1e-6, atol=0, err_msg=name)
        else:
            np.testing.assert_array_equal(x, y, err_msg=name)


@pytest.fixture(scope="module")
def setup(tmp_path_factory):
    d = tmp_path_factory.mktemp("ck")
    (d / "setup_ck.py").write_text(SETUP)
    spec = importlib.util.spec_from_file_location("setup_ck", d / "setup_ck.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return d, mod


@pytest.mark.slow
def test_chunked_runs_equal_one_compiled_call(setup, tmp_path):
    _, m = setup
    whole = mg.run_seeds(m.problem, m.opt, seeds=m.SEEDS, iterations=m.ITERATIONS)
    _same(whole, mg.run_seeds(m.problem, m.opt, seeds=m.SEEDS, iterations=m.ITERATIONS, progress=True))
    ck = tmp_path / "run.npz"
    chunked = mg.run_seeds(m.problem, m.opt, seeds=m.SEEDS, iterations=m.ITERATIONS, checkpoint=ck,
                           checkpoint_every=5)  # 24 = 4 x 5 + a padded chunk
    _same(whole, chunked)
    with np.load(ck) as z:
        assert int(z["done"]) == 5
    _same(whole, mg.run_seeds(m.problem, m.opt, seeds=m.SEEDS, iterations=m.ITERATIONS, checkpoint=ck,
                              checkpoint_every=5))  # a finished checkpoint: returned, nothing re-run
    with pytest.raises(ValueError, match="belongs to another run"):
        mg.run_seeds(m.problem, m.opt, seeds=m.SEEDS + 1, iterations=m.ITERATIONS, checkpoint=ck, checkpoint_every=5)
    with pytest.raises(ValueError, match="is a folder"):
        mg.run(m.problem, m.opt, iterations=3, checkpoint=tmp_path)


@pytest.mark.slow
def test_sigkill_then_resume_gives_the_uninterrupted_result(setup, tmp_path):
    d, m = setup
    ck = tmp_path / "killed.npz"
    (tmp_path / "child.py").write_text(CHILD)
    env = {**os.environ, "SLOW": "0.15", "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")])}
    child = subprocess.Popen([sys.executable, str(tmp_path / "child.py"), str(ck), str(d)], env=env,
                             stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
    deadline = time.time() + 300
    done = 0
    while time.time() < deadline and child.poll() is None:
        if ck.exists():
            try:
                with np.load(ck) as z:
                    done = int(z["done"])
            except Exception:  # noqa: BLE001  (being replaced right now)
                pass
            if done >= 3:
                break
        time.sleep(0.05)
    assert child.poll() is None, f"the child ended before it could be killed: {child.stdout.read().decode()[-500:]}"
    child.send_signal(signal.SIGKILL)
    child.wait()
    with np.load(ck) as z:
        done = int(z["done"])
    assert 3 <= done < 12, done  # killed part-way
    resumed = mg.run_seeds(m.problem, m.opt, seeds=m.SEEDS, iterations=m.ITERATIONS, checkpoint=ck,
                           checkpoint_every=2)
    _same(mg.run_seeds(m.problem, m.opt, seeds=m.SEEDS, iterations=m.ITERATIONS), resumed)
    assert not list(tmp_path.glob(".*.tmp")) and not list(tmp_path.glob(".tmp-*"))  # no temp file of any writer


def test_a_checkpoint_of_a_differently_configured_problem_is_refused(tmp_path):
    """Same space, name and optimizer; only the problem's definition (an experiment's config) or
    its fitness function differs: the checkpoint is another run's."""
    base = mg.benchmarks.sphere(2)
    opt = mg.optim.PSO(swarm_size=4)
    path = tmp_path / "run.npz"
    a = mg.Problem(base.space, base.evaluate, name="p", definition="duration=3.0")
    mg.run(a, opt, key=jax.random.PRNGKey(0), iterations=2, checkpoint=path, checkpoint_every=1)
    for other in (mg.Problem(base.space, base.evaluate, name="p", definition="duration=2.0"),
                  mg.Problem(base.space, lambda k, x: -base.evaluate(k, x), name="p", definition="duration=3.0")):
        with pytest.raises(ValueError, match="belongs to another run"):
            mg.run(other, opt, key=jax.random.PRNGKey(0), iterations=2, checkpoint=path, checkpoint_every=1)
    mg.run(a, opt, key=jax.random.PRNGKey(0), iterations=2, checkpoint=path, checkpoint_every=1)  # its own: resumes


def test_the_experiment_config_is_part_of_the_checkpoint_fingerprint():
    from mjxgait import checkpoint

    def digest(**kw):
        e = mg.experiments.get("rong2009", backend="native", **kw)
        return checkpoint.fingerprint(e.problem, e.optimizer, 2, 1, ())

    assert digest(duration=3.0) == digest(duration=3.0)
    assert digest(duration=3.0) != digest(duration=2.0) != digest(duration=2.0, surface="wood")
