"""Sensitivity of the lima headline numbers to the estimated servo and robot constants.

f(x0) and f(best) (the best SSA gait stored in notebooks/lima/) re-simulated on the headline
MIPSD-like model (P servo + series spring, no backlash, no omega_ref loop) with one constant of every leg servo (or every body mass, or the gearbox springs) scaled
at a time (model-field variants of one batched rollout; native MuJoCo on a CPU). Prints a Markdown
table (models/README.md quotes it); a row whose x0 falls is marked.

    PYTHONPATH=. python scripts/lima_sensitivity.py [--runs notebooks/lima]
"""

import argparse

import jax.numpy as jnp
import numpy as np

import mjxgait as mg

from mjxgait.papers import lima


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", default="notebooks/lima")
    a = ap.parse_args()
    exp = mg.experiments.get("lima", backend="native")
    sim, m = exp.simulator, exp.simulator.robot.model
    z = lima.records.load_runs(a.runs)  # the study folder
    best = z["ssa_best_x"][int(np.argmax(z["ssa_best_f"]))]
    dof = exp.simulator.robot.joint_dof_adr()
    rows = [("nominal", 1.0, {})]
    for name, field, scales in (("torque limit (x0.8: 12 V -> 9.6 V)", "actuator_forcerange", (0.8, 1.2)),
                                ("kp", "actuator_gainprm", (0.5, 2.0)),
                                ("back-EMF damping", "dof_damping", (0.8, 1.25)),
                                ("armature", "dof_armature", (0.5, 2.0)),
                                ("body masses", "body_mass", (0.9, 1.1)),
                                ("gearbox stiffness", "jnt_stiffness", (0.5, 0.75))):
        for s in scales:
            v = np.array(getattr(m, field), np.float32)
            if field == "actuator_gainprm":
                v[:, 0] *= s
                b = np.array(m.actuator_biasprm, np.float32)
                b[:, 1] *= s
                rows.append((name, s, {field: v, "actuator_biasprm": b}))
                continue
            if field in ("dof_damping", "dof_armature"):
                v[dof] *= s
            elif field == "jnt_stiffness":
                v[v > 0] *= s
            else:
                v *= s
            rows.append((name, s, {field: v}))
    x = jnp.asarray(np.stack([lima.x0(), best]), jnp.float32)
    print("| constant | scale | f(x0) (m) | f(best) (m) | improvement |")
    print("|---|---|---|---|---|")
    for name, s, var in rows:
        vb = {k: jnp.asarray(np.broadcast_to(v, (2,) + v.shape)) for k, v in var.items()}
        out = sim.rollout(exp.problem.space.expand(x), variants=vb or None)
        f, fell = np.asarray(mg.papers.lima.fitness.walk_distance(out)), np.asarray(out.fallen)
        mark = ["" if not b else " (falls)" for b in fell]
        print(f"| {name} | x{s:g} | {f[0]:.4f}{mark[0]} | {f[1]:.4f}{mark[1]} | {100 * (f[1] / f[0] - 1):+.0f} % |")


if __name__ == "__main__":
    main()
