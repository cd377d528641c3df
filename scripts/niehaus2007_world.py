"""World checks of niehaus2007 (issue 40): why the paper's Table II 90 deg set barely walks, and what the drift
rule's in-place level changes.

Sideways (``readings``): the Table II 0 deg set (its margin 20 mm, the paper's) and the Table II 90 deg set at
several sideways margins walk the 20 s acceleration walk noise-free on native MuJoCo, in the shipped world and in
each reading of what the paper leaves open (foot geometry, leg-leg contacts, friction, servo, hip roll range).
Each row says the paper's words it rests on. The bar (issue 40): the 90 deg set >= 0.5 x 89 cm while the 0 deg set
keeps >= 0.8 x 140 cm.

Drift (``drift RUNS``): every seed's best of every direction in a study folder, re-walked noise-free and scored by the
drift rule with (``in_place_levels=1``, issue 40) and without (``0``, the rule the runs were scored with) the
in-place level.

Agreement (``agreement RUNS [PERTURBATIONS] [DURATION_S]``, issue 40 item 5): each direction's reported best and
PERTURBATIONS (default 10) copies moved by 1 % of each range, noise-free, on native and MJX, alone and inside one
batch of every direction's sets (:mod:`mjxgait.papers.niehaus2007.agreement`); per direction the median and IQR of
the differences and which directions are different worlds. DURATION_S defaults to the runs' (20 s).

    python scripts/niehaus2007_world.py readings
    python scripts/niehaus2007_world.py drift notebooks/niehaus2007
    python scripts/niehaus2007_world.py agreement notebooks/niehaus2007

Native MuJoCo on the CPU, one batched rollout per world (about a minute each on a loaded 2-core machine); the
agreement walks MJX too (slow on a CPU: see the docs page for its measured cost).
"""

from __future__ import annotations

import sys

import jax.numpy as jnp
import mujoco
import numpy as np

from mjxgait import robots
from mjxgait.papers import niehaus2007 as nh

SIDE_MARGINS_MM = (5.0, 6.0, 7.5, 10.0)
"""The sideways margins the 90 deg set walks at (10: MARGIN_MM before issue 40; 5, MARGIN_MM since: 8 levels end
at 40 mm, under :func:`.gait.sole_meeting_step_mm`, 44.8 mm for this set)."""


def _soles(offset_m: float | None = None, width_m: float | None = None):
    def edit(spec: mujoco.MjSpec) -> None:
        for side, sgn in (("l_foot", 1.0), ("r_foot", -1.0)):
            g = spec.geom(side)
            if offset_m is not None:
                g.pos = [g.pos[0], sgn * offset_m, g.pos[2]]
            if width_m is not None:
                g.size = [g.size[0], width_m / 2.0, g.size[2]]
    return edit


def _drop_sole_pair(spec: mujoco.MjSpec) -> None:
    spec.delete(spec.pair("sole_sole"))


def _hip_roll_range(r: float):
    def edit(spec: mujoco.MjSpec) -> None:
        for j in ("l_hip_roll", "r_hip_roll"):
            spec.joint(j).range = [-r, r]
        for a in spec.actuators:
            if a.name.endswith("hip_roll"):
                a.ctrlrange = [-r, r]
    return edit


READINGS = (
    ("shipped world", "", None, {}),
    ("soles centred under the ankle (offset 0)", "\"the base areas of the feet were enlarged to 90 x 65 mm2\" "
     "(sec. III; where the plate sits on the ankle is not given)", _soles(offset_m=0.0), {}),
    ("soles 10 mm outward", "as above", _soles(offset_m=0.010), {}),
    ("soles 55 mm wide", "as above (65 mm is the paper's)", _soles(width_m=0.055), {}),
    ("no sole-sole contact (control)", "none: the real soles cannot pass through each other", _drop_sole_pair, {}),
    ("hip roll range +-1.0 rad", "none (sec. III gives no joint ranges)", _hip_roll_range(1.0), {}),
    ("floor friction x0.7", "\"green carpet of comparable quality\" (sec. VI-B; no number)", None, {"friction": 0.7}),
    ("floor friction x1.5", "as above", None, {"friction": 1.5}),
    ("servo kp x2", "KRS-784ICS, metal gears (sec. III; no gain)", None, {"kp": 2.0}),
    ("servo torque x1.25", "as above", None, {"torque": 1.25}),
)
"""(name, the paper's words it rests on, a spec edit or None, variants {friction|kp|torque: scale})."""


def _variants(model, scales: dict, n: int) -> dict:
    out = {}
    if "friction" in scales:
        v = np.array(model.geom_friction, np.float32)
        v[:, 0] *= scales["friction"]
        out["geom_friction"] = v
    if "kp" in scales:
        g, b = np.array(model.actuator_gainprm, np.float32), np.array(model.actuator_biasprm, np.float32)
        g[:, 0] *= scales["kp"]
        b[:, 1] *= scales["kp"]
        out.update(actuator_gainprm=g, actuator_biasprm=b)
    if "torque" in scales:
        out["actuator_forcerange"] = np.array(model.actuator_forcerange, np.float32) * scales["torque"]
    return {k: jnp.repeat(jnp.asarray(a)[None], n, axis=0) for k, a in out.items()}


