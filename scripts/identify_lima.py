"""Identify the lima humanoid (models/simtwo_humanoid10*.xml) from what Lima et al. state about x0.

The paper ("Optimization of a humanoid robot gait: multilocal optimization approach") publishes no
dimensions or masses of its SimTwo humanoid, only that x0 (eq. 3) is a "fully open-loop stable
walking motion" (§2.3) on the MIPSD-like joint model (§2.2, §5: a P servo + series spring, no
backlash, no omega_ref loop) with f(x0) = 0.089202 m (§4). This
script searches (1) the reading of the printed columns (which column drives which joint, with which
sign) and (2) the unpublished geometry / mass distribution / gearbox constants within stated
plausible bounds, with native MuJoCo rollouts (no JAX compile), for the robot on which:

* every keyframe pose of x0 (rows 1-10 of eq. 3), reached slowly from the start pose (row 0) and
  held, stands (torso tilt < 15 deg, no fall) -- "statically stable";
* x0, read as the lima gait (start pose, then the periodic 10-keyframe cycle), walks for the
  whole evaluation window and two more cycles without falling (tilt < 30 deg), on the MIPSD model;
* it walks forward, measured at the centre of support (the midpoint of the two soles), about the
  paper's 0.089 m in the window.

Objective (minimised)::

    J = 10 * unstable_keyframes + 10 * fell + max(0, max_tilt - 25 deg) / 1 deg
        + max(0, |yaw| - 15 deg) / 15 deg + |d - 0.089 m| / 0.089 m

(unstable poses and falls dominate, then a torso tilting beyond 25 deg or a walk turning by more
than 15 deg over three cycles, then the distance ``d`` walked by the centre of support in the
window of the start transition plus one cycle, 11 intervals).

    PYTHONPATH=. python scripts/identify_lima.py --check            # J of the committed estimate and of IDENTIFIED
    PYTHONPATH=. python scripts/identify_lima.py --samples 150 --readings ankle_first hip_first
    PYTHONPATH=. python scripts/identify_lima.py --refine 60 --seed 1 --readings ankle_first
    PYTHONPATH=. python scripts/identify_lima.py --refine 50 --seed 2 --from-identified --interval-max 0.4 --readings ankle_first

Result (2-core CPU, native MuJoCo 3.17; models/README.md "lima" has the table):

* the reading: under "hip_first" (the committed one) keyframe row 3 falls for every one of 150 random
  geometries (best J = 46, x0 falls at 1.1-1.8 s); "ankle_first" (per leg knee, ankle pitch, ankle roll,
  then the hips) makes each lifted leg swing forward; "pitch_swapped" is its mirror image (identical);
* the geometry: 150 random samples (best J = 24.6), then a (1+1)-ES: J = 0.043 at a 0.6 s interval
  (IDENTIFIED_06: d = 0.093 m), and J = 0.30 with the interval capped at 0.4 s (IDENTIFIED, shipped
  in models/simtwo_humanoid10*.xml rounded to 0.1 mm, with the sole-sole contact: J = 0.27, every
  keyframe stands, no fall in 4 cycles, d = 0.113 m).
"""

from __future__ import annotations

import argparse
import dataclasses
import os

import mujoco
import numpy as np

from mjxgait.papers.lima.gait import LIMA_X0

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
MIPSD_XML = os.path.join(ROOT, "models", "simtwo_humanoid10_mipsd.xml")
PAPER_F_X0 = 0.089202

X0 = LIMA_X0  # eq. 3 as printed (11 instants x 10 joints, degrees)

#: candidate readings of eq. 3's columns: joint of each column (sign +1 unless prefixed "-")
READINGS = {
    # the committed reading: per leg (knee, hip pitch, hip roll), then (ankle pitch, ankle roll)
    "hip_first": ("left_knee", "left_hip_pitch", "left_hip_roll", "right_knee", "right_hip_pitch", "right_hip_roll",
                  "left_ankle_pitch", "left_ankle_roll", "right_ankle_pitch", "right_ankle_roll"),
    # per leg the lower chain first (knee, ankle pitch, ankle roll), then the hip (pitch, roll);
    # mirrored sides (the sway goes toward the stance leg)
    "ankle_first": ("right_knee", "right_ankle_pitch", "right_ankle_roll", "left_knee", "left_ankle_pitch",
                    "left_ankle_roll", "right_hip_pitch", "right_hip_roll", "left_hip_pitch", "left_hip_roll"),
    # only the pitch columns swapped (rolls as in hip_first)
    "pitch_swapped": ("left_knee", "left_ankle_pitch", "left_hip_roll", "right_knee", "right_ankle_pitch",
                      "right_hip_roll", "left_hip_pitch", "left_ankle_roll", "right_hip_pitch", "right_ankle_roll"),
}

