"""A study's arms run into standard result folders, resumable, fused where only optimizer params differ.

An :class:`Arm` is data: an experiment (a registry name or the paper's own :class:`~mjxgait.experiments.Entry`),
config overrides, replacements of the optimizer's params, seeds and a base key. :func:`run` gives every
arm **one standard result folder** (``OUT/ARM/``: what ``mjxgait run`` writes, so ``mjxgait report`` reads
it) and writes ``OUT/study.toml`` (the arms, the budget, the device) first. Arms of one experiment
config, seeds and key that differ only in their optimizer params are **one** compiled
:func:`mjxgait.run_sweep` over the stacked params (paired: seed *i* of every arm starts from the same
random numbers; :func:`mjxgait.runs.run_group`); the group is checkpointed (``OUT/.checkpoint-HASH.npz``) every ``checkpoint_every``
iterations, so a study cut at any instant — a kill, or its ``time_budget_s`` — goes on from its last
checkpoint or finished arm when it is run again, with the same numbers as one uninterrupted call.
:func:`load` reads the folders back (:class:`ArmRun`).

A :class:`Step` is the part of a study that is not an optimizer run — an exhaustive landscape, a batched
model-variant rollout, optimizers run offline on recorded tables in one compilation: a module-level
function of plain parameters and of earlier steps' arrays, whose arrays :func:`run` stores in
``OUT/STEP/arrays.npz`` (``summary.json`` last). A step is redone whole after a cut, unless it is
:attr:`Step.checkpointed`: then its one optimizer run is checkpointed (``OUT/.checkpoint-step-STEP-HASH.npz``)
like an arm's and goes on from there.
"""

from __future__ import annotations

import contextlib
import csv
import dataclasses
import hashlib
import json
import pathlib
import re
import time
import tomllib
from collections.abc import Mapping, Sequence
from typing import Any

import jax
import jax.numpy as jnp
import numpy as np

from mjxgait import cache, experiments, results
from mjxgait.checkpoint import CheckpointError, TimeBudgetReached
from mjxgait.config import ConfigError
from mjxgait.runs import FolderLock, run_group
from mjxgait.study.runs_file import device, read_runs, write_runs

__all__ = ["Arm", "ArmRun", "Step", "StepRun", "StudyRun", "fuse", "load", "read_spec", "run", "spec_toml"]

_NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9_-]{0,63}")


def _plain(v):
    """A value as TOML/JSON-able plain data (arrays as nested lists)."""
    if isinstance(v, (jax.Array, np.ndarray, np.generic)):
        return np.asarray(v).tolist()
    if isinstance(v, (list, tuple)):
        return [_plain(a) for a in v]
    if isinstance(v, Mapping):
        return {str(k): _plain(a) for k, a in v.items()}
    return v


