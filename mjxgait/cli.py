"""The ``mjxgait`` command line (also ``python -m mjxgait.cli``).

  mjxgait demo                               the README's first command: a small rong2009 run
  mjxgait list                               experiments (with their --set keys), robots, optimizers
  mjxgait run NAME [--seeds N] [--set k=v]   a paper reproduction; writes a result folder
  mjxgait run --from FOLDER/config.toml      the same run again (same numbers on the same device)
  mjxgait run --resume FOLDER                finish an interrupted run from its checkpoint
  mjxgait sweep SWEEP.toml                   a grid of config values x seeds, one result folder per cell
  mjxgait sweep SWEEP.toml --ray [ADDRESS]   the same, one Ray task per cell (mjxgait[cluster])
  mjxgait compare [--problems a,b] [--budget N] every optimizer on every problem at equal budgets
  mjxgait report FOLDER                      plots and tables again from a result folder
  mjxgait render FOLDER                      a video of the best candidate of a result folder

Every run writes a result folder (:mod:`mjxgait.results`): ``config.toml`` first, a checkpoint
while it runs, ``summary.json`` last. Bad names, keys, values or files print one line naming what
is wrong and exit with status 2.
"""

from __future__ import annotations

import argparse
import dataclasses
import datetime as _dt
import itertools
import json
import pathlib
import sys
import time
import tomllib

from mjxgait.papers.common import ConfigError


def _parse_overrides(pairs: list[str]) -> dict:
    out = {}
    for pair in pairs:
        if "=" not in pair:
            raise ConfigError(f"--set takes key=value, got {pair!r}")
        k, v = pair.split("=", 1)
        try:
            out[k] = json.loads(v)
        except json.JSONDecodeError:
            out[k] = v
    return out


def _fresh_folder(name: str) -> pathlib.Path:
    """results/NAME-YYYYmmdd-HHMMSS[-k]: never an existing folder (two runs in one second)."""
    stamp = _dt.datetime.now().strftime("%Y%m%d-%H%M%S")
    base = pathlib.Path("results") / f"{name}-{stamp}"
    folder, k = base, 1
    while True:
        try:
            folder.mkdir(parents=True, exist_ok=False)
            return folder
        except FileExistsError:
            k += 1
            folder = base.with_name(f"{base.name}-{k}")


def _out_folder(out: pathlib.Path | None, name: str, resume: bool) -> pathlib.Path:
    from mjxgait import results

    if out is None:
        return _fresh_folder(name)
    if out.exists() and not out.is_dir():
        raise ConfigError(f"--out {out} is a file, not a folder")
    if results.is_complete(out):
        raise ConfigError(f"{out} already holds a finished run; choose another --out")
    if (out / "config.toml").exists() and not resume:
        raise ConfigError(f"{out} holds an unfinished run; finish it with `mjxgait run --resume {out}`")
    out.mkdir(parents=True, exist_ok=True)
    return out


def run_experiment(name: str, *, seeds: int, overrides: dict, out: pathlib.Path | None, key: int = 0,
                   checkpoint_every: int | None = 10, resume: bool = False, progress: bool = True,
                   video: bool = True) -> dict:
    """Run experiment ``name`` into a result folder (checkpointed every ``checkpoint_every``
    iterations; ``resume=True`` continues the folder's checkpoint). Returns the summary dict."""
    import jax

    from mjxgait import cache, experiments, results

    folder = cache.enable()
    exp = experiments.get(name, **overrides)
    out = _out_folder(out, name, resume)
    if not resume:
        results.write_config(out, exp, seeds=seeds, key=key, checkpoint_every=checkpoint_every)
    backend = getattr(exp.simulator, "resolved_backend", "-")
    print(f"{name}: {seeds} seed(s) x {exp.iterations} iterations on {jax.devices()[0].device_kind} "
          f"(backend {backend}; compile cache {folder}) -> {out}", flush=True)
    t0 = time.perf_counter()
    result = exp.run(seeds=seeds, key=jax.random.PRNGKey(key), progress=progress,
                     checkpoint=None if checkpoint_every is None else out / "checkpoint.npz",
                     checkpoint_every=checkpoint_every)
    wall = time.perf_counter() - t0
    summary = results.write(exp, result, out, wall_s=wall, seeds=seeds, key=key, video=video)
    print(f"best {exp.fitness_label} {summary['best_fitness']:.2f} (median over seeds "
          f"{summary['median_best_fitness']:.2f}, best of the random initial population "
          f"{summary['initial_median_fitness']:.2f}) in {wall:.1f} s")
    print(f"results written to {out.resolve()}")
    return summary


