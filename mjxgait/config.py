"""Experiment configs: frozen dataclasses whose fields say their own ranges.

Every experiment's config derives from :class:`BaseConfig` (the fields every reproduction has:
iterations, walk duration, robot, backend, surface, trials) and declares its other fields with
:func:`param`, which records the allowed range or choices in the field's metadata. :func:`make_config`
builds a config from overrides (a command line's ``--set k=v``, a sweep file, keyword arguments)
and refuses, by name and before anything is compiled: unknown keys, ill-typed values, a value
outside its range, a ``Literal`` value outside its choices and non-finite numbers. A config's own
``check()`` holds only the rules that relate two fields.
"""

from __future__ import annotations

import dataclasses
import math
import numbers
import types
import typing
from collections.abc import Callable, Iterable

__all__ = ["BaseConfig", "ConfigError", "coerce", "make_config", "param", "short"]

SHORT = 60
"""The most characters of one value an error message shows (:func:`short`)."""


class ConfigError(ValueError):
    """A bad experiment name, config key or value (the message names it)."""


def short(value, limit: int = SHORT, *, as_repr: bool = True) -> str:
    """``repr(value)`` (``str`` with ``as_repr=False``) for an error message, cut to ``limit``
    characters with the full length said (a 10 000-character ``--set`` value gives one readable
    line, not a screenful)."""
    text = repr(value) if as_repr else str(value)
    return text if len(text) <= limit else f"{text[:limit]}... ({len(text)} characters)"


def param(default, *, ge: float | None = None, gt: float | None = None, le: float | None = None,
          choices: Iterable | Callable[[], Iterable] | None = None, inf: bool = False):
    """A config field with its default and allowed values: bounds ``ge``/``gt``/``le`` for a
    number, or ``choices`` (a collection, or a function returning one, read when a config is
    made) for anything else. ``None`` is allowed where the annotation allows it; ``inf=True`` allows
    an infinite number (NaN never passes)."""
    return dataclasses.field(default=default, metadata={"ge": ge, "gt": gt, "le": le, "choices": choices, "inf": inf})


def _robots():
    from mjxgait import robots

    return robots.available()


def _backends():
    from mjxgait import sim

    return sim.BACKENDS


def _surfaces():
    from mjxgait import terrain

    return sorted(terrain.SURFACES)


@dataclasses.dataclass(frozen=True)
class BaseConfig:
    """What every experiment has. A subclass re-declares a field to change its default (a plain
    ``robot: str = "aibo_ers7"`` keeps the range or choices declared here)."""

    iterations: int = param(30, ge=1)  # optimizer iterations
    duration: float = param(5.0, gt=0.0, le=600.0)  # simulated time per evaluation, s
    trials: int = param(1, ge=1)  # rollouts per evaluation (their mean is the fitness)
    robot: str = param("", choices=_robots)  # a models/*.xml robot
    backend: str = param("auto", choices=_backends)  # auto | mjx | native
    surface: str | None = param(None, choices=_surfaces)  # a mjxgait.terrain surface, or the model's own floor

    def check(self) -> None:
        """Cross-field rules (each field's own range is checked by :func:`make_config`)."""


def _allowed(tp) -> tuple[tuple, bool, tuple | None]:
    """(types a value may have, allows None, Literal choices or None) for a field annotation."""
    origin = typing.get_origin(tp)
    if origin in (typing.Union, types.UnionType):
        args = [a for a in typing.get_args(tp) if a is not type(None)]
        optional = len(args) < len(typing.get_args(tp))
        if len(args) == 1:
            inner, _, literal = _allowed(args[0])
            return inner, optional, literal
        return tuple(args), optional, None
    if origin is typing.Literal:
        choices = typing.get_args(tp)
        return tuple({type(a) for a in choices}), False, choices
    return (tp,), False, None


def _convert(types_: tuple, value):
    for t in types_:
        if t is float and isinstance(value, numbers.Real) and not isinstance(value, bool):
            return float(value)
        if t is int and isinstance(value, numbers.Integral) and not isinstance(value, bool):
            return int(value)
        if t is bool and isinstance(value, bool):
            return value
        if t is str and isinstance(value, str):
            return value
    if isinstance(value, str):  # from a command line: read it as one of the allowed types
        for t in types_:
            try:
                if t is bool and value.lower() in ("true", "false"):
                    return value.lower() == "true"
                if t in (int, float):
                    return _convert(types_, t(value))
            except ValueError:
                pass
    raise TypeError


def _metadata(config_cls, key: str):
    """The :func:`param` metadata of field ``key``: a subclass that re-declares a field with a plain
    default keeps the range its base class gave it."""
    for cls in config_cls.__mro__:
        field = getattr(cls, "__dataclass_fields__", {}).get(key)
        if field is not None and field.metadata:
            return field.metadata
    return {}


def coerce(config_cls, key: str, value):
    """One config value checked against the field's annotation and :func:`param` metadata, and
    converted where lossless (``"5"`` -> 5.0 for a float field)."""
    tp = typing.get_type_hints(config_cls)[key]
    where = f"{config_cls.__name__}.{key}"
    if typing.get_origin(tp) is tuple:  # tuple[float, ...]: each element converted, the range unchecked
        elem = (typing.get_args(tp) or (float,))[0]
        try:
            if isinstance(value, (str, bytes)) or not isinstance(value, (tuple, list)):
                raise TypeError
            return tuple(_convert((elem,), v) for v in value)
        except TypeError:
            raise ConfigError(f"{where} must be a sequence of {elem.__name__}, got {short(value)}") from None
    types_, optional, literal = _allowed(tp)
    if value is None or (isinstance(value, str) and value.lower() in ("none", "null") and optional):
        if optional:
            return None
        raise ConfigError(f"{where} may not be None")
    try:
        value = _convert(types_, value)
    except TypeError:
        names = "/".join(t.__name__ for t in types_) + (" or None" if optional else "")
        raise ConfigError(f"{where} must be {names}, got {short(value)}") from None
    meta = _metadata(config_cls, key)
    choices = literal if literal is not None else meta.get("choices")
    if callable(choices):
        choices = tuple(choices())
    if choices is not None and value not in tuple(choices):
        raise ConfigError(f"{where} must be one of {tuple(choices)}, got {short(value)}")
    if isinstance(value, float) and (math.isnan(value) or (math.isinf(value) and not meta.get("inf"))):
        raise ConfigError(f"{where} must be a finite number, got {short(value)}")
    for bound, ok, text in (("ge", lambda v, b: v >= b, ">="), ("gt", lambda v, b: v > b, ">"),
                            ("le", lambda v, b: v <= b, "<=")):
        b = meta.get(bound)
        if b is not None and not ok(value, b):
            raise ConfigError(f"{where} must be {text} {b:g}, got {short(value)}")
    return value


def make_config(config_cls, overrides: dict):
    """``config_cls(**overrides)`` with every field checked (:func:`coerce`, defaults included)
    and the config's cross-field ``check()`` run; unknown keys are refused by name."""
    fields = [f.name for f in dataclasses.fields(config_cls)]
    unknown = sorted(set(overrides) - set(fields))
    if unknown:
        raise ConfigError(f"unknown {config_cls.__name__} key(s) {', '.join(short(k, as_repr=False) for k in unknown)}; "
                          f"valid keys: {', '.join(sorted(fields))}")
    defaults = {f.name: f.default for f in dataclasses.fields(config_cls)}
    cfg = config_cls(**{k: coerce(config_cls, k, overrides.get(k, defaults[k])) for k in fields})
    cfg.check()
    return cfg
