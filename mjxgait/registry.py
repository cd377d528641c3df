"""The registry: experiments by name (``mg.experiments.get(name, **overrides)``, ``mjxgait run NAME``).

Experiments are :class:`~mjxgait.experiment.Entry` records found the first time a name is asked for:

* the built-in ``own`` (:data:`mjxgait.experiment.OWN_ENTRY`: any MJCF under a generic gait);
* every subpackage of :mod:`mjxgait.papers` whose ``__init__`` defines ``ENTRIES`` (a sixth paper is
  one new folder there plus its MJCF);
* every ``mjxgait.experiments`` entry point of an installed distribution, each naming a module with
  ``ENTRIES`` (or an ``Entry``, or a sequence of them)::

      [project.entry-points."mjxgait.experiments"]
      my_trot = "my_package.my_trot"

  each loaded under its own guard: one that fails to import or to register is named in a warning and
  skipped (:func:`skipped`), and every other experiment stays available;
* :func:`register` at run time (``mjxgait --module pkg.mod`` imports a module that defines ``ENTRIES``).

Only this module imports the papers; a paper imports :mod:`mjxgait.experiment` and builds its own
entries (:func:`~mjxgait.experiment.build`), never looking itself up here.
"""

from __future__ import annotations

import dataclasses
import importlib
import importlib.metadata
import pkgutil
import warnings
from collections.abc import Iterable

from mjxgait.config import ConfigError
from mjxgait.experiment import OWN_ENTRY, Entry, Experiment, build

__all__ = ["ENTRY_POINT_GROUP", "available", "describe", "entries", "get", "register", "register_module", "skipped"]

PAPERS_PACKAGE = "mjxgait.papers"
ENTRY_POINT_GROUP = "mjxgait.experiments"

_REGISTRY: dict[str, Entry] = {}
_SKIPPED: dict[str, str] = {}
_DISCOVERED = False


def _entries_of(module) -> tuple[Entry, ...]:
    found = getattr(module, "ENTRIES", None)
    if found is None:
        raise ConfigError(f"module {module.__name__} defines no ENTRIES (a sequence of mjxgait.experiments.Entry)")
    found = (found,) if isinstance(found, Entry) else tuple(found)
    bad = [e for e in found if not isinstance(e, Entry)]
    if bad:
        raise ConfigError(f"{module.__name__}.ENTRIES holds {bad[0]!r}, not an mjxgait.experiments.Entry")
    return found


def register(*new: Entry) -> None:
    """Add entries to the registry; a name taken by a different entry is refused."""
    for e in new:
        old = _REGISTRY.get(e.name)
        if old is not None and old != e:
            raise ConfigError(f"experiment {e.name!r} is registered twice ({old.description!r} and "
                              f"{e.description!r})")
        _REGISTRY[e.name] = e


def register_module(name: str) -> tuple[str, ...]:
    """Import module ``name`` and register its ``ENTRIES``; returns their names."""
    try:
        module = importlib.import_module(name)
    except ImportError as e:
        raise ConfigError(f"cannot import experiment module {name!r}: {e}") from None
    found = _entries_of(module)
    register(*found)
    return tuple(e.name for e in found)


def _discover() -> None:
    global _DISCOVERED
    if _DISCOVERED:
        return
    _DISCOVERED = True
    register(OWN_ENTRY)  # the built-in own-robot experiment (mjxgait.experiment)
    papers = importlib.import_module(PAPERS_PACKAGE)
    for info in sorted(pkgutil.iter_modules(papers.__path__), key=lambda i: i.name):
        if info.ispkg:
            register(*_entries_of(importlib.import_module(f"{PAPERS_PACKAGE}.{info.name}")))
    for ep in importlib.metadata.entry_points(group=ENTRY_POINT_GROUP):
        try:  # one broken plugin is named and skipped, not fatal to every command
            register(*_entries_of(ep.load()))
        except Exception as e:  # noqa: BLE001  (whatever a third-party module raises on import)
            _SKIPPED[ep.name] = f"{ep.value}: {type(e).__name__}: {e}"
            warnings.warn(f"mjxgait: the {ENTRY_POINT_GROUP} entry point {ep.name!r} is skipped "
                          f"({_SKIPPED[ep.name]})", RuntimeWarning, stacklevel=2)


def skipped() -> dict[str, str]:
    """Entry points that failed to load or register, by name, with why (empty when all loaded)."""
    _discover()
    return dict(_SKIPPED)


def entries() -> dict[str, Entry]:
    """Every registered experiment by name (papers, entry points and :func:`register`)."""
    _discover()
    return dict(sorted(_REGISTRY.items()))


def available() -> tuple[str, ...]:
    return tuple(entries())


def get(name: str, **overrides) -> Experiment:
    """The experiment ``name`` with config overrides (e.g. ``schedule="eq8"``); unknown names, keys
    and ill-typed or out-of-range values raise :class:`ConfigError` naming them, before any
    compilation."""
    table = entries()
    if name not in table:
        raise ConfigError(f"unknown experiment {name!r}; choose from {', '.join(table)}")
    return build(table[name], **overrides)


def describe(entry: Entry) -> Iterable[str]:
    """``key=default`` of every config field an override may set (the preset's fields excluded)."""
    return [f"{f.name}={entry.preset.get(f.name, f.default)!r}" for f in dataclasses.fields(entry.config)
            if f.name not in entry.preset]
