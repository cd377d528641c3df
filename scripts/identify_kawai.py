"""Identify the kawai throw's unknown constants from what the paper prints (issue 38, item 1).

    PYTHONPATH=. python scripts/identify_kawai.py            # every phase not done yet, in turn
    PYTHONPATH=. python scripts/identify_kawai.py search     # one phase: search | confirm | worlds | fig6

Phases (each resumable: it appends to ``build/kawai_identify/log.jsonl`` and skips what is there):

* ``search``: random worlds within :data:`mjxgait.papers.kawai.gait.WORLD_BOUNDS` (and the hands'
  friction), then local rounds around the best, each world screened at
  :func:`~mjxgait.papers.kawai.identify.screen_points` (one noiseless throw per timing, many worlds
  per batched rollout) and scored by :func:`~mjxgait.papers.kawai.identify.loss` (the fitted
  targets only);
* ``confirm``: the best screened worlds thrown at all 512 timings (noiseless): the fitted targets
  (:func:`~mjxgait.papers.kawai.identify.targets`) and the held-out synchronised-curve check; the
  chosen world is the confirmed one of least full-landscape loss;
* ``worlds``: the chosen world and the worlds spanning its uncertainty
  (:func:`~mjxgait.papers.kawai.identify.uncertainty_worlds`), each a landscape of 512 timings x 2
  trials with 1 deg servo noise (the paper's objective), falls before/after landing per throw;
* ``fig6``: every Fig. 6 bar on each world's landscape, and the verdicts per world.

The result is ``mjxgait/papers/kawai/identified.json`` (the chosen constants, each target's and
held-out check's value, per-world landscapes' summaries and verdicts); the worlds' throws (distance,
fell, fall time, landed, landing time per timing and trial) and Fig. 6 runs are stored in
``notebooks/kawai_worlds.npz`` (``worlds/<field>``, ``bars/<bar>/<field>``, ``sync_stage/...``).
"""

from __future__ import annotations

import importlib
import json
import pathlib
import sys
import time

import jax
import numpy as np

from mjxgait.landscape import grid_points
from mjxgait.papers.kawai import KawaiConfig, analysis, gait, identify, landscapes

ex = importlib.import_module("mjxgait.papers.kawai.experiment")

ROOT = pathlib.Path(__file__).resolve().parents[1]
WORK = ROOT / "build" / "kawai_identify"
LOG = WORK / "log.jsonl"
RESULT = ROOT / "mjxgait" / "papers" / "kawai" / "identified.json"
STORED = ROOT / "notebooks" / "kawai_worlds.npz"  # the worlds' landscapes (every throw, its falls) and Fig. 6 runs
PHASES = ("search", "confirm", "refine", "confirm_noisy", "worlds", "fig6")
RANDOM_WORLDS = 192  # phase search: random worlds (batches of BATCH)
LOCAL_ROUNDS = 16  # then this many rounds of BATCH worlds around the best so far
BATCH = 16
LOCAL_SCALE = (0.12, 0.03)  # Gaussian step, fraction of each range, from the first round to the last
CONFIRM = 6  # screened worlds of least loss confirmed on the full landscape
CONFIRM_MEETING = 24  # and screened worlds that met every target, fewest screened falls first
SEED = 38
REFINE_ROUNDS = 10  # phase refine: rounds of BATCH worlds screened with 2 noisy trials
CONFIRM_NOISY = 12  # refined worlds thrown at all 512 timings x 2 noisy trials


def log(rec: dict) -> None:
    WORK.mkdir(parents=True, exist_ok=True)
    with LOG.open("a") as f:
        f.write(json.dumps(rec) + "\n")
    print(json.dumps({k: v for k, v in rec.items() if k not in ("world", "rows")})[:300], flush=True)


def records(kind: str) -> list[dict]:
    if not LOG.exists():
        return []
    return [r for r in map(json.loads, LOG.read_text().splitlines()) if r["kind"] == kind]


