"""Hill climbing on a lattice, with a memory of the points evaluated before (Kawai et al. §2.2, §4).

Kawai et al., "Throwing Skill Optimization through Synchronization and Desynchronization of Degree
of Freedom" (RoboCup 2012), §2.2 "Hill Climbing": *an initial value is selected and evaluated; all
neighbours of it are evaluated and the highest-scoring one becomes the next centre; repeat until no
higher score is found.* §4: *one iteration needs 26 evaluations in three-dimensional space; we do
not count the evaluations of the parameters where the robot once searched.*

One iteration asks for the centre and its neighbours on the lattice ``centre + step * k``:

* ``neighbourhood="full"``: every offset in ``{-1, 0, +1}^D`` (3^D candidates: the centre and its
  3^D - 1 neighbours, 26 in 3-D);
* ``neighbourhood="axis"``: the centre and ``centre +- step e_d`` (2 D + 1 candidates), for large D.

Candidates are clipped to the box. ``ask.mask`` is False for a candidate that is in the memory
(evaluated at an earlier iteration, or an earlier stage of :func:`~mjxgait.optim.wrappers.
freeze_and_release`) or that repeats an earlier candidate of the same batch (clipping, ties): such
a point is not counted, so ``result.evaluations`` is the number of **distinct** points evaluated.
The batch has a static shape, so the simulator still computes those rows; ``tell`` discards their
fitness and uses the remembered one (with trial noise a point keeps its first score, as a table of
real trials would).

``tell`` moves the centre to the best neighbour if it is **strictly** better than the centre and
is ``done`` otherwise (a local optimum of the lattice). The first iteration scores the initial
value together with its neighbours (the same count as the paper's "evaluate it, then its
neighbours").

Memory: the ring buffer of :mod:`mjxgait.optim.memory` (the one
:func:`~mjxgait.optim.wrappers.with_memory` adds to any optimizer), built in with ``memory`` points
(static capacity, default 1024; ``memory=0``: none, e.g. to compose ``with_memory(HillClimb(...,
memory=0))``). When more than ``memory`` distinct points have been evaluated, the oldest are
forgotten (and would be counted again); Kawai et al.'s timing space has 8^3 = 512 points, so the
default never forgets there. Points are equal when every coordinate differs by less than
``1e-3 * step``. The memory outlives :meth:`reset` (restarts, freeze-and-release stages).
"""

from __future__ import annotations

import math
import dataclasses
import itertools

import chex
import jax
import jax.numpy as jnp
import numpy as np

from mjxgait.optim import memory as mem_
from mjxgait.optim.base import PARAM_RANGES
from mjxgait.optim.base import (Ask, PopulationMetrics, Record, Strategy, check_choice, check_int, check_positive,
                                fresh_record)

NEIGHBOURHOODS = ("full", "axis")


@chex.dataclass(frozen=True)
class HillClimbParams:
    step: jax.Array  # () lattice step in the parameters' units (1 for integer timings)


PARAM_RANGES[HillClimbParams] = {"step": (0.0, math.inf, True)}


@chex.dataclass(frozen=True)
class HillClimbState(Record):
    centre: jax.Array  # (D,) current centre
    centre_f: jax.Array  # () its fitness (-inf before the first tell)
    memory: mem_.Memory | None  # the points evaluated so far (None with memory=0)
    moves: jax.Array  # () int32, centre moves so far
    stopped: jax.Array  # () bool, no neighbour was strictly better: a local optimum
    iteration: jax.Array  # () int32


@chex.dataclass(frozen=True)
class HillClimbMetrics(PopulationMetrics):
    centre_f: jax.Array  # () fitness of the centre after this tell
    moved: jax.Array  # () bool


def _offsets(dim: int, neighbourhood: str) -> np.ndarray:
    """(n, D) integer offsets; row ``n // 2`` (full) or row 0 (axis) is the centre."""
    if neighbourhood == "full":
        return np.array(list(itertools.product((-1, 0, 1), repeat=dim)), np.float64)
    eye = np.eye(dim)
    return np.concatenate([np.zeros((1, dim)), -eye, eye])


