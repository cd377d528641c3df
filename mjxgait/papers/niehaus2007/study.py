"""The niehaus2007 studies as compiled runs: the five directions (sec. VI-B), the swarm-size x
neighbourhood study (sec. VI-A, Fig. 8) and the Table III re-runs."""

from __future__ import annotations

import jax
import jax.numpy as jnp
import numpy as np

from mjxgait import experiments, loop
from mjxgait.papers.niehaus2007.config import DIRECTIONS

STUDY_CELLS: tuple[tuple[int, str], ...] = ((12, "full"), (12, "k_random"), (20, "full"), (20, "k_random"))
"""sec. VI-A / Fig. 8 left: swarm sizes 12 and 20 x neighbourhoods full and k-random."""


def run_directions(directions=DIRECTIONS, *, seeds: int = 1, key=None, **overrides) -> dict:
    """One ``run_seeds`` call per walk direction (sec. VI-B): ``{direction: mjxgait.Result}``."""
    key = jax.random.PRNGKey(0) if key is None else key
    out = {}
    for i, d in enumerate(directions):
        exp = experiments.get("niehaus2007", direction=float(d), **overrides)
        out[float(d)] = loop.run_seeds(exp.problem, exp.optimizer, seeds=seeds, iterations=exp.iterations,
                                       key=jax.random.fold_in(key, i))
    return out


def run_study(cells=STUDY_CELLS, *, seeds: int = 50, key=None, **overrides) -> dict:
    """The simulator study of sec. VI-A: one ``run_seeds`` call per (swarm size, neighbourhood) cell (the swarm
    size and the topology are static structure, so four compiled calls); every cell uses the same seed keys.
    Returns ``{(size, topology): mjxgait.Result}``."""
    key = jax.random.PRNGKey(1) if key is None else key
    out = {}
    for size, topo in cells:
        exp = experiments.get("niehaus2007", swarm_size=int(size), topology=str(topo), **overrides)
        out[(int(size), str(topo))] = loop.run_seeds(exp.problem, exp.optimizer, seeds=seeds,
                                                     iterations=exp.iterations, key=key)
    return out


def rerun(best_full: np.ndarray, direction: float, *, n: int = 30, noise_deg: float = 1.0, key=None,
          **overrides) -> np.ndarray:
    """Table III: re-run one set ``n`` times under trial noise (servo offsets ~ N(0, noise_deg)); (n,) cm."""
    key = jax.random.PRNGKey(2) if key is None else key
    exp = experiments.get("niehaus2007", direction=float(direction), noise_deg=float(noise_deg), **overrides)
    z = exp.problem.space.reduce(jnp.asarray(best_full, jnp.float32))
    return np.asarray(exp.problem.evaluate(key, jnp.repeat(z[None], n, axis=0)))
