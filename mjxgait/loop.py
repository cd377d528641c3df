"""The optimisation loop: ``ask -> evaluate -> tell`` as one compiled ``lax.scan``.

:func:`run` optimises once; :func:`run_seeds` runs many independent optimisations (one per PRNG
key) at once; :func:`run_sweep` runs a grid of hyperparameter settings x seeds. All compile one
function: the scan over iterations whose body evaluates the whole population of every run in one
batched call. ``run(problem, opt, key=k)`` follows the same random numbers as row ``i`` of
``run_seeds`` whose ``i``-th key is ``k``; the fitness values agree up to floating-point rounding
(XLA may order a reduction differently for another batch shape), and over hundreds of iterations a
swarm can amplify that rounding into a different trajectory.

The loop keeps its own records, independent of the optimizer's view: the best valid candidate ever
evaluated (an optimizer that re-evaluates may lower its own best; this one never decreases; an
invalid candidate, NaN/Inf fitness, never becomes it: see :class:`Result`), the
number of counted evaluations (``ask.mask``), and the optimizer's metrics stacked per iteration.
An optimizer that reports ``done`` stops: its state, best and evaluation count stay frozen for the
remaining (static) iterations of the scan and its history repeats the last record.
"""

from __future__ import annotations

import functools
import time
from typing import Any

import chex
import jax
import jax.numpy as jnp
import numpy as np

from mjxgait import checkpoint as _checkpoint
from mjxgait import devices
from mjxgait.optim.base import check_int, check_optimizer, check_param_values
from mjxgait.problem import Problem


@chex.dataclass(frozen=True)
class History:
    """Per-iteration records, shape (iterations,) (with leading seed / sweep axes when batched)."""

    best: jax.Array  # best fitness of a valid candidate ever evaluated (never decreases; -inf before one)
    iteration_best: jax.Array  # best fitness among this iteration's counted valid candidates (Rong et al. 2009, Fig. 4)
    evaluations: jax.Array  # cumulative counted evaluations
    invalid: jax.Array  # counted candidates of this iteration whose fitness was NaN/Inf (sanitised)
    done: jax.Array  # the optimizer had converged before this iteration
    metrics: Any  # the optimizer's own per-iteration metrics (e.g. PSOMetrics)

    @property
    def mean(self) -> jax.Array:
        """Mean of each iteration's counted, finite fitness values (the swarm mean of Rong et al. 2009,
        Fig. 3, red), from the optimizer's metrics: the same meaning for every family
        (:class:`mjxgait.optim.PopulationMetrics`)."""
        return self._metric("mean")

    @property
    def best_half_mean(self) -> jax.Array:
        """Mean of the better half of each iteration's counted, finite fitness values (Fig. 3, blue)."""
        return self._metric("best_half_mean")

    def _metric(self, name):
        if not hasattr(self.metrics, name):
            raise AttributeError(f"this optimizer's metrics ({type(self.metrics).__name__}) have no {name!r}")
        return getattr(self.metrics, name)


@chex.dataclass(frozen=True)
class Result:
    """A run's outcome. The best is ranked on validity first (``../shared/STUDY_RULES.md`` rule 8): a candidate whose
    evaluation was invalid (NaN/Inf fitness: a blown-up rollout) never becomes the best, whatever
    score ``Problem.invalid_fitness`` gives it for the optimizer; a real fall is valid and keeps
    its fall score. ``best_valid`` False means no valid candidate was ever evaluated: ``best_f`` is
    then ``-inf`` and ``best_x`` the first point evaluated."""

    history: History
    best_x: jax.Array  # (D,) best valid search vector ever evaluated
    best_f: jax.Array  # () its fitness (-inf when best_valid is False)
    evaluations: jax.Array  # () total counted evaluations
    state: Any  # final optimizer state
    best_valid: jax.Array  # () bool: some valid candidate was evaluated (best_x is one)


@chex.dataclass(frozen=True)
class _Carry:
    state: Any  # optimizer state
    best_x: jax.Array  # (D,)
    best_f: jax.Array  # ()
    evaluations: jax.Array  # () int32


#: Number of times the loop has been traced (= compiled) in this process; a sweep is one.
TRACE_COUNT = 0