@dataclasses.dataclass(frozen=True, eq=False)
class HillClimb(Strategy):
    """Lattice hill climbing with a visited-point memory (Kawai et al. 2012, §2.2).

    Args:
      dim: search dimension D (the population size depends on it: 3^D or 2 D + 1).
      neighbourhood: ``"full"`` (3^D - 1 neighbours) or ``"axis"`` (2 D neighbours).
      step: lattice step (a param, sweepable); 1 for integer parameters.
      memory: capacity of the visited-point ring buffer (>= population size), or 0 for none.
      integer: round a random initial centre to the lattice ``lower + k * step`` (use for integer
        spaces started without ``x0``; a given ``x0`` is used as is, clipped to the box).
    """

    dim: int
    neighbourhood: str = "full"
    step: float = 1.0
    memory: int = 1024
    integer: bool = False

    Metrics = HillClimbMetrics

    def __post_init__(self):
        check_int("HillClimb dim", self.dim, 1)
        check_choice("HillClimb neighbourhood", self.neighbourhood, NEIGHBOURHOODS)
        if self.neighbourhood == "full" and 3 ** int(self.dim) > 6561:
            raise ValueError(f"HillClimb: the full neighbourhood of dim={self.dim} has 3^{self.dim} points; "
                             "use neighbourhood='axis'")
        check_positive("HillClimb step", self.step)
        if check_int("HillClimb memory", self.memory, 0) and self.memory < self.population_size:
            raise ValueError(f"HillClimb memory must be 0 or an integer >= population_size ({self.population_size}), "
                             f"got {self.memory!r}")

    @property
    def population_size(self) -> int:
        return 3 ** int(self.dim) if self.neighbourhood == "full" else 2 * int(self.dim) + 1

    @property
    def centre_index(self) -> int:
        return self.population_size // 2 if self.neighbourhood == "full" else 0

    @property
    def default_params(self) -> HillClimbParams:
        return HillClimbParams(step=jnp.asarray(self.step, jnp.float32))

    def _init(self, key, box, params, x0) -> HillClimbState:
        d = box.lower.shape[0]
        if d != self.dim:
            raise ValueError(f"HillClimb was built for dim={self.dim}, the space has {d} coordinates")
        dtype = box.lower.dtype
        if x0 is None:
            c = jax.random.uniform(key, (d,), dtype, minval=box.init_lower, maxval=box.init_upper)
            if self.integer:
                step = params.step.astype(dtype)
                c = box.lower + jnp.round((c - box.lower) / step) * step
        else:
            c = x0.astype(dtype)
        memory = mem_.empty(int(self.memory), d, dtype) if self.memory else None
        return HillClimbState(centre=jnp.clip(c, box.lower, box.upper), centre_f=jnp.asarray(-jnp.inf, dtype),
                              memory=memory, moves=jnp.zeros((), jnp.int32), stopped=jnp.zeros((), bool),
                              iteration=jnp.zeros((), jnp.int32), **fresh_record(box))

    # --- memory ---------------------------------------------------------------------------------
    def _tol(self, x, params):
        return 1e-3 * params.step.astype(x.dtype)

    def seen(self, state: HillClimbState, x: jax.Array, params=None) -> jax.Array:
        """(n,) bool: which points of ``x`` (n, D) were evaluated before (are in the memory). Wrappers
        that change the asked points (freeze-and-release ties) use it to re-mask them."""
        if state.memory is None:
            return jnp.zeros(x.shape[:1], bool)
        params = self.default_params if params is None else params
        return mem_.seen(state.memory, x, self._tol(x, params))

    def _persist(self, fresh: HillClimbState, old: HillClimbState) -> HillClimbState:
        """A restarted climber keeps the record and the memory: points evaluated before (an earlier
        run or stage) are neither re-evaluated nor counted again."""
        return super()._persist(fresh, old).replace(memory=old.memory)

    # --- the inner step -------------------------------------------------------------------------
    def _ask(self, key, state, params):
        del key
        b = state.bounds
        off = jnp.asarray(_offsets(self.dim, self.neighbourhood), state.centre.dtype)
        # clipped here, not only by Strategy.ask: the repeats a clip makes are masked below
        x = jnp.clip(state.centre + params.step.astype(off.dtype) * off, b.lower, b.upper)
        tol = self._tol(x, params)
        if state.memory is None:
            same = jnp.all(jnp.abs(x[:, None, :] - x[None, :, :]) < tol, axis=-1)
            mask = ~jnp.any(jnp.tril(same, k=-1), axis=1)
        else:
            mask = mem_.new_points(state.memory, x, jnp.ones(x.shape[:1], bool), tol)
        return Ask(x=x, mask=mask), state

    def _tell(self, key, state, ask, fitness, params):
        del key
        n = ask.x.shape[0]
        memory, f = state.memory, fitness
        if memory is not None:  # every candidate's score: the remembered (first) one
            memory, f = mem_.remember(memory, ask.x, fitness, ask.mask, self._tol(ask.x, params))
        ci = self.centre_index
        centre_f = f[ci]
        nb = jnp.where(jnp.arange(n) == ci, -jnp.inf, f)
        j = jnp.argmax(nb)
        moved = nb[j] > centre_f
        centre = jnp.where(moved, ask.x[j], ask.x[ci]).astype(state.centre.dtype)
        centre_f = jnp.where(moved, nb[j], centre_f)
        new = state.replace(memory=memory, centre=centre, centre_f=centre_f,
                            moves=state.moves + moved.astype(jnp.int32), stopped=~moved,
                            iteration=state.iteration + 1)
        return new, dict(centre_f=centre_f, moved=moved)

    def solution(self, state) -> jax.Array:
        """The climber's centre: a neighbour that only ties it does not move it (Kawai et al. §2.2:
        "move to the best, stop when none is better")."""
        return state.centre

    def done(self, state, params):
        del params
        return state.stopped
