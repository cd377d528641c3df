"""Identifying the throw's unknown constants from what Kawai et al. print (issue 38).

The paper gives the timings' grid, the optimum (t_s, t_w, t_k) = (-1, -1, 1) at 59 cm (§5.2, Fig. 5/7)
and a real robot that made 1 024 throws; it gives no release instant, motor delay, ramp or joint
trajectory. Those are the constants of :data:`.gait.WORLD_FIELDS` (and the hands' friction on the
ball, :data:`HAND_FRICTION_BOUNDS`). They are **fitted** on three targets only:

* the argmax within one grid step of (-1, -1, 1) in each DoF;
* f(-1, -1, 1) = 59 ± 5 cm;
* at most 10 % of throws falling after the ball has landed (a robot that threw 1 024 times stood).

The synchronised curve's maxima (-1 and -5, §5.2, Fig. 7a) and Fig. 6's orderings are **held out**:
never in the loss, reported as checks (:func:`.analysis.held_out`).

Cheap screening: a world is first thrown at :func:`screen_points` only (the 27 timings around the
paper's optimum and a coarse 3 x 3 x 3 grid of the rest, one noiseless throw each); only the best
screened worlds get the full 512-point landscape (:func:`targets`). Many worlds go through one
batched rollout (their constants ride in the parameter vector, :func:`.gait.throw_command`).
"""

from __future__ import annotations

import itertools

import jax
import jax.numpy as jnp
import numpy as np

from mjxgait.landscape import grid_points
from mjxgait.papers.kawai import fitness, gait
from mjxgait.papers.kawai.world import (HAND_FRICTION_AS_BUILT, HAND_FRICTION_BOUNDS, RESULT_FILE,  # noqa: F401
                                        identified_world, with_hand_friction)

TARGET_OPTIMUM = (-1, -1, 1)  # §5.2, Fig. 7b
TARGET_CM = 59.0  # §5.2
TARGET_TOL_CM = 5.0  # the tolerance
MAX_FALLS_AFTER_LANDING = 0.10
#: the held-out synchronised curve's maxima (§5.2, Fig. 7a)
PAPER_SYNC_MAXIMA = (-1, -5)


def screen_points() -> np.ndarray:
    """The timings a world is screened at: the 27 within one step of (-1, -1, 1) (where the argmax
    must lie), then a coarse grid {-5, -2, 1}^3 of the rest (rivals elsewhere), without repeats."""
    near = [tuple(TARGET_OPTIMUM[i] + d[i] for i in range(3)) for d in itertools.product((-1, 0, 1), repeat=3)]
    far = [p for p in itertools.product((-5, -2, 1), repeat=3) if p not in near]
    return np.asarray(near + far, np.float32)


def near_mask(points) -> np.ndarray:
    """Which timings lie within one grid step of (-1, -1, 1) in each DoF."""
    return np.all(np.abs(np.asarray(points) - np.asarray(TARGET_OPTIMUM)) <= 1, axis=-1)


def sample_worlds(key: jax.Array, n: int) -> np.ndarray:
    """``n`` worlds drawn uniformly within :data:`.gait.WORLD_BOUNDS` and :data:`HAND_FRICTION_BOUNDS`:
    (n, 11) = world vector then hand friction."""
    lo = np.array([gait.WORLD_BOUNDS[k][0] for k in gait.WORLD_FIELDS] + [HAND_FRICTION_BOUNDS[0]])
    hi = np.array([gait.WORLD_BOUNDS[k][1] for k in gait.WORLD_FIELDS] + [HAND_FRICTION_BOUNDS[1]])
    return lo + (hi - lo) * np.asarray(jax.random.uniform(key, (n, len(lo))), np.float64)


def perturb(key: jax.Array, centre: np.ndarray, n: int, scale: float) -> np.ndarray:
    """``n`` worlds around ``centre`` (11,): Gaussian steps of ``scale`` x each constant's range,
    clipped into the bounds (the local stage of the search)."""
    lo = np.array([gait.WORLD_BOUNDS[k][0] for k in gait.WORLD_FIELDS] + [HAND_FRICTION_BOUNDS[0]])
    hi = np.array([gait.WORLD_BOUNDS[k][1] for k in gait.WORLD_FIELDS] + [HAND_FRICTION_BOUNDS[1]])
    step = scale * (hi - lo) * np.asarray(jax.random.normal(key, (n, len(lo))), np.float64)
    return np.clip(centre[None] + step, lo, hi)