def _read_config(path) -> dict:
    from mjxgait import results

    try:
        return results.read_config(path)
    except (FileNotFoundError, ValueError) as e:
        raise ConfigError(str(e)) from None


def resume(folder: pathlib.Path, **kw) -> dict | None:
    """Finish the interrupted run in ``folder`` (nothing to do if it is complete)."""
    from mjxgait import results

    if results.is_complete(folder):
        print(f"{folder} is complete; nothing to resume")
        return None
    cfg = _read_config(folder)
    return run_experiment(cfg["experiment"], seeds=cfg["seeds"], overrides=cfg["config"], out=folder,
                          key=cfg["key"], checkpoint_every=cfg.get("checkpoint_every"), resume=True, **kw)


# --- sweeps ------------------------------------------------------------------------------------
def _cells(grid: dict) -> list[dict]:
    for k, v in grid.items():
        if not isinstance(v, list) or not v:
            raise ConfigError(f"sweep [grid] {k} must be a non-empty list of values, got {v!r}")
    keys = list(grid)
    return [dict(zip(keys, values)) for values in itertools.product(*(grid[k] for k in keys))]


def _cell_name(cell: dict) -> str:
    return ",".join(f"{k}={v}" for k, v in cell.items()) or "base"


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
        return self.root / _cell_name(cell)


def plan_sweep(path: pathlib.Path) -> SweepPlan:
    """Read and check a sweep file (see the README): unknown keys, a missing experiment, an empty
    grid axis and every cell's config are refused (:class:`ConfigError`) before anything runs."""
    from mjxgait import experiments

    try:
        spec = tomllib.loads(pathlib.Path(path).read_text())
    except FileNotFoundError:
        raise ConfigError(f"no sweep file {path}") from None
    except tomllib.TOMLDecodeError as e:
        raise ConfigError(f"{path}: not valid TOML ({e})") from None
    unknown = set(spec) - {"experiment", "seeds", "key", "out", "checkpoint_every", "set", "grid"}
    if unknown:
        raise ConfigError(f"{path}: unknown sweep key(s) {', '.join(sorted(unknown))}")
    if "experiment" not in spec:
        raise ConfigError(f"{path}: missing 'experiment'")
    plan = SweepPlan(experiment=spec["experiment"], base=dict(spec.get("set", {})),
                     cells=tuple(_cells(dict(spec.get("grid", {})))), seeds=int(spec.get("seeds", 1)),
                     key=int(spec.get("key", 0)), checkpoint_every=spec.get("checkpoint_every", 10),
                     root=pathlib.Path(spec.get("out", f"results/sweep-{pathlib.Path(path).stem}")))
    for cell in plan.cells:  # every cell's config is checked before anything runs
        experiments.get(plan.experiment, **plan.overrides(cell))
    return plan


def run_cell(plan: SweepPlan, cell: dict, *, video: bool = False, progress: bool = True) -> dict | None:
    """Run one cell of a sweep into its folder: skipped if complete (returns None), resumed if
    started, else run from the start. Returns the summary dict of the run."""
    from mjxgait import results

    folder = plan.folder(cell)
    if results.is_complete(folder):
        print("  complete: skipped")
        return None
    started = (folder / "config.toml").exists()
    return run_experiment(plan.experiment, seeds=plan.seeds, overrides=plan.overrides(cell), out=folder,
                          key=plan.key, checkpoint_every=plan.checkpoint_every, resume=started, video=video,
                          progress=progress)


