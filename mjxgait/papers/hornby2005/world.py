"""World checks of hornby2005 (issue 37): does the paper's Table I pace walk on the OPEN-R model under some
reading of what §II-B leaves open?

The paper's best pace and best trot (Table I, not re-tuned) walk the §II-C trial's walk noise-free (1 s switch
+ 7 s, office carpet, eq. 1's gain dip sent natively each 8 ms control step) on native MuJoCo under every
reading of :data:`mjxgait.papers.hornby2005.gait.HORNBY_READINGS`: the leg timing (swing mult. as the stance /
swing ratio, or the leg phase uniform in time), the body oscillation's phase against the legs (the pace's
sway), and the IK plain or conditioned near the folded-leg singularity. The bar (issue 37): the pace >= 0.5 x
1020 cm/min with |heading| < 15 deg and no fall, the trot near 650 cm/min. ``scripts/hornby2005_world.py
readings`` prints the table.
"""

from __future__ import annotations

import jax.numpy as jnp
import numpy as np

from mjxgait import sim
from mjxgait.papers.hornby2005 import fitness, gait
from mjxgait.papers.hornby2005.config import Hornby2005Config
from mjxgait.papers.hornby2005.experiment import controller, robot_for

PACE_PAPER_CM_MIN, TROT_PAPER_CM_MIN = 1020.0, 650.0  # §III
SWITCH_S, WALK_S = 1.0, 7.0

#: the outcome of :func:`readings` on the shipped OPEN-R model (2-core CPU, native MuJoCo; the slow test
#: ``test_no_reading_makes_the_table1_pace_walk`` re-measures it): no reading makes the pace walk forward, so
#: claim 1 (the evolved pace beats the trot) is not testable in this world
PACE_WALKS = False
PACE_WORLD_NOTE = ("the paper's Table I pace falls (the stored runs' reading) or walks backward (-58 to -495 "
                   "cm/min) on the OPEN-R model under each reading of §II-B tried (`scripts/hornby2005_world.py readings`)")


def walk(reading: str, pattern: str, best, gain_dip: bool = True) -> dict:
    """The noise-free walk of one Table I gait under ``reading``: speed (cm/min after the switch),
    heading change (deg), fallen, and the largest commanded joint rate (rad/s)."""
    robot = robot_for(Hornby2005Config())
    s = sim.Simulator(robot, controller(robot, f"openr-{pattern}", gain_dip, reading), duration=SWITCH_S + WALK_S,
                      backend="native")
    w = fitness.walk_stats(s, np.asarray(best, np.float32)[None], switch_s=SWITCH_S)
    ctrl = np.asarray(s.controls(jnp.asarray(best, jnp.float32)[None]))[0]
    rate = np.abs(np.diff(ctrl, axis=0)).max() / robot.control_period
    return {"speed": float(w["speed"][0]), "heading": float(w["heading_deg"][0]), "fell": bool(w["fallen"][0]),
            "max_rate": float(rate)}


def passes(pace: dict) -> bool:
    """Issue 37's bar for the pace: >= 0.5 x 1020 cm/min, |heading| < 15 deg, no fall."""
    return pace["speed"] >= 0.5 * PACE_PAPER_CM_MIN and abs(pace["heading"]) < 15.0 and not pace["fell"]


def readings(prefix: str = "", log=None) -> list[dict]:
    """One row per reading whose name starts with ``prefix`` (every distinct one: "plain" is
    "swing-mult/sin"): the Table I pace's and trot's walks and whether the pace passes the bar."""
    rows = []
    for n in [n for n in gait.HORNBY_READINGS if n != "plain" and n.startswith(prefix)]:
        pace = walk(n, "pace", gait.BEST_OPENR_PACE)
        trot = walk(n, "trot", gait.BEST_OPENR_TROT)
        rows.append({"reading": n, "words": gait.HORNBY_READINGS[n][1], "pace": pace, "trot": trot,
                     "passes": passes(pace)})
        if log is not None:
            log(f"  {n}: pace {pace['speed']:.0f} cm/min, {pace['heading']:+.0f} deg, fell {pace['fell']}; "
                f"trot {trot['speed']:.0f}")
    return rows


def readings_markdown(rows: list[dict]) -> str:
    """The readings table (Markdown)."""
    head = ("| reading | the paper's words it rests on | pace cm/min | pace heading ° | pace fell | pace max joint rate "
            "rad/s | trot cm/min | trot fell | pace bar |\n|---|---|---|---|---|---|---|---|---|")
    lines = [f"| `{r['reading']}` | {r['words']} | {r['pace']['speed']:.0f} | {r['pace']['heading']:+.0f} | "
             f"{'yes' if r['pace']['fell'] else 'no'} | {r['pace']['max_rate']:.1f} | {r['trot']['speed']:.0f} | "
             f"{'yes' if r['trot']['fell'] else 'no'} | {'passes' if r['passes'] else '-'} |" for r in rows]
    return "\n".join([head] + lines)
