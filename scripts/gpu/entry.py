"""One entry script for a GPU machine: collect the transferred parts, check and install them, name the
devices, then run named steps, each under its own timeout, writing every result as it goes.

    python3 scripts/gpu/entry.py --parts PARTS --stage STAGE --out OUT [--steps devices,bench,pso,...]
                                 [--deadline S] [--keep KEEP] [--done DIR] [--no-install]
                                 [--robots ...] [--batches 4096,32768] [--backends ...]
                                 [--duration S] [--iterations N] [--tiny]

In order:

1. **collect**: every part in PARTS (``scripts/gpu/prepare.py stage``: ``bundle.partNN`` and
   ``manifest.json``) whose SHA-256 matches the manifest is copied into STAGE, which outlives one
   call on a machine held between calls; a part that does not match is refused by name;
2. **install**: once STAGE holds every part, the bundle is reassembled, its SHA-256 and each wheel's
   checked, and the wheels installed with ``pip install --no-index --no-deps --target STAGE/site``
   (once: a marker names the bundle installed). While parts are missing the script stops here (exit 3)
   and says which; ``--no-install`` skips both (the packages are already importable, as on a CPU test);
3. the steps, each a child process with ``PYTHONPATH=STAGE/site:SRC`` (SRC: the folder holding this
   ``mjxgait``), ``MJXGAIT_WARP_CACHE=STAGE/warp-kernels`` unless set (MuJoCo Warp's compiled kernels,
   kept between calls) and the timeout ``min(step's own, what --deadline leaves)``:

   * ``devices``  ``jax.devices()``, the versions of jax, mujoco, mujoco-mjx and warp -> OUT/devices.json;
   * ``bench``    per robot (``--robots``; default the four of :data:`ROBOTS`), MJX-JAX and MuJoCo
                  Warp raw / rollout / whole loop (``scripts/bench.py``'s rows ``mjx_raw``,
                  ``mjx_rollout``, ``loop``, ``warp_raw``, ``warp_rollout``, ``warp_loop``) at each of
                  ``--batches`` candidates (4 096 and 32 768), in the order of :func:`bench_plan`
                  (every robot's raw pair at the first batch first), each row its own process as in
                  bench.py (compile time, peak memory, invalid fraction), plus one ``agreement`` row per
                  robot: the final state of a bare ``mjx.step`` scan from the home keyframe on both
                  implementations (:func:`agreement`) -> OUT/bench.json after every row, OUT/bench.md;
   * ``pso``      ``scripts/bench_pso_overhead.py`` -> OUT/pso.json;
   * ``niehaus2007``, ``hornby2005``, ``lima``, ``kawai``: the paper studies at their GPU budgets
                  (:data:`PAPERS`), their runs files kept in KEEP (default STAGE/keep) and copied to OUT.

Rows and runs files already done (in OUT, KEEP or ``--done``: an earlier call's results carried back)
are not run again, so a call cut short, or a machine lost between calls, loses at most the row or
part in flight. OUT/entry.json records every phase and step (exit status, wall, timeout) as it goes;
OUT/log.txt holds every step's output. ``--tiny`` shrinks every step to a CPU test's size.
Standard library only until the packages are installed.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import pathlib
import shutil
import subprocess
import sys
import tarfile
import time

HERE = pathlib.Path(__file__).resolve()
SRC = HERE.parents[2]  # the folder holding mjxgait/, models/, scripts/
BENCH = SRC / "scripts" / "bench.py"
MANIFEST = "manifest.json"
INSTALLED = ".installed"
#: the robots of the MJWarp table (issue 44), in bench.py's ROBOT_EXPERIMENT names
ROBOTS = ("aibo_ers7", "kondo_khr1", "simtwo_humanoid10_mipsd", "vision4g_throw")
BENCH_BACKENDS = ("warp_raw", "mjx_raw", "warp_loop", "loop", "warp_rollout", "mjx_rollout")
AGREEMENT_STEPS = 200  # physics steps of the final-state agreement scan
MARGIN_S = 20.0  # left to the script at the deadline (writing results)


#: the paper studies at their GPU budgets: name -> (argv after the interpreter, with {runs} the runs file in
#: KEEP and {budget_s} the seconds left; how a cut run goes on; the budget preset). Parts run one per
#: child where the study keeps finished parts in its runs file, so the next call resumes after them.
PAPERS = {
    "niehaus2007": {
        "argv": ["-m", "mjxgait.papers.niehaus2007", "--budget", "paper", "--out", "{runs}", "--resume",
                 "--time-budget", "{budget_s}"],
        "runs": "niehaus2007",  # a study folder (one result folder per arm)
        "resume": "by arm and checkpoint: the same command goes on with the study folder",
    },
    "hornby2005": {
        "argv": ["-m", "mjxgait.cli", "study", "hornby2005", "--budget", "gpu", "--out", "{runs}", "--resume",
                 "--time-budget", "{budget_s}"],
        "runs": "hornby2005",
        "resume": "by step: the study folder keeps every finished step (mjxgait study hornby2005 --resume)",
    },
    "lima": {
        "argv": ["-m", "mjxgait.cli", "study", "lima", "--budget", "paper", "--out", "{runs}", "--resume",
                 "--time-budget", "{budget_s}"],
        "runs": "lima",  # a study folder (one result folder per arm, the after stage's rewalks.npz)
        "resume": "by arm and checkpoint: the same command goes on with the study folder (mjxgait study lima --resume)",
    },
    "kawai": {
        "argv": ["-m", "mjxgait.cli", "study", "kawai", "--budget", "paper", "--out", "{runs}", "--resume",
                 "--time-budget", "{budget_s}"],
        "runs": "kawai",
        "resume": "by step: the study folder keeps every finished step (mjxgait study kawai --resume)",
    },
}
TINY_PAPERS = {"niehaus2007": "smoke", "hornby2005": "tiny", "lima": "smoke", "kawai": "tiny"}
STEPS = ("devices", "bench", "pso") + tuple(PAPERS)


def sha256_file(path: pathlib.Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 22), b""):
            h.update(block)
    return h.hexdigest()


class Record:
    """OUT/entry.json and OUT/log.txt, rewritten / appended as the call goes."""

    def __init__(self, out: pathlib.Path, deadline_s: float | None):
        self.out, self.t0, self.deadline_s = out, time.monotonic(), deadline_s
        out.mkdir(parents=True, exist_ok=True)
        self.data = {"started": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()), "phases": {}, "steps": {}}
        self.save()

    def elapsed(self) -> float:
        return time.monotonic() - self.t0

    def left(self) -> float:
        return float("inf") if self.deadline_s is None else self.deadline_s - self.elapsed() - MARGIN_S

    def save(self):
        (self.out / "entry.json").write_text(json.dumps(self.data, indent=1, default=str))

    def log(self, text: str):
        print(text, flush=True)
        with open(self.out / "log.txt", "a") as f:
            f.write(text.rstrip("\n") + "\n")


# --- collect and install ------------------------------------------------------------------------
def collect(parts: pathlib.Path, stage: pathlib.Path) -> dict:
    """Copy the parts in ``parts`` that match the manifest into ``stage``; the state of the stage."""
    stage.mkdir(parents=True, exist_ok=True)
    src_manifest = parts / MANIFEST
    if src_manifest.exists():
        shutil.copy2(src_manifest, stage / MANIFEST)
    if not (stage / MANIFEST).exists():
        raise SystemExit(f"no {MANIFEST} in {parts} or {stage}: stage the parts with scripts/gpu/prepare.py")
    manifest = json.loads((stage / MANIFEST).read_text())
    copied, refused = [], []
    for p in manifest["parts"]:
        src = parts / p["name"]
        if not src.exists() or (stage / p["name"]).exists() and sha256_file(stage / p["name"]) == p["sha256"]:
            continue
        if src.stat().st_size != p["size"] or sha256_file(src) != p["sha256"]:
            refused.append(p["name"])
            continue
        shutil.copy2(src, stage / p["name"])
        copied.append(p["name"])
    have = [p["name"] for p in manifest["parts"] if (stage / p["name"]).exists()]
    missing = [p["name"] for p in manifest["parts"] if p["name"] not in have]
    return {"bundle_sha256": manifest["bundle"]["sha256"], "copied": copied, "refused": refused,
            "present": have, "missing": missing}


def install(stage: pathlib.Path, site: pathlib.Path, python: str = sys.executable) -> dict:
    """Reassemble the bundle from the parts in ``stage``, check it and every wheel, and install the
    wheels into ``site`` (once per bundle)."""
    manifest = json.loads((stage / MANIFEST).read_text())
    marker = site / INSTALLED
    if marker.exists() and marker.read_text().strip() == manifest["bundle"]["sha256"]:
        return {"installed": "already", "site": str(site)}
    bundle = stage / "bundle.tar"
    h = hashlib.sha256()
    with open(bundle, "wb") as out:
        for p in manifest["parts"]:
            data = (stage / p["name"]).read_bytes()
            if hashlib.sha256(data).hexdigest() != p["sha256"]:
                raise SystemExit(f"part {p['name']} does not match its checksum")
            h.update(data)
            out.write(data)
    if h.hexdigest() != manifest["bundle"]["sha256"]:
        raise SystemExit("the reassembled bundle does not match its checksum")
    wheels = stage / "wheels"
    shutil.rmtree(wheels, ignore_errors=True)
    wheels.mkdir()
    with tarfile.open(bundle) as tar:
        tar.extractall(wheels, filter="data")
    bundle.unlink()
    for name, info in manifest["wheels"].items():
        if sha256_file(wheels / name) != info["sha256"]:
            raise SystemExit(f"wheel {name} does not match its checksum")
    site.mkdir(parents=True, exist_ok=True)
    cmd = [python, "-m", "pip", "install", "-q", "--no-index", "--no-deps", "--no-compile", "--no-cache-dir",
           "--upgrade", "--target", str(site)] + sorted(str(w) for w in wheels.glob("*.whl"))
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        raise SystemExit(f"pip install failed ({r.returncode}): {(r.stderr or r.stdout)[-2000:]}")
    marker.write_text(manifest["bundle"]["sha256"])
    shutil.rmtree(wheels, ignore_errors=True)
    return {"installed": sorted(manifest["wheels"]), "site": str(site)}


# --- steps ---------------------------------------------------------------------------------------
def child_env(site: pathlib.Path | None, stage: pathlib.Path) -> dict:
    env = dict(os.environ)
    paths = ([str(site)] if site is not None else []) + [str(SRC)] + ([env["PYTHONPATH"]] if env.get("PYTHONPATH") else [])
    env["PYTHONPATH"] = os.pathsep.join(paths)
    env.setdefault("MJXGAIT_WARP_CACHE", str(stage / "warp-kernels"))
    env["PYTHONUNBUFFERED"] = "1"
    return env


def run_child(rec: Record, name: str, argv: list[str], env: dict, timeout: float, cwd=SRC) -> dict:
    """Run ``argv`` with its output appended to OUT/log.txt; (exit status, wall, timed out)."""
    t0 = time.monotonic()
    shown = " ".join(a if len(a) < 300 else "<code>" for a in argv)
    rec.log(f"--- {name}: {shown} (timeout {timeout:.0f} s)")
    if timeout <= 1:
        return {"rc": None, "wall_s": 0.0, "timed_out": True, "note": "no time left"}
    with open(rec.out / "log.txt", "a") as log:
        proc = subprocess.Popen(argv, stdout=log, stderr=subprocess.STDOUT, env=env, cwd=cwd,
                                start_new_session=True)
        try:
            rc, timed_out = proc.wait(timeout=None if timeout == float("inf") else timeout), False
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, 9)  # the step and the children it started (bench rows)
            rc, timed_out = proc.wait(), True
    res = {"rc": rc, "wall_s": round(time.monotonic() - t0, 1), "timed_out": timed_out}
    rec.log(f"--- {name}: {res}")
    return res


DEVICES_CODE = r"""
import json, sys
import jax
info = {"devices": [str(d) for d in jax.devices()], "device_kind": jax.devices()[0].device_kind,
        "default_backend": jax.default_backend(), "python": sys.version.split()[0], "jax": jax.__version__}
