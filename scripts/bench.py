"""Simulation throughput of mjxgait on every robot the papers use: physics steps per second,
simulated seconds per second, compile time and peak memory.

    python scripts/bench.py [--quick] [--out DIR] [--robots aibo_ers7,...] [--batches 1024,...]
                            [--native-batches 64,...] [--duration S] [--iterations N]
                            [--backends mjx_raw,...] [--fidelity F] [--cache] [--markdown]

Writes DIR/bench.json (default results/bench), one row per (robot, batch, backend)::

    {"robot", "experiment", "batch", "backend", "steps_per_s", "sim_s_per_s", "compile_s",
     "peak_bytes", "device", "host", "physics_steps", ...}

and, with ``--markdown``, DIR/bench.md: the per-robot table for docs/performance.md (also printed). The
default runs every robot; ``--quick`` (``make bench``) only ``aibo_ers7``, at batch 64, 0.4 s rollouts.

Every robot is benchmarked inside the paper experiment that uses it (:data:`ROBOT_EXPERIMENT`):
``aibo_ers7`` rong2009, ``sony_openr`` hornby2005-openr-trot, ``sony_ers110`` hornby2005-ers110,
``kondo_khr1`` niehaus2007, ``simtwo_humanoid10``, ``simtwo_humanoid10_mipsd`` and ``simtwo_humanoid10_mipsd_1ms`` lima,
``vision4g_throw`` kawai. The experiment is rebuilt with ``backend="mjx"`` (the MJX rows) or
``"native"`` (the native rows) and config overrides that make one rollout last ``--duration``
simulated seconds (hornby2005 simulates ``switch_s + duration``: the 1 s gait switch is kept, or
half the rollout when that is shorter; kawai's throw needs at least 0.8 s for the ball to land, so
its rollouts last ``max(--duration, 0.8)`` s). Each row records the rollout length it ran.

Backends (every rollout starts from the robot's home keyframe):

* ``mjx_raw``       bare ``mjx.step`` in a ``lax.scan`` over physics steps on the experiment's model,
                    ctrl held at the default pose, ``jit(vmap(scan))`` — the ceiling for MJX here;
* ``mjx_rollout``   ``exp.simulator.rollout`` (MJX) of ``batch`` random candidates: ``space.sample``
                    (uniform in the initial range of ``exp.problem.space``, integers rounded) expanded
                    with ``space.expand``; the paper's controller every control period, contact
                    sensors, the trajectory summary; jitted;
* ``loop``          the whole optimisation loop, ``run_seeds(exp.problem, exp.optimizer, seeds, iterations)``
                    with the paper's optimizer, trials, trial noise and fitness (``loop_native``: the
                    same experiment on the native backend);
* ``mujoco_native`` the rollout row with ``backend="native"`` (multithreaded ``mujoco.rollout`` on all
                    the host's cores);
* ``native_early_stop`` the same random batch with ``Simulator.early_stop`` (a fallen candidate is not
                    simulated past its fall's 0.5 s chunk); steps_per_s counts the full-length physics
                    steps (batch x ``physics_steps``), so it is the throughput the early stop buys. The
                    row also times, in the same process, the full-length rollout of the same batch
                    (``full_wall_s``) and of the *walking batch*, ``batch`` copies of the experiment's
                    own walking gait (:attr:`BenchExperiment.walking`: niehaus2007's Table II forward
                    set; else the experiment's ``x0``; ``walking_wall_s`` None where it has neither),
                    and records ``cost_vs_walking`` = wall_s / walking_wall_s, ``speedup`` =
                    full_wall_s / wall_s, the same in process CPU seconds (``cpu_s``, ``full_cpu_s``,
                    ``walking_cpu_s``, ``cpu_cost_vs_walking``: the work, less sensitive to a loaded
                    machine than the wall), ``fallen_fraction``, ``after_fall_fraction`` (the share of
                    the batch's simulated time that lies after its falls) and ``scores_identical``:
                    ``exp.problem.evaluate`` of the batch's search vectors gives the same scores bit for
                    bit with and without the early stop;
* ``native_gain_rewrite`` (an experiment that commands servo gains, hornby2005's OPEN-R gait): the
                    ``mujoco_native`` row with the gain model off, each candidate simulated one control
                    period per ``mujoco.rollout`` call after rewriting its servo parameters (the path a
                    robot whose servos the gain model cannot express takes); the row also times the
                    gain model's rollout of the same batch in the same process (``gain_model_wall_s``)
                    and records ``speedup`` = wall_s / gain_model_wall_s and ``frames_identical`` (the
                    two paths' frames bit for bit);
* ``warp_raw``, ``warp_rollout``, ``warp_loop``: the same three rows on MuJoCo Warp through MJX
                    (``mjx.put_model(m, impl="warp")``; the simulator's ``backend="warp"``), which
                    runs its kernels batched over all vmapped rollouts (needs ``mjxgait[warp]``);
* ``naive``         a Python loop over candidates calling ``mujoco.mj_step``, applying each control
                    period what the simulator applies (joint targets, equality switches such as
                    kawai's ball release, per-step servo gains such as hornby2005's OPEN-R gait), the
                    commands precomputed by ``exp.simulator.commands`` (so this is optimistic for it);
                    timed on min(batch, 32) candidates, extrapolated.

Counting. steps_per_s = physics steps / wall seconds of a warm (already compiled) call, ended by
``jax.block_until_ready`` (the fastest of several warm calls when they are short: at least
``--repeats``, more while they add up to under 1 s); sim_s_per_s = steps_per_s x the robot's physics
timestep (timesteps differ across robots). Physics steps of a rollout row = batch x
``simulator.physics_steps``. A loop row simulates, every iteration, every candidate the optimizer
asks for (``population_size``: masked ones and those of a converged run too, the loop's shapes are
static) ``trials`` times: physics steps = seeds x population_size x trials x iterations x
``simulator.physics_steps``, where ``trials`` (rollouts per candidate: hornby2005 3, kawai 2, else 1)
is read by tracing one evaluation of ``exp.problem`` (``jax.eval_shape``) and counting the batch it
hands the simulator. seeds = max(batch // (population_size x trials), 1), so that the loop has about
``batch`` rollouts in flight, as the other rows at that batch.

compile_s = wall of the first call minus the warm wall (trace + compile; the persistent compile
cache is off unless ``--cache``). peak_bytes = the accelerator's ``peak_bytes_in_use``
(``peak_source: "device"``) or, on a CPU, the process's max RSS (``peak_source: "rss"``).

Fidelity. ``--fidelity`` (:func:`mjxgait.robots.with_fidelity`) reaches the physics through the
experiment's own ``fidelity`` setting, which only rong2009 (``aibo_ers7``) has; the other robots run
their shipped model and record ``"fidelity": "shipped"``.

Skipped rows. Every row runs in its own subprocess, so peaks and compile times are per row and an
out-of-memory (or any crash / timeout) becomes a row with ``"skipped": <error>`` instead of ending
the benchmark. By design: the warp backend cannot change servo gains during a rollout, so
``sony_openr`` (hornby2005's OPEN-R gait commands a gain every control period) has no warp rows
(skipped, with that reason); the native backend simulates such a gait one control period per
``mujoco.rollout`` call.
"""