def walk_sets(robot, walks: np.ndarray, scales: dict | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(fitness cm, fallen, fall time s) of walk vectors (n, 24) walked noise-free on native MuJoCo."""
    sim_ = nh.walk_simulator(robot, 20.0, "native")
    w = jnp.asarray(walks, jnp.float32)
    s = sim_.rollout(w, variants=_variants(robot.model, scales or {}, len(w)) or None)
    f = np.asarray(nh.walk_fitness(sim_, s, w))
    return f, np.asarray(s.fallen), np.asarray(s.fall_time)


def readings() -> list[dict]:
    """Every reading's numbers: the 0 deg set at 20 mm and the 90 deg set at :data:`SIDE_MARGINS_MM`."""
    base = robots.load("kondo_khr1")
    walks = np.concatenate([np.asarray(nh.walk_vector(nh.table2(0)[None], 0.0, 20.0))]
                           + [np.asarray(nh.walk_vector(nh.table2(90)[None], 90.0, m)) for m in SIDE_MARGINS_MM])
    rows = []
    for name, words, edit, scales in READINGS:
        robot = base if edit is None else robots.with_edits(base, robots.Edit(name.split()[0] + str(len(rows)), edit))
        f, fell, ft = walk_sets(robot, walks, scales)
        rows.append(dict(name=name, words=words, f=f, fell=fell, fall_time=ft))
    return rows


def readings_markdown(rows: list[dict]) -> str:
    cell = lambda r, i: f"{r['f'][i]:.1f}" + (f" (fell {r['fall_time'][i]:.1f} s)" if r["fell"][i] else "")  # noqa: E731
    out = ["| reading | the paper's words | 0° set, 20 mm | " + " | ".join(f"90° set, {m:g} mm" for m in SIDE_MARGINS_MM)
           + " |", "|---|---|---|" + "---|" * len(SIDE_MARGINS_MM)]
    for r in rows:
        out.append(f"| {r['name']} | {r['words']} | {cell(r, 0)} | "
                   + " | ".join(cell(r, 1 + i) for i in range(len(SIDE_MARGINS_MM))) + " |")
    return "\n".join(out)


def drift_check(path) -> str:
    """Every seed's best of every direction, noise-free, scored with and without the in-place level."""
    from mjxgait.papers.niehaus2007 import analysis

    runs = analysis.load_runs(path, None)  # a study folder (notebooks/niehaus2007)
    sim_ = nh.walk_simulator(robots.load("kondo_khr1"), float(runs["duration"]), "native")
    dirs = [float(d) for d in runs["directions"]]
    walks = np.concatenate([np.asarray(nh.walk_vector(runs[f"dir{d:g}_best_x"], d)) for d in dirs])
    w = jnp.asarray(walks)
    s = sim_.rollout(w)
    new, old = (np.asarray(nh.walk_fitness(sim_, s, w, None, in_place_levels=k)) for k in (1, 0))
    n = len(runs["dir0_best_f"])
    lines = ["| direction | seed | noise-free, in-place level judged (old) | not judged (issue 40) | fell at (s) |",
             "|---|---|---|---|---|"]
    for i, d in enumerate(dirs):
        for j in range(n):
            k = i * n + j
            ft = f"{float(s.fall_time[k]):.1f}" if bool(s.fallen[k]) else "-"
            mark = " **changed**" if abs(new[k] - old[k]) > 1e-3 else ""
            lines.append(f"| {d:g}° | {j} | {old[k]:.1f} | {new[k]:.1f}{mark} | {ft} |")
    changed = int(np.sum(np.abs(new - old) > 1e-3))
    return "\n".join(lines) + f"\n\n{changed} of {len(walks)} bests change."


def agreement_check(path, perturbations: int = 10, duration: float | None = None) -> str:
    """The agreement table of a study folder's reported bests (:mod:`.agreement`) and its different worlds."""
    from mjxgait.papers.niehaus2007 import agreement

    runs = nh.analysis.load_runs(path)
    res = agreement.agreement(runs, perturbations=perturbations, duration=duration)
    summary = agreement.agreement_summary(res)
    worlds = agreement.different_worlds(summary)
    walls = "; ".join(f"{b} alone {w['alone']:.0f} s, batch {w['batch']:.0f} s" for b, w in res["walls"].items())
    return (agreement.agreement_markdown(summary) + f"\n\n{perturbations} perturbations (1 % of each range) + the best"
            f" per direction, {res['duration']:g} s walks, noise-free ({walls}). Different worlds: "
            + (", ".join(f"{d:g}°" for d in worlds) or "none") + ".")


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    usage = {"readings": (1, 1), "drift": (2, 2), "agreement": (2, 4)}
    if not argv or argv[0] not in usage or not usage[argv[0]][0] <= len(argv) <= usage[argv[0]][1]:
        raise SystemExit(__doc__)
    if argv[0] == "agreement":
        print(agreement_check(argv[1], *([int(argv[2])] if len(argv) > 2 else []),
                              *([float(argv[3])] if len(argv) > 3 else [])))
    elif argv[0] == "readings":
        y, d = nh.gait.NIEHAUS2007_TABLE2[90]["stepOriginY"], nh.gait.NIEHAUS2007_TABLE2[90]["doubleSupport"]
        print(f"sideways step at which the soles meet (90° set, shipped soles): {float(nh.gait.sole_meeting_step_mm(y, d)):.1f} mm\n")
        print(readings_markdown(readings()))
    else:
        print(drift_check(argv[1]))


if __name__ == "__main__":
    main()
