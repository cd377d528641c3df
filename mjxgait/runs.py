"""The application layer: run, resume, sweep, compare, report and render, as functions the command
line (:mod:`mjxgait.cli`, argument parsing only), the cluster layer and notebooks call alike.

Every run writes a result folder (:mod:`mjxgait.results`): ``config.toml`` first, a checkpoint
while it runs, ``summary.json`` last. Bad names, keys, values or files raise
:class:`~mjxgait.config.ConfigError` naming what is wrong, before anything is compiled or written.
"""

from __future__ import annotations

import contextlib
import dataclasses
import datetime as _dt
import itertools
import json
import math
import pathlib
import re
import time
import tomllib
import warnings

import jax
import numpy as np

from mjxgait import benchmarks, cache, experiments, loop, optim, results, robots, viz
from mjxgait.study import comparison as studies
from mjxgait.checkpoint import CheckpointError, PathLock, PathLockedError, remove_temp_files
from mjxgait.config import ConfigError, short

MAX_NAME = 120
"""The most bytes of a folder name made from an experiment name or a sweep cell (:func:`safe_name`)."""


def safe_name(text: str, limit: int = MAX_NAME) -> str:
    """``text`` (an experiment name, a sweep cell ``robot=aibo_ers7,duration=0.1``) as one folder
    name: a path separator, a control character or a leading dot (``..``, a hidden name) becomes
    ``_``, and a name longer than ``limit`` bytes is cut and ends in a hash of the whole text (two
    long names stay two folders). Other characters are kept, so ordinary names are unchanged."""
    import hashlib

    name = re.sub(r"[/\\\x00-\x1f\x7f]", "_", str(text))
    name = re.sub(r"^\.", "_", name) or "_"
    if len(name.encode()) > limit:
        digest = hashlib.sha1(str(text).encode()).hexdigest()[:12]
        cut = name
        while len(cut.encode()) > limit - len(digest) - 1:
            cut = cut[:-1]
        name = f"{cut}-{digest}"
    return name


def fresh_folder(name: str) -> pathlib.Path:
    """results/NAME-YYYYmmdd-HHMMSS[-k]: never an existing folder (two runs in one second); NAME
    made safe as a folder name (:func:`safe_name`)."""
    stamp = _dt.datetime.now().strftime("%Y%m%d-%H%M%S")
    base = pathlib.Path("results") / f"{safe_name(name, MAX_NAME - 20)}-{stamp}"
    folder, k = base, 1
    while True:
        try:
            folder.mkdir(parents=True, exist_ok=False)
            return folder
        except FileExistsError:
            k += 1
            folder = base.with_name(f"{base.name}-{k}")


MAX_KEY = 2**63 - 1
MAX_CELLS = 10_000
"""A sweep grid with more cells than this is refused unless ``force=True`` (``--force``)."""


def check_count(name: str, value, minimum: int = 1, maximum: int | None = None) -> int:
    """An integer option (seeds, a key, a checkpoint interval) or a :class:`ConfigError` naming it."""
    if isinstance(value, bool) or not isinstance(value, int):
        raise ConfigError(f"{name} must be an integer, got {short(value)}")
    if value < minimum or (maximum is not None and value > maximum):
        bound = f">= {minimum}" if maximum is None else f"in [{minimum}, {maximum}]"
        raise ConfigError(f"{name} must be {bound}, got {value}")
    return value


def out_folder(out: pathlib.Path | None, name: str, resume: bool) -> pathlib.Path:
    """The run's result folder, made, and checked to be writable (``OSError`` naming it) before
    anything is compiled."""
    if out is None:
        out = fresh_folder(name)
        results.check_writable(out)
        return out
    if out.exists() and not out.is_dir():
        raise ConfigError(f"--out {out} is a file, not a folder")
    if results.is_complete(out):
        raise ConfigError(f"{out} already holds a finished run; choose another --out")
    if (out / "config.toml").exists() and not resume:
        raise ConfigError(f"{out} holds an unfinished run; finish it with `mjxgait run --resume {out}`")
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise ConfigError(f"cannot create the result folder {out}: {e.strerror or e}") from None
    results.check_writable(out)
    return out


class FolderLock(PathLock):
    """An exclusive lock on a result folder while a run owns it (``FOLDER/.lock``, an ``flock``:
    :class:`mjxgait.checkpoint.PathLock`): a second run or ``--resume`` of the same folder is
    refused instead of racing the first. Removing the lock file never hides the run's own error."""

    def __init__(self, folder: pathlib.Path):
        super().__init__(pathlib.Path(folder) / ".lock", str(folder))

    def __enter__(self):
        try:
            self.acquire()
        except PathLockedError as e:
            raise ConfigError(f"{self.path.parent} is in use by another run (its .lock is held)") from e
        remove_temp_files(self.path.parent)  # a killed run's partial writes: this run owns the folder now
        return self


