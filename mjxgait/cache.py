"""JAX's persistent compilation cache, so that a second run does not recompile.

The cache lives in ``$JAX_COMPILATION_CACHE_DIR`` if set, else ``.jax_cache`` in the current
directory (the Makefile points it at the repository root). Delete the folder to clear it.
"""

from __future__ import annotations

import os
import pathlib

import jax


def enable(path: str | os.PathLike | None = None) -> pathlib.Path:
    """Turn the persistent compilation cache on and return its folder."""
    folder = pathlib.Path(path or os.environ.get("JAX_COMPILATION_CACHE_DIR") or ".jax_cache").resolve()
    folder.mkdir(parents=True, exist_ok=True)
    jax.config.update("jax_compilation_cache_dir", str(folder))
    jax.config.update("jax_persistent_cache_min_compile_time_secs", 0.5)
    jax.config.update("jax_persistent_cache_min_entry_size_bytes", 0)
    return folder


def release_compiled() -> None:
    """Drop every compiled program held in memory: JAX's jit caches and this package's caches of jitted
    whole runs and landscapes. A long notebook or script that builds many experiments calls it between
    them so their executables do not accumulate; the persistent cache on disk keeps a recompile cheap."""
    import gc

    from mjxgait import landscape, loop

    loop.clear_compiled()
    landscape.clear_jitted()
    jax.clear_caches()
    gc.collect()