def _one_init(problem, opt, key, params, x0):
    k_init, k_loop = jax.random.split(key)
    state = opt.init(k_init, problem.space, params, x0)
    d = problem.space.dim
    b = problem.space.bounds()
    carry = _Carry(state=state, best_x=jnp.zeros((d,), b.lower.dtype), best_f=jnp.asarray(-jnp.inf, b.lower.dtype),
                   evaluations=jnp.zeros((), jnp.int32))
    return carry, k_loop


def _one_step(problem, opt, carry: _Carry, key, params):
    """One iteration of one run: returns the new carry and its History record."""
    k_ask, k_eval, k_tell = jax.random.split(key, 3)
    state = carry.state
    done = jnp.asarray(opt.done(state, params), bool)
    ask, asked = opt.ask(k_ask, state, params)
    f, bad = problem.sanitized(k_eval, ask.x)
    told, metrics = opt.tell(k_tell, asked, ask, f, params)
    state = jax.tree.map(lambda old, nw: jnp.where(done, old, nw), state, told)
    counted = ask.mask & ~done
    # validity first: an invalid candidate (its sanitised score is only for the optimizer) ranks -inf
    fc = jnp.where(counted & ~bad, f, -jnp.inf).astype(carry.best_f.dtype)
    i = jnp.argmax(fc)
    better = fc[i] > carry.best_f
    # until a finite candidate is found, the best point is the first counted one (evaluated, in the box)
    first = (carry.evaluations == 0) & jnp.any(counted)
    fallback = jnp.where(first, ask.x[jnp.argmax(counted)].astype(carry.best_x.dtype), carry.best_x)
    new = _Carry(state=state, best_x=jnp.where(better, ask.x[i].astype(carry.best_x.dtype), fallback),
                 best_f=jnp.where(better, fc[i], carry.best_f),
                 evaluations=carry.evaluations + jnp.sum(counted).astype(jnp.int32))
    record = History(best=new.best_f, iteration_best=fc[i], evaluations=new.evaluations,
                     invalid=jnp.sum(bad & counted).astype(jnp.int32), done=done, metrics=metrics)
    return new, record


def _batched_init(problem, opt, iterations, keys, params, x0):
    """Initial carries of a batch of runs and their per-iteration keys (iterations, runs, 2)."""
    in_x0 = None if x0 is None else 0
    carry, loop_keys = jax.vmap(functools.partial(_one_init, problem, opt), in_axes=(0, 0, in_x0), axis_name=devices.RUNS_AXIS)(keys, params, x0)
    step_keys = jnp.swapaxes(jax.vmap(lambda k: jax.random.split(k, iterations))(loop_keys), 0, 1)
    rec_shape = jax.eval_shape(jax.vmap(functools.partial(_one_step, problem, opt), axis_name=devices.RUNS_AXIS), carry, step_keys[0], params)[1]
    last = jax.tree.map(lambda a: jnp.zeros(a.shape, a.dtype), rec_shape)  # `last` record: zeros of its shape
    return carry, last, step_keys


