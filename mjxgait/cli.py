"""The ``mjxgait`` command line (also ``python -m mjxgait.cli``).

  mjxgait demo                               the README's first command: a small real optimization
  mjxgait list                               experiments (with their --set keys), robots, optimizers
  mjxgait run NAME [--seeds N] [--set k=v]   a paper reproduction; writes a result folder
  mjxgait run --from FOLDER/config.toml      the same run again (same numbers on the same device)
  mjxgait run --resume FOLDER                finish an interrupted run from its checkpoint
  mjxgait sweep SWEEP.toml                   a grid of config values x seeds, one result folder per cell
                                             (cells differing only in optimizer params: one compiled call)
  mjxgait sweep SWEEP.toml --ray [ADDRESS]   the same, one Ray task per cell (mjxgait[cluster])
  mjxgait compare [--problems a,b] [--budget N] every optimizer on every problem at exactly equal budgets,
                                             paired Wilcoxon tests, per-seed CSV ([--method NAME]...)
  mjxgait study PAPER [--budget B] [--resume] a paper's study: its arms into result folders, resumable
  mjxgait study --list                       the studies, their budgets, walks and measured wall times
  mjxgait report FOLDER                      plots and tables again from a result folder
  mjxgait render FOLDER                      a video of the best candidate of a result folder
  mjxgait --module PKG.MOD COMMAND ...       the same with your own experiments (PKG.MOD defines ENTRIES)

This module only parses arguments; what each command does is a function of :mod:`mjxgait.runs`.
Bad names, keys, values or files, a file that cannot be written or read (a full disk, a read-only
folder: any ``OSError``) and a damaged result file print one line, ``mjxgait: error: ...`` naming
what is wrong (the file), and exit with status 2; every other exception keeps its traceback (a bug).
"""

from __future__ import annotations

import argparse
import json
import pathlib
import re
import sys
import zipfile

from mjxgait import experiments, runs
from mjxgait.checkpoint import CheckpointError
from mjxgait.config import ConfigError, short

MAX_WORD = 200
"""An error line's words longer than this are cut (:func:`error_line`)."""


def _parse_overrides(pairs: list[str]) -> dict:
    out = {}
    for pair in pairs:
        if "=" not in pair:
            raise ConfigError(f"--set takes key=value, got {short(pair)}")
        k, v = pair.split("=", 1)
        if k in out:
            raise ConfigError(f"--set {short(k, as_repr=False)} is given twice; give each key once")
        try:
            out[k] = json.loads(v)
        except ValueError:  # not JSON (a word), or an integer of more digits than Python converts
            out[k] = v
    return out


def split_names(text: str) -> list[str]:
    """A comma-separated list of names where ``\\,`` is a comma inside a name (``\\\\``: a backslash)."""
    names, cur, i = [], [], 0
    while i < len(text):
        ch = text[i]
        if ch == "\\" and i + 1 < len(text) and text[i + 1] in ",\\":
            cur.append(text[i + 1])
            i += 2
            continue
        if ch == ",":
            names.append("".join(cur).strip())
            cur = []
        else:
            cur.append(ch)
        i += 1
    names.append("".join(cur).strip())
    return [n for n in names if n]


