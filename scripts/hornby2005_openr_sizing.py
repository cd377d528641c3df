"""Sizing of the OPEN-R prototype's legs (models/sony_openr.xml; models/README.md "sony_openr.xml") from
hornby2005's own Table I gaits, and the check that the paper's best trot and pace walk near their reported
speeds. Native MuJoCo (no compile); about 30 s on a 2-core CPU (``--mjx`` adds the eq. 1 gain dip on the
MJX backend: a few minutes).

1. Reach and fold: over one gait cycle of the paper's best trot and pace (Table I, our reading of the
   parameters: :mod:`mjxgait.papers.hornby2005.gait`), the largest and smallest hip-to-paw distance
   the locomotion module asks for. A leg of l1 = l2 reaches r_max with l1 + l2 >= r_max / 0.96 (4 %
   margin from full extension) and folds to r_min with a knee angle of 2 acos(r_min / (l1 + l2)).
2. The gait-parameter reading against the paper's three gaits (trot 650, pace 1020 cm/min, §III;
   the Table II gait 387 cm/min, Table VI regular carpet): predicted speed = stride / period under
   our reading (stride = step length in mm, period = swing time x (1 + swing mult)) and under the
   alternative (stride = step length / 2, period = switch time).
3. The paper's trot and pace on the model (1 s switch + 7 s walk, noiseless, office carpet): forward
   speed after the switch, heading change, fallen; with the servo's no-load speed x1 / x2 / x4.

No published OPEN-R prototype dimensions were found (searched: Fujita & Kitano 1998, the ERS-110
operation manual; the paper's [6] gives none in the text we hold), so the legs are sized from 1.
"""
import argparse

import jax
import jax.numpy as jnp
import numpy as np

import mjxgait as mg
from mjxgait import sim
from mjxgait.papers.hornby2005 import fitness as F
from mjxgait.papers.hornby2005 import gait as g

N = list(g.HORNBY_OPENR_NAMES)
NE = list(g.HORNBY_ERS110_NAMES)
PAPER = {"trot": 650.0, "pace": 1020.0, "ers110": 387.0}


def reach(body, p, pattern):
    q = {n: jnp.float32(p[i]) for i, n in enumerate(N)}
    q["swing_height_front"] = q["swing_height_rear"] = q["swing_height"]
    q["posture_center_x"] = jnp.float32(0.0)
    starts = g.hornby_leg_phases(*g.HORNBY_GAIT_PATTERNS[pattern])
    period = float(p[N.index("swing_time")]) * (1 + float(p[N.index("swing_mult")])) * 1e-3
    rel = jax.vmap(lambda t: g.hornby_paw_targets(q, t, body, starts)[0])(jnp.linspace(0.0, period, 400))
    r = np.linalg.norm(np.asarray(rel), axis=-1)
    return float(r.max()), float(r.min())


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--mjx", action="store_true", help="also walk with the eq. 1 gain dip (MJX backend, slow on a CPU)")
    a = ap.parse_args()
    robot = mg.robots.load("sony_openr")
    body = g.hornby_body(robot)
    print("1. reach and fold (hip-to-paw distance over one cycle)")
    need = []
    for pattern, best in (("trot", g.BEST_OPENR_TROT), ("pace", g.BEST_OPENR_PACE)):
        rmax, rmin = reach(body, best, pattern)
        need.append((rmax, rmin))
        print(f"   paper's {pattern}: r_max {1e3 * rmax:.1f} mm, r_min {1e3 * rmin:.1f} mm")
    rmax, rmin = max(n[0] for n in need), min(n[1] for n in need)
    leg = float(body.l1[0] + body.l2[0])
    print(f"   need l1 + l2 >= {1e3 * rmax / 0.96:.0f} mm (model: {1e3 * leg:.0f} mm = l1 {1e3 * body.l1[0]:.0f} + l2 "
          f"{1e3 * body.l2[0]:.0f}); knee folded to {np.rad2deg(2 * np.arccos(rmin / leg)):.0f} deg at r_min "
          f"(model knee range {np.rad2deg(robot.model.jnt_range[robot.model.joint('rf_knee').id]).round(0).tolist()} deg)")
    print("2. gait-parameter readings: predicted speed (cm/min) and paper / predicted")
    gaits = {"trot": (g.BEST_OPENR_TROT, N), "pace": (g.BEST_OPENR_PACE, N), "ers110": (g.BEST_ERS110, NE)}
    for label, rule in (("ours: stride = step length mm, period = swing time x (1 + swing mult)",
                         lambda p, n: p[n.index("step_length")] / (p[n.index("swing_time")] * (1 + p[n.index("swing_mult")]))),
                        ("alternative: stride = step length / 2, period = switch time",
                         lambda p, n: 0.5 * p[n.index("step_length")] / p[n.index("switch_time")])):
        pred = {k: 6e3 * rule(p, n) for k, (p, n) in gaits.items()}  # mm/ms -> cm/min
        print(f"   {label}: " + ", ".join(f"{k} {v:.0f} (ratio {PAPER[k] / v:.2f})" for k, v in pred.items()))
    print("3. the paper's trot and pace on the model (native MuJoCo, no gain dip; office carpet; 1 s switch + 7 s)")
    m = robot.model
    for pattern, best in (("trot", g.BEST_OPENR_TROT), ("pace", g.BEST_OPENR_PACE)):
        s = sim.Simulator(robot, lambda p, t, pat=pattern: g.hornby_openr(p, t, body, pat)[0], duration=8.0, backend="native")
        scales = (1.0, 2.0, 4.0)
        damp = np.stack([np.asarray(m.dof_damping) * np.where(np.arange(m.nv) >= 6, 1 / k, 1.0) for k in scales])
        w = F.walk_stats(s, np.repeat(best[None], len(scales), 0), variants={"dof_damping": jnp.asarray(damp, jnp.float32)},
                         switch_s=1.0)
        for i, k in enumerate(scales):
            print(f"   {pattern}, servo no-load speed x{k:g}: {w['speed'][i]:.0f} cm/min (paper {PAPER[pattern]:.0f}, ratio "
                  f"{w['speed'][i] / PAPER[pattern]:.2f}), heading {w['heading_deg'][i]:+.1f} deg, fallen {bool(w['fallen'][i])}")
    if a.mjx:
        for pattern, best in (("trot", g.BEST_OPENR_TROT), ("pace", g.BEST_OPENR_PACE)):
            exp = mg.experiments.get(f"hornby2005-openr-{pattern}", backend="mjx")
            w = F.walk_stats(exp.simulator, best[None], switch_s=1.0)
            print(f"   {pattern} with the eq. 1 gain dip (MJX): {w['speed'][0]:.0f} cm/min (ratio {w['speed'][0] / PAPER[pattern]:.2f}), "
                  f"heading {w['heading_deg'][0]:+.1f} deg, fallen {bool(w['fallen'][0])}")


if __name__ == "__main__":
    main()
