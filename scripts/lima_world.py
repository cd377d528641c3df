"""The lima world checks (issue 39), on native MuJoCo on the CPU (single walks; seconds to a few minutes).

``convergence``: f(x0) (the paper's printed x0, the pipeline's fitness) under each integrator at several
timesteps, the rigid control, and every stored best of the runs file re-walked at 2 ms (shipped), 1 ms
(converged), 0.5 ms and 0.25 ms, with each score's spread under a 0.01 deg jitter of the gait.

``stability``: x0 walked up to 30 s in a plain MuJoCo loop at floor friction 0.6 / 1.0 / 1.5 / 2.0 in the
shipped and the converged world: the time it stands (fall onset: torso tilt > 30 deg or below half its
standing height) and the share of each sole's forward travel made unloaded (its floor contact carries
< 5 % of the robot's weight) and in the air (no floor contact), up to the fall or 30 s.

``stiffness``: f(x0) with every gearbox spring scaled x0.5 / x1 / x2 / x4, in both worlds.

    PYTHONPATH=. python scripts/lima_world.py convergence [--runs notebooks/lima]
    PYTHONPATH=. python scripts/lima_world.py stability [--seconds 30]
    PYTHONPATH=. python scripts/lima_world.py stiffness

Result (2-core shared CPU, native MuJoCo 3.17, issue 39):

* f(x0): implicitfast 0.1148 / 0.0818 / 0.0807 / 0.0805 m at 2 / 1 / 0.5 / 0.25 ms (4 ms blows up); RK4 0.0813 /
  0.0807 at 2 / 1 ms; discrete (implicit stiffness, native only) 0.0814 / 0.0813 / 0.0817; the rigid control
  0.1188 / 0.1184 / 0.1186 at 4 / 2 / 1 ms. The converged world (1 ms) changes f(x0) by 1.3 % to 0.5 ms;
* the 12 stored bests (found at 2 ms) move -0.2 ... -23 % from 2 to 1 ms; from 1 to 0.5 ms 8 of 12 move < 2 %
  (largest 12.9 %), from 0.5 to 0.25 ms 10 of 12 (sa 4: +13 %, a gait whose score spans 14 % under a 0.01 deg
  jitter at 0.5 ms). Median gain over x0: +17 % at 2 ms, +42 % at 1 ms, +37 % at 0.5 ms, +40 % at 0.25 ms;
* stability: x0 stands 30 s at friction 0.6 and 1.0 and falls at 1.89 s (1.5) and 1.75 s (2.0) in both
  worlds; 17-43 % of a sole's forward travel is unloaded (< 5 % of the weight), not the >= 50 % of a step;
* stiffness x0.5 / x1 / x2 / x4: 0.0146 (falls) / 0.1148 / 0.0550 (falls) / blows up at 2 ms;
  0.0145 (falls) / 0.0818 / 0.1170 / 0.1202 at 1 ms; 0.0146 (falls) / 0.0807 / 0.0931 / 0.1164 at 0.5 ms.
"""

from __future__ import annotations

import argparse

import jax.numpy as jnp
import mujoco
import numpy as np

from mjxgait import robots
from mjxgait.papers import lima
from mjxgait.papers.lima import fitness, records, world
from mjxgait.papers.lima.experiment import FALL_HEIGHT, walk_simulator

INTEGRATORS = {"implicitfast": mujoco.mjtIntegrator.mjINT_IMPLICITFAST, "euler": mujoco.mjtIntegrator.mjINT_EULER,
               "rk4": mujoco.mjtIntegrator.mjINT_RK4, "discrete": mujoco.mjtIntegrator.mjINT_DISCRETE}
#: (integrator, timesteps in s) of the convergence table; MJX steps Euler, RK4 and implicitfast only
SWEEP = (("implicitfast", (0.004, 0.002, 0.001, 0.0005, 0.00025)), ("euler", (0.002, 0.001, 0.0005)),
         ("rk4", (0.002, 0.001)), ("discrete", (0.002, 0.001, 0.0005)))
FRICTIONS = (0.6, 1.0, 1.5, 2.0)
STIFFNESS_SCALES = (0.5, 1.0, 2.0, 4.0)
#: the jitter of the bests' sensitivity column: walks per gait, and the per-angle std (degrees)
JITTER_WALKS, JITTER_DEG = 6, 0.01


def setting(robot: robots.Robot, integrator: str, dt: float) -> robots.Robot:
    return robots.with_edits(robot, robots.option_edit(f"{integrator}_{dt:g}", timestep=dt,
                                                       integrator=INTEGRATORS[integrator]))


