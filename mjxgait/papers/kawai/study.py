"""The kawai studies: the exhaustive landscape (§4), the offline table problem and Fig. 6's bars as
compiled runs."""

from __future__ import annotations

import jax
import jax.numpy as jnp
import numpy as np

from mjxgait import loop
from mjxgait.landscape import Landscape, exhaustive, table_problem
from mjxgait.papers.kawai.config import KawaiConfig
from mjxgait.papers.kawai.experiment import optimizer, problem

def landscape(config: KawaiConfig | None = None, key: jax.Array | None = None) -> Landscape:
    """The exhaustive 512-point landscape (§4: "dataset obtained by exhaustive search in advance"),
    every timing thrown ``config.trials`` times, in one batch."""
    config = config or KawaiConfig()
    return exhaustive(problem(config), key=key)


def table(land: Landscape):
    """The offline problem on a recorded landscape (§4: the optimizers run on the table)."""
    return table_problem(land.space, land.fitness, name="kawai_table")


def initial_values(method: str, runs: int, key: jax.Array | None = None) -> np.ndarray:
    """Warm starts of §4: every t_init in [-5, 2] on the diagonal, ``runs`` times each (HC: 1,
    PSO: 10); plain PSO: ``runs`` random integer starts (80)."""
    if method == "pso":
        k = jax.random.PRNGKey(0) if key is None else key
        return np.asarray(jax.random.randint(k, (runs, 3), -5, 3), np.float32)
    t = np.repeat(np.arange(-5, 3, dtype=np.float32), runs)
    return np.stack([t, t, t], axis=1)


#: Fig. 6's bars: (label, method, release, swarm size, runs per initial value (PSO: random starts))
FIG6_BARS = (
    ("HC", "hc", None, None, 1),
    ("FR-HC shoulder", "fr_hc", "shoulder", None, 1),
    ("FR-HC waist", "fr_hc", "waist", None, 1),
    ("FR-HC knee", "fr_hc", "knee", None, 1),
    ("PSO N=8", "pso", None, 8, 80),
    ("PSO N=20", "pso", None, 20, 80),
    ("FR-PSO shoulder", "fr_pso", "shoulder", 8, 10),
    ("FR-PSO waist", "fr_pso", "waist", 8, 10),
    ("FR-PSO knee", "fr_pso", "knee", 8, 10),
)


def fig6(problem_, *, iterations: int = 40, pso_runs: int = 10, random_starts: int = 80,
         key: jax.Array | None = None, bars=FIG6_BARS) -> dict:
    """Fig. 6 analogue on ``problem_`` (the table of :func:`table`, or the live problem): every bar
    of :data:`FIG6_BARS` over all 8 initial values (HC once each, PSO ``pso_runs`` times each;
    plain PSO ``random_starts`` random initial values), each bar one compiled :func:`mjxgait.run_seeds`.

    Returns ``{label: {"x0": (runs, 3), "evaluations": (runs,), "best_f": (runs,), "best_x": (runs, 3),
    "done": (runs,)}}`` as numpy arrays; ``best_x`` rounded to the integer timing the problem
    evaluated (a PSO moves continuously; the space rounds), ``done``: the method had stopped itself
    within ``iterations``.
    """
    key = jax.random.PRNGKey(0) if key is None else key
    out = {}
    for i, (label, method, release, n, runs) in enumerate(bars):
        runs = random_starts if method == "pso" else (pso_runs if method == "fr_pso" else runs)
        k_x0, k_run = jax.random.split(jax.random.fold_in(key, i))
        x0 = initial_values(method, runs, k_x0)
        opt = optimizer(method, release or "shoulder", n or 8)
        r = loop.run_seeds(problem_, opt, seeds=x0.shape[0], key=k_run, iterations=iterations, x0=jnp.asarray(x0))
        out[label] = {"x0": x0, "evaluations": np.asarray(r.evaluations), "best_f": np.asarray(r.best_f),
                      "best_x": np.round(np.asarray(r.best_x)), "done": np.asarray(r.history.done[:, -1])}
    return out