@dataclasses.dataclass(frozen=True)
class Arm:
    """One arm of a study.

    Attributes:
      name: its folder name (letters, digits, ``_`` and ``-``; at most 64 characters).
      entry: the experiment: a registry name or an :class:`mjxgait.experiments.Entry`.
      overrides: config overrides (``experiments.get(entry, **overrides)``).
      params: optimizer params to replace, ``{field: value}`` (arrays or nested lists of the default's
        shape), e.g. a PSO's ``inertia_k`` / ``inertia_w`` knots.
      seeds: runs of this arm; key: the base PRNG seed (arms with equal seeds and key are paired).
      label: how figures and tables name it (default: ``name``).
    """

    name: str
    entry: Any
    overrides: Mapping[str, Any] = dataclasses.field(default_factory=dict)
    params: Mapping[str, Any] = dataclasses.field(default_factory=dict)
    seeds: int = 1
    key: int = 0
    label: str = ""

    def __post_init__(self):
        if not isinstance(self.name, str) or not _NAME.fullmatch(self.name):
            raise ConfigError(f"arm name {self.name!r} must be 1-64 letters, digits, _ or - (it names a folder and a TOML table)")
        for f in ("seeds", "key"):
            v = getattr(self, f)
            if isinstance(v, bool) or not isinstance(v, int) or v < (1 if f == "seeds" else 0):
                raise ConfigError(f"arm {self.name}: {f} must be an integer >= {1 if f == 'seeds' else 0}, got {v!r}")

    @property
    def entry_name(self) -> str:
        return self.entry if isinstance(self.entry, str) else self.entry.name

    def experiment(self) -> experiments.Experiment:
        ov = dict(self.overrides)
        return experiments.get(self.entry, **ov) if isinstance(self.entry, str) else experiments.build(self.entry, **ov)

    def optimizer_params(self, opt):
        """``opt.default_params`` with :attr:`params` replaced, each of the default's shape and dtype."""
        base = opt.default_params
        new = {}
        for k, v in self.params.items():
            if not hasattr(base, k):
                raise ConfigError(f"arm {self.name}: the optimizer has no param {k!r}")
            old = jnp.asarray(getattr(base, k))
            a = jnp.asarray(v, old.dtype)
            if a.shape != old.shape:
                raise ConfigError(f"arm {self.name}: param {k} has shape {a.shape}, the optimizer's {old.shape}")
            new[k] = a
        return base.replace(**new) if new else base

    def spec(self) -> dict:
        """What the arm is, as plain data (``study.toml``)."""
        return {"entry": self.entry_name, "seeds": self.seeds, "key": self.key, "label": self.label or self.name,
                "overrides": _plain(dict(self.overrides)), "params": _plain(dict(self.params))}

    def group_key(self) -> str:
        """Arms with equal keys are one compiled sweep: one experiment config, seeds and key."""
        return json.dumps([self.entry_name, _plain(dict(self.overrides)), self.seeds, self.key], sort_keys=True)


@dataclasses.dataclass(frozen=True)
class Step:
    """One step of a study that is not an optimizer run (see the module docstring).

    Attributes:
      name: its folder name (as :attr:`Arm.name`).
      fn: a module-level function ``fn(inputs, **params) -> {key: array or scalar}``; ``inputs`` is
        ``{step name: its arrays}`` of the steps named in :attr:`inputs`.
      params: plain data (numbers, strings, booleans, lists of them): what ``study.toml`` records.
      inputs: earlier steps whose arrays ``fn`` reads.
      walks: rollouts the step simulates (``mjxgait study --list``).
      label: how tables name it (default: ``name``).
      checkpointed: ``fn`` also takes ``checkpoint`` (a file path), ``checkpoint_every`` and ``deadline`` and
        hands them to its one :func:`mjxgait.run_seeds` (which raises
        :class:`~mjxgait.checkpoint.TimeBudgetReached` at the deadline): a long step cut by a kill or the
        study's time budget goes on from its last chunk, with the numbers of the same checkpointed run uncut
        (its wall time in ``summary.json`` is then the last call's). Against the unchunked call a fitness
        that sums can round differently in the last float bit (each chunk is another compiled program), and an
        optimizer that compares scores can then take another path (docs/command-line.md has a case). How a step
        runs, not what it computes: ``study.toml`` does not record it.
    """

    name: str
    fn: Any
    params: Mapping[str, Any] = dataclasses.field(default_factory=dict)
    inputs: tuple[str, ...] = ()
    walks: int = 0
    label: str = ""
    checkpointed: bool = False

    def __post_init__(self):
        if not isinstance(self.name, str) or not _NAME.fullmatch(self.name):
            raise ConfigError(f"step name {self.name!r} must be 1-64 letters, digits, _ or - (it names a folder and a TOML table)")
        if not callable(self.fn) or "<" in getattr(self.fn, "__qualname__", "<"):
            raise ConfigError(f"step {self.name}: fn must be a module-level function (study.toml records its name)")

    def spec(self) -> dict:
        """What the step is, as plain data (``study.toml``)."""
        return {"step": f"{self.fn.__module__}.{self.fn.__qualname__}", "label": self.label or self.name,
                "inputs": list(self.inputs), "params": _plain(dict(self.params))}


@dataclasses.dataclass(frozen=True)
class StepRun:
    """One step's folder read back: its arrays (in the order ``fn`` returned them) and ``summary.json``."""

    name: str
    label: str
    spec: dict
    folder: pathlib.Path
    arrays: dict
    summary: dict