def write_sweep_table(root: pathlib.Path) -> pathlib.Path:
    """``sweep.csv`` of a sweep folder: one row per finished cell (:func:`mjxgait.studies.write_table`)."""
    from mjxgait import studies

    table = studies.load(sorted(root.glob("*/summary.json")), as_frame=False)
    studies.write_table(table, root / "sweep.csv")
    print(f"sweep table written to {(root / 'sweep.csv').resolve()}")
    return root / "sweep.csv"


def sweep(path: pathlib.Path, *, video: bool = False, progress: bool = True) -> pathlib.Path:
    """Run every cell of a sweep file (see the README) one after another in this process; a
    finished cell is skipped, an interrupted one resumed. Returns the sweep folder (one result
    folder per cell, and ``sweep.csv``). :func:`mjxgait.cluster.ray_sweep` runs the cells as Ray tasks."""
    plan = plan_sweep(path)
    plan.root.mkdir(parents=True, exist_ok=True)
    for i, cell in enumerate(plan.cells):
        print(f"[{i + 1}/{len(plan.cells)}] {plan.folder(cell).name}", flush=True)
        run_cell(plan, cell, video=video, progress=progress)
    write_sweep_table(plan.root)
    return plan.root


# --- compare -------------------------------------------------------------------------------------
def compare(problems: list[str], *, budget: int, seeds: int, out: pathlib.Path | None, overrides: dict,
            methods: list[str] | None = None, progress: bool = True) -> pathlib.Path:
    """Every method of :func:`mjxgait.studies.default_methods` on every named problem at an equal
    evaluation budget; writes comparison.csv / .md / .png and compare.json into ``out``."""
    import jax

    from mjxgait import results, studies

    try:
        probs = {name: studies.resolve_problem(name, overrides) for name in problems}
    except ValueError as e:
        raise ConfigError(str(e)) from None
    table = studies.default_methods(budget)
    if methods:
        unknown = [m for m in methods if m not in table]
        if unknown:
            raise ConfigError(f"unknown method(s) {unknown}; choose from {sorted(table)}")
        table = {m: table[m] for m in methods}
    out = out or _fresh_folder("compare")
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    rows, curves = studies.compare(probs, table, evaluations=budget, seeds=seeds, key=jax.random.PRNGKey(0),
                                   progress=progress)
    studies.write_rows(rows, out / "comparison.csv")
    results._atomic_write(out / "comparison.md", studies.comparison_markdown(rows) + "\n")
    studies.plot_comparison(curves, out / "comparison.png")
    results._atomic_write(out / "compare.json", json.dumps(
        {"problems": problems, "budget": budget, "seeds": seeds, "overrides": overrides, "methods": list(table),
         "wall_s": time.perf_counter() - t0, "provenance": results.provenance()}, indent=2, default=str))
    print(studies.comparison_markdown(rows))
    print(f"comparison written to {out.resolve()}")
    return out


