"""The optimisation loop: ``ask -> evaluate -> tell`` as one compiled ``lax.scan``.

:func:`run` optimises once; :func:`run_seeds` runs many independent optimisations (one per PRNG
key) at once. Both compile one function: the scan over iterations whose body evaluates the whole
population (of every seed) in one batched call. ``run(problem, opt, key=k)`` follows the same
random numbers as row ``i`` of ``run_seeds`` whose ``i``-th key is ``k``; the fitness values agree
up to floating-point rounding (XLA may order a reduction differently for another batch shape), and
over hundreds of iterations a swarm can amplify that rounding into a different trajectory.

An optimizer that reports ``done`` stops: its state, best and evaluation count stay frozen for the
remaining (static) iterations of the scan and its history repeats the last record.
"""

from __future__ import annotations

import functools
from typing import Any

import chex
import jax
import jax.numpy as jnp

from mjxgait.optim.base import best_half_mean, check_optimizer
from mjxgait.problem import Problem


@chex.dataclass(frozen=True)
class History:
    """Per-iteration records, shape (iterations,) (with a leading seed axis from run_seeds)."""

    best: jax.Array  # best fitness found so far (never decreases)
    iteration_best: jax.Array  # best fitness among this iteration's candidates (rong2009 Fig. 4)
    mean: jax.Array  # mean fitness of this iteration's candidates (rong2009 Fig. 3, red)
    best_half_mean: jax.Array  # mean of the better half of them (rong2009 Fig. 3, blue)
    evaluations: jax.Array  # cumulative real evaluations
    invalid: jax.Array  # candidates of this iteration whose fitness was NaN/Inf (sanitised)
    done: jax.Array  # the optimizer had converged before this iteration


@chex.dataclass(frozen=True)
class Result:
    history: History
    best_x: jax.Array  # (D,) best search vector
    best_f: jax.Array  # ()
    evaluations: jax.Array  # () total real evaluations
    state: Any  # final optimizer state


def _finite_mean(f):
    ok = jnp.isfinite(f)
    return jnp.sum(jnp.where(ok, f, 0.0)) / jnp.maximum(jnp.sum(ok), 1)


def _one_init(problem, opt, key):
    k_init, k_loop = jax.random.split(key)
    return opt.init(k_init, problem.space), k_loop


def _one_step(problem, opt, state, key):
    """One iteration of one run: returns the new state and its History record."""
    k_ask, k_eval = jax.random.split(key)
    done = jnp.asarray(opt.done(state), bool)
    x, asked = opt.ask(k_ask, state)
    f, bad = problem.sanitized(k_eval, x)
    told = opt.tell(asked, x, f)
    new = jax.tree.map(lambda old, nw: jnp.where(done, old, nw), state, told)
    _, best_f = opt.best(new)
    record = History(
        best=best_f, iteration_best=jnp.max(f), mean=_finite_mean(f),
        best_half_mean=best_half_mean(jnp.where(jnp.isfinite(f), f, -jnp.inf)),
        evaluations=new.evaluations, invalid=jnp.sum(bad).astype(jnp.int32), done=done,
    )
    return new, record


def _batched_run(problem, opt, iterations, progress, keys):
    """scan(vmap(step)) over a batch of seeds; returns Result with a leading seed axis."""
    states, loop_keys = jax.vmap(functools.partial(_one_init, problem, opt))(keys)
    step_keys = jnp.swapaxes(jax.vmap(lambda k: jax.random.split(k, iterations))(loop_keys), 0, 1)
    vstep = jax.vmap(functools.partial(_one_step, problem, opt))

    def body(carry, inp):
        states, last = carry
        i, k = inp
        states, rec = vstep(states, k)
        # a converged run repeats its last record (iteration 0 has none to repeat)
        keep = rec.done & (i > 0)
        rec = jax.tree.map(lambda a, b: jnp.where(keep, a, b), last, rec).replace(done=rec.done)
        if progress:
            jax.debug.callback(_progress_update, i, jnp.max(rec.best), ordered=True)
        return (states, rec), rec

    # the step is traced once inside the scan (compiled once); `last` starts as zeros of its shape
    rec_shape = jax.eval_shape(vstep, states, step_keys[0])[1]
    last0 = jax.tree.map(lambda a: jnp.zeros(a.shape, a.dtype), rec_shape)
    (states, _), history = jax.lax.scan(body, (states, last0), (jnp.arange(iterations), step_keys))
    history = jax.tree.map(lambda a: jnp.swapaxes(a, 0, 1), history)  # (seeds, iterations)
    best_x, best_f = jax.vmap(opt.best)(states)
    return Result(history=history, best_x=best_x, best_f=best_f, evaluations=states.evaluations, state=states)