from __future__ import annotations

import argparse
import json
import os
import pathlib
import resource
import subprocess
import threading
import sys
import time
from collections.abc import Callable
from typing import NamedTuple

ALL_BACKENDS = ("mjx_raw", "mjx_rollout", "loop", "loop_native", "mujoco_native", "native_early_stop",
                "native_gain_rewrite", "naive",
                "warp_raw", "warp_rollout", "warp_loop")
MJX_BACKENDS = ("mjx_raw", "mjx_rollout", "loop", "loop_native", "warp_raw", "warp_rollout", "warp_loop")  # rows at --batches
WARP_BACKENDS = ("warp_raw", "warp_rollout", "warp_loop")  # MuJoCo Warp through MJX (impl="warp")
NATIVE_BACKENDS = ("loop_native", "mujoco_native", "native_early_stop", "native_gain_rewrite", "naive")  # rows on the native experiment
NAIVE_MEASURED = 32
KAWAI_MIN_DURATION = 0.8  # s: KawaiConfig.check (the ball must land)
HORNBY_SWITCH_S = 1.0  # s: Hornby2005Config.switch_s (§III: one second)


def _duration(d: float) -> dict:
    return {"duration": d}


def _hornby_duration(d: float) -> dict:
    """hornby2005 simulates ``switch_s + duration``: keep the 1 s switch (half the rollout if shorter)."""
    switch = min(HORNBY_SWITCH_S, d / 2)
    return {"switch_s": switch, "duration": d - switch}


def _lima_duration(d: float) -> dict:
    """lima refuses a walk shorter than one keyframe interval (0.4 s): a shorter rollout gets an
    interval of its own length (the physics of a step is the same)."""
    return {"duration": d, "interval": min(d, 0.4)}


def _kawai_duration(d: float) -> dict:
    return {"duration": max(d, KAWAI_MIN_DURATION)}


def _niehaus2007_walking():
    """(22,) niehaus2007's Table II forward set: a gait that walks the whole acceleration walk."""
    import importlib

    return importlib.import_module("mjxgait.papers.niehaus2007.experiment").table2(0)


class BenchExperiment(NamedTuple):
    """How a robot is benchmarked: the registered experiment, its fixed overrides,
    ``duration(s) -> overrides`` that make one rollout last ``s`` simulated seconds, and
    ``walking() -> (P,)`` the full parameter vector of a gait of the paper's that walks without
    falling (None: the experiment's ``x0``, if any), the early-stop row's reference batch."""

    name: str
    overrides: dict
    duration: Callable[[float], dict]
    walking: Callable[[], object] | None = None


#: Every shipped robot (``mjxgait.robots.available()``) -> the paper experiment that uses it.
ROBOT_EXPERIMENT: dict[str, BenchExperiment] = {
    "aibo_ers7": BenchExperiment("rong2009", {}, _duration),
    "sony_openr": BenchExperiment("hornby2005-openr-trot", {}, _hornby_duration),
    "sony_ers110": BenchExperiment("hornby2005-ers110", {}, _hornby_duration),
    "kondo_khr1": BenchExperiment("niehaus2007", {}, _duration, _niehaus2007_walking),
    "simtwo_humanoid10": BenchExperiment("lima", {"robot": "simtwo_humanoid10"}, _lima_duration),
    "simtwo_humanoid10_mipsd": BenchExperiment("lima", {"robot": "simtwo_humanoid10_mipsd"}, _lima_duration),
    "simtwo_humanoid10_mipsd_1ms": BenchExperiment("lima", {"robot": "simtwo_humanoid10_mipsd_1ms"}, _lima_duration),
    "vision4g_throw": BenchExperiment("kawai", {}, _kawai_duration),
}