def _parser() -> argparse.ArgumentParser:
    raw = argparse.RawDescriptionHelpFormatter
    ap = argparse.ArgumentParser(prog="mjxgait", description=__doc__, formatter_class=raw)
    ap.add_argument("--module", action="append", default=[], metavar="PKG.MOD",
                    help="import PKG.MOD and register its ENTRIES (your own experiments), repeatable")
    sub = ap.add_subparsers(dest="cmd", required=True, metavar="COMMAND")
    d = sub.add_parser("demo", help="the demo experiment (mjxgait list marks it): about a minute on a CPU")
    d.add_argument("--seeds", type=int, default=4, help="independent runs (default 4)")
    d.add_argument("--out", type=pathlib.Path, default=None, help="results folder (default results/demo)")
    sub.add_parser("list", help="experiments with their --set keys, robots and optimizers")
    r = sub.add_parser("run", help="run a paper reproduction (or re-run / resume one)", formatter_class=raw,
                       epilog=runs.experiment_epilog())
    r.add_argument("name", nargs="?", help="experiment name (see below); not with --from / --resume")
    r.add_argument("--seeds", type=int, default=None, help="independent runs in one compiled call (default 1)")
    r.add_argument("--iterations", type=int, default=None, help="optimizer iterations (the config's 'iterations')")
    r.add_argument("--backend", choices=("auto", "mjx", "warp", "native"), default=None,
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
    s = sub.add_parser("sweep", help="a grid of config values x seeds from a TOML file (see docs/command-line.md)")
    s.add_argument("file", type=pathlib.Path, help="the sweep file")
    s.add_argument("--video", action="store_true", help="render each cell's best candidate")
    s.add_argument("--quiet", action="store_true", help="no progress bars")
    s.add_argument("--force", action="store_true", help=f"run a grid of more than {runs.MAX_CELLS} cells")
    s.add_argument("--no-fuse", action="store_true", help="one compiled run per cell (default: cells that differ "
                   "only in optimizer params are one compiled run_sweep)")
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
    c.add_argument("--methods", default=None, help="comma-separated subset of the methods (default all); a comma "
                   "inside a name is written \\, (e.g. 'PSO (gbest\\, w=0.7\\, c=1.5)')")
    c.add_argument("--method", action="append", default=[], metavar="NAME",
                   help="one method by its exact name, repeatable (with --methods: both sets)")
    c.add_argument("--reference", default=None, metavar="NAME",
                   help="the method every other is tested against (paired Wilcoxon; default CMA-ES (evosax))")
    c.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="config override for experiments")
    c.add_argument("--out", type=pathlib.Path, default=None, help="folder (default results/compare-TIMESTAMP)")
    c.add_argument("--quiet", action="store_true", help="no progress bars")
    st = sub.add_parser("study", help="a paper's study: its arms into one result folder each, resumable")
    st.add_argument("paper", nargs="?", help="the paper (mjxgait study --list)")
    st.add_argument("--list", action="store_true", help="the studies, their budgets, walks and wall times")
    st.add_argument("--budget", default=None, help="a budget preset of the study (default: its default)")
    st.add_argument("--out", type=pathlib.Path, default=None, help="study folder (default results/PAPER-BUDGET)")
    st.add_argument("--resume", action="store_true", help="go on with the study already in --out")
    st.add_argument("--time-budget", type=float, default=None, metavar="S",
                    help="stop after S seconds at the next checkpoint (exit status 3; --resume goes on)")
    st.add_argument("--backend", choices=("auto", "mjx", "warp", "native"), default=None,
                    help="physics backend of every arm (default: each arm's config)")
    st.add_argument("--checkpoint-every", type=int, default=10, metavar="K",
                    help="checkpoint every K iterations (default 10)")
    st.add_argument("--quiet", action="store_true", help="no progress bars")
    rp = sub.add_parser("report", help="plots and tables again from a result folder")
    rp.add_argument("folder", type=pathlib.Path)
    rn = sub.add_parser("render", help="a GIF of the best candidate of a result folder")
    rn.add_argument("folder", type=pathlib.Path)
    rn.add_argument("--out", type=pathlib.Path, default=None, help="GIF path (default FOLDER/best_gait.gif)")
    return ap


def _run_command(args) -> None:
    if args.resume is not None:
        given = [flag for flag, v in (("NAME", args.name), ("--from", args.from_), ("--seeds", args.seeds),
                                      ("--iterations", args.iterations), ("--backend", args.backend),
                                      ("--set", args.set), ("--key", args.key)) if v is not None and v != []]
        if given:
            raise ConfigError(f"--resume takes only the folder (its config.toml says what to run); "
                              f"drop {', '.join(given)}")
        runs.resume(args.resume, video=not args.no_video, progress=not args.quiet)
        return
    overrides, seeds, key = {}, 1, 0
    if args.from_ is not None:
        if args.name:
            raise ConfigError("give an experiment name or --from, not both")
        cfg = runs.read_config(args.from_)
        name, overrides, seeds, key = cfg["experiment"], dict(cfg["config"]), cfg["seeds"], cfg["key"]
    elif args.name:
        name = args.name
    else:
        raise ConfigError("name an experiment (mjxgait list), or give --from or --resume")
    given = _parse_overrides(args.set)
    overrides.update(given)
    for flag, field in ((args.iterations, "iterations"), (args.backend, "backend")):
        if flag is not None:
            if field in given:
                raise ConfigError(f"--set {field}=... and --{field} both given; give one")
            overrides[field] = flag
    seeds = seeds if args.seeds is None else args.seeds
    key = key if args.key is None else args.key
    if seeds < 1:
        raise ConfigError(f"--seeds must be >= 1, got {seeds}")
    if args.checkpoint_every < 0:
        raise ConfigError(f"--checkpoint-every must be >= 0, got {args.checkpoint_every}")
    runs.run_experiment(name, seeds=seeds, overrides=overrides, out=args.out, key=key,
                   checkpoint_every=args.checkpoint_every or None, video=not args.no_video,
                   progress=not args.quiet)


