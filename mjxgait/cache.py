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