class Unsupported(Exception):
    """A (robot, backend) pair the library cannot run as the experiment runs it (a skipped row)."""


def build(robot_name: str, backend: str, duration: float, fidelity: str = "shipped"):
    """``(experiment, fidelity applied)``: the experiment of ``robot_name`` on ``backend`` with rollouts
    of ``duration`` s; ``fidelity`` only where the experiment's config has a fidelity field."""
    import dataclasses

    from mjxgait import experiments

    entry = ROBOT_EXPERIMENT[robot_name]
    overrides = {**entry.overrides, **entry.duration(duration), "backend": backend}
    fields = {f.name for f in dataclasses.fields(experiments.entries()[entry.name].config)}
    applied = fidelity if "fidelity" in fields else "shipped"
    if "fidelity" in fields:
        overrides["fidelity"] = fidelity
    return experiments.get(entry.name, **overrides), applied


def rollouts_per_candidate(exp) -> int:
    """Rollouts one candidate costs in ``exp.problem`` (its trials): one evaluation of a population
    traced with ``jax.eval_shape``, the batches it hands ``exp.simulator.rollout`` counted."""
    import jax
    import jax.numpy as jnp

    simulator, seen = exp.simulator, []
    rollout = simulator.rollout

    def counted(params, **kw):
        seen.append(params.shape[0])
        return rollout(params, **kw)

    n = exp.optimizer.population_size
    object.__setattr__(simulator, "rollout", counted)  # this instance only, undone below
    try:
        jax.eval_shape(exp.problem.evaluate, jax.random.PRNGKey(0),
                       jax.ShapeDtypeStruct((n, exp.problem.space.dim), jnp.float32))
    finally:
        object.__delattr__(simulator, "rollout")
    if not seen or sum(seen) % n:
        raise RuntimeError(f"{exp.name}: one evaluation of {n} candidates simulated {seen} rollouts")
    return sum(seen) // n


# --- one row (runs in a child process) ----------------------------------------------------------
def _timed(fn, *args, repeats=1, min_total_s=1.0, max_repeats=20):
    """(first-call wall, fastest warm wall, output), each call ended by block_until_ready.

    Warm calls: at least ``repeats``, more (up to ``max_repeats``) while they add up to less than
    ``min_total_s``, so that sub-second rows are not one noisy sample."""
    import jax

    t0 = time.perf_counter()
    out = jax.block_until_ready(fn(*args))
    first = time.perf_counter() - t0
    walls = []
    while len(walls) < repeats or (sum(walls) < min_total_s and len(walls) < max_repeats):
        t0 = time.perf_counter()
        out = jax.block_until_ready(fn(*args))
        walls.append(time.perf_counter() - t0)
    return first, min(walls), out


def _candidates(space, n: int, seed: int = 0):
    """(n, P) full parameter vectors of n random candidates of ``space``."""
    import jax

    return space.expand(space.sample(jax.random.PRNGKey(seed), n))


def _timed_cpu(fn, *args, repeats=1):
    """:func:`_timed` plus the process's CPU seconds (all threads, ``time.process_time``) of the
    fastest warm call: ``(first wall, warm wall, warm CPU s, output)``. CPU seconds count the work a
    batch costs even where other processes share the cores (the wall then also counts waiting)."""
    import jax

    t0 = time.perf_counter()
    out = jax.block_until_ready(fn(*args))
    first, best = time.perf_counter() - t0, None
    for _ in range(max(repeats, 1)):
        t0, c0 = time.perf_counter(), time.process_time()
        out = jax.block_until_ready(fn(*args))
        wall, cpu = time.perf_counter() - t0, time.process_time() - c0
        best = (wall, cpu) if best is None or wall < best[0] else best
    return first, best[0], best[1], out


def _early_stop_row(robot_name: str, exp, batch: int, repeats: int) -> tuple[float, float, object, dict]:
    """The ``native_early_stop`` row (module docstring): ``(first wall, warm wall, summaries, fields)``."""
    import dataclasses

    import jax
    import jax.numpy as jnp
    import numpy as np

    simulator, space = exp.simulator, exp.problem.space
    early = dataclasses.replace(simulator, early_stop=True)
    key = jax.random.PRNGKey(0)
    x = space.sample(key, batch)
    params = space.expand(x)  # = _candidates(space, batch)
    first, warm, cpu, out = _timed_cpu(jax.jit(early.rollout), params, repeats=repeats)
    _, full_wall, full_cpu, full = _timed_cpu(jax.jit(simulator.rollout), params, repeats=repeats)
    walking = ROBOT_EXPERIMENT[robot_name].walking
    gait = walking() if walking is not None else (None if exp.x0 is None else space.expand(jnp.asarray(exp.x0)[None])[0])
    walking_wall = walking_cpu = None
    if gait is not None:
        walk = jnp.repeat(jnp.asarray(gait, jnp.float32)[None], batch, axis=0)
        _, walking_wall, walking_cpu, _ = _timed_cpu(jax.jit(simulator.rollout), walk, repeats=repeats)
    scores_full = np.asarray(exp.problem.evaluate(key, x))
    object.__setattr__(simulator, "rollout", early.rollout)  # this instance only, undone below
    try:
        scores_early = np.asarray(exp.problem.evaluate(key, x))
    finally:
        object.__delattr__(simulator, "rollout")
    fields = {"full_wall_s": full_wall, "walking_wall_s": walking_wall,
              "cost_vs_walking": None if walking_wall is None else warm / walking_wall,
              "speedup": full_wall / warm, "cpu_s": cpu, "full_cpu_s": full_cpu, "walking_cpu_s": walking_cpu,
              "cpu_cost_vs_walking": None if walking_cpu is None else cpu / walking_cpu, "fallen_fraction": float(jnp.mean(full.fallen)),
              "after_fall_fraction": float(1 - jnp.mean(full.fall_time) / jnp.mean(full.duration)),
              "scores_identical": bool(np.array_equal(scores_full, scores_early, equal_nan=True))}
    return first, warm, out, fields


