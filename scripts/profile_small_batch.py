"""Why small batches leave a GPU idle: per-step latency, kernels per step, and the rong2009 study.

    python scripts/profile_small_batch.py latency [--batches 1,1024,16384] [--loops while,fixed]
                                                  [--flags default,...] [--duration 1.0] [--out DIR]
    python scripts/profile_small_batch.py study [--modes before,after,second,big] [--flags NAME]
                                                [--seeds 100] [--iterations 30] [--duration 5.0]
                                                [--big-seeds 1000] [--big-iterations 3] [--out DIR]

``latency``: bare ``mjx.step`` scans of the 12-joint ``aibo_ers7`` (as ``bench.py``'s ``mjx_raw``)
at each batch, under each XLA flag set (:data:`FLAGS`), with MJX's early-exit solver
``while_loop`` (``while``) and with that loop traced as a fixed-length scan (``fixed``,
:func:`fixed_iteration_solver`: the same iterates, no loop predicate copied to the host per
iteration). Per row: time per physics step, and the kernels one physics step launches, counted
in XLA's optimised HLO of ``vmap(mjx.step)`` (:func:`kernels_per_call`). Time per step at batch 1
over that count is what one kernel costs when nothing else limits the speed.

``study``: the rong2009 study of both inertia schedules (eq. 7 and eq. 8), ``seeds`` seeds each,
``iterations`` iterations of 10 particles, ``duration`` s walks; modes:

* ``before`` — one ``run_seeds`` call per schedule, one after the other (default XLA flags);
* ``after`` — both schedules fused into one ``run_sweep`` call (one batch of 2 x seeds x 10
  walks), under the first ``--flags`` set;
* ``second`` — ``after`` again in a new process with the persistent compile cache that ``after``
  filled (what a user's second run costs);
* ``big`` — ``after`` with ``big_seeds`` seeds, ``big_iterations`` iterations timed warm and
  extrapolated to ``iterations`` (labelled so).

Every measurement runs in its own process with a fresh compile cache (``second`` excepted), so
cold means cold. Writes DIR/profile_small_batch.json (default results/bench), the device named.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import pathlib
import re
import subprocess
import sys
import tempfile
import time

class _Namespace:
    """``base`` (a module) with some attributes replaced."""

    def __init__(self, base, **replaced):
        self._base, self._replaced = base, replaced

    def __getattr__(self, name):
        return self._replaced[name] if name in self._replaced else getattr(self._base, name)


@contextlib.contextmanager
def fixed_iteration_solver(iterations: int):
    """While tracing inside this context, MJX's solver iterates a fixed ``iterations`` times.

    MJX's ``solver.solve`` is the one ``lax.while_loop`` of ``mjx.step`` (its early exit: the
    improvement or gradient below ``opt.tolerance``). Inside the context its module sees a ``jax``
    whose ``lax.while_loop(cond, body, init)`` is MJX's own scan-based ``_while_loop_scan(cond,
    body, init, iterations)`` (the form MJX uses for the line search): a loop with a known trip
    count, whose converged entries stop changing, so the iterates are the same."""
    from mujoco.mjx._src import solver

    def while_loop(cond, body, init):
        return solver._while_loop_scan(cond, body, init, iterations)

    original = solver.jax
    solver.jax = _Namespace(original, lax=_Namespace(original.lax, while_loop=while_loop))
    try:
        yield
    finally:
        solver.jax = original


FLAGS = {
    "default": "",
    "while_double_buffering": "--xla_gpu_enable_while_loop_double_buffering=true",
    "command_buffers": "--xla_gpu_enable_command_buffer=+FUSION,+CUBLAS,+CUSTOM_CALL,+WHILE,+CONDITIONAL",
    "triton_gemm_any": "--xla_gpu_triton_gemm_any=true",
    "double_buffering+triton": "--xla_gpu_enable_while_loop_double_buffering=true --xla_gpu_triton_gemm_any=true",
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

    robot = robots.load("aibo_ers7")
    steps = int(round(duration / robot.model.opt.timestep))
    mx = mjx.put_model(robot.model)
    d = mjx.make_data(mx)
    d = d.replace(qpos=jnp.asarray(robot.qpos0, d.qpos.dtype), ctrl=jnp.asarray(robot.default_pose, d.ctrl.dtype))
    batched = jax.tree.map(lambda a: jnp.broadcast_to(a, (batch,) + a.shape), d)
    iterations = int(robot.model.opt.iterations)

    def traced(fn):
        if solver_loop == "fixed":
            with fixed_iteration_solver(iterations):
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


def study_row(mode: str, seeds: int, iterations: int, duration: float, repeat_warm: bool, flags: str = "default",
              backend: str = "mjx") -> dict:
    import jax
    import jax.numpy as jnp

    import mjxgait as mg
    from mjxgait import experiments
    from mjxgait.papers import rong2009

    t_start = time.perf_counter()
    exp = experiments.get("rong2009", schedule="eq7", iterations=iterations, duration=duration, backend=backend)
    problem, simulator = exp.problem, exp.simulator
    key = jax.random.PRNGKey(0)
    eq7 = tuple(mg.papers.rong2009.INERTIA_KNOTS["eq7"]) + ((max(60.0, iterations), 0.0),)  # 4 knots, same polyline
    arms = {"eq7": rong2009.apso("eq7"), "eq8": rong2009.apso("eq8")}

    if mode == "before":
        def study():
            return [mg.run_seeds(problem, arms[s], seeds=seeds, iterations=iterations, key=key).best_f
                    for s in ("eq7", "eq8")]
    else:
        opt = arms["eq8"]
        k = jnp.asarray([[p[0] for p in eq7], [p[0] for p in mg.papers.rong2009.INERTIA_KNOTS["eq8"]]], jnp.float32)
        w = jnp.asarray([[p[1] for p in eq7], [p[1] for p in mg.papers.rong2009.INERTIA_KNOTS["eq8"]]], jnp.float32)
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
    invalid = float(jnp.mean(~jnp.isfinite(best)))  # a run whose every candidate was invalid has no finite best
    return {"mode": mode, "backend": backend, "seeds": seeds, "iterations": iterations, "duration": duration,
            "flags": flags, "runs_without_a_valid_best": invalid,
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
    for batch in a.batches:
        for loop in a.loops:
            for flag in a.flags:
                spec = {"batch": batch, "solver_loop": loop, "flags": flag, "duration": a.duration}
                rows.append(_in_child("latency", spec, flags=FLAGS[flag]))
                _save(a.out, "latency", rows)
                print(json.dumps(rows[-1]), flush=True)
    return rows


def study(a) -> list[dict]:
    rows = []
    base = {"seeds": a.seeds, "iterations": a.iterations, "duration": a.duration, "backend": a.backend}
    shared = tempfile.mkdtemp(prefix="jaxcache-")  # "after" fills it, "after, second process" reads it
    for mode in a.modes:
        flag = "default" if mode == "before" else a.flags[0]
        spec = {"mode": "before" if mode == "before" else "after", **base, "repeat_warm": mode != "second",
                "flags": flag}
        if mode == "big":
            spec.update(seeds=a.big_seeds, iterations=a.big_iterations)
        row = _in_child("study", spec, flags=FLAGS[flag], cache=shared if mode in ("after", "second") else None)
        row["mode"] = {"second": "after, second process"}.get(mode, mode)
        if mode == "big" and row.get("warm_s"):
            row["warm_s_extrapolated_to"] = {"iterations": a.iterations,
                                             "s": row["warm_s"] * a.iterations / a.big_iterations}
        rows.append(row)
        _save(a.out, "study" if a.tag is None else f"study:{a.tag}", rows)
        print(json.dumps(row), flush=True)
    return rows


def main(argv=None) -> None:
    argv = sys.argv[1:] if argv is None else argv
    if argv[:1] == ["_child"]:
        return _child(argv[1], argv[2])
    ints = lambda s: [int(v) for v in s.split(",") if v]  # noqa: E731
    strs = lambda s: [v for v in s.split(",") if v]  # noqa: E731
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("what", choices=("latency", "study"))
    p.add_argument("--batches", type=ints, default=[1, 1024, 16384])
    p.add_argument("--duration", type=float, default=None, help="s per rollout (latency 1.0, study 5.0)")
    p.add_argument("--seeds", type=int, default=100)
    p.add_argument("--iterations", type=int, default=30)
    p.add_argument("--big-seeds", type=int, default=1000)
    p.add_argument("--big-iterations", type=int, default=3)
    p.add_argument("--loops", type=strs, default=["while", "fixed"], help="latency: solver loops (while, fixed)")
    p.add_argument("--flags", type=strs, default=["default"], help=f"XLA flag sets: {', '.join(FLAGS)} "
                   "(latency: every one; study: the first, for the 'after' modes)")
    p.add_argument("--modes", type=strs, default=["before", "after", "second", "big"],
                   help="study: before, after, second (after, in a new process with after's cache), big")
    p.add_argument("--backend", default="mjx", choices=("mjx", "warp"), help="study: the simulator backend")
    p.add_argument("--tag", default=None, help="study: the key of this run's rows in the JSON file")
    p.add_argument("--out", type=pathlib.Path, default=pathlib.Path("results/bench"))
    a = p.parse_args(argv)
    bad = [f for f in a.flags if f not in FLAGS]
    if bad:
        p.error(f"unknown flag set(s) {bad}; choose from {list(FLAGS)}")
    if a.duration is None:
        a.duration = 1.0 if a.what == "latency" else 5.0
    (latency if a.what == "latency" else study)(a)


if __name__ == "__main__":
    main()
