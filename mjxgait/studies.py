"""Seed-statistics studies over result folders.

* :func:`load` gathers any number of result folders (:mod:`mjxgait.results`) into one table, a
  row per seed x folder, with the folder's config values as ``config.KEY`` columns — a pandas
  DataFrame when pandas is installed (``pip install mjxgait[studies]``), else a list of dicts;
* :func:`seed_statistics` — median, interquartile range and a distribution-free 95 % confidence
  interval of the median (order statistics of the binomial(n, 1/2)) of per-seed values;
* :func:`write_table` — one row per folder (sweep cell) with those statistics, as CSV;
* :func:`compare` — every method on every problem at an equal evaluation budget over paired
  seeds: the table (median, IQR, CI, evaluations to 90 %) and curves of :func:`plot_comparison`;
"""

from __future__ import annotations

import csv
import io
import math
import pathlib
from collections.abc import Iterable

import numpy as np

from mjxgait import results

__all__ = ["best_at_budget", "compare", "comparison_markdown", "evaluations_to_reach", "load", "median_ci",
           "plot_comparison", "seed_statistics", "write_table", "should_run", "write_runs", "read_runs", "device"]


def _folders(paths) -> list[pathlib.Path]:
    if isinstance(paths, (str, pathlib.Path)):
        paths = [paths]
    out = []
    for p in paths:
        p = pathlib.Path(p)
        folder = p.parent if p.is_file() else p
        if not results.is_complete(folder):
            raise ValueError(f"{folder} holds no finished run (no summary.json)")
        out.append(folder)
    return out


def load(paths: str | pathlib.Path | Iterable, *, as_frame: bool = True):
    """A row per seed of every result folder in ``paths`` (folders, or files inside them).

    Columns: ``folder``, ``experiment``, ``seed``, ``best_fitness``, ``evaluations``, ``invalid``,
    ``initial_best``, ``seeds``, ``key``, ``iterations``, ``device`` and ``config.KEY`` for every
    config value. Raises ValueError for a folder without a finished run.
    """
    rows = []
    for folder in _folders(paths):
        cfg = results.read_config(folder)
        base = {"folder": str(folder), "experiment": cfg["experiment"], "seeds": cfg["seeds"], "key": cfg["key"],
                "iterations": cfg.get("iterations"), "device": cfg.get("provenance", {}).get("device")}
        base.update({f"config.{k}": v for k, v in cfg["config"].items()})
        with open(folder / "summary.csv", newline="") as f:
            for r in csv.DictReader(f):
                rows.append({**base, "seed": int(r["seed"]), "best_fitness": float(r["best_fitness"]),
                             "evaluations": int(r["evaluations"]), "invalid": int(r["invalid"]),
                             "initial_best": float(r["initial_best"])})
    if not as_frame:
        return rows
    try:
        import pandas as pd
    except ImportError:
        raise ImportError("studies.load(as_frame=True) needs pandas: pip install 'mjxgait[studies]' "
                          "(or pass as_frame=False for a list of dicts)") from None
    return pd.DataFrame(rows)


def median_ci(values, level: float = 0.95) -> tuple[float, float]:
    """Distribution-free confidence interval of the median: the order statistics ``x_(j)`` and
    ``x_(n+1-j)`` with the largest ``j`` such that ``P(B < j) <= (1 - level) / 2`` for
    ``B ~ binomial(n, 1/2)``, so the coverage ``1 - 2 P(B < j)`` is at least ``level`` (n = 100:
    the 40th and 61st sorted values, 96.5 %). NaN for fewer than 6 values (no such interval at 95 %)."""
    x = np.sort(np.asarray(values, dtype=np.float64).reshape(-1))
    n = x.shape[0]
    cdf = np.cumsum([math.comb(n, i) for i in range(n + 1)]) / 2.0**n
    alpha = (1.0 - level) / 2.0
    j = int(np.searchsorted(cdf, alpha, side="right"))  # P(B < j) <= alpha
    k = n + 1 - j
    if j < 1 or j >= k:
        return float("nan"), float("nan")
    return float(x[j - 1]), float(x[k - 1])


def seed_statistics(values, level: float = 0.95) -> dict:
    """Median, quartiles, the median's confidence interval, mean, best and n of per-seed values."""
    v = np.asarray(values, dtype=np.float64).reshape(-1)
    q1, med, q3 = np.percentile(v, [25, 50, 75])
    lo, hi = median_ci(v, level)
    return {"n": int(v.size), "median": float(med), "q1": float(q1), "q3": float(q3), "ci_low": lo, "ci_high": hi,
            "mean": float(v.mean()), "best": float(v.max())}


