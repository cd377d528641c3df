"""The rong2009 page's figures (docs/papers/rong2009.md) are the committed notebook's: recomputed from the stored runs."""

import pathlib

import numpy as np
from docs_text import page

ROOT = pathlib.Path(__file__).resolve().parent.parent


def test_readme_rong2009_table_matches_the_stored_runs():
    readme = page("papers/rong2009")
    from mjxgait.papers.rong2009 import study

    runs = study.load_runs(ROOT / "notebooks" / "rong2009")
    arms, seeds, iterations = runs.arms, runs.seeds, runs.iterations
    best_f = np.stack([runs.best_f[a] for a in arms])
    assert f"3 arms × {seeds} seeds × {iterations} iterations" in readme
    for p, arm in enumerate(arms):
        f = best_f[p]
        row = f"{np.median(f):.2f} cm/s ({np.percentile(f, 25):.2f}–{np.percentile(f, 75):.2f}) | {f.max():.2f} cm/s"
        assert row in readme, (arm, row)
    assert f"median swarm mean {np.median(runs.history['eq7']['mean'][:, 0]):.2f} cm/s" in readme
    d = best_f[arms.index("eq8")] - best_f[arms.index("eq7")]
    assert f"f8 − f7 = {np.median(d):+.2f} cm/s" in readme


def test_readme_rong2009_verdicts_are_the_studys():
    from mjxgait.papers.rong2009 import study

    readme = page("papers/rong2009")
    for v in study.verdicts(study.load_runs(ROOT / "notebooks" / "rong2009")):
        assert f"({v.claim.id}) {v.claim.paper_text}: {v.verdict}" in " ".join(readme.split()), v.claim.id