def fuse(arms: Sequence[Arm]) -> list[list[Arm]]:
    """The arms grouped into compiled calls (:meth:`Arm.group_key`), in first-seen order."""
    groups: dict[str, list[Arm]] = {}
    for a in arms:
        groups.setdefault(a.group_key(), []).append(a)
    return list(groups.values())


def _units(items: Sequence) -> list:
    """The study's work in order: each :class:`Step` alone, the arms fused (:func:`fuse`) at the place
    of their group's first arm."""
    groups = {id(g[0]): g for g in fuse([a for a in items if isinstance(a, Arm)])}
    return [a if isinstance(a, Step) else groups[id(a)] for a in items if isinstance(a, Step) or id(a) in groups]


def _read_step(folder: pathlib.Path, name: str, spec: dict) -> StepRun:
    if not results.is_complete(folder):
        raise ConfigError(f"{folder} holds no finished step (no summary.json): run the study again to finish it")
    try:
        arrays, summary = read_runs(folder / "arrays.npz"), json.loads((folder / "summary.json").read_text())
    except (OSError, ValueError) as e:
        raise ConfigError(f"{folder} is damaged ({type(e).__name__}: {e})") from None
    return StepRun(name=name, label=spec.get("label", name), spec=spec, folder=folder, arrays=arrays, summary=summary)


def _run_step(step: Step, out: pathlib.Path, log, checkpoint_every: int, deadline: float | None) -> None:
    """Run ``step`` into ``out/STEP/``; a :attr:`Step.checkpointed` one through its checkpoint file (raises
    :class:`TimeBudgetReached` at ``deadline``, the file kept; removed once the folder is written)."""
    folder = out / step.name
    inputs = {n: _read_step(out / n, n, {}).arrays for n in step.inputs}
    log(f"{step.name}: step {step.spec()['step']}")
    ckpt = _checkpoint_path(out, [step], f"step-{step.name}-") if step.checkpointed else None
    kw = dict(checkpoint=ckpt, checkpoint_every=checkpoint_every, deadline=deadline) if ckpt else {}
    t0 = time.perf_counter()
    try:
        arrays = step.fn(inputs, **dict(step.params), **kw)
    except CheckpointError as e:
        raise ConfigError(str(e)) from None
    wall = time.perf_counter() - t0
    folder.mkdir(parents=True, exist_ok=True)
    write_runs(folder / "arrays.npz", arrays)
    results.atomic_write(folder / "arm.toml", spec_toml([step]))
    results.atomic_write(folder / "summary.json", json.dumps({"step": step.spec()["step"], "wall_s": wall,
                                                               "keys": len(arrays), "device": device()}, indent=2))
    log(f"  {step.name}: {len(arrays)} arrays in {wall:.1f} s -> {folder}")
    if ckpt is not None:
        ckpt.unlink(missing_ok=True)


def _checkpoint_path(out: pathlib.Path, group: Sequence[Arm | Step], prefix: str = "") -> pathlib.Path:
    digest = hashlib.sha1(json.dumps([[a.name, a.spec()] for a in group], sort_keys=True).encode()).hexdigest()
    return out / f".checkpoint-{prefix}{digest[:12]}.npz"


@dataclasses.dataclass(frozen=True)
class StudyRun:
    """What :func:`run` did: ``complete`` (every arm's folder finished), the arms run now, the arms
    already complete, the arms left when the time budget ran out, the wall time."""

    out: pathlib.Path
    complete: bool
    ran: tuple[str, ...]
    skipped: tuple[str, ...]
    left: tuple[str, ...]
    wall_s: float


def spec_toml(arms: Sequence[Arm], meta: Mapping | None = None) -> str:
    """``study.toml``'s text: a ``[study]`` table of ``meta`` (name, budget, device, ...) and an
    ``[arm.NAME]`` table per arm (:meth:`Arm.spec`); without ``meta``, the arms alone (``arm.toml``)."""
    tables = {"study": dict(meta)} if meta is not None else {}
    return results.to_toml({**tables, **{f"arm.{a.name}": a.spec() for a in arms}})


def read_spec(out) -> dict:
    """``OUT/study.toml`` as a dict (``study``: name, budget, device; ``arm``: each arm's spec)."""
    path = pathlib.Path(out) / "study.toml"
    try:
        return tomllib.loads(path.read_text())
    except FileNotFoundError:
        raise ConfigError(f"{out} holds no study (no study.toml)") from None
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as e:
        raise ConfigError(f"{path} is damaged ({e})") from None


