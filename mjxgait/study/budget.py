"""Study budgets: a paper's budgets are named presets of one frozen config dataclass.

A study declares ``class Budget(StudyBudget)`` with its own fields (each with :func:`mjxgait.config.param`,
which records its range) and ``BUDGETS = presets(Budget, paper={...}, smoke={...})``. Every preset is
checked by :func:`mjxgait.config.make_config` — unknown keys, ill-typed and out-of-range values are
refused by name — when the study module is imported, and :func:`lookup` is the one way a name becomes a
budget (``mjxgait study PAPER --budget NAME``, a notebook's ``MJXGAIT_BUDGET``).
"""

from __future__ import annotations

import dataclasses

from mjxgait.config import ConfigError, make_config, param

__all__ = ["StudyBudget", "lookup", "presets"]


@dataclasses.dataclass(frozen=True)
class StudyBudget:
    """What every study budget has: ``seeds`` runs per arm (paired across the arms of one experiment)."""

    seeds: int = param(10, ge=1)

    def check(self) -> None:
        """Cross-field rules of a subclass (each field's own range is checked by ``make_config``)."""


def presets(cls: type, **named: dict) -> dict:
    """``{name: cls(**values)}`` for each named preset, every value checked (:class:`ConfigError` naming
    the preset and the key)."""
    out = {}
    for name, values in named.items():
        try:
            out[name] = make_config(cls, dict(values))
        except ConfigError as e:
            raise ConfigError(f"budget {name!r}: {e}") from None
    return out


def lookup(budgets: dict, name: str | None, *, default: str = "paper", study: str = "study"):
    """The preset ``name`` of ``budgets`` (None or empty: ``default``); :class:`ConfigError` listing the
    presets for an unknown name."""
    name = name or default
    if name not in budgets:
        raise ConfigError(f"unknown {study} budget {name!r}; choose one of {', '.join(sorted(budgets))}")
    return budgets[name]
