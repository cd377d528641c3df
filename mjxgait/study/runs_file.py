"""The ``.npz`` runs files of the paper studies that have not moved onto result folders yet: what their
notebooks store and recompute from. A study on the layer writes one standard result folder per arm
instead (:mod:`mjxgait.study.arms`); a study step's arrays are written with :func:`write_runs`."""

from __future__ import annotations

import os
import pathlib
import tempfile

import numpy as np

from mjxgait.checkpoint import replace_durably

__all__ = ["device", "other_backend", "read_runs", "should_run", "write_runs"]


def should_run(path, flag: str | None) -> bool:
    """A study notebook's ``MJXGAIT_RUN``: ``"1"`` run and write the runs file (or folder) ``path``,
    ``"0"`` recompute everything from it (it must exist), unset or empty: run only when it is missing."""
    path = pathlib.Path(path)
    if flag in (None, ""):
        return not path.exists()
    if flag not in ("0", "1"):
        raise ValueError(f"MJXGAIT_RUN must be 0, 1 or unset, got {flag!r}")
    if flag == "0" and not path.exists():
        raise FileNotFoundError(f"MJXGAIT_RUN=0 recomputes from {path}, which does not exist")
    return flag == "1"


def write_runs(path, runs: dict) -> pathlib.Path:
    """Write ``runs`` (name -> array) to ``path`` atomically: a temporary file in the same folder,
    then a rename (an interrupted run leaves the stored runs as they were)."""
    path = pathlib.Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=path.name + ".", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as f:
            np.savez_compressed(f, **runs)
        os.chmod(tmp, 0o644)
        replace_durably(pathlib.Path(tmp), path)
    except BaseException:
        pathlib.Path(tmp).unlink(missing_ok=True)
        raise
    return path


def read_runs(path) -> dict:
    """The runs file ``path`` as a dict of numpy arrays, in the order it was written."""
    with np.load(pathlib.Path(path)) as z:
        return {k: z[k] for k in z.files}


def other_backend(backend: str) -> str:
    """The backend a study re-simulates its optima on: MJX after a native run, native after an MJX
    (or MuJoCo Warp) run."""
    return "mjx" if backend == "native" else "native"


def device() -> str:
    """This machine in words (recorded in a runs file and a study's ``study.toml``)."""
    import jax

    return (f"{jax.device_count()} x {jax.devices()[0].device_kind} (jax backend {jax.default_backend()}), "
            f"{os.cpu_count()} CPU cores")