def simulator():
    return ex.world_simulator(KawaiConfig(backend="native"))


def phase_search() -> None:
    sim_, pts = simulator(), identify.screen_points()
    done = records("screen")
    key = jax.random.PRNGKey(SEED)
    n_random = RANDOM_WORLDS // BATCH
    for b in range(n_random + LOCAL_ROUNDS):
        if any(r["batch"] == b for r in done):
            continue
        kb = jax.random.fold_in(key, b)
        if b < n_random:
            worlds = identify.sample_worlds(kb, BATCH)
        else:
            ranked = sorted(done, key=lambda r: r["loss"])[:4]
            frac = (b - n_random) / max(LOCAL_ROUNDS - 1, 1)
            scale = LOCAL_SCALE[0] * (LOCAL_SCALE[1] / LOCAL_SCALE[0]) ** frac
            worlds = np.concatenate([identify.perturb(jax.random.fold_in(kb, j), np.asarray(r["rows"]), BATCH // len(ranked), scale)
                                     for j, r in enumerate(ranked)])
        t0 = time.time()
        th = identify.throw(sim_, worlds, pts)
        d, fa = th["distance"][..., 0], identify.falls(th)["after"]
        lo, meets = identify.loss(pts, d, fa)
        at = int(np.flatnonzero(np.all(pts == np.asarray(identify.TARGET_OPTIMUM), axis=1))[0])
        wall = time.time() - t0
        for w, l_, m_, dd, f_ in zip(worlds, lo, meets, d, fa):
            rec = {"kind": "screen", "batch": b, "loss": float(l_), "meets": bool(m_), "rows": [float(v) for v in w],
                   "at_optimum_cm": float(dd[at]), "screen_argmax": [int(v) for v in pts[int(np.argmax(dd))]],
                   "falls_after": float(f_), "wall_s": wall}
            done.append(rec)
            log(rec)


def phase_refine() -> None:
    """Local rounds screened as the landscape is scored: 2 trials with 1 deg servo noise per timing
    (the noiseless screen under-counts the falls a noisy landscape shows), around the screened worlds
    that met every target, fewest falls first, and then around the best refined ones."""
    sim_, pts = simulator(), identify.screen_points()
    done = records("refine")
    seeds = sorted((r for r in records("screen") if r["meets"]), key=lambda r: (r["falls_after"], r["loss"]))[:4]
    if not seeds:
        raise SystemExit("run phase 'search' first (no screened world met the targets)")
    key = jax.random.PRNGKey(SEED + 2)
    at = int(np.flatnonzero(np.all(pts == np.asarray(identify.TARGET_OPTIMUM), axis=1))[0])
    for b in range(REFINE_ROUNDS):
        if any(r["batch"] == b for r in done):
            continue
        kb = jax.random.fold_in(key, b)
        ranked = (sorted(done, key=lambda r: r["loss"])[:2] + seeds[:2]) if done else seeds
        scale = LOCAL_SCALE[1] * 2 ** (1 - 2 * b / max(REFINE_ROUNDS - 1, 1))
        parts = [identify.perturb(jax.random.fold_in(kb, j), np.asarray(r["rows"]), BATCH // len(ranked), scale)
                 for j, r in enumerate(ranked)]
        if b == 0:  # the seeds themselves first, screened noisily
            parts.insert(0, np.array([r["rows"] for r in ranked]))
        worlds = np.concatenate(parts)[:BATCH]
        t0 = time.time()
        th = identify.throw(sim_, worlds, pts, trials=2, noise_deg=1.0, key=jax.random.fold_in(kb, 99))
        d, fa = th["distance"].mean(-1), identify.falls(th)["after"]
        lo, meets = identify.loss(pts, d, fa)
        wall = time.time() - t0
        for w, l_, m_, dd, f_ in zip(worlds, lo, meets, d, fa):
            rec = {"kind": "refine", "batch": b, "loss": float(l_), "meets": bool(m_), "rows": [float(v) for v in w],
                   "at_optimum_cm": float(dd[at]), "screen_argmax": [int(v) for v in pts[int(np.argmax(dd))]],
                   "falls_after": float(f_), "wall_s": wall}
            done.append(rec)
            log(rec)


def phase_confirm_noisy() -> None:
    """The refined worlds that met every target (fewest falls first) on the full landscape as it is
    scored: 512 timings x 2 trials with 1 deg servo noise."""
    refined = sorted((r for r in records("refine") if r["meets"]), key=lambda r: (r["falls_after"], r["loss"]))
    have = {tuple(r["rows"]) for r in records("confirm_noisy")}
    todo = [r for r in refined[:CONFIRM_NOISY] if tuple(r["rows"]) not in have]
    if not todo:
        return
    pts = grid_points(ex.space())
    t0 = time.time()
    th = identify.throw(simulator(), np.array([r["rows"] for r in todo]), pts, trials=2, noise_deg=1.0,
                        key=jax.random.PRNGKey(SEED + 3))
    fa = identify.falls(th)
    for r, d, a, bf in zip(todo, th["distance"].mean(-1), fa["after"], fa["before"]):
        lo, _ = identify.loss(pts, d[None], np.array([a]))
        log({"kind": "confirm_noisy", "rows": r["rows"], "screen_loss": r["loss"], "loss": float(lo[0]),
             "targets": identify.targets(d, float(a)), "falls_before": float(bf), "held_out": analysis.held_out(d),
             "wall_s": time.time() - t0})


def phase_confirm() -> None:
    screened = sorted(records("screen"), key=lambda r: r["loss"])
    if not screened:
        raise SystemExit("run phase 'search' first")
    confirmed = records("confirm")
    have = {tuple(r["rows"]) for r in confirmed}
    # the best by loss, then the screened worlds that met every target, fewest falls first (the
    # screen's 53 timings under-count the falls of the full landscape)
    meets = sorted((r for r in screened if r["meets"]), key=lambda r: (r["falls_after"], r["loss"]))
    pick = list({tuple(r["rows"]): r for r in screened[:CONFIRM] + meets[:CONFIRM_MEETING]}.values())
    todo = [r for r in pick if tuple(r["rows"]) not in have]
    if todo:
        pts = grid_points(ex.space())
        t0 = time.time()
        th = identify.throw(simulator(), np.array([r["rows"] for r in todo]), pts)
        fa = identify.falls(th)
        for r, d, a, bf in zip(todo, th["distance"][..., 0], fa["after"], fa["before"]):
            lo, _ = identify.loss(pts, d[None], np.array([a]))
            rec = {"kind": "confirm", "rows": r["rows"], "screen_loss": r["loss"], "loss": float(lo[0]),
                   "targets": identify.targets(d, float(a)), "falls_before": float(bf), "held_out": analysis.held_out(d),
                   "wall_s": time.time() - t0}
            log(rec)


def chosen() -> dict:
    confirmed = records("confirm_noisy") or records("confirm")
    if not confirmed:
        raise SystemExit("run phase 'confirm' first")
    return min(confirmed, key=lambda r: (not r["targets"]["met"], r["loss"]))


def phase_worlds() -> None:
    best = chosen()
    worlds = identify.uncertainty_worlds(identify.as_dict(best["rows"]))
    path = WORK / "worlds.npz"
    if path.exists():
        return
    pts = grid_points(ex.space())
    t0 = time.time()
    th = identify.throw(simulator(), np.stack(list(worlds.values())), pts, trials=2, noise_deg=1.0,
                        key=jax.random.PRNGKey(SEED + 1))
    np.savez(path, names=np.array(list(worlds)), rows=np.stack(list(worlds.values())), points=pts, **th)
    log({"kind": "worlds", "names": list(worlds), "wall_s": time.time() - t0})


def phase_fig6() -> None:
    if (WORK / "fig6.npz").exists():
        return
    w = np.load(WORK / "worlds.npz")
    tables = w["distance"].mean(-1)
    t0 = time.time()
    key = jax.random.PRNGKey(landscapes.KEY_SEED)
    res = landscapes.fig6_tables(tables, key=jax.random.fold_in(key, 3))
    sync = landscapes.run_sync_stage(tables, jax.random.fold_in(key, 4), iterations=40, pso_runs=10)
    np.savez(WORK / "fig6.npz", **{f"bars/{lab}/{f}": a for lab, v in res.items() for f, a in v.items()},
             **{f"sync_stage/{lab}/{f}": a for lab, v in sync.items() for f, a in v.items()})
    log({"kind": "fig6", "wall_s": time.time() - t0})


def world_verdicts(waive_falls: bool = False) -> dict:
    """{world: {claim id: Verdict}} from the worlds' landscapes and Fig. 6 runs; ``waive_falls``:
    the world check ``targets`` without its fall target (a conditional table, not verdicts)."""
    from mjxgait.papers.kawai import claims

    w, r = np.load(WORK / "worlds.npz"), dict(np.load(WORK / "fig6.npz"))
    fa = identify.falls({k: w[k] for k in ("fell", "fall_time", "landed", "landing_time")})
    bars, sync = analysis.group(r, "bars"), analysis.group(r, "sync_stage")
    out = {}
    for i, name in enumerate(w["names"]):
        table = w["distance"][i].mean(-1)
        tg = identify.targets(table, float(fa["after"][i]))
        checks = {"targets": tg["argmax_near"] and tg["at_optimum_ok"] if waive_falls else tg["met"],
                  "sync_max_at_-5": -5 in analysis.local_maxima(analysis.sync_curve(analysis.grid(table)))}
        out[str(name)] = claims.judge_world(table, {k: {f: a[i] for f, a in v.items()} for k, v in bars.items()}, checks,
                                            {k: {f: a[i] for f, a in v.items()} for k, v in sync.items()})
    return out


def write_result() -> None:
    out = {"source": "identified from Fig. 5/6 and §5.2 of Kawai et al. (2012) by scripts/identify_kawai.py (issue 38)",
           "fitted_targets": {"argmax_near": list(identify.TARGET_OPTIMUM), "at_optimum_cm": [identify.TARGET_CM, identify.TARGET_TOL_CM],
                              "max_falls_after_landing": identify.MAX_FALLS_AFTER_LANDING},
           "held_out": {"sync_maxima": list(identify.PAPER_SYNC_MAXIMA), "fig6_orderings": "see verdicts"},
           "bounds": {**{k: list(v) for k, v in gait.WORLD_BOUNDS.items()}, "hand_friction": list(identify.HAND_FRICTION_BOUNDS)},
           "screened_worlds": len(records("screen")), "screened_meeting_targets": sum(r["meets"] for r in records("screen"))}
    if records("confirm"):
        best = chosen()
        kind = "confirm_noisy" if records("confirm_noisy") else "confirm"
        met = [r for r in records(kind) if r["targets"]["met"]] or [best]
        out |= {"constants": identify.as_dict(best["rows"]), "targets": best["targets"], "held_out_check": best["held_out"],
                "falls_before_landing": best["falls_before"],
                "met_range": {k: [min(identify.as_dict(r["rows"])[k] for r in met), max(identify.as_dict(r["rows"])[k] for r in met)]
                              for k in identify.as_dict(best["rows"])},
                "confirmed_on": ("512 timings x 2 trials, 1 deg servo noise" if kind == "confirm_noisy" else "512 timings, noiseless"),
                "refined_worlds": len(records("refine")), "refined_meeting_targets": sum(r["meets"] for r in records("refine")),
                "confirmed_meeting_targets": sum(r["targets"]["met"] for r in records(kind)), "confirmed": [
                    {"constants": identify.as_dict(r["rows"]), "loss": r["loss"], "targets": r["targets"]} for r in records(kind)]}
    if records("confirm_noisy") and records("confirm"):  # the noiseless fit, beside the noisy one
        quiet = min(records("confirm"), key=lambda r: (not r["targets"]["met"], r["loss"]))
        out["noiseless_fit"] = {"constants": identify.as_dict(quiet["rows"]), "targets": quiet["targets"],
                                "held_out": quiet["held_out"], "met": sum(r["targets"]["met"] for r in records("confirm")),
                                "of": len(records("confirm"))}
        old = WORK / "worlds_noiseless_fit.npz"  # the worlds phase once run on the noiseless fit
        if old.exists():
            w0 = np.load(old)
            if np.allclose(w0["rows"][0], quiet["rows"]):
                out["noiseless_fit"]["noisy_falls_after_landing"] = float(identify.falls(
                    {k: w0[k][:1] for k in ("fell", "fall_time", "landed", "landing_time")})["after"][0])
                out["noiseless_fit"]["noisy_at_optimum_cm"] = float(identify.targets(w0["distance"][0].mean(-1), 0.0)["at_optimum_cm"])
    if (WORK / "worlds.npz").exists():
        w = np.load(WORK / "worlds.npz")
        fa = identify.falls({k: w[k] for k in ("fell", "fall_time", "landed", "landing_time")})
        out["worlds"] = {}
        for i, name in enumerate(w["names"]):
            f = w["distance"][i].mean(-1)
            out["worlds"][str(name)] = {"constants": identify.as_dict(w["rows"][i]),
                                        "targets": identify.targets(f, float(fa["after"][i])),
                                        "falls_before_landing": float(fa["before"][i]), "held_out": identify.held_out(f)}
    if (WORK / "fig6.npz").exists():
        from mjxgait.papers.kawai import claims

        per = world_verdicts()
        out["verdicts"] = {name: {cid: {"verdict": v.verdict, "why": v.why} for cid, v in vs.items()} for name, vs in per.items()}
        out["verdicts_across_worlds"] = {c.id: claims.robust([vs[c.id] for vs in per.values() if c.id in vs])
                                         for c in claims.CLAIMS if any(c.id in vs for vs in per.values())}
        (WORK / "verdicts.md").write_text(claims.world_table(per) + "\n")
        cond = world_verdicts(waive_falls=True)
        out["conditional_verdicts_falls_waived"] = {name: {cid: {"verdict": v.verdict, "why": v.why} for cid, v in vs.items()}
                                                    for name, vs in cond.items()}
        out["conditional_across_worlds"] = {c.id: claims.robust([vs[c.id] for vs in cond.values() if c.id in vs])
                                            for c in claims.CLAIMS if any(c.id in vs for vs in cond.values())}
    if (WORK / "worlds.npz").exists() and (WORK / "fig6.npz").exists():  # the worlds' throws (falls per throw) and runs
        np.savez_compressed(STORED, **{f"worlds/{k}": v for k, v in np.load(WORK / "worlds.npz").items()},
                            **dict(np.load(WORK / "fig6.npz")))
        out["stored"] = str(STORED.relative_to(ROOT))
    RESULT.write_text(json.dumps(out, indent=1) + "\n")
    print(f"-> {RESULT}")


def main(argv: list[str]) -> None:
    phases = argv or list(PHASES)
    unknown = set(phases) - set(PHASES) - {"result"}
    if unknown:
        raise SystemExit(f"unknown phases {sorted(unknown)}; choose from {PHASES} (or 'result')")
    for p in phases:
        if p != "result":
            t0 = time.time()
            globals()[f"phase_{p}"]()
            print(f"phase {p}: {time.time() - t0:.0f} s", flush=True)
        write_result()


if __name__ == "__main__":
    main(sys.argv[1:])
