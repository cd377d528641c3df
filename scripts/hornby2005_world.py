"""World checks of hornby2005 (issue 37; :mod:`mjxgait.papers.hornby2005.world`): does the paper's Table I pace
walk on the OPEN-R model under some reading of what §II-B leaves open?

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

from mjxgait.papers.hornby2005 import world


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    if not argv or argv[0] != "readings" or len(argv) > 2:
        raise SystemExit("usage: python scripts/hornby2005_world.py readings [NAME_PREFIX]")
    print(f"Table I pace (paper {world.PACE_PAPER_CM_MIN:.0f} cm/min) and trot (paper {world.TROT_PAPER_CM_MIN:.0f}) on "
          f"the OPEN-R model, eq. 1's gain dip, native MuJoCo, {world.SWITCH_S:g} s switch + {world.WALK_S:g} s walk, "
          "noise-free; bar: pace >= 510 cm/min, |heading| < 15 deg, no fall\n")
    rows = world.readings(argv[1] if len(argv) == 2 else "", log=lambda s: print(s, file=sys.stderr, flush=True))
    print(world.readings_markdown(rows))
    ok = [r["reading"] for r in rows if r["passes"]]
    print(f"\nreadings that make the pace walk: {', '.join(ok) if ok else 'none'}")


if __name__ == "__main__":
    main()
