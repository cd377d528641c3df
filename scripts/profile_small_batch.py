"""Why small batches leave a GPU idle, and what the fixed-iteration solver loop changes.

    python scripts/profile_small_batch.py latency [--batches 1,1024,16384] [--duration 1.0] [--out DIR]
    python scripts/profile_small_batch.py study [--seeds 100] [--iterations 30] [--duration 5.0]
                                                [--big-seeds 1000] [--big-iterations 3] [--out DIR]

``latency``: bare ``mjx.step`` scans of the 12-joint ``aibo_ers7`` (as ``bench.py``'s ``mjx_raw``)
at each batch, with MJX's early-exit solver ``while_loop`` and with the fixed-length scan
(``solver_loop="fixed"``, :func:`mjxgait.sim.mjx_backend.fixed_iteration_solver`), and at 1 024
under two XLA flags (``--xla_gpu_enable_while_loop_double_buffering``, command buffers with
while loops). Per row: time per physics step, and the kernels one physics step launches, counted
in XLA's optimised HLO of ``vmap(mjx.step)`` (every kernel-launching instruction of the entry and
of loop bodies, a loop body counted ``trip count`` times; MJX's while loop has no known trip
count and is counted at ``opt.iterations``). Time per step at batch 1 over that count is the
floor one kernel launch sets.

``study``: the rong2009 study of both inertia schedules (eq. 7 and eq. 8), ``seeds`` seeds each,
``iterations`` iterations of 10 particles, ``duration`` s walks:

* ``before`` — the way it ran before: MJX's solver while loop, one ``run_seeds`` call per
  schedule, one after the other;
* ``after`` — the fixed solver loop and both schedules fused into one ``run_sweep`` call (one
  batch of 2 x seeds x 10 walks);
* ``after, second process`` — the same in a new process with the persistent compile cache that
  the first one filled (what a user's second run costs);
* ``big`` — ``big_seeds`` seeds of both schedules (after), ``big_iterations`` iterations timed
  warm and extrapolated to ``iterations`` (labelled so).

Every measurement runs in its own process with its own, initially empty compile cache, so cold
means cold. Writes DIR/profile_small_batch.json (default results/bench) with the device named.
"""

from __future__ import annotations

import argparse
import json
import os
import pathlib
import re
import subprocess
import sys
import tempfile
import time

FLAGS = {
    "default": "",
    "while_double_buffering": "--xla_gpu_enable_while_loop_double_buffering=true",
    "command_buffers": "--xla_gpu_enable_command_buffer=+FUSION,+CUBLAS,+CUSTOM_CALL,+WHILE,+CONDITIONAL",
}
# HLO instructions that launch no kernel of their own
_FREE = {"parameter", "constant", "get-tuple-element", "tuple", "bitcast", "after-all", "partition-id",
         "replica-id", "opt-barrier", "add-dependency", "copy-start", "copy-done"}


# --- kernel count from optimised HLO text -------------------------------------------------------
def _computations(hlo: str) -> dict[str, list[str]]:
    comps, name = {}, None
    for line in hlo.splitlines():
        head = re.match(r"^(ENTRY\s+)?%?([\w.\-]+)\s.*\{\s*$", line)
        if head and not line.startswith(" "):
            name = "ENTRY" if head.group(1) else head.group(2)
            comps[name] = []
        elif line.strip() == "}":
            name = None
        elif name is not None and "=" in line:
            comps[name].append(line.strip())
    return comps


def kernels_per_call(hlo: str, unknown_trip_count: int) -> int:
    """Kernel launches of one execution of the ENTRY computation of optimised HLO ``hlo``:
    every instruction except those in ``_FREE``; a ``while`` counts its body's kernels times its
    known trip count (``unknown_trip_count`` when XLA knows none) plus its condition's; a
    ``conditional`` its largest branch; a ``call`` its callee. Fused computations are one kernel."""
    comps = _computations(hlo)

    def count(name: str, seen=()) -> int:
        total = 0
        for line in comps.get(name, []):
            op = re.search(r"=\s*(?:\S+\s+)?([\w\-]+)\(", line) or re.search(r"\s([\w\-]+)\(", line)
            op = op.group(1) if op else ""
            if op in _FREE:
                continue
            if op == "while":
                body = re.search(r"body=%?([\w.\-]+)", line).group(1)
                cond = re.search(r"condition=%?([\w.\-]+)", line).group(1)
                trips = re.search(r'known_trip_count"?:\{"n":"(\d+)"', line)
                n = int(trips.group(1)) if trips else unknown_trip_count
                total += n * (count(body) + (0 if trips else count(cond) + 1))  # + predicate copy
            elif op == "conditional":
                branches = re.findall(r"%([\w.\-]+)", line.split("branch_computations=")[-1].split("}")[0])
                total += 1 + max((count(b) for b in branches), default=0)
            elif op == "call":
                total += count(re.search(r"to_apply=%?([\w.\-]+)", line).group(1))
            else:
                total += 1
        return total

    return count("ENTRY")