def write_table(rows, path) -> str:
    """One CSV row per folder of ``rows`` (from :func:`load`, frame or list) with
    :func:`seed_statistics` of ``best_fitness`` and its config columns; written atomically."""
    if hasattr(rows, "to_dict"):
        rows = rows.to_dict("records")
    by_folder: dict[str, list[dict]] = {}
    for r in rows:
        by_folder.setdefault(r["folder"], []).append(r)
    config_cols = sorted({k for r in rows for k in r if k.startswith("config.")})
    buf = io.StringIO()
    w = csv.writer(buf)
    stats_cols = ["n", "median", "q1", "q3", "ci_low", "ci_high", "mean", "best"]
    w.writerow(["folder", "experiment", *config_cols, *stats_cols])
    for folder, rs in by_folder.items():
        st = seed_statistics([r["best_fitness"] for r in rs])
        w.writerow([folder, rs[0]["experiment"], *[rs[0].get(c) for c in config_cols], *[st[c] for c in stats_cols]])
    text = buf.getvalue()
    results.atomic_write(pathlib.Path(path), text)
    return text


# --- the cross-method comparison ----------------------------------------------------------------
def best_at_budget(history, budget: int) -> np.ndarray:
    """Per-seed best fitness after at most ``budget`` counted evaluations: the loop's best-ever
    record at the last iteration whose cumulative evaluations do not exceed ``budget``
    (history fields (seeds, iterations)); -inf where even the first iteration exceeds it."""
    ev = np.asarray(history.evaluations)
    best = np.asarray(history.best, np.float64)
    within = ev <= budget
    last = np.where(within.any(axis=1), within.shape[1] - 1 - np.argmax(within[:, ::-1], axis=1), -1)
    return np.where(last >= 0, best[np.arange(best.shape[0]), np.maximum(last, 0)], -np.inf)


def evaluations_to_reach(history, threshold: float) -> np.ndarray:
    """Per-seed counted evaluations at which the best-ever first reaches ``threshold`` (NaN: never)."""
    ev = np.asarray(history.evaluations, np.float64)
    hit = np.asarray(history.best) >= threshold
    first = np.argmax(hit, axis=1)
    return np.where(hit.any(axis=1), ev[np.arange(ev.shape[0]), first], np.nan)