def _batched_scan(problem, opt, iterations, carry, last, index, step_keys, params):
    """scan(vmap(step)) over iterations ``index`` (c,) with keys (c, runs, 2); iterations at or past
    ``iterations`` (the padding of a last chunk) are skipped. Returns (carry, last, history (runs, c, ...))."""
    global TRACE_COUNT
    TRACE_COUNT += 1
    vstep = jax.vmap(functools.partial(_one_step, problem, opt), axis_name=devices.RUNS_AXIS)
    padded = index.shape[0] * -(-iterations // index.shape[0]) != iterations  # static: some chunk is padded

    def step(inner, i, k):
        carry, last = inner
        carry, rec = vstep(carry, k, params)
        # a converged run repeats its last record (iteration 0 has none to repeat); the per-iteration
        # invalid count of a repeated record is 0, so that summing it over iterations counts each once
        keep = rec.done & (i > 0)
        rec = jax.tree.map(lambda a, b: jnp.where(jnp.reshape(keep, keep.shape + (1,) * (a.ndim - keep.ndim)), a, b),
                           last, rec).replace(done=rec.done, invalid=jnp.where(keep, 0, rec.invalid))
        return (carry, rec), rec

    def body(inner, inp):
        i, k = inp
        if not padded:
            return step(inner, i, k)
        # the iteration index is shared by every run (outside the vmap): a real branch, no wasted work
        return jax.lax.cond(i < iterations, lambda: step(inner, i, k), lambda: (inner, inner[1]))

    def packed_body(inner, inp):
        inner, rec = body(inner, inp)
        return inner, pack_tree(rec)

    # the records of an iteration leave the scan packed into one array per dtype: the scan then
    # writes 2-3 stacked outputs per iteration instead of one per field (a kernel each on a GPU)
    (carry, last), packed = jax.lax.scan(packed_body, (carry, last), (index, step_keys))
    history = unpack_tree(packed, last)
    return carry, last, jax.tree.map(lambda a: jnp.swapaxes(a, 0, 1), history)  # (runs, c, ...)


def pack_tree(tree) -> dict:
    """Leaves (runs, ...) of a record -> {dtype name: (runs, total size)} (see :func:`unpack_tree`)."""
    groups: dict[str, list] = {}
    for a in jax.tree.leaves(tree):
        groups.setdefault(jnp.dtype(a.dtype).name, []).append(a.reshape(a.shape[0], -1))
    return {k: jnp.concatenate(v, axis=1) for k, v in groups.items()}


def unpack_tree(packed: dict, template):
    """Stacked packed records {dtype: (c, runs, size)} -> the record pytree with leaves (c, runs, ...)."""
    leaves, treedef = jax.tree.flatten(template)
    offsets: dict[str, int] = {}
    out = []
    for a in leaves:
        name = jnp.dtype(a.dtype).name
        size = int(np.prod(a.shape[1:], dtype=int))
        o = offsets.get(name, 0)
        block = packed[name][:, :, o:o + size]
        out.append(block.reshape(block.shape[:2] + a.shape[1:]))
        offsets[name] = o + size
    return jax.tree.unflatten(treedef, out)


def _result(carry, history) -> Result:
    return Result(history=history, best_x=carry.best_x, best_f=carry.best_f, evaluations=carry.evaluations,
                  state=carry.state, best_valid=jnp.isfinite(carry.best_f))  # only a valid candidate is finite there


def _batched_run(problem, opt, iterations, keys, params, x0):
    """The whole run as one function: init, then the scan over every iteration."""
    carry, last, step_keys = _batched_init(problem, opt, iterations, keys, params, x0)
    carry, _, history = _batched_scan(problem, opt, iterations, carry, last, jnp.arange(iterations), step_keys, params)
    return _result(carry, history)


@functools.lru_cache(maxsize=64)
def _compiled(problem: Problem, opt, iterations: int, has_x0: bool, chunk: int | None):
    """The jitted whole run (``chunk`` None), or the jitted ``(init, chunk_scan)`` pair."""
    if chunk is None:
        fn = functools.partial(_batched_run, problem, opt, iterations)
        return jax.jit(fn) if has_x0 else jax.jit(lambda keys, params: fn(keys, params, None))
    init_fn = functools.partial(_batched_init, problem, opt, iterations)
    init = jax.jit(init_fn) if has_x0 else jax.jit(lambda keys, params: init_fn(keys, params, None))
    return init, jax.jit(functools.partial(_batched_scan, problem, opt, iterations))


def clear_compiled() -> None:
    """Forget the jitted whole runs kept for reuse (see :func:`mjxgait.cache.release_compiled`)."""
    _compiled.cache_clear()


def check_run(problem, opt, iterations) -> int:
    """Check a run's problem and optimizer (TypeError) and return ``iterations`` as an int >= 1."""
    if not isinstance(problem, Problem):
        raise TypeError(f"expected a Problem, got {type(problem).__name__}")
    check_optimizer(opt)
    return check_int("iterations", iterations, 1)


def raw_key(key) -> jax.Array:
    """A PRNG key (or keys) as raw ``uint32`` words (..., 2): a legacy ``PRNGKey`` as it is, a typed
    ``jax.random.key`` through ``key_data`` (the threefry implementation; another is refused)."""
    if isinstance(key, jax.Array) and jax.dtypes.issubdtype(key.dtype, jax.dtypes.prng_key):
        data = jax.random.key_data(key)
        if data.shape[-1:] != (2,):
            raise ValueError(f"typed PRNG keys of {jax.random.key_impl(key)} are not supported: use "
                             "jax.random.key(seed) (threefry) or jax.random.PRNGKey(seed)")
        return data
    return jnp.asarray(key)


def as_keys(seeds, key) -> jax.Array:
    """(n, 2) PRNG keys: ``seeds`` keys split from ``key`` (default ``PRNGKey(0)``), or ``seeds`` itself
    (raw (n, 2) ``uint32`` keys or typed keys (n,))."""
    if isinstance(seeds, (int, np.integer)) and not isinstance(seeds, bool):
        n = check_int("seeds", seeds, 1)
        base = jax.random.PRNGKey(0) if key is None else raw_key(key)
        if base.shape != (2,):
            raise ValueError(f"key must be one PRNG key, got shape {base.shape}")
        return jax.random.split(base, n)
    keys = raw_key(seeds)
    if keys.ndim != 2 or keys.shape[1] != 2 or keys.dtype != jnp.uint32:
        raise ValueError(f"seeds must be an int or an array of PRNG keys (n, 2) uint32, got {keys.shape} {keys.dtype}")
    return keys


def check_params(opt, params, batch: int | None):
    """Params with a leading axis of size ``batch`` (broadcast from unbatched ones), structure checked."""
    default = opt.default_params
    if params is None:
        params = default
    if jax.tree.structure(params) != jax.tree.structure(default):
        raise ValueError(f"params must have the structure of {type(opt).__name__}.default_params "
                         f"({type(default).__name__})")
    leaves, ref = jax.tree.leaves(params), jax.tree.leaves(default)
    extra = [jnp.ndim(a) - jnp.ndim(r) for a, r in zip(leaves, ref)]
    if any(e not in (0, 1) for e in extra):
        raise ValueError("params leaves must have the default shapes, or one extra leading axis of settings")
    sizes = {jnp.shape(a)[0] for a, e in zip(leaves, extra) if e == 1}
    if len(sizes) > 1:
        raise ValueError(f"batched params need one leading size, got {sorted(sizes)}")
    size = sizes.pop() if sizes else None
    check_param_values(params)  # NaN or out-of-range hyperparameters are refused before tracing
    lead = size if size is not None else batch
    if lead is None:
        return jax.tree.map(jnp.asarray, params), None
    out = jax.tree.map(lambda a, r: jnp.broadcast_to(jnp.asarray(a, jnp.asarray(r).dtype), (lead,) + jnp.shape(r)),
                       params, default)
    return out, size


def check_x0(problem, x0, batch: int):
    """A warm start as (batch, D) (broadcast from (D,)), or None; ValueError for another shape."""
    if x0 is None:
        return None
    x0 = jnp.asarray(x0, problem.space.bounds().lower.dtype)
    d = problem.space.dim
    if not isinstance(x0, jax.core.Tracer) and not bool(jnp.all(jnp.isfinite(x0))):
        raise ValueError("x0 holds NaN or Inf: a warm start must be a point of the search space")
    if x0.shape == (d,):
        return jnp.broadcast_to(x0, (batch, d))
    if x0.shape == (batch, d):
        return x0
    raise ValueError(f"x0 must have shape ({d},) or ({batch}, {d}), got {x0.shape}")


def _concat(histories):
    return jax.tree.map(lambda *a: np.concatenate(a, axis=1), *histories)


def _all_done(history) -> bool:
    """Every run (device padding included) was done before its last recorded iteration, and that was not the
    first: from there on its state, best and counts are frozen and each record repeats that one (``_batched_scan``)."""
    d = np.asarray(history.done)
    return d.shape[1] > 1 and bool(d[:, -1].all())


def _repeat_last(history, iterations: int):
    """``history`` (runs, c, ...) completed to ``iterations`` by repeating its last record."""
    return jax.tree.map(lambda a: np.concatenate([a, np.repeat(a[:, -1:], iterations - a.shape[1], axis=1)], axis=1),
                        history)


def _execute(problem, opt, iterations, keys, params, x0, progress, checkpoint=None, checkpoint_every=None,
             deadline=None):
    """Run a batch: one compiled call, or (with a progress bar or a checkpoint file) chunks of
    ``checkpoint_every`` iterations, one compiled scan each, the state carried on the device from
    one to the next (the same random numbers and results as one call). Chunks stop once every run is
    done (:meth:`~mjxgait.optim.Strategy.done`), the rest of the history its last record repeated: what
    the remaining iterations would have recorded, without simulating them."""
    n = keys.shape[0]
    args = (keys, params) if x0 is None else (keys, params, x0)
    args = devices.shard(devices.pad(args, n))
    return _execute_padded(problem, opt, iterations, args, n, x0 is not None, progress, checkpoint,
                           checkpoint_every, deadline)


def _execute_padded(problem, opt, iterations, args, n, has_x0, progress, checkpoint, checkpoint_every, deadline=None):
    if checkpoint is None and not progress:
        return devices.unpad(jax.block_until_ready(_compiled(problem, opt, iterations, has_x0, None)(*args)), n)
    if checkpoint_every is None:
        checkpoint_every = -(-iterations // 10) if checkpoint is None else 10
    chunk = min(check_int("checkpoint_every", checkpoint_every, 1), iterations)
    init, scan = _compiled(problem, opt, iterations, has_x0, chunk)
    carry, last, step_keys = init(*args)
    n_chunks = -(-iterations // chunk)
    index = jnp.arange(n_chunks * chunk).reshape(n_chunks, chunk)
    step_keys = jnp.concatenate([step_keys, jnp.repeat(step_keys[-1:], n_chunks * chunk - iterations, 0)])
    step_keys = step_keys.reshape((n_chunks, chunk) + step_keys.shape[1:])
    ck, chunks, done = None, [], 0
    if checkpoint is not None:
        ck = _checkpoint.Checkpoint(checkpoint, _checkpoint.fingerprint(
            problem, opt, iterations, chunk, jax.device_get(args)))
        restored = ck.load((carry, last), last, chunks=n_chunks)
        if restored is not None:
            (carry, last), history, done = restored
            carry, last = devices.shard(jax.tree.map(jnp.asarray, (carry, last)))
            chunks = [history]
    bar = None
    if progress:
        from tqdm.auto import tqdm

        bar = tqdm(total=iterations, initial=min(done * chunk, iterations), desc=problem.name, unit="it")
    try:
        for c in range(done, n_chunks):
            if chunks and _all_done(chunks[0]):
                break
            carry, last, hist = scan(carry, last, index[c], step_keys[c], args[1])  # params, padded like carry
            chunks = [_concat(chunks + [jax.device_get(hist)])]
            if ck is not None:
                ck.save((carry, last), chunks[0], c + 1)
                if (deadline is not None and c + 1 < n_chunks and not _all_done(chunks[0])
                        and time.monotonic() >= deadline):
                    raise _checkpoint.TimeBudgetReached(ck.path, c + 1, n_chunks)
            if bar is not None:
                bar.update(min((c + 1) * chunk, iterations) - bar.n)
                bar.set_postfix(best=f"{float(jnp.max(carry.best_f)):.4g}")
        if bar is not None:
            bar.update(iterations - bar.n)
    finally:
        if bar is not None:
            bar.close()
    history = chunks[0]
    if history.done.shape[1] < iterations:  # every run done: the iterations left would repeat the last record
        history = _repeat_last(history, iterations)
    history = jax.tree.map(lambda a: jnp.asarray(a[:, :iterations]), history)
    return devices.unpad(_result(carry, history), n)


def run(problem: Problem, opt, *, key: jax.Array | None = None, iterations: int = 30, params=None,
        x0: jax.Array | None = None, progress: bool = False, checkpoint=None,
        checkpoint_every: int | None = None) -> Result:
    """Optimise ``problem`` with ``opt`` for ``iterations`` iterations as one compiled scan.

    Args:
      params: the optimizer's hyperparameters (default ``opt.default_params``).
      x0: (D,) warm start.
      progress: show a progress bar with the best so far (the scan then runs in about ten chunks).
      checkpoint: a file path (``.npz``): the run is saved there every ``checkpoint_every``
        iterations (default 10) and, if the file already holds this run, resumed from it
        (:mod:`mjxgait.checkpoint`); the result is the same as an uninterrupted checkpointed run's (the
        same chunk programs). Against one unchunked call it is the same unless the fitness's own reductions
        round differently in the chunk's compiled program (the last float bit), which an optimizer that
        compares scores can carry into another path. Chunks stop once every run is done
        (``opt.done``), the history completed with what the idle iterations would have recorded.

    Returns a :class:`Result` whose history has shape (iterations,).
    """
    iterations = check_run(problem, opt, iterations)
    key = jax.random.PRNGKey(0) if key is None else raw_key(key)
    if key.shape != (2,) or key.dtype != jnp.uint32:
        raise ValueError(f"key must be one PRNG key (jax.random.PRNGKey or jax.random.key), got {key.shape} {key.dtype}")
    params, _ = check_params(opt, params, 1)
    out = _execute(problem, opt, iterations, key[None], params, check_x0(problem, x0, 1), progress,
                   checkpoint, checkpoint_every)
    return jax.tree.map(lambda a: a[0], out)


def run_seeds(problem: Problem, opt, *, seeds: int | jax.Array = 100, iterations: int = 30,
              key: jax.Array | None = None, params=None, x0: jax.Array | None = None,
              progress: bool = False, checkpoint=None, checkpoint_every: int | None = None,
              deadline: float | None = None) -> Result:
    """Many independent runs at once: a ``vmap`` of :func:`run` over PRNG keys.

    Args:
      seeds: a number of runs (keys split from ``key``, default ``PRNGKey(0)``) or an array of keys.
      params: hyperparameters shared by all seeds, or one set per seed (a leading seed axis).
      x0: (D,) warm start for every seed or (seeds, D), one per seed.
      progress, checkpoint, checkpoint_every: as for :func:`run`.
      deadline: with a checkpoint, a ``time.monotonic()`` instant after which the run stops at the
        end of the chunk in progress, its checkpoint saved, raising
        :class:`mjxgait.checkpoint.TimeBudgetReached` (the same call again goes on from there).

    Returns a :class:`Result` whose every field has a leading seed axis. The seed axis is spread
    over all local devices (:mod:`mjxgait.devices`).
    """
    iterations = check_run(problem, opt, iterations)
    keys = as_keys(seeds, key)
    n = keys.shape[0]
    params, size = check_params(opt, params, n)
    if size is not None and size != n:
        raise ValueError(f"params have a leading axis of {size} for {n} seeds (use run_sweep for a grid)")
    return _execute(problem, opt, iterations, keys, params, check_x0(problem, x0, n), progress,
                    checkpoint, checkpoint_every, deadline)


def run_sweep(problem: Problem, opt, params, *, seeds: int | jax.Array = 100, iterations: int = 30,
              key: jax.Array | None = None, x0: jax.Array | None = None, progress: bool = False,
              checkpoint=None, checkpoint_every: int | None = None, deadline: float | None = None) -> Result:
    """A grid of hyperparameter settings x seeds as **one** compiled call.

    Args:
      params: the optimizer's params with a leading axis of P settings (e.g.
        ``opt.default_params.replace(inertia_w=jnp.linspace(0.4, 0.9, 6)[:, None])``).
      seeds: runs per setting; every setting uses the same keys (a paired design: seed i of every
        setting starts from the same random numbers).
      progress, checkpoint, checkpoint_every, deadline: as for :func:`run_seeds`.

    Returns a :class:`Result` whose fields have leading axes (P, seeds).
    """
    iterations = check_run(problem, opt, iterations)
    params, p = check_params(opt, params, None)
    if p is None:
        raise ValueError("run_sweep needs params with a leading axis of settings")
    keys = as_keys(seeds, key)
    s = keys.shape[0]
    flat_params = jax.tree.map(lambda a: jnp.repeat(a, s, axis=0), params)
    flat_keys = jnp.tile(keys, (p, 1))
    if x0 is not None:
        x0 = jnp.tile(check_x0(problem, x0, s), (p, 1))
    out = _execute(problem, opt, iterations, flat_keys, flat_params, x0, progress, checkpoint, checkpoint_every,
                   deadline)
    return jax.tree.map(lambda a: a.reshape((p, s) + a.shape[1:]), out)
