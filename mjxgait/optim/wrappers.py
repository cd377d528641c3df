"""Optimizers built from optimizers: patience, restarts, memory, freeze-and-release.

Each wrapper follows the whole protocol (:mod:`.base`: ``init / ask / tell / best / done`` and
``reset / seen``) over a state that holds the inner optimizer's state (``state.inner``), so any
wrapper wraps any optimizer or wrapper, at any depth, in the one compiled loop of
:func:`mjxgait.run`. The inner optimizer's params are the wrapper's params.

Bookkeeping lives in one place: the family at the bottom of a composition counts the evaluations
(``sum(ask.mask)`` of the ask it is told, which is the outermost, rewritten one) and keeps the best
so far, and both outlive its ``reset``; a wrapper state reads them through (``state.evaluations``,
``state.best_x``, ``state.best_f``). Wrappers that start their inner optimizer again (restarts,
stages) call ``inner.reset``, so everything that must outlive a restart (the count, the best, a
memory of evaluated points) does, through any nesting.

* :func:`with_patience` — done after ``n`` iterations without improving the best (Kawai et al.
  2012: "stop when gbest is unchanged for 3 iterations");
* :func:`restarts` — when the inner optimizer is done, start it again (fresh key, or from the best
  so far);
* :func:`with_memory` — a memory of the evaluated points: a point evaluated before is not counted
  again and keeps its first score;
* :func:`with_candidates` — records every told candidate and its fitness in the metrics (what a study
  that re-walks a run's top candidates reads back from ``history.npz``);
* :func:`freeze_and_release` — the staged search of Kawai et al. 2012 ("freeze and release" of
  degrees of freedom): stage 0 ties the parameters of each group (one value per group), every later
  stage releases one more parameter (or group) and restarts the inner optimizer from the best so
  far. The full search dimension is kept at every stage; the tie map is data in the state, so all
  stages of all seeds run in one scan without recompiling.
"""

from __future__ import annotations

import dataclasses
import numbers
from collections.abc import Sequence
from typing import Any

import chex
import jax
import jax.numpy as jnp
import numpy as np

from mjxgait.optim import memory as mem_
from mjxgait.optim.base import Ask, check_composable, check_int, check_positive, masked_best, space_box
from mjxgait.space import Bounds, ParamSpace, as_bounds


def _select(pred, a, b):
    return jax.tree.map(lambda u, v: jnp.where(pred, u, v), a, b)


class WrapperState:
    """The base of every wrapper's state (as optax's ``ApplyIfFiniteState``): its ``inner`` field holds
    the wrapped optimizer's state, and the record the innermost family keeps (evaluations, best) reads
    through it. Public, so code of one's own can walk a nested state: ``state.inner_state``."""

    @property
    def inner_state(self):
        """The wrapped optimizer's state (``state.inner``)."""
        return self.inner

    @property
    def evaluations(self) -> jax.Array:
        return self.inner.evaluations

    @property
    def best_x(self) -> jax.Array:
        return self.inner.best_x

    @property
    def best_f(self) -> jax.Array:
        return self.inner.best_f


class Wrapper:
    """Base of every wrapper (abstract): passes the protocol through to ``self.inner`` (whose state
    is ``state.inner``). A wrapper overrides what it changes, and ``_restarted`` for its own state
    fields after a ``reset``."""

    @property
    def population_size(self) -> int:
        return self.inner.population_size

    @property
    def default_params(self):
        return self.inner.default_params

    def ask(self, key, state, params):
        ask, inner = self.inner.ask(key, state.inner, params)
        return ask, state.replace(inner=inner)

    def tell(self, key, state, ask, fitness, params):
        inner, metrics = self.inner.tell(key, state.inner, ask, fitness, params)
        return state.replace(inner=inner), metrics

    def best(self, state):
        return self.inner.best(state.inner)

    def solution(self, state):
        return self.inner.solution(state.inner)

    def done(self, state, params):
        return self.inner.done(state.inner, params)

    def seen(self, state, x, params):
        return self.inner.seen(state.inner, x, params)

    def reset(self, key, state, params, x0=None, box: Bounds | None = None):
        return self._restarted(state.replace(inner=self.inner.reset(key, state.inner, params, x0, box)))

    def _restarted(self, state):
        return state


