"""Sensitivity of hornby2005 headline speeds to estimated constants (models/README.md, hornby2005 section):
the paper's Table II gait on the ERS-110 under scaled servo torque and kp, and the paper's best OPEN-R
trot under two readings of the eq. 1 gain scale. Runs in about 20 s on a 2-core CPU."""
import jax.numpy as jnp
import numpy as np
import mjxgait as mg
from mjxgait.papers import hornby2005 as H
exp = mg.experiments.get("hornby2005-ers110")
m = exp.simulator.robot.model
rows = []
for tau in (0.8, 1.0, 1.2):
    v = {"actuator_forcerange": jnp.asarray(m.actuator_forcerange, jnp.float32)[None] * tau}
    rows.append(("ERS-110 torque x%.1f" % tau, float(H.speed_cm_min(exp.simulator, H.BEST_ERS110[None], variants=v, switch_s=1.0)[0])))
for scale in (0.8, 1.2):
    v = {"actuator_gainprm": jnp.asarray(m.actuator_gainprm, jnp.float32)[None].at[:, :, 0].multiply(scale),
         "actuator_biasprm": jnp.asarray(m.actuator_biasprm, jnp.float32)[None].at[:, :, 1].multiply(scale)}
    rows.append(("ERS-110 kp x%.1f" % scale, float(H.speed_cm_min(exp.simulator, H.BEST_ERS110[None], variants=v, switch_s=1.0)[0])))
tr = mg.experiments.get("hornby2005-openr-trot")
N = list(mg.papers.hornby2005.gait.HORNBY_OPENR_NAMES)
b = np.tile(H.BEST_OPENR_TROT, (3, 1))
b[1, N.index("min_gain")] = 103 * 255 / 200   # gain scale 200 instead of 255
b[2, N.index("min_gain")] = 255               # no dip
sp = H.speed_cm_min(tr.simulator, b, switch_s=1.0)
rows += [("OPEN-R trot, gain scale 255 (ours)", sp[0]), ("OPEN-R trot, gain scale 200", sp[1]), ("OPEN-R trot, no gain dip", sp[2])]
for r in rows:
    print(f"{r[0]}: {r[1]:.0f} cm/min")
