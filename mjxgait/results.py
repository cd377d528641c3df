"""Result folders: what one experiment run leaves on disk.

A run of :func:`mjxgait.runs.run_experiment` (``mjxgait run``) writes

* ``config.toml`` — first, before the run: the experiment's name and its whole config dataclass,
  the run's seeds, PRNG key and checkpoint interval, and the provenance (device, package versions,
  precision, git commit). ``mjxgait run --from FOLDER/config.toml`` re-runs it
  (:func:`read_config`), and ``mjxgait run --resume FOLDER`` finishes an interrupted one;
* ``checkpoint.npz`` — during the run (:mod:`mjxgait.checkpoint`), removed when it is complete;

and at the end, from :func:`write`:

* ``history.npz`` — every per-iteration record of every seed, shape (seeds, iterations): ``best``,
  ``iteration_best``, ``evaluations``, ``invalid``, ``done`` and the optimizer's metrics as
  ``metrics.NAME`` (:func:`load_history` reads it back);
* ``best.json`` — the best parameter set by name, with units, bounds, its fitness and seed,
  ``best_valid`` (False: no seed evaluated a valid candidate, the fitness is ``-inf``) and, where the
  experiment has a simulator, ``walk``: the best walked again alone for twice the duration
  (:func:`mjxgait.sim.measures.walk_check`: fallen, max tilt in degrees, min height and the gait
  measures, duty factor, swing clearance, slip and cost of transport, of the window and the re-walk);
* ``bests.csv`` — every seed's best candidate (seed, fitness, every parameter with its unit);
* ``best_params.md`` — the same as a table;
* ``summary.csv`` — one row per seed: best fitness, evaluations, invalid candidates and
  ``initial_best``, that seed's best counted candidate of the first iteration (for a population
  method, the best of its random initial population);
* ``learning_curve.png`` and, where the experiment has a simulator and OpenGL is available,
  ``best_gait.gif`` (real time);
* ``summary.json`` — written **last**: best fitness per seed, wall time, the experiment's report on
  the best candidate, ``units`` of every parameter and the names of those without one
  (``params_without_unit``). A folder without it is incomplete (:func:`is_complete`).

Fitness values are printed with :func:`format_fitness` (five significant digits and the unit: a
distance of 0.0123 m reads ``0.0123 m``, never ``-0.01``); files keep the full float.

Every file is written to a temporary name of this process's own and renamed
(:func:`mjxgait.checkpoint.atomic_path`), so an interrupted or failed run (a full disk, a
read-only folder) never leaves a half-written file that looks complete, nor the temporary file.
A damaged file read back (truncated JSON, a broken ``.npz``, TOML that is not text) raises
:class:`~mjxgait.config.ConfigError` naming it.
"""

from __future__ import annotations

import contextlib
import csv
import dataclasses
import datetime as _dt
import importlib.metadata
import io
import json
import math
import pathlib
import subprocess
import tomllib
import zipfile

import jax
import numpy as np

from mjxgait.checkpoint import atomic_path, temp_path
from mjxgait.config import ConfigError

_atomic_path = atomic_path  # the name write() has always used

DAMAGED = (ValueError, EOFError, KeyError, zipfile.BadZipFile)
"""What reading a damaged file raises (``json.JSONDecodeError``, ``UnicodeDecodeError`` and a
TOML error are ValueErrors; a truncated ``.npz`` gives ``BadZipFile``, ``EOFError`` or a missing key)."""


def atomic_write(path: pathlib.Path, data: str | bytes) -> None:
    """Write ``path`` whole or not at all (a temporary file, fsynced, renamed into place; removed
    when the write fails: :func:`mjxgait.checkpoint.atomic_path`)."""
    with atomic_path(pathlib.Path(path)) as tmp:
        tmp.write_bytes(data if isinstance(data, bytes) else data.encode())


def check_writable(folder: pathlib.Path) -> None:
    """Raise ``OSError`` naming ``folder`` unless a file can be written, synced and removed there
    (checked before a run compiles anything, so a read-only folder fails in a second, not after
    the run)."""
    import os

    folder = pathlib.Path(folder)
    probe = temp_path(folder / "write-probe")
    try:
        with open(probe, "wb") as f:
            f.write(b"mjxgait")
            f.flush()
            os.fsync(f.fileno())
    except OSError as e:
        raise OSError(e.errno, f"cannot write into the folder ({e.strerror or e})", str(folder)) from e
    finally:
        with contextlib.suppress(OSError):
            probe.unlink(missing_ok=True)


def damaged(path, error: BaseException, hint: str = "") -> ConfigError:
    """The error for a file that cannot be read back as what it should be (it names the file)."""
    text = str(error).splitlines()[0] if str(error) else ""
    return ConfigError(f"{path} is damaged ({type(error).__name__}{': ' + text if text else ''})"
                       + (f"; {hint}" if hint else ""))


