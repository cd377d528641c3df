"""Particle swarm optimisation: basic and inertia PSO, Standard PSO 2006 and 2007.

One synchronous update per iteration (Rong et al. 2009, "Quadruped gait optimisation with
adaptive PSO", §4.3: pbest and gbest are updated after the whole swarm is evaluated; gbest is the
best pbest). For particle i and component d (Rong et al. 2009, eq. 4)::

    v_id <- w(k) v_id + c1 r1_id (pbest_id - x_id) + c2 r2_id (lbest_id - x_id)
    v_id <- clip(v_id, -Vmax_d, Vmax_d)                       (eq. 2; Vmax = vmax_fraction x range)
    x_id <- x_id + v_id                                        (eq. 3)

with fresh ``r1, r2 ~ U(0, 1)`` for every particle *and every component* (§2.1 insists on it),
``lbest`` the best pbest among the particle's informants and ``w(k)`` the inertia at iteration k.
``w = 1`` is the basic PSO of eq. 1. Standard PSO 2006 (M. Clerc, "Standard PSO 2006", 2006; used by
Niehaus et al. 2007) draws ``U(0, c)``, i.e. the same with ``c1 = c2 = c``.

Boundary handling (SPSO-2006 confinement): a component that leaves ``[lower, upper]`` is clamped
to the bound and that component's velocity set to zero.

Iteration 0 evaluates the initial swarm; the move that produces the swarm of iteration k >= 1 uses
``w(k)``. Topologies:

* ``"full"`` — every particle informs every other: ``lbest = gbest`` (plain global-best PSO; this is
  what SPSO-2006 with the "full" neighbourhood is);
* ``"ring"`` — particle j is informed by j-1, j, j+1;
* ``"k_random"`` — SPSO-2006: each particle informs itself and K random particles; the links are
  re-drawn after an iteration in which the best fitness did not improve.

The social term when a particle is its own best informant (``lbest = pbest``): Clerc's 2006 C
program always adds it (``social_self=True``, :meth:`PSO.spso2006`); SPSO-2007 drops it
(``social_self=False``, :meth:`PSO.spso2007`).

Hyperparameters live in :class:`PSOParams` (a sweep over them is a ``vmap``); the inertia is a
piecewise-linear schedule through knots ``(inertia_k, inertia_w)`` (one knot = a constant; the
schedules of Rong et al. 2009 eq. 7 and 8 are exactly such polylines, see
:mod:`mjxgait.optim.schedules`).
"""

from __future__ import annotations

import dataclasses
import math
import numbers
from collections.abc import Callable, Sequence

import chex
import jax
import jax.numpy as jnp
import numpy as np

from mjxgait.optim.base import PARAM_RANGES
from mjxgait.optim.base import (Ask, PopulationMetrics, Record, Strategy, check_choice, check_int, check_nonneg,
                                fresh_record)

TOPOLOGIES = ("full", "ring", "k_random")
INIT_VELOCITIES = ("half_range", "spso2006", "zero")
INIT_POSITIONS = ("uniform", "normal")


@chex.dataclass(frozen=True)
class PSOParams:
    inertia_k: jax.Array  # (K,) knots of the inertia schedule: iteration index, increasing
    inertia_w: jax.Array  # (K,) inertia at the knots (linear in between, constant outside)
    c1: jax.Array  # () cognitive acceleration
    c2: jax.Array  # () social acceleration
    vmax_fraction: jax.Array  # () |v_d| <= vmax_fraction (upper_d - lower_d); inf: no clamp
    init_std: jax.Array  # () std of the normal initial swarm around x0 (init_positions="normal")


PARAM_RANGES[PSOParams] = {"c1": (0.0, math.inf, False), "c2": (0.0, math.inf, False), "vmax_fraction": (0.0, math.inf, True), "init_std": (0.0, math.inf, True), "inertia_k": (-math.inf, math.inf, False), "inertia_w": (-math.inf, math.inf, False)}