# --- patience ---------------------------------------------------------------------------------
@chex.dataclass(frozen=True)
class PatienceState(WrapperState):
    inner: Any
    run_best: jax.Array  # () best fitness seen since the last (re)start
    stall: jax.Array  # () int32, consecutive tells without improving run_best


@dataclasses.dataclass(frozen=True, eq=False)
class Patience(Wrapper):
    """See :func:`with_patience`."""

    inner: Any
    patience: int

    def init(self, key, space, params, x0=None) -> PatienceState:
        inner = self.inner.init(key, space, params, x0)
        return self._restarted(PatienceState(inner=inner, run_best=jnp.zeros((), jnp.float32),
                                             stall=jnp.zeros((), jnp.int32)))

    def _restarted(self, state):
        return state.replace(run_best=jnp.asarray(-jnp.inf, jnp.float32), stall=jnp.zeros((), jnp.int32))

    def tell(self, key, state, ask, fitness, params):
        inner, metrics = self.inner.tell(key, state.inner, ask, fitness, params)
        f = masked_best(ask.x, fitness, ask.mask)[1].astype(state.run_best.dtype)
        improved = f > state.run_best
        return state.replace(inner=inner, run_best=jnp.maximum(f, state.run_best),
                             stall=jnp.where(improved, 0, state.stall + 1).astype(jnp.int32)), metrics

    def done(self, state, params):
        return (state.stall >= self.patience) | self.inner.done(state.inner, params)


def with_patience(inner, n: int) -> Patience:
    """``inner``, done once ``n`` consecutive iterations have not improved the best fitness seen
    since it was (re)started."""
    check_composable(inner)
    return Patience(inner, check_int("patience", n, 1))


# --- restarts ---------------------------------------------------------------------------------
@chex.dataclass(frozen=True)
class RestartState(WrapperState):
    inner: Any
    restart: jax.Array  # () int32, restarts made so far


@dataclasses.dataclass(frozen=True, eq=False)
class Restarts(Wrapper):
    """See :func:`restarts`."""

    inner: Any
    max_restarts: int | None
    from_best: bool

    def init(self, key, space, params, x0=None) -> RestartState:
        return RestartState(inner=self.inner.init(key, space, params, x0), restart=jnp.zeros((), jnp.int32))

    def _restarted(self, state):
        return state.replace(restart=jnp.zeros((), jnp.int32))

    def tell(self, key, state, ask, fitness, params):
        k_tell, k_init = jax.random.split(key)
        inner, metrics = self.inner.tell(k_tell, state.inner, ask, fitness, params)
        can = True if self.max_restarts is None else state.restart < self.max_restarts
        again = self.inner.done(inner, params) & can
        x0 = self.inner.best(inner)[0] if self.from_best else None
        inner = _select(again, self.inner.reset(k_init, inner, params, x0), inner)
        return state.replace(inner=inner, restart=state.restart + again.astype(jnp.int32)), metrics

    def done(self, state, params):
        if self.max_restarts is None:
            return jnp.zeros((), bool)
        return (state.restart >= self.max_restarts) & self.inner.done(state.inner, params)


def restarts(inner, max_restarts: int | None = None, *, from_best: bool = False) -> Restarts:
    """Restart ``inner`` (``inner.reset``) whenever it is done, with a fresh key, or warm-started from
    the best so far with ``from_best=True``, at most ``max_restarts`` times (``None``: as long as the
    loop runs). The evaluation count, the best and any memory of evaluated points
    (:func:`with_memory`, :class:`~mjxgait.optim.HillClimb`) carry over from run to run."""
    check_composable(inner)
    if max_restarts is not None:
        max_restarts = check_int("max_restarts", max_restarts, 1)
    return Restarts(inner, max_restarts, bool(from_best))


# --- memory -----------------------------------------------------------------------------------
@chex.dataclass(frozen=True)
class MemoryState(WrapperState):
    inner: Any
    memory: mem_.Memory  # the points evaluated so far, with their first score
    tol: jax.Array  # (D,) two points are equal when every coordinate differs by less