def _naive(simulator, params):
    """A Python loop over candidates and control steps calling ``mujoco.mj_step``: returns the
    function to time (which returns the candidates' final qpos (n, nq)). Each control period applies
    what the simulator's backends apply: the targets, the equality switches (``eq_active``) and the servo gains (``gain``: gainprm[0] = kp,
    biasprm[1] = -kp) of ``simulator.commands``, sanitised as they are."""
    import copy

    import jax
    import mujoco
    import numpy as np

    from mjxgait.sim import commands
    from mjxgait.sim.state import initial_state

    robot = simulator.robot
    kp0 = np.asarray(robot.model.actuator_gainprm[:, 0])

    def cmds(p):
        return commands.sanitize(simulator.commands(p), robot.default_pose, kp0)[0]

    cmd = jax.jit(cmds)(params)
    ctrl = np.asarray(cmd.ctrl, np.float64)  # (n, steps, nu)
    eq = None if cmd.eq_active is None else np.asarray(cmd.eq_active, np.uint8)  # (n, steps, neq)
    gain = None if cmd.gain is None else np.asarray(cmd.gain, np.float64)  # (n, steps, nu)
    m = robot.model if gain is None else copy.deepcopy(robot.model)  # per-step gains: on a copy
    d, zeros, substeps = mujoco.MjData(m), np.zeros(m.nv), robot.substeps

    def naive():
        final = np.empty((ctrl.shape[0], m.nq))  # (n, nq) each candidate's last qpos
        for i in range(ctrl.shape[0]):
            if gain is not None:
                m.actuator_gainprm[:, 0], m.actuator_biasprm[:, 1] = kp0, -kp0
            initial_state(robot, m, zeros, d)
            for k in range(ctrl.shape[1]):
                d.ctrl[:] = ctrl[i, k]
                if eq is not None:
                    d.eq_active[:] = eq[i, k]
                if gain is not None:
                    m.actuator_gainprm[:, 0], m.actuator_biasprm[:, 1] = gain[i, k], -gain[i, k]
                mujoco.mj_step(m, d, nstep=substeps)
            final[i] = d.qpos
        return final

    return naive


