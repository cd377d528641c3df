"""How closely the MJX and native MuJoCo backends agree on random rong2009 trots.

    python scripts/backend_agreement.py [--gaits N] [--duration S] [--out DIR] [--seed K] [--robot NAME]
                                        [--params-npz FILE]

Simulates N random rong2009 parameter vectors (uniform in ``RONG2009_LOWER/UPPER``, the trot of
``mjxgait.mg.papers.rong2009.controller``) on both backends and compares the forward speed
(``mjxgait.fitness.forward_speed``, cm/s; a fall scores 0) and the foot-contact fractions.
Writes DIR/agreement.json and DIR/agreement.md (default results/backend_agreement) with, over all
gaits and over the gaits neither backend lets fall: mean delta (MJX - native), mean |delta|,
max |delta| of the speed, their Pearson correlation, and how many gaits fall on one backend only.
``--params-npz FILE`` compares the optimised gaits stored in FILE instead (its ``best_x`` array, any
leading axes, e.g. the notebook's ``rong2009_runs.npz``: every seed's best of every arm).
"""

from __future__ import annotations

import argparse
import json
import pathlib
import time
import mjxgait as mg


def _stats(a, b):
    import numpy as np

    d = a - b
    corr = float(np.corrcoef(a, b)[0, 1]) if len(a) > 1 and a.std() > 0 and b.std() > 0 else float("nan")
    return {"n": int(len(a)), "mean_delta": float(d.mean()) if len(d) else float("nan"),
            "mean_abs_delta": float(np.abs(d).mean()) if len(d) else float("nan"),
            "max_abs_delta": float(np.abs(d).max()) if len(d) else float("nan"), "correlation": corr}


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--gaits", type=int, default=64)
    ap.add_argument("--duration", type=float, default=2.0)
    ap.add_argument("--out", default="results/backend_agreement")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--robot", default="aibo_ers7")
    ap.add_argument("--params-npz", help="compare the gaits in this file's best_x instead of random ones")
    args = ap.parse_args(argv)

    import jax
    import jax.numpy as jnp
    import numpy as np

    from mjxgait import fitness, robots, sim
    from mjxgait.papers.rong2009 import gait as rong

    robot = robots.load(args.robot)
    controller = mg.papers.rong2009.controller(robot)
    if args.params_npz:
        with np.load(args.params_npz) as z:
            x = jnp.asarray(z["best_x"].reshape(-1, len(rong.RONG2009_LOWER)), jnp.float32)
        args.gaits = int(x.shape[0])
    else:
        x = jax.random.uniform(jax.random.PRNGKey(args.seed), (args.gaits, len(rong.RONG2009_LOWER)),
                               minval=jnp.asarray(rong.RONG2009_LOWER), maxval=jnp.asarray(rong.RONG2009_UPPER))
    out, walls = {}, {}
    for backend in ("native", "mjx"):
        s = sim.Simulator(robot, controller, duration=args.duration, backend=backend)
        t0 = time.perf_counter()
        summ = jax.block_until_ready(s.rollout(x))
        walls[backend] = time.perf_counter() - t0
        out[backend] = summ
    v = {k: np.asarray(fitness.forward_speed(s), np.float64) for k, s in out.items()}
    fallen = {k: np.asarray(s.fallen | s.unstable) for k, s in out.items()}
    both_up = ~fallen["native"] & ~fallen["mjx"]
    contact = {k: np.asarray(s.foot_contact, np.float64) for k, s in out.items()}
    report = {
        "robot": args.robot, "gaits": args.gaits, "source": args.params_npz or "random", "duration_s": args.duration, "seed": args.seed,
        "device": str(jax.devices()[0].device_kind if jax.devices()[0].platform != "cpu" else "cpu"),
        "speed_cm_s_all": _stats(v["mjx"], v["native"]),
        "speed_cm_s_neither_fell": _stats(v["mjx"][both_up], v["native"][both_up]),
        "falls": {"native": int(fallen["native"].sum()), "mjx": int(fallen["mjx"].sum()),
                  "one_backend_only": int((fallen["native"] != fallen["mjx"]).sum())},
        "foot_contact_mean_abs_delta": float(np.abs(contact["mjx"] - contact["native"]).mean()),
        "foot_contact_max_abs_delta": float(np.abs(contact["mjx"] - contact["native"]).max()),
        "wall_s_incl_compile": walls,
        "speed_cm_s": {"native": v["native"].round(3).tolist(), "mjx": v["mjx"].round(3).tolist()},
    }
    d = pathlib.Path(args.out)
    d.mkdir(parents=True, exist_ok=True)
    (d / "agreement.json").write_text(json.dumps(report, indent=1))
    rows = ["| gaits | n | mean Δ (cm/s) | mean abs Δ | max abs Δ | correlation |", "|---|---|---|---|---|---|"]
    for label, key in (("all (falls score 0)", "speed_cm_s_all"), ("neither fell", "speed_cm_s_neither_fell")):
        st = report[key]
        rows.append(f"| {label} | {st['n']} | {st['mean_delta']:+.3f} | {st['mean_abs_delta']:.3f} | "
                    f"{st['max_abs_delta']:.3f} | {st['correlation']:.4f} |")
    what = f"optimised ({args.params_npz})" if args.params_npz else "random"
    md = (f"# MJX vs native MuJoCo: forward speed of {args.gaits} {what} rong2009 trots, {args.duration} s, "
          f"{args.robot}, device {report['device']}\n\nΔ = MJX − native.\n\n" + "\n".join(rows) +
          f"\n\nFalls: native {report['falls']['native']}, MJX {report['falls']['mjx']}, on one backend only "
          f"{report['falls']['one_backend_only']}. Foot-contact fractions: mean |Δ| "
          f"{report['foot_contact_mean_abs_delta']:.4f}, max |Δ| {report['foot_contact_max_abs_delta']:.4f}.\n")
    (d / "agreement.md").write_text(md)
    print(md)
    return report


if __name__ == "__main__":
    main()