@dataclasses.dataclass(frozen=True, eq=False)
class WithMemory(Wrapper):
    """See :func:`with_memory`."""

    inner: Any
    capacity: int
    tolerance: float

    def init(self, key, space, params, x0=None) -> MemoryState:
        inner = self.inner.init(key, space, params, x0)
        b = space_box(space)
        return MemoryState(inner=inner, memory=mem_.empty(self.capacity, b.lower.shape[0], b.lower.dtype),
                           tol=(self.tolerance * (b.upper - b.lower)).astype(b.lower.dtype))

    def ask(self, key, state, params):
        ask, inner = self.inner.ask(key, state.inner, params)
        mask = mem_.new_points(state.memory, ask.x, ask.mask, state.tol)
        return Ask(x=ask.x, mask=mask), state.replace(inner=inner)

    def tell(self, key, state, ask, fitness, params):
        fitness = jnp.asarray(fitness)
        memory, recalled = mem_.remember(state.memory, ask.x, fitness, ask.mask, state.tol)
        inner, metrics = self.inner.tell(key, state.inner, ask, recalled, params)
        return state.replace(inner=inner, memory=memory), metrics

    def seen(self, state, x, params):
        return mem_.seen(state.memory, x, state.tol) | self.inner.seen(state.inner, x, params)


def with_memory(inner, capacity: int = 1024, *, tolerance: float = 1e-6) -> WithMemory:
    """``inner`` with a memory of the evaluated points (Kawai et al. 2012, §4: *we do not count the
    evaluations of the parameters where the robot once searched*).

    A candidate equal to a remembered point, or to an earlier candidate of the same batch, is
    masked (not counted) and told with the first score of that point (with trial noise a point keeps
    its first score, as a table of real trials would). The memory outlives ``reset``: restarts and
    freeze-and-release stages do not count a point again. Points are equal when every coordinate
    differs by less than ``tolerance`` times its range. ``capacity`` points are kept (a ring
    buffer, :mod:`mjxgait.optim.memory`; the oldest are forgotten when it is full).
    """
    check_composable(inner)
    capacity = check_int("with_memory capacity", capacity, 1)
    if capacity < inner.population_size:
        raise ValueError(f"with_memory capacity must be >= the population size ({inner.population_size}), "
                         f"got {capacity}")
    return WithMemory(inner, capacity, check_positive("with_memory tolerance", tolerance))


# --- freeze and release -----------------------------------------------------------------------
@chex.dataclass(frozen=True)
class FreezeReleaseState(WrapperState):
    inner: Any
    bounds: Bounds  # (stages, D) each: the box of every stage (a tied group lives in its members' intersection)
    maps: jax.Array  # (stages, D) int32 tie map of every stage
    stage: jax.Array  # () int32
    age: jax.Array  # () int32, tells in this stage


Coordinate = str | int


