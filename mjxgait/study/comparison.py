"""Seed statistics over result folders and the every-method comparison (``mjxgait compare``).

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
import pathlib
import warnings
from collections.abc import Iterable

import jax
import jax.numpy as jnp
import numpy as np

from mjxgait import results
from mjxgait.fitness import FALL_SCORE
from mjxgait.optim.wrappers import with_budget
from mjxgait.study.stats import holm, median_ci, median_ci_reason, wilcoxon

__all__ = ["FirstIterationWarning", "best_at_budget", "compare", "comparison_markdown", "default_methods", "evaluations_to_reach", "first_iteration_fell", "fuse_groups",
           "load", "optimizer_signature", "paired_tests", "params_shape", "plot_comparison", "seed_statistics",
           "signature", "stack_params", "write_rows", "write_table"]


class FirstIterationWarning(UserWarning):
    """A method's whole first iteration scored the fall or the invalid score (every candidate fell
    or blew up): its start (the initial range, the step) is no gait, and what it scores after is
    what it found from nothing; :func:`compare` and ``mjxgait run`` warn once."""


def first_iteration_fell(history, invalid_fitness: float = FALL_SCORE) -> np.ndarray:
    """(seeds,) bool: every counted candidate of the seed's first iteration scored the fall score
    (:data:`mjxgait.fitness.FALL_SCORE`) or ``invalid_fitness`` (no valid candidate, or the best
    and the mean of the valid ones both one of those scores). ``history`` has a leading seed axis
    or none."""
    best = np.atleast_2d(np.asarray(history.iteration_best, np.float64))[:, 0]
    try:
        mean = np.atleast_2d(np.asarray(history.mean, np.float64))[:, 0]
    except (AttributeError, KeyError, TypeError):  # an optimizer without population metrics
        mean = best
    scores = np.array([FALL_SCORE, invalid_fitness], np.float64)
    fell = np.isin(best, scores) & np.isin(mean, scores)
    return ~np.isfinite(best) | fell


def first_iteration_message(fell: dict) -> str | None:
    """One line for ``{label: (seeds fallen, seeds)}`` of the runs whose whole first iteration
    fell (None where none did)."""
    hit = {k: v for k, v in fell.items() if v[0]}
    if not hit:
        return None
    return ("the whole first iteration scored the fall (or invalid) score — every start candidate fell — for "
            + "; ".join(f"{k} ({a} of {n} seeds)" for k, (a, n) in hit.items())
            + ": those scores are found from no working gait (narrow the space's initial range around a "
              "standing pose, or a smaller initial step)")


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


def seed_statistics(values, level: float = 0.95) -> dict:
    """Median, quartiles, the median's confidence interval, mean, best and n of the valid (finite)
    per-seed values, and ``invalid``, the count of the others (a seed with no valid best: study rule 8).
    NaN statistics when no seed is valid."""
    v = np.asarray(values, dtype=np.float64).reshape(-1)
    ok = v[np.isfinite(v)]
    nan = float("nan")
    if ok.size == 0:
        return {"n": 0, "invalid": int(v.size), "median": nan, "q1": nan, "q3": nan, "ci_low": nan, "ci_high": nan,
                "mean": nan, "best": nan}
    q1, med, q3 = np.percentile(ok, [25, 50, 75])
    lo, hi = median_ci(ok, level)
    return {"n": int(ok.size), "invalid": int(v.size - ok.size), "median": float(med), "q1": float(q1),
            "q3": float(q3), "ci_low": lo, "ci_high": hi, "mean": float(ok.mean()), "best": float(ok.max())}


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
    stats_cols = ["n", "invalid", "median", "q1", "q3", "ci_low", "ci_high", "mean", "best"]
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


def signature(fn, *args) -> tuple:
    """What ``fn(*args)`` computes, as a comparable value: its jaxpr text and constants (traced, not
    compiled). Two functions with equal signatures compute the same thing of their arguments;
    ``None`` where the jaxpr holds a host callback (its closure is invisible to the jaxpr, so the
    sameness cannot be shown)."""
    closed = jax.make_jaxpr(fn)(*args)
    text = str(closed.jaxpr)
    if "callback" in text:
        return None
    return text, tuple((np.asarray(c).dtype.str, np.asarray(c).shape, np.asarray(c).tobytes()) for c in closed.consts)


def optimizer_signature(opt, space) -> tuple | None:
    """:func:`signature` of one ``init -> ask -> tell -> done`` of ``opt`` on ``space`` as a function
    of its params: optimizers with equal signatures differ only in their params, so their runs are
    one :func:`mjxgait.run_sweep` over the stacked params."""
    def step(key, params):
        state = opt.init(key, space, params)
        ask, state = opt.ask(key, state, params)
        state, metrics = opt.tell(key, state, ask, jnp.sum(ask.x, axis=-1), params)
        return state, metrics, opt.done(state, params), opt.best(state)

    return signature(step, jax.random.PRNGKey(0), opt.default_params)


def stack_params(params: list):
    """Params of one family (same structure and shapes) stacked on a leading axis of settings."""
    return jax.tree.map(lambda *a: jnp.stack([jnp.asarray(x) for x in a]), *params)


def fuse_groups(items: dict, key_of) -> list[list]:
    """Names of ``items`` grouped by ``key_of(item)`` (None: a group of its own), in first-seen order."""
    groups: dict = {}
    out: list[list] = []
    for name, item in items.items():
        k = key_of(item)
        if k is None:
            out.append([name])
        elif k in groups:
            groups[k].append(name)
        else:
            groups[k] = [name]
            out.append(groups[k])
    return out


def params_shape(params):
    """A params pytree's structure and its leaves' shapes and dtypes (what must agree to stack them)."""
    return jax.tree.structure(params), tuple((np.shape(a), np.asarray(a).dtype.str) for a in jax.tree.leaves(params))


def _as_method(made):
    """A factory's result as ``(optimizer, params)`` (params None: the optimizer's defaults)."""
    if made is None:
        return None
    if isinstance(made, tuple):
        opt, params = made
        return opt, (opt.default_params if params is None else params)
    return made, made.default_params


def paired_tests(values: dict, reference: str, level: float = 0.95) -> dict:
    """Each method's per-seed values against ``reference``'s on the same seeds (paired).

    Returns ``{method: {"median_diff", "diff_ci_low", "diff_ci_high", "p_wilcoxon", "p_holm"}}``:
    the median of the per-seed differences (method - reference; positive: better, fitness is
    maximised) with its distribution-free confidence interval (:func:`median_ci` of the
    differences), the two-sided Wilcoxon signed-rank p-value (scipy; zero differences dropped, 1.0
    when every difference is zero) and Holm's step-down adjustment of those p-values over the
    methods compared (family-wise error over one problem's table). The reference's own entry is NaN.
    """
    ref = np.asarray(values[reference], np.float64)
    out, ps = {}, {}
    for m, v in values.items():
        if m == reference:
            continue
        v = np.asarray(v, np.float64)
        if v.shape != ref.shape:
            raise ValueError(f"{m} has {v.shape} values, the reference {reference} {ref.shape}: not paired")
        d = v - ref
        lo, hi = median_ci(d, level)
        ok = np.isfinite(d)
        if not ok.any() or np.all(d[ok] == 0):
            p = 1.0 if ok.any() else float("nan")
        else:
            p = wilcoxon(d[ok]).p
        out[m] = {"median_diff": float(np.median(d)), "diff_ci_low": lo, "diff_ci_high": hi, "p_wilcoxon": p,
                  "ci_note": median_ci_reason(d.size, level) or ""}
        ps[m] = p
    for m, p in holm(ps).items():
        out[m]["p_holm"] = p
    nan = float("nan")
    out[reference] = {"median_diff": nan, "diff_ci_low": nan, "diff_ci_high": nan, "p_wilcoxon": nan, "p_holm": nan,
                      "ci_note": ""}
    return out


def _run_group(problem, members: dict, *, evaluations, seeds, key, progress, max_doublings: int = 5):
    """One compiled call for methods of one family (``{name: (optimizer, params)}`` with equal
    optimizer signatures): :func:`mjxgait.run_sweep` over their stacked params, every one stopped at
    the budget. Iterations start at ``ceil(budget / population)``; while some seed has counted fewer
    evaluations and is not done (a family that counts less than its population per iteration: a
    hill climber's revisits, a steady-state EA's initial phase) the group runs again (a new compile)
    with iterations scaled by the slowest seed's counting rate (x 1.25, at least doubled)."""
    from mjxgait import loop

    names = list(members)
    opt = with_budget(members[names[0]][0], evaluations)
    iterations = -(-int(evaluations) // opt.population_size)
    for _ in range(max_doublings + 1):
        if len(names) == 1:
            r = loop.run_seeds(problem, opt, seeds=seeds, iterations=iterations, key=key,
                               params=members[names[0]][1], progress=progress)
            per = {names[0]: r}
        else:
            r = loop.run_sweep(problem, opt, stack_params([members[n][1] for n in names]), seeds=seeds,
                               iterations=iterations, key=key, progress=progress)
            per = {n: jax.tree.map(lambda a, i=i: a[i], r) for i, n in enumerate(names)}
        used = [np.asarray(x.history.evaluations)[:, -1][(np.asarray(x.history.evaluations)[:, -1] < evaluations)
                                                        & ~np.asarray(x.history.done)[:, -1]] for x in per.values()]
        used = np.concatenate(used)
        if used.size == 0:
            break
        # the slowest-counting seed sets the length of the next (and usually last) try
        iterations = max(2 * iterations, -(-int(1.25 * iterations * evaluations) // max(int(used.min()), 1)))
    return per, iterations


def compare(problems: dict, methods: dict, *, evaluations: int, seeds: int = 100, key=None,
            progress: bool = False, reference: str | None = None, return_seeds: bool = False, log=None):
    """Every method on every problem at exactly equal budgets of counted evaluations.

    Args:
      problems: ``{name: Problem}``.
      methods: ``{name: factory}`` where ``factory(problem)`` returns an optimizer for that problem,
        ``(optimizer, params)`` (a family's optimizer with other hyperparameters), or None where
        the method does not apply.
      evaluations: the budget per run. Every method runs under :func:`with_budget`: it counts
        candidates in the order asked and stops at exactly ``evaluations``, so its score (the best
        of its history, :func:`best_at_budget`) is the best of exactly its first ``evaluations``
        counted evaluations, whatever its population size; one that converges earlier keeps its best.
      seeds: runs per (problem, method), the same PRNG keys for every method (paired seeds).
      reference: the method the paired tests compare every other method with (default:
        ``"CMA-ES (evosax)"`` where it ran, else the first method).
      return_seeds: also return one row per (problem, method, seed).
      log: ``log(text)`` for what is fused and run (default: nothing).

    Methods whose optimizers have equal :func:`optimizer_signature` (one family, one static
    structure, other params) run as **one** compiled :func:`mjxgait.run_sweep`.

    Returns:
      ``(rows, curves)`` (``(rows, curves, seed_rows)`` with ``return_seeds``): a row per
      (problem, method) with :func:`seed_statistics` of the score, ``budget_reached`` (fraction of
      seeds that used the whole budget), ``evals_to_90`` (median over seeds of the counted
      evaluations after which the best first reached 90 % of the way from the problem's median
      first-iteration best to the best median score of all methods; per-iteration resolution, never
      above the budget; NaN when fewer than half the seeds get there), the paired tests against
      the reference (:func:`paired_tests`) and ``fused_with`` (the methods of the same compiled
      call); ``curves[problem][method] = (evaluations (iterations,), best (seeds, iterations))``.
    """

    key = jax.random.PRNGKey(0) if key is None else key
    log = log or (lambda text: None)
    rows, curves, seed_rows, fell = [], {}, [], {}
    for pname, problem in problems.items():
        made = {}
        for mname, factory in methods.items():
            m = _as_method(factory(problem))
            if m is not None:
                made[mname] = m
        if not made:
            continue

        def group_key(m):
            opt, params = m
            sig = optimizer_signature(opt, problem.space)
            return None if sig is None else (sig, params_shape(params))

        groups = fuse_groups(made, group_key)
        runs = {}
        for g in groups:
            if len(g) > 1:
                log(f"{pname}: fused into one compiled call: {', '.join(g)}")
            per, iters = _run_group(problem, {n: made[n] for n in g}, evaluations=evaluations, seeds=seeds,
                                    key=key, progress=progress)
            for n in g:
                runs[n] = (per[n].history, best_at_budget(per[n].history, evaluations), g)
        curves[pname] = {n: (np.median(np.asarray(h.evaluations), axis=0), np.asarray(h.best))
                         for n, (h, _, _) in runs.items()}
        start = np.median([np.median(np.asarray(h.iteration_best)[:, 0]) for h, _, _ in runs.values()])
        top = max(np.median(b) for _, b, _ in runs.values())
        threshold = start + 0.9 * (top - start)
        ref = reference if reference is not None else ("CMA-ES (evosax)" if "CMA-ES (evosax)" in runs else next(iter(runs)))
        if ref not in runs:
            raise ValueError(f"reference method {ref!r} did not run on {pname}; ran: {', '.join(runs)}")
        tests = paired_tests({n: b for n, (_, b, _) in runs.items()}, ref)
        for mname, (h, _, _) in runs.items():
            f = first_iteration_fell(h, problem.invalid_fitness)
            fell[f"{mname} on {pname}"] = (int(f.sum()), int(f.size))
        for mname, (h, b, g) in runs.items():
            reach = evaluations_to_reach(h, threshold)
            ev = np.asarray(h.evaluations)[:, -1]
            rows.append({"problem": pname, "method": mname, "evaluations": int(evaluations), **seed_statistics(b),
                         "budget_reached": float(np.mean(ev >= evaluations)),
                         "evals_to_90": float(np.nanmedian(reach)) if np.mean(np.isfinite(reach)) >= 0.5 else float("nan"),
                         "reference": ref, **tests[mname], "fused_with": ";".join(x for x in g if x != mname)})
            for s in range(b.shape[0]):
                seed_rows.append({"problem": pname, "method": mname, "seed": s, "score": float(b[s]),
                                  "evaluations": int(ev[s]), "done_early": bool(ev[s] < evaluations),
                                  "evals_to_90": float(reach[s])})
    message = first_iteration_message(fell)
    if message is not None:  # once per comparison
        warnings.warn(f"compare: {message}", FirstIterationWarning, stacklevel=2)
    return (rows, curves, seed_rows) if return_seeds else (rows, curves)


def comparison_markdown(rows: list[dict]) -> str:
    """The rows of :func:`compare` as a Markdown table (with the paired test against the reference
    where the rows have one)."""
    paired = any("p_wilcoxon" in r for r in rows)
    head = "| problem | method | median best | IQR | 95 % CI of the median | evaluations to 90 % |"
    rule = "|:--|:--|--:|--:|--:|--:|"
    if paired:
        head += " median diff. vs reference (95 % CI) | Wilcoxon p (Holm) |"
        rule += "--:|--:|"
    lines = [head, rule]
    for r in rows:
        ev = "—" if not np.isfinite(r["evals_to_90"]) else f"{r['evals_to_90']:.0f}"
        line = (f"| {r['problem']} | {r['method']} | {r['median']:.4g} | {r['q1']:.4g} – {r['q3']:.4g} | "
                f"{_interval(r['ci_low'], r['ci_high'], r.get('n'))} | {ev} |")
        if paired:
            if r.get("method") == r.get("reference") or not np.isfinite(r.get("p_wilcoxon", np.nan)):
                line += " reference | — |" if r.get("method") == r.get("reference") else " — | — |"
            else:
                diff = (f"{r['diff_ci_low']:+.4g} – {r['diff_ci_high']:+.4g}"
                        if np.isfinite(r["diff_ci_low"]) and np.isfinite(r["diff_ci_high"])
                        else f"no CI: {r.get('ci_note') or 'no finite pairs'}")
                line += f" {r['median_diff']:+.4g} ({diff}) | {r['p_wilcoxon']:.2g} ({r['p_holm']:.2g}) |"
        lines.append(line)
    return "\n".join(lines)


def _interval(lo: float, hi: float, n) -> str:
    """``lo – hi``, or why the interval is missing (:func:`median_ci_reason`) instead of ``nan – nan``."""
    if np.isfinite(lo) and np.isfinite(hi):
        return f"{lo:.4g} – {hi:.4g}"
    reason = median_ci_reason(int(n)) if n is not None and int(n) > 0 else None
    return f"no CI: {reason or 'no valid seed'}"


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
    """The methods of ``mjxgait compare``: every optimizer family on a continuous box, each with its
    published defaults, sized for the problem (``factory(problem) -> optimizer`` or ``(optimizer,
    params)``); annealing schedules span ``evaluations``.

    * PSO: SPSO-2006 with the full (gbest) and the k-random topology, SPSO-2007, and a gbest PSO
      with ``w = 0.7, c1 = c2 = 1.5`` on SPSO-2006's structure (swarm ``10 + 2 sqrt(D)``, no velocity
      clamp): the same static structure as "SPSO-2006 (full)", so the two are one compiled call;
    * CMA-ES through evosax (population ``4 + 3 ln D``; skipped without evosax);
    * simulated annealing (16 chains) and stretched SA (16 chains, four outer iterations over the
      budget, the stretched neighbourhood 5 % of the box diagonal);
    * the steady-state EA (population 30, 10 steps per iteration);
    * lattice hill climbing over the 2 D axis neighbours, step 5 % of the range, restarted at a
      random point whenever it is stuck (only where every coordinate has the same range: its
      step is one number);
    * Kohl & Stone's finite-difference policy gradient (15 perturbations of 5 % of the range).
    """
    from mjxgait import optim

    def cma(p):
        try:
            from evosax.algorithms import CMA_ES
        except ImportError:  # evosax is optional: the comparison goes on without it
            return None
        return optim.from_evosax(CMA_ES(population_size=4 + int(3 * np.log(p.space.dim)),
                                        solution=jnp.zeros(p.space.dim)))

    def gbest(p):
        opt = optim.PSO.spso2006(dim=p.space.dim, topology="full")
        pr = opt.default_params
        return opt, pr.replace(inertia_w=jnp.full_like(pr.inertia_w, 0.7), c1=jnp.asarray(1.5, jnp.float32),
                               c2=jnp.asarray(1.5, jnp.float32))

    def hill(p):
        b = p.space.bounds()
        width = np.asarray(b.upper - b.lower)
        if not np.allclose(width, width[0]):
            return None
        return optim.restarts(optim.HillClimb(dim=p.space.dim, neighbourhood="axis", step=0.05 * float(width[0]),
                                              memory=max(1024, 2 * p.space.dim + 1)))

    def ssa(p):
        b = p.space.bounds()
        diag = float(np.sqrt(np.sum(np.square(np.asarray(b.upper - b.lower)))))
        return optim.StretchedSA(chains=16, steps=max(1, evaluations // (16 * 4)), max_solutions=4, patience=4,
                                 epsilon=0.05 * diag)

    return {
        "SPSO-2006 (full)": lambda p: optim.PSO.spso2006(dim=p.space.dim, topology="full"),
        "PSO (gbest, w=0.7, c=1.5)": gbest,
        "SPSO-2006 (k-random)": lambda p: optim.PSO.spso2006(dim=p.space.dim),
        "SPSO-2007": lambda p: optim.PSO.spso2007(dim=p.space.dim),
        "CMA-ES (evosax)": cma,
        "SA (16 chains)": lambda p: optim.SimulatedAnnealing(chains=16, steps=max(1, evaluations // 16)),
        "StretchedSA (16 chains)": ssa,
        "SteadyStateEA (P=30)": lambda p: optim.SteadyStateEA(population=30, batch=10),
        "HillClimb (axis, restarts)": hill,
        "PolicyGradient (Kohl-Stone)": lambda p: optim.PolicyGradient(perturbations=15, epsilon=0.05, eta=0.1),
    }


def write_rows(rows: list[dict], path) -> None:
    """Rows (dicts with the same keys) as CSV, written atomically."""
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=list(rows[0]))
    w.writeheader()
    w.writerows(rows)
    results.atomic_write(pathlib.Path(path), buf.getvalue())
