"""The optimizer compositions the package promises and one compiled trajectory each, shared by the
optimizer tests (test_optim_contract, test_optim_properties, test_validity): a helper module, not a test
file, so no test imports another. Kept CPU-cheap: D = 3, populations <= 8, 5 iterations."""

import functools

import chex
import jax
import jax.numpy as jnp
import numpy as np
import pytest
from evosax.algorithms import CMA_ES, PSO as EvosaxPSO, DifferentialEvolution, SimpleGA

import mjxgait as mg
from mjxgait.optim import (PSO, HillClimb, PolicyGradient, SimulatedAnnealing, SteadyStateEA, StretchedSA,
                           freeze_and_release, from_evosax, restarts, with_budget, with_memory, with_patience)
from mjxgait.space import Bounds

SPACE = mg.ParamSpace(["a", "b", "c"], [-2.0, -1.0, 0.0], [2.0, 3.0, 5.0])
TARGET = jnp.array([1.5, -0.5, 4.0])
DIM, STEPS, SEEDS = 3, 5, 3


def _evosax(cls):
    return lambda: from_evosax(cls(population_size=6, solution=jnp.zeros(DIM)))


#: one small optimizer per family (population <= 8)
FAMILIES = {
    "pso": lambda: PSO(swarm_size=6, inertia=[(0, 1.2), (10, 1.0), (20, 0.15), (25, 0.0)]),
    "steady_state_ea": lambda: SteadyStateEA(population=6, batch=1),
    "simulated_annealing": lambda: SimulatedAnnealing(chains=5, steps=3, t0=5.0),
    "stretched_sa": lambda: StretchedSA(chains=5, steps=2, max_solutions=2, patience=1, t0=5.0, epsilon=0.5),
    "hillclimb": lambda: HillClimb(dim=DIM, neighbourhood="axis", step=0.5),
    "policy_gradient": lambda: PolicyGradient(perturbations=6),
    "evosax_cma_es": _evosax(CMA_ES),
    "evosax_pso": _evosax(EvosaxPSO),
    "evosax_de": _evosax(DifferentialEvolution),
    "evosax_simple_ga": _evosax(SimpleGA),
}
#: other variants of a family, bare only
VARIANTS = {
    "spso2007_k_random": lambda: PSO.spso2007(swarm_size=6),
    "spso2006_full": lambda: PSO.spso2006(swarm_size=6, topology="full"),
    "hillclimb_full_2x2x2": lambda: HillClimb(dim=DIM, step=2.0, memory=64),  # 27 candidates, clipped repeats
}
GROUPS, ORDER = [["a", "b", "c"]], ["a", "b"]
#: every wrapper, applied to every family (restarts over a patience so that a restart happens)
WRAPPERS = {
    "with_patience": lambda o: with_patience(o, 2),
    "restarts": lambda o: restarts(with_patience(o, 1), from_best=True),
    "with_memory": lambda o: with_memory(o, 64),
    "with_budget": lambda o: with_budget(o, 40),
    "freeze_and_release": lambda o: freeze_and_release(o, GROUPS, ORDER, stage_iterations=2),
}
_HC = lambda: HillClimb(dim=DIM, neighbourhood="axis", step=0.5, memory=0)  # noqa: E731 (memory from the wrapper)
NESTED = {
    "restarts(freeze_and_release(with_memory(hillclimb)))": lambda: restarts(
        freeze_and_release(with_memory(_HC(), 64), GROUPS, ORDER, space=SPACE)),
    "with_patience(restarts(with_memory(pso)))": lambda: with_patience(
        restarts(with_memory(FAMILIES["pso"](), 64), 2), 3),
    "freeze_and_release(restarts(with_patience(evosax_de)))": lambda: freeze_and_release(
        restarts(with_patience(FAMILIES["evosax_de"](), 1)), GROUPS, ORDER, stage_iterations=2),
    "with_memory(freeze_and_release(with_patience(policy_gradient)))": lambda: with_memory(
        freeze_and_release(with_patience(FAMILIES["policy_gradient"](), 1), GROUPS, [["a", "c"]]), 64),
}

COMPOSITIONS = {**FAMILIES, **VARIANTS, **NESTED}
COMPOSITIONS.update({f"{w}({f})": functools.partial(lambda w, f: WRAPPERS[w](FAMILIES[f]()), w, f)
                     for w in WRAPPERS for f in FAMILIES})
#: what runs in the real loop too
IN_THE_LOOP = sorted({**FAMILIES, **VARIANTS, **NESTED})
#: the fast tier's compositions: every family and variant bare, and the nested wrappers (each
#: wrapper over each family runs in ``make test-all``: one trajectory compile each, ~3 s on 2 cores)
FAST = set(FAMILIES) | set(VARIANTS) | set(NESTED)


def tiered(names):
    """``names`` as parameters, the ones outside :data:`FAST` marked slow."""
    return [n if n in FAST else pytest.param(n, marks=pytest.mark.slow) for n in names]


@functools.lru_cache(maxsize=None)
def optimizer(name):
    """One optimizer object per composition (the compiled functions below key on it)."""
    return COMPOSITIONS[name]()


def landscape(x, centre, scale):
    return -jnp.sum(((x - centre) / scale) ** 2, axis=-1)


@chex.dataclass(frozen=True)
class Step:
    x: jax.Array  # (n, D) asked
    mask: jax.Array  # (n,)
    f: jax.Array  # (n,) told
    best_x: jax.Array  # (D,) opt.best after the tell
    best_f: jax.Array  # ()
    evaluations: jax.Array  # () state.evaluations after the tell
    mean: jax.Array  # () metrics.mean
    done: jax.Array  # () before the ask


@functools.lru_cache(maxsize=None)
def trajectory(name):
    """The compiled ``STEPS`` iterations of composition ``name`` in a box given as data (the
    optimizer is started on SPACE, then ``reset`` into the box): one compilation per composition,
    shared by every test and every hypothesis example."""
    opt = optimizer(name)
    params = opt.default_params

    @jax.jit
    def run(key, lower, width, centre, noise, nan_rate):
        lo = jnp.asarray(lower, jnp.float32)
        hi = lo + jnp.asarray(width, jnp.float32)
        box = Bounds(lower=lo, upper=hi, init_lower=lo, init_upper=hi)
        k_init, k_reset, k_run = jax.random.split(key, 3)
        state = opt.reset(k_reset, opt.init(k_init, SPACE, params), params, box=box)

        def step(state, k):
            k_ask, k_tell, k_f, k_nan = jax.random.split(k, 4)
            done = opt.done(state, params)
            ask, asked = opt.ask(k_ask, state, params)
            f = landscape(ask.x, centre, jnp.maximum(hi - lo, 1.0)) + noise * jax.random.normal(k_f, ask.mask.shape)
            f = jnp.where(jax.random.uniform(k_nan, f.shape) < nan_rate, jnp.nan, f)
            state, metrics = opt.tell(k_tell, asked, ask, f, params)
            bx, bf = opt.best(state)
            return state, Step(x=ask.x, mask=ask.mask, f=f, best_x=bx, best_f=bf, evaluations=state.evaluations,
                               mean=metrics.mean, done=done)

        return jax.lax.scan(step, state, jax.random.split(k_run, STEPS))[1]

    return run


def run_in_space(name, seed, nan_rate=0.2):
    """The trajectory in SPACE's own box on the noise-free landscape, NaN for ~20 % of the told values."""
    steps = trajectory(name)(jax.random.PRNGKey(seed), SPACE.lower, SPACE.upper - SPACE.lower, TARGET, 0.0, nan_rate)
    return jax.tree.map(np.asarray, steps)