@dataclasses.dataclass(frozen=True, eq=False)
class FreezeRelease(Wrapper):
    """See :func:`freeze_and_release`."""

    inner: Any
    groups: tuple[tuple[Coordinate, ...], ...]
    order: tuple[tuple[Coordinate, ...], ...]
    stage_iterations: int | None
    start: str = "solution"

    @property
    def stages(self) -> int:
        return 1 + len(self.order)

    def indices(self, space: ParamSpace) -> tuple[tuple[tuple[int, ...], ...], tuple[tuple[int, ...], ...]]:
        """``groups`` and ``order`` as search-coordinate indices of ``space`` (ValueError for a name
        that is not a search coordinate, or an index out of range)."""
        return _resolve(self.groups, space), _resolve(self.order, space)

    def stage_maps(self, space: ParamSpace) -> np.ndarray:
        """(stages, D) tie maps: stage 0 ties each group; stage s releases ``order[:s]``."""
        groups, order = self.indices(space)
        maps, released = [], set()
        for s in range(self.stages):
            if s > 0:
                released.update(order[s - 1])
            tie = np.arange(space.dim, dtype=np.int32)
            for g in groups:
                members = [i for i in g if i not in released]
                if len(members) > 1:
                    tie[members] = members[0]
            maps.append(tie)
        return np.stack(maps)

    def stage_bounds(self, space: ParamSpace) -> Bounds:
        """The box of every stage, (stages, D) arrays: each coordinate of a tied group is bounded by
        the intersection of the group members' bounds."""
        maps = self.stage_maps(space)
        rows = {k: [] for k in ("lower", "upper", "init_lower", "init_upper")}
        for m in maps:
            lo, hi = np.array(space.lower), np.array(space.upper)
            ilo, ihi = np.array(space.init_lower), np.array(space.init_upper)
            for rep in np.unique(m):
                g = m == rep
                lo[g], hi[g] = lo[g].max(), hi[g].min()
                if not lo[g][0] < hi[g][0]:
                    names = [space.search_names[i] for i in np.flatnonzero(g)]
                    raise ValueError(f"freeze_and_release: tied {names} have bounds that do not overlap")
                ilo[g] = np.clip(ilo[g].max(), lo[g][0], hi[g][0])
                ihi[g] = np.clip(ihi[g].min(), lo[g][0], hi[g][0])
                if not ilo[g][0] < ihi[g][0]:  # initial ranges that do not overlap: use the bounds
                    ilo[g], ihi[g] = lo[g], hi[g]
            for k, v in zip(rows, (lo, hi, ilo, ihi)):
                rows[k].append(v)
        dtype = space_box(space).lower.dtype
        return Bounds(**{k: jnp.asarray(np.stack(v), dtype) for k, v in rows.items()})

    def init(self, key, space, params, x0=None) -> FreezeReleaseState:
        maps = jnp.asarray(self.stage_maps(space))
        b = self.stage_bounds(space)  # (raises for tied groups whose bounds do not overlap)
        inner = self.inner.init(key, space, params)
        state = FreezeReleaseState(inner=inner, bounds=b, maps=maps, stage=jnp.zeros((), jnp.int32),
                                   age=jnp.zeros((), jnp.int32))
        return self._stage(key, state, params, jnp.zeros((), jnp.int32), x0)

    def _stage(self, key, state, params, stage, x0):
        """``state`` with its inner optimizer reset at ``stage`` (in the stage box, ``x0`` tied)."""
        b = jax.tree.map(lambda a: a[stage], state.bounds)
        if x0 is not None:
            x0 = jnp.clip(jnp.asarray(x0, b.lower.dtype)[state.maps[stage]], b.lower, b.upper)
        inner = self.inner.reset(key, state.inner, params, x0, box=b)
        return state.replace(inner=inner, stage=stage, age=jnp.zeros((), jnp.int32))

    def reset(self, key, state, params, x0=None, box=None):
        """Back to stage 0; with ``box`` (a ParamSpace or its Bounds, (D,) arrays) the stage boxes are
        re-derived from it (its tied groups must overlap: that is checked at ``init`` only, ``box`` may be
        traced)."""
        if box is not None:
            state = state.replace(bounds=_stage_boxes(state.maps, as_bounds(box)))
        return self._stage(key, state, params, jnp.zeros((), jnp.int32), x0)

    def ask(self, key, state, params):
        ask, inner = self.inner.ask(key, state.inner, params)
        # tied coordinates take their group's value (inside the stage box: the inner optimizer was
        # started on it, and every member of a group shares the group's box)
        x = ask.x[:, state.maps[state.stage]]
        # a candidate equal to an earlier one of this batch (ties collapse neighbours) is not counted
        same = jnp.all(x[:, None, :] == x[None, :, :], axis=-1)
        earlier = jnp.tril(same, k=-1) & ask.mask[None, :]
        mask = ask.mask & ~jnp.any(earlier, axis=1)
        # nor is a tied candidate the inner optimizer has evaluated before (a memory inside it)
        mask = mask & ~self.inner.seen(inner, x, params)
        return Ask(x=x, mask=mask), state.replace(inner=inner)

    def tell(self, key, state, ask, fitness, params):
        k_tell, k_init = jax.random.split(key)
        inner, metrics = self.inner.tell(k_tell, state.inner, ask, fitness, params)
        age = state.age + 1
        finished = self.inner.done(inner, params)
        if self.stage_iterations is not None:
            finished = finished | (age >= self.stage_iterations)
        advance = finished & (state.stage < self.stages - 1)
        stage = state.stage + advance.astype(jnp.int32)
        told = state.replace(inner=inner, age=age)
        start = self.inner.solution(inner) if self.start == "solution" else self.inner.best(inner)[0]
        fresh = self._stage(k_init, told, params, stage, start)
        return _select(advance, fresh, told), metrics

    def done(self, state, params):
        finished = self.inner.done(state.inner, params)
        if self.stage_iterations is not None:
            finished = finished | (state.age >= self.stage_iterations)
        return (state.stage == self.stages - 1) & finished


