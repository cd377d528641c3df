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
While a run uses a checkpoint path it holds an exclusive lock on it (:class:`PathLock`, the file
``.NAME.lock`` beside it): a second run given the same path at the same time is refused.
"""

from __future__ import annotations

import contextlib
import functools
import hashlib
import os
import pathlib
import re
import threading
import weakref

import jax
import numpy as np

FORMAT = 3


class CheckpointError(ValueError):
    """A checkpoint file that cannot be read or belongs to another run (the message names it)."""


class TimeBudgetReached(RuntimeError):
    """A run stopped at its deadline after a chunk, its checkpoint saved: the same call again goes on."""

    def __init__(self, path, done: int, chunks: int):
        super().__init__(f"time budget reached after chunk {done} of {chunks}; the checkpoint {path} holds the run "
                         "so far (the same call again goes on from it)")
        self.path, self.done, self.chunks = pathlib.Path(path), done, chunks


_ADDRESS = re.compile(r" at 0x[0-9a-fA-F]+")


def _hash_value(h, v, depth: int, seen: set) -> None:
    """Feed what a value computes with into ``h``: arrays by dtype, shape and bytes; functions by
    :func:`_hash_function`; containers element by element; anything else by its type and its repr
    without memory addresses (the same in every process)."""
    if isinstance(v, (jax.Array, np.ndarray, np.generic)):
        a = np.asarray(v)
        h.update(f"array{a.dtype.str}{a.shape}".encode())
        h.update(np.ascontiguousarray(a).tobytes())
    elif callable(v) and (hasattr(v, "__code__") or isinstance(v, functools.partial) or hasattr(v, "__func__")):
        _hash_function(h, v, depth, seen)
    elif isinstance(v, (list, tuple)):
        h.update(f"{type(v).__name__}{len(v)}".encode())
        for a in v:
            _hash_value(h, a, depth, seen)
    elif isinstance(v, dict):
        h.update(f"dict{len(v)}".encode())
        for k in sorted(v, key=repr):
            h.update(repr(k).encode())
            _hash_value(h, v[k], depth, seen)
    else:
        h.update(f"{type(v).__module__}.{type(v).__qualname__}:".encode())
        h.update(_ADDRESS.sub("", repr(v)).encode())


def _hash_code(h, code) -> None:
    h.update(code.co_code)
    h.update(repr(code.co_names).encode())
    for c in code.co_consts:
        if hasattr(c, "co_code"):  # a nested function's code
            _hash_code(h, c)
        else:
            h.update(_ADDRESS.sub("", repr(c)).encode())


def _hash_function(h, f, depth: int = 0, seen: set | None = None) -> None:
    """Feed a function into ``h``: its qualified name, bytecode and constants, defaults, and the values
    its closure holds (functions among them recursively, down to a depth of 8); a ``functools.partial``
    by its function and bound arguments, a bound method by its function and the repr of its object.
    Two closures of one factory (the same name, other captured values) differ."""
    seen = set() if seen is None else seen
    if id(f) in seen or depth > 8:
        h.update(b"<seen>")
        return
    seen.add(id(f))
    if isinstance(f, functools.partial):
        h.update(b"partial")
        _hash_function(h, f.func, depth + 1, seen)
        _hash_value(h, f.args, depth + 1, seen)
        _hash_value(h, dict(f.keywords), depth + 1, seen)
        return
    if hasattr(f, "__func__"):  # a bound method
        _hash_value(h, f.__self__, depth + 1, seen)
        f = f.__func__
    h.update(f"{getattr(f, '__module__', '')}.{getattr(f, '__qualname__', type(f).__qualname__)}".encode())
    code = getattr(f, "__code__", None)
    if code is None:  # a callable object: its type and repr
        _hash_value(h, repr(f), depth + 1, seen)
        return
    _hash_code(h, code)
    _hash_value(h, getattr(f, "__defaults__", None) or (), depth + 1, seen)
    _hash_value(h, getattr(f, "__kwdefaults__", None) or {}, depth + 1, seen)
    for cell in getattr(f, "__closure__", None) or ():
        try:
            value = cell.cell_contents
        except ValueError:  # an empty cell
            h.update(b"<empty>")
            continue
        _hash_value(h, value, depth + 1, seen)


def fingerprint(problem, opt, iterations: int, chunk: int, args) -> str:
    """A digest of what a run computes: the same digest means a checkpoint can be resumed. It covers
    the problem (name, definition, space, invalid score and its evaluate function's code, constants and
    closure values: :func:`_hash_function`), the optimizer, iterations, chunk length and every argument
    array (keys, params, warm starts)."""
    h = hashlib.sha256()
    space = problem.space
    text = repr((FORMAT, problem.name, getattr(problem, "definition", ""), problem.invalid_fitness, space.names,
                 space.full_lower.tolist(), space.full_upper.tolist(), _ADDRESS.sub("", repr(opt)), iterations, chunk))
    h.update(text.encode())
    _hash_function(h, problem.evaluate)
    for leaf in jax.tree.leaves(args):
        a = np.asarray(leaf)
        h.update(str((a.shape, a.dtype)).encode())
        h.update(np.ascontiguousarray(a).tobytes())
    return h.hexdigest()


def _content_digest(arrays: dict) -> str:
    h = hashlib.sha256()
    for k in sorted(arrays):
        a = np.asarray(arrays[k])
        h.update(f"{k}{a.dtype.str}{a.shape}".encode())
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


def temp_path(path: pathlib.Path) -> pathlib.Path:
    """The temporary name ``path`` is written through: hidden, this process's own (two processes
    never share one) and ending in ``path``'s own name (a writer that picks a format by the
    extension, e.g. matplotlib, still sees it)."""
    return path.with_name(f".tmp-{os.getpid()}-{path.name}")


def remove_temp_files(folder, name: str = "*") -> None:
    """Remove the temporary files (:func:`temp_path`) of ``name`` (default: of every file) in
    ``folder``: those of a process killed while writing (SIGKILL, a power cut). Called only by the
    owner of the lock that guards them (a result folder's, a checkpoint path's), so no other
    process is writing them."""
    pattern = re.compile(r"\.tmp-\d+-" + (".+" if name == "*" else re.escape(name)))
    for tmp in pathlib.Path(folder).glob(".tmp-*"):
        if pattern.fullmatch(tmp.name):
            with contextlib.suppress(OSError):
                tmp.unlink()


@contextlib.contextmanager
def atomic_path(path):
    """A temporary path (:func:`temp_path`) to write ``path`` through: renamed onto ``path``
    (:func:`replace_durably`) when the block ends, removed when anything fails (a full disk, a
    read-only folder, an interrupt), so a failed write leaves the old file or none, never a part.
    A file-system error of the write or the rename (an ``OSError`` with an errno, about the
    temporary file or no file) is raised naming ``path``, not the temporary name; any other error
    (e.g. a library that cannot be loaded while the file is drawn) propagates as it is."""
    path = pathlib.Path(path)
    tmp = temp_path(path)
    try:
        yield tmp
        replace_durably(tmp, path)
    except OSError as e:
        if e.errno is None or e.filename not in (None, str(tmp), tmp):
            raise
        raise OSError(e.errno, e.strerror or str(e), str(path)) from e
    finally:
        with contextlib.suppress(OSError):
            tmp.unlink(missing_ok=True)


class PathLockedError(RuntimeError):
    """The lock of a path is held by another run (the message names the path)."""


class PathLock:
    """An exclusive, non-blocking ``flock`` on ``lock_file`` while a run owns what it guards (a
    result folder, a checkpoint file). A second lock of the same file, from this process or
    another, raises :class:`PathLockedError` (``what`` names the guarded thing in its message).

    The lock file holds the owner's process id and is removed on release; removing it never
    raises (a read-only or vanished folder), so the error that ended the run is the one reported.
    A lock whose file was removed and re-created while it was being taken is taken again on the
    new file, so two owners never hold locks on two different files of one name."""

    def __init__(self, lock_file, what: str):
        self.path = pathlib.Path(lock_file)
        self.what = what
        self._fd = None

    def acquire(self) -> "PathLock":
        import fcntl

        while True:
            fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o644)
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                os.close(fd)
                raise PathLockedError(f"{self.what} is in use by another run (its lock {self.path} is held)") from None
            except BaseException:
                os.close(fd)
                raise
            try:
                same = os.path.samestat(os.fstat(fd), os.stat(self.path))
            except FileNotFoundError:
                same = False
            if same:
                break
            os.close(fd)  # the previous owner removed the file between our open and our lock: again
        self._fd = fd
        with contextlib.suppress(OSError):  # the pid is for people; the flock is the lock
            os.ftruncate(fd, 0)
            os.write(fd, str(os.getpid()).encode())
        return self

    def release(self) -> None:
        fd, self._fd = self._fd, None
        if fd is None:
            return
        with contextlib.suppress(OSError):
            self.path.unlink(missing_ok=True)  # while still held: nobody can lock the removed file
        with contextlib.suppress(OSError):
            os.close(fd)  # closing the file releases the flock

    def __enter__(self):
        return self.acquire()

    def __exit__(self, *exc):
        self.release()


_HELD: dict[str, list] = {}  # lock file -> [PathLock, number of this process's Checkpoints using it]
_HELD_GUARD = threading.Lock()


def _hold(lock_file: pathlib.Path, what: str) -> str:
    """Take (or share, within this process) the lock of a checkpoint path; returns its key."""
    key = str(lock_file.resolve())
    with _HELD_GUARD:
        if key in _HELD:
            _HELD[key][1] += 1
        else:
            _HELD[key] = [PathLock(lock_file, what).acquire(), 1]
    return key


def _unhold(key: str) -> None:
    with _HELD_GUARD:
        entry = _HELD.get(key)
        if entry is None:
            return
        entry[1] -= 1
        if entry[1] == 0:
            del _HELD[key]
            entry[0].release()


class Checkpoint:
    """One run's checkpoint file (see the module docstring). Made, it holds the path's lock
    (:class:`PathLock` on ``.NAME.lock`` beside it) until :meth:`close` or until it is no longer
    referenced (the run returned, or the error it raised was dropped); a path that a run in
    another process holds is refused with :class:`CheckpointError`. Within one process the lock
    is shared (a notebook that re-runs a cell after an interrupt resumes even while the old
    traceback still holds the first run's checkpoint), so runs in threads of one process must
    not share a path."""

    def __init__(self, path, digest: str):
        self.path = pathlib.Path(path)
        if self.path.exists() and self.path.is_dir():
            raise ValueError(f"checkpoint {self.path} is a folder; give a file path (e.g. run.ckpt.npz)")
        if not self.path.parent.is_dir():
            raise ValueError(f"checkpoint folder {self.path.parent} does not exist")
        self.digest = digest
        try:
            key = _hold(self.path.with_name(f".{self.path.name}.lock"), f"checkpoint {self.path}")
        except PathLockedError as e:
            raise CheckpointError(f"{e}; give each concurrent run its own checkpoint path") from None
        self._release = weakref.finalize(self, _unhold, key)
        remove_temp_files(self.path.parent, self.path.name)  # a killed run's partial write

    def close(self) -> None:
        """Release the path's lock (also done when the checkpoint is garbage collected)."""
        self._release()

    def save(self, carry, history, done: int) -> None:
        """Write ``carry`` (a pytree), ``history`` (the records so far) and ``done`` chunks atomically."""
        arrays = {f"c{i}": np.asarray(a) for i, a in enumerate(jax.tree.leaves(jax.device_get(carry)))}
        arrays.update({f"h{i}": np.asarray(a) for i, a in enumerate(jax.tree.leaves(history))})
        with atomic_path(self.path) as tmp, open(tmp, "wb") as f:
            np.savez(f, digest=np.asarray(self.digest), done=np.asarray(done), content=np.asarray(_content_digest(arrays)),
                     **arrays)

    def load(self, carry_template, history_template, *, chunks: int | None = None):
        """``(carry, history, done)`` from the file, or None when there is none yet.

        Raises :class:`CheckpointError` when the file belongs to another run, cannot be read, fails its
        content digest, holds a chunk count outside ``[1, chunks]`` or leaves whose shapes or dtypes
        differ from the templates'."""
        if not self.path.exists():
            return None
        c_templates, h_templates = jax.tree.leaves(carry_template), jax.tree.leaves(history_template)
        try:
            with np.load(self.path) as z:
                digest, done = str(z["digest"]), int(z["done"])
                content = str(z["content"]) if "content" in z.files else None
                arrays = {k: z[k] for k in z.files if k[0] in "ch" and k[1:].isdigit()}
        except Exception as e:  # noqa: BLE001  (a truncated or foreign file)
            raise CheckpointError(f"checkpoint {self.path} cannot be read ({type(e).__name__}: {e}); "
                                  "delete it to start afresh") from None
        if digest != self.digest:
            raise CheckpointError(f"checkpoint {self.path} belongs to another run (problem or its config or code, "
                                  "optimizer, iterations, checkpoint_every, seeds, params or x0 differ); delete it or "
                                  "choose another path")
        if content is None or content != _content_digest(arrays):
            raise CheckpointError(f"checkpoint {self.path} is damaged (its content digest does not match); delete it "
                                  "to start afresh")
        if done < 1 or (chunks is not None and done > chunks):
            raise CheckpointError(f"checkpoint {self.path} says {done} chunks are done, outside 1 ... {chunks}; "
                                  "delete it to start afresh")
        leaves = {}
        for prefix, templates in (("c", c_templates), ("h", h_templates)):
            got = [arrays.get(f"{prefix}{i}") for i in range(len(templates))]
            for i, (a, t) in enumerate(zip(got, templates)):
                # a history leaf is the template record (runs, ...) with an iteration axis after the first
                want_shape = tuple(t.shape) if prefix == "c" else (tuple(t.shape[:1]), tuple(t.shape[1:]))
                got_shape = None if a is None else (
                    tuple(a.shape) if prefix == "c" else (tuple(a.shape[:1]), tuple(a.shape[2:])))
                if a is None or got_shape != want_shape or np.dtype(a.dtype) != np.dtype(t.dtype):
                    raise CheckpointError(
                        f"checkpoint {self.path}: leaf {prefix}{i} is "
                        f"{'missing' if a is None else f'{a.dtype}{tuple(a.shape)}'}, the run expects "
                        f"{np.dtype(t.dtype)}{tuple(t.shape)}; delete it to start afresh")
            leaves[prefix] = got
        if len(arrays) != len(c_templates) + len(h_templates):
            raise CheckpointError(f"checkpoint {self.path} holds {len(arrays)} arrays, the run has "
                                  f"{len(c_templates) + len(h_templates)}; delete it to start afresh")
        carry = jax.tree.unflatten(jax.tree.structure(carry_template), leaves["c"])
        history = jax.tree.unflatten(jax.tree.structure(history_template), leaves["h"])
        return carry, history, done