def read_json(path) -> dict:
    """A result file holding one JSON object (``best.json``, ``summary.json``); a damaged one raises
    :class:`~mjxgait.config.ConfigError` naming it."""
    path = pathlib.Path(path)
    try:
        data = json.loads(path.read_text())
    except FileNotFoundError:
        raise
    except (ValueError, IsADirectoryError) as e:
        raise damaged(path, e) from None
    if not isinstance(data, dict):
        raise damaged(path, ValueError(f"a JSON {type(data).__name__}, not an object"))
    return data


def provenance() -> dict:
    """Device, package versions, precision and the git commit of the code that ran."""
    device = jax.devices()[0]
    versions = {}
    for pkg in ("mjxgait", "jax", "jaxlib", "mujoco", "mujoco-mjx", "numpy"):
        try:
            versions[pkg] = importlib.metadata.version(pkg)
        except importlib.metadata.PackageNotFoundError:
            versions[pkg] = None
    commit = None
    with contextlib.suppress(Exception):
        here = pathlib.Path(__file__).resolve().parent
        commit = subprocess.run(["git", "rev-parse", "HEAD"], cwd=here, capture_output=True, text=True,
                                timeout=5).stdout.strip() or None
    return {"device": f"{device.platform}: {device.device_kind}", "devices": jax.device_count(),
            "x64": bool(jax.config.jax_enable_x64), "versions": versions, "commit": commit,
            "created": _dt.datetime.now().isoformat(timespec="seconds")}


def _toml_value(v) -> str:
    if v is None:
        return '"none"'  # TOML has no null: config values read "none" back as None (mjxgait.config.coerce)
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    if isinstance(v, (float, np.floating)):
        v = float(v)
        return repr(v) if math.isfinite(v) else ("nan" if v != v else ("inf" if v > 0 else "-inf"))
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_toml_value(a) for a in v) + "]"
    return json.dumps(str(v))  # a basic string with JSON escapes, valid TOML


def to_toml(d: dict) -> str:
    """A dict of scalars, lists and (one level of) tables as TOML text."""
    lines = [f"{k} = {_toml_value(v)}" for k, v in d.items() if not isinstance(v, dict)]
    for k, v in d.items():
        if isinstance(v, dict):
            lines += ["", f"[{k}]"]
            for kk, vv in v.items():
                if isinstance(vv, dict):
                    lines += [f"{kk}.{kkk} = {_toml_value(vvv)}" for kkk, vvv in vv.items()]
                else:
                    lines.append(f"{kk} = {_toml_value(vv)}")
    return "\n".join(lines) + "\n"


def write_config(out: pathlib.Path, exp, *, seeds: int, key: int, checkpoint_every: int | None = None) -> dict:
    """Write ``config.toml`` (before the run) and return what it holds."""
    cfg = {"experiment": exp.name, "seeds": int(seeds), "key": int(key), "iterations": int(exp.iterations),
           "backend": getattr(exp.simulator, "resolved_backend", "none"),
           "checkpoint_every": checkpoint_every, "config": dataclasses.asdict(exp.config), "provenance": provenance()}
    atomic_write(pathlib.Path(out) / "config.toml", to_toml(cfg))
    return cfg


def read_config(path) -> dict:
    """``config.toml`` (a path to the file or to its result folder) as a dict; the ``config``
    table's "none" strings are read back as None."""
    path = pathlib.Path(path)
    if path.is_dir():
        path = path / "config.toml"
    if not path.is_file():
        raise FileNotFoundError(f"no config file {path}")
    try:
        cfg = tomllib.loads(path.read_text())
    except tomllib.TOMLDecodeError as e:
        raise ValueError(f"{path}: not valid TOML ({e})") from None
    except UnicodeDecodeError:
        raise ValueError(f"{path}: not a text (UTF-8) file") from None
    for k in ("experiment", "seeds", "key", "config"):
        if k not in cfg:
            raise ValueError(f"{path}: missing {k!r}")
    if not isinstance(cfg["config"], dict):
        raise ValueError(f"{path}: 'config' must be a table, got {type(cfg['config']).__name__}")
    cfg["config"] = {k: (None if v == "none" else v) for k, v in cfg["config"].items()}
    if cfg.get("checkpoint_every") == "none":
        cfg["checkpoint_every"] = None
    return cfg


def is_complete(folder) -> bool:
    """Whether a result folder holds a finished run: its last file, ``summary.json``, is there and
    reads as a JSON object (a damaged one, e.g. cut short by a full disk, means unfinished: the
    run is resumed or re-run, never skipped)."""
    try:
        read_json(pathlib.Path(folder) / "summary.json")
    except (OSError, ConfigError):
        return False
    return True