def measure(robot_name: str, batch: int, backend: str, duration: float, iterations: int, repeats: int,
            fidelity: str = "shipped") -> dict:
    """One row: ``backend`` on ``batch`` candidates of ``robot_name``'s experiment (module docstring)."""
    import jax
    import jax.numpy as jnp

    import mjxgait as mg
    from mjxgait.sim.state import mjx

    if backend not in ALL_BACKENDS:
        raise ValueError(f"unknown backend {backend!r}; choose from {ALL_BACKENDS}")
    native = backend in NATIVE_BACKENDS
    warp = backend in WARP_BACKENDS
    exp, applied = build(robot_name, "native" if native else "warp" if warp else "mjx", duration, fidelity)
    simulator = exp.simulator
    robot, space = simulator.robot, exp.problem.space
    cpu = f"cpu ({os.cpu_count()} cores)"
    dev = jax.devices()[0]
    device = cpu if dev.platform == "cpu" else dev.device_kind
    steps = simulator.physics_steps  # physics steps of one candidate's rollout
    row = {"robot": robot_name, "experiment": exp.name, "batch": batch, "backend": backend,
           "duration": round(simulator.steps * robot.control_period, 9), "timestep": robot.timestep,
           "physics_steps_per_rollout": steps, "fidelity": applied}
    if warp and simulator.command_shape(space.full_dim).gain is not None:
        raise Unsupported(f"{exp.name} commands servo gains every control period (Command.gain), which the "
                          "warp backend cannot change during a rollout (MJX 3.17 compiles the Warp model once)")
    compile_s = None

    if backend in ("mjx_raw", "warp_raw"):
        impl = "warp" if warp else "jax"
        mx = simulator.warp_model if warp else mjx.put_model(robot.model, impl=impl)
        # MuJoCo Warp's contact buffer is shared by all worlds: sized for the batch, as the simulator does
        d = (mjx.make_data(robot.model, impl=impl, naconmax=simulator.warp_contacts_per_world * batch) if warp
             else mjx.make_data(robot.model, impl=impl))
        d = d.replace(qpos=jnp.asarray(robot.qpos0, d.qpos.dtype), ctrl=jnp.asarray(robot.default_pose, d.ctrl.dtype))
        batched = jax.vmap(lambda _: d)(jnp.arange(batch))  # (MuJoCo Warp's data: batched through its own vmap rule)

        def scan(d):
            return jax.lax.scan(lambda dd, _: (mjx.step(mx, dd), None), d, None, length=steps)[0]

        fn = jax.jit(jax.vmap(scan))
        first, warm, out = _timed(fn, batched, repeats=repeats)
        total = batch * steps
        if warp:  # worlds whose contacts or constraints overflowed: their steps are not valid physics
            from mjxgait.sim.mjx_backend import lost_physics_mask

            row["invalid_fraction"] = float(jnp.mean((out._impl.overflow & lost_physics_mask()) != 0))
        else:
            row["invalid_fraction"] = float(jnp.mean(~jnp.all(jnp.isfinite(out.qpos), axis=-1)))
    elif backend == "native_early_stop":
        first, warm, out, fields = _early_stop_row(robot_name, exp, batch, repeats)
        total = batch * steps  # the full-length rollout's physics steps: the throughput the early stop buys
        row.update(fields, invalid_fraction=float(jnp.mean(out.unstable)))
    elif backend == "native_gain_rewrite":
        if simulator.command_shape(space.full_dim).gain is None:
            raise Unsupported(f"{exp.name} commands no servo gains (Command.gain): there is no rewrite to time")
        from mjxgait.sim import native_backend

        x = _candidates(space, batch)
        _, fast_wall, fast = _timed(simulator.record, x, repeats=repeats)
        gain_model = native_backend.gain_model
        native_backend.gain_model = lambda robot: None  # this process only, undone below
        try:
            first, warm, slow = _timed(simulator.record, x, repeats=repeats)
        finally:
            native_backend.gain_model = gain_model
        total = batch * steps
        row.update(gain_model_wall_s=fast_wall, speedup=warm / fast_wall,
                   frames_identical=bool(jnp.array_equal(fast, slow, equal_nan=True)), invalid_fraction=None)
    elif backend in ("mjx_rollout", "mujoco_native", "warp_rollout"):
        fn = jax.jit(simulator.rollout)
        first, warm, out = _timed(fn, _candidates(space, batch), repeats=repeats)
        total = batch * steps
        row["invalid_fraction"] = float(jnp.mean(out.unstable))
    elif backend in ("loop", "loop_native", "warp_loop"):
        pop = exp.optimizer.population_size
        trials = rollouts_per_candidate(exp)
        seeds = max(batch // (pop * trials), 1)
        fn = lambda: mg.run_seeds(exp.problem, exp.optimizer, seeds=seeds, iterations=iterations, x0=exp.x0)  # noqa: E731
        first, warm, out = _timed(fn, repeats=repeats)
        row.update(seeds=seeds, population_size=pop, trials=trials, iterations=iterations,
                   rollouts_per_iteration=seeds * pop * trials,
                   invalid_fraction=float(jnp.sum(out.history.invalid) / jnp.maximum(out.evaluations.sum(), 1)))
        total = seeds * pop * trials * iterations * steps
    else:  # naive
        n = min(batch, NAIVE_MEASURED)
        _, warm, _ = _timed(_naive(simulator, _candidates(space, n)), repeats=repeats)
        warm *= batch / n  # extrapolated to the whole batch
        total = batch * steps
        row["measured_candidates"] = n
        device = cpu

    if backend != "naive":
        compile_s = max(first - warm, 0.0)
    if backend in ("mujoco_native", "native_early_stop", "native_gain_rewrite", "loop_native"):
        device = cpu if dev.platform == "cpu" else f"{cpu} + {dev.device_kind}"
    stats = dev.memory_stats() if dev.platform != "cpu" else None
    if stats and "peak_bytes_in_use" in stats:
        peak, source = int(stats["peak_bytes_in_use"]), "device"
    else:
        peak, source = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024, "rss"
    row.update(steps_per_s=total / warm, sim_s_per_s=total / warm * robot.timestep, compile_s=compile_s,
               peak_bytes=peak, peak_source=source, device=device, host=cpu, n_devices=jax.device_count(),
               wall_s=warm, physics_steps=total)
    return row


def _child(args) -> None:
    if args.cache:
        from mjxgait import cache

        cache.enable()
    robot, batch, backend = args._row.split(",")
    try:
        row = measure(robot, int(batch), backend, args.duration, args.iterations, args.repeats, args.fidelity)
    except Exception as e:  # noqa: BLE001 — OOM (RESOURCE_EXHAUSTED), Unsupported, anything else: a skipped row
        msg = f"{type(e).__name__}: {e}".strip().splitlines()
        row = _skipped(robot, int(batch), backend, " ".join(msg)[:500])
    print("BENCHROW " + json.dumps(row), flush=True)


def _skipped(robot, batch, backend, error) -> dict:
    entry = ROBOT_EXPERIMENT.get(robot)
    return {"robot": robot, "experiment": entry.name if entry else None, "batch": batch, "backend": backend,
            "steps_per_s": None, "sim_s_per_s": None, "compile_s": None, "peak_bytes": None, "device": None,
            "skipped": error}


# --- the driver ---------------------------------------------------------------------------------
def _cpu_seconds(pid: int) -> float:
    """User + system CPU time of a live process (Linux /proc; 0 where unreadable)."""
    try:
        fields = pathlib.Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
        return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")
    except (OSError, IndexError, ValueError):
        return 0.0


def _run_watched(cmd, timeout: float, stall_s: float | None) -> tuple[int | None, str, str, str | None]:
    """Run ``cmd``; ``(returncode, stdout, stderr, why it was killed or None)``. A process whose CPU
    time stops advancing for ``stall_s`` s is deadlocked, not slow: on a small CPU, XLA's intra-op
    thread pool can wedge with every worker inside jaxlib's batched LAPACK potrf (MJX's Newton
    solver), each waiting for sub-tasks no free worker will run (docs/performance.md)."""
    with subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True) as proc:
        # read both pipes in threads so that a chatty row cannot block on a full pipe
        out: dict[str, str] = {}
        readers = [threading.Thread(target=lambda k, f: out.__setitem__(k, f.read()), args=(k, f), daemon=True)
                   for k, f in (("stdout", proc.stdout), ("stderr", proc.stderr))]
        for t in readers:
            t.start()
        start = last_change = time.monotonic()
        last_cpu, why = -1.0, None
        while proc.poll() is None:
            time.sleep(2.0)
            now, cpu = time.monotonic(), _cpu_seconds(proc.pid)
            if cpu > last_cpu + 0.05:
                last_cpu, last_change = cpu, now
            if now - start > timeout:
                why = f"timeout after {timeout:g} s"
            elif stall_s is not None and now - last_change > stall_s:
                why = f"stalled: no CPU progress for {stall_s:g} s (deadlocked)"
            if why:
                proc.kill()
                break
        proc.wait()
        for t in readers:
            t.join(timeout=10)
        return proc.returncode, out.get("stdout", ""), out.get("stderr", ""), why