def _sweep_command(args) -> None:
    if args.ray is None:
        if (args.gpus_per_cell, args.cpus_per_cell) != (0, 1):
            raise ConfigError("--gpus-per-cell and --cpus-per-cell go with --ray")
        runs.sweep(args.file, video=args.video, progress=not args.quiet, force=args.force, fuse=not args.no_fuse)
        return
    if args.gpus_per_cell < 0 or args.cpus_per_cell < 0:
        raise ConfigError(f"--gpus-per-cell and --cpus-per-cell must be >= 0, got {args.gpus_per_cell} and "
                          f"{args.cpus_per_cell}")
    from mjxgait import cluster

    plan = runs.plan_sweep(args.file, force=args.force)  # a bad file is refused before Ray is imported or started
    try:
        cluster.require_ray()
    except ImportError as e:
        raise ConfigError(str(e)) from None
    cluster.ray_sweep(plan, address=args.ray or None, num_gpus_per_cell=args.gpus_per_cell,
                      num_cpus_per_cell=args.cpus_per_cell, video=args.video)


def error_line(error: BaseException) -> str:
    """The one line ``mjxgait: error: ...`` for an error: an ``OSError`` as ``PATH: reason`` (the
    file it concerns, its ``strerror``), anything else as its message; line breaks joined with
    `` | `` and words over :data:`MAX_WORD` characters cut, so one line stays readable."""
    if isinstance(error, OSError) and error.filename is not None:
        text = f"{error.filename}: {error.strerror or error}"
        if error.filename2 is not None:
            text += f" ({error.filename2})"
    elif isinstance(error, OSError):
        text = error.strerror or str(error) or type(error).__name__
    elif isinstance(error, (json.JSONDecodeError, zipfile.BadZipFile, UnicodeDecodeError)):
        text = f"a damaged file ({type(error).__name__}: {error})"
    else:
        text = str(error)
    text = re.sub(r"\s*\n\s*", " | ", text.strip())
    text = re.sub(r"\S{%d,}" % (MAX_WORD + 1), lambda m: short(m.group(0), MAX_WORD, as_repr=False), text)
    return f"mjxgait: error: {text}"


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    try:
        for module in args.module:
            experiments.register_module(module)
        if args.cmd == "demo":
            if args.seeds < 1:
                raise ConfigError(f"--seeds must be >= 1, got {args.seeds}")
            runs.demo(seeds=args.seeds, out=args.out)
        elif args.cmd == "list":
            print(runs.list_text())
        elif args.cmd == "run":
            _run_command(args)
        elif args.cmd == "sweep":
            _sweep_command(args)
        elif args.cmd == "compare":
            if args.budget < 1 or args.seeds < 1:
                raise ConfigError(f"--budget and --seeds must be >= 1, got {args.budget} and {args.seeds}")
            methods = (split_names(args.methods) if args.methods else []) + list(args.method)
            runs.compare([p for p in args.problems.split(",") if p], budget=args.budget, seeds=args.seeds, out=args.out,
                         overrides=_parse_overrides(args.set), methods=methods or None, progress=not args.quiet,
                         reference=args.reference)
        elif args.cmd == "study":
            from mjxgait.study import paper

            if args.list:
                if args.paper:
                    raise ConfigError("--list takes no paper")
                print(paper.list_text())
            elif not args.paper:
                raise ConfigError("name a paper (mjxgait study --list)")
            elif not paper.command(args.paper, budget=args.budget, out=args.out, resume=args.resume,
                                   time_budget_s=args.time_budget, backend=args.backend,
                                   checkpoint_every=args.checkpoint_every, progress=not args.quiet).complete:
                return 3
        elif args.cmd == "report":
            print(runs.report(args.folder))
        elif args.cmd == "render":
            print(f"video written to {runs.render(args.folder, args.out)}")
    # a bad name, key, value or file, a file that cannot be written or read, a damaged file: one
    # line naming it, exit 2 (a file is written whole or not at all, so the run resumes once the
    # cause is gone); bugs keep their traceback
    except (ConfigError, CheckpointError, OSError, json.JSONDecodeError, zipfile.BadZipFile,
            UnicodeDecodeError) as e:
        print(error_line(e), file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("mjxgait: interrupted; the last checkpoint is kept (mjxgait run --resume FOLDER)", file=sys.stderr)
        return 130
    return 0


if __name__ == "__main__":
    sys.exit(main())