@contextlib.contextmanager
def warnings_once():
    """Show each warning (category and text) once inside the block — once per run, not once per
    sweep cell or per rebuilt experiment. The warning filters are left as they are (an ``error``
    filter still raises, an ``ignore`` still hides); only repeats of a shown warning are dropped."""
    shown = warnings.showwarning
    seen: set = set()

    def show_once(message, category, *args, **kwargs):
        key = (category, str(message))
        if key not in seen:
            seen.add(key)
            shown(message, category, *args, **kwargs)

    warnings.showwarning = show_once
    try:
        yield
    finally:
        if warnings.showwarning is show_once:
            warnings.showwarning = shown


def check_first_iteration(exp, result, label: str) -> None:
    """Warn (:class:`mjxgait.study.comparison.FirstIterationWarning`, one text for every run, so
    :func:`warnings_once` shows it once) and print the seeds where the whole first iteration scored
    the fall or the invalid score (:func:`mjxgait.study.comparison.first_iteration_fell`)."""
    fell = studies.first_iteration_fell(result.history, exp.problem.invalid_fitness)
    if fell.any():
        print(f"{label}: the whole first iteration scored the fall (or invalid) score on {int(fell.sum())} of "
              f"{fell.size} seed(s)", flush=True)
        warnings.warn("mjxgait run: on some seed every candidate of the first iteration fell (the fall or invalid "
                      "score): the run started from no working gait; narrow the space's initial range around a "
                      "standing pose or use a smaller initial step", studies.FirstIterationWarning, stacklevel=2)


def run_experiment(name: str, *, seeds: int, overrides: dict, out: pathlib.Path | None, key: int = 0,
                   checkpoint_every: int | None = 10, resume: bool = False, progress: bool = True,
                   video: bool = True) -> dict:
    """Run experiment ``name`` into a result folder (checkpointed every ``checkpoint_every``
    iterations; ``resume=True`` continues the folder's checkpoint). Returns the summary dict."""
    check_count("seeds", seeds)
    check_count("key", key, 0, MAX_KEY)
    if checkpoint_every is not None:
        check_count("checkpoint_every", checkpoint_every)
    folder = cache.enable()
    with warnings_once():
        exp = experiments.get(name, **overrides)
        out = out_folder(out, name, resume)
        with FolderLock(out):
            return _run_into(exp, name, out, folder, seeds=seeds, key=key, checkpoint_every=checkpoint_every,
                             resume=resume, progress=progress, video=video)


def _run_into(exp, name, out, folder, *, seeds, key, checkpoint_every, resume, progress, video) -> dict:
    if not resume:
        results.write_config(out, exp, seeds=seeds, key=key, checkpoint_every=checkpoint_every)
    backend = getattr(exp.simulator, "resolved_backend", "-")
    print(f"{name}: {seeds} seed(s) x {exp.iterations} iterations on {jax.devices()[0].device_kind} "
          f"(backend {backend}; compile cache {folder}) -> {out}", flush=True)
    t0 = time.perf_counter()
    try:
        result = exp.run(seeds=seeds, key=jax.random.PRNGKey(key), progress=progress,
                         checkpoint=None if checkpoint_every is None else out / "checkpoint.npz",
                         checkpoint_every=checkpoint_every)
    except CheckpointError as e:
        raise ConfigError(str(e)) from None
    wall = time.perf_counter() - t0
    check_first_iteration(exp, result, name)
    summary = results.write(exp, result, out, wall_s=wall, seeds=seeds, key=key, video=video)
    fmt = lambda v: results.format_fitness(v, exp.fitness_unit)  # noqa: E731
    print(f"best {exp.fitness_label} {fmt(summary['best_fitness'])} (median over seeds "
          f"{fmt(summary['median_best_fitness'])}); first iteration: best {fmt(summary['initial_best_fitness'])}, "
          f"median over seeds {fmt(summary['initial_median_fitness'])}; in {wall:.1f} s")
    print(f"results written to {out.resolve()}")
    return summary


def read_config(path) -> dict:
    try:
        return results.read_config(path)
    except (FileNotFoundError, ValueError) as e:
        raise ConfigError(str(e)) from None


def resume(folder: pathlib.Path, **kw) -> dict | None:
    """Finish the interrupted run in ``folder`` (nothing to do if it is complete)."""
    if results.is_complete(folder):
        print(f"{folder} is complete; nothing to resume")
        return None
    cfg = read_config(folder)
    return run_experiment(cfg["experiment"], seeds=cfg["seeds"], overrides=cfg["config"], out=folder,
                          key=cfg["key"], checkpoint_every=cfg.get("checkpoint_every"), resume=True, **kw)


# --- sweeps ------------------------------------------------------------------------------------
def grid_cells(grid: dict) -> list[dict]:
    for k, v in grid.items():
        if not isinstance(v, list) or not v:
            raise ConfigError(f"sweep [grid] {k} must be a non-empty list of values, got {short(v)}")
    keys = list(grid)
    return [dict(zip(keys, values)) for values in itertools.product(*(grid[k] for k in keys))]


def cell_name(cell: dict) -> str:
    """The folder name of a sweep cell: ``key=value,...`` (``base`` for none), made safe as one
    folder name (:func:`safe_name`: a value with ``/`` or a leading dot never leaves the sweep folder)."""
    return safe_name(",".join(f"{k}={v}" for k, v in cell.items()) or "base")