def run_row(robot, batch, backend, args) -> dict:
    cmd = [sys.executable, __file__, "--_row", f"{robot},{batch},{backend}", "--fidelity", args.fidelity,
           "--duration", str(args.duration),
           "--iterations", str(args.iterations), "--repeats", str(args.repeats)] + (["--cache"] if args.cache else [])
    # an accelerator row may wait on its device without host CPU time: stall detection on the CPU only
    stall_s = args.stall_s if (args.stall_s and _host_only()) else None
    stalls = []
    for _ in range(1 + args.stall_retries):
        code, stdout, stderr, why = _run_watched(cmd, args.row_timeout, stall_s)
        if why is None or not why.startswith("stalled"):
            break
        stalls.append(why)
    if why is not None:
        return _skipped(robot, batch, backend, why + (f" ({len(stalls)} stalled attempts)" if stalls else ""))
    for line in stdout.splitlines():
        if line.startswith("BENCHROW "):
            row = json.loads(line[len("BENCHROW "):])
            if stalls:
                row["stalled_attempts"] = len(stalls)
            return row
    tail = " | ".join((stderr or stdout).strip().splitlines()[-3:])
    return _skipped(robot, batch, backend, f"exit {code}: {tail}"[:500])


def _host_only() -> bool:
    """No accelerator in this process's JAX (the rows then run on the host's cores)."""
    import jax

    return jax.default_backend() == "cpu"


def plan(args) -> list[tuple[str, int, str]]:
    rows = []
    for robot in args.robots:
        for backend in args.backends:
            if backend in MJX_BACKENDS:
                batches = args.batches
            elif backend == "naive":
                batches = [b for b in args.native_batches if b <= args.naive_max]
            else:
                batches = args.native_batches
            rows += [(robot, b, backend) for b in batches]
    return rows


def _fmt(x, spec):
    return format(x, spec) if x is not None else "-".rjust(int(spec.split(",")[0].split(".")[0]))


def print_table(rows: list[dict]) -> None:
    w = max([len(r["robot"]) for r in rows] + [5])
    print(f"\n{'robot':<{w}} {'batch':>6} {'backend':<14} {'steps/s':>12} {'sim s/s':>9} {'compile s':>9} "
          f"{'peak MB':>9}  device")
    for r in rows:
        peak = None if r.get("peak_bytes") is None else r["peak_bytes"] / 2**20
        src = {"device": "", "rss": " rss"}.get(r.get("peak_source"), "")
        print(f"{r['robot']:<{w}} {r['batch']:>6} {r['backend']:<14} {_fmt(r['steps_per_s'], '12,.0f')} "
              f"{_fmt(r.get('sim_s_per_s'), '9,.1f')} {_fmt(r['compile_s'], '9.1f')} {_fmt(peak, '9.0f')}{src:<4} "
              f"{r.get('device') or ''}" + (f"  SKIPPED: {r['skipped'][:120]}" if r.get("skipped") else "")
              + (f"  INVALID: {r['invalid_fraction']:.1%}" if (r.get("invalid_fraction") or 0) > 0.01 else ""))
    print("sim s/s: simulated seconds per wall second (steps/s x the robot's timestep). "
          "peak MB: accelerator peak_bytes_in_use, or the process's max RSS where marked 'rss'.")
    speed = {(r["robot"], r["batch"], r["backend"]): r["steps_per_s"] for r in rows if r.get("steps_per_s")}
    dev = {(r["robot"], r["batch"], r["backend"]): r.get("device") or "" for r in rows}
    ratios = [("mjx_rollout", "mjx_raw", False), ("loop", "mjx_raw", False), ("loop", "mjx_rollout", False),
              ("mujoco_native", "mjx_rollout", True), ("loop_native", "loop", True),
              ("mujoco_native", "naive", False), ("native_early_stop", "mujoco_native", False),
              ("mujoco_native", "native_gain_rewrite", False), ("warp_raw", "mjx_raw", False),
              ("warp_rollout", "mjx_rollout", False), ("warp_loop", "loop", False)]
    lines = []
    for robot, batch in sorted({(r, b) for r, b, _ in speed}):
        for a, b, cpu_only in ratios:
            if (robot, batch, a) in speed and (robot, batch, b) in speed:
                if cpu_only and not dev[(robot, batch, b)].startswith("cpu"):
                    continue
                r = speed[(robot, batch, a)] / speed[(robot, batch, b)]
                lines.append(f"  {robot:<{w}} {batch:>6}  {a} / {b} = {r:.3g}")
    if lines:
        print("\nratios of steps/s (same run, same robot, same batch):")
        print("\n".join(lines))