# --- report and render ---------------------------------------------------------------------------
def report(folder: pathlib.Path) -> str:
    """Re-draw ``learning_curve.png`` and write ``report.md`` from a finished result folder."""
    import numpy as np

    from mjxgait import results, viz

    if not results.is_complete(folder):
        raise ConfigError(f"{folder} holds no finished run (no summary.json)")
    cfg = _read_config(folder)
    h = results.load_history(folder)
    curves = {"best": h["best"]}
    for f in ("mean", "best_half_mean"):
        if f"metrics.{f}" in h:
            curves[f] = h[f"metrics.{f}"]
    best = json.loads((folder / "best.json").read_text())
    viz.save_learning_curve(curves, folder / "learning_curve.png", ylabel=best["fitness_label"],
                            fields=tuple(curves), title=f"{cfg['experiment']}: median and IQR of {cfg['seeds']} seeds")
    final = h["best"][:, -1]
    q1, med, q3 = np.percentile(final, [25, 50, 75])
    lines = [f"# {cfg['experiment']} ({cfg['seeds']} seeds x {cfg['iterations']} iterations)", "",
             f"device: {cfg['provenance'].get('device')}; commit: {cfg['provenance'].get('commit')}", "",
             f"best {best['fitness_label']}: median {med:.3f} (IQR {q1:.3f} - {q3:.3f}), best {final.max():.3f} "
             f"(seed {best['seed']}); evaluations per seed: {int(h['evaluations'][0, -1])}", "",
             "| parameter | value | unit | bounds |", "|:--|--:|:--|--:|"]
    lines += [f"| {n} | {v:.4g} | {best['units'].get(n, '')} | {best['bounds'][n][0]:.4g} - {best['bounds'][n][1]:.4g} |"
              for n, v in best["params"].items()]
    text = "\n".join(lines) + "\n"
    results._atomic_write(folder / "report.md", text)
    return text


def render(folder: pathlib.Path, out: pathlib.Path | None = None) -> pathlib.Path:
    """Render the best candidate of a result folder to a GIF (real time, with its torso trace)."""
    import numpy as np

    from mjxgait import experiments, viz

    cfg = _read_config(folder)
    best_file = folder / "best.json"
    if not best_file.exists():
        raise ConfigError(f"{folder} has no best.json (the run did not finish)")
    exp = experiments.get(cfg["experiment"], **cfg["config"])
    if exp.simulator is None:
        raise ConfigError(f"experiment {cfg['experiment']} has no simulator to render")
    x = np.asarray(json.loads(best_file.read_text())["search_vector"], np.float32)
    out = out or folder / "best_gait.gif"
    viz.render_gait_gif(exp.simulator, np.asarray(exp.problem.space.expand(x)), out)
    return out


# --- list ----------------------------------------------------------------------------------------
def list_text() -> str:
    from mjxgait import experiments, optim, robots

    lines = ["experiments (mjxgait run NAME --set KEY=VALUE):"]
    for n, e in sorted(experiments.REGISTRY.items()):
        keys = ", ".join(f"{f.name}={f.default!r}" for f in dataclasses.fields(e.config))
        lines += [f"  {n}: {e.description}", f"      keys: {keys}"]
    lines += ["robots (models/*.xml):", "  " + ", ".join(robots.available())]
    lines += ["optimizers (mjxgait.optim):", "  " + ", ".join(sorted(optim.OPTIMIZERS))]
    return "\n".join(lines)


def _experiment_epilog() -> str:
    from mjxgait import experiments

    lines = [f"  {n}: {e.description}\n      --set keys: " + ", ".join(f.name for f in dataclasses.fields(e.config))
             for n, e in sorted(experiments.REGISTRY.items())]
    return "experiments:\n" + "\n".join(lines)