@dataclasses.dataclass(frozen=True)
class SweepPlan:
    """What a sweep file asks for, checked: the experiment, its fixed overrides, the grid's cells,
    seeds, key, checkpoint interval and the sweep folder (one result folder per cell below it)."""

    experiment: str
    base: dict  # the [set] overrides every cell shares
    cells: tuple  # one dict of [grid] values per cell, in itertools.product order
    seeds: int
    key: int
    checkpoint_every: int | None
    root: pathlib.Path

    def overrides(self, cell: dict) -> dict:
        return {**self.base, **cell}

    def folder(self, cell: dict) -> pathlib.Path:
        return self.root / cell_name(cell)


def plan_sweep(path: pathlib.Path, *, force: bool = False, progress: bool = False) -> SweepPlan:
    """Read and check a sweep file (docs/command-line.md): unknown keys, a missing experiment, an empty
    grid axis and every cell's config are refused (:class:`ConfigError`) before anything runs."""
    spec = read_sweep_file(path)
    unknown = set(spec) - {"experiment", "seeds", "key", "out", "checkpoint_every", "set", "grid"}
    if unknown:
        raise ConfigError(f"{path}: unknown sweep key(s) {', '.join(short(k, as_repr=False) for k in sorted(unknown))}")
    if "experiment" not in spec:
        raise ConfigError(f"{path}: missing 'experiment'")
    if not isinstance(spec["experiment"], str) or not spec["experiment"]:
        raise ConfigError(f"{path}: experiment must be an experiment's name (a string), got {short(spec['experiment'])}")
    if "out" in spec and (not isinstance(spec["out"], str) or not spec["out"].strip()):
        raise ConfigError(f"{path}: out must be a non-empty folder path (a string), got {short(spec['out'])}")
    for table in ("set", "grid"):
        if not isinstance(spec.get(table, {}), dict):
            raise ConfigError(f"{path}: [{table}] must be a table of key = value, got {short(spec[table])}")
    every = spec.get("checkpoint_every", 10)
    every = None if (every == 0 and type(every) is int) else check_count(f"{path}: checkpoint_every", every)
    grid = dict(spec.get("grid", {}))
    n_cells = math.prod(len(v) if isinstance(v, list) else 1 for v in grid.values())
    if n_cells > MAX_CELLS and not force:
        raise ConfigError(f"{path}: the grid has {n_cells} cells (> {MAX_CELLS}); pass --force to run them all")
    plan = SweepPlan(experiment=spec["experiment"], base=dict(spec.get("set", {})), cells=tuple(grid_cells(grid)),
                     seeds=check_count(f"{path}: seeds", spec.get("seeds", 1)),
                     key=check_count(f"{path}: key", spec.get("key", 0), 0, MAX_KEY), checkpoint_every=every,
                     root=pathlib.Path(spec.get("out", f"results/sweep-{pathlib.Path(path).stem}")))
    folders: dict[str, dict] = {}
    for i, cell in enumerate(plan.cells):  # every cell's config is checked before anything runs
        if progress and len(plan.cells) > 100 and i % 100 == 0:
            print(f"checking cell {i + 1} of {len(plan.cells)}", flush=True)
        overrides = plan.overrides(cell)
        cfg = dataclasses.asdict(experiments.get(plan.experiment, **overrides).config)
        for k, v in overrides.items():  # TOML has numbers and booleans: "0.1" in a file is a mistake
            if isinstance(v, str) and cfg.get(k) is not None and not isinstance(cfg[k], str):
                raise ConfigError(f"{path}: {k} = {short(v)} is a string; write the "
                                  f"{type(cfg[k]).__name__} without quotes ({k} = {short(v, as_repr=False)})")
        name = plan.folder(cell).name
        if cfg in folders.values():
            other = next(n for n, c in folders.items() if c == cfg)
            raise ConfigError(f"{path}: cells {other!r} and {name!r} are the same run (a repeated grid value)")
        if name in folders:
            raise ConfigError(f"{path}: two cells have the folder name {name!r} (their values differ only in "
                              "characters a folder name cannot hold)")
        folders[name] = cfg
    return plan


def read_sweep_file(path) -> dict:
    """A sweep file's TOML as a dict; a missing file, a folder, a binary file or bad TOML raise a
    :class:`ConfigError` naming it (other ``OSError``, e.g. no permission, propagate naming it)."""
    path = pathlib.Path(path)
    try:
        return tomllib.loads(path.read_text())
    except FileNotFoundError:
        raise ConfigError(f"no sweep file {path}") from None
    except IsADirectoryError:
        raise ConfigError(f"{path} is a folder, not a sweep file") from None
    except UnicodeDecodeError:
        raise ConfigError(f"{path}: not a text (UTF-8) file, not a sweep file") from None
    except tomllib.TOMLDecodeError as e:
        raise ConfigError(f"{path}: not valid TOML ({e})") from None


def _comparable(cfg: dict) -> dict:
    """A config dict as ``config.toml`` reads it back (tuples as lists, None as "none" -> None)."""
    back = tomllib.loads(results.to_toml({"config": cfg}))["config"]
    return {k: (None if v == "none" else v) for k, v in back.items()}


