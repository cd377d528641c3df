"""The README quotes its sources: the rong2009 page's figures are the committed notebook's, recomputed from the stored
runs; the decisive-preset table is the studies' own walks and measured times."""

import pathlib
import re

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


def _durations_s(text: str) -> list[float]:
    """Every wall time written in ``text`` ("2 h 17 min", "56 min 48 s", "1299 s"), in seconds."""
    pattern = r"(\d+) h(?: (\d+) min)?|(\d+) min(?: (\d+) s)?|(\d+(?:\.\d+)?) s\b"
    return [3600 * float(h or 0) + 60 * float(hm or m or 0) + float(ms or s or 0)
            for h, hm, m, ms, s in re.findall(pattern, text)]


def test_readme_names_each_papers_decisive_preset_with_its_measured_time():
    """The README's decisive-preset table: one row per study, its presets' walks as the study counts them, and each
    preset's time one of those in its ``timings`` record (to the minute); a time over the study rules' two hours
    says so."""
    from mjxgait.study import paper

    readme = (ROOT / "README.md").read_text()
    table = readme.split("**Each paper's decisive CPU preset**")[1].split("\n\n")[1]
    rows = {r.split("|")[1].strip(): r.split("|")[2:5] for r in table.splitlines()[2:]}
    studies = paper.studies()
    assert sorted(rows) == sorted(studies)
    for name, (presets, walks, time) in rows.items():
        budgets = presets.split("`")[1::2]
        assert [f"{studies[name].walks(b):,}".replace(",", " ") for b in budgets] == walks.strip().split(", "), name
        readme_s = _durations_s(time)
        for b in budgets:
            record = _durations_s(studies[name].timings[b])
            assert any(abs(r - t) < 60 for r in record for t in readme_s), (name, b)
        assert max(readme_s) <= 2 * 3600 or "over" in time, name