def _check_same_arms(out: pathlib.Path, arms: Sequence[Arm]) -> None:
    stored = read_spec(out).get("arm", {})
    now = tomllib.loads(spec_toml(arms)).get("arm", {})  # through the same TOML as the stored file
    if stored != now:
        diff = sorted(set(stored) ^ set(now)) or [n for n in now if stored.get(n) != now[n]]
        raise ConfigError(f"{out} holds a study with other arms (differing: {', '.join(diff)}); choose another --out "
                          "or remove the folder")


def run(arms: Sequence[Arm], out, *, resume: bool = True, time_budget_s: float | None = None,
        checkpoint_every: int = 10, progress: bool = True, video: bool = False, meta: Mapping | None = None,
        log=print) -> StudyRun:
    """Run every arm into ``out/ARM/`` (see the module docstring).

    Args:
      arms: the arms and steps (:class:`Step`; unique names), run in order (fused arms at their first arm's place).
      out: the study folder; ``study.toml`` there names the arms. An existing study folder is gone on
        with when ``resume`` (its arms must be the same: else :class:`ConfigError`), refused otherwise.
      time_budget_s: stop at the end of the first checkpoint chunk after this many seconds (every call
        advances at least one chunk); ``StudyRun.complete`` says whether everything ran.
      checkpoint_every: iterations per checkpoint chunk.
      meta: what ``study.toml``'s ``[study]`` table records besides the device (name, budget, ...).
    """
    out = pathlib.Path(out)
    names = [a.name for a in arms]
    if len(set(names)) != len(names):
        raise ConfigError(f"arm names repeat: {', '.join(sorted({n for n in names if names.count(n) > 1}))}")
    if not arms:
        raise ConfigError("a study needs at least one arm")
    for i, a in enumerate(arms):
        earlier = {b.name for b in arms[:i] if isinstance(b, Step)}
        if isinstance(a, Step) and set(a.inputs) - earlier:
            raise ConfigError(f"step {a.name} reads {', '.join(sorted(set(a.inputs) - earlier))}, which is not an earlier step")
    if out.exists() and not out.is_dir():
        raise ConfigError(f"{out} is a file, not a study folder")
    if (out / "study.toml").exists():
        if not resume:
            raise ConfigError(f"{out} already holds a study; go on with --resume, or choose another --out")
        _check_same_arms(out, arms)
    else:
        try:
            out.mkdir(parents=True, exist_ok=True)
        except OSError as e:
            raise ConfigError(f"cannot create the study folder {out}: {e.strerror or e}") from None
        results.atomic_write(out / "study.toml", spec_toml(arms, {**dict(meta or {}), "device": device()}))
    cache.enable()
    t0 = time.perf_counter()
    deadline = None if time_budget_s is None else time.monotonic() + float(time_budget_s)
    ran, skipped, left = [], [], []
    with FolderLock(out):
        for group in _units(arms):
            if isinstance(group, Step):
                if results.is_complete(out / group.name):
                    skipped.append(group.name)
                    log(f"{group.name}: complete")
                elif deadline is not None and time.monotonic() >= deadline and (ran or left):
                    left.append(group.name)
                else:
                    try:
                        _run_step(group, out, log, checkpoint_every, deadline)
                    except TimeBudgetReached as e:
                        log(f"{group.name}: {e}")
                        left.append(group.name)
                        continue
                    ran.append(group.name)
                continue
            folders = [out / a.name for a in group]
            if all(results.is_complete(f) for f in folders):
                skipped += [a.name for a in group]
                log(f"{', '.join(a.name for a in group)}: complete")
                continue
            if deadline is not None and time.monotonic() >= deadline and (ran or left):
                left += [a.name for a in group]  # every call advances at least one chunk of one group
                continue
            exp = group[0].experiment()
            params = [a.optimizer_params(exp.optimizer) for a in group]
            log(f"{', '.join(a.name for a in group)}: {exp.name}, {group[0].seeds} seeds x {exp.iterations} "
                f"iterations" + (" (one compiled call)" if len(group) > 1 else ""))
            with contextlib.ExitStack() as stack:
                for f in folders:
                    f.mkdir(parents=True, exist_ok=True)
                    stack.enter_context(FolderLock(f))
                try:
                    run_group([exp] * len(group), params, folders, seeds=group[0].seeds, key=group[0].key,
                              checkpoint=_checkpoint_path(out, group), checkpoint_every=checkpoint_every,
                              deadline=deadline, progress=progress, video=video, log=log)
                except TimeBudgetReached as e:
                    log(f"{', '.join(a.name for a in group)}: {e}")
                    left += [a.name for a in group]
                    continue
            for f, a in zip(folders, group):
                results.atomic_write(f / "arm.toml", spec_toml([a]))
            ran += [a.name for a in group]
    wall = time.perf_counter() - t0
    return StudyRun(out=out, complete=not left, ran=tuple(ran), skipped=tuple(skipped), left=tuple(left), wall_s=wall)