def as_dict(row) -> dict:
    """An (11,) world row as ``{constant: value}`` (the world vector's fields, then ``hand_friction``)."""
    row = np.asarray(row, np.float64)
    return {**{k: float(v) for k, v in zip(gait.WORLD_FIELDS, row[:len(gait.WORLD_FIELDS)])}, "hand_friction": float(row[-1])}


def _hand_friction_variant(model, friction: np.ndarray) -> np.ndarray:
    hands = [model.geom("l_hand").id, model.geom("r_hand").id]
    f = np.broadcast_to(np.asarray(model.geom_friction), (len(friction),) + model.geom_friction.shape).copy()
    f[:, hands, 0] = np.asarray(friction)[:, None]
    return f


def throw(simulator_, worlds: np.ndarray, points: np.ndarray, *, trials: int = 1, noise_deg: float = 0.0,
          key: jax.Array | None = None) -> dict:
    """Every world of ``worlds`` (W, 11) thrown at every timing of ``points`` (P, 3), ``trials``
    times each (servo offset noise ``noise_deg`` per trial), in ONE batched rollout of
    ``simulator_`` (:func:`.experiment.world_simulator`).

    Returns ``{"distance" (cm), "fell", "fall_time", "landed", "landing_time"}``, each (W, P, trials);
    a throw *falls after landing* when ``fell & landed & fall_time > landing_time``."""
    worlds, points = np.atleast_2d(np.asarray(worlds, np.float64)), np.asarray(points, np.float32)
    for w in worlds:
        gait.world_vector(dict(zip(gait.WORLD_FIELDS, w[:-1])))  # refuses constants outside their bounds
        if not HAND_FRICTION_BOUNDS[0] - 1e-9 <= w[-1] <= HAND_FRICTION_BOUNDS[1] + 1e-9:
            raise ValueError(f"kawai hand friction {w[-1]!r} is outside {HAND_FRICTION_BOUNDS}")
    n_w, n_p = len(worlds), len(points)
    rows = np.concatenate([np.repeat(np.tile(points, (n_w, 1)), trials, 0),
                           np.repeat(worlds[:, :-1], n_p * trials, 0)], axis=1)
    m = simulator_.robot.model
    variants = {"geom_friction": jnp.asarray(_hand_friction_variant(m, np.repeat(worlds[:, -1], n_p * trials)), jnp.float32)}
    if noise_deg > 0:
        key = jax.random.PRNGKey(0) if key is None else key
        variants["ctrl_offset"] = np.deg2rad(noise_deg) * jax.random.normal(key, (len(rows), m.nu), jnp.float32)
    s = simulator_.rollout(jnp.asarray(rows, jnp.float32), variants=variants)
    ms = np.asarray(s.measures["ball_landing"])
    shape = (n_w, n_p, trials)
    return {"distance": np.asarray(fitness.throw_distance(s)).reshape(shape), "fell": np.asarray(s.fallen).reshape(shape),
            "fall_time": np.asarray(s.fall_time).reshape(shape), "landed": (ms[:, 1] > 0.5).reshape(shape),
            "landing_time": ms[:, 2].reshape(shape)}


def falls(thrown: dict) -> dict:
    """Per world: the share of throws in which the robot fell before / after the ball's first landing
    (a fall with no landing counts as before)."""
    fell, landed = np.asarray(thrown["fell"]), np.asarray(thrown["landed"])
    after = fell & landed & (np.asarray(thrown["fall_time"]) > np.asarray(thrown["landing_time"]))
    axes = tuple(range(1, fell.ndim))
    return {"after": after.mean(axis=axes), "before": (fell & ~after).mean(axis=axes)}