def stale_reason(plan: SweepPlan, cell: dict) -> str | None:
    """Why the run already in a cell's folder is not the run the sweep file now asks for (its
    ``config.toml`` differs from the plan: another experiment, seeds, key or config value; for an
    unfinished run also the checkpoint interval), or None when it is the same run or nothing is
    there. An unreadable ``config.toml`` is a reason."""
    folder = plan.folder(cell)
    if not (folder / "config.toml").exists():
        return None
    try:
        have = results.read_config(folder)
    except (OSError, ValueError) as e:
        return f"its config.toml cannot be read ({short(str(e), as_repr=False)})"
    want = _comparable(dataclasses.asdict(experiments.get(plan.experiment, **plan.overrides(cell)).config))
    diffs = [f"{k} {short(have.get(k), 30)} -> {short(v, 30)}" for k, v in
             (("experiment", plan.experiment), ("seeds", plan.seeds), ("key", plan.key)) if have.get(k) != v]
    got = have["config"]
    diffs += [f"{k} {short(got.get(k), 30)} -> {short(want.get(k), 30)}" for k in sorted(set(got) | set(want))
              if got.get(k) != want.get(k)]
    if not results.is_complete(folder) and have.get("checkpoint_every") != plan.checkpoint_every:
        diffs.append(f"checkpoint_every {have.get('checkpoint_every')} -> {plan.checkpoint_every}")
    return "; ".join(diffs) or None


def retire_stale_cell(plan: SweepPlan, cell: dict) -> pathlib.Path | None:
    """Move a cell folder whose run is not the one the sweep file asks for (:func:`stale_reason`)
    to ``ROOT/.stale/CELL-TIMESTAMP`` (kept, never deleted; out of ``sweep.csv``), so the cell runs
    again from the start. Returns where it went, or None. A folder in use by a run is refused."""
    reason = stale_reason(plan, cell)
    if reason is None:
        return None
    folder = plan.folder(cell)
    with FolderLock(folder):  # refused while another run owns the folder
        pass
    stale = plan.root / ".stale"
    stale.mkdir(exist_ok=True)
    target = stale / f"{folder.name}-{_dt.datetime.now().strftime('%Y%m%d-%H%M%S-%f')}"
    folder.rename(target)
    print(f"  {folder.name}: the run there differs from the sweep file ({reason}); moved to {target}, run again",
          flush=True)
    return target


def run_cell(plan: SweepPlan, cell: dict, *, video: bool = False, progress: bool = True,
             check_stale: bool = True) -> dict | None:
    """Run one cell of a sweep into its folder: skipped if complete (returns None), resumed if
    started, else run from the start; a folder holding another run than the plan's (its config
    changed in the sweep file) is moved aside first (:func:`retire_stale_cell`; ``check_stale=False``:
    the caller did). Returns the summary dict of the run."""
    folder = plan.folder(cell)
    if check_stale:
        retire_stale_cell(plan, cell)
    if results.is_complete(folder):
        print("  complete: skipped")
        return None
    started = (folder / "config.toml").exists()
    return run_experiment(plan.experiment, seeds=plan.seeds, overrides=plan.overrides(cell), out=folder,
                          key=plan.key, checkpoint_every=plan.checkpoint_every, resume=started, video=video,
                          progress=progress)


def write_sweep_table(root: pathlib.Path) -> pathlib.Path:
    """``sweep.csv`` of a sweep folder: one row per finished cell (:func:`mjxgait.study.write_table`)."""
    table = studies.load(sorted(root.glob("*/summary.json")), as_frame=False)
    studies.write_table(table, root / "sweep.csv")
    print(f"sweep table written to {(root / 'sweep.csv').resolve()}")
    return root / "sweep.csv"


def _x0_key(x0):
    return None if x0 is None else (np.asarray(x0).dtype.str, np.asarray(x0).shape, np.asarray(x0).tobytes())


