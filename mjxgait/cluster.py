"""Beyond one machine: the seed axis across processes (``jax.distributed``) and sweeps across
machines (Ray).

* :func:`initialize` and :func:`run_seeds_distributed`: JAX's multi-controller model — the same
  program runs once per process (one per node or per GPU, e.g. one ``srun`` task each), every
  process optimises its contiguous slice of the seed axis on its own local devices with
  :func:`mjxgait.run_seeds` (no collectives inside the compiled loop: the seeds are independent),
  and the per-seed :class:`~mjxgait.loop.Result` is gathered onto every process at the end
  (``jax.experimental.multihost_utils.process_allgather``). Seed ``i`` gets the same key as in a
  one-process ``run_seeds(..., seeds=n, key=key)``, so the gathered result is that run's.
* :func:`ray_sweep`: a sweep file (:func:`mjxgait.runs.plan_sweep`, as ``mjxgait sweep`` reads it)
  with one Ray task per unfinished cell (``ray.remote``; Ray schedules them on the cluster's
  CPUs/GPUs), each writing its usual result folder (:func:`mjxgait.runs.run_cell`), then
  ``sweep.csv`` as ``mjxgait sweep`` writes it. The sweep folder must be on a file system that
  every Ray worker sees at the same path (NFS, a cluster file system, a shared volume).

Ray is the optional extra ``cluster`` (``pip install 'mjxgait[cluster]'``), imported only here and
only when used.
"""

from __future__ import annotations

import dataclasses
import os
import pathlib
from typing import Any

import jax
import jax.numpy as jnp

from mjxgait import loop, runs
from mjxgait.config import ConfigError
from mjxgait.problem import Problem

_RAY_MISSING = "Ray is not installed: pip install 'mjxgait[cluster]' (or pip install 'ray[default]>=2.9')"


# --- jax.distributed: the seed axis across processes ---------------------------------------------
def initialize(coordinator_address: str | None = None, num_processes: int | None = None,
               process_id: int | None = None, **kwargs) -> None:
    """Join this process to a multi-process JAX run: ``jax.distributed.initialize`` with the same
    arguments (call it first, before any JAX computation).

    With every argument None, JAX detects the cluster from its environment (SLURM: ``SLURM_NTASKS``,
    ``SLURM_PROCID`` and the first node of ``SLURM_STEP_NODELIST`` as the coordinator; also Open MPI
    and Kubernetes (with its Python client) jobs; see ``jax._src.clusters``); under SLURM JAX then gives each
    task one GPU, number ``SLURM_LOCALID`` of its node (one process per GPU; pass
    ``local_device_ids=range(k)`` for one process with all ``k`` GPUs of a node). On CPU devices, cross-process
    collectives (the final gather) need a CPU collectives implementation: Gloo is chosen unless
    one is already configured (``jax_cpu_collectives_implementation``; it affects no GPU).

    Args:
      coordinator_address: ``host:port`` of process 0, reachable from every process.
      num_processes: how many processes take part.
      process_id: this process's index, 0 .. num_processes - 1.
      **kwargs: passed on (``local_device_ids``, ``initialization_timeout``, ...).
    """
    if getattr(jax.config, "jax_cpu_collectives_implementation", "gloo") in (None, "", "none"):
        jax.config.update("jax_cpu_collectives_implementation", "gloo")
    jax.distributed.initialize(coordinator_address=coordinator_address, num_processes=num_processes,
                               process_id=process_id, **kwargs)


