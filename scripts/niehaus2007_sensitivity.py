"""Sensitivity of the niehaus2007 headline (acceleration-walk distance of a forward set) to the estimated
KHR-1 constants: servo torque limit, back-EMF damping, kp, armature, floor friction, each scaled alone.

    python scripts/niehaus2007_sensitivity.py [--runs notebooks/niehaus2007_runs.npz]

Native MuJoCo on the CPU (20 s walks, a few seconds in all). Prints a Markdown table.
"""

from __future__ import annotations

import argparse

import jax.numpy as jnp
import numpy as np

import mjxgait as mg
from mjxgait.papers import niehaus2007 as nh


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", default=None, help="a niehaus2007 runs file: also test its best forward set")
    args = ap.parse_args()
    exp = mg.experiments.get("niehaus2007", backend="native")
    sim, m = exp.simulator, exp.simulator.robot.model
    sets = {"Table II 0 deg": nh.table2(0)}
    if args.runs:
        with np.load(args.runs) as z:
            sets["our best 0 deg"] = z["dir0_best_x"][np.argmax(z["dir0_best_f"])]
    dt = sim.record_every * sim.robot.control_period
    rows = [("nominal", 1.0, {})]
    for field, label in (("actuator_forcerange", "torque limit"), ("dof_damping", "back-EMF damping"),
                         ("actuator_gainprm", "kp"), ("dof_armature", "armature"), ("geom_friction", "friction")):
        for scale in (0.75, 1.25) if field != "actuator_gainprm" else (0.5, 2.0):
            v = np.array(getattr(m, field), np.float32)
            if field == "actuator_gainprm":
                b = np.array(m.actuator_biasprm, np.float32)
                v[:, 0] *= scale
                b[:, 1] *= scale
                rows.append((label, scale, {field: v, "actuator_biasprm": b}))
                continue
            if field == "dof_damping" or field == "dof_armature":
                v[6:] *= scale  # not the free joint
            elif field == "geom_friction":
                v[:, 0] *= scale
            else:
                v *= scale
            rows.append((label, scale, {field: v}))
    print("| constant | scale | " + " | ".join(sets) + " |")
    print("|---|---|" + "---|" * len(sets))
    for label, scale, var in rows:
        out = []
        for x in sets.values():
            variants = {k: jnp.asarray(v)[None] for k, v in var.items()}
            s = sim.rollout(jnp.asarray(x, jnp.float32)[None], variants=variants or None)
            f = float(mg.papers.niehaus2007.fitness.acceleration_walk(s, 0.0, dt)[0])
            out.append(f"{f:.0f} cm" + (f" (fell at {float(s.fall_time[0]):.1f} s)" if bool(s.fallen[0]) else ""))
        print(f"| {label} | x{scale:g} | " + " | ".join(out) + " |")


if __name__ == "__main__":
    main()