def compare(problems: dict, methods: dict, *, evaluations: int, seeds: int = 100, key=None,
            progress: bool = False) -> tuple[list[dict], dict]:
    """Every method on every problem at an equal budget of counted evaluations.

    Args:
      problems: ``{name: Problem}``.
      methods: ``{name: factory}`` where ``factory(problem)`` returns an optimizer for that problem
        (its dimension, its space), or None where the method does not apply.
      evaluations: the budget per run; each method runs ``ceil(budget / population)`` iterations
        and is scored by its best after at most ``budget`` counted evaluations
        (:func:`best_at_budget`; an optimizer that stops early keeps its best).
      seeds: runs per (problem, method), one compiled :func:`mjxgait.run_seeds` call each, the
        same keys for every method (paired seeds).

    Returns:
      ``(rows, curves)``: a row per (problem, method) with :func:`seed_statistics` of the best at
      the budget and ``evals_to_90``, the median over seeds of the evaluations until the best
      reaches 90 % of the way from the problem's median initial best to the best median final
      value of all methods (NaN when fewer than half the seeds get there); ``curves[problem]
      [method] = (evaluations (iterations,), best (seeds, iterations))`` for plots.
    """
    import jax

    from mjxgait import loop

    key = jax.random.PRNGKey(0) if key is None else key
    rows, curves, finals = [], {}, {}
    for pname, problem in problems.items():
        curves[pname], runs = {}, {}
        for mname, factory in methods.items():
            opt = factory(problem)
            if opt is None:
                continue
            iterations = -(-int(evaluations) // opt.population_size)
            r = loop.run_seeds(problem, opt, seeds=seeds, iterations=iterations, key=key, progress=progress)
            runs[mname] = (r.history, best_at_budget(r.history, evaluations))
            curves[pname][mname] = (np.median(np.asarray(r.history.evaluations), axis=0), np.asarray(r.history.best))
        start = np.median([np.median(np.asarray(h.iteration_best)[:, 0]) for h, _ in runs.values()])
        top = max(np.median(b) for _, b in runs.values())
        threshold = start + 0.9 * (top - start)
        finals[pname] = (start, top)
        for mname, (h, b) in runs.items():
            reach = evaluations_to_reach(h, threshold)
            rows.append({"problem": pname, "method": mname, "evaluations": int(evaluations),
                         **seed_statistics(b),
                         "evals_to_90": float(np.nanmedian(reach)) if np.mean(np.isfinite(reach)) >= 0.5 else float("nan")})
    return rows, curves


def comparison_markdown(rows: list[dict]) -> str:
    """The rows of :func:`compare` as a Markdown table."""
    lines = ["| problem | method | median best | IQR | 95 % CI of the median | evaluations to 90 % |",
             "|:--|:--|--:|--:|--:|--:|"]
    for r in rows:
        ev = "—" if not np.isfinite(r["evals_to_90"]) else f"{r['evals_to_90']:.0f}"
        lines.append(f"| {r['problem']} | {r['method']} | {r['median']:.4g} | {r['q1']:.4g} – {r['q3']:.4g} | "
                     f"{r['ci_low']:.4g} – {r['ci_high']:.4g} | {ev} |")
    return "\n".join(lines)


def plot_comparison(curves: dict, path=None):
    """Median best fitness vs evaluations, one panel per problem, one line per method; saved to
    ``path`` (PNG) if given. Returns the figure."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    n = len(curves)
    fig = Figure(figsize=(5.0 * n, 3.8))
    FigureCanvasAgg(fig)
    for i, (pname, methods) in enumerate(curves.items()):
        ax = fig.add_subplot(1, n, i + 1)
        for mname, (ev, best) in methods.items():
            q1, med, q3 = np.percentile(best, [25, 50, 75], axis=0)
            ax.plot(ev, med, label=mname)
            ax.fill_between(ev, q1, q3, alpha=0.15, linewidth=0)
        ax.set_title(pname)
        ax.set_xlabel("evaluations")
        ax.set_ylabel("best fitness (median, IQR)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize="x-small")
    fig.tight_layout()
    if path is not None:
        fig.savefig(path, dpi=100)
    return fig


def default_methods(evaluations: int = 2000) -> dict:
    """The methods of ``mjxgait compare``: each family with its published defaults, sized for the
    problem (``factory(problem) -> optimizer``); annealing schedules span ``evaluations``."""
    from mjxgait import optim

    def cma(p):
        try:
            from evosax.algorithms import CMA_ES
        except ImportError:  # evosax is optional: the comparison goes on without it
            return None
        import jax.numpy as jnp

        return optim.from_evosax(CMA_ES(population_size=4 + int(3 * np.log(p.space.dim)),
                                        solution=jnp.zeros(p.space.dim)))

    return {
        "PSO (gbest, w=0.7)": lambda p: optim.PSO(swarm_size=20, inertia=0.7, c1=1.5, c2=1.5, topology="full"),
        "SPSO-2006 (k-random)": lambda p: optim.PSO.spso2006(dim=p.space.dim),
        "SPSO-2006 (full)": lambda p: optim.PSO.spso2006(dim=p.space.dim, topology="full"),
        "SPSO-2007": lambda p: optim.PSO.spso2007(dim=p.space.dim),
        "CMA-ES (evosax)": cma,
        "SA (16 chains)": lambda p: optim.SimulatedAnnealing(chains=16, steps=max(1, evaluations // 16)),
    }


def write_rows(rows: list[dict], path) -> None:
    """Rows (dicts with the same keys) as CSV, written atomically."""
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=list(rows[0]))
    w.writeheader()
    w.writerows(rows)
    results.atomic_write(pathlib.Path(path), buf.getvalue())


# --- runs files of a study (what a notebook stores and recomputes from) ---------------------------
def should_run(path, flag: str | None) -> bool:
    """A study notebook's ``MJXGAIT_RUN``: ``"1"`` run and write the runs file ``path``, ``"0"``
    recompute everything from it (it must exist), unset or empty: run only when it is missing."""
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
    import os
    import tempfile

    path = pathlib.Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=path.name + ".", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as f:
            np.savez_compressed(f, **runs)
        os.chmod(tmp, 0o644)
        os.replace(tmp, path)
    except BaseException:
        os.unlink(tmp)
        raise
    return path


def read_runs(path) -> dict:
    """The runs file ``path`` as a dict of numpy arrays, in the order it was written."""
    with np.load(pathlib.Path(path)) as z:
        return {k: z[k] for k in z.files}


def device() -> str:
    """This machine in words (recorded in a runs file)."""
    import os

    import jax

    return (f"{jax.device_count()} x {jax.devices()[0].device_kind} (jax backend {jax.default_backend()}), "
            f"{os.cpu_count()} CPU cores")