@dataclasses.dataclass(frozen=True)
class ArmRun:
    """One arm's result folder as the analysis reads it (every array float64, seeds first).

    Attributes:
      name, label, spec: the arm (``study.toml``); folder: its result folder.
      history: ``{field: (seeds, iterations)}`` from ``history.npz`` (``best``, ``iteration_best``,
        ``evaluations``, ``invalid``, ``done``; the optimizer's metrics without their ``metrics.`` prefix).
      best_f: (seeds,) each seed's best fitness; best_x: (seeds, D) its search vector (``bests.csv``).
      names: the D search parameters; config: ``config.toml``; summary: ``summary.json``.
    """

    name: str
    label: str
    spec: dict
    folder: pathlib.Path
    history: dict
    best_f: np.ndarray
    best_x: np.ndarray
    names: tuple[str, ...]
    config: dict
    summary: dict

    @property
    def seeds(self) -> int:
        return int(self.best_f.shape[0])

    @property
    def valid(self) -> np.ndarray:
        """(seeds,) bool: the seed's best is a valid (finite) score; a seed whose every candidate blew up
        has none (-inf). Statistics use the valid seeds and report the others' count."""
        return np.isfinite(self.best_f)

    @property
    def iterations(self) -> int:
        return int(self.history["best"].shape[1])


def _load_arm(folder: pathlib.Path, name: str, spec: dict, search_names) -> ArmRun:
    if not results.is_complete(folder):
        raise ConfigError(f"{folder} holds no finished run (no summary.json): run the study again to finish it")
    try:
        h = {k.removeprefix("metrics."): np.asarray(v, np.float64) for k, v in results.load_history(folder).items()}
        summary = json.loads((folder / "summary.json").read_text())
        with open(folder / "bests.csv", newline="") as f:
            rows = list(csv.reader(f))
    except (OSError, ValueError) as e:
        raise ConfigError(f"{folder} is damaged ({type(e).__name__}: {e})") from None
    head = [c.split(" [")[0] for c in rows[0]]
    body = np.asarray([[float(v) for v in r] for r in rows[1:]], np.float64)
    names = tuple(search_names) if search_names is not None else tuple(head[2:])
    missing = [n for n in names if n not in head]
    if missing:
        raise ConfigError(f"{folder}/bests.csv lacks the parameters {', '.join(missing)}")
    best_x = body[:, [head.index(n) for n in names]]
    return ArmRun(name=name, label=spec.get("label", name), spec=spec, folder=folder, history=h,
                  best_f=body[:, 1], best_x=best_x, names=names, config=results.read_config(folder), summary=summary)


def load(out, *, search_names: Sequence[str] | None = None) -> dict[str, ArmRun]:
    """Every arm of the study folder ``out`` (:class:`ArmRun`; a step's :class:`StepRun`; in ``study.toml``'s order); raises
    :class:`ConfigError` naming an arm whose folder is missing, unfinished or damaged. ``search_names``
    picks the search parameters out of ``bests.csv`` (default: every parameter)."""
    out = pathlib.Path(out)
    spec = read_spec(out)
    return {name: (_read_step(out / name, name, s) if "step" in s else _load_arm(out / name, name, s, search_names))
            for name, s in spec.get("arm", {}).items()}