def seeds_per_process(n: int, processes: int) -> int:
    """Rows of the seed axis each process runs: ``ceil(n / processes)`` (the axis is padded to
    ``processes`` times that, the padding dropped after the gather)."""
    return -(-int(n) // int(processes))


def _pad_rows(a: jax.Array, m: int) -> jax.Array:
    """The leading axis of ``a`` padded to ``m`` rows by repeating its last row."""
    return jnp.concatenate([a, jnp.repeat(a[-1:], m - a.shape[0], axis=0)]) if m > a.shape[0] else a


def local_rows(tree, n: int, processes: int, index: int):
    """Process ``index``'s contiguous slice of every leaf's leading axis (of ``n`` rows, padded):
    rows ``index * k .. (index + 1) * k - 1`` with ``k = seeds_per_process(n, processes)``."""
    k = seeds_per_process(n, processes)
    return jax.tree.map(lambda a: _pad_rows(a, k * processes)[index * k:(index + 1) * k], tree)


def process_checkpoint(path, index: int, processes: int) -> pathlib.Path | None:
    """One checkpoint file per process (``run.npz`` -> ``run.process0of2.npz``), so that processes
    sharing a folder never write the same file."""
    if path is None:
        return None
    path = pathlib.Path(path)
    return path.with_name(f"{path.stem}.process{index}of{processes}{path.suffix}")


def run_seeds_distributed(problem: Problem, optimizer, *, seeds: int | jax.Array, iterations: int,
                          key: jax.Array | None = None, params=None, x0: jax.Array | None = None,
                          progress: bool = False, checkpoint=None,
                          checkpoint_every: int | None = None) -> loop.Result:
    """:func:`mjxgait.run_seeds` with its seed axis split across the processes of a
    ``jax.distributed`` run (:func:`initialize`), every process's slice on its local devices.

    The keys are those of ``run_seeds`` (``jax.random.split(key, seeds)``, or the given array), so
    seed ``i`` follows the same random numbers as seed ``i`` of a one-process call; per-seed
    ``params`` and ``x0`` are split the same way. When the seed count does not divide the process
    count, the axis is padded by repeating the last seed and the padding is cut off after the
    gather (the last process may run a few duplicate seeds). With one process this is ``run_seeds``.

    Args: as for :func:`mjxgait.run_seeds`; ``checkpoint`` becomes one file per process
      (:func:`process_checkpoint`).

    Returns the whole :class:`~mjxgait.loop.Result` (every field with its leading axis of all
    ``seeds``) on every process, as arrays on the local default device.
    """
    iterations = loop.check_run(problem, optimizer, iterations)
    keys = loop.as_keys(seeds, key)
    n = keys.shape[0]
    params, size = loop.check_params(optimizer, params, n)
    if size is not None and size != n:
        raise ValueError(f"params have a leading axis of {size} for {n} seeds")
    x0 = loop.check_x0(problem, x0, n)
    processes, index = jax.process_count(), jax.process_index()
    keys, params, x0 = local_rows((keys, params, x0), n, processes, index)
    result = loop.run_seeds(problem, optimizer, seeds=keys, iterations=iterations, params=params, x0=x0,
                            progress=progress, checkpoint=process_checkpoint(checkpoint, index, processes),
                            checkpoint_every=checkpoint_every)
    return jax.tree.map(lambda a: jnp.asarray(a[:n]), gather_rows(result))


def gather_rows(tree):
    """Every process's ``tree`` (leaves with a leading axis of k rows, the same shapes on every
    process) concatenated in process order on every process: leaves of ``processes * k`` rows.

    The leaves travel packed into one array per dtype (``loop.pack_tree``), so the gather is two or
    three ``process_allgather`` collectives (one compilation each), not one per leaf."""
    from jax.experimental import multihost_utils

    packed = multihost_utils.process_allgather(loop.pack_tree(tree), tiled=True)  # {dtype: (processes * k, size)}
    rows = next(iter(packed.values())).shape[0]
    template = jax.tree.map(lambda a: jax.ShapeDtypeStruct((rows,) + a.shape[1:], a.dtype), tree)
    # loop.unpack_tree reads records stacked over chunks, (c, rows, size): here one chunk
    return jax.tree.map(lambda a: a[0], loop.unpack_tree({k: v[None] for k, v in packed.items()}, template))


# --- Ray: one task per sweep cell ----------------------------------------------------------------
class SweepCellsFailed(RuntimeError):
    """Some cells of a Ray sweep raised; ``failed`` maps each cell's name to its exception (the
    other cells' result folders are complete, and running the sweep again runs only these)."""

    def __init__(self, message: str, failed: dict[str, BaseException]):
        super().__init__(message)
        self.failed = failed


def require_ray():
    """The ``ray`` module, or an ImportError saying how to install it."""
    try:
        import ray
    except ImportError as e:
        raise ImportError(_RAY_MISSING) from e
    return ray


def _cell_task(plan: runs.SweepPlan, cell: dict, video: bool) -> dict | None:
    """What one Ray task runs: one sweep cell into its result folder (:func:`mjxgait.runs.run_cell`)."""
    return runs.run_cell(plan, cell, video=video, progress=False)


def _error_line(e: BaseException) -> str:
    """``Type: first line`` of a task's error (the task's own exception where Ray wraps it)."""
    cause = getattr(e, "cause", None) or e
    text = str(cause).strip().splitlines()
    return f"{type(cause).__name__}: {text[0] if text else ''}"


def _failure_message(failed: dict[str, BaseException], total: int, root: pathlib.Path) -> str:
    names = "; ".join(f"{name} ({_error_line(e)})" for name, e in failed.items())
    return (f"{len(failed)} of {total} sweep cell(s) failed: {names}. The other cells' folders in {root} "
            "are kept; run the sweep again to run only the unfinished cells")


def _resolved(plan: runs.SweepPlan) -> runs.SweepPlan:
    """The plan with an absolute sweep folder (a worker's working directory may differ)."""
    return dataclasses.replace(plan, root=plan.root.resolve())


def ray_sweep(path: str | os.PathLike | runs.SweepPlan, *, address: str | None = None, num_gpus_per_cell: float = 0,
              num_cpus_per_cell: float = 1, video: bool = False) -> pathlib.Path:
    """Run a sweep file (the one ``mjxgait sweep`` reads) with one Ray task per unfinished cell.

    The file and every cell's config are checked first (:func:`mjxgait.runs.plan_sweep`); a complete
    cell is skipped, a started one resumed, as ``mjxgait sweep`` does. Every task runs
    :func:`mjxgait.runs.run_experiment` into its cell's folder under the sweep folder, which must be
    on a file system that every Ray worker sees at the same (absolute) path. When every task has
    ended, ``sweep.csv`` is written as ``mjxgait sweep`` writes it.

    Args:
      path: the sweep file (or its :class:`mjxgait.runs.SweepPlan`).
      address: the Ray cluster (``ray.init(address=...)``): ``"auto"`` for the cluster of this
        node, ``"ray://host:10001"`` for a remote one; None: ``$RAY_ADDRESS`` if set, else a new local
        instance. A Ray already initialised in this process is used as it is (and left running).
      num_gpus_per_cell, num_cpus_per_cell: what each cell's task reserves (Ray sets
        ``CUDA_VISIBLE_DEVICES`` for a task with GPUs).
      video: render each cell's best candidate (needs OpenGL on the workers).

    Returns the sweep folder.

    Raises:
      ConfigError: a bad sweep file or cell config, or no Ray cluster at ``address``.
      SweepCellsFailed: naming every cell whose task raised (after all tasks have ended; chained to
        the first failure). No ``sweep.csv`` is written then.
    """
    ray = require_ray()
    plan = _resolved(path if isinstance(path, runs.SweepPlan) else runs.plan_sweep(pathlib.Path(path)))
    started_here = not ray.is_initialized()
    if started_here:
        try:
            ray.init(address=address)
        except ConnectionError as e:  # e.g. "auto" where no Ray runs: a bad address, said in one line
            raise ConfigError(f"cannot connect to Ray at {address!r}: {e}") from None
    plan.root.mkdir(parents=True, exist_ok=True)
    for cell in plan.cells:  # a finished cell whose config differs from the sweep file runs again
        runs.retire_stale_cell(plan, cell)
    try:
        failed = _run_cells(ray, plan, ray.remote(num_cpus=num_cpus_per_cell, num_gpus=num_gpus_per_cell)(_cell_task),
                            video)
    finally:
        if started_here:
            ray.shutdown()
    if failed:
        raise SweepCellsFailed(_failure_message(failed, len(plan.cells), plan.root), failed) \
            from next(iter(failed.values()))
    runs.write_sweep_table(plan.root)
    return plan.root


def _run_cells(ray, plan: runs.SweepPlan, task, video: bool) -> dict[str, BaseException]:
    """Submit one task per unfinished cell, wait for every one; returns the failures by cell name."""
    from mjxgait import results

    pending: dict[Any, str] = {}
    for i, cell in enumerate(plan.cells):
        name = plan.folder(cell).name
        complete = results.is_complete(plan.folder(cell))
        print(f"[{i + 1}/{len(plan.cells)}] {name}" + ("\n  complete: skipped" if complete else ": submitted"),
              flush=True)
        if not complete:
            pending[task.remote(plan, cell, video)] = name
    order = list(pending.values())
    failed: dict[str, BaseException] = {}
    while pending:
        done, _ = ray.wait(list(pending), num_returns=1)
        name = pending.pop(done[0])
        try:
            summary = ray.get(done[0])
            print(f"  {name}: done" + ("" if summary is None else f", best {summary['best_fitness']:.4g}"),
                  flush=True)
        except ray.exceptions.RayError as e:  # the task raised, or its worker died: recorded, re-raised below
            failed[name] = e
            print(f"  {name}: FAILED ({_error_line(e)})", flush=True)
    return {name: failed[name] for name in order if name in failed}