def fusable_groups(plan: SweepPlan, *, log=print) -> list[list[dict]]:
    """The cells of ``plan`` grouped into compiled calls: cells that differ only in the optimizer's
    hyperparameters (its params pytree) are one group, run as one :func:`mjxgait.run_sweep`.

    A grid axis is *problem-neutral* when changing it (from the first cell, each of its values)
    leaves the problem the same function (:func:`mjxgait.study.signature` of ``evaluate``: its
    jaxpr and constants, traced, not compiled) with the same space, iteration count and warm
    start. Cells fuse when they agree on every other axis and their optimizers have the same
    static structure (:func:`mjxgait.study.optimizer_signature`) and params shapes. A problem
    whose jaxpr holds a host callback (the native backend) cannot be shown to be the same: its
    cells run one by one. Complete cells and cells with a checkpoint (resumed) are groups of one."""
    fresh = [c for c in plan.cells if not results.is_complete(plan.folder(c))
             and not (plan.folder(c) / "checkpoint.npz").exists()]
    if len(fresh) < 2:
        return [[c] for c in plan.cells]
    exps = {cell_name(c): experiments.get(plan.experiment, **plan.overrides(c)) for c in fresh}
    base = fresh[0]
    e0 = exps[cell_name(base)]
    x = e0.problem.space.sample(jax.random.PRNGKey(0), 2)

    def problem_key(e):
        return (studies.signature(e.problem.evaluate, jax.random.PRNGKey(0), x), tuple(e.problem.space.names),
                np.asarray(e.problem.space.full_lower).tobytes(), np.asarray(e.problem.space.full_upper).tobytes(),
                e.iterations, _x0_key(e.x0), e.problem.invalid_fitness)

    k0 = problem_key(e0)
    if k0[0] is None:
        log("sweep: the problem runs a host callback (native backend): cells are not fused")
        return [[c] for c in plan.cells]
    neutral = set()
    for axis in base:  # each value of the axis, the other axes at the first fresh cell's values
        values = list(dict.fromkeys(repr(c[axis]) for c in fresh if c[axis] != base[axis]))
        same = True
        for v in values:
            probe = {**base, axis: next(c[axis] for c in fresh if repr(c[axis]) == v)}
            e = exps.get(cell_name(probe)) or experiments.get(plan.experiment, **plan.overrides(probe))
            if problem_key(e) != k0:
                same = False
                break
        if same:
            neutral.add(axis)

    def key_of(c):
        e = exps[cell_name(c)]
        sig = studies.optimizer_signature(e.optimizer, e.problem.space)
        if sig is None:
            return None
        rest = tuple((k, repr(v)) for k, v in c.items() if k not in neutral)
        return rest, sig, studies.params_shape(e.optimizer.default_params), e.iterations, _x0_key(e.x0)

    by_name = {cell_name(c): c for c in fresh}
    groups = studies.fuse_groups(by_name, key_of)
    out = [[by_name[n] for n in g] for g in groups]
    done = {cell_name(c) for c in fresh}
    out += [[c] for c in plan.cells if cell_name(c) not in done]
    order = {cell_name(c): i for i, c in enumerate(plan.cells)}
    return sorted(out, key=lambda g: order[cell_name(g[0])])


def run_group(exps: list, params: list, folders: list[pathlib.Path], *, seeds: int, key: int, checkpoint=None,
              checkpoint_every: int | None = 10, deadline: float | None = None, progress: bool = True,
              video: bool = False, log=print) -> list[dict]:
    """One problem under several optimizer params as **one** compiled call, each setting's runs
    written to its own result folder (``results.write`` with that setting's experiment ``exps[i]``;
    ``config.toml`` first). ``exps`` share one problem and optimizer structure (the first one's is
    run); one setting is a :func:`mjxgait.run_seeds`, several a :func:`mjxgait.run_sweep` with the
    same keys. What both ``mjxgait sweep`` (fused cells) and :func:`run` use. Returns the summaries."""
    exp = exps[0]
    for e, out in zip(exps, folders):
        out.mkdir(parents=True, exist_ok=True)
        if not (out / "config.toml").exists():
            results.write_config(out, e, seeds=seeds, key=key, checkpoint_every=checkpoint_every)
    common = dict(seeds=seeds, iterations=exp.iterations, key=jax.random.PRNGKey(key), x0=exp.x0, progress=progress,
                  checkpoint=checkpoint, checkpoint_every=checkpoint_every if checkpoint is not None else None,
                  deadline=deadline)
    t0 = time.perf_counter()
    try:
        if len(params) == 1:
            per = [loop.run_seeds(exp.problem, exp.optimizer, params=params[0], **common)]
        else:
            r = loop.run_sweep(exp.problem, exp.optimizer, studies.stack_params(params), **common)
            per = [jax.tree.map(lambda a, i=i: a[i], r) for i in range(len(params))]
    except CheckpointError as e:
        raise ConfigError(str(e)) from None
    wall = time.perf_counter() - t0
    summaries = []
    for e, r, out in zip(exps, per, folders):
        check_first_iteration(e, r, out.name)
        s = results.write(e, r, out, wall_s=wall, seeds=seeds, key=key, video=video)
        log(f"  {out.name}: best {results.format_fitness(s['best_fitness'], e.fitness_unit)} "
            f"(median over seeds {results.format_fitness(s['median_best_fitness'], e.fitness_unit)}) -> {out}")
        summaries.append(s)
    if checkpoint is not None:
        pathlib.Path(checkpoint).unlink(missing_ok=True)
    return summaries


