"""The steady-state evolutionary algorithm of Hornby et al. (2005), "Autonomous evolution of dynamic
gaits with two quadruped robots", IEEE Trans. Robotics 21(3), §II-D.

One *step* of the paper (``batch=1``), on a population of P = 30 evaluated individuals:

* with probability ``p_mutation`` = 0.5, **mutation**: two individuals are drawn at random (without
  replacement); the fitter is the parent, its child replaces the other. The child copies the
  parent and perturbs k genes (k uniform in 1 ... 8, genes drawn without replacement):
  ``c_i = p_i + delta_i m_i``, ``delta_i ~ U(-1, 1)``, ``m_i`` = 5 % of gene i's *initial* range;
* otherwise **recombination**: three individuals are drawn; the two fitter are the parents p1
  (best) and p2, the child ``c_i = p1_i + alpha_i (p1_i - p2_i)``, ``alpha_i ~ U(-1, 1)`` per gene,
  replaces the least fit of the three;
* **replacement only by a better child** (our reading of §II-D): the child takes the slot only if its
  fitness is strictly higher than the fitness of the individual it would replace. The paper's operator
  text says the offspring "replaces" the tournament's loser outright; its age paragraph adds "since an
  individual is only replaced by another one with a higher fitness, this re-evaluation ... is the only
  way in which the best fitness in the population can decrease", which we read as a replacement rule
  (under the other reading, an unconditional replacement of the loser, the best also never drops
  except by re-evaluation, since the loser is never the best);
* **age** = number of times used as a parent; a parent whose age reaches ``reeval_age`` = 4 is
  re-evaluated (its stored fitness is replaced by the new score) and its age reset to 0.

Offspring may leave the *initial* range (several of the paper's best values do) but are clipped to
the space's bounds.

Static shapes. Each iteration asks for ``population_size = batch + reeval_slots`` candidates: slots
``[0, batch)`` hold the children of ``batch`` steps, the other ``reeval_slots`` (default
``2 * batch``) the individuals *due* for re-evaluation: age (after this iteration's parent uses) >=
``reeval_age``, oldest first, then lowest index; never an individual a child of this iteration may
replace. Unused slots are masked padding. Doing the tournament in ``ask`` makes the re-evaluation
exact: the replaced individual is never a parent of its own step, so evaluating the child and
re-evaluating the parents together is the same as the paper's child-then-re-evaluation order. With
the default ``2 * batch`` slots every parent that reaches ``reeval_age`` is re-evaluated in the same
iteration (a step has at most two parents): the paper's rule exactly. Fewer slots save simulations
(at ``batch = 10`` about 3-4 parents a iteration fall due, not 20): an individual left over waits for
a later iteration, still due, and may be used as a parent meanwhile.

``batch=B > 1`` (for the GPU) runs B steps per iteration on **disjoint** tournaments: one random
permutation of the population, step b drawing individuals ``perm[3b : 3b + 3]`` (the first two for a
mutation), so ``3 B <= P``. How it differs from B sequential steps: (a) a child made in this
iteration cannot be a parent or be replaced until the next iteration (B sequential steps could pick
it at once), (b) one individual cannot take part in two tournaments of an iteration (sequential
draws allow it, with probability ~ 3B^2/(2P) of some overlap), so the selection pressure per step is
the same but the information flow is delayed by up to B - 1 steps. ``tests/test_ssea.py`` checks on a
benchmark that batch=1 and batch=10 reach the same quality per evaluation within seed noise.

Initial population (§II-D): random individuals uniform in the initial range; one that falls is
replaced by another until P stand. Static form: during the *initial phase* every iteration draws
``population_size`` candidates; those with fitness ``> viable_min`` (params; ``-inf`` keeps every
finite draw) fill the empty slots in draw order; the phase ends when P stand, the draws after the
P-th standing one are discarded. ``state.draws`` is the paper's count (draws up to and including the
P-th standing one: 84 for the OPEN-R pace); all evaluations of the phase are counted in
``state.evaluations`` (they were run). Seeding (§V, "seeded by small perturbations of one good
individual"): with ``x0`` the first draw is ``x0`` itself and every other draw is
``x0 + U(-1, 1) * seed_scale * m`` per gene (m as in mutation), clipped to the bounds.

Budget after the fill (§III: "after 330 evaluations" of the pace, counted once its 84 initial draws had found 30
standing gaits): with ``post_fill_budget`` = E the run is :meth:`~SteadyStateEA.done` once E evaluations were
counted **after** the initial population stood complete (``state.evolved``: children and re-evaluations; the
draws of the initial phase, the discarded ones of its last iteration included, are not in it), so every seed
evolves E to E + ``population_size`` - 1 evaluations however long its fill took; the loop keeps its static
length and a done seed's state stays as it is (:mod:`mjxgait.loop`).
"""

