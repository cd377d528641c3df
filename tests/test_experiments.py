"""The rong2009 experiment end to end (short walks, few iterations: CPU-sized), configs and the CLI."""

import dataclasses
import json

import jax
import numpy as np
import pytest

import mjxgait as mg
from mjxgait import cli, runs, experiments, results
from mjxgait.papers import rong2009


@pytest.fixture(scope="module")
def short_rong2009():
    exp = experiments.get("rong2009", schedule="eq8", duration=1.0, iterations=4)
    return exp, exp.run(seeds=2, key=jax.random.PRNGKey(3))


def test_rong2009_experiment_is_the_paper_setup():
    exp = experiments.get("rong2009")
    opt, p = exp.optimizer, exp.optimizer.default_params
    assert (opt.swarm_size, float(p.c1), float(p.c2), float(p.vmax_fraction), exp.iterations) == (10, 2.0, 2.0, 0.25, 30)
    assert opt.topology == "full" and opt.init_velocity == "half_range"
    assert exp.problem.space.dim == 17 and exp.simulator.duration == 5.0
    assert float(opt.inertia_at(15, p)) == pytest.approx(0.1)  # eq. 7 by default
    assert isinstance(exp.config, rong2009.Rong2009Config)


def test_config_errors_name_the_field():
    with pytest.raises(mg.ConfigError, match="unknown experiment"):
        experiments.get("rong2010")
    with pytest.raises(mg.ConfigError, match="schedul.*valid keys"):
        experiments.get("rong2009", schedul="eq8")
    with pytest.raises(mg.ConfigError, match="duration"):
        experiments.get("rong2009", duration="abc")
    with pytest.raises(mg.ConfigError, match="duration"):
        experiments.get("rong2009", duration=-1.0)
    with pytest.raises(mg.ConfigError, match="iterations"):
        experiments.get("rong2009", iterations=2.7)
    with pytest.raises(mg.ConfigError, match="schedule"):
        experiments.get("rong2009", schedule="eq9")
    assert experiments.get("rong2009", duration="2.5").config.duration == 2.5  # as typed on a command line


def test_config_round_trip_rebuilds_the_same_experiment():
    exp = experiments.get("rong2009", schedule="eq8", duration=2.0)
    again = experiments.get("rong2009", **dataclasses.asdict(exp.config))
    assert again.config == exp.config


@pytest.mark.slow
def test_rong2009_optimises_beats_random_search_and_its_best_is_reproducible(short_rong2009):
    exp, r = short_rong2009
    h = r.history
    assert h.best.shape == (2, 4) and int(r.evaluations[0]) == 40
    assert (np.asarray(h.best[:, -1]) > np.asarray(h.mean[:, 0])).all()  # better than the random swarm
    # random search with the same 40 evaluations per seed (the initial swarm distribution)
    rand = exp.problem.evaluate(jax.random.PRNGKey(0), exp.problem.space.sample(jax.random.PRNGKey(9), 80))
    assert np.median(np.asarray(r.best_f)) > np.median(np.asarray(rand).reshape(2, 40).max(axis=1))
    # same candidate, same device -> same fitness: re-simulating the best gait gives its score
    again = exp.problem.evaluate(jax.random.PRNGKey(0), r.best_x)
    np.testing.assert_allclose(again, r.best_f, rtol=1e-6)


