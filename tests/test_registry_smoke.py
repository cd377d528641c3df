"""Every registered experiment, end to end at its smoke preset (as MuJoCo Playground's locomotion test walks
its registry): it builds, runs one iteration on the native backend, gives a finite best, and writes a result
folder that ``mjxgait report`` reads. Slow: one native compile per entry."""

import json

import numpy as np
import pytest

from mjxgait import registry, results
from mjxgait import runs as app

ENTRIES = sorted(registry.entries())


@pytest.mark.slow
@pytest.mark.parametrize("name", ENTRIES)
def test_every_registered_experiment_runs_one_iteration_and_reports(name, tmp_path):
    entry = registry.entries()[name]
    exp = registry.get(name, **{**entry.smoke, "backend": "native"})
    assert exp.iterations == entry.smoke.get("iterations", exp.iterations)
    res = exp.run(seeds=1)
    best = float(np.asarray(res.best_f).reshape(-1)[0])
    assert np.isfinite(best), f"{name}: best {best}"
    out = tmp_path / name
    results.write_config(out.mkdir() or out, exp, seeds=1, key=0)
    results.write(exp, res, out, wall_s=0.0, seeds=1, key=0, video=False)
    assert json.loads((out / "summary.json").read_text())["best_fitness"] == pytest.approx(best)
    assert f"# {name} (1 seeds x {exp.iterations} iterations)" in app.report(out)
