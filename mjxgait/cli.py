"""Command line: ``python -m mjxgait.cli demo`` (the README's first command) and
``python -m mjxgait.cli run NAME [--seeds N] [--set key=value ...]``.

Every run writes a results folder: ``config.json`` (experiment, overrides, device, versions),
``history.csv`` (per seed and iteration), ``best_params.md`` (the best parameter set as a table),
``summary.json`` (best fitness per seed, wall time), ``learning_curve.png`` and, where OpenGL is
available, ``best_gait.gif`` (the best gait, rendered in real time).
"""

from __future__ import annotations

import argparse
import csv
import datetime as _dt
import json
import pathlib
import sys
import time

import jax
import numpy as np


def _parse_overrides(pairs: list[str]) -> dict:
    out = {}
    for pair in pairs:
        if "=" not in pair:
            raise SystemExit(f"--set takes key=value, got {pair!r}")
        k, v = pair.split("=", 1)
        try:
            out[k] = json.loads(v)
        except json.JSONDecodeError:
            out[k] = v
    return out


def write_results(exp, result, out: pathlib.Path, *, wall_s: float, overrides: dict, seeds: int,
                  video: bool = True) -> dict:
    """Write the results folder of one experiment run; returns the summary dict."""
    from mjxgait import viz

    out.mkdir(parents=True, exist_ok=True)
    h = jax.tree.map(np.asarray, result.history)
    best_f = np.asarray(result.best_f)
    best_seed = int(np.argmax(best_f))
    best_x = np.asarray(result.best_x)[best_seed]
    device = jax.devices()[0]
    config = {
        "experiment": exp.name, "overrides": overrides, "seeds": seeds, "iterations": exp.iterations,
        "config": exp.config, "device": f"{device.platform}: {device.device_kind}",
        "jax": jax.__version__, "created": _dt.datetime.now().isoformat(timespec="seconds"),
    }
    (out / "config.json").write_text(json.dumps(config, indent=2, default=str))
    with open(out / "history.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        fields = ["best", "iteration_best", "mean", "best_half_mean", "evaluations", "invalid"]
        w.writerow(["seed", "iteration"] + fields)
        for s in range(h.best.shape[0]):
            for i in range(h.best.shape[1]):
                w.writerow([s, i] + [getattr(h, f)[s, i].item() for f in fields])
    space = exp.problem.space
    (out / "best_params.md").write_text(
        f"# Best parameters ({exp.name}, seed {best_seed}, fitness {best_f[best_seed]:.3f})\n\n"
        + viz.param_table(space, best_x, markdown=True) + "\n"
    )
    summary = {
        "best_fitness": float(best_f[best_seed]), "best_seed": best_seed,
        "best_fitness_per_seed": best_f.tolist(), "median_best_fitness": float(np.median(best_f)),
        "initial_median_fitness": float(np.median(h.mean[:, 0])),
        "evaluations_per_seed": int(np.asarray(result.evaluations).reshape(-1)[0]), "wall_s": wall_s,
        "best_params": space.to_dict(best_x),
    }
    if exp.simulator is not None:  # re-simulate the best gait once: did it walk straight, fall?
        s = exp.simulator.rollout(space.expand(best_x)[None])
        summary["best_gait"] = {
            "fallen": bool(s.fallen[0]), "lateral_drift_m": float(s.final_xyz[0, 1] - s.torso_xyz[0, 0, 1]),
            "heading_change_deg": float(np.rad2deg(s.torso_rpy[0, -1, 2] - s.start_yaw[0])),
            "foot_contact": np.asarray(s.foot_contact[0]).round(3).tolist(),
        }
        if video:
            try:
                viz.render_gait_gif(exp.simulator, np.asarray(space.expand(best_x)), out / "best_gait.gif")
                summary["video"] = "best_gait.gif"
            except Exception as e:  # no OpenGL here: say so, keep every other result
                summary["video"] = f"skipped: {type(e).__name__}: {e}"
                print(f"video of the best gait skipped ({type(e).__name__}: {e}); set MUJOCO_GL=egl or osmesa")
    (out / "summary.json").write_text(json.dumps(summary, indent=2))
    viz.save_learning_curve(result.history, out / "learning_curve.png", ylabel=exp.fitness_label,
                            title=f"{exp.name} {exp.config.get('schedule', '')}: median and IQR of {seeds} seeds")
    return summary


def run_experiment(name: str, *, seeds: int, overrides: dict, out: pathlib.Path | None, key: int = 0) -> dict:
    from mjxgait import cache, experiments

    folder = cache.enable()
    exp = experiments.get(name, **overrides)
    if out is None:
        stamp = _dt.datetime.now().strftime("%Y%m%d-%H%M%S")
        out = pathlib.Path("results") / f"{name}-{stamp}"
    print(f"{name}: {seeds} seed(s) x {exp.iterations} iterations on {jax.devices()[0].device_kind} "
          f"(backend {exp.config.get('backend', '-')}; compile cache {folder})", flush=True)
    t0 = time.perf_counter()
    result = exp.run(seeds=seeds, key=jax.random.PRNGKey(key), progress=True)
    wall = time.perf_counter() - t0
    summary = write_results(exp, result, out, wall_s=wall, overrides=overrides, seeds=seeds)
    print(f"best fitness {summary['best_fitness']:.2f} (median over seeds {summary['median_best_fitness']:.2f}, "
          f"random initial particles {summary['initial_median_fitness']:.2f}) in {wall:.1f} s")
    print(f"results written to {out.resolve()}")
    return summary


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="mjxgait", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="cmd", required=True)
    d = sub.add_parser("demo", help="optimise the rong2009 Aibo trot (eq. 8 APSO), a few minutes on a CPU")
    d.add_argument("--seeds", type=int, default=4)
    d.add_argument("--out", type=pathlib.Path, default=pathlib.Path("results/demo"))
    r = sub.add_parser("run", help="run a paper reproduction by name")
    r.add_argument("name")
    r.add_argument("--seeds", type=int, default=1)
    r.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="experiment override, repeatable")
    r.add_argument("--out", type=pathlib.Path)
    r.add_argument("--key", type=int, default=0, help="base PRNG seed")
    args = ap.parse_args(argv)
    if args.cmd == "demo":
        summary = run_experiment("rong2009", seeds=args.seeds, overrides={"schedule": "eq8"}, out=args.out)
        print(f"best forward speed {summary['best_fitness']:.1f} cm/s")
    else:
        run_experiment(args.name, seeds=args.seeds, overrides=_parse_overrides(args.set), out=args.out, key=args.key)
    return 0


if __name__ == "__main__":
    sys.exit(main())
