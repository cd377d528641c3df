"""Re-identify the lima robot in the converged world (issue 39 items 1-2): is there a robot near the identified one on which x0 stands at every floor
friction 0.6 / 1.0 / 1.5 / 2.0, in the converged world (1 ms)? A (1+1)-ES over identify_lima's geometry
(``identify_lima.BOUNDS``, the gearbox stiffness widened to 15-160 N m/rad now that 1 ms integrates it, the
keyframe interval 0.3-0.5 s), native MuJoCo, identify_lima's own walk loop. Objective (minimised)::

    J = 10 * unstable_keyframes + sum over the frictions of 10 * (1 - stand_mu / T) + |d - 0.089 m| / 0.089 m

(``stand_mu``: seconds x0 stands at friction mu, up to T; ``d``: the centre of support's distance in the
start transition + one cycle at friction 1.0); with ``--step-weight W`` plus W x each sole's shortfall of
its unloaded travel share below 0.5 at friction 1.0 (:mod:`mjxgait.papers.lima.world`); with
``--converge-weight C`` plus C x each percent by which d at 1 ms differs from d at 0.5 ms beyond
:data:`CONVERGED_WITHIN` (issue 39 item 1: the explicit gearbox springs converged at the world's timestep).

The robot of record, ``models/simtwo_humanoid10_mipsd_1ms.xml`` (models/README.md), is the state
``scripts/lima_reidentify_probe_converged_state.json``, reached in four resumed stages (each ``--start`` the
previous stage's best; the first from the earlier probe's best, ``lima_reidentify_probe_state.json``, with its
stiffness x 0.45)::

    --seconds 10 --step-weight 10 --converge-weight 10 --scale 0.05 --stiffness-max 60 --seed 1   (154 steps)
    --seconds 10 --step-weight 10 --step-share 0.56 --converge-weight 10 --scale 0.03 --stiffness-max 60 --seed 2
    --seconds 10 --step-weight 10 --step-share 0.53 --converge-weight 10 --scale 0.03 --stiffness-max 60 --seed 3
    --seconds 30 --step-weight 10 --step-share 0.53 --converge-weight 10 --scale 0.02 --stiffness-max 60 --seed 4

(the last 56 steps: J = 0.032, x0 stands 30 s at every friction, d = 0.0864 m, 58 / 54 % unloaded).

Resumable: the best so far is written to ``--state`` after every improvement and read back on start.

    PYTHONPATH=. python scripts/lima_reidentify_probe.py --steps 100 --seconds 10 --state /tmp/lima_probe.json
    PYTHONPATH=. python scripts/lima_reidentify_probe.py --check --state /tmp/lima_probe.json   # the best, 30 s
    PYTHONPATH=. python scripts/lima_reidentify_probe.py --write-model models/simtwo_humanoid10_mipsd_1ms.xml \
        --state scripts/lima_reidentify_probe_converged_state.json                           # ship the best
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import identify_lima as il  # noqa: E402  (a sibling script: its geometry, model builder and walk loop)

FRICTIONS = (0.6, 1.0, 1.5, 2.0)
BOUNDS = {**il.BOUNDS, "stiffness": (15.0, 160.0), "interval": (0.3, 0.5)}
TIMESTEP = 0.001
#: the share of each sole's forward travel the issue asks to happen unloaded (a step, not a slide)
STEP_SHARE = 0.5
#: the relative change of d between 1 ms and 0.5 ms the search aims under (the issue's bound is 2 %)
CONVERGED_WITHIN = 0.015


def objective(g: il.Geometry, seconds: float, step_weight: float = 0.0, converge_weight: float = 0.0,
              step_share: float = STEP_SHARE):
    m = il.build(g)
    m.opt.timestep = TIMESTEP
    floor = m.geom("floor").id
    stands, d = {}, None
    for mu in FRICTIONS:
        m.geom_friction[floor, 0] = mu
        w = il.walk(m, "ankle_first", g.interval, seconds)
        stands[mu] = seconds if w["fall_t"] is None else w["fall_t"]
        if mu == 1.0:
            d = il.walk(m, "ankle_first", g.interval, 11 * g.interval)["d_support"]
    m.geom_friction[floor, 0] = 1.0
    ok, _ = il.keyframe_stability(m, "ankle_first")
    j = 10 * int((~ok).sum()) + sum(10 * (1 - s / seconds) for s in stands.values()) + abs(d - il.PAPER_F_X0) / il.PAPER_F_X0
    info = {"stands": stands, "d": d, "keyframes_ok": int(ok.sum())}
    if step_weight > 0:
        light = unloaded(g, seconds)
        j += step_weight * float(np.sum(np.clip(step_share - np.nan_to_num(light), 0.0, None)))
        info["unloaded"] = [round(float(v), 3) for v in light]
    if converge_weight > 0:
        m.opt.timestep = TIMESTEP / 2
        d_half = il.walk(m, "ankle_first", g.interval, 11 * g.interval)["d_support"]
        change = abs(d / d_half - 1.0) if d_half > 0 else 1.0
        j += converge_weight * 100 * max(0.0, change - CONVERGED_WITHIN)
        info["d_half_step"] = round(float(d_half), 5)
    return float(j), info


def unloaded(g: il.Geometry, seconds: float) -> np.ndarray:
    """(2,) the share of each sole's forward travel made unloaded at friction 1.0 (lima.world), up to the
    fall or ``seconds``."""
    import jax.numpy as jnp

    from mjxgait import robots
    from mjxgait.papers import lima
    from mjxgait.papers.lima import world
    from mjxgait.papers.lima.experiment import FALL_HEIGHT, walk_simulator

    r = robots.from_mjcf(candidate_xml(g, TIMESTEP), name="candidate")
    sim = walk_simulator(lima.LimaConfig(backend="native", interval=g.interval, duration=seconds), r)
    rec = world.walk_record(r, np.asarray(sim.controls(jnp.asarray(lima.x0()[None], jnp.float32))[0]))
    t = world.stand_time(rec, lima.LimaConfig().fall_tilt_deg, FALL_HEIGHT * r.stand_height)
    return world.unloaded_share(rec, t)[0]


def candidate_xml(g: il.Geometry, timestep: float) -> str:
    """The candidate as an MJCF string: identify_lima's geometry edits, its home key at the start pose
    (row 0 of eq. 3, feet on the floor), the timestep."""
    import mujoco

    m = il.build(g)
    d = mujoco.MjData(m)
    il.place(m, d, il.angles("ankle_first", il.X0[:1])[0])
    spec = il.edited_spec(g)
    key_qpos = d.qpos.copy()
    spec.key("home").qpos = list(key_qpos)
    spec.option.timestep = timestep
    return spec.to_xml()


def write_model(g: il.Geometry, path: str, state: str) -> None:
    """The candidate as a model file: :func:`candidate_xml` at :data:`TIMESTEP`, named after the file, with a
    header saying what it is and where it came from."""
    name = os.path.splitext(os.path.basename(path))[0]
    xml = candidate_xml(g, TIMESTEP).replace('<mujoco model="simtwo_humanoid10_mipsd">', f'<mujoco model="{name}">', 1)
    values = ", ".join(f"{k} {v:.5g}" for k, v in dataclasses.asdict(g).items())
    header = (f'<mujoco model="{name}">\n'
              "  <!-- simtwo_humanoid10_mipsd re-identified at 1 ms (issue 39; models/README.md \"lima\"): the MIPSD-like model -->\n"
              "  <!-- (P servo + series-spring gearbox, no backlash, no omega_ref loop) with the geometry, torso mass, gearbox -->\n"
              "  <!-- stiffness and keyframe interval of the search scripts/lima_reidentify_probe.py, so that the printed x0 stands -->\n"
              "  <!-- 30 s at floor friction 0.6-2.0, steps at friction 1.0 (>= half of each sole's forward travel unloaded), walks -->\n"
              "  <!-- about the paper's 0.089 m and is converged at this model's 1 ms (within 2 % of 0.5 ms). Written by that script's -->\n"
              f"  <!-- --write-model from {os.path.basename(state)}: {values} -->\n")
    body = "\n".join(line for line in xml.splitlines()[1:] if "<!--" not in line)  # the source's comments are its own
    with open(path, "w") as f:
        f.write(header + body + "\n")


def check(g: il.Geometry, seconds: float) -> None:
    """The candidate through mjxgait's pipeline and lima.world: f(x0) at 2 / 1 / 0.5 ms, and at 1 and 0.5 ms
    the time x0 stands and the unloaded share of each sole's forward travel at every friction."""
    import jax.numpy as jnp

    from mjxgait import robots
    from mjxgait.papers import lima
    from mjxgait.papers.lima import fitness, world
    from mjxgait.papers.lima.experiment import FALL_HEIGHT, walk_simulator

    cfg = lima.LimaConfig(backend="native", interval=g.interval, duration=round(11 * g.interval, 6))
    x = jnp.asarray(lima.x0()[None], jnp.float32)
    print("| timestep | f(x0) (m) | friction | stands (s) | unloaded L / R | in the air L / R |")
    print("|---|---|---|---|---|---|")
    for dt in (0.002, 0.001, 0.0005):
        r = robots.from_mjcf(candidate_xml(g, dt), name=f"candidate_{dt:g}")
        out = walk_simulator(cfg, r).rollout(x)
        f = float(fitness.walk_distance(out)[0])
        print(f"| {1e3 * dt:g} ms | {f:.4f}{' (falls)' if bool(out.fallen[0]) else ''} | | | | |", flush=True)
        if dt == 0.002:
            continue
        for mu in FRICTIONS:
            rm = robots.with_edits(r, world.floor_friction_edit(mu))
            sim = walk_simulator(lima.LimaConfig(backend="native", interval=g.interval, duration=seconds), rm)
            rec = world.walk_record(rm, np.asarray(sim.controls(x)[0]))
            t = world.stand_time(rec, cfg.fall_tilt_deg, FALL_HEIGHT * rm.stand_height)
            light, air = world.unloaded_share(rec, t)
            print(f"| {1e3 * dt:g} ms | | {mu:g} | {t:.2f} | {100 * light[0]:.0f} / {100 * light[1]:.0f} % | "
                  f"{100 * air[0]:.0f} / {100 * air[1]:.0f} % |", flush=True)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=100)
    ap.add_argument("--seconds", type=float, default=10.0, help="walk length T at each friction")
    ap.add_argument("--scale", type=float, default=0.1, help="ES step, x each bound's width")
    ap.add_argument("--state", default="lima_probe.json")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--step-weight", type=float, default=0.0,
                    help="add W * sum over the soles of max(0, 0.5 - unloaded share at friction 1.0) to J")
    ap.add_argument("--converge-weight", type=float, default=0.0,
                    help="add C * each percent d(1 ms) differs from d(0.5 ms) beyond CONVERGED_WITHIN to J")
    ap.add_argument("--step-share", type=float, default=STEP_SHARE,
                    help="the unloaded share the --step-weight term aims at (above 0.5: a margin)")
    ap.add_argument("--stiffness-max", type=float, default=None, help="cap the gearbox stiffness bound, N m/rad")
    ap.add_argument("--start", default=None, help="a state file to start a new search from (its best)")
    ap.add_argument("--check", action="store_true", help="walk the state's best through mjxgait (30 s) and stop")
    ap.add_argument("--write-model", default=None, help="write the state's best as a model file (at 1 ms) and stop")
    a = ap.parse_args()
    if a.write_model:
        with open(a.state) as f:
            write_model(il.Geometry(**json.load(f)["g"]), a.write_model, a.state)
        return
    if a.check:
        with open(a.state) as f:
            check(il.Geometry(**json.load(f)["g"]), 30.0)
        return
    if os.path.exists(a.state):
        with open(a.state) as f:
            s = json.load(f)
        g, best, info, done = il.Geometry(**s["g"]), s["J"], s["info"], s["steps"]
    else:
        done = 0
        g = il.IDENTIFIED
        if a.start:
            with open(a.start) as f:
                g = il.Geometry(**json.load(f)["g"])
        best, info = objective(g, a.seconds, a.step_weight, a.converge_weight, a.step_share)
    print(f"start J = {best:.3f} {info}", flush=True)
    bounds = dict(BOUNDS)
    if a.stiffness_max is not None:
        bounds["stiffness"] = (BOUNDS["stiffness"][0], a.stiffness_max)
    rng = np.random.default_rng([a.seed, done])  # a resumed run draws on from where it stopped
    for i in range(done, a.steps):
        cand = il.Geometry(**{k: float(np.clip(getattr(g, k) + a.scale * (b[1] - b[0]) * rng.normal(), *b))
                              for k, b in bounds.items()})
        j, ci = objective(cand, a.seconds, a.step_weight, a.converge_weight, a.step_share)
        if j < best:
            g, best, info = cand, j, ci
            print(f"{i}: J = {j:.3f} {ci} {g}", flush=True)
        with open(a.state, "w") as f:
            json.dump({"g": dataclasses.asdict(g), "J": best, "info": {**info, "stands": {str(k): v for k, v in
                       info["stands"].items()}}, "steps": i + 1}, f)
    print(f"best J = {best:.3f} {info} {g}")


if __name__ == "__main__":
    main()
