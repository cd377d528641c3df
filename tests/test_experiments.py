"""The rong2009 experiment end to end (short walks, few iterations: CPU-sized) and the CLI."""

import json

import jax
import numpy as np
import pytest

from mjxgait import cli, experiments


@pytest.fixture(scope="module")
def short_rong2009():
    exp = experiments.get("rong2009", schedule="eq8", duration=1.0, iterations=4)
    return exp, exp.run(seeds=2, key=jax.random.PRNGKey(3))


def test_rong2009_experiment_is_the_paper_setup():
    exp = experiments.get("rong2009")
    opt = exp.optimizer
    assert (opt.swarm_size, opt.c1, opt.c2, opt.vmax_fraction, exp.iterations) == (10, 2.0, 2.0, 0.25, 30)
    assert exp.problem.space.dim == 17 and exp.simulator.duration == 5.0
    assert float(opt.inertia(15)) == pytest.approx(0.1)  # eq. 7 by default
    lo, hi = exp.problem.space.lower, exp.problem.space.upper
    i_f, i_h = exp.problem.space.names.index("fore_height"), exp.problem.space.names.index("hind_height")
    assert hi[i_f] <= lo[i_h]  # forward-leaning posture enforced by the ranges: hip above shoulder
    with pytest.raises(ValueError, match="unknown experiment"):
        experiments.get("rong2010")
    with pytest.raises(ValueError, match="rong2009"):
        experiments.get("rong2009", schedul="eq8")


def test_rong2009_optimises_and_its_best_is_reproducible(short_rong2009):
    exp, r = short_rong2009
    h = r.history
    assert h.best.shape == (2, 4) and int(r.evaluations[0]) == 40
    assert (np.asarray(h.best[:, -1]) > np.asarray(h.mean[:, 0])).all()  # better than the random swarm
    # same candidate, same device -> same fitness: re-simulating the best gait gives its score
    x = exp.problem.space.expand(r.best_x)
    again = exp.problem.evaluate(jax.random.PRNGKey(0), r.best_x)
    np.testing.assert_allclose(again, r.best_f, rtol=1e-6)
    assert x.shape == (2, 17)


def test_results_folder(short_rong2009, tmp_path):
    exp, r = short_rong2009
    summary = cli.write_results(exp, r, tmp_path, wall_s=1.0, overrides={"duration": 1.0}, seeds=2, video=False)
    for name in ["config.json", "history.csv", "best_params.md", "summary.json", "learning_curve.png"]:
        assert (tmp_path / name).stat().st_size > 0, name
    assert summary["best_fitness"] == pytest.approx(float(np.max(r.best_f)))
    rows = (tmp_path / "history.csv").read_text().splitlines()
    assert len(rows) == 1 + 2 * 4
    assert "fore_height" in (tmp_path / "best_params.md").read_text()
    assert json.loads((tmp_path / "config.json").read_text())["experiment"] == "rong2009"