# --- one measurement per process ----------------------------------------------------------------
def _device():
    import jax

    d = jax.devices()[0]
    return f"cpu ({os.cpu_count()} cores)" if d.platform == "cpu" else d.device_kind


def latency_row(batch: int, solver_loop: str, flags: str, duration: float) -> dict:
    import jax
    import jax.numpy as jnp
    from mujoco import mjx

    from mjxgait import robots
    from mjxgait.sim import mjx_backend

    robot = robots.load("aibo_ers7")
    steps = int(round(duration / robot.model.opt.timestep))
    mx = mjx.put_model(robot.model)
    d = mjx.make_data(mx)
    d = d.replace(qpos=jnp.asarray(robot.qpos0, d.qpos.dtype), ctrl=jnp.asarray(robot.default_pose, d.ctrl.dtype))
    batched = jax.tree.map(lambda a: jnp.broadcast_to(a, (batch,) + a.shape), d)
    iterations = int(robot.model.opt.iterations)

    def traced(fn):
        if solver_loop == "fixed":
            with mjx_backend.fixed_iteration_solver(iterations):
                return jax.jit(fn).lower(batched).compile()
        return jax.jit(fn).lower(batched).compile()

    t0 = time.perf_counter()
    run = traced(jax.vmap(lambda dd: jax.lax.scan(lambda x, _: (mjx.step(mx, x), None), dd, None, length=steps)[0]))
    compile_s = time.perf_counter() - t0
    jax.block_until_ready(run(batched))
    walls = []
    while len(walls) < 3 or (sum(walls) < 1.0 and len(walls) < 20):
        t0 = time.perf_counter()
        jax.block_until_ready(run(batched))
        walls.append(time.perf_counter() - t0)
    hlo = traced(jax.vmap(lambda dd: mjx.step(mx, dd))).as_text()
    return {"batch": batch, "solver_loop": solver_loop, "flags": flags, "steps": steps,
            "us_per_step": 1e6 * min(walls) / steps, "steps_per_s": batch * steps / min(walls),
            "kernels_per_step": kernels_per_call(hlo, iterations),
            "whiles_without_trip_count": sum(" while(" in ln and "known_trip_count" not in ln for ln in hlo.splitlines()),
            "compile_s": compile_s, "device": _device()}


def study_row(mode: str, seeds: int, iterations: int, duration: float, repeat_warm: bool) -> dict:
    import dataclasses

    import jax
    import jax.numpy as jnp

    import mjxgait as mg
    from mjxgait import experiments, fitness
    from mjxgait.optim import schedules
    from mjxgait.papers import rong2009

    t_start = time.perf_counter()
    loop = "while" if mode == "before" else "fixed"
    exp = experiments.get("rong2009", schedule="eq7", iterations=iterations, duration=duration, backend="mjx")
    simulator = dataclasses.replace(exp.simulator, solver_loop=loop)
    problem = mg.experiments.gait_problem(rong2009.space(), simulator, fitness.forward_speed, name="rong2009")
    key = jax.random.PRNGKey(0)
    eq7 = tuple(schedules.RONG2009_EQ7_KNOTS) + ((max(60.0, iterations), 0.0),)  # 4 knots, same polyline
    arms = {"eq7": rong2009.apso("eq7"), "eq8": rong2009.apso("eq8")}

    if mode == "before":
        def study():
            return [mg.run_seeds(problem, arms[s], seeds=seeds, iterations=iterations, key=key).best_f
                    for s in ("eq7", "eq8")]
    else:
        opt = arms["eq8"]
        k = jnp.asarray([[p[0] for p in eq7], [p[0] for p in schedules.RONG2009_EQ8_KNOTS]], jnp.float32)
        w = jnp.asarray([[p[1] for p in eq7], [p[1] for p in schedules.RONG2009_EQ8_KNOTS]], jnp.float32)
        params = jax.tree.map(lambda a: jnp.stack([a, a]), opt.default_params).replace(inertia_k=k, inertia_w=w)

        def study():
            return mg.run_sweep(problem, opt, params, seeds=seeds, iterations=iterations, key=key).best_f

    t0 = time.perf_counter()
    out = jax.block_until_ready(study())
    first = time.perf_counter() - t0
    warm = None
    if repeat_warm:
        t0 = time.perf_counter()
        jax.block_until_ready(study())
        warm = time.perf_counter() - t0
    walks = 2 * seeds * 10 * iterations
    steps = walks * simulator.physics_steps
    best = jnp.stack(out) if isinstance(out, list) else out
    return {"mode": mode, "seeds": seeds, "iterations": iterations, "duration": duration, "solver_loop": loop,
            "first_call_s": first, "warm_s": warm, "process_s": time.perf_counter() - t_start,
            "steps_per_s_warm": steps / warm if warm else None, "physics_steps": steps,
            "median_best": [float(jnp.median(b)) for b in best], "device": _device()}


