"""A paper's study as one record, and the studies that exist (``mjxgait study --list``).

A paper's ``study.py`` declares ``STUDY = Study(...)``: its budgets (presets, :mod:`.budget`), a function
from a budget to its arms (:mod:`.arms`), its claims (:mod:`.claims`), the measured wall times of its
budgets and, where the study walks its arms' bests again (re-runs under noise, perturbations), the stage
that does so once every arm is complete (``after``). The layer runs, stores and lists it; the paper keeps
only its analysis and figures.
"""

from __future__ import annotations

import dataclasses
import importlib
import pkgutil
from collections.abc import Callable, Mapping

from mjxgait.config import ConfigError
from mjxgait.study import arms as arms_
from mjxgait.study.budget import lookup

__all__ = ["Study", "get", "studies"]


@dataclasses.dataclass(frozen=True)
class Study:
    """One paper's study.

    Attributes:
      name: the paper (``mjxgait study NAME``).
      budgets: ``{preset: budget}`` (:func:`mjxgait.study.budget.presets`); default: the preset used when
        none is named.
      arms: ``budget -> [Arm or Step]`` (:mod:`.arms`).
      claims: the paper's claims, fixed before the runs that decide them.
      timings: ``{preset: text}``, the measured wall time of a budget with its device (``"168 s on one
        NVIDIA H100"``); a budget without one is listed as not measured.
      description: one line for ``--list``.
      after: ``(budget, out, log) -> None``, run by :meth:`run` once every arm of ``out`` is complete:
        a stage over the finished arms (re-walks of their bests) that writes its own files into ``out``
        and skips what it finished before (so a resumed study goes on with it); None: none.
    """

    name: str
    budgets: Mapping
    arms: Callable
    claims: tuple = ()
    default: str = "paper"
    timings: Mapping[str, str] = dataclasses.field(default_factory=dict)
    description: str = ""
    after: Callable | None = None

    def budget(self, name: str | None = None):
        return lookup(self.budgets, name, default=self.default, study=self.name)

    def arms_of(self, budget, *, backend: str | None = None) -> list:
        """The arms of ``budget`` (a preset name or a budget), every arm on ``backend`` if given."""
        b = self.budget(budget) if budget is None or isinstance(budget, str) else budget
        out = list(self.arms(b))
        return out if backend is None else [_on_backend(a, backend) for a in out]

    def walks(self, budget) -> int:
        """Rollouts the budget simulates: per arm seeds x iterations x population x trials; a step's own count."""
        total = 0
        for a in self.arms_of(budget):
            if isinstance(a, arms_.Step):
                total += a.walks
                continue
            e = a.experiment()
            total += a.seeds * e.iterations * e.optimizer.population_size * int(getattr(e.config, "trials", 1))
        return total

    def run(self, budget: str | None, out, *, backend: str | None = None, resume: bool = True,
            time_budget_s: float | None = None, checkpoint_every: int = 10, progress: bool = True,
            log=print) -> arms_.StudyRun:
        """Run the budget's arms into ``out`` (:func:`mjxgait.study.arms.run`)."""
        name = budget or self.default
        r = arms_.run(self.arms_of(name, backend=backend), out, resume=resume, time_budget_s=time_budget_s,
                      checkpoint_every=checkpoint_every, progress=progress, meta={"name": self.name, "budget": name},
                      log=log)
        if r.complete and self.after is not None:
            self.after(self.budget(name), out, log=log)
        return r


def _on_backend(item, backend: str):
    """An arm on ``backend``; a step too where it has a ``backend`` parameter (else as it is)."""
    if isinstance(item, arms_.Step):
        return dataclasses.replace(item, params={**item.params, "backend": backend}) if "backend" in item.params else item
    return dataclasses.replace(item, overrides={**item.overrides, "backend": backend})


def studies() -> dict[str, Study]:
    """Every paper package's ``STUDY`` (``mjxgait.papers.*.study``), by name; a paper whose study has not
    moved onto this layer is absent."""
    import mjxgait.papers as papers

    out = {}
    for info in sorted(pkgutil.iter_modules(papers.__path__), key=lambda i: i.name):
        if not info.ispkg:
            continue
        try:
            module = importlib.import_module(f"{papers.__name__}.{info.name}.study")
        except ModuleNotFoundError as e:
            if e.name == f"{papers.__name__}.{info.name}.study":
                continue
            raise
        s = getattr(module, "STUDY", None)
        if isinstance(s, Study):
            out[s.name] = s
    return out


def get(name: str) -> Study:
    table = studies()
    if name not in table:
        raise ConfigError(f"no study {name!r} on the study layer; choose from {', '.join(table) or 'none'}")
    return table[name]


def list_text() -> str:
    """``mjxgait study --list``: each study's budgets with their cost in walks and measured wall time."""
    lines = []
    for name, s in studies().items():
        lines.append(f"{name}: {s.description}")
        for b in s.budgets:
            mark = " (default)" if b == s.default else ""
            lines.append(f"  --budget {b}{mark}: {s.walks(b):,} walks; "
                         f"{s.timings.get(b, 'wall time not measured')}")
    return "\n".join(lines) if lines else "no study is on the study layer yet"


def command(paper: str, *, budget: str | None, out, resume: bool, time_budget_s: float | None,
            backend: str | None, checkpoint_every: int = 10, progress: bool = True) -> arms_.StudyRun:
    """``mjxgait study PAPER``: run (or go on with) a budget of the paper's study into ``out`` (default
    ``results/PAPER-BUDGET``) and say what is left."""
    import pathlib

    s = get(paper)
    name = budget or s.default
    s.budget(name)  # an unknown budget is refused before anything is built
    if time_budget_s is not None and not time_budget_s > 0:
        raise ConfigError(f"--time-budget must be > 0 seconds, got {time_budget_s}")
    if checkpoint_every < 1:
        raise ConfigError(f"--checkpoint-every must be >= 1, got {checkpoint_every}")
    out = pathlib.Path(out) if out is not None else pathlib.Path("results") / f"{s.name}-{name}"
    print(f"study {s.name}, budget {name}: {s.walks(name):,} walks -> {out}", flush=True)
    r = s.run(name, out, backend=backend, resume=resume, time_budget_s=time_budget_s,
              checkpoint_every=checkpoint_every, progress=progress,
              log=lambda text: print(text, flush=True))
    if r.complete:
        print(f"study complete in {out.resolve()} ({r.wall_s:.1f} s; arms run now: {', '.join(r.ran) or 'none'})")
    else:
        print(f"time budget reached after {r.wall_s:.1f} s: {', '.join(r.left)} not finished; go on with "
              f"`mjxgait study {s.name} --budget {name} --out {out} --resume`")
    return r
