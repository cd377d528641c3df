"""Do the backends and the batch compositions agree on a study folder's bests? (issue 40, item 5).

One walk of a set on the edge of falling does not reproduce: on MJX the -45 deg best scored 149.5 cm in a batch of 5
and 126.1 alone, and MJX and native differed by 75 cm at 90 deg. So an agreement claim reads a spread, not one walk:
each direction's reported best (:func:`.records.reported_best`) and ``perturbations`` copies moved by N(0, ``frac`` x
range) (:func:`.evaluation.perturb`, 1 % by default) are walked noise-free

* on each backend (``native``, ``mjx``),
* in two batch compositions: ``alone`` (one rollout per set, a batch of one) and ``batch`` (every direction's sets
  in one rollout, each set among the other directions' sets).

Per direction :func:`agreement_summary` gives the median and IQR of the backend difference (MJX - native, paired by
set and composition) and of the composition difference (alone - batch, per backend), and calls a direction a
**different world** when the median backend difference exceeds what the composition alone moves a walk on one
backend (:func:`different_world`). The walk count is ``2 x 2 x directions x (1 + perturbations)``; the ``alone``
walks are one rollout each (the composition under test), the only Python loop over sets here.
"""

from __future__ import annotations

import time

import jax
import numpy as np

from mjxgait import robots
from mjxgait.papers.niehaus2007.evaluation import perturb
from mjxgait.papers.niehaus2007.experiment import walk_evaluate, walk_simulator, walk_vector
from mjxgait.papers.niehaus2007.records import reported_best, run_margin

BACKENDS = ("native", "mjx")
COMPOSITIONS = ("alone", "batch")
TOLERANCE_CM = 2.0
"""A backend difference this small is agreement whatever the spread: issue 40's robust sets (0, 180, -135 deg)
agreed within 2 cm between backends."""


def agreement_sets(runs: dict, key, perturbations: int = 10, frac: float = 0.01) -> dict[float, np.ndarray]:
    """``{direction: (1 + perturbations, 24) walk vectors}``: the direction's reported best first, then its perturbed
    copies (key ``fold_in(key, index of the direction)``), at the step margin the runs used."""
    out = {}
    for i, d in enumerate(float(d) for d in runs["directions"]):
        best = reported_best(runs, d)
        sets = np.concatenate([best[None], perturb(jax.random.fold_in(key, i), best, perturbations, frac)])
        out[d] = np.asarray(walk_vector(sets, d, run_margin(runs, d)), np.float32)
    return out


def walk_compositions(simulator, sets: dict[float, np.ndarray]) -> tuple[dict, dict]:
    """Noise-free fitness of ``sets`` on ``simulator``: ``({"alone": {direction: (n,)}, "batch": {...}}, walls s)``.
    ``alone``: each set its own rollout; ``batch``: every direction's sets in one rollout."""
    walk = jax.jit(lambda w: walk_evaluate(simulator, jax.random.PRNGKey(0), w, 0.0))
    t0 = time.perf_counter()
    alone = {d: np.concatenate([np.asarray(walk(w[None])) for w in x]) for d, x in sets.items()}
    t1 = time.perf_counter()
    f = np.asarray(walk(np.concatenate(list(sets.values()))))
    t2 = time.perf_counter()
    ends = np.cumsum([len(x) for x in sets.values()])
    batch = {d: part for d, part in zip(sets, np.split(f, ends[:-1]))}
    return {"alone": alone, "batch": batch}, {"alone": t1 - t0, "batch": t2 - t1}