def walk(robot: robots.Robot, xs: np.ndarray, duration: float | None = None, name: str = lima.config.MIPSD_ROBOT):
    """f and fallen of the (n, 100) gaits xs on ``robot`` (the pipeline's native walk at the keyframe interval of
    the lima model ``name`` it was made from)."""
    cfg = lima.config.robot_config(name, backend="native", **({} if duration is None else {"duration": duration}))
    out = walk_simulator(cfg, robot).rollout(jnp.asarray(xs, jnp.float32))
    return np.asarray(fitness.walk_distance(out)), np.asarray(out.fallen), np.asarray(out.unstable)


def _mark(fell, unstable):
    return " (blows up)" if unstable else (" (falls)" if fell else "")


def convergence(runs: str) -> None:
    x0 = lima.x0()[None]
    mipsd, rigid = robots.load(lima.config.MIPSD_ROBOT), robots.load(lima.config.RIGID_ROBOT)
    print("f(x0), native MuJoCo, MIPSD-like model (P servo + series spring, no backlash, no omega_ref loop)\n")
    print("| integrator | timestep | f(x0) (m) | vs half the timestep | MJX steps it |")
    print("|---|---|---|---|---|")
    for integ, dts in SWEEP:
        fs = [walk(setting(mipsd, integ, dt), x0) for dt in dts]
        for i, (dt, (f, fell, bad)) in enumerate(zip(dts, fs)):
            ok = i + 1 < len(dts) and not (bad[0] or fell[0] or fs[i + 1][1][0] or fs[i + 1][2][0])
            nxt = f"{100 * (f[0] / fs[i + 1][0][0] - 1):+.1f} %" if ok else "–"
            print(f"| {integ} | {1e3 * dt:g} ms | {f[0]:.4f}{_mark(fell[0], bad[0])} | {nxt} | "
                  f"{'no' if integ == 'discrete' else 'yes'} |")
    for dt in (0.004, 0.002, 0.001):
        f, fell, bad = walk(setting(rigid, "implicitfast", dt), x0)
        print(f"| rigid control, implicitfast | {1e3 * dt:g} ms | {f[0]:.4f}{_mark(fell[0], bad[0])} | | yes |")
    z = records.load_runs(runs)  # the study folder (notebooks/lima/)
    labels = [f"ssa {i}" for i in range(len(z["ssa_best_f"]))] + [f"sa {i}" for i in range(len(z["sa_best_f"]))]
    xs = np.concatenate([x0, z["ssa_best_x"], z["sa_best_x"]])
    stored = np.concatenate([[float(z["f_x0"])], z["ssa_best_f"], z["sa_best_f"]])
    dts = (0.002, world.CONVERGED_TIMESTEP, 0.0005, 0.00025)
    res = [walk(setting(mipsd, "implicitfast", dt), xs) for dt in dts]
    f = np.stack([r[0] for r in res])  # (4, n)
    fell = np.stack([r[1] for r in res])
    spread = [jitter_spread(setting(mipsd, "implicitfast", dt), xs) for dt in dts[1:3]]
    print(f"\nStored bests ({runs}) re-walked, implicitfast; jitter: the range of f over {JITTER_WALKS} walks of the "
          f"gait plus N(0, {JITTER_DEG:g} deg) per angle, over its median; gain = f / f(x0) - 1 at the same timestep\n")
    print("| gait | stored (m) | 2 ms | 1 ms | 0.5 ms | 0.25 ms | 1 -> 0.5 ms | 0.5 -> 0.25 ms | jitter 1 ms | "
          "jitter 0.5 ms | gain 2 ms | gain 1 ms | gain 0.5 ms |")
    print("|---" * 13 + "|")
    for i, lab in enumerate(["x0"] + labels):
        cells = [f"{f[j, i]:.4f}{' (falls)' if fell[j, i] else ''}" for j in range(4)]
        gains = ["–" if i == 0 else f"{100 * (f[j, i] / f[j, 0] - 1):+.0f} %" for j in range(3)]
        print(f"| {lab} | {stored[i]:.4f} | {' | '.join(cells)} | {100 * (f[2, i] / f[1, i] - 1):+.1f} % | "
              f"{100 * (f[3, i] / f[2, i] - 1):+.1f} % | {100 * spread[0][i]:.1f} % | {100 * spread[1][i]:.1f} % | "
              f"{' | '.join(gains)} |")
    print()
    for a, b in ((1, 2), (2, 3)):
        move = np.abs(f[b, 1:] / f[a, 1:] - 1)
        print(f"bests, {1e3 * dts[a]:g} -> {1e3 * dts[b]:g} ms: {int(np.sum(move < 0.02))} of {move.size} move < 2 %, "
              f"largest {100 * move.max():.1f} %, median {100 * np.median(move):.1f} %")
    print("median gain over x0: " + ", ".join(f"{1e3 * dt:g} ms {100 * np.median(f[j, 1:] / f[j, 0] - 1):+.0f} %"
                                              for j, dt in enumerate(dts)))