@chex.dataclass(frozen=True)
class PSOState(Record):
    x: jax.Array  # (n, D) current positions (the ones the next tell scores)
    v: jax.Array  # (n, D) velocities
    pbest_x: jax.Array  # (n, D)
    pbest_f: jax.Array  # (n,)  -inf before the first tell
    links: jax.Array  # (n, n) bool, links[i, j]: particle i informs particle j
    iteration: jax.Array  # () int32, number of tells so far
    improved: jax.Array  # () bool, did the last tell improve the best


@chex.dataclass(frozen=True)
class PSOMetrics(PopulationMetrics):
    # mean: swarm mean fitness (Rong et al. 2009, Fig. 3, red); best_half_mean: its better half (blue)
    inertia: jax.Array  # () w used for the move that produced this swarm


def _knots(inertia) -> tuple[np.ndarray, np.ndarray]:
    if isinstance(inertia, numbers.Real):
        pts = np.array([[0.0, float(inertia)]])
    else:
        pts = np.asarray(inertia, np.float64)
        if pts.ndim != 2 or pts.shape[1] != 2 or len(pts) < 1:
            raise ValueError("PSO inertia must be a number, a list of (k, w) knots or a callable k -> w")
        if np.any(np.diff(pts[:, 0]) <= 0):
            raise ValueError(f"PSO inertia knots need increasing k, got {pts[:, 0].tolist()}")
    if not np.all(np.isfinite(pts)):
        raise ValueError(f"PSO inertia must be finite, got {pts[:, 1].tolist()}")
    if np.any(pts[:, 1] < 0):
        raise ValueError(f"PSO inertia must be >= 0, got {pts[:, 1].tolist()}")
    return pts[:, 0], pts[:, 1]