from __future__ import annotations

import dataclasses
import math

import chex
import jax
import jax.numpy as jnp

from mjxgait.optim.base import PARAM_RANGES
from mjxgait.optim.base import (Ask, PopulationMetrics, Record, Strategy, check_int, check_real, fresh_record,
                                population_metrics)


@chex.dataclass(frozen=True)
class SSEAParams:
    p_mutation: jax.Array  # () probability that a step is a mutation (0.5)
    mutation_scale: jax.Array  # () m as a fraction of the initial range (0.05)
    max_genes: jax.Array  # () int32, a mutation perturbs 1 ... max_genes genes (8)
    reeval_age: jax.Array  # () int32, re-evaluate a parent at this age (4)
    viable_min: jax.Array  # () an initial draw stands when its fitness > viable_min
    seed_scale: jax.Array  # () seeding perturbation in units of m (1.0)


PARAM_RANGES[SSEAParams] = {"p_mutation": (0.0, 1.0, False), "mutation_scale": (0.0, math.inf, False), "max_genes": (1.0, math.inf, False), "reeval_age": (1.0, math.inf, False), "seed_scale": (0.0, math.inf, False)}


@chex.dataclass(frozen=True)
class SSEAState(Record):
    pop_x: jax.Array  # (P, D) population
    pop_f: jax.Array  # (P,) stored fitness, -inf in an empty slot
    age: jax.Array  # (P,) int32 times used as a parent since the last (re-)evaluation
    filled: jax.Array  # () int32 standing individuals so far (= P after the initial phase)
    draws: jax.Array  # () int32 initial draws up to the P-th standing one (the paper's 84)
    evolved: jax.Array  # () int32 evaluations counted after the initial population stood complete
    target: jax.Array  # (B,) int32 slot each pending child would replace
    parents: jax.Array  # (B, 2) int32 parents of each pending step (p2 = -1 for a mutation)
    reeval: jax.Array  # (R,) int32 individuals re-evaluated by the pending ask (-1: slot unused)
    mutation: jax.Array  # (B,) bool pending step is a mutation
    seeded: jax.Array  # () bool x0 given
    x0: jax.Array  # (D,) the seed (zeros without one)
    iteration: jax.Array  # () int32


@chex.dataclass(frozen=True)
class SSEAMetrics(PopulationMetrics):
    # mean, best_half_mean: of this iteration's counted evaluations (children, re-evaluations, draws)
    population_mean: jax.Array  # () population mean fitness after the tell (Fig. 4 "average"; standing only)
    population_best_half_mean: jax.Array  # () mean of the better half of the population
    best: jax.Array  # () best stored fitness in the population (Fig. 4 "best"; may drop on re-evaluation)
    filled: jax.Array  # () int32 standing individuals
    draws: jax.Array  # () int32 initial draws so far (paper's count once filled = P)
    replaced: jax.Array  # () int32 children that replaced an individual this iteration
    reevaluated: jax.Array  # () int32 parents re-evaluated this iteration