def run_fused(plan: SweepPlan, cells: list[dict], *, video: bool = False, progress: bool = True) -> list[dict]:
    """Run cells that differ only in optimizer hyperparameters as one compiled
    :func:`mjxgait.run_sweep` over their stacked params (the same PRNG keys as each cell's own run),
    and write each cell's result folder as :func:`run_experiment` would
    (:func:`run_group`, what a study's fused arms run through too). The group is
    checkpointed in ``ROOT/.fused-HASH.npz`` (an interrupted group resumes when the sweep is run again)."""
    import contextlib
    import hashlib

    folder = cache.enable()
    exps = [experiments.get(plan.experiment, **plan.overrides(c)) for c in cells]
    names = [cell_name(c) for c in cells]
    ck = plan.root / f".fused-{hashlib.sha1('|'.join(names).encode()).hexdigest()[:12]}.npz"
    outs = [plan.folder(c) for c in cells]
    with contextlib.ExitStack() as stack:
        for out in outs:
            out.mkdir(parents=True, exist_ok=True)
            stack.enter_context(FolderLock(out))
        print(f"fused {len(cells)} cells into one compiled call (they differ only in optimizer params; compile cache "
              f"{folder}): {', '.join(names)}", flush=True)
        t0 = time.perf_counter()
        summaries = run_group(exps, [e.optimizer.default_params for e in exps], outs, seeds=plan.seeds, key=plan.key,
                              checkpoint=None if plan.checkpoint_every is None else ck,
                              checkpoint_every=plan.checkpoint_every, progress=progress, video=video,
                              log=lambda s: print(s, flush=True))
    print(f"  {len(cells)} fused cells in {time.perf_counter() - t0:.1f} s", flush=True)
    return summaries


def sweep(path: pathlib.Path, *, video: bool = False, progress: bool = True, force: bool = False,
          fuse: bool = True) -> pathlib.Path:
    """Run every cell of a sweep file (docs/command-line.md) in this process; a finished cell is skipped,
    an interrupted one resumed. Cells that differ only in optimizer hyperparameters are fused into
    one compiled call (:func:`fusable_groups`, :func:`run_fused`; ``fuse=False``: one run per
    cell). Returns the sweep folder (one result folder per cell, and ``sweep.csv``).
    :func:`mjxgait.cluster.ray_sweep` runs the cells as Ray tasks."""
    with warnings_once():  # each warning once per sweep, not per cell
        return _sweep(path, video=video, progress=progress, force=force, fuse=fuse)


def _sweep(path, *, video, progress, force, fuse) -> pathlib.Path:
    plan = plan_sweep(path, force=force, progress=progress)
    print(f"sweep {path}: {len(plan.cells)} cell(s) of {plan.experiment} x {plan.seeds} seed(s) -> {plan.root}",
          flush=True)
    try:
        plan.root.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise ConfigError(f"cannot create the sweep folder {plan.root}: {e.strerror or e}") from None
    results.check_writable(plan.root)
    for cell in plan.cells:  # a cell whose config changed in the sweep file runs again
        retire_stale_cell(plan, cell)
    groups = fusable_groups(plan) if fuse else [[c] for c in plan.cells]
    i = 0
    for group in groups:
        if len(group) > 1:
            print(f"[{i + 1}-{i + len(group)}/{len(plan.cells)}] fused: {', '.join(plan.folder(c).name for c in group)}",
                  flush=True)
            run_fused(plan, group, video=video, progress=progress)
        else:
            print(f"[{i + 1}/{len(plan.cells)}] {plan.folder(group[0]).name}", flush=True)
            run_cell(plan, group[0], video=video, progress=progress, check_stale=False)
        i += len(group)
    write_sweep_table(plan.root)
    return plan.root


# --- compare -------------------------------------------------------------------------------------
def compare(problems: list[str], *, budget: int, seeds: int, out: pathlib.Path | None, overrides: dict,
            methods: list[str] | None = None, progress: bool = True, reference: str | None = None) -> pathlib.Path:
    """Every method of :func:`mjxgait.study.default_methods` (or the named ``methods``) on every
    named problem at exactly ``budget`` counted evaluations over ``seeds`` paired seeds
    (:func:`mjxgait.study.compare`: methods of one family are one compiled call, paired Wilcoxon
    tests against ``reference``). Writes into ``out``: ``comparison.csv`` / ``.md`` (a row per
    problem x method), ``seeds.csv`` (a row per problem x method x seed), ``comparison.png`` and
    ``compare.json``. The persistent compilation cache (:mod:`mjxgait.cache`) is on."""
    check_count("budget", budget)
    check_count("seeds", seeds)
    folder = cache.enable()
    try:
        probs = {name: resolve_problem(name, overrides) for name in problems}
    except ValueError as e:
        raise ConfigError(str(e)) from None
    table = studies.default_methods(budget)
    if methods:
        unknown = [m for m in methods if m not in table]
        if unknown:
            raise ConfigError(f"unknown method(s) {unknown}; choose from {sorted(table)} (a comma inside a name: "
                              "write it \\, in --methods, or give the name with --method NAME)")
        table = {m: table[m] for m in dict.fromkeys(methods)}
    if reference is not None and reference not in table:
        raise ConfigError(f"--reference {reference!r} is not among the methods compared ({', '.join(table)})")
    out = out or fresh_folder("compare")
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise ConfigError(f"cannot create the comparison folder {out}: {e.strerror or e}") from None
    results.check_writable(out)
    print(f"compare: {len(probs)} problem(s) x {len(table)} method(s) x {seeds} seed(s) at {budget} evaluations "
          f"(compile cache {folder}) -> {out}", flush=True)
    t0 = time.perf_counter()
    try:
        with warnings_once():
            rows, curves, seed_rows = studies.compare(probs, table, evaluations=budget, seeds=seeds,
                                                      key=jax.random.PRNGKey(0), progress=progress,
                                                      reference=reference, return_seeds=True,
                                                      log=lambda s: print(s, flush=True))
    except ValueError as e:
        raise ConfigError(str(e)) from None
    if not rows:
        raise ConfigError("no method applies to the problem(s)")
    studies.write_rows(rows, out / "comparison.csv")
    studies.write_rows(seed_rows, out / "seeds.csv")
    results.atomic_write(out / "comparison.md", studies.comparison_markdown(rows) + "\n")
    studies.plot_comparison(curves, out / "comparison.png")
    fused = sorted({r["method"] + ";" + r["fused_with"] for r in rows if r["fused_with"]})
    results.atomic_write(out / "compare.json", json.dumps(
        {"problems": problems, "budget": budget, "seeds": seeds, "overrides": overrides, "methods": list(table),
         "reference": rows[0]["reference"], "fused": fused, "wall_s": time.perf_counter() - t0,
         "provenance": results.provenance()}, indent=2, default=str))
    print(studies.comparison_markdown(rows))
    print(f"comparison written to {out.resolve()} in {time.perf_counter() - t0:.1f} s")
    return out