JOINTS = ("left_hip_roll", "left_hip_pitch", "left_knee", "left_ankle_pitch", "left_ankle_roll",
          "right_hip_roll", "right_hip_pitch", "right_knee", "right_ankle_pitch", "right_ankle_roll")


@dataclasses.dataclass(frozen=True)
class Geometry:
    """The unpublished constants searched, each with its plausible bounds (:data:`BOUNDS`); the
    defaults are the committed estimate before this identification."""

    thigh: float = 0.075  # m, hip pitch axis to knee axis
    shank: float = 0.075  # m, knee axis to ankle axis
    ankle_h: float = 0.035  # m, ankle axis to sole
    hip_y: float = 0.037  # m, each hip to the side of the torso centre
    foot_len: float = 0.10  # m
    foot_w: float = 0.06  # m
    foot_x: float = 0.01  # m, sole centre ahead of the ankle axis
    torso_x: float = 0.0  # m, torso box (controller, battery) centre ahead of the hips
    torso_mass: float = 0.55  # kg
    stiffness: float = 30.0  # N m/rad, MIPSD gearbox spring
    interval: float = 0.3  # s between keyframes


#: plausible bounds (a Bioloid-class 10-leg-servo AX-12 humanoid, ~1.6 kg, ~0.3 m tall)
BOUNDS = {
    "thigh": (0.06, 0.09), "shank": (0.06, 0.09), "ankle_h": (0.025, 0.045), "hip_y": (0.025, 0.045),
    "foot_len": (0.08, 0.13), "foot_w": (0.05, 0.08), "foot_x": (-0.01, 0.03), "torso_x": (-0.02, 0.02),
    "torso_mass": (0.35, 0.75), "stiffness": (15.0, 40.0), "interval": (0.2, 0.6),
}


def build(g: Geometry, xml: str = MIPSD_XML) -> mujoco.MjModel:
    """The MIPSD-like model with geometry ``g`` (MjSpec edits of the shipped XML)."""
    spec = edited_spec(g, xml)
    spec.delete(spec.keys[0])  # the home key holds the shipped qpos; place() sets the start
    return spec.compile()


def edited_spec(g: Geometry, xml: str = MIPSD_XML) -> mujoco.MjSpec:
    """The shipped XML's spec with geometry ``g``: link lengths, hip width, feet, gearbox stiffness, torso."""
    spec = mujoco.MjSpec.from_file(xml)
    for side, s in (("left", 1), ("right", -1)):
        spec.body(f"{side}_thigh").pos = [0, s * g.hip_y, -0.075]
        spec.geom(f"{side}_thigh").fromto = [0, 0, 0, 0, 0, -g.thigh]
        spec.body(f"{side}_shank").pos = [0, 0, -g.thigh]
        spec.geom(f"{side}_shank").fromto = [0, 0, 0, 0, 0, -g.shank]
        spec.body(f"{side}_ankle").pos = [0, 0, -g.shank]
        foot = spec.geom(f"{side}_foot")
        foot.size = [g.foot_len / 2, g.foot_w / 2, 0.005]
        foot.pos = [g.foot_x, s * 0.003, -(g.ankle_h - 0.005)]
        spec.site(f"{side}_sole").pos = [g.foot_x, s * 0.003, -g.ankle_h]
        for j in ("hip_roll", "hip_pitch", "knee", "ankle_pitch", "ankle_roll"):
            spec.joint(f"{side}_{j}_gearbox").stiffness = [g.stiffness, 0, 0]
    spec.geom("torso").pos = [g.torso_x, 0, 0]
    spec.geom("torso").mass = g.torso_mass
    return spec


def angles(reading: str, rows: np.ndarray) -> np.ndarray:
    """(n, 10) eq. 3 rows -> (n, 10) targets (rad) in :data:`JOINTS` order."""
    cols = READINGS[reading]
    out = np.zeros((len(rows), len(JOINTS)))
    for c, name in enumerate(cols):
        sign = -1.0 if name.startswith("-") else 1.0
        out[:, JOINTS.index(name.lstrip("-"))] = sign * rows[:, c]
    return np.deg2rad(out)


def catmull_rom(points: np.ndarray, phase: float) -> np.ndarray:
    k = len(points)
    phase = phase % k
    i = int(np.floor(phase))
    u = phase - i
    p0, p1, p2, p3 = (points[(i + o) % k] for o in (-1, 0, 1, 2))
    return 0.5 * (2 * p1 + (p2 - p0) * u + (2 * p0 - 5 * p1 + 4 * p2 - p3) * u**2 + (3 * p1 - p0 - 3 * p2 + p3) * u**3)


def gait_target(start, keys, interval, t):
    """The lima gait (mjxgait.gaits.keyframes.keyframe_angles): smoothstep start -> keyframe 0, then the cycle."""
    if t < interval:
        u = t / interval
        return start + (3 * u**2 - 2 * u**3) * (keys[0] - start)
    return catmull_rom(keys, (t - interval) / interval)