def _history_arrays(history) -> dict[str, np.ndarray]:
    h = jax.tree.map(np.asarray, history)
    out = {f: getattr(h, f) for f in ("best", "iteration_best", "evaluations", "invalid", "done")}
    out.update(_flatten_metrics("metrics", h.metrics))
    return out


def _flatten_metrics(prefix: str, m) -> dict[str, np.ndarray]:
    """Metrics (a dataclass of arrays, possibly holding dicts or dataclasses) as ``prefix.a.b`` arrays."""
    if m is None:
        return {}
    if dataclasses.is_dataclass(m) and not isinstance(m, type):
        items = [(f.name, getattr(m, f.name)) for f in dataclasses.fields(m)]
    elif isinstance(m, dict):
        items = list(m.items())
    else:
        return {prefix: np.asarray(m)}
    out = {}
    for k, v in items:
        out.update(_flatten_metrics(f"{prefix}.{k}", v))
    return out


def format_fitness(value, unit: str = "", digits: int = 5) -> str:
    """A fitness for a printed line or table: ``digits`` significant digits (``-0.012346 m``,
    ``1020.4 cm/min``) and the unit after a space; ``inf`` / ``nan`` as such."""
    v = float(value)
    text = f"{v:.{digits}g}" if math.isfinite(v) else str(v)
    return f"{text} {unit}" if unit else text


def units_of(space) -> dict[str, str]:
    """Every parameter of ``space`` (constants included) with its unit; ``""`` where the space
    gives none (see ``summary.json["params_without_unit"]``)."""
    return {n: str(space.units.get(n, "")) for n in space.names}


def load_history(folder) -> dict[str, np.ndarray]:
    """``history.npz`` of a result folder as ``{name: array}``, every array shaped (seeds,
    iterations, ...): ``best`` (best fitness ever evaluated, never decreasing), ``iteration_best``
    (best counted candidate of that iteration), ``evaluations`` (cumulative counted evaluations),
    ``invalid`` (candidates whose simulation blew up that iteration), ``done`` (the optimizer had
    converged) and ``metrics.NAME`` for each of the optimizer's metrics (``metrics.mean``,
    ``metrics.best_half_mean`` for every family; e.g. ``metrics.inertia`` for PSO,
    ``metrics.evosax.std`` for CMA-ES through the evosax adapter)."""
    path = pathlib.Path(folder) / "history.npz"
    try:
        with np.load(path) as z:
            return {k: z[k] for k in z.files}
    except FileNotFoundError:
        raise
    except (*DAMAGED, IsADirectoryError) as e:
        raise damaged(path, e) from None


def _summary_csv(h: dict, evaluations: np.ndarray) -> str:
    buf = io.StringIO()
    w = csv.writer(buf)
    w.writerow(["seed", "best_fitness", "evaluations", "invalid", "initial_best"])
    for s in range(h["best"].shape[0]):
        w.writerow([s, float(h["best"][s, -1]), int(evaluations[s]), int(h["invalid"][s].sum()),
                    float(h["iteration_best"][s, 0])])
    return buf.getvalue()


def _bests_csv(space, best_x: np.ndarray, best_f: np.ndarray) -> str:
    """Every seed's best candidate: seed, fitness (``-inf`` for a seed that never evaluated a valid
    candidate: ``summary.json["best_valid_per_seed"]``), then each parameter (full vector, with its
    unit in the header: ``name [unit]``), so where the bests of all seeds sit in the box can be read
    from the folder alone."""
    buf = io.StringIO()
    w = csv.writer(buf)
    w.writerow(["seed", "fitness"] + [f"{n} [{u}]" if u else n for n, u in units_of(space).items()])
    full = np.asarray(space.expand(best_x.reshape(-1, space.dim)))
    for s, (f, row) in enumerate(zip(best_f.reshape(-1), full)):
        w.writerow([s, repr(float(f))] + [repr(float(v)) for v in row])
    return buf.getvalue()


def _walk_lines(walk: dict) -> dict:
    """The best's walk check without the per-foot gait tables (for ``summary.json``)."""
    keys = ("duration_s", "fallen", "fall_time_s", "unstable", "max_tilt_deg", "min_height_m")
    return {label: ({k: w[k] for k in keys} if isinstance(w, dict) else w) for label, w in walk.items()}