for mod in ("mujoco", "warp", "numpy"):
    try:
        info[mod] = __import__(mod).__version__
    except Exception as e:  # noqa: BLE001
        info[mod] = f"not importable: {type(e).__name__}: {e}"
try:
    from mujoco import mjx
    info["mujoco_mjx"] = "importable"
except Exception as e:  # noqa: BLE001
    info["mujoco_mjx"] = f"not importable: {type(e).__name__}: {e}"
print("jax.devices():", jax.devices())
print(json.dumps(info))
open(sys.argv[1], "w").write(json.dumps(info, indent=1))
"""


def step_devices(rec, args, env):
    return run_child(rec, "devices", [sys.executable, "-c", DEVICES_CODE, str(rec.out / "devices.json")], env,
                     min(args.step_timeout, rec.left()))


def step_bench(rec, args, env):
    argv = [sys.executable, str(HERE), "--_bench", "--out", str(rec.out), "--stage", str(args.stage),
            "--robots", ",".join(args.robots), "--batches", ",".join(map(str, args.batches)),
            "--backends", ",".join(args.backends), "--duration", str(args.duration),
            "--iterations", str(args.iterations), "--row-timeout", str(args.row_timeout),
            "--agreement-steps", str(args.agreement_steps)]
    if args.done:
        argv += ["--done", str(args.done)]
    if args.deadline is not None:
        argv += ["--deadline", str(max(rec.left(), 0.0) + MARGIN_S / 2)]
    return run_child(rec, "bench", argv, env, rec.left() + MARGIN_S / 2)


def step_pso(rec, args, env):
    work = args.stage / "work" / "pso"
    shutil.rmtree(work, ignore_errors=True)
    size = ["--seeds", "4", "--iterations", "5", "--dim", "4", "--swarm", "4"] if args.tiny else []
    res = run_child(rec, "pso", [sys.executable, str(SRC / "scripts" / "bench_pso_overhead.py"), "--out", str(work)]
                    + size, env, min(args.step_timeout, rec.left()))
    if (work / "bench_pso.json").exists():
        shutil.copy2(work / "bench_pso.json", rec.out / "pso.json")
    return res


def _copy(src: pathlib.Path, dst: pathlib.Path) -> None:
    """A runs file, or a study folder (its lock and checkpoints left behind), copied over ``dst``."""
    if src.is_dir():
        shutil.copytree(src, dst, dirs_exist_ok=True, ignore=shutil.ignore_patterns(".lock", ".checkpoint-*"))
    else:
        shutil.copy2(src, dst)


def step_paper(rec, args, env, name: str):
    spec = PAPERS[name]
    keep = args.keep
    keep.mkdir(parents=True, exist_ok=True)
    runs = keep / spec["runs"]
    done_runs = args.done / spec["runs"] if args.done else None
    if not runs.exists() and done_runs is not None and done_runs.exists():
        _copy(done_runs, runs)  # an earlier call's runs file (or study folder): its parts are kept
    state_file = keep / f"{name}.parts.json"
    finished = json.loads(state_file.read_text()) if state_file.exists() else []
    if done_runs is not None and (args.done / f"{name}.parts.json").exists() and not finished:
        finished = json.loads((args.done / f"{name}.parts.json").read_text())
    results = {}
    for part in spec.get("parts", (None,)):
        if part in finished:
            results[str(part)] = "done earlier"
            continue
        left = rec.left()
        argv = [a.format(runs=runs, part=part, budget_s=f"{max(left - 60, 30):.0f}") for a in spec["argv"]]
        if args.tiny:
            argv[argv.index("--budget") + 1] = TINY_PAPERS[name]
        res = run_child(rec, f"{name}{'' if part is None else ' ' + part}", [sys.executable] + argv, env, left)
        results[str(part)] = res
        if res["rc"] == 0:
            finished.append(part)
            state_file.write_text(json.dumps(finished))
        if runs.exists():
            _copy(runs, rec.out / spec["runs"])
        if state_file.exists():
            shutil.copy2(state_file, rec.out / state_file.name)
        if res["rc"] != 0:
            break  # out of time, or broken: the later parts wait for the next call
    return {"parts": results, "resume": spec["resume"]}


# --- the bench step (a child process with the packages importable) --------------------------------
def bench_plan(robots, batches, backends) -> list[tuple[str, int, str]]:
    """Rows in the order they run: per batch, the raw pairs of every robot first, then the whole
    loops, then the rollouts (so a cut run has the table's first columns for every robot); one
    ``agreement`` row per robot after its first batch's raw pair."""
    rows = []
    for i, batch in enumerate(batches):
        for pair in (("warp_raw", "mjx_raw"), ("warp_loop", "loop"), ("warp_rollout", "mjx_rollout")):
            for robot in robots:
                rows += [(robot, batch, b) for b in pair if b in backends]
                if i == 0 and pair[0] == "warp_raw" and "warp_raw" in backends:
                    rows.append((robot, batch, "agreement"))
    return rows


def agreement(robot_name: str, steps: int = AGREEMENT_STEPS, worlds: int = 4) -> dict:
    """Final state after ``steps`` physics steps of a bare ``mjx.step`` scan from the robot's home
    keyframe (ctrl at the default pose) on MJX-JAX and on MuJoCo Warp, ``worlds`` identical worlds:
    the largest |difference| of the joint angles (rad, qpos[7:]) and of the torso position (m)."""
    import jax
    import jax.numpy as jnp
    import numpy as np

    from mjxgait import robots
    from mjxgait.sim.mjx_backend import lost_physics_mask
    from mjxgait.sim.simulator import configure_warp_cache
    from mjxgait.sim.state import mjx

    import warp

    warp.config.quiet = True
    configure_warp_cache(warp)
    robot = robots.load(robot_name)
    m = robot.model
    finals = {}
    for impl in ("jax", "warp"):
        mx = mjx.put_model(m, impl=impl)
        if impl == "warp":
            d = mjx.make_data(m, impl=impl, naconmax=int(mjx.make_data(m, impl="warp")._impl.naconmax) * worlds)
        else:
            d = mjx.make_data(m, impl=impl)
        d = d.replace(qpos=jnp.asarray(robot.qpos0, d.qpos.dtype), ctrl=jnp.asarray(robot.default_pose, d.ctrl.dtype))
        batched = jax.vmap(lambda _: d)(jnp.arange(worlds))
        fn = jax.jit(jax.vmap(lambda dd: jax.lax.scan(lambda x, _: (mjx.step(mx, x), None), dd, None, length=steps)[0]))
        out = jax.block_until_ready(fn(batched))
        finals[impl] = np.asarray(out.qpos, np.float64)
        if impl == "warp":
            lost = float(np.mean((np.asarray(out._impl.overflow) & lost_physics_mask()) != 0))
    j, w = finals["jax"], finals["warp"]
    return {"robot": robot_name, "backend": "agreement", "physics_steps": steps, "worlds": worlds,
            "max_abs_joint_rad": float(np.max(np.abs(j[:, 7:] - w[:, 7:]))),
            "max_abs_torso_m": float(np.max(np.abs(j[:, :3] - w[:, :3]))),
            "finite": bool(np.isfinite(j).all() and np.isfinite(w).all()), "warp_invalid_fraction": lost,
            "device": jax.devices()[0].device_kind, "timestep": float(m.opt.timestep)}


def _load_bench(path: pathlib.Path) -> list[dict]:
    return json.loads(path.read_text()) if path.exists() else []


def _key(row):
    return (row["robot"], row.get("batch"), row["backend"])


def bench_main(args) -> int:
    import importlib.util

    spec = importlib.util.spec_from_file_location("mjxgait_bench_script", BENCH)
    bench = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(bench)
    t0 = time.monotonic()
    out = args.out / "bench.json"
    rows = _load_bench(out)
    if args.done is not None:
        have = {_key(r) for r in rows}
        rows += [r for r in _load_bench(args.done / "bench.json") if _key(r) not in have]
    done = {_key(r) for r in rows if not r.get("skipped") or not str(r["skipped"]).startswith("timeout")}
    row_args = argparse.Namespace(fidelity="shipped", duration=args.duration, iterations=args.iterations, repeats=1,
                                  cache=False, stall_s=0.0, stall_retries=0, row_timeout=args.row_timeout)
    for robot, batch, backend in bench_plan(args.robots, args.batches, args.backends):
        key = (robot, None if backend == "agreement" else batch, backend)
        if key in done:
            continue
        left = float("inf") if args.deadline is None else args.deadline - (time.monotonic() - t0) - 5
        if left < 10:
            print(f"bench: no time left for {robot} {batch} {backend}", flush=True)
            break
        t_row = time.monotonic()
        if backend == "agreement":
            argv = [sys.executable, str(HERE), "--_agreement", robot, "--agreement-steps", str(args.agreement_steps),
                    "--out", str(args.out)]
            row_args_timeout = min(args.row_timeout, left)
            code, stdout, stderr, why = bench._run_watched(argv, row_args_timeout, None)
            lines = [ln for ln in stdout.splitlines() if ln.startswith("AGREEMENT ")]
            row = (json.loads(lines[-1][len("AGREEMENT "):]) if lines else
                   {"robot": robot, "batch": None, "backend": "agreement",
                    "skipped": why or f"exit {code}: {' | '.join((stderr or stdout).strip().splitlines()[-3:])}"[:500]})
            row["batch"] = None
        else:
            row_args.row_timeout = min(args.row_timeout, left)
            row = bench.run_row(robot, batch, backend, row_args)
        row["row_wall_s"] = round(time.monotonic() - t_row, 1)
        rows = [r for r in rows if _key(r) != _key(row)] + [row]
        done.add(key)
        out.write_text(json.dumps(rows, indent=1))
        status = row.get("skipped") or (f"{row['steps_per_s']:,.0f} steps/s, compile {row['compile_s']:.1f} s, "
                                        f"invalid {row.get('invalid_fraction')}" if backend != "agreement" else
                                        f"max |dq| {row['max_abs_joint_rad']:.3g} rad, torso {row['max_abs_torso_m']:.3g} m")
        print(f"[{time.monotonic() - t0:6.1f} s] {robot} {batch} {backend}: {status} ({row['row_wall_s']} s)", flush=True)
    speed_rows = [r for r in rows if r["backend"] != "agreement"]
    if speed_rows:
        (args.out / "bench.md").write_text(warp_table(rows) + "\n\n" + bench.markdown_table(speed_rows) + "\n")
    return 0


def _si(x) -> str:
    for scale, unit in ((1e6, " M"), (1e3, " k")):
        if x >= scale:
            v = x / scale
            return f"{v:.3g}{unit}" if v < 100 else f"{v:.0f}{unit}"
    return f"{x:.0f}"


def warp_table(rows: list[dict]) -> str:
    """docs/performance.md's MJWarp vs MJX-JAX table: per robot and batch, steps/s of raw / rollout / loop on
    both, the ratios, the agreement row, invalid fractions and compile times."""
    by = {_key(r): r for r in rows}
    agree = {r["robot"]: r for r in rows if r["backend"] == "agreement" and not r.get("skipped")}
    keys = sorted({(r["robot"], r["batch"]) for r in rows if r["backend"] != "agreement"},
                  key=lambda k: (ROBOTS.index(k[0]) if k[0] in ROBOTS else len(ROBOTS), k[0], k[1]))

    def cell(robot, batch, backend):
        r = by.get((robot, batch, backend))
        if r is None:
            return "–", None
        if r.get("skipped"):
            return "skipped", None
        bad = r.get("invalid_fraction") or 0.0
        return _si(r["steps_per_s"]) + (f" ({bad:.0%} invalid)" if bad > 0 else ""), r["steps_per_s"]

    lines = ["| robot | batch | raw MJX-JAX | raw MJWarp | × | rollout MJX-JAX | rollout MJWarp | × | loop MJX-JAX "
             "| loop MJWarp | × | compile loop JAX / Warp | final-state Δ (200 steps) |",
             "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|"]
    for robot, batch in keys:
        cells = []
        for jax_b, warp_b in (("mjx_raw", "warp_raw"), ("mjx_rollout", "warp_rollout"), ("loop", "warp_loop")):
            (cj, sj), (cw, sw) = cell(robot, batch, jax_b), cell(robot, batch, warp_b)
            cells += [cj, cw, "–" if not sj or not sw else f"{sw / sj:.2f}"]
        comp = [by.get((robot, batch, b), {}).get("compile_s") for b in ("loop", "warp_loop")]
        comp_s = " / ".join("–" if c is None else f"{c:.0f} s" for c in comp)
        a = agree.get(robot)
        delta = "–" if a is None else f"{a['max_abs_joint_rad']:.1e} rad, {a['max_abs_torso_m']:.1e} m"
        lines.append(f"| `{robot}` | {batch:,} | " + " | ".join(cells) + f" | {comp_s} | {delta} |")
    devs = sorted({r["device"] for r in rows if r.get("device")})
    return (f"MuJoCo Warp against MJX-JAX, physics steps/s ({', '.join(devs) or '–'}; scripts/gpu/entry.py bench):\n\n"
            + "\n".join(lines))


def main(argv=None) -> int:
    ints = lambda s: [int(v) for v in s.split(",") if v]  # noqa: E731
    strs = lambda s: [v for v in s.split(",") if v]  # noqa: E731
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--parts", type=pathlib.Path, default=None, help="folder of transferred parts and manifest")
    ap.add_argument("--stage", type=pathlib.Path, default=pathlib.Path("/tmp/mjxgait_gpu"))
    ap.add_argument("--out", type=pathlib.Path, required=True)
    ap.add_argument("--keep", type=pathlib.Path, default=None, help="paper runs files (default STAGE/keep)")
    ap.add_argument("--done", type=pathlib.Path, default=None, help="an earlier call's results (rows and parts done)")
    ap.add_argument("--steps", type=strs, default=["devices"], help=f"comma-separated, of {','.join(STEPS)}")
    ap.add_argument("--deadline", type=float, default=None, help="seconds this call may take in all")
    ap.add_argument("--step-timeout", type=float, default=600.0)
    ap.add_argument("--row-timeout", type=float, default=300.0)
    ap.add_argument("--no-install", action="store_true", help="the packages are importable already")
    ap.add_argument("--robots", type=strs, default=list(ROBOTS))
    ap.add_argument("--batches", type=ints, default=[4096, 32768])
    ap.add_argument("--backends", type=strs, default=list(BENCH_BACKENDS))
    ap.add_argument("--duration", type=float, default=0.4, help="simulated seconds per bench rollout")
    ap.add_argument("--iterations", type=int, default=2, help="bench loop iterations")
    ap.add_argument("--agreement-steps", type=int, default=AGREEMENT_STEPS)
    ap.add_argument("--tiny", action="store_true", help="every step at a CPU test's size")
    ap.add_argument("--_bench", action="store_true", help=argparse.SUPPRESS)
    ap.add_argument("--_agreement", default=None, help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    for name in ("parts", "stage", "out", "keep", "done"):  # the steps run from SRC: absolute paths
        if getattr(args, name) is not None:
            setattr(args, name, getattr(args, name).resolve())
    if args._agreement:
        print("AGREEMENT " + json.dumps(agreement(args._agreement, steps=args.agreement_steps)), flush=True)
        return 0
    if args._bench:
        return bench_main(args)
    unknown = [s for s in args.steps if s not in STEPS]
    if unknown:
        ap.error(f"unknown steps {unknown}; choose from {','.join(STEPS)}")
    args.keep = args.keep or args.stage / "keep"
    if args.tiny:
        args.agreement_steps = min(args.agreement_steps, 5)
    rec = Record(args.out, args.deadline)
    site = None
    if not args.no_install:
        state = collect(args.parts or SRC.parent / "parts", args.stage)
        rec.data["phases"]["collect"] = state
        rec.save()
        rec.log(f"collect: {state}")
        if state["refused"]:
            rec.log(f"refused parts (checksum): {state['refused']}")
        if state["missing"]:
            rec.log(f"waiting for parts {state['missing']}: carry them in the next call")
            return 3
        site = args.stage / "site"
        t0 = time.monotonic()
        rec.data["phases"]["install"] = {**install(args.stage, site), "wall_s": round(time.monotonic() - t0, 1)}
        rec.save()
        rec.log(f"install: {rec.data['phases']['install']}")
    env = child_env(site, args.stage)
    rec.data["warp_kernel_cache"] = env["MJXGAIT_WARP_CACHE"]
    for step in args.steps:
        t0 = time.monotonic()
        if step == "devices":
            res = step_devices(rec, args, env)
        elif step == "bench":
            res = step_bench(rec, args, env)
        elif step == "pso":
            res = step_pso(rec, args, env)
        else:
            res = step_paper(rec, args, env, step)
        rec.data["steps"][step] = {"result": res, "wall_s": round(time.monotonic() - t0, 1)}
        rec.save()
    rec.data["wall_s"] = round(rec.elapsed(), 1)
    rec.save()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