@dataclasses.dataclass(frozen=True, eq=False)
class PSO(Strategy):
    """A particle swarm (static structure; the numbers are in :attr:`default_params`).

    Args:
      swarm_size: particles N (>= 2).
      inertia: a number ``w``, knots ``[(k0, w0), (k1, w1), ...]`` of a piecewise-linear schedule,
        or a callable ``k -> w`` (e.g. an inertia schedule of a paper; not sweepable: it is part of the
        static structure, and ``default_params.inertia_k`` / ``inertia_w`` are then unused zeros).
      c1, c2: cognitive and social acceleration factors (>= 0).
      vmax_fraction: ``|v_d| <= vmax_fraction * (upper_d - lower_d)`` (Rong et al. 2009, §4.1: 1/4);
        ``None`` for no velocity clamp (SPSO).
      topology: ``"full"``, ``"ring"`` or ``"k_random"`` (with ``k`` informants).
      init_velocity: ``"half_range"`` (uniform in a range half the parameter's width, Rong et al.
        2009, §4.1), ``"spso2006"`` (``(U(lower, upper) - x) / 2``) or ``"zero"``.
      init_positions: ``"uniform"`` (positions uniform in the initial range; a warm start ``x0`` replaces
        particle 0) or ``"normal"`` (``N(x0, init_std^2)`` clipped to the bounds, around the centre
        of the initial range without ``x0``; the modified PSO of Kawai et al. 2012).
      init_std: the std of ``init_positions="normal"``, in the parameters' units.
      social_self: keep the social term when a particle is its own best informant (SPSO-2006:
        True; SPSO-2007: False).
    """

    swarm_size: int = 10
    inertia: float | Sequence | Callable = 1.0
    c1: float = 2.0
    c2: float = 2.0
    vmax_fraction: float | None = 0.25
    topology: str = "full"
    k: int = 3
    init_velocity: str = "half_range"
    init_positions: str = "uniform"
    init_std: float = 1.0
    social_self: bool = True

    Metrics = PSOMetrics

    def __post_init__(self):
        check_int("PSO swarm_size", self.swarm_size, 2)
        check_choice("topology", self.topology, TOPOLOGIES)
        check_choice("init_velocity", self.init_velocity, INIT_VELOCITIES)
        check_choice("init_positions", self.init_positions, INIT_POSITIONS)
        if self.vmax_fraction is not None and not (check_nonneg("PSO vmax_fraction", self.vmax_fraction) > 0):
            raise ValueError(f"PSO vmax_fraction must be positive or None, got {self.vmax_fraction}")
        if self.topology == "k_random":
            check_int("PSO k", self.k, 1)
        for name in ("c1", "c2", "init_std"):
            check_nonneg(f"PSO {name}", getattr(self, name))
        if not callable(self.inertia):
            _knots(self.inertia)

    # --- standard variants ----------------------------------------------------------------------
    @staticmethod
    def spso_swarm_size(dim: int) -> int:
        """Clerc's SPSO-2006/2007 swarm size ``10 + floor(2 sqrt(D))``."""
        return 10 + int(math.floor(2.0 * math.sqrt(check_int("dim", dim, 1))))

    @classmethod
    def spso2006(cls, swarm_size: int | None = None, *, dim: int | None = None, topology: str = "k_random",
                 k: int = 3) -> "PSO":
        """Standard PSO 2006 (M. Clerc, 2006; Niehaus et al. 2007 §III): w = 1/(2 ln 2),
        c = 0.5 + ln 2, v0 = (U(min, max) - x0)/2, no velocity clamp, clamp-and-zero confinement,
        the social term always added. Swarm size ``swarm_size`` or ``10 + floor(2 sqrt(dim))``.
        Synchronous (the whole swarm moves, then the bests update); Clerc's program is asynchronous.
        ``topology="full"`` is plain global-best PSO."""
        if swarm_size is None:
            if dim is None:
                raise ValueError("spso2006 needs swarm_size or dim (Clerc's size is 10 + floor(2 sqrt(dim)))")
            swarm_size = cls.spso_swarm_size(dim)
        w = 1.0 / (2.0 * math.log(2.0))
        c = 0.5 + math.log(2.0)
        return cls(swarm_size=swarm_size, inertia=w, c1=c, c2=c, vmax_fraction=None, topology=topology,
                   k=k, init_velocity="spso2006", social_self=True)

    @classmethod
    def spso2007(cls, swarm_size: int | None = None, *, dim: int | None = None, topology: str = "k_random",
                 k: int = 3) -> "PSO":
        """SPSO-2006 with the 2007 rule: a particle that is its own best informant
        (``lbest = pbest``) drops the social term."""
        return dataclasses.replace(cls.spso2006(swarm_size, dim=dim, topology=topology, k=k), social_self=False)

    # --- the family's part ----------------------------------------------------------------------
    @property
    def population_size(self) -> int:
        return int(self.swarm_size)

    @property
    def default_params(self) -> PSOParams:
        # a callable inertia is part of the static structure: the knots are then unused placeholders
        # (finite, so that the params pass check_param_values and a checkpoint's fingerprint)
        ks, ws = (np.zeros(1), np.zeros(1)) if callable(self.inertia) else _knots(self.inertia)
        f = jnp.asarray
        vmax = np.inf if self.vmax_fraction is None else self.vmax_fraction
        return PSOParams(inertia_k=f(ks, jnp.float32), inertia_w=f(ws, jnp.float32), c1=f(self.c1, jnp.float32),
                         c2=f(self.c2, jnp.float32), vmax_fraction=f(vmax, jnp.float32),
                         init_std=f(self.init_std, jnp.float32))

    def inertia_at(self, k: jax.Array, params: PSOParams) -> jax.Array:
        """The inertia weight w(k) (float32 scalar)."""
        if callable(self.inertia):
            return jnp.asarray(self.inertia(k), jnp.float32)
        return jnp.interp(jnp.asarray(k, jnp.float32), params.inertia_k, params.inertia_w)

    def _links(self, key, n):
        eye = jnp.eye(n, dtype=bool)
        if self.topology == "full":
            return jnp.ones((n, n), bool)
        if self.topology == "ring":
            return eye | jnp.roll(eye, 1, axis=1) | jnp.roll(eye, -1, axis=1)
        targets = jax.random.randint(key, (n, int(self.k)), 0, n)
        return eye | jnp.any(jax.nn.one_hot(targets, n, dtype=bool), axis=1)

    def _init(self, key: jax.Array, b, params: PSOParams, x0: jax.Array | None) -> PSOState:
        n, d = self.population_size, b.lower.shape[0]
        dtype = b.lower.dtype
        k_x, k_v, k_l = jax.random.split(key, 3)
        if self.init_positions == "normal":
            centre = (b.init_lower + b.init_upper) / 2 if x0 is None else x0.astype(dtype)
            x = centre + params.init_std.astype(dtype) * jax.random.normal(k_x, (n, d), dtype)
        else:
            x = jax.random.uniform(k_x, (n, d), dtype, minval=b.init_lower, maxval=b.init_upper)
            if x0 is not None:
                x = x.at[0].set(x0.astype(dtype))
        x = jnp.clip(x, b.lower, b.upper)
        width = b.upper - b.lower
        if self.init_velocity == "half_range":
            v = jax.random.uniform(k_v, (n, d), dtype, minval=-width / 4, maxval=width / 4)
        elif self.init_velocity == "spso2006":
            v = (jax.random.uniform(k_v, (n, d), dtype, minval=b.lower, maxval=b.upper) - x) / 2
        else:
            v = jnp.zeros((n, d), dtype)
        vmax = params.vmax_fraction.astype(dtype) * width
        v = jnp.clip(v, -vmax, vmax)
        return PSOState(
            x=x, v=v, pbest_x=x, pbest_f=jnp.full((n,), -jnp.inf, dtype), links=self._links(k_l, n),
            iteration=jnp.zeros((), jnp.int32), improved=jnp.ones((), bool), **fresh_record(b),
        )

    def informant_best(self, state: PSOState) -> jax.Array:
        """(n,) index of each particle's best informant (by pbest fitness)."""
        if self.topology == "full":  # everyone informs everyone: the global best (no n x n search)
            return jnp.broadcast_to(jnp.argmax(state.pbest_f), state.pbest_f.shape)
        scores = jnp.where(state.links, state.pbest_f[:, None], -jnp.inf)
        return jnp.argmax(scores, axis=0)

    def _ask(self, key: jax.Array, state: PSOState, params: PSOParams) -> tuple[Ask, PSOState]:
        n, d = state.x.shape
        dtype = state.x.dtype
        b = state.bounds
        k_r, k_l = jax.random.split(key)
        if self.topology == "k_random":
            links = jnp.where(state.improved, state.links, self._links(k_l, n))
            state = state.replace(links=links)
        g = self.informant_best(state)
        r1, r2 = jax.random.uniform(k_r, (2, n, d), dtype)
        social = params.c2.astype(dtype) * r2 * (state.pbest_x[g] - state.x)
        if not self.social_self:
            social = jnp.where((g != jnp.arange(n))[:, None], social, 0.0)
        w = self.inertia_at(state.iteration, params).astype(dtype)
        v = w * state.v + params.c1.astype(dtype) * r1 * (state.pbest_x - state.x) + social
        vmax = params.vmax_fraction.astype(dtype) * (b.upper - b.lower)
        v = jnp.clip(v, -vmax, vmax)
        x = state.x + v
        out = (x < b.lower) | (x > b.upper)  # confinement: a clipped coordinate stops (its velocity is 0)
        x = jnp.clip(x, b.lower, b.upper)
        v = jnp.where(out, 0.0, v)
        first = state.iteration == 0  # the initial swarm is evaluated as drawn
        x = jnp.where(first, state.x, x)
        v = jnp.where(first, state.v, v)
        return Ask(x=x, mask=jnp.ones((n,), bool)), state.replace(x=x, v=v)

    def _tell(self, key: jax.Array, state: PSOState, ask: Ask, fitness: jax.Array, params: PSOParams):
        del key
        better = ask.mask & (fitness > state.pbest_f)
        pbest_f = jnp.where(better, fitness, state.pbest_f)
        pbest_x = jnp.where(better[:, None], ask.x, state.pbest_x)
        improved = jnp.max(pbest_f) > jnp.max(state.pbest_f)
        inertia = jnp.where(state.iteration == 0, jnp.nan, self.inertia_at(state.iteration, params))
        new = state.replace(x=ask.x.astype(state.x.dtype), pbest_x=pbest_x.astype(state.pbest_x.dtype),
                            pbest_f=pbest_f, improved=improved, iteration=state.iteration + 1)
        return new, dict(inertia=inertia)
