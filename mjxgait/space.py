"""Parameter spaces: names, bounds, initial ranges, constants, tied groups and integers.

A :class:`ParamSpace` describes the *full* parameter vector a gait generator reads (every row of a
paper's parameter table, in table order) and the smaller *search* vector an optimizer moves:

* a **constant** is fixed to one value and not searched (Table I of Niehaus et al. 2007 has eight);
* a **tied group** is a set of parameters forced equal; the group is one search coordinate
  (Kawai et al.'s freeze-and-release starts with all timings tied);
* an **integer** parameter is rounded to the nearest integer whenever a search vector is clipped
  or expanded (Kawai et al.'s timings are integers in [-5, 2]).

Optimizers see only the search vector ``z`` of length :attr:`ParamSpace.dim`;
:meth:`ParamSpace.expand` maps it to the full vector. Without constants or ties the two coincide.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping, Sequence

import chex
import jax
import jax.numpy as jnp
import numpy as np


@chex.dataclass(frozen=True)
class Bounds:
    """The box of a search space as arrays (a pytree an optimizer state can hold)."""

    lower: jax.Array  # (D,)
    upper: jax.Array  # (D,)
    init_lower: jax.Array  # (D,) initial range
    init_upper: jax.Array  # (D,)


def float_dtype():
    """float64 when ``jax_enable_x64`` is on, else float32."""
    return jnp.asarray(0.0).dtype


def as_bounds(space) -> Bounds:
    """:class:`Bounds` of a :class:`ParamSpace` (or a :class:`Bounds`, returned as is)."""
    if isinstance(space, Bounds):
        return space
    if not isinstance(space, ParamSpace):
        raise TypeError(f"expected a ParamSpace or Bounds, got {type(space).__name__}")
    return space.bounds()


@dataclasses.dataclass(frozen=True, eq=False)
class ParamSpace:
    """A box-bounded parameter space.

    Args:
      names: names of all parameters (the full vector, in the order the evaluator reads them).
      lower, upper: bounds of each parameter, same length as ``names``; finite, ``lower < upper``
        (for a constant they may be equal).
      init_lower, init_upper: the range initial candidates are drawn from (default: the bounds).
        It may be narrower than the bounds (the *initial* ranges of Hornby et al. 2005) but must lie inside them.
      constants: ``{name: value}`` parameters fixed to ``value`` and not searched.
      tied: groups of names forced equal; each group is one search coordinate whose bounds are the
        intersection of its members' bounds.
      integer: names of integer-valued parameters.
      units: ``{name: unit}`` for tables and result files (e.g. ``"mm"``, ``"x 8 ms"``); optional.

    Raises:
      ValueError: naming the offending parameter, for unequal lengths, duplicate or unknown names,
        non-finite bounds, ``lower >= upper``, or an initial range outside the bounds.
    """

    names: tuple[str, ...]
    full_lower: np.ndarray
    full_upper: np.ndarray
    full_init_lower: np.ndarray
    full_init_upper: np.ndarray
    constants: Mapping[str, float]
    tied: tuple[tuple[str, ...], ...]
    integer: tuple[str, ...]
    units: Mapping[str, str]
    # derived
    search_index: np.ndarray  # (n_full,) search coordinate feeding each full entry, -1 = constant
    search_names: tuple[str, ...]

    def __init__(
        self,
        names: Sequence[str],
        lower: Sequence[float],
        upper: Sequence[float],
        init_lower: Sequence[float] | None = None,
        init_upper: Sequence[float] | None = None,
        *,
        constants: Mapping[str, float] | None = None,
        tied: Sequence[Sequence[str]] = (),
        integer: Sequence[str] = (),
        units: Mapping[str, str] | None = None,
    ):
        if isinstance(names, str):
            raise ValueError(f"ParamSpace: names must be a sequence of names, got the string {names!r}")
        names = tuple(str(n) for n in names)
        arrays = {}
        for label, value in [("lower", lower), ("upper", upper), ("init_lower", init_lower), ("init_upper", init_upper)]:
            if value is None:
                continue
            a = np.asarray(value, dtype=np.float64).reshape(-1)
            if a.shape[0] != len(names):
                raise ValueError(f"ParamSpace: {label} has {a.shape[0]} entries but there are {len(names)} names")
            arrays[label] = a
        lo, hi = arrays["lower"], arrays["upper"]
        ilo, ihi = arrays.get("init_lower", lo), arrays.get("init_upper", hi)
        seen = set()
        for n in names:
            if n in seen:
                raise ValueError(f"ParamSpace: parameter {n!r} appears twice")
            seen.add(n)
        constants = dict(constants or {})
        for n in constants:
            if n not in seen:
                raise ValueError(f"ParamSpace: constant {n!r} is not one of the names")
        for i, n in enumerate(names):
            for label, a in [("lower", lo), ("upper", hi), ("init_lower", ilo), ("init_upper", ihi)]:
                if not np.isfinite(a[i]):
                    raise ValueError(f"ParamSpace: parameter {n!r} has a non-finite {label} ({a[i]})")
            if n in constants:
                c = constants[n]
                if not np.isfinite(c):
                    raise ValueError(f"ParamSpace: constant {n!r} is not finite")
                if not lo[i] <= c <= hi[i]:
                    raise ValueError(f"ParamSpace: constant {n!r} = {c} lies outside its bounds [{lo[i]}, {hi[i]}]")
                continue
            if not lo[i] < hi[i]:
                raise ValueError(f"ParamSpace: parameter {n!r} needs lower < upper, got {lo[i]} >= {hi[i]}")
            if not (lo[i] <= ilo[i] < ihi[i] <= hi[i]):
                raise ValueError(
                    f"ParamSpace: parameter {n!r} needs lower <= init_lower < init_upper <= upper, "
                    f"got {lo[i]}, {ilo[i]}, {ihi[i]}, {hi[i]}"
                )
        tied = tuple(tuple(g) for g in tied)
        in_group: dict[str, int] = {}
        for gi, g in enumerate(tied):
            if len(g) < 2:
                raise ValueError(f"ParamSpace: tied group {g!r} needs at least two names")
            for n in g:
                if n not in seen:
                    raise ValueError(f"ParamSpace: tied parameter {n!r} is not one of the names")
                if n in constants:
                    raise ValueError(f"ParamSpace: parameter {n!r} is both constant and tied")
                if n in in_group:
                    raise ValueError(f"ParamSpace: parameter {n!r} is in two tied groups")
                in_group[n] = gi
        integer = tuple(integer)
        for n in integer:
            if n not in seen:
                raise ValueError(f"ParamSpace: integer parameter {n!r} is not one of the names")
            i = names.index(n)
            if n not in constants and np.ceil(lo[i]) > np.floor(hi[i]):
                raise ValueError(f"ParamSpace: integer parameter {n!r} has no integer in its bounds [{lo[i]}, {hi[i]}]")
        for g in tied:
            kinds = {n in integer for n in g}
            if len(kinds) > 1:
                raise ValueError(f"ParamSpace: tied group {g!r} mixes integer and real parameters")

        # Search coordinates: one per free parameter, one per tied group (at its first member).
        index = np.full(len(names), -1, dtype=np.int32)
        search_names: list[str] = []
        group_coord: dict[int, int] = {}
        for i, n in enumerate(names):
            if n in constants:
                continue
            if n in in_group:
                gi = in_group[n]
                if gi not in group_coord:
                    group_coord[gi] = len(search_names)
                    search_names.append("=".join(tied[gi]))
                index[i] = group_coord[gi]
            else:
                index[i] = len(search_names)
                search_names.append(n)
        if not search_names:
            raise ValueError("ParamSpace: every parameter is constant; nothing to search")
        for gi, coord in group_coord.items():
            members = [names.index(n) for n in tied[gi]]
            if max(lo[members]) >= min(hi[members]):
                raise ValueError(f"ParamSpace: tied group {tied[gi]!r} has bounds that do not overlap")

        set_ = object.__setattr__
        set_(self, "names", names)
        set_(self, "full_lower", np.where([n in constants for n in names], [constants.get(n, 0.0) for n in names], lo))
        set_(self, "full_upper", np.where([n in constants for n in names], [constants.get(n, 0.0) for n in names], hi))
        set_(self, "full_init_lower", ilo)
        set_(self, "full_init_upper", ihi)
        set_(self, "constants", constants)
        set_(self, "tied", tied)
        set_(self, "integer", integer)
        units = {str(k): str(v) for k, v in dict(units or {}).items()}
        for n in units:
            if n not in seen:
                raise ValueError(f"ParamSpace: unit given for {n!r}, which is not one of the names")
        set_(self, "units", units)
        set_(self, "search_index", index)
        set_(self, "search_names", tuple(search_names))

    # --- search-space views -------------------------------------------------------------------
    @property
    def dim(self) -> int:
        """Number of search coordinates D (free parameters, one per tied group)."""
        return len(self.search_names)

    @property
    def full_dim(self) -> int:
        return len(self.names)

    def _reduce_bounds(self, lo: np.ndarray, hi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        slo = np.full(self.dim, -np.inf)
        shi = np.full(self.dim, np.inf)
        for i, c in enumerate(self.search_index):
            if c >= 0:
                slo[c] = max(slo[c], lo[i])
                shi[c] = min(shi[c], hi[i])
        return slo, shi

    @property
    def lower(self) -> np.ndarray:
        """(D,) lower bounds of the search coordinates."""
        return self._reduce_bounds(self.full_lower, self.full_upper)[0]

    @property
    def upper(self) -> np.ndarray:
        """(D,) upper bounds of the search coordinates."""
        return self._reduce_bounds(self.full_lower, self.full_upper)[1]

    @property
    def init_lower(self) -> np.ndarray:
        lo, hi = self._reduce_bounds(self.full_init_lower, self.full_init_upper)
        return np.clip(lo, self.lower, self.upper)

    @property
    def init_upper(self) -> np.ndarray:
        lo, hi = self._reduce_bounds(self.full_init_lower, self.full_init_upper)
        return np.clip(hi, self.lower, self.upper)

    @property
    def integer_mask(self) -> np.ndarray:
        """(D,) True for integer-valued search coordinates."""
        mask = np.zeros(self.dim, dtype=bool)
        for i, n in enumerate(self.names):
            if n in self.integer and self.search_index[i] >= 0:
                mask[self.search_index[i]] = True
        return mask

    def bounds(self) -> Bounds:
        """The search box as arrays (float64 under ``jax_enable_x64``, else float32)."""
        f = lambda a: jnp.asarray(a, float_dtype())
        return Bounds(lower=f(self.lower), upper=f(self.upper), init_lower=f(self.init_lower),
                      init_upper=f(self.init_upper))

    def tie_map(self, groups: Sequence[Sequence[str]] = ()) -> np.ndarray:
        """(D,) int32 index map that ties search coordinates: entry ``d`` is the coordinate whose
        value coordinate ``d`` takes (the first member of its group; itself when free).
        ``x[..., space.tie_map(groups)]`` forces every group equal without changing the dimension
        (used by :func:`mjxgait.optim.wrappers.freeze_and_release`)."""
        tie = np.arange(self.dim, dtype=np.int32)
        seen: set[str] = set()
        for g in groups:
            g = [g] if isinstance(g, str) else list(g)
            for n in g:
                if n not in self.search_names:
                    raise ValueError(f"tie_map: {n!r} is not a search coordinate; choose from {self.search_names}")
                if n in seen:
                    raise ValueError(f"tie_map: {n!r} is in two groups")
                seen.add(n)
            idx = [self.search_names.index(n) for n in g]
            tie[idx] = idx[0]
        return tie

    # --- operations ---------------------------------------------------------------------------
    def clip(self, z: jax.Array) -> jax.Array:
        """Clip search vectors (..., D) into the bounds and round integer coordinates."""
        lo, hi = jnp.asarray(self.lower, z.dtype), jnp.asarray(self.upper, z.dtype)
        z = jnp.clip(z, lo, hi)
        if self.integer:  # the nearest integer inside the bounds (bounds [0.4, 1.6] hold only 1)
            z = jnp.where(jnp.asarray(self.integer_mask), jnp.clip(jnp.round(z), jnp.ceil(lo), jnp.floor(hi)), z)
        return z

    def sample(self, key: jax.Array, n: int) -> jax.Array:
        """(n, D) search vectors uniform in the initial range (integers rounded)."""
        lo = jnp.asarray(self.init_lower, jnp.float32)
        hi = jnp.asarray(self.init_upper, jnp.float32)
        z = jax.random.uniform(key, (n, self.dim), minval=lo, maxval=hi)
        return self.clip(z)

    def expand(self, z: jax.Array) -> jax.Array:
        """Search vectors (..., D) -> full parameter vectors (..., n_full): constants filled in,
        tied members copied, integers rounded."""
        z = jnp.asarray(z)
        if z.shape[-1] != self.dim:
            raise ValueError(f"expected search vectors with last axis {self.dim}, got shape {z.shape}")
        if self.integer:
            z = jnp.where(jnp.asarray(self.integer_mask), jnp.round(z), z)
        idx = jnp.asarray(np.maximum(self.search_index, 0))
        full = jnp.take(z, idx, axis=-1)
        const = jnp.asarray(self.full_lower, full.dtype)
        return jnp.where(jnp.asarray(self.search_index < 0), const, full)

    def reduce(self, x_full: jax.Array) -> jax.Array:
        """Full vectors (..., n_full) -> search vectors (..., D) (a tied group takes its first member)."""
        first = [int(np.flatnonzero(self.search_index == c)[0]) for c in range(self.dim)]
        return jnp.asarray(x_full)[..., jnp.asarray(first)]

    def to_dict(self, z) -> dict[str, float]:
        """One search vector (D,) -> ``{name: value}`` over all parameters (constants included)."""
        full = np.asarray(self.expand(jnp.asarray(z, jnp.float32)))
        if full.ndim != 1:
            raise ValueError(f"to_dict takes one vector, got shape {full.shape}")
        return {n: float(v) for n, v in zip(self.names, full)}

    def with_tied(self, tied: Sequence[Sequence[str]]) -> "ParamSpace":
        """The same space with other tied groups (used by freeze-and-release stages)."""
        return ParamSpace(
            self.names, self.full_lower, self.full_upper, self.full_init_lower, self.full_init_upper,
            constants=self.constants, tied=tied, integer=self.integer, units=self.units,
        )

    def __repr__(self) -> str:
        return f"ParamSpace(dim={self.dim}, names={self.search_names})"
