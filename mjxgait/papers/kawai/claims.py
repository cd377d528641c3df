"""The kawai claims (§5.1-5.2, Fig. 6), judged per world through the study layer (issue 38).

Every claim is a :class:`mjxgait.study.Claim` with its test fixed here, before the runs that decide
it; :func:`judge_world` judges them on one world's landscape and Fig. 6 bars
(:func:`.landscapes.fig6_tables` output at one landscape index) with :func:`mjxgait.study.judge`. Ties
are ties: a trial-count comparison is a signed-rank or rank-sum test (tied runs drop out or share
ranks), "the fewest" is never a dict-order winner, and the tied-pair claim is judged only where
exactly one release order keeps the optimum's equal pair tied (:func:`tied_pair_orders`, the
optimum's plateau through :func:`mjxgait.study.stats.ties`).

Runs pair by start: HC and every FR-HC order run once from each of the 8 diagonal starts in the same
order (:func:`.landscapes.initial_values`), so a start's FR-HC count pairs with its HC count. PSO runs
are independent samples (rank-sum tests). Every claim requires the world check ``targets`` (the
identification's fitted targets met on that world, :func:`.identify.targets`): on a world that is
not the paper's, the landscape claims are not testable (``../shared/STUDY_RULES.md`` rule 1).
"""

from __future__ import annotations

import numpy as np

from mjxgait.landscape import grid_points
from mjxgait.study import Claim, judge, not_testable, stats

EQUAL_CM = 2.0  # "equal performance": a distance margin, cm (§5.1 "maintaining the high performance")
MUCH_FEWER = 2.0 / 3.0  # "much less trials" (§5.1): at most this fraction
HC_ALL_RATE = 0.8  # "all results of hill-climbing are equivalent to global optimum": more than 80 % (32 runs can show it)
TRAP_RATE = 0.2  # stage-1 PSO "trapped" at -5: more than 20 % of its runs
ORDERS = ("shoulder", "waist", "knee")
#: the pair stage 2 keeps tied under each release order (the third timing is freed)
TIED_PAIR = {"shoulder": (1, 2), "waist": (0, 2), "knee": (0, 1)}
REQUIRES = ("targets",)

CLAIMS = (
    Claim("fr_hc_trials", "Freeze and release needs fewer trials than hill climbing (§5.1, Fig. 6a)",
          "FR-HC − HC distinct timings per start, the three orders pooled", "wilcoxon", "less", effect=0.5,
          requires=REQUIRES),
    Claim("fr_hc_trials_all", "The same, every evaluation counted (26 neighbours per HC iteration, §4)",
          "FR-HC − HC all evaluations per start, the three orders pooled", "wilcoxon", "less", effect=0.5,
          requires=REQUIRES),
    Claim("fr_hc_distance", "... while maintaining the high performance (§5.1)",
          "FR-HC − HC best distance per start, cm", "noninferiority", "greater", EQUAL_CM, effect=0.5, requires=REQUIRES),
    Claim("hc_optimum", "All results of hill climbing are equivalent to the global optimum (§5.1)",
          f"HC and FR-HC runs ending at the landscape's optimum, rate > {HC_ALL_RATE:g}", "binomial", "greater",
          HC_ALL_RATE, requires=REQUIRES),
    Claim("knee_fewest", "Releasing the knee first gives the fewest HC trials (§5.2)",
          "FR-HC knee − the fewer of FR-HC shoulder / waist distinct timings per start", "wilcoxon", "less",
          effect=0.5, requires=REQUIRES),
    Claim("tied_pair_fewest", "The order keeping the optimum's equal pair tied gives the fewest HC trials "
          "(§5.2's reason, generalised)", "that order's distinct timings − the fewer of the other two, per start",
          "wilcoxon", "less", effect=0.5, requires=REQUIRES, source="ours"),
    Claim("fr_pso_trials", "Freeze-and-release PSO needs fewer trials than the existing PSO N = 8 (§5.1)",
          "FR-PSO (three orders pooled) vs existing PSO N = 8 distinct timings per run", "mann_whitney", "less",
          effect=0.5, requires=REQUIRES),
    Claim("fr_pso_distance", "... at nearly the same performance (§5.1)",
          "FR-PSO vs existing PSO N = 8 best distance per run, cm", "mann_whitney", "greater", -EQUAL_CM,
          requires=REQUIRES),
    Claim("fr_pso_variance", "Freeze-and-release PSO has less variance than the existing PSO (§5.1)",
          "absolute deviation from the bar's median distance, FR-PSO vs PSO N = 8 (Brown-Forsythe by ranks)",
          "mann_whitney", "less", requires=REQUIRES),
    Claim("pso_fewer_than_hc/fr", "PSO needs much less trials than the proposed HC (§5.1) — reading A: FR-PSO vs FR-HC",
          f"FR-PSO distinct timings vs {MUCH_FEWER:.2f} x FR-HC's (orders pooled)", "mann_whitney", "less",
          requires=REQUIRES),
    Claim("pso_fewer_than_hc/existing", "PSO needs much less trials than the proposed HC (§5.1) — reading B: "
          "existing PSO N = 8 vs FR-HC", f"PSO N = 8 distinct timings vs {MUCH_FEWER:.2f} x FR-HC's (orders pooled)",
          "mann_whitney", "less", requires=REQUIRES),
    Claim("pso8_short", "PSO with N = 8 falls short of the global optimum (§5.1)",
          "PSO N = 8 best distance − the landscape's optimum, cm", "wilcoxon", "less", -EQUAL_CM, requires=REQUIRES),
    Claim("pso20_matches_hc", "PSO with N = 20 reaches hill climbing's performance (§5.1)",
          "PSO N = 20 vs HC best distance per run, cm", "mann_whitney", "greater", -EQUAL_CM, requires=REQUIRES),
    Claim("pso_trap", "Stage-1 PSO is trapped at t_init = -5 (§5.2)",
          f"stage-1 PSO N = 8 runs ending at t_init = -5, rate > {TRAP_RATE:g}", "binomial", "greater", TRAP_RATE,
          requires=REQUIRES + ("sync_max_at_-5",)),
)
BY_ID = {c.id: c for c in CLAIMS}