@pytest.mark.slow
def test_results_folder(short_rong2009, tmp_path):
    exp, r = short_rong2009
    summary = results.write(exp, r, tmp_path, wall_s=1.0, seeds=2, key=3, video=False)
    for name in ["config.toml", "history.npz", "best.json", "best_params.md", "summary.csv", "summary.json",
                 "learning_curve.png"]:
        assert (tmp_path / name).stat().st_size > 0, name
    assert not list(tmp_path.glob(".*tmp*"))  # no temporary file left behind
    assert summary["best_fitness"] == pytest.approx(float(np.max(r.best_f)))
    h = results.load_history(tmp_path)
    np.testing.assert_array_equal(h["best"], np.asarray(r.history.best))
    np.testing.assert_array_equal(h["metrics.best_half_mean"], np.asarray(r.history.best_half_mean))
    rows = (tmp_path / "summary.csv").read_text().splitlines()
    assert len(rows) == 1 + 2 and rows[0].startswith("seed,best_fitness")
    best = json.loads((tmp_path / "best.json").read_text())
    assert best["units"]["step_length"] == "x 8 ms" and best["units"]["fore_height"] == "mm"
    assert best["fitness"] == pytest.approx(float(np.max(r.best_f)))
    # the best re-simulated alone beside its in-batch score (the same on a CPU; issue 27 item 10)
    assert best["fitness_alone"] == summary["best_fitness_alone"] == pytest.approx(best["fitness"], abs=1e-3)
    assert best["params"] == pytest.approx(exp.problem.space.to_dict(np.asarray(best["search_vector"])))
    assert "| fore_height |" in (tmp_path / "best_params.md").read_text()
    cfg = results.read_config(tmp_path)
    assert cfg["experiment"] == "rong2009" and cfg["config"]["duration"] == 1.0 and cfg["key"] == 3
    assert cfg["config"]["surface"] is None  # TOML has no null: written "none", read back as None
    assert experiments.get("rong2009", **cfg["config"]).config == exp.config
    assert cfg["provenance"]["versions"]["mujoco"] and cfg["provenance"]["device"]
    assert "forward_speed_cm_s" in summary["best_candidate"]
    # validity first, and the best walked again at twice the duration (issue 45)
    assert best["best_valid"] is summary["best_valid"] is True and summary["invalid_best_seeds"] == 0
    assert summary["best_valid_per_seed"] == [True, True]
    walk = best["walk"]
    assert walk["window"]["duration_s"] == pytest.approx(1.0) and walk["rewalk"]["duration_s"] == pytest.approx(2.0)
    assert 0 <= walk["window"]["max_tilt_deg"] <= walk["rewalk"]["max_tilt_deg"] < 180  # degrees
    assert set(walk["rewalk"]["gait"]["duty_factor"]) == set(exp.simulator.robot.foot_geoms)
    assert summary["best_walk"]["rewalk"]["min_height_m"] == walk["rewalk"]["min_height_m"]
    text = runs.report(tmp_path)
    assert "| rewalk | 2 s |" in text and "| foot | duty factor | swing clearance | slip | slip / travel |" in text


@pytest.mark.parametrize("argv,needle", [
    (["run", "rong2010"], "unknown experiment"),
    (["run", "rong2009", "--set", "swarm=3"], "swarm"),
    (["run", "rong2009", "--set", "duration=-2"], "duration"),
    (["run", "rong2009", "--set", "schedule"], "key=value"),
])
def test_cli_bad_input_is_one_line_and_exit_2(argv, needle, capsys):
    assert cli.main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and needle in err[0]


def test_runs_started_in_the_same_second_get_their_own_folders(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    a, b = runs.fresh_folder("rong2009"), runs.fresh_folder("rong2009")
    assert a != b and a.is_dir() and b.is_dir()


#: experiments whose parameter spaces give no unit yet (issue 28 item 4; their paper packages own the
#: spaces): strict xfails, so the test turns into a failure to remove from here once units are added
@pytest.mark.parametrize("name", experiments.available())
def test_every_parameter_of_every_experiment_has_a_unit(name):
    exp = experiments.get(name)
    missing = [n for n, u in results.units_of(exp.problem.space).items() if not u]
    assert not missing, f"{name}: no unit for {', '.join(missing)}"
    assert exp.fitness_unit or exp.fitness_label != "fitness"


def test_fitness_is_printed_with_its_unit_and_enough_digits():
    assert results.format_fitness(-0.0123456, "m") == "-0.012346 m"  # lima's distances, not "-0.01 m"
    assert results.format_fitness(1020.37, "cm/min") == "1020.4 cm/min"
    assert results.format_fitness(float("-inf")) == "-inf"