def _si(x) -> str:
    """Steps per second in the README's style: 3.47 M, 146 k, 950."""
    for scale, unit in ((1e6, " M"), (1e3, " k")):
        if x >= scale:
            v = x / scale
            return f"{v:.3g}{unit}" if v < 100 else f"{v:.0f}{unit}"
    return f"{x:.0f}"


def markdown_table(rows: list[dict], command: str = "") -> str:
    """The per-robot table for docs/performance.md: one line per (robot, batch), physics steps/s of every
    backend, the ratios loop / raw MJX and rollout / native, a caption naming the devices."""
    order = {r: i for i, r in enumerate(ROBOT_EXPERIMENT)}
    by = {(r["robot"], r["batch"], r["backend"]): r for r in rows}
    keys = sorted({(r["robot"], r["batch"]) for r in rows}, key=lambda k: (order.get(k[0], len(order)), k[0], k[1]))
    cols = [("raw MJX", "mjx_raw"), ("rollout", "mjx_rollout"), ("loop", "loop")]
    if any(r["backend"] == "loop_native" for r in rows):
        cols.append(("loop, native", "loop_native"))
    cols += [("native (host cores)", "mujoco_native")]
    if any(r["backend"] == "native_early_stop" for r in rows):
        cols.append(("native, early stop", "native_early_stop"))
    cols.append(("naive", "naive"))
    if any(r["backend"] in WARP_BACKENDS for r in rows):
        cols += [("raw MJWarp", "warp_raw"), ("rollout, MJWarp", "warp_rollout"), ("loop, MJWarp", "warp_loop")]

    def speed(robot, batch, backend):
        r = by.get((robot, batch, backend))
        return r["steps_per_s"] if r and r.get("steps_per_s") else None

    def cell(robot, batch, backend):
        r = by.get((robot, batch, backend))
        if r is None:
            return "–"
        if r.get("skipped"):
            return "skipped"
        bad = r.get("invalid_fraction") or 0.0  # rollouts flagged unstable (MuJoCo Warp: buffers overflowed)
        return _si(r["steps_per_s"]) + (f" ({bad:.0%} invalid)" if bad > 0.01 else "")

    def ratio(a, b):
        return "–" if a is None or b is None else f"{a / b:.2f}"

    meta = {}
    for r in rows:
        if r.get("timestep") is not None:
            meta.setdefault(r["robot"], (r["experiment"], r["timestep"], r["duration"], r.get("fidelity")))
    lines = ["| robot | batch | " + " | ".join(c for c, _ in cols) + " | loop / raw | rollout / native |",
             "|---|---:|" + "---:|" * (len(cols) + 2)]
    for robot, batch in keys:
        if robot in meta:
            name, dt, dur, fid = meta[robot]
            label = f"`{robot}` ({name}, {dt * 1e3:g} ms steps, {dur:g} s{'' if fid == 'shipped' else ', ' + fid})"
        else:
            label = f"`{robot}` ({(ROBOT_EXPERIMENT[robot].name if robot in ROBOT_EXPERIMENT else '?')})"
        cells = [cell(robot, batch, b) for _, b in cols]
        lines.append(f"| {label} | {batch:,} | " + " | ".join(cells) + f" | "
                     f"{ratio(speed(robot, batch, 'loop'), speed(robot, batch, 'mjx_raw'))} | "
                     f"{ratio(speed(robot, batch, 'mjx_rollout'), speed(robot, batch, 'mujoco_native'))} |")
    mjx_dev = sorted({r["device"] for r in rows if r["backend"] in ("mjx_raw", "mjx_rollout", "loop")
                      and r.get("device")})
    host = sorted({r["host"] for r in rows if r.get("host")})
    caption = (f"Physics steps per second, one run{f' (`{command}`)' if command else ''}: MJX on "
               f"{', '.join(mjx_dev) or '–'}; native MuJoCo (`mujoco.rollout`, all cores) and the naive "
               f"`mj_step` loop on the host, {', '.join(host) or '–'}. Rollouts of the robot's paper "
               f"experiment (robot column: experiment, physics timestep, simulated seconds per rollout).")
    notes = [f"- skipped: `{r['robot']}` {r['backend']} at {r['batch']:,}: {r['skipped']}"
             for r in rows if r.get("skipped")]
    return "\n".join([caption, ""] + lines + ([""] + notes if notes else []))