def agreement(runs: dict, key: int = 0, perturbations: int = 10, frac: float = 0.01, duration: float | None = None,
              backends: tuple[str, ...] = BACKENDS, log=print) -> dict:
    """Every set of :func:`agreement_sets` walked on each of ``backends`` in both compositions (``duration`` s walks;
    None: the runs'). Returns ``{"scores": {backend: {composition: {direction: (n,) cm}}}, "walls": {backend:
    {composition: s}}, "duration", "perturbations", "frac"}`` (NaN where a walk blew up)."""
    sets = agreement_sets(runs, jax.random.PRNGKey(key), perturbations, frac)
    duration = float(runs["duration"]) if duration is None else float(duration)
    robot = robots.load("kondo_khr1")
    scores, walls = {}, {}
    for b in backends:
        scores[b], walls[b] = walk_compositions(walk_simulator(robot, duration, b), sets)
        log(f"agreement: {b}: {sum(len(x) for x in sets.values())} sets alone in {walls[b]['alone']:.1f} s, in one "
            f"batch in {walls[b]['batch']:.1f} s ({duration:g} s walks)")
    return dict(scores=scores, walls=walls, duration=duration, perturbations=perturbations, frac=frac)


def _spread(v) -> dict:
    v = np.asarray(v, np.float64)
    v = v[np.isfinite(v)]
    if not v.size:
        return dict(median=np.nan, q1=np.nan, q3=np.nan, n=0)
    q1, med, q3 = np.percentile(v, [25, 50, 75])
    return dict(median=float(med), q1=float(q1), q3=float(q3), n=int(v.size))


def different_world(backend_diff, within_diffs, tol: float = TOLERANCE_CM) -> bool:
    """A different world: the median |backend difference| exceeds both ``tol`` cm and the 75th percentile of the
    |composition differences| on one backend (what merely walking in another batch moves these sets)."""
    b = np.abs(np.asarray(backend_diff, np.float64))
    w = np.abs(np.asarray(within_diffs, np.float64))
    b, w = b[np.isfinite(b)], w[np.isfinite(w)]
    if not b.size:
        return False
    within = float(np.percentile(w, 75)) if w.size else 0.0
    return bool(np.median(b) > max(tol, within))


def agreement_summary(res: dict, tol: float = TOLERANCE_CM) -> dict:
    """Per direction: ``backend`` (MJX - native over both compositions, paired by set), ``backend_<composition>``,
    ``within_<backend>`` (alone - batch), ``scores_<backend>`` (the sets' scores in the batch; their spread is the
    1 % neighbourhood's), each a median / IQR dict, and ``different_world`` (:func:`different_world`)."""
    s = res["scores"]
    first, other = (list(s) + [None])[:2]
    out = {}
    for d in s[first]["alone"]:
        row = {f"within_{b}": _spread(s[b]["alone"][d] - s[b]["batch"][d]) for b in s}
        row.update({f"scores_{b}": _spread(s[b]["batch"][d]) for b in s})
        if other is not None:
            diffs = {c: s[other][c][d] - s[first][c][d] for c in COMPOSITIONS}
            row.update({f"backend_{c}": _spread(v) for c, v in diffs.items()})
            both = np.concatenate(list(diffs.values()))
            within = np.concatenate([s[b]["alone"][d] - s[b]["batch"][d] for b in s])
            row.update(backend=_spread(both), different_world=different_world(both, within, tol))
        out[d] = row
    return out


def agreement_markdown(summary: dict, backends: tuple[str, str] = BACKENDS) -> str:
    """The agreement table: per direction the backend difference, the composition differences per backend, the
    scores' spread on each backend (median [IQR], cm) and whether it is a different world."""
    def cell(x):
        return "—" if not x["n"] else f"{x['median']:+.1f} [{x['q1']:+.1f}, {x['q3']:+.1f}]"

    a, b = backends
    rows = [f"| direction | {b} − {a}: both | alone | batch | alone − batch: {a} | {b} | scores {a} | scores {b} | "
            "different world |", "|---|---|---|---|---|---|---|---|---|"]
    for d, r in summary.items():
        rows.append(f"| {d:g}° | {cell(r['backend'])} | {cell(r['backend_alone'])} | {cell(r['backend_batch'])} | "
                    f"{cell(r[f'within_{a}'])} | {cell(r[f'within_{b}'])} | {cell(r[f'scores_{a}'])} | "
                    f"{cell(r[f'scores_{b}'])} | {'**yes**' if r['different_world'] else 'no'} |")
    return "\n".join(rows)


def different_worlds(summary: dict) -> list[float]:
    """The directions :func:`agreement_summary` calls different worlds."""
    return [d for d, r in summary.items() if r.get("different_world")]
