"""Checkpoints of a running optimisation: resume a killed run with the same final result.

A checkpoint file (``.npz``) holds everything the loop carries between chunks of iterations (the
optimizer state of every run, the loop's best-ever records, the last history record), the history
so far and the number of chunks done, plus a *fingerprint* of what was run (the problem's space,
name, definition — an experiment's whole config — and fitness function, the optimizer, iterations,
chunk length, keys, hyperparameters and warm starts). It is rewritten atomically after
every chunk (a temporary file renamed into place), so a run killed at any instant — SIGINT or
SIGKILL, even while writing — leaves the previous complete checkpoint. Passing the same
``checkpoint=`` path again resumes after the last finished chunk; because the per-iteration keys
are derived from the run's keys alone, the resumed run follows the same random numbers and gives
the same result as an uninterrupted one. A file from a different run is refused, naming the path.
"""

from __future__ import annotations

import hashlib
import os
import pathlib
import re

import jax
import numpy as np

FORMAT = 2


class CheckpointError(ValueError):
    """A checkpoint file that cannot be read or belongs to another run (the message names it)."""


def _function_name(f) -> str:
    f = getattr(f, "func", f)  # a functools.partial: its function
    return f"{getattr(f, '__module__', '')}.{getattr(f, '__qualname__', type(f).__qualname__)}"


def fingerprint(problem, opt, iterations: int, chunk: int, args) -> str:
    """A digest of what a run computes: the same digest means a checkpoint can be resumed."""
    h = hashlib.sha256()
    space = problem.space
    text = repr((FORMAT, problem.name, getattr(problem, "definition", ""), _function_name(problem.evaluate),
                 problem.invalid_fitness, space.names, space.full_lower.tolist(), space.full_upper.tolist(),
                 re.sub(r" at 0x[0-9a-f]+", "", repr(opt)), iterations, chunk))
    h.update(text.encode())
    for leaf in jax.tree.leaves(args):
        a = np.asarray(leaf)
        h.update(str((a.shape, a.dtype)).encode())
        h.update(np.ascontiguousarray(a).tobytes())
    return h.hexdigest()


def replace_durably(tmp: pathlib.Path, path: pathlib.Path) -> None:
    """Move the written file ``tmp`` onto ``path`` so that a power cut leaves the old or the new file:
    the data is flushed to disk before the rename, and the folder's entry after it."""
    with open(tmp, "rb+") as f:
        os.fsync(f.fileno())
    os.replace(tmp, path)
    if hasattr(os, "O_DIRECTORY"):  # POSIX: make the rename itself durable
        fd = os.open(path.parent, os.O_RDONLY | os.O_DIRECTORY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)


class Checkpoint:
    """One run's checkpoint file (see the module docstring)."""

    def __init__(self, path, digest: str):
        self.path = pathlib.Path(path)
        if self.path.exists() and self.path.is_dir():
            raise ValueError(f"checkpoint {self.path} is a folder; give a file path (e.g. run.ckpt.npz)")
        if not self.path.parent.is_dir():
            raise ValueError(f"checkpoint folder {self.path.parent} does not exist")
        self.digest = digest

    def save(self, carry, history, done: int) -> None:
        """Write ``carry`` (a pytree), ``history`` (the records so far) and ``done`` chunks atomically."""
        arrays = {f"c{i}": np.asarray(a) for i, a in enumerate(jax.tree.leaves(jax.device_get(carry)))}
        arrays.update({f"h{i}": np.asarray(a) for i, a in enumerate(jax.tree.leaves(history))})
        tmp = self.path.with_name(f".{self.path.name}.tmp")
        with open(tmp, "wb") as f:
            np.savez(f, digest=np.asarray(self.digest), done=np.asarray(done), **arrays)
        replace_durably(tmp, self.path)

    def load(self, carry_template, history_template):
        """``(carry, history, done)`` from the file, or None when there is none yet.

        Raises ValueError when the file belongs to another run or cannot be read."""
        if not self.path.exists():
            return None
        try:
            with np.load(self.path) as z:
                digest, done = str(z["digest"]), int(z["done"])
                c_leaves = [z[f"c{i}"] for i in range(len(jax.tree.leaves(carry_template)))]
                h_leaves = [z[f"h{i}"] for i in range(len(jax.tree.leaves(history_template)))]
        except Exception as e:  # noqa: BLE001  (a truncated or foreign file)
            raise CheckpointError(f"checkpoint {self.path} cannot be read ({type(e).__name__}: {e}); "
                             "delete it to start afresh") from None
        if digest != self.digest:
            raise CheckpointError(f"checkpoint {self.path} belongs to another run (problem or its config, optimizer, "
                             "iterations, checkpoint_every, seeds, params or x0 differ); delete it or choose another path")
        carry = jax.tree.unflatten(jax.tree.structure(carry_template), c_leaves)
        history = jax.tree.unflatten(jax.tree.structure(history_template), h_leaves)
        return carry, history, done