def _actuator_qadr(m):
    return np.array([m.jnt_qposadr[m.actuator_trnid[i, 0]] for i in range(m.nu)])


def place(m, d, pose):
    """Reset to ``pose`` (actuator order), feet resting on the floor (lowest sole point at z = 0)."""
    mujoco.mj_resetData(m, d)
    d.qpos[_actuator_qadr(m)] = pose
    d.qpos[2] = 0.5
    d.ctrl[:] = pose
    mujoco.mj_kinematics(m, d)
    low = np.inf
    for side in ("left", "right"):
        gid = m.geom(f"{side}_foot").id
        half = m.geom_size[gid]
        for sx in (-1, 1):
            for sy in (-1, 1):
                p = d.geom_xpos[gid] + d.geom_xmat[gid].reshape(3, 3) @ (half * np.array([sx, sy, -1]))
                low = min(low, p[2])
    d.qpos[2] -= low - 1e-4
    mujoco.mj_forward(m, d)


def _tilt(d):
    w, x, y, z = d.qpos[3:7]
    return np.degrees(np.arccos(np.clip(1 - 2 * (x * x + y * y), -1, 1)))


def _soles(m, d):
    return 0.5 * (d.site(m.site("left_sole").id).xpos + d.site(m.site("right_sole").id).xpos)


def walk(m, reading: str, interval: float, duration: float, x=None, fall_deg: float = 30.0):
    """x0 (or ``x`` (11, 10) degrees in eq. 3's layout) walked for ``duration`` s: dict of the centre
    of support's forward distance at the end / at the window end, the fall time, the largest tilt."""
    rows = X0 if x is None else x
    start, keys = angles(reading, rows[:1])[0], angles(reading, rows[1:])
    d = mujoco.MjData(m)
    place(m, d, start)
    cp = float(m.numeric("control_period").data[0])
    sub = int(round(cp / m.opt.timestep))
    c0 = _soles(m, d)[:2].copy()
    tor0 = d.qpos[:2].copy()
    fall_t, max_tilt, t = None, 0.0, 0.0
    for _ in range(int(round(duration / cp))):
        d.ctrl[:] = gait_target(start, keys, interval, t)
        for _ in range(sub):
            mujoco.mj_step(m, d)
        t += cp
        tl = _tilt(d)
        max_tilt = max(max_tilt, tl)
        if tl > fall_deg or not np.isfinite(d.qpos).all():
            fall_t = t
            break
    c = _soles(m, d)[:2]
    return {"d_support": float(c[0] - c0[0]), "d_torso": float(d.qpos[0] - tor0[0]), "lateral": float(c[1] - c0[1]),
            "fall_t": fall_t, "max_tilt": max_tilt, "yaw_deg": float(np.degrees(2 * np.arctan2(d.qpos[6], d.qpos[3])))}


def keyframe_stability(m, reading: str, ramp: float = 1.0, hold: float = 1.5, fall_deg: float = 30.0,
                       flat_deg: float = 5.0):
    """Per keyframe (rows 1-10) whether it stands when reached from the start pose over ``ramp`` s
    and held ``hold`` s: the torso never tilts beyond ``fall_deg`` (the pose's own lean, up to
    15 deg in rows 4-5, is not a fall) and at the end a sole rests flat (within ``flat_deg``) on the
    floor and the torso is at rest. Returns (10,) bool and the largest tilts (deg)."""
    start = angles(reading, X0[:1])[0]
    keys = angles(reading, X0[1:])
    d = mujoco.MjData(m)
    cp = float(m.numeric("control_period").data[0])
    sub = int(round(cp / m.opt.timestep))
    feet = [m.geom(f"{s}_foot").id for s in ("left", "right")]
    ok, tilts = [], []
    for k in range(len(keys)):
        place(m, d, start)
        t, worst = 0.0, 0.0
        while t < ramp + hold:
            u = min(t / ramp, 1.0)
            d.ctrl[:] = start + (3 * u**2 - 2 * u**3) * (keys[k] - start)
            for _ in range(sub):
                mujoco.mj_step(m, d)
            t += cp
            worst = max(worst, _tilt(d))
        low = min(feet, key=lambda g: d.geom_xpos[g][2])
        flat = np.degrees(np.arccos(np.clip(d.geom_xmat[low][8], -1, 1))) < flat_deg
        rest = np.linalg.norm(d.qvel[:3]) < 0.02
        ok.append(bool(worst < fall_deg and flat and rest))
        tilts.append(worst)
    return np.array(ok), np.array(tilts)