def write(exp, result, out: pathlib.Path, *, wall_s: float, seeds: int, key: int, video: bool = True) -> dict:
    """Write the results of one experiment run (``result`` with a leading seed axis) into ``out``;
    ``summary.json`` last. Returns the summary dict."""
    from mjxgait import viz

    out = pathlib.Path(out)
    out.mkdir(parents=True, exist_ok=True)
    if not (out / "config.toml").exists():
        write_config(out, exp, seeds=seeds, key=key)
    best_f = np.asarray(result.best_f)
    # validity first (``../shared/STUDY_RULES.md`` rule 8): an invalid best is -inf, so it never outranks a valid one
    valid = np.asarray(getattr(result, "best_valid", np.isfinite(best_f)), bool).reshape(best_f.shape)
    best_seed = int(np.argmax(best_f))
    best_x = np.asarray(result.best_x)[best_seed]
    space = exp.problem.space
    h = _history_arrays(result.history)
    evaluations = np.asarray(result.evaluations).reshape(-1)
    with _atomic_path(out / "history.npz") as tmp:
        with open(tmp, "wb") as f:
            np.savez_compressed(f, **h)
    params = space.to_dict(best_x)
    lo, hi = dict(zip(space.names, space.full_lower.tolist())), dict(zip(space.names, space.full_upper.tolist()))
    best = {"experiment": exp.name, "fitness": float(best_f[best_seed]), "fitness_label": exp.fitness_label,
            "fitness_unit": exp.fitness_unit, "seed": best_seed, "seeds": seeds, "best_valid": bool(valid[best_seed]),
            "params": params, "units": units_of(space),
            "bounds": {n: [lo[n], hi[n]] for n in params}, "search_vector": best_x.tolist()}
    # the best re-simulated alone (one candidate per call): its in-batch score may differ on a GPU
    # (batch position and size change kernel rounding; noisy problems also draw other noise)
    best["fitness_alone"] = float(exp.rescore_alone(best_x[None])[0])
    if exp.simulator is not None:  # walked again alone for twice the duration: tilt, height, gait measures
        from mjxgait.sim import measures

        try:
            best["walk"] = measures.walk_check(exp.simulator, np.asarray(space.expand(best_x)))
        except Exception as e:  # noqa: BLE001  (keep every other result; the folder says why)
            best["walk"] = {"skipped": f"{type(e).__name__}: {e}"}
            print(f"walk check of the best candidate skipped ({type(e).__name__}: {e})")
    atomic_write(out / "best.json", json.dumps(best, indent=2))
    atomic_write(out / "best_params.md",
                  f"# Best parameters ({exp.name}, seed {best_seed} of {seeds}, {exp.fitness_label} "
                  f"{format_fitness(best_f[best_seed], exp.fitness_unit)})\n\n" + viz.param_table(space, best_x, markdown=True) + "\n")
    atomic_write(out / "summary.csv", _summary_csv(h, evaluations))
    atomic_write(out / "bests.csv", _bests_csv(space, np.asarray(result.best_x), best_f))
    summary = {
        "best_fitness": float(best_f[best_seed]), "best_fitness_alone": best["fitness_alone"],
        "best_seed": best_seed, "best_valid": best["best_valid"], "fitness_label": exp.fitness_label,
        "fitness_unit": exp.fitness_unit,
        # statistics over the valid bests only; the seeds without one are counted (``../shared/STUDY_RULES.md`` rule 8)
        "best_fitness_per_seed": best_f.tolist(), "best_valid_per_seed": valid.tolist(),
        "invalid_best_seeds": int(np.sum(~valid)),
        "median_best_fitness": float(np.median(best_f[valid])) if valid.any() else -math.inf,
        # the first iteration's best counted candidate per seed (a population method: the best of its
        # random initial population): the best of them over seeds, and their median
        "initial_best_fitness": float(np.max(h["iteration_best"][:, 0])),
        "initial_median_fitness": float(np.median(h["iteration_best"][:, 0])),
        "evaluations_per_seed": evaluations.tolist(), "wall_s": wall_s, "best_params": params,
        "units": units_of(space), "params_without_unit": [n for n, u in units_of(space).items() if not u],
    }
    with _atomic_path(out / "learning_curve.png") as tmp:
        viz.save_learning_curve(result.history, tmp, ylabel=exp.fitness_label,
                                title=f"{exp.name}: median and IQR of {seeds} seeds")
    full = np.asarray(space.expand(best_x))
    if "walk" in best:
        summary["best_walk"] = _walk_lines(best["walk"])
    if exp.report is not None:
        summary["best_candidate"] = exp.report(full)
    if video and exp.simulator is not None:
        try:
            with _atomic_path(out / "best_gait.gif") as tmp:
                viz.render_gait_gif(exp.simulator, full, tmp)
            summary["video"] = "best_gait.gif"
        except Exception as e:  # no OpenGL here: say so, keep every other result
            if isinstance(e, OSError) and e.filename == str(out / "best_gait.gif"):
                raise  # the folder cannot take the file (a full disk): the run's error, not a skipped video
            summary["video"] = f"skipped: {type(e).__name__}: {e}"
            print(f"video of the best candidate skipped ({type(e).__name__}: {e}); set MUJOCO_GL=egl or osmesa")
    atomic_write(out / "summary.json", json.dumps(summary, indent=2))
    (out / "checkpoint.npz").unlink(missing_ok=True)
    return summary
