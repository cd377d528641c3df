"""World checks of hornby2005 (issue 37): does the paper's Table I pace walk on the OPEN-R model under some
reading of what §II-B leaves open?

``readings``: the paper's best pace and best trot (Table I, not re-tuned) walk the §II-C trial's walk noise-free
(1 s switch + 7 s, office carpet, eq. 1's gain dip sent natively each 8 ms control step) on native MuJoCo under
every reading of :data:`mjxgait.papers.hornby2005.gait.HORNBY_READINGS`: the leg timing (swing mult. as the
stance / swing ratio, or the leg phase uniform in time), the body oscillation's phase against the legs (the pace's
sway), and the IK plain or conditioned near the folded-leg singularity. Each row gives the paper's words it rests
on, the pace's forward speed (cm/min after the switch), heading change (deg), whether it fell, its largest
commanded joint rate (rad/s), and the trot's speed. The bar (issue 37): the pace >= 0.5 x 1020 cm/min with
|heading| < 15 deg and no fall, the trot near 650 cm/min.

    python scripts/hornby2005_world.py readings [NAME_PREFIX]

(``NAME_PREFIX``: only the readings whose name starts with it, e.g. ``half-stride``.)

Native MuJoCo on the CPU, one batched rollout per reading (a few seconds each on a loaded 2-core machine).
"""

from __future__ import annotations

import sys

import jax.numpy as jnp
import numpy as np

from mjxgait import sim
from mjxgait.papers import hornby2005 as hb
from mjxgait.papers.hornby2005 import fitness, gait

PACE_PAPER_CM_MIN, TROT_PAPER_CM_MIN = 1020.0, 650.0
SWITCH_S, WALK_S = 1.0, 7.0


def walk(reading: str, pattern: str, best, gain_dip: bool = True) -> dict:
    """The noise-free walk of one Table I gait under ``reading``: speed (cm/min after the switch),
    heading change (deg), fallen, and the largest commanded joint rate (rad/s)."""
    robot = hb.robot_for(hb.Hornby2005Config())
    s = sim.Simulator(robot, hb.controller(robot, f"openr-{pattern}", gain_dip, reading), duration=SWITCH_S + WALK_S,
                      backend="native")
    w = fitness.walk_stats(s, np.asarray(best, np.float32)[None], switch_s=SWITCH_S)
    ctrl = np.asarray(s.controls(jnp.asarray(best, jnp.float32)[None]))[0]
    rate = np.abs(np.diff(ctrl, axis=0)).max() / robot.control_period
    return {"speed": float(w["speed"][0]), "heading": float(w["heading_deg"][0]), "fell": bool(w["fallen"][0]),
            "max_rate": float(rate)}


def passes(pace: dict) -> bool:
    """Issue 37's bar for the pace: >= 0.5 x 1020 cm/min, |heading| < 15 deg, no fall."""
    return pace["speed"] >= 0.5 * PACE_PAPER_CM_MIN and abs(pace["heading"]) < 15.0 and not pace["fell"]


def readings(prefix: str = "") -> list[dict]:
    """One row per reading whose name starts with ``prefix`` (every distinct one: "plain" is
    "swing-mult/sin")."""
    names = [n for n in gait.HORNBY_READINGS if n != "plain" and n.startswith(prefix)]
    rows = []
    for n in names:
        pace = walk(n, "pace", gait.BEST_OPENR_PACE)
        trot = walk(n, "trot", gait.BEST_OPENR_TROT)
        rows.append({"reading": n, "words": gait.HORNBY_READINGS[n][1], "pace": pace, "trot": trot,
                     "passes": passes(pace)})
        print(f"  {n}: pace {pace['speed']:.0f} cm/min, {pace['heading']:+.0f} deg, fell {pace['fell']}; "
              f"trot {trot['speed']:.0f}", file=sys.stderr, flush=True)
    return rows


def readings_markdown(rows: list[dict]) -> str:
    head = ("| reading | the paper's words it rests on | pace cm/min | pace heading ° | pace fell | pace max joint rate "
            "rad/s | trot cm/min | trot fell | pace bar |\n|---|---|---|---|---|---|---|---|---|")
    lines = [f"| `{r['reading']}` | {r['words']} | {r['pace']['speed']:.0f} | {r['pace']['heading']:+.0f} | "
             f"{'yes' if r['pace']['fell'] else 'no'} | {r['pace']['max_rate']:.1f} | {r['trot']['speed']:.0f} | "
             f"{'yes' if r['trot']['fell'] else 'no'} | {'passes' if r['passes'] else '-'} |" for r in rows]
    return "\n".join([head] + lines)


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    if not argv or argv[0] != "readings" or len(argv) > 2:
        raise SystemExit("usage: python scripts/hornby2005_world.py readings [NAME_PREFIX]")
    print(f"Table I pace (paper {PACE_PAPER_CM_MIN:.0f} cm/min) and trot (paper {TROT_PAPER_CM_MIN:.0f}) on the "
          f"OPEN-R model, eq. 1's gain dip, native MuJoCo, {SWITCH_S:g} s switch + {WALK_S:g} s walk, noise-free; "
          "bar: pace >= 510 cm/min, |heading| < 15 deg, no fall\n")
    rows = readings(argv[1] if len(argv) == 2 else "")
    print(readings_markdown(rows))
    ok = [r["reading"] for r in rows if r["passes"]]
    print(f"\nreadings that make the pace walk: {', '.join(ok) if ok else 'none'}")


if __name__ == "__main__":
    main()