def objective(g: Geometry, reading: str, cycles_extra: int = 2):
    """J (module docstring) of geometry ``g`` under ``reading``, and what it is made of."""
    m = build(g)
    window = 11 * g.interval  # the start transition plus one 10-keyframe cycle
    w = walk(m, reading, g.interval, window)
    longer = walk(m, reading, g.interval, window + cycles_extra * 10 * g.interval)
    ok, tilts = keyframe_stability(m, reading)
    fell = w["fall_t"] is not None or longer["fall_t"] is not None
    j = (10 * (~ok).sum() + 10 * fell + 5 * max(0.0, longer["max_tilt"] - 25) / 5
         + max(0.0, abs(longer["yaw_deg"]) - 15) / 15 + abs(w["d_support"] - PAPER_F_X0) / PAPER_F_X0)
    return float(j), {"window": w, "longer": longer, "keyframes_ok": ok.tolist(), "tilts": np.round(tilts, 1).tolist()}


def refine(g: Geometry, reading: str, rng, n: int, scale: float = 0.1):
    """A (1+1) evolution strategy from ``g``: Gaussian steps of ``scale`` x each bound's width, clipped."""
    best_j, best_info = objective(g, reading)
    for _ in range(n):
        v = {k: float(np.clip(getattr(g, k) + scale * (b[1] - b[0]) * rng.normal(), *b)) for k, b in BOUNDS.items()}
        cand = Geometry(**v)
        j, info = objective(cand, reading)
        if j < best_j:
            g, best_j, best_info = cand, j, info
            print(f"  J = {j:.3f} {g}", flush=True)
    return g, best_j, best_info


def sample(rng, n):
    for _ in range(n):
        yield Geometry(**{k: float(rng.uniform(*b)) for k, b in BOUNDS.items()})


#: the search's starting point for --refine (the best random sample of ``--samples 150 --seed 0`` under
#: the "ankle_first" reading)
RANDOM_BEST = Geometry(thigh=0.0605, shank=0.0769, ankle_h=0.0288, hip_y=0.0403, foot_len=0.104, foot_w=0.0665,
                       foot_x=0.0017, torso_x=-0.0017, torso_mass=0.368, stiffness=35.2, interval=0.563)
#: the result of ``--refine 60 --seed 1`` from RANDOM_BEST (J = 0.043: every keyframe stands, no fall in
#: three cycles, 0.093 m in the window, -8 deg of yaw over three cycles)
IDENTIFIED = Geometry(thigh=0.0600, shank=0.0730, ankle_h=0.0284, hip_y=0.0430, foot_len=0.1118, foot_w=0.0753,
                      foot_x=-0.0023, torso_x=-0.0062, torso_mass=0.35, stiffness=40.0, interval=0.4)
IDENTIFIED_06 = Geometry(thigh=0.0646, shank=0.0723, ankle_h=0.0338, hip_y=0.0421, foot_len=0.1086, foot_w=0.0702,
                         foot_x=0.0008, torso_x=-0.0045, torso_mass=0.35, stiffness=40.0, interval=0.6)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--samples", type=int, default=0, help="random samples per reading (0: none)")
    ap.add_argument("--refine", type=int, default=0, help="(1+1)-ES steps from RANDOM_BEST (ankle_first)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--readings", nargs="*", default=list(READINGS))
    ap.add_argument("--from-identified", action="store_true", help="refine from IDENTIFIED_06 instead")
    ap.add_argument("--check", action="store_true", help="J of the committed estimate and of IDENTIFIED, then stop")
    ap.add_argument("--interval-max", type=float, default=None, help="upper bound of the keyframe interval")
    a = ap.parse_args()
    if a.interval_max is not None:
        BOUNDS["interval"] = (BOUNDS["interval"][0], a.interval_max)
    for r in a.readings:
        j, info = objective(Geometry(), r)
        print(f"{r} committed estimate: J = {j:.3f} {info}", flush=True)
    if a.check:
        for r in a.readings:
            j, info = objective(IDENTIFIED, r)
            print(f"{r} IDENTIFIED: J = {j:.3f} {info}", flush=True)
        return
    rng = np.random.default_rng(a.seed)
    if a.samples:
        for r in a.readings:
            best = []
            for g in sample(rng, a.samples):
                j, info = objective(g, r)
                best.append((j, g, info))
            best.sort(key=lambda b: b[0])
            for j, g, info in best[:3]:
                print(f"{r}: J = {j:.3f} {g} {info}", flush=True)
    if a.refine:
        g0 = IDENTIFIED_06 if a.from_identified else RANDOM_BEST
        g0 = dataclasses.replace(g0, interval=float(np.clip(g0.interval, *BOUNDS["interval"])))
        g, j, info = refine(g0, "ankle_first", rng, a.refine)
        print(f"refined ankle_first: J = {j:.3f} {g} {info}", flush=True)


if __name__ == "__main__":
    main()
