"""Particle swarm optimisation: basic, inertia/adaptive (rong2009), SPSO-2006 (niehaus2007) and the
modified PSO of kawai.

One synchronous update per iteration (rong2009 §4.3: pbest and gbest are updated after the whole
swarm is evaluated; gbest is the best pbest). For particle i and component d (rong2009 eq. 4)::

    v_id <- w(k) v_id + c1 r1_id (pbest_id - x_id) + c2 r2_id (lbest_id - x_id)
    v_id <- clip(v_id, -Vmax_d, Vmax_d)                       (eq. 2, when vmax_fraction is set)
    x_id <- x_id + v_id                                        (eq. 3)

with fresh ``r1, r2 ~ U(0, 1)`` for every particle *and every component* (rong2009 §2.1 insists on
it), ``lbest`` the best pbest among the particle's informants (all particles for the "full"
topology, so ``lbest = gbest``) and ``w(k)`` the inertia at iteration k. ``w = 1`` gives the basic
PSO of eq. 1. SPSO-2006 draws ``U(0, c)``, i.e. the same with ``c1 = c2 = c``.

Boundary handling (SPSO-2006 confinement, used by every preset): a component that leaves
``[lower, upper]`` is clamped to the bound and its velocity set to zero.

Iteration 0 evaluates the initial swarm; the move that produces the swarm of iteration k >= 1 uses
``w(k)``. Topologies:

* ``"full"`` — every particle informs every other (gbest PSO);
* ``"ring"`` — particle j is informed by j-1, j, j+1;
* ``"k_random"`` — SPSO-2006: each particle informs itself and K random particles; the links are
  re-drawn after an iteration in which the best fitness did not improve.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable

import chex
import jax
import jax.numpy as jnp
import numpy as np

from mjxgait.optim import schedules as schedules_lib
from mjxgait.space import ParamSpace

TOPOLOGIES = ("full", "ring", "k_random")
INIT_VELOCITIES = ("half_range", "spso2006", "zero")


@chex.dataclass(frozen=True)
class PSOState:
    x: jax.Array  # (n, D) current positions (the ones the next tell scores)
    v: jax.Array  # (n, D) velocities
    pbest_x: jax.Array  # (n, D)
    pbest_f: jax.Array  # (n,)  -inf before the first tell
    links: jax.Array  # (n, n) bool, links[i, j]: particle i informs particle j
    iteration: jax.Array  # () int32, number of tells so far
    evaluations: jax.Array  # () int32
    stall: jax.Array  # () int32, consecutive tells without improving the best
    improved: jax.Array  # () bool, did the last tell improve the best
    lower: jax.Array  # (D,)
    upper: jax.Array  # (D,)
    vmax: jax.Array  # (D,)  +inf when unbounded


@dataclasses.dataclass(frozen=True, eq=False)
class PSO:
    """A particle swarm.

    Args:
      swarm_size: particles N; ``None`` chooses SPSO-2006's ``10 + floor(2 sqrt(D))`` at ``init``.
      inertia: a float ``w`` or a schedule ``k -> w`` (e.g. ``schedules.rong2009_eq7``).
      c1, c2: cognitive and social acceleration factors.
      vmax_fraction: ``|v_d| <= vmax_fraction * (upper_d - lower_d)`` (rong2009 §4.1: 1/4);
        ``None`` for no velocity clamp (SPSO-2006).
      topology: ``"full"``, ``"ring"`` or ``"k_random"`` (with ``k`` informants).
      init_velocity: ``"half_range"`` (uniform in a range half the parameter's width, rong2009
        §4.1), ``"spso2006"`` (``(U(lower, upper) - x) / 2``) or ``"zero"``.
      x0, init_std: if ``x0`` is given, initial positions are ``N(x0, init_std^2)`` clipped to the
        bounds (kawai) instead of uniform in the initial range.
      social_self: if False, a particle that is its own best informant drops the social term
        (SPSO-2006).
      patience: if set, ``done`` once the best fitness has not improved for this many iterations
        (kawai: 3).
    """

    swarm_size: int | None = 10
    inertia: float | Callable = 1.0
    c1: float = 2.0
    c2: float = 2.0
    vmax_fraction: float | None = 0.25
    topology: str = "full"
    k: int = 3
    init_velocity: str = "half_range"
    x0: np.ndarray | None = None
    init_std: float = 1.0
    social_self: bool = True
    patience: int | None = None

    def __post_init__(self):
        if self.swarm_size is not None and int(self.swarm_size) < 2:
            raise ValueError(f"PSO needs swarm_size >= 2, got {self.swarm_size}")
        if self.topology not in TOPOLOGIES:
            raise ValueError(f"unknown topology {self.topology!r}; choose from {TOPOLOGIES}")
        if self.init_velocity not in INIT_VELOCITIES:
            raise ValueError(f"unknown init_velocity {self.init_velocity!r}; choose from {INIT_VELOCITIES}")
        if self.vmax_fraction is not None and not self.vmax_fraction > 0:
            raise ValueError(f"vmax_fraction must be positive or None, got {self.vmax_fraction}")
        if self.topology == "k_random" and int(self.k) < 1:
            raise ValueError(f"k_random needs k >= 1, got {self.k}")
        if self.patience is not None and int(self.patience) < 1:
            raise ValueError(f"patience must be >= 1, got {self.patience}")
        if not callable(self.inertia) and not math.isfinite(float(self.inertia)):
            raise ValueError(f"inertia must be finite, got {self.inertia}")

    # --- presets --------------------------------------------------------------------------------
    @classmethod
    def rong2009(cls, schedule: str | Callable = "eq7", swarm_size: int = 10) -> "PSO":
        """APSO of rong2009: N = 10, c1 = c2 = 2, Vmax = range/4, inertia eq. 7 or eq. 8,
        uniform initial positions, initial velocities uniform in half the range, gbest topology."""
        if isinstance(schedule, str):
            if schedule not in schedules_lib.SCHEDULES:
                raise ValueError(f"unknown rong2009 schedule {schedule!r}; choose 'eq7' or 'eq8'")
            schedule = schedules_lib.SCHEDULES[schedule]
        return cls(swarm_size=swarm_size, inertia=schedule, c1=2.0, c2=2.0, vmax_fraction=0.25,
                   topology="full", init_velocity="half_range")

    @classmethod
    def spso2006(cls, swarm_size: int | None = None, topology: str = "full", k: int = 3) -> "PSO":
        """Standard PSO 2006 (Clerc; niehaus2007 §III): w = 1/(2 ln 2), c = 0.5 + ln 2,
        v0 = (U(min, max) - x0)/2, no velocity clamp, clamp-and-zero confinement, swarm size
        10 + floor(2 sqrt(D)) by default."""
        w = 1.0 / (2.0 * math.log(2.0))
        c = 0.5 + math.log(2.0)
        return cls(swarm_size=swarm_size, inertia=w, c1=c, c2=c, vmax_fraction=None, topology=topology,
                   k=k, init_velocity="spso2006", social_self=False)

    @classmethod
    def kawai(cls, x0, variance: float = 3.0, swarm_size: int = 8) -> "PSO":
        """The modified PSO of kawai: particles from N(x0, variance), w = c_p = c_g = 0.5,
        v_max = 0.25 x range, zero initial velocity (the paper gives none), done when gbest is
        unchanged for 3 iterations."""
        return cls(swarm_size=swarm_size, inertia=0.5, c1=0.5, c2=0.5, vmax_fraction=0.25, topology="full",
                   init_velocity="zero", x0=np.asarray(x0, np.float32), init_std=math.sqrt(variance),
                   patience=3)

    # --- protocol -------------------------------------------------------------------------------
    @property
    def population_size(self) -> int | None:
        return None if self.swarm_size is None else int(self.swarm_size)

    def resolved_swarm_size(self, dim: int) -> int:
        if self.swarm_size is not None:
            return int(self.swarm_size)
        return 10 + int(math.floor(2.0 * math.sqrt(dim)))

    def _w(self, k):
        if callable(self.inertia):
            return jnp.asarray(self.inertia(k), jnp.float32)
        return jnp.asarray(self.inertia, jnp.float32)

    def _links(self, key, n):
        eye = jnp.eye(n, dtype=bool)
        if self.topology == "full":
            return jnp.ones((n, n), bool)
        if self.topology == "ring":
            return eye | jnp.roll(eye, 1, axis=1) | jnp.roll(eye, -1, axis=1)
        targets = jax.random.randint(key, (n, int(self.k)), 0, n)
        return eye | jnp.any(jax.nn.one_hot(targets, n, dtype=bool), axis=1)

    def init(self, key: jax.Array, space: ParamSpace) -> PSOState:
        n, d = self.resolved_swarm_size(space.dim), space.dim
        lower = jnp.asarray(space.lower, jnp.float32)
        upper = jnp.asarray(space.upper, jnp.float32)
        k_x, k_v, k_l = jax.random.split(key, 3)
        if self.x0 is not None:
            x0 = jnp.broadcast_to(jnp.asarray(self.x0, jnp.float32), (d,))
            x = x0 + self.init_std * jax.random.normal(k_x, (n, d))
            x = jnp.clip(x, lower, upper)
        else:
            x = jax.random.uniform(k_x, (n, d), minval=jnp.asarray(space.init_lower, jnp.float32),
                                   maxval=jnp.asarray(space.init_upper, jnp.float32))
        width = upper - lower
        if self.init_velocity == "half_range":
            v = jax.random.uniform(k_v, (n, d), minval=-width / 4, maxval=width / 4)
        elif self.init_velocity == "spso2006":
            v = (jax.random.uniform(k_v, (n, d), minval=lower, maxval=upper) - x) / 2
        else:
            v = jnp.zeros((n, d))
        vmax = jnp.full((d,), jnp.inf) if self.vmax_fraction is None else self.vmax_fraction * width
        v = jnp.clip(v, -vmax, vmax)
        return PSOState(
            x=x, v=v, pbest_x=x, pbest_f=jnp.full((n,), -jnp.inf), links=self._links(k_l, n),
            iteration=jnp.zeros((), jnp.int32), evaluations=jnp.zeros((), jnp.int32),
            stall=jnp.zeros((), jnp.int32), improved=jnp.ones((), bool),
            lower=lower, upper=upper, vmax=vmax,
        )

    def informant_best(self, state: PSOState) -> jax.Array:
        """(n,) index of each particle's best informant (by pbest fitness)."""
        scores = jnp.where(state.links, state.pbest_f[:, None], -jnp.inf)
        return jnp.argmax(scores, axis=0)

    def ask(self, key: jax.Array, state: PSOState) -> tuple[jax.Array, PSOState]:
        n, d = state.x.shape
        k_r, k_l = jax.random.split(key)
        if self.topology == "k_random":
            links = jnp.where(state.improved, state.links, self._links(k_l, n))
            state = state.replace(links=links)
        g = self.informant_best(state)
        r1, r2 = jax.random.uniform(k_r, (2, n, d))
        social = self.c2 * r2 * (state.pbest_x[g] - state.x)
        if not self.social_self:
            social = jnp.where((g != jnp.arange(n))[:, None], social, 0.0)
        v = self._w(state.iteration) * state.v + self.c1 * r1 * (state.pbest_x - state.x) + social
        v = jnp.clip(v, -state.vmax, state.vmax)
        x = state.x + v
        out = (x < state.lower) | (x > state.upper)
        x = jnp.clip(x, state.lower, state.upper)
        v = jnp.where(out, 0.0, v)
        first = state.iteration == 0  # the initial swarm is evaluated as drawn
        x = jnp.where(first, state.x, x)
        v = jnp.where(first, state.v, v)
        return x, state.replace(x=x, v=v)

    def tell(self, state: PSOState, x: jax.Array, fitness: jax.Array) -> PSOState:
        fitness = jnp.asarray(fitness, jnp.float32)
        better = fitness > state.pbest_f
        pbest_f = jnp.where(better, fitness, state.pbest_f)
        pbest_x = jnp.where(better[:, None], x, state.pbest_x)
        improved = jnp.max(pbest_f) > jnp.max(state.pbest_f)
        return state.replace(
            x=x, pbest_x=pbest_x, pbest_f=pbest_f, improved=improved,
            stall=jnp.where(improved, 0, state.stall + 1).astype(jnp.int32),
            iteration=state.iteration + 1, evaluations=state.evaluations + x.shape[0],
        )

    def best(self, state: PSOState) -> tuple[jax.Array, jax.Array]:
        i = jnp.argmax(state.pbest_f)
        return state.pbest_x[i], state.pbest_f[i]

    def done(self, state: PSOState) -> jax.Array:
        if self.patience is None:
            return jnp.zeros((), bool)
        return state.stall >= int(self.patience)