def _stage_boxes(maps: jax.Array, box: Bounds) -> Bounds:
    """:meth:`FreezeRelease.stage_bounds` for a (possibly traced) box: (stages, D) arrays in which each
    tied group is bounded by its members' intersection (initial range: likewise, or the bounds
    where the members' initial ranges do not overlap)."""
    eq = maps[:, :, None] == maps[:, None, :]  # (stages, D, D): same group at that stage
    gmax = lambda v: jnp.max(jnp.where(eq, v[None, None, :], -jnp.inf), axis=-1)  # noqa: E731
    gmin = lambda v: jnp.min(jnp.where(eq, v[None, None, :], jnp.inf), axis=-1)  # noqa: E731
    lo, hi = gmax(box.lower), gmin(box.upper)
    ilo, ihi = jnp.clip(gmax(box.init_lower), lo, hi), jnp.clip(gmin(box.init_upper), lo, hi)
    ok = ilo < ihi
    return Bounds(lower=lo, upper=hi, init_lower=jnp.where(ok, ilo, lo), init_upper=jnp.where(ok, ihi, hi))


def _coordinates(items) -> tuple[tuple[Coordinate, ...], ...]:
    def one(c):
        if isinstance(c, str):
            return c
        if isinstance(c, numbers.Integral) and not isinstance(c, bool):
            return int(c)
        raise ValueError(f"freeze_and_release: {c!r} is neither a coordinate name nor an index")

    return tuple((one(g),) if isinstance(g, (str, numbers.Integral)) else tuple(one(c) for c in g) for g in items)


def _resolve(groups, space) -> tuple[tuple[int, ...], ...]:
    """Names (``space.search_names``) or indices -> indices, checked."""
    names = tuple(space.search_names) if isinstance(space, ParamSpace) else tuple(space)

    def index(c):
        if isinstance(c, str):
            if c not in names:
                raise ValueError(f"freeze_and_release: {c!r} is not a search coordinate; choose from {names}")
            return names.index(c)
        if not 0 <= c < len(names):
            raise ValueError(f"freeze_and_release: index {c} is out of range for {len(names)} coordinates")
        return c

    return tuple(tuple(index(c) for c in g) for g in groups)


def freeze_and_release(inner, groups: Sequence[Sequence[Coordinate]], order: Sequence[Coordinate | Sequence[Coordinate]],
                       *, space: ParamSpace | Sequence[str] | None = None,
                       stage_iterations: int | None = None, start: str = "solution") -> FreezeRelease:
    """Staged search (Kawai et al. 2012, "freeze and release" of degrees of freedom).

    Args:
      inner: any optimizer; it is restarted (``inner.reset`` in the stage box) at every stage,
        warm-started where ``start`` says. A stage ends when ``inner`` is done (e.g. :func:`with_patience`,
        a hill climber at a local optimum) or after ``stage_iterations`` iterations.
      groups: search coordinates (names or indices) tied together in stage 0 (each group moves as
        one value).
      order: what each later stage releases, one coordinate or a list of them per stage, in order;
        after the last stage every listed coordinate moves freely.
      space: the ParamSpace (or its search names) the names refer to: with it they are resolved to
        indices here, and an unknown name is a ValueError now; without it (names only) that check
        happens at ``init``.
      stage_iterations: optional cap on the iterations of a stage.
      start: where the next stage starts: ``"solution"`` (default) — the inner optimizer's own final
        point (:meth:`solution`: a hill climber's centre), as Kawai et al. start each stage "from
        the previous stage's solution"; ``"best"`` — the best point evaluated so far (on a tie, the
        first in ask order), which can leave the climber's path.

    Evaluations are counted over all stages; a candidate that ties collapse onto an earlier one of
    the same batch is masked (not counted), and so is a tied candidate that a memory inside
    ``inner`` (:func:`with_memory`, :class:`~mjxgait.optim.HillClimb`) holds: the memory outlives
    the stages. The search dimension stays ``space.dim`` throughout.
    """
    check_composable(inner)
    groups, order = _coordinates(groups), _coordinates(order)
    if space is not None:
        groups, order = _resolve(groups, space), _resolve(order, space)
    if not groups or any(len(g) < 2 for g in groups):
        raise ValueError(f"freeze_and_release needs groups of at least two coordinates, got {groups}")
    members = [c for g in groups for c in g]
    if len(set(members)) != len(members):
        raise ValueError(f"freeze_and_release: a coordinate is in two groups (or twice in one): {groups}")
    grouped = set(members)
    for g in order:
        for c in g:
            if c not in grouped:
                raise ValueError(f"freeze_and_release: {c!r} in order is not in any group {groups}")
    if stage_iterations is not None:
        stage_iterations = check_int("stage_iterations", stage_iterations, 1)
    if start not in ("solution", "best"):
        raise ValueError(f"freeze_and_release start must be 'solution' or 'best', got {start!r}")
    return FreezeRelease(inner, groups, order, stage_iterations, start)