def _parser() -> argparse.ArgumentParser:
    raw = argparse.RawDescriptionHelpFormatter
    ap = argparse.ArgumentParser(prog="mjxgait", description=__doc__, formatter_class=raw)
    sub = ap.add_subparsers(dest="cmd", required=True, metavar="COMMAND")
    d = sub.add_parser("demo", help="optimise the rong2009 Aibo trot (eq. 8 APSO): about a minute on a CPU")
    d.add_argument("--seeds", type=int, default=4, help="independent runs (default 4)")
    d.add_argument("--out", type=pathlib.Path, default=None, help="results folder (default results/demo)")
    sub.add_parser("list", help="experiments with their --set keys, robots and optimizers")
    r = sub.add_parser("run", help="run a paper reproduction (or re-run / resume one)", formatter_class=raw,
                       epilog=_experiment_epilog())
    r.add_argument("name", nargs="?", help="experiment name (see below); not with --from / --resume")
    r.add_argument("--seeds", type=int, default=None, help="independent runs in one compiled call (default 1)")
    r.add_argument("--iterations", type=int, default=None, help="optimizer iterations (the config's 'iterations')")
    r.add_argument("--backend", choices=("auto", "mjx", "native"), default=None,
                   help="physics backend (the config's 'backend'): auto = native MuJoCo on a CPU, MJX on a GPU")
    r.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="config override, repeatable")
    r.add_argument("--out", type=pathlib.Path, help="results folder (default results/NAME-TIMESTAMP)")
    r.add_argument("--key", type=int, default=None, help="base PRNG seed (default 0)")
    r.add_argument("--checkpoint-every", type=int, default=10, metavar="K",
                   help="save a checkpoint every K iterations (default 10; 0: never)")
    r.add_argument("--from", dest="from_", type=pathlib.Path, metavar="CONFIG_TOML",
                   help="re-run the run a config.toml describes (options given here override it)")
    r.add_argument("--resume", type=pathlib.Path, metavar="FOLDER", help="finish the interrupted run in FOLDER")
    r.add_argument("--no-video", action="store_true", help="skip the GIF of the best candidate")
    r.add_argument("--quiet", action="store_true", help="no progress bar")
    s = sub.add_parser("sweep", help="a grid of config values x seeds from a TOML file (see the README)")
    s.add_argument("file", type=pathlib.Path, help="the sweep file")
    s.add_argument("--video", action="store_true", help="render each cell's best candidate")
    s.add_argument("--quiet", action="store_true", help="no progress bars")
    s.add_argument("--ray", nargs="?", const="", default=None, metavar="ADDRESS",
                   help="run the cells as Ray tasks, one per cell (pip install 'mjxgait[cluster]'): on the "
                        "cluster at ADDRESS ('auto': the one this node belongs to; alone: $RAY_ADDRESS, else a "
                        "local Ray instance). The sweep's 'out' must be a folder every worker sees")
    s.add_argument("--gpus-per-cell", type=float, default=0, metavar="N", help="with --ray: GPUs a cell's task "
                   "reserves (default 0)")
    s.add_argument("--cpus-per-cell", type=float, default=1, metavar="N", help="with --ray: CPUs a cell's task "
                   "reserves (default 1)")
    c = sub.add_parser("compare", help="every optimizer on every problem at an equal evaluation budget")
    c.add_argument("--problems", default="sphere10,rastrigin10,rosenbrock10,ackley10",
                   help="comma-separated: benchmarks with their dimension (rastrigin10) or experiment names")
    c.add_argument("--budget", type=int, default=2000, help="counted evaluations per run (default 2000)")
    c.add_argument("--seeds", type=int, default=100, help="paired seeds per method and problem (default 100)")
    c.add_argument("--methods", default=None, help="comma-separated subset of the methods (default all)")
    c.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="config override for experiments")
    c.add_argument("--out", type=pathlib.Path, default=None, help="folder (default results/compare-TIMESTAMP)")
    c.add_argument("--quiet", action="store_true", help="no progress bars")
    rp = sub.add_parser("report", help="plots and tables again from a result folder")
    rp.add_argument("folder", type=pathlib.Path)
    rn = sub.add_parser("render", help="a GIF of the best candidate of a result folder")
    rn.add_argument("folder", type=pathlib.Path)
    rn.add_argument("--out", type=pathlib.Path, default=None, help="GIF path (default FOLDER/best_gait.gif)")
    return ap