def jitter_spread(robot: robots.Robot, xs: np.ndarray) -> np.ndarray:
    """(n,) the range of f over :data:`JITTER_WALKS` walks of each gait of ``xs`` plus N(0, JITTER_DEG)
    per angle, over the median: how far a score moves under a perturbation far below the search's
    resolution (a gait near a bifurcation, e.g. a foot that catches or not, moves by more than its
    integration error)."""
    rng = np.random.default_rng(0)
    xj = np.repeat(xs, JITTER_WALKS, axis=0) + rng.normal(0.0, JITTER_DEG, (len(xs) * JITTER_WALKS, xs.shape[1]))
    f = walk(robot, xj)[0].reshape(len(xs), JITTER_WALKS)
    return (f.max(axis=1) - f.min(axis=1)) / np.median(f, axis=1)


def x0_record(robot: robots.Robot, seconds: float, name: str) -> world.WalkRecord:
    sim = walk_simulator(lima.config.robot_config(name, backend="native", duration=seconds), robot)
    return world.walk_record(robot, np.asarray(sim.controls(jnp.asarray(lima.x0()[None], jnp.float32))[0]))


def stability(seconds: float, name: str) -> None:
    cfg = lima.config.robot_config(name)
    print(f"x0 walked up to {seconds:g} s (plain MuJoCo loop); unloaded: the sole's floor contact < "
          f"{100 * world.UNLOADED_SHARE_OF_WEIGHT:g} % of the weight; shares of each sole's forward travel up to the "
          "fall or the end\n")
    print(f"{name}\n")
    print(f"| world | floor friction | stands (s) | d({cfg.duration:g} s) (m) | unloaded L / R | in the air L / R |")
    print("|---|---|---|---|---|---|")
    for w in world.WORLDS:
        for mu in FRICTIONS:
            r = world.in_world(robots.with_edits(robots.load(name), world.floor_friction_edit(mu)), w)
            rec = x0_record(r, seconds, name)
            t = world.stand_time(rec, cfg.fall_tilt_deg, FALL_HEIGHT * r.stand_height)
            light, air = world.unloaded_share(rec, t)
            fell = " (falls)" if t < seconds - 1e-9 else ""
            print(f"| {w} ({1e3 * r.timestep:g} ms) | {mu:g} | {t:.2f}{fell} | "
                  f"{world.support_distance(rec, min(t, cfg.duration)):.4f} | "
                  f"{100 * light[0]:.0f} / {100 * light[1]:.0f} % | {100 * air[0]:.0f} / {100 * air[1]:.0f} % |")


def stiffness(name: str) -> None:
    x0 = lima.x0()[None]
    base = robots.load(name)
    k = float(base.model.jnt_stiffness.max())  # the gearbox springs (the only stiff joints)
    cols = {f"{n} ({1e3 * world.in_world(base, n).timestep:g} ms)": (lambda r, n=n: world.in_world(r, n))
            for n in world.WORLDS}
    print(f"f(x0) on {name} with every gearbox spring's stiffness scaled (identified {k:.4g} N m/rad); implicitfast\n")
    print("| stiffness | " + " | ".join(cols) + " |")
    print("|---" * (1 + len(cols)) + "|")
    for s in STIFFNESS_SCALES:
        r0 = base if s == 1.0 else robots.with_edits(base, world.stiffness_edit(s))
        cells = []
        for make in cols.values():
            f, fell, bad = walk(make(r0), x0, name=name)
            cells.append(f"{f[0]:.4f}{_mark(fell[0], bad[0])}")
        print(f"| x{s:g} ({k * s:.4g} N m/rad) | " + " | ".join(cells) + " |")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--robot", default=lima.config.MIPSD_ROBOT, choices=tuple(lima.config.IDENTIFIED_INTERVAL),
                    help="the lima model of the stability and stiffness tables")
    sub = ap.add_subparsers(dest="cmd", required=True)
    sub.add_parser("convergence").add_argument("--runs", default="notebooks/lima")
    sub.add_parser("stability").add_argument("--seconds", type=float, default=30.0)
    sub.add_parser("stiffness")
    a = ap.parse_args()
    if a.cmd == "convergence":
        convergence(a.runs)
    elif a.cmd == "stability":
        stability(a.seconds, a.robot)
    else:
        stiffness(a.robot)


if __name__ == "__main__":
    main()
