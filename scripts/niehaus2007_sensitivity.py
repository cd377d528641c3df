"""Sensitivity of the niehaus2007 headline (acceleration-walk distance of a forward set) to every constant the
paper does not give: the estimated KHR-1 servo constants and floor friction (each scaled alone), the step margin
of the acceleration walk, our fitness constants (the drift segment threshold, the fall-onset tilt), the trial
noise, and the leg-leg contacts of ``models/kondo_khr1.xml``.

    python scripts/niehaus2007_sensitivity.py [--runs notebooks/niehaus2007]

Native MuJoCo on the CPU, noise-free 20 s walks (noise rows: mean of 30 walks); prints a Markdown table.
"""

from __future__ import annotations

import argparse

import jax
import jax.numpy as jnp
import mujoco
import numpy as np

from mjxgait import robots
from mjxgait.papers import niehaus2007 as nh


def _drop_pairs(spec: mujoco.MjSpec) -> None:
    for p in list(spec.pairs):
        spec.delete(p)


def _no_leg_contacts(robot):
    """The model without its leg-leg ``<pair>`` contacts (sole-sole, sole-shin, shin-shin)."""
    return robots.with_edits(robot, robots.Edit("nolegcontacts", _drop_pairs))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", default=None, help="a niehaus2007 study folder: also test its best forward set")
    args = ap.parse_args()
    robot = robots.load("kondo_khr1")
    sim_ = nh.walk_simulator(robot, 20.0, "native")
    m = robot.model
    sets = {"Table II 0°": (nh.table2(0), 0.0), "Table II 90°": (nh.table2(90), 90.0)}
    if args.runs:
        from mjxgait.papers.niehaus2007 import analysis

        z = analysis.load_runs(args.runs, None)  # a study folder (notebooks/niehaus2007)
        for d in (0.0, 90.0):
            sets[f"our best {d:g}°"] = (z[f"dir{d:g}_best_x"][np.argmax(z[f"dir{d:g}_best_f"])], d)

    def score(xd, variants=None, margin_scale=1.0, noise=0.0, n=1, sim=sim_, **constants):
        x, d = xd
        w = jnp.repeat(nh.walk_vector(jnp.asarray(x)[None], d, nh.MARGIN_MM[d] * margin_scale), n, axis=0)
        v = {k: jnp.repeat(jnp.asarray(a)[None], n, axis=0) for k, a in (variants or {}).items()}
        v["ctrl_offset"] = nh.servo_offsets(jax.random.PRNGKey(7), robot, jnp.full(n, noise))
        s = sim.rollout(w, variants=v)
        f = np.asarray(nh.walk_fitness(sim, s, w, **constants))
        fell = bool(np.any(np.asarray(s.fallen)))
        return f"{f.mean():.0f} cm" + (f" (fell at {float(s.fall_time[0]):.1f} s)" if fell and n == 1 else "")

    rows = [("nominal", "", {})]
    for field, label in (("actuator_forcerange", "torque limit"), ("dof_damping", "back-EMF damping"),
                         ("actuator_gainprm", "kp"), ("dof_armature", "armature"), ("geom_friction", "friction")):
        for scale in (0.75, 1.25) if field != "actuator_gainprm" else (0.5, 2.0):
            v = np.array(getattr(m, field), np.float32)
            if field == "actuator_gainprm":
                b = np.array(m.actuator_biasprm, np.float32)
                v[:, 0] *= scale
                b[:, 1] *= scale
                rows.append((label, f"x{scale:g}", dict(variants={field: v, "actuator_biasprm": b})))
                continue
            if field in ("dof_damping", "dof_armature"):
                v[6:] *= scale  # not the free joint
            elif field == "geom_friction":
                v[:, 0] *= scale
            else:
                v *= scale
            rows.append((label, f"x{scale:g}", dict(variants={field: v})))
    for scale in (0.5, 0.75, 1.25, 1.5):
        rows.append(("step margin (MARGIN_MM: 20 mm forward, the paper's; 10 mm at 90°, ours)", f"x{scale:g}",
                     dict(margin_scale=scale)))
    for v in (1.0, 5.0):
        rows.append(("DRIFT_MIN_SEGMENT_CM (ours: 2)", f"{v:g} cm", dict(min_segment_cm=v)))
    for v in (10.0, 30.0):
        rows.append(("FALL_ONSET_TILT_DEG (ours: 20)", f"{v:g} deg", dict(onset_tilt_deg=v)))
    for v in (0.05, 0.1, 0.2):
        rows.append(("servo noise, mean of 30 walks (ours: 0.1)", f"{v:g} deg", dict(noise=v, n=30)))
    no_pairs = _no_leg_contacts(robot)
    if no_pairs.model.npair == 0:
        rows.append(("leg-leg contacts", "removed", dict(sim=nh.walk_simulator(no_pairs, 20.0, "native"))))
    pf = np.array(m.pair_friction, np.float32)
    for scale in (0.2, 2.0):
        rows.append(("leg-leg contact friction (ours: 0.5)", f"x{scale:g}",
                     dict(variants={"pair_friction": pf * np.array([scale, scale, 1, 1, 1], np.float32)})))
    print("| constant | value | " + " | ".join(sets) + " |")
    print("|---|---|" + "---|" * len(sets))
    for label, value, kw in rows:
        print(f"| {label} | {value} | " + " | ".join(score(xd, **kw) for xd in sets.values()) + " |")


if __name__ == "__main__":
    main()