def _space():
    import importlib

    return importlib.import_module("mjxgait.papers.kawai.experiment").space()


def optima(table: np.ndarray) -> list[tuple[int, ...]]:
    """Every timing tied at the landscape's maximum (:func:`mjxgait.study.stats.ties`: a plateau is a
    plateau, no first-in-order winner)."""
    points = grid_points(_space())
    return [tuple(int(v) for v in points[int(i)]) for i in stats.ties({i: float(f) for i, f in enumerate(table)})]


def tied_pair_orders(table: np.ndarray) -> list[str]:
    """The release orders whose stage-2 tied pair is equal at **every** optimum of ``table``."""
    opts = optima(table)
    return [k for k, (i, j) in TIED_PAIR.items() if opts and all(x[i] == x[j] for x in opts)]


def _a(bar, field) -> np.ndarray:
    return np.asarray(bar[field], np.float64)


def judge_world(table: np.ndarray, bars: dict, checks: dict, sync_stage: dict | None = None) -> dict:
    """Every claim of :data:`CLAIMS` on one world: ``table`` (512,) its landscape, ``bars``
    ``{label: {field: (runs,) array}}`` its Fig. 6 bars, ``checks`` its world checks by name,
    ``sync_stage`` ``{label: {"t_init": (runs,)}}`` the stage-1 runs (None: the trap claim is not
    testable). A claim whose bars did not run is not testable. Returns ``{claim id: Verdict}`` in
    :data:`CLAIMS` order."""
    best = float(np.max(table))
    out = {}
    hcs = [f"FR-HC {k}" for k in ORDERS]
    pss = [f"FR-PSO {k}" for k in ORDERS]
    needs = {"HC": ["HC"] + hcs, "PSO": ["PSO N=8"] + pss, "both": ["PSO N=8"] + pss + hcs, "N20": ["PSO N=20", "HC"]}
    of = {"fr_hc_trials": "HC", "fr_hc_trials_all": "HC", "fr_hc_distance": "HC", "hc_optimum": "HC", "knee_fewest": "HC",
          "tied_pair_fewest": "HC", "fr_pso_trials": "PSO", "fr_pso_distance": "PSO", "fr_pso_variance": "PSO",
          "pso_fewer_than_hc/fr": "both", "pso_fewer_than_hc/existing": "both", "pso8_short": "PSO", "pso20_matches_hc": "N20"}
    for cid, group in of.items():  # a claim whose bars did not run is not testable (listed, with the bars it lacks)
        lack = [k for k in needs[group] if k not in bars]
        if lack:
            out[cid] = not_testable(BY_ID[cid], f"the bars {lack} were not run")
    if "HC" in bars and all(k in bars for k in hcs):
        hc = bars["HC"]
        for cid, field in (("fr_hc_trials", "evaluations"), ("fr_hc_trials_all", "evaluations_all")):
            out[cid] = judge(BY_ID[cid], np.concatenate([_a(bars[k], field) for k in hcs]),
                             np.tile(_a(hc, field), 3), checks=checks)
        out["fr_hc_distance"] = judge(BY_ID["fr_hc_distance"], np.concatenate([_a(bars[k], "best_f") for k in hcs]),
                                      np.tile(_a(hc, "best_f"), 3), checks=checks)
        found = np.concatenate([_a(bars[k], "best_f") >= best - 1e-4 for k in ["HC"] + hcs])
        out["hc_optimum"] = judge(BY_ID["hc_optimum"], int(found.sum()), found.size, checks=checks)
        ev = {k: _a(bars[f"FR-HC {k}"], "evaluations") for k in ORDERS}
        out["knee_fewest"] = judge(BY_ID["knee_fewest"], ev["knee"], np.minimum(ev["shoulder"], ev["waist"]), checks=checks)
        keep = tied_pair_orders(table)
        c = BY_ID["tied_pair_fewest"]
        if len(keep) != 1:
            out[c.id] = not_testable(c, f"{len(keep)} release orders keep the optimum's equal pair tied "
                                        f"(optima {optima(table)}): the claim needs exactly one")
        else:
            others = [k for k in ORDERS if k != keep[0]]
            out[c.id] = judge(c, ev[keep[0]], np.minimum(*(ev[k] for k in others)), checks=checks, order=keep[0])
    if "PSO N=8" in bars and all(k in bars for k in pss):
        p8 = bars["PSO N=8"]
        fr = {f: np.concatenate([_a(bars[k], f) for k in pss]) for f in ("evaluations", "best_f")}
        out["fr_pso_trials"] = judge(BY_ID["fr_pso_trials"], fr["evaluations"], _a(p8, "evaluations"), checks=checks)
        out["fr_pso_distance"] = judge(BY_ID["fr_pso_distance"], fr["best_f"], _a(p8, "best_f"), checks=checks)
        dev = [np.abs(x - np.median(x)) for x in (fr["best_f"], _a(p8, "best_f"))]
        out["fr_pso_variance"] = judge(BY_ID["fr_pso_variance"], *dev, checks=checks)
        if all(k in bars for k in hcs):
            fr_hc = MUCH_FEWER * np.concatenate([_a(bars[k], "evaluations") for k in hcs])
            out["pso_fewer_than_hc/fr"] = judge(BY_ID["pso_fewer_than_hc/fr"], fr["evaluations"], fr_hc, checks=checks)
            out["pso_fewer_than_hc/existing"] = judge(BY_ID["pso_fewer_than_hc/existing"], _a(p8, "evaluations"), fr_hc,
                                                      checks=checks)
        out["pso8_short"] = judge(BY_ID["pso8_short"], _a(p8, "best_f") - best, checks=checks)
    if "PSO N=20" in bars and "HC" in bars:
        out["pso20_matches_hc"] = judge(BY_ID["pso20_matches_hc"], _a(bars["PSO N=20"], "best_f"), _a(bars["HC"], "best_f"),
                                        checks=checks)
    c = BY_ID["pso_trap"]
    if sync_stage is None or "PSO N=8" not in sync_stage:
        out[c.id] = not_testable(c, "the stage-1 runs were not run")
    else:
        t = np.asarray(sync_stage["PSO N=8"]["t_init"])
        out[c.id] = judge(c, int(np.sum(t == -5)), t.size, checks=checks)
    return {c.id: out[c.id] for c in CLAIMS}


def robust(verdicts: list) -> str:
    """A claim's verdict across worlds: "holds" / "fails" only where every world says so, "not
    testable" where every world is, else "inconclusive" (it depends on the world)."""
    vs = {v.verdict for v in verdicts}
    return vs.pop() if len(vs) == 1 else "inconclusive"


def world_table(per_world: dict) -> str:
    """Markdown: one row per claim, one column per world (``per_world`` ``{world: {claim id:
    Verdict}}``), then the verdict across worlds (:func:`robust`)."""
    worlds = list(per_world)
    ids = [c.id for c in CLAIMS if any(c.id in v for v in per_world.values())]
    short = {"holds": "holds", "fails": "fails", "inconclusive": "inconcl.", "not testable": "n/t"}
    rows = ["| claim | " + " | ".join(worlds) + " | across worlds |", "|:--|" + "--|" * len(worlds) + ":--|"]
    for cid in ids:
        cells = [per_world[w][cid] for w in worlds if cid in per_world[w]]
        rows.append(f"| {cid} | " + " | ".join(short[per_world[w][cid].verdict] if cid in per_world[w] else "—" for w in worlds)
                    + f" | **{robust(cells)}** |")
    return "\n".join(rows)