# --- an evaluation budget ----------------------------------------------------------------------
@chex.dataclass(frozen=True)
class BudgetState(WrapperState):
    inner: Any
    used: jax.Array  # () int32 counted evaluations so far (never above the budget)


@dataclasses.dataclass(frozen=True, eq=False)
class Budget(Wrapper):
    """See :func:`with_budget`."""

    inner: Any
    budget: int

    def init(self, key, space, params, x0=None) -> BudgetState:
        return BudgetState(inner=self.inner.init(key, space, params, x0), used=jnp.zeros((), jnp.int32))

    def ask(self, key, state, params):
        ask, inner = self.inner.ask(key, state.inner, params)
        # candidates count in index order: those past the budget are evaluated but not counted
        within = jnp.cumsum(ask.mask.astype(jnp.int32)) <= self.budget - state.used
        return ask.replace(mask=ask.mask & within), state.replace(inner=inner)

    def tell(self, key, state, ask, fitness, params):
        inner, metrics = self.inner.tell(key, state.inner, ask, fitness, params)
        return state.replace(inner=inner, used=state.used + jnp.sum(ask.mask).astype(jnp.int32)), metrics

    def done(self, state, params):
        return (state.used >= self.budget) | self.inner.done(state.inner, params)


def with_budget(inner, budget: int) -> Budget:
    """``inner`` that counts at most ``budget`` evaluations and is done when it has: candidates are
    counted in the order asked, so the loop's best-ever record is the best of exactly the first
    ``budget`` counted evaluations (a population that crosses the budget has its tail evaluated but
    neither counted nor able to become the best). What :func:`mjxgait.study.compare` scores every
    method with."""
    check_composable(inner)
    return Budget(inner, check_int("budget", budget, 1))


# --- every candidate in the metrics ----------------------------------------------------------------
@chex.dataclass(frozen=True)
class CandidatesState(WrapperState):
    inner: Any


@chex.dataclass(frozen=True)
class CandidatesMetrics:
    """The inner optimizer's metrics with every told candidate: ``candidates_x`` (n, D) and
    ``candidates_f`` (n,), the fitness the optimizer was told (a blown-up walk: its sanitised score)."""

    mean: jax.Array
    best_half_mean: jax.Array
    candidates_x: jax.Array
    candidates_f: jax.Array
    inner: Any


@dataclasses.dataclass(frozen=True, eq=False)
class Candidates(Wrapper):
    """See :func:`with_candidates`."""

    inner: Any

    def init(self, key, space, params, x0=None) -> CandidatesState:
        return CandidatesState(inner=self.inner.init(key, space, params, x0))

    def tell(self, key, state, ask, fitness, params):
        inner, m = self.inner.tell(key, state.inner, ask, fitness, params)
        return state.replace(inner=inner), CandidatesMetrics(mean=m.mean, best_half_mean=m.best_half_mean,
                                                             candidates_x=ask.x, candidates_f=fitness, inner=m)


def with_candidates(inner) -> Candidates:
    """``inner`` unchanged, its metrics extended by every told candidate and its fitness
    (:class:`CandidatesMetrics`): the run's history then holds every evaluation, (seeds, iterations,
    n, D) and (seeds, iterations, n) (``history.npz``'s ``metrics.candidates_x`` / ``_f``)."""
    check_composable(inner)
    return Candidates(inner)