# --- report and render ---------------------------------------------------------------------------
def report(folder: pathlib.Path) -> str:
    """Re-draw ``learning_curve.png`` and write ``report.md`` from a finished result folder."""
    if not results.is_complete(folder):
        raise ConfigError(f"{folder} holds no finished run (no summary.json, or a damaged one)")
    results.check_writable(folder)  # a read-only folder: one line naming it, before anything is drawn
    cfg = read_config(folder)
    h = results.load_history(folder)
    curves = {"best": h["best"]}
    for f in ("mean", "best_half_mean"):
        if f"metrics.{f}" in h:
            curves[f] = h[f"metrics.{f}"]
    best = results.read_json(folder / "best.json")
    with results.atomic_path(folder / "learning_curve.png") as tmp:
        viz.save_learning_curve(curves, tmp, ylabel=best["fitness_label"], fields=tuple(curves),
                                title=f"{cfg['experiment']}: median and IQR of {cfg['seeds']} seeds")
    final = h["best"][:, -1]
    q1, med, q3 = np.percentile(final, [25, 50, 75])
    fmt = lambda v: results.format_fitness(v, best.get("fitness_unit") or "")  # noqa: E731
    lines = [f"# {cfg['experiment']} ({cfg['seeds']} seeds x {cfg['iterations']} iterations)", "",
             f"device: {cfg['provenance'].get('device')}; commit: {cfg['provenance'].get('commit')}", "",
             f"best {best['fitness_label']}: median {fmt(med)} (IQR {fmt(q1)} - {fmt(q3)}), best {fmt(final.max())} "
             f"(seed {best['seed']}); evaluations per seed: {int(h['evaluations'][0, -1])}", "",
             "| parameter | value | unit | bounds |", "|:--|--:|:--|--:|"]
    lines += [f"| {n} | {v:.4g} | {best['units'].get(n, '')} | {best['bounds'][n][0]:.4g} - {best['bounds'][n][1]:.4g} |"
              for n, v in best["params"].items()]
    lines += walk_report_lines(folder, cfg, best)
    text = "\n".join(lines) + "\n"
    results.atomic_write(folder / "report.md", text)
    return text


def walk_report_lines(folder: pathlib.Path, cfg: dict, best: dict) -> list[str]:
    """The report's walk check of the best (``best.json["walk"]``, :func:`mjxgait.sim.measures.walk_check`):
    fallen, max tilt (degrees) and min height of the window and of the re-walk at twice the
    duration, and per foot the gait measures (duty factor, swing clearance, slip while loaded) with
    the cost of transport. A folder written before walk checks existed is walked again from its
    config (a registered experiment); one that cannot be rebuilt says so."""
    from mjxgait.sim import measures

    walk = best.get("walk")
    if walk is None:
        try:
            exp = experiments.get(cfg["experiment"], **cfg["config"])
        except ConfigError as e:
            return ["", f"walk check: none in best.json, and the experiment cannot be rebuilt ({e})"]
        if exp.simulator is None:
            return ["", "walk check: none (the experiment has no simulator)"]
        x = np.asarray(best["search_vector"], np.float32)
        walk = measures.walk_check(exp.simulator, np.asarray(exp.problem.space.expand(x)))
    if "skipped" in walk:
        return ["", f"walk check: skipped ({walk['skipped']})"]
    lines = ["", "## The best walked again (alone, noise-free)", "",
             "| walk | duration | fallen | max tilt | min height | travel | cost of transport |",
             "|:--|--:|:--|--:|--:|--:|--:|"]
    for label, w in walk.items():
        g = w["gait"] if isinstance(w["gait"], dict) else {}
        travel = f"{100 * g['travel_m']:.1f} cm" if g else "-"
        cot = f"{g['cost_of_transport']:.3g}" if g else "-"
        fell = f"yes, at {w['fall_time_s']:.2f} s" if w["fallen"] else "no"
        lines.append(f"| {label} | {w['duration_s']:.3g} s | {fell}{' (unstable)' if w['unstable'] else ''} | "
                     f"{w['max_tilt_deg']:.1f} deg | {100 * w['min_height_m']:.1f} cm | {travel} | {cot} |")
    for label, w in walk.items():
        g = w["gait"]
        if not isinstance(g, dict):
            lines += ["", f"gait measures ({label}): {g}"]
            continue
        lines += ["", f"gait measures, {label} ({w['duration_s']:.3g} s): duty factor, swing clearance (peak foot "
                  "height above its loaded height, median over swing phases), slip while loaded", "",
                  "| foot | duty factor | swing clearance | slip | slip / travel |", "|:--|--:|--:|--:|--:|"]
        lines += [f"| {foot} | {g['duty_factor'][foot]:.2f} | {1000 * g['swing_clearance_m'][foot]:.1f} mm | "
                  f"{1000 * g['slip_m'][foot]:.1f} mm | {100 * g['slip_fraction'][foot]:.0f} % |"
                  for foot in g["duty_factor"]]
    return lines