def main(argv=None) -> None:
    ints = lambda s: [int(v) for v in s.split(",") if v]  # noqa: E731
    strs = lambda s: [v for v in s.split(",") if v]  # noqa: E731
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--quick", action="store_true",
                   help="aibo_ers7, batch 64 (native 64, 256; naive 64), 0.4 s, 2 iterations")
    p.add_argument("--out", default="results/bench")
    p.add_argument("--robots", type=strs, default=None, help=f"any of {','.join(ROBOT_EXPERIMENT)} (default: all)")
    p.add_argument("--batches", type=ints, default=None, help="batches of the MJX backends")
    p.add_argument("--native-batches", type=ints, default=None, help="batches of the native backends")
    p.add_argument("--naive-max", type=int, default=None, help="largest batch with a naive row (1024; quick 64)")
    p.add_argument("--backends", type=strs, default=None, help=f"any of {','.join(ALL_BACKENDS)}")
    p.add_argument("--duration", type=float, default=None, help="simulated seconds per rollout (kawai: >= 0.8)")
    p.add_argument("--iterations", type=int, default=None, help="loop iterations")
    p.add_argument("--fidelity", default="shipped",
                   help="physics setting: shipped | fast | reference (rong2009's aibo_ers7 only; others shipped)")
    p.add_argument("--repeats", type=int, default=1, help="warm calls per row (the fastest counts)")
    p.add_argument("--row-timeout", type=float, default=1800)
    p.add_argument("--stall-s", type=float, default=90.0,
                   help="on a CPU-only machine: a row with no CPU progress for this long is killed and retried (0: off)")
    p.add_argument("--stall-retries", type=int, default=2, help="retries of a stalled row")
    p.add_argument("--cache", action="store_true", help="use the persistent compile cache (mjxgait.cache)")
    p.add_argument("--markdown", action="store_true",
                   help="also print (and write DIR/bench.md) the per-robot table of docs/performance.md")
    p.add_argument("--_row", help=argparse.SUPPRESS)
    args = p.parse_args(argv)
    q = args.quick
    args.duration = args.duration or (0.4 if q else 5.0)
    args.iterations = args.iterations or (2 if q else 5)
    if args._row:
        return _child(args)

    args.robots = args.robots or (["aibo_ers7"] if q else list(ROBOT_EXPERIMENT))
    unknown = [r for r in args.robots if r not in ROBOT_EXPERIMENT]
    if unknown:
        p.error(f"unknown robots {unknown}; choose from {','.join(ROBOT_EXPERIMENT)}")
    args.batches = args.batches or ([64] if q else [1024, 4096, 16384, 65536])
    args.naive_max = args.naive_max or (64 if q else 1024)
    args.native_batches = args.native_batches or ([64, 256] if q else [b for b in args.batches if b <= 16384])
    if args.backends is None:
        # loop_native only on CPU-only machines; asked in a child so this process holds no GPU memory
        probe = "import jax; print(jax.default_backend())"
        on_cpu = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True).stdout.strip() == "cpu"
        args.backends = [b for b in ALL_BACKENDS if on_cpu or b != "loop_native"]
    bad = set(args.backends) - set(ALL_BACKENDS)
    if bad:
        p.error(f"unknown backends {sorted(bad)}; choose from {ALL_BACKENDS}")

    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    rows, t_start, load_start = [], time.perf_counter(), os.getloadavg()[0]
    for robot, batch, backend in plan(args):
        t0 = time.perf_counter()
        row = run_row(robot, batch, backend, args)
        rows.append(row)
        status = f"SKIPPED ({row['skipped'][:100]})" if row.get("skipped") else f"{row['steps_per_s']:,.0f} steps/s"
        if row.get("cost_vs_walking") is not None:
            status += (f", {row['cost_vs_walking']:.2f}x the walking batch's wall ({row['cpu_cost_vs_walking']:.2f}x "
                       f"its CPU s), {row['speedup']:.2f}x faster than full length, scores identical: "
                       f"{row['scores_identical']}")
        print(f"[{time.perf_counter() - t_start:6.1f} s] {robot} batch {batch} {backend}: {status} "
              f"({time.perf_counter() - t0:.1f} s)", flush=True)
        (out / "bench.json").write_text(json.dumps(rows, indent=1))  # partial results survive a kill
    print_table(rows)
    shipped_only = sorted({r["robot"] for r in rows if r.get("fidelity") == "shipped"})
    if args.fidelity != "shipped" and shipped_only:
        print(f"\nfidelity {args.fidelity!r} reaches only experiments with a fidelity setting (rong2009); "
              f"shipped physics for: {', '.join(shipped_only)}")
    if args.markdown:
        given = sys.argv[1:] if argv is None else list(argv)
        md = markdown_table(rows, command=" ".join(["python scripts/bench.py"] + given))
        (out / "bench.md").write_text(md + "\n")
        print("\n" + md)
    load = os.getloadavg()[0]
    print(f"\nduration {args.duration} s per rollout (kawai: at least {KAWAI_MIN_DURATION} s), loop {args.iterations} "
          f"iterations, 1-min load average "
          f"{load_start:.1f} before / {load:.1f} after (> ~0 before: other processes shared the cores); "
          f"wrote {out / 'bench.json'}")


if __name__ == "__main__":
    main()