def loss(points: np.ndarray, distance: np.ndarray, falls_after: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The fitted targets' misfit per world: ``distance`` (W, P) mean cm at ``points``, ``falls_after``
    (W,) shares. Terms (each 1 at the edge of its target): (f(-1,-1,1) - 59) / 5; the best timing
    away from the optimum's neighbourhood above the best near it, / 5 cm; the fall share above 10 %,
    / 10 %. Returns ``(loss (W,) = sum of squares, meets (W,) bool: every target met)``."""
    points, distance = np.asarray(points), np.atleast_2d(np.asarray(distance, np.float64))
    near = near_mask(points)
    at = int(np.flatnonzero(np.all(points == np.asarray(TARGET_OPTIMUM), axis=1))[0])
    e_f = (distance[:, at] - TARGET_CM) / TARGET_TOL_CM
    gap = distance[:, ~near].max(axis=1) - distance[:, near].max(axis=1) if (~near).any() else np.zeros(len(distance))
    e_arg = np.maximum(gap, 0.0) / TARGET_TOL_CM
    e_fall = np.maximum(np.asarray(falls_after) - MAX_FALLS_AFTER_LANDING, 0.0) / MAX_FALLS_AFTER_LANDING
    meets = (np.abs(e_f) <= 1.0) & (gap < 0) & (np.asarray(falls_after) <= MAX_FALLS_AFTER_LANDING)
    return e_f ** 2 + e_arg ** 2 + e_fall ** 2, meets


def targets(fitness_: np.ndarray, falls_after: float) -> dict:
    """The fitted targets on a full (512,) landscape (mean distance per timing, grid order)."""
    points = grid_points(_space())
    i = int(np.argmax(fitness_))
    at = int(np.flatnonzero(np.all(points == np.asarray(TARGET_OPTIMUM), axis=1))[0])
    best = tuple(int(v) for v in points[i])
    return {"argmax": best, "argmax_cm": float(fitness_[i]), "argmax_near": bool(near_mask(points[i])),
            "at_optimum_cm": float(fitness_[at]), "at_optimum_ok": bool(abs(fitness_[at] - TARGET_CM) <= TARGET_TOL_CM),
            "falls_after_landing": float(falls_after), "falls_ok": bool(falls_after <= MAX_FALLS_AFTER_LANDING),
            "met": bool(near_mask(points[i]) and abs(fitness_[at] - TARGET_CM) <= TARGET_TOL_CM
                        and falls_after <= MAX_FALLS_AFTER_LANDING)}


def _space():
    import importlib

    return importlib.import_module("mjxgait.papers.kawai.experiment").space()


def uncertainty_worlds(world: dict, release_ms: float = 10.0, ramp_steps: float = 1.0, delay_steps: float = 0.5) -> dict:
    """The worlds that span the identified constants' uncertainty (issue 38 item 2): the identified
    one, then the release delay ± ``release_ms``, every ramp ± ``ramp_steps`` and every dead time
    ± ``delay_steps`` (each clipped into :data:`.gait.WORLD_BOUNDS`). Returns ``{name: (11,) row}``."""
    def row(w):
        v = [float(np.clip(w[k], *gait.WORLD_BOUNDS[k])) for k in gait.WORLD_FIELDS]
        return np.array(v + [float(np.clip(w["hand_friction"], *HAND_FRICTION_BOUNDS))])

    out = {"identified": row(world)}
    for sign, tag in ((-1, "-"), (1, "+")):
        out[f"release {tag}{release_ms:g} ms"] = row(world | {"release_delay_s": world["release_delay_s"] + sign * release_ms / 1e3})
        out[f"ramps {tag}{ramp_steps:g} step"] = row(world | {k: world[k] + sign * ramp_steps for k in ("ramp_s", "ramp_w", "ramp_k")})
        out[f"delays {tag}{delay_steps:g} step"] = row(world | {k: world[k] + sign * delay_steps for k in ("delay_s", "delay_w", "delay_k")})
    return out


def _yes(ok: bool) -> str:
    return "met" if ok else "**missed**"


def result_markdown(result: dict) -> str:
    """The README's identification block from ``identified.json`` (``scripts/identify_kawai.py``):
    the chosen constants with their bounds, the fitted targets and the held-out check on the
    noiseless landscape, then per world (512 timings x 2 trials, 1 deg servo noise) the targets, the
    falls before / after landing and the synchronised curve's maxima, then the verdict x world table."""
    c, t, h = result["constants"], result["targets"], result["held_out_check"]
    bounds = result["bounds"]
    n_met = result.get("confirmed_meeting_targets", 0)
    refined = (f"; {result['refined_worlds']} refined around them with 2 noisy trials ({result['refined_meeting_targets']} met "
               f"the targets there)" if result.get("refined_worlds") else "")
    lines = [f"Identified from Fig. 5/6 and §5.2 (fitted: argmax within one step of (-1, -1, 1), f(-1, -1, 1) = "
             f"59 ± 5 cm, ≤ 10 % falls after landing; {result['screened_worlds']} worlds screened at 53 timings noiseless, "
             f"{result['screened_meeting_targets']} met the targets there{refined}; {len(result['confirmed'])} thrown at "
             f"{result.get('confirmed_on', '512 timings')}, **{n_met}** of them meeting every target"
             + ("" if n_met else ": no plausible constants met the targets, the constants below are the best fit") + "):", "",
             "| constant | identified | range over the confirmed worlds that met the targets | plausible bounds (estimates) |"
             if n_met else "| constant | best fit | plausible bounds (estimates) |", "|---|---|---|---|" if n_met else "|---|---|---|"]
    rng = result.get("met_range", {})
    for k, v in c.items():
        r = f" {rng[k][0]:.3g} – {rng[k][1]:.3g} |" if n_met and k in rng else ""
        lines.append(f"| {k} | {v:.3g} |{r} {bounds[k][0]:g} – {bounds[k][1]:g} |")
    on = result.get("confirmed_on", "512 timings, noiseless")
    lines += ["", f"The chosen world on {on}: argmax {tuple(t['argmax'])} = {t['argmax_cm']:.1f} cm "
              f"({_yes(t['argmax_near'])}), f(-1, -1, 1) = {t['at_optimum_cm']:.1f} cm ({_yes(t['at_optimum_ok'])}), "
              f"falls after landing {100 * t['falls_after_landing']:.1f} % ({_yes(t['falls_ok'])}), before landing "
              f"{100 * result['falls_before_landing']:.1f} %; held out: synchronised-curve maxima {h['sync_maxima']} "
              f"(paper: [-1, -5]; {'match' if h['sync_maxima_match'] else 'no match'})."]
    if "noiseless_fit" in result:
        q = result["noiseless_fit"]
        qt = q["targets"]
        lines += ["", f"Noiseless (one throw per timing), {q['met']} of {q['of']} confirmed worlds met every target; the best: "
                  f"argmax {tuple(qt['argmax'])} = {qt['argmax_cm']:.1f} cm, f(-1, -1, 1) = {qt['at_optimum_cm']:.1f} cm, "
                  f"falls after landing {100 * qt['falls_after_landing']:.1f} %, held-out synchronised maxima "
                  f"{q['held_out']['sync_maxima']}"
                  + (f"; thrown as the paper scores (2 trials, 1 deg servo offsets) it falls after landing in "
                     f"{100 * q['noisy_falls_after_landing']:.1f} % of throws" if "noisy_falls_after_landing" in q else "") + "."]
    if "worlds" in result:
        lines += ["", "| world (512 timings x 2 trials) | argmax | its cm | f(-1, -1, 1) cm | falls after landing | "
                  "falls before | targets | sync maxima (held out) |", "|---|---|---|---|---|---|---|---|"]
        for name, w in result["worlds"].items():
            tw = w["targets"]
            lines.append(f"| {name} | {tuple(tw['argmax'])} | {tw['argmax_cm']:.1f} | {tw['at_optimum_cm']:.1f} | "
                         f"{100 * tw['falls_after_landing']:.1f} % | {100 * w['falls_before_landing']:.1f} % | "
                         f"{'met' if tw['met'] else 'missed'} | {w['held_out']['sync_maxima']} |")
    short = {"holds": "holds", "fails": "fails", "inconclusive": "inconcl.", "not testable": "n/t"}
    for key, across_key, head in (("verdicts", "verdicts_across_worlds", "Verdicts (world check `targets`, all three fitted targets):"),
                                  ("conditional_verdicts_falls_waived", "conditional_across_worlds",
                                   "Conditional, **not verdicts**: the same tests with the fall target waived (the check "
                                   "keeps the argmax and f(-1, -1, 1) targets):")):
        if key not in result:
            continue
        worlds = list(result[key])
        lines += ["", head, "", "| claim | " + " | ".join(worlds) + " | across worlds |", "|:--|" + "--|" * len(worlds) + ":--|"]
        for cid, across in result[across_key].items():
            lines.append(f"| {cid} | " + " | ".join(short[result[key][w][cid]["verdict"]] for w in worlds) + f" | **{across}** |")
    return "\n".join(lines)