# --- the driver ---------------------------------------------------------------------------------
def _in_child(kind: str, spec: dict, *, flags: str = "", cache: str | None = None, timeout: float = 900) -> dict:
    env = dict(os.environ)
    if flags:
        env["XLA_FLAGS"] = (env.get("XLA_FLAGS", "") + " " + flags).strip()
    env["JAX_COMPILATION_CACHE_DIR"] = cache or tempfile.mkdtemp(prefix="jaxcache-")
    cmd = [sys.executable, __file__, "_child", kind, json.dumps(spec)]
    try:
        p = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=timeout)
    except subprocess.TimeoutExpired:
        return {**spec, "skipped": f"timeout after {timeout} s"}
    for line in p.stdout.splitlines():
        if line.startswith("ROW "):
            return json.loads(line[4:])
    return {**spec, "skipped": " | ".join((p.stderr or p.stdout).strip().splitlines()[-3:])[:500]}


def _child(kind: str, spec: str) -> None:
    from mjxgait import cache

    cache.enable()
    spec = json.loads(spec)
    row = latency_row(**spec) if kind == "latency" else study_row(**spec)
    print("ROW " + json.dumps(row), flush=True)


def _save(out: pathlib.Path, key: str, rows: list[dict]) -> None:
    out.mkdir(parents=True, exist_ok=True)
    path = out / "profile_small_batch.json"
    data = json.loads(path.read_text()) if path.exists() else {}
    data[key] = rows
    path.write_text(json.dumps(data, indent=1))


def latency(a) -> list[dict]:
    rows = []
    plan = [(b, loop, "default") for b in a.batches for loop in ("while", "fixed")]
    plan += [(1024, "fixed", f) for f in FLAGS if f != "default"] if 1024 in a.batches else []
    for batch, loop, flag in plan:
        row = _in_child("latency", {"batch": batch, "solver_loop": loop, "flags": flag, "duration": a.duration},
                        flags=FLAGS[flag])
        rows.append(row)
        _save(a.out, "latency", rows)
        print(json.dumps(row), flush=True)
    return rows


def study(a) -> list[dict]:
    rows = []
    base = {"seeds": a.seeds, "iterations": a.iterations, "duration": a.duration}
    rows.append(_in_child("study", {"mode": "before", **base, "repeat_warm": True}))
    _save(a.out, "study", rows)
    print(json.dumps(rows[-1]), flush=True)
    shared = tempfile.mkdtemp(prefix="jaxcache-")
    rows.append(_in_child("study", {"mode": "after", **base, "repeat_warm": True}, cache=shared))
    rows.append({**_in_child("study", {"mode": "after", **base, "repeat_warm": False}, cache=shared),
                 "mode": "after, second process"})
    _save(a.out, "study", rows)
    print(*map(json.dumps, rows[-2:]), sep="\n", flush=True)
    if a.big_seeds:
        big = _in_child("study", {"mode": "after", "seeds": a.big_seeds, "iterations": a.big_iterations,
                                  "duration": a.duration, "repeat_warm": True})
        if big.get("warm_s"):
            big["warm_s_extrapolated_to"] = {"iterations": a.iterations,
                                             "s": big["warm_s"] * a.iterations / a.big_iterations}
        rows.append({**big, "mode": "big"})
        _save(a.out, "study", rows)
        print(json.dumps(rows[-1]), flush=True)
    return rows


def main(argv=None) -> None:
    argv = sys.argv[1:] if argv is None else argv
    if argv[:1] == ["_child"]:
        return _child(argv[1], argv[2])
    ints = lambda s: [int(v) for v in s.split(",") if v]  # noqa: E731
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("what", choices=("latency", "study"))
    p.add_argument("--batches", type=ints, default=[1, 1024, 16384])
    p.add_argument("--duration", type=float, default=None, help="s per rollout (latency 1.0, study 5.0)")
    p.add_argument("--seeds", type=int, default=100)
    p.add_argument("--iterations", type=int, default=30)
    p.add_argument("--big-seeds", type=int, default=1000)
    p.add_argument("--big-iterations", type=int, default=3)
    p.add_argument("--out", type=pathlib.Path, default=pathlib.Path("results/bench"))
    a = p.parse_args(argv)
    if a.duration is None:
        a.duration = 1.0 if a.what == "latency" else 5.0
    (latency if a.what == "latency" else study)(a)


if __name__ == "__main__":
    main()