@dataclasses.dataclass(frozen=True, eq=False)
class SteadyStateEA(Strategy):
    """Hornby et al. (2005) §II-D steady-state EA (see the module docstring).

    Args:
      population: P (30 in the paper, >= 2; >= 3 when recombination can occur).
      batch: steps per iteration on disjoint tournaments (1 = the paper exactly; ``3 batch <= P``).
      reeval_slots: re-evaluations per iteration (default ``2 batch``: exact; fewer defer some).
      p_mutation, mutation_scale, max_genes, reeval_age, viable_min, seed_scale: the defaults of
        :attr:`default_params` (0.5, 0.05, 8, 4, -inf, 1.0).
      post_fill_budget: done once this many evaluations were counted after the fill (None: never done;
        see the module docstring).
    """

    population: int = 30
    batch: int = 1
    reeval_slots: int | None = None
    p_mutation: float = 0.5
    mutation_scale: float = 0.05
    max_genes: int = 8
    reeval_age: int = 4
    viable_min: float = -float("inf")
    seed_scale: float = 1.0
    post_fill_budget: int | None = None

    Metrics = SSEAMetrics

    def __post_init__(self):
        p = check_int("SteadyStateEA population", self.population, 2)
        b = check_int("SteadyStateEA batch", self.batch, 1)
        check_real("SteadyStateEA p_mutation", self.p_mutation, 0.0, 1.0)
        if self.p_mutation < 1.0 and p < 3:
            raise ValueError(f"SteadyStateEA population must be >= 3 for recombination, got {p}")
        if 3 * b > p:
            raise ValueError(f"SteadyStateEA batch must satisfy 3 * batch <= population (disjoint tournaments), "
                             f"got batch={b}, population={p}")
        if self.reeval_slots is not None:
            check_int("SteadyStateEA reeval_slots", self.reeval_slots, 1)
        check_real("SteadyStateEA mutation_scale", self.mutation_scale, 0.0, math.inf)
        check_int("SteadyStateEA max_genes", self.max_genes, 1)
        check_int("SteadyStateEA reeval_age", self.reeval_age, 1)
        check_real("SteadyStateEA viable_min", self.viable_min)
        check_real("SteadyStateEA seed_scale", self.seed_scale, 0.0, math.inf)
        if self.post_fill_budget is not None:
            check_int("SteadyStateEA post_fill_budget", self.post_fill_budget, 1)

    @property
    def slots(self) -> int:
        """Re-evaluation slots R per iteration."""
        return 2 * int(self.batch) if self.reeval_slots is None else int(self.reeval_slots)

    @property
    def population_size(self) -> int:
        return int(self.batch) + self.slots

    @property
    def default_params(self) -> SSEAParams:
        f = lambda v: jnp.asarray(v, jnp.float32)
        return SSEAParams(p_mutation=f(self.p_mutation), mutation_scale=f(self.mutation_scale),
                          max_genes=jnp.asarray(self.max_genes, jnp.int32),
                          reeval_age=jnp.asarray(self.reeval_age, jnp.int32), viable_min=f(self.viable_min),
                          seed_scale=f(self.seed_scale))

    # --- the family's part ----------------------------------------------------------------------
    def _init(self, key: jax.Array, b, params: SSEAParams, x0: jax.Array | None) -> SSEAState:
        del key, params
        d = b.lower.shape[0]
        p, nb = int(self.population), int(self.batch)
        dt = b.lower.dtype
        return SSEAState(pop_x=jnp.zeros((p, d), dt), pop_f=jnp.full((p,), -jnp.inf, dt),
                         age=jnp.zeros((p,), jnp.int32), filled=jnp.zeros((), jnp.int32),
                         draws=jnp.zeros((), jnp.int32), evolved=jnp.zeros((), jnp.int32), target=jnp.zeros((nb,), jnp.int32),
                         parents=jnp.full((nb, 2), -1, jnp.int32), mutation=jnp.zeros((nb,), bool),
                         reeval=jnp.full((self.slots,), -1, jnp.int32),
                         seeded=jnp.asarray(x0 is not None),
                         x0=jnp.zeros((d,), dt) if x0 is None else x0.astype(dt),
                         iteration=jnp.zeros((), jnp.int32), **fresh_record(b))

    def _m(self, state, params):
        return params.mutation_scale.astype(state.pop_x.dtype) * (state.bounds.init_upper - state.bounds.init_lower)

    def _initial_draws(self, key, state, params):
        b, n = state.bounds, self.population_size
        d = b.lower.shape[0]
        k_u, k_s = jax.random.split(key)
        rand = jax.random.uniform(k_u, (n, d), b.lower.dtype, b.init_lower, b.init_upper)
        delta = jax.random.uniform(k_s, (n, d), b.lower.dtype, -1.0, 1.0)
        seeded = state.x0 + delta * params.seed_scale.astype(b.lower.dtype) * self._m(state, params)
        first = (jnp.arange(n) == 0) & (state.iteration == 0)
        seeded = jnp.where(first[:, None], state.x0, seeded)
        return jnp.where(state.seeded, seeded, rand)  # confined to the box by Strategy.ask

    def _steps(self, key, state, params):
        """The B steps of one iteration: children (B, D), targets (B,), parents (B, 2), is-mutation (B,)."""
        pop_x, pop_f = state.pop_x, state.pop_f
        p, nb = int(self.population), int(self.batch)
        d = pop_x.shape[1]
        k_perm, k_op, k_k, k_genes, k_delta, k_alpha = jax.random.split(key, 6)
        perm = jax.random.permutation(k_perm, p)[: 3 * nb].reshape(nb, 3)  # disjoint tournaments
        mutation = jax.random.uniform(k_op, (nb,)) < params.p_mutation
        f3 = pop_f[perm]  # (B, 3)
        # mutation: tournament of the first two; ties go to the first drawn
        win2 = jnp.where(f3[:, 1] > f3[:, 0], 1, 0)
        m_parent = jnp.take_along_axis(perm, win2[:, None], 1)[:, 0]
        m_target = jnp.take_along_axis(perm, (1 - win2)[:, None], 1)[:, 0]
        # recombination: rank the three (stable: ties keep draw order)
        order = jnp.argsort(-f3, axis=1, stable=True)
        ranked = jnp.take_along_axis(perm, order, 1)  # (B, 3) best first
        r_p1, r_p2, r_target = ranked[:, 0], ranked[:, 1], ranked[:, 2]
        # mutation child: k ~ U{1..max_genes} (capped at D) genes drawn without replacement
        k = jax.random.randint(k_k, (nb,), 1, jnp.minimum(params.max_genes, d) + 1)
        gene_rank = jnp.argsort(jax.random.uniform(k_genes, (nb, d)), axis=1)  # random order of genes
        chosen = jnp.argsort(gene_rank, axis=1) < k[:, None]  # (B, D) the first k genes of that order
        delta = jax.random.uniform(k_delta, (nb, d), pop_x.dtype, -1.0, 1.0)
        m_child = pop_x[m_parent] + jnp.where(chosen, delta * self._m(state, params), 0.0)
        alpha = jax.random.uniform(k_alpha, (nb, d), pop_x.dtype, -1.0, 1.0)
        p1, p2 = pop_x[r_p1], pop_x[r_p2]
        r_child = p1 + alpha * (p1 - p2)
        child = jnp.where(mutation[:, None], m_child, r_child)  # confined to the box by Strategy.ask
        target = jnp.where(mutation, m_target, r_target)
        parents = jnp.stack([jnp.where(mutation, m_parent, r_p1), jnp.where(mutation, -1, r_p2)], axis=1)
        return child, target.astype(jnp.int32), parents.astype(jnp.int32), mutation

    def _aged(self, state, parents):
        """Ages after this iteration's parents are used once each."""
        flat = parents.reshape(-1)
        return state.age.at[jnp.where(flat >= 0, flat, int(self.population))].add(1, mode="drop")

    def _ask(self, key: jax.Array, state: SSEAState, params: SSEAParams) -> tuple[Ask, SSEAState]:
        k_init, k_step = jax.random.split(key)
        p, nb, r = int(self.population), int(self.batch), self.slots
        initial = state.filled < p
        child, target, parents, mutation = self._steps(k_step, state, params)
        # individuals due for re-evaluation (after this iteration's parent uses), oldest first
        age = self._aged(state, parents)
        idx = jnp.arange(p)
        is_target = jnp.zeros((p,), bool).at[target].set(True)
        due = (age >= params.reeval_age) & ~is_target
        priority = jnp.where(due, age * (p + 1) + (p - idx), -1)
        _, pick = jax.lax.top_k(priority, r)
        reeval = jnp.where(due[pick], pick, -1).astype(jnp.int32)
        evolve_x = jnp.concatenate([child, state.pop_x[jnp.maximum(reeval, 0)]], axis=0)
        evolve_mask = jnp.concatenate([jnp.ones((nb,), bool), reeval >= 0])
        x = jnp.where(initial, self._initial_draws(k_init, state, params), evolve_x)
        mask = jnp.where(initial, True, evolve_mask)
        pending = state.replace(target=target, parents=parents, mutation=mutation, reeval=reeval)
        return Ask(x=x, mask=mask), pending

    def _tell(self, key: jax.Array, state: SSEAState, ask: Ask, fitness: jax.Array, params: SSEAParams):
        del key
        p, nb = int(self.population), int(self.batch)
        initial = state.filled < p
        # --- initial phase: standing draws fill the empty slots in draw order
        stand = ask.mask & jnp.isfinite(fitness) & (fitness > params.viable_min.astype(fitness.dtype))
        rank = state.filled + jnp.cumsum(stand) - 1
        keep = stand & (rank < p)
        slot = jnp.where(keep, rank, p)  # p = out of range: dropped
        i_x = state.pop_x.at[slot].set(ask.x, mode="drop")
        i_f = state.pop_f.at[slot].set(fitness, mode="drop")
        i_filled = jnp.minimum(state.filled + jnp.sum(stand), p).astype(jnp.int32)
        need = p - state.filled
        last = jnp.argmax(jnp.cumsum(stand) >= need)  # index of the P-th standing draw
        i_draws = state.draws + jnp.where(i_filled >= p, last + 1, ask.x.shape[0]).astype(jnp.int32)
        # --- evolution: ages, re-evaluations, replacement only by a better child
        age = self._aged(state, state.parents)
        f_child, f_reeval = fitness[:nb], fitness[nb:]
        reeval = ask.mask[nb:] & (state.reeval >= 0)
        slot_r = jnp.where(reeval, state.reeval, p)
        e_f = state.pop_f.at[slot_r].set(f_reeval, mode="drop")
        age = age.at[slot_r].set(0, mode="drop")
        better = jnp.isfinite(f_child) & (f_child > state.pop_f[state.target])
        tgt = jnp.where(better, state.target, p)
        e_f = e_f.at[tgt].set(f_child, mode="drop")
        e_x = state.pop_x.at[tgt].set(ask.x[:nb], mode="drop")
        age = age.at[tgt].set(0, mode="drop")

        pop_x = jnp.where(initial, i_x, e_x)
        pop_f = jnp.where(initial, i_f, e_f)
        new = state.replace(
            pop_x=pop_x, pop_f=pop_f, age=jnp.where(initial, state.age, age),
            filled=jnp.where(initial, i_filled, state.filled), draws=jnp.where(initial, i_draws, state.draws),
            evolved=state.evolved + jnp.where(initial, 0, jnp.sum(ask.mask)).astype(jnp.int32),
            iteration=state.iteration + 1)
        stats = population_metrics(pop_f, jnp.isfinite(pop_f))
        return new, dict(population_mean=stats.mean, population_best_half_mean=stats.best_half_mean,
                         best=jnp.max(pop_f), filled=new.filled, draws=new.draws,
                         replaced=jnp.where(initial, 0, jnp.sum(better)).astype(jnp.int32),
                         reevaluated=jnp.where(initial, 0, jnp.sum(reeval)).astype(jnp.int32))

    def done(self, state: SSEAState, params) -> jax.Array:
        """True once ``post_fill_budget`` evaluations were counted after the fill (never without one)."""
        del params
        if self.post_fill_budget is None:
            return jnp.zeros((), bool)
        return state.evolved >= int(self.post_fill_budget)

    def population_best(self, state: SSEAState) -> tuple[jax.Array, jax.Array]:
        """The best *stored* individual (its stored fitness may drop on re-evaluation); :meth:`best`
        is the best evaluation ever told."""
        i = jnp.argmax(state.pop_f)
        return state.pop_x[i], state.pop_f[i]