def render(folder: pathlib.Path, out: pathlib.Path | None = None, experiment=None) -> pathlib.Path:
    """Render the best candidate of a result folder to a GIF (real time, with its torso trace).

    ``experiment``: the :class:`~mjxgait.experiment.Experiment` that wrote the folder, for a folder of an
    unregistered experiment written from Python (``results.write``); by default it is rebuilt from the
    folder's ``config.toml`` through the registry."""
    folder = pathlib.Path(folder)
    cfg = read_config(folder)
    best_file = folder / "best.json"
    if not best_file.exists():
        raise ConfigError(f"{folder} has no best.json (the run did not finish)")
    if experiment is None and cfg["experiment"] not in experiments.available():
        raise ConfigError(f"{folder}: experiment {cfg['experiment']!r} is not registered, so its simulator cannot be "
                          f"rebuilt from config.toml: pass it in Python (mjxgait.runs.render(folder, "
                          f"experiment=exp)), register it (mjxgait --module PKG.MOD), or run a robot of your own "
                          f"as the built-in 'own' (mjxgait run own --set robot=path/scene.xml)")
    exp = experiments.get(cfg["experiment"], **cfg["config"]) if experiment is None else experiment
    if exp.simulator is None:
        raise ConfigError(f"experiment {cfg['experiment']} has no simulator to render")
    best = results.read_json(best_file)
    if "search_vector" not in best:
        raise results.damaged(best_file, KeyError("search_vector"))
    x = np.asarray(best["search_vector"], np.float32)
    if x.shape != (exp.problem.space.dim,):
        raise ConfigError(f"{best_file}: its best has {x.size} search values, the experiment's space "
                          f"{exp.problem.space.dim}: not the experiment that wrote this folder")
    out = pathlib.Path(out or folder / "best_gait.gif")
    results.check_writable(out.parent)
    with results.atomic_path(out) as tmp:
        viz.render_gait_gif(exp.simulator, np.asarray(exp.problem.space.expand(x)), tmp)
    return out


# --- list ----------------------------------------------------------------------------------------
def list_text() -> str:
    lines = ["experiments (mjxgait run NAME --set KEY=VALUE):"]
    for n, e in experiments.entries().items():
        demo = " [mjxgait demo]" if e.demo is not None else ""
        lines += [f"  {n}: {e.description}{demo}", f"      keys: {', '.join(experiments.describe(e))}"]
    lines += ["robots (models/*.xml):", "  " + ", ".join(robots.available())]
    lines += ["optimizers (mjxgait.optim):", "  " + ", ".join(sorted(optim.OPTIMIZERS))]
    return "\n".join(lines)


def experiment_epilog() -> str:
    lines = [f"  {n}: {e.description}\n      --set keys: " + ", ".join(k.split("=")[0] for k in experiments.describe(e))
             for n, e in experiments.entries().items()]
    return "experiments:\n" + "\n".join(lines)


def resolve_problem(name: str, overrides: dict | None = None):
    """A problem by name: a benchmark with its dimension (``rastrigin10``) or an experiment's problem."""
    m = re.fullmatch(r"([a-z]+)(\d+)", name)
    if m and m.group(1) in benchmarks.BENCHMARKS:
        return benchmarks.benchmark(m.group(1), int(m.group(2)))
    return experiments.get(name, **(overrides or {})).problem


def demo(*, seeds: int = 4, out: pathlib.Path | None = None) -> dict:
    """The README's first command: the registry's demo entry (the one whose ``Entry.demo`` holds its
    overrides) into ``out`` (default ``results/demo``, replaced on every demo)."""
    demos = [e for e in experiments.entries().values() if e.demo is not None]
    if not demos:
        raise ConfigError("no registered experiment is marked as the demo (Entry.demo)")
    entry = demos[0]
    if out is None:
        out = pathlib.Path("results/demo")
        if out.exists():
            import shutil

            shutil.rmtree(out)
    return run_experiment(entry.name, seeds=seeds, overrides=dict(entry.demo), out=out)