def _run_command(args) -> None:
    if args.resume is not None:
        if args.name or args.from_:
            raise ConfigError("--resume takes only the folder (its config.toml says what to run)")
        resume(args.resume, video=not args.no_video, progress=not args.quiet)
        return
    overrides, seeds, key = {}, 1, 0
    if args.from_ is not None:
        if args.name:
            raise ConfigError("give an experiment name or --from, not both")
        cfg = _read_config(args.from_)
        name, overrides, seeds, key = cfg["experiment"], dict(cfg["config"]), cfg["seeds"], cfg["key"]
    elif args.name:
        name = args.name
    else:
        raise ConfigError("name an experiment (mjxgait list), or give --from or --resume")
    overrides.update(_parse_overrides(args.set))
    for flag, field in ((args.iterations, "iterations"), (args.backend, "backend")):
        if flag is not None:
            overrides[field] = flag
    seeds = seeds if args.seeds is None else args.seeds
    key = key if args.key is None else args.key
    if seeds < 1:
        raise ConfigError(f"--seeds must be >= 1, got {seeds}")
    if args.checkpoint_every < 0:
        raise ConfigError(f"--checkpoint-every must be >= 0, got {args.checkpoint_every}")
    run_experiment(name, seeds=seeds, overrides=overrides, out=args.out, key=key,
                   checkpoint_every=args.checkpoint_every or None, video=not args.no_video,
                   progress=not args.quiet)


def _sweep_command(args) -> None:
    if args.ray is None:
        if (args.gpus_per_cell, args.cpus_per_cell) != (0, 1):
            raise ConfigError("--gpus-per-cell and --cpus-per-cell go with --ray")
        sweep(args.file, video=args.video, progress=not args.quiet)
        return
    if args.gpus_per_cell < 0 or args.cpus_per_cell < 0:
        raise ConfigError(f"--gpus-per-cell and --cpus-per-cell must be >= 0, got {args.gpus_per_cell} and "
                          f"{args.cpus_per_cell}")
    from mjxgait import cluster

    plan = plan_sweep(args.file)  # a bad file is refused before Ray is imported or started
    try:
        cluster.require_ray()
    except ImportError as e:
        raise ConfigError(str(e)) from None
    cluster.ray_sweep(plan, address=args.ray or None, num_gpus_per_cell=args.gpus_per_cell,
                      num_cpus_per_cell=args.cpus_per_cell, video=args.video)


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    try:
        if args.cmd == "demo":
            if args.seeds < 1:
                raise ConfigError(f"--seeds must be >= 1, got {args.seeds}")
            out = args.out or pathlib.Path("results/demo")
            if out.exists() and args.out is None:  # the demo's own folder is replaced on every demo
                import shutil

                shutil.rmtree(out)
            summary = run_experiment("rong2009", seeds=args.seeds, overrides={"schedule": "eq8"}, out=out)
            print(f"best forward speed {summary['best_fitness']:.1f} cm/s")
        elif args.cmd == "list":
            print(list_text())
        elif args.cmd == "run":
            _run_command(args)
        elif args.cmd == "sweep":
            _sweep_command(args)
        elif args.cmd == "compare":
            if args.budget < 1 or args.seeds < 1:
                raise ConfigError(f"--budget and --seeds must be >= 1, got {args.budget} and {args.seeds}")
            compare([p for p in args.problems.split(",") if p], budget=args.budget, seeds=args.seeds, out=args.out,
                    overrides=_parse_overrides(args.set),
                    methods=[m for m in args.methods.split(",") if m] if args.methods else None,
                    progress=not args.quiet)
        elif args.cmd == "report":
            print(report(args.folder))
        elif args.cmd == "render":
            print(f"video written to {render(args.folder, args.out)}")
    except ConfigError as e:  # a bad name, key, value or file: one line, exit 2 (bugs keep their traceback)
        print(f"mjxgait: error: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("mjxgait: interrupted; the last checkpoint is kept (mjxgait run --resume FOLDER)", file=sys.stderr)
        return 130
    return 0


if __name__ == "__main__":
    sys.exit(main())