_PROGRESS: dict[str, Any] = {"bar": None}


def _progress_update(i, best):
    bar = _PROGRESS["bar"]
    if bar is not None:
        bar.n = int(i) + 1
        bar.set_postfix(best=f"{float(best):.4g}", refresh=False)
        bar.refresh()


@functools.lru_cache(maxsize=64)
def _compiled(problem: Problem, opt, iterations: int, progress: bool):
    return jax.jit(functools.partial(_batched_run, problem, opt, iterations, progress))


def _check(problem, opt, iterations):
    if not isinstance(problem, Problem):
        raise TypeError(f"expected a Problem, got {type(problem).__name__}")
    check_optimizer(opt)
    if int(iterations) < 1:
        raise ValueError(f"iterations must be >= 1, got {iterations}")


def _as_keys(seeds, key) -> jax.Array:
    if isinstance(seeds, int):
        if seeds < 1:
            raise ValueError(f"seeds must be >= 1, got {seeds}")
        base = jax.random.PRNGKey(0) if key is None else key
        return jax.random.split(base, seeds)
    keys = jnp.asarray(seeds)
    if keys.ndim != 2 or keys.shape[1] != 2 or keys.dtype != jnp.uint32:
        raise ValueError(f"seeds must be an int or an array of PRNG keys (n, 2) uint32, got {keys.shape} {keys.dtype}")
    return keys


def _execute(problem, opt, iterations, keys, progress):
    fn = _compiled(problem, opt, int(iterations), bool(progress))
    keys = _shard_seeds(keys)
    if progress:
        from tqdm.auto import tqdm

        _PROGRESS["bar"] = tqdm(total=int(iterations), desc=f"{problem.name}", unit="it")
    try:
        out = fn(keys)
        jax.block_until_ready(out)
    finally:
        if _PROGRESS["bar"] is not None:
            _PROGRESS["bar"].close()
            _PROGRESS["bar"] = None
    return out


def _shard_seeds(keys):
    """Spread the seed axis over all local devices when there are several and it divides evenly."""
    n_dev = jax.local_device_count()
    if n_dev > 1 and keys.shape[0] % n_dev == 0:
        mesh = jax.sharding.Mesh(jax.local_devices(), ("seeds",))
        keys = jax.device_put(keys, jax.sharding.NamedSharding(mesh, jax.sharding.PartitionSpec("seeds")))
    return keys


def run(problem: Problem, opt, *, key: jax.Array | None = None, iterations: int = 30, progress: bool = False) -> Result:
    """Optimise ``problem`` with ``opt`` for ``iterations`` iterations as one compiled scan.

    Returns a :class:`Result` whose history has shape (iterations,).
    """
    _check(problem, opt, iterations)
    key = jax.random.PRNGKey(0) if key is None else jnp.asarray(key)
    out = _execute(problem, opt, iterations, key[None], progress)
    return jax.tree.map(lambda a: a[0], out)


def run_seeds(problem: Problem, opt, *, seeds: int | jax.Array = 100, iterations: int = 30,
              key: jax.Array | None = None, progress: bool = False) -> Result:
    """Many independent runs at once: a ``vmap`` of :func:`run` over PRNG keys.

    Args:
      seeds: a number of runs (keys split from ``key``, default ``PRNGKey(0)``) or an array of keys.

    Returns a :class:`Result` whose every field has a leading seed axis.
    """
    _check(problem, opt, iterations)
    return _execute(problem, opt, iterations, _as_keys(seeds, key), progress)
