"""The niehaus2007 studies (Niehaus, Roefer and Laue 2007) as compiled runs and the notebook's analysis.

Runs: the five directions (sec. VI-B), the swarm-size x neighbourhood study (sec. VI-A, Fig. 8) and the
Table III re-runs, plus two controls of ours (a stricter fall rule; optimising under the trial noise). Each
``*_part`` runs one part at a :class:`Budget` and returns the flat record the runs file stores
(:func:`save_runs` merges it in atomically). Analysis: small functions over the stored record (or explicit
arrays) that return numbers, Markdown tables, verdict lines and figures; ``notebooks/niehaus2007.ipynb``
only calls them.
"""

from __future__ import annotations

import ast
import dataclasses
import os
import pathlib
import tempfile
import time
from typing import Callable

import jax
import jax.numpy as jnp
import numpy as np

from mjxgait import experiments, loop, robots, sim
from mjxgait.papers.niehaus2007 import gait
from mjxgait.papers.niehaus2007.config import DIRECTIONS, MAX_STEP_MM
from mjxgait.papers.niehaus2007.experiment import omni_controller, table2

STUDY_CELLS: tuple[tuple[int, str], ...] = ((12, "full"), (12, "k_random"), (20, "full"), (20, "k_random"))
"""sec. VI-A / Fig. 8 left: swarm sizes 12 and 20 x neighbourhoods full and k-random."""

PARTS: tuple[str, ...] = ("directions", "strict", "robust", "study", "table3")
"""The parts of the notebook that simulate, in the order they run (table3 reads the directions' best sets)."""

KEY_SEED = 2007
"""The notebook's root PRNG seed: direction i uses ``fold_in(key, i)``, the strict control 50, the robust control
60 (its re-runs 100), the study ``key`` itself in every cell, the Table III re-runs ``100 + i``."""

PAPER_TABLE3: dict[float, tuple[float, float, float, float]] = {
    0.0: (140.1, 12.027, 100, 152), 90.0: (89.1, 14.072, 54, 109), 180.0: (84.1, 5.938, 68, 91),
    -45.0: (89.47, 9.677, 64, 105), -135.0: (70.87, 12.998, 36, 83)}
"""Table III: per direction (mean, sd, min, max) cm of the 30 re-runs of the best set on the real robot."""

PAPER_FORWARD_SPEED_CM_S = 17.0
"""sec. VI-B: the best forward set's top speed, about 17 cm/s."""


@dataclasses.dataclass(frozen=True)
class Budget:
    """What the notebook simulates when it runs (``MJXGAIT_RUN``), chosen by name with ``MJXGAIT_BUDGET``."""
    seeds: int = 1  # PSO runs per walk direction (the paper: one run per direction on the real robot)
    iterations: int = 25  # sec. VI-B: 25
    duration: float = 20.0  # acceleration walk, s (sec. VI-B: 20)
    directions: tuple[float, ...] = DIRECTIONS
    backend: str = "auto"  # directions, strict, robust, Table III: auto | mjx | native
    study_seeds: int = 50  # runs per cell of the 2 x 2 study (sec. VI-A)
    study_iterations: int = 25
    study_duration: float = 3.0  # the paper gives no time limit for its simulator
    study_backend: str = "auto"
    reruns: int = 30  # Table III: 30 re-runs per best set
    noise_deg: float = 1.0  # trial noise: servo offsets ~ N(0, noise_deg)
    trials: int = 3  # walks per evaluation of the robust control
    parts: tuple[str, ...] = PARTS  # what a run simulates

    def __post_init__(self):
        unknown = set(self.parts) - set(PARTS)
        if unknown:
            raise ValueError(f"unknown parts {sorted(unknown)}; choose from {PARTS}")
        if set(self.directions) - set(DIRECTIONS):
            raise ValueError(f"directions {self.directions}: choose from {DIRECTIONS}")


BUDGETS: dict[str, Budget] = {
    "paper": Budget(),
    "seeds8": Budget(seeds=8, study_duration=10.0),
    "smoke": Budget(seeds=1, iterations=2, duration=3.0, directions=(0.0,), study_seeds=1, study_iterations=1,
                    study_duration=2.0, reruns=2, trials=2, parts=("directions", "robust", "table3")),
}
"""``paper``: the budget the committed runs file holds (1 seed x 25 iterations x 20 s per direction, the 2 x 2 study
at 50 seeds x 25 iterations x 3 s walks, 30 re-runs under 1 deg, 3 trials); ``seeds8``: the notebook's former
environment defaults (8 seeds per direction, 10 s study walks); ``smoke``: the tiny budget of
tests/test_notebooks.py (no study, no strict control)."""


def budget(name: str | None = None) -> Budget:
    """The preset ``name`` of :data:`BUDGETS` (``None`` or empty: ``"paper"``)."""
    name = name or "paper"
    try:
        return BUDGETS[name]
    except KeyError:
        raise ValueError(f"unknown budget {name!r}; choose from {sorted(BUDGETS)}") from None


def run_now(flag: str | None, runs_exists: bool) -> bool:
    """``MJXGAIT_RUN``: ``"1"`` simulate, ``"0"`` only read the runs file, unset or empty: simulate only when the
    runs file is missing."""
    if flag in (None, ""):
        return not runs_exists
    if flag not in ("0", "1"):
        raise ValueError(f"MJXGAIT_RUN={flag!r}: use 0, 1 or leave it unset")
    return flag == "1"


def device_description() -> str:
    """The device line stored beside every part: accelerators, jax backend, CPU cores."""
    return (f"{jax.device_count()} x {jax.devices()[0].device_kind} (jax backend {jax.default_backend()}), "
            f"{os.cpu_count()} CPU cores")


# --- the runs file -----------------------------------------------------------------------------------

def load_runs(path) -> dict:
    """Every array of the runs file ``path`` (``{}`` if it does not exist)."""
    path = pathlib.Path(path)
    if not path.exists():
        return {}
    with np.load(path) as z:
        return {k: z[k] for k in z.files}


def save_runs(path, update: dict) -> None:
    """Merge ``update`` into the runs file ``path`` atomically (a temporary file, then os.replace)."""
    path = pathlib.Path(path)
    rec = {**load_runs(path), **update}
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=path.name + ".", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as f:
            np.savez(f, **rec)
        os.chmod(tmp, 0o644)
        os.replace(tmp, path)
    except BaseException:
        os.unlink(tmp)
        raise


# --- runs --------------------------------------------------------------------------------------------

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


def _timed_run(exp, seeds, iterations, key):
    t0 = time.perf_counter()
    r = loop.run_seeds(exp.problem, exp.optimizer, seeds=seeds, iterations=iterations, key=key)
    jax.block_until_ready(r.best_f)
    return r, time.perf_counter() - t0


def directions_part(b: Budget, key, device: str, log: Callable[[str], None] = print) -> dict:
    """sec. VI-B: full-12 SPSO-2006 per direction of ``b.directions`` (direction i with ``fold_in(key, i)``).
    Per direction ``dir<d>_*``: best-ever curve, each iteration's best and swarm mean, evaluations, best sets
    (22,) and their fitness, wall time, device, backend and the budget."""
    rec = {}
    for i, d in enumerate(b.directions):
        d = float(d)
        exp = experiments.get("niehaus2007", direction=d, iterations=b.iterations, duration=b.duration, backend=b.backend)
        r, wall = _timed_run(exp, b.seeds, b.iterations, jax.random.fold_in(key, i))
        h = jax.tree.map(np.asarray, r.history)
        tag = f"dir{d:g}"
        rec.update({f"{tag}_best": h.best, f"{tag}_iteration_best": h.iteration_best, f"{tag}_mean": h.mean,
                    f"{tag}_evaluations": h.evaluations, f"{tag}_best_f": np.asarray(r.best_f),
                    f"{tag}_best_x": np.asarray(exp.problem.space.expand(r.best_x)), f"{tag}_wall_s": np.float64(wall),
                    f"{tag}_device": np.array(device), f"{tag}_backend": np.array(exp.simulator.resolved_backend),
                    f"{tag}_seeds": np.int64(b.seeds), f"{tag}_iterations": np.int64(b.iterations),
                    f"{tag}_duration": np.float64(b.duration)})
        log(f"{d:6g} deg: {b.seeds} seeds x {b.iterations} iterations x 12 walks of {b.duration} s in {wall:.1f} s "
            f"({exp.simulator.resolved_backend}); best {float(np.max(r.best_f)):.1f} cm")
    return rec


def strict_part(b: Budget, key, device: str, log: Callable[[str], None] = print) -> dict:
    """Our control: forward with ``fall_rule="zero"`` (every fall scores 0), key ``fold_in(key, 50)``."""
    exp = experiments.get("niehaus2007", direction=0.0, fall_rule="zero", iterations=b.iterations, duration=b.duration,
                          backend=b.backend)
    r, wall = _timed_run(exp, b.seeds, b.iterations, jax.random.fold_in(key, 50))
    bx = np.asarray(exp.problem.space.expand(r.best_x))
    log(f"strict fall rule, forward: {b.seeds} seeds in {wall:.1f} s; best {float(np.max(r.best_f)):.1f} cm")
    return {"strict0_best": np.asarray(r.history.best), "strict0_best_f": np.asarray(r.best_f), "strict0_best_x": bx,
            "strict0_wall_s": np.float64(wall), "strict0_device": np.array(device),
            "strict0_report": np.array(str(exp.report(bx[int(np.argmax(r.best_f))])))}


def robust_part(b: Budget, key, device: str, log: Callable[[str], None] = print) -> dict:
    """Our control for Table III: forward optimised with the trial noise in every evaluation (mean of
    ``b.trials`` walks, key ``fold_in(key, 60)``), then its best set re-run like Table III (``fold_in(key, 100)``)."""
    exp = experiments.get("niehaus2007", direction=0.0, trials=b.trials, noise_deg=b.noise_deg, iterations=b.iterations,
                          duration=b.duration, backend=b.backend)
    r, wall = _timed_run(exp, b.seeds, b.iterations, jax.random.fold_in(key, 60))
    bx = np.asarray(exp.problem.space.expand(r.best_x))[int(np.argmax(r.best_f))]
    f = rerun(bx, 0.0, n=b.reruns, noise_deg=b.noise_deg, key=jax.random.fold_in(key, 100), duration=b.duration,
              backend=b.backend)
    log(f"noisy optimisation, forward: {b.seeds} seeds x {b.trials} trials in {wall:.1f} s; best (mean of {b.trials}) "
        f"{float(np.max(r.best_f)):.1f} cm; re-runs {f.mean():.1f} +- {f.std(ddof=1):.1f} cm")
    return {"robust0_best": np.asarray(r.history.best), "robust0_best_f": np.asarray(r.best_f), "robust0_best_x": bx,
            "robust0_rerun": f, "robust0_trials": np.int64(b.trials), "robust0_wall_s": np.float64(wall),
            "robust0_device": np.array(device)}


def study_part(b: Budget, key, device: str, log: Callable[[str], None] = print) -> dict:
    """sec. VI-A: one compiled ``run_seeds`` call per cell of :data:`STUDY_CELLS`, the same ``key`` in every cell;
    ``study<c>_best`` (seeds, iterations) and ``study<c>_evaluations`` per cell, the cell names and walls."""
    rec, walls = {}, []
    for c, (size, topo) in enumerate(STUDY_CELLS):
        exp = experiments.get("niehaus2007", swarm_size=size, topology=topo, iterations=b.study_iterations,
                              duration=b.study_duration, backend=b.study_backend)
        r, wall = _timed_run(exp, b.study_seeds, b.study_iterations, key)
        walls.append(wall)
        h = jax.tree.map(np.asarray, r.history)
        rec[f"study{c}_best"], rec[f"study{c}_evaluations"] = h.best, h.evaluations
        log(f"{topo}-{size}: {b.study_seeds} seeds x {b.study_iterations} iterations in {wall:.1f} s; "
            f"median final best {np.median(h.best[:, -1]):.1f} cm")
    rec.update(study_cells=np.array([f"{t}-{s}" for s, t in STUDY_CELLS]), study_wall_s=np.array(walls),
               study_device=np.array(device), study_seeds=np.int64(b.study_seeds),
               study_iterations=np.int64(b.study_iterations), study_duration=np.float64(b.study_duration))
    return rec


def table3_part(b: Budget, runs: dict, key, device: str) -> dict:
    """Table III: the overall best set of each direction of ``b.directions`` in ``runs`` re-run ``b.reruns`` times
    under servo offsets ~ N(0, ``b.noise_deg``) (direction i with ``fold_in(key, 100 + i)``), and its noise-free
    report."""
    rec = {}
    for i, d in enumerate(b.directions):
        d = float(d)
        tag = f"dir{d:g}"
        bx = runs[f"{tag}_best_x"][np.argmax(runs[f"{tag}_best_f"])]
        duration = float(runs[f"{tag}_duration"])
        rec[f"{tag}_rerun"] = rerun(bx, d, n=b.reruns, noise_deg=b.noise_deg, key=jax.random.fold_in(key, 100 + i),
                                    duration=duration, backend=b.backend)
        exp = experiments.get("niehaus2007", direction=d, duration=duration)
        rec[f"{tag}_best_report"] = np.array(str(exp.report(bx)))
    rec.update(rerun_noise_deg=np.float64(b.noise_deg), rerun_device=np.array(device))
    return rec


# --- reading the stored runs ---------------------------------------------------------------------------

def stored_directions(runs: dict) -> list[float]:
    """The directions of :data:`DIRECTIONS` whose runs are stored, in the paper's order."""
    return [d for d in DIRECTIONS if f"dir{d:g}_best" in runs]


def budget_lines(runs: dict) -> list[str]:
    """One line per stored part: its budget, device, backend and wall time."""
    lines = []
    for d in stored_directions(runs):
        t = f"dir{d:g}"
        lines.append(f"{d:6g} deg: {int(runs[t+'_seeds'])} seeds x {int(runs[t+'_iterations'])} iterations, "
                     f"{float(runs[t+'_duration'])} s walks, on {runs[t+'_device']} ({runs[t+'_backend']}) in "
                     f"{float(runs[t+'_wall_s']):.1f} s")
    if "study_cells" in runs:
        lines.append(f"study: {int(runs['study_seeds'])} seeds x {int(runs['study_iterations'])} iterations per cell, "
                     f"{float(runs['study_duration'])} s walks, on {runs['study_device']}; wall per cell "
                     f"{np.round(runs['study_wall_s'], 1).tolist()} s")
    return lines


def study_curves(runs: dict) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """sec. VI-A: ``{cell name: (best-ever (seeds, iterations) cm, evaluations (iterations,))}`` ({} if not stored)."""
    if "study_cells" not in runs:
        return {}
    return {str(name): (runs[f"study{c}_best"], runs[f"study{c}_evaluations"][0])
            for c, name in enumerate(runs["study_cells"])}


def best_sets(runs: dict, directions) -> tuple[dict[float, np.ndarray], dict[float, float]]:
    """Table II: the overall best set (22,) of each direction over its seeds, and its fitness (cm)."""
    best = {d: runs[f"dir{d:g}_best_x"][np.argmax(runs[f"dir{d:g}_best_f"])] for d in directions}
    bestf = {d: float(np.max(runs[f"dir{d:g}_best_f"])) for d in directions}
    return best, bestf


def table2_markdown(best: dict, bestf: dict, lower, upper) -> str:
    """Table II beside our best sets: per free parameter its Table I range (``lower``, ``upper``: (22,) full
    bounds), the paper's 0 and 90 deg values and ours per direction; the last row the fitness."""
    names, dirs = list(gait.NIEHAUS2007_NAMES), list(best)
    lo, hi = dict(zip(names, lower)), dict(zip(names, upper))
    head = "| parameter | range | paper 0° | paper 90° | " + " | ".join(f"ours {d:g}°" for d in dirs) + " |"
    rows = [head, "|" + "---|" * (4 + len(dirs))]
    for n in gait.NIEHAUS2007_FREE:
        i = names.index(n)
        rows.append(f"| {n} | {lo[n]:g} … {hi[n]:g} | {gait.NIEHAUS2007_TABLE2[0][n]:g} | {gait.NIEHAUS2007_TABLE2[90][n]:g} | "
                    + " | ".join(f"{best[d][i]:.4g}" for d in dirs) + " |")
    rows.append("| **fitness (cm)** | | 150 | 96 | " + " | ".join(f"{bestf[d]:.1f}" for d in dirs) + " |")
    return "\n".join(rows)


def table2_reports(duration: float) -> dict[int, dict]:
    """The paper's Table II sets (0 and 90 deg) in our simulation: one noise-free walk each (simulates)."""
    return {d: experiments.get("niehaus2007", direction=float(d), duration=float(duration)).report(table2(d))
            for d in (0, 90)}


@dataclasses.dataclass(frozen=True)
class Bounds:
    """Best-set entries on a Table I border (within 1 % of the range)."""
    on_lower: np.ndarray  # (n_free,) share of best sets on the lower bound, per free parameter
    on_upper: np.ndarray  # (n_free,)
    on_bound: float  # share of all (best set x free parameter) entries on either bound


def pooled_best_x(runs: dict, directions) -> np.ndarray:
    """(seeds x directions, 22) every stored best set of ``directions``, pooled."""
    return np.concatenate([runs[f"dir{d:g}_best_x"] for d in directions])


def bounds(best_x: np.ndarray, lower, upper) -> Bounds:
    """sec. VII / Table II ("the values lie inside the borders"): ``best_x`` (n, 22) full best sets; ``lower``,
    ``upper`` (n_free,) the searched ranges. A best on a bound is a finding about the ranges, not about PSO."""
    idx = [list(gait.NIEHAUS2007_NAMES).index(n) for n in gait.NIEHAUS2007_FREE]
    lower, upper = np.asarray(lower), np.asarray(upper)
    z = (np.asarray(best_x)[:, idx] - lower) / (upper - lower)
    return Bounds((z < 0.01).mean(0), (z > 0.99).mean(0), float(((z < 0.01) | (z > 0.99)).mean()))


def bounds_markdown(bd: Bounds) -> str:
    """The per-parameter bound shares as a Markdown table."""
    rows = ["| parameter | on lower bound | on upper bound |", "|---|---|---|"]
    rows += [f"| {n} | {100*a:.0f} % | {100*b:.0f} % |" for n, a, b in zip(gait.NIEHAUS2007_FREE, bd.on_lower, bd.on_upper)]
    return "\n".join(rows)


def bounds_line(bd: Bounds) -> str:
    """The pooled share on a bound and stepDuration's share on its lower bound (1000 ms)."""
    return (f"{100*bd.on_bound:.0f} % of all (best set x parameter) entries lie on a bound; stepDuration on its "
            f"lower bound (1000 ms) in {100*bd.on_lower[list(gait.NIEHAUS2007_FREE).index('stepDuration')]:.0f} % "
            f"of the bests")


def table3_reruns(runs: dict, directions) -> dict[float, np.ndarray]:
    """The stored Table III re-runs (n,) cm of each direction that has them."""
    return {d: runs[f"dir{d:g}_rerun"] for d in directions if f"dir{d:g}_rerun" in runs}


def table3_markdown(reruns: dict, bestf: dict, paper: dict = PAPER_TABLE3) -> str:
    """Table III beside ours: per direction the paper's mean, sd and range, our best, the re-runs' mean, sd
    (ddof 1), range and mean / best."""
    rows = ["| direction | paper mean | paper sd | paper min–max | ours: best | mean | sd | min–max | mean / best |",
            "|---|---|---|---|---|---|---|---|---|"]
    for d, f in reruns.items():
        p = paper[d]
        rows.append(f"| {d:g}° | {p[0]} | {p[1]} | {p[2]}–{p[3]} | {bestf[d]:.1f} | {f.mean():.1f} | "
                    f"{f.std(ddof=1) if len(f) > 1 else 0:.1f} | {f.min():.1f}–{f.max():.1f} | "
                    f"{f.mean() / max(bestf[d], 1e-9):.2f} |")
    return "\n".join(rows)


def table3_lines(runs: dict, reruns: dict) -> list[str]:
    """The re-run budget and each best set's stored noise-free report."""
    if not reruns:
        return []
    return ([f"{len(next(iter(reruns.values())))} re-runs per set, servo offsets ~ N(0, {float(runs['rerun_noise_deg'])} deg), "
             f"on {runs['rerun_device']}"]
            + [f"{d:6g} deg best set, noise-free re-simulation: {runs[f'dir{d:g}_best_report']}" for d in reruns])


def forward_speed(best0: np.ndarray, duration: float) -> dict:
    """sec. VI-B ("about 17 cm/s"): the best forward set's commanded top speed 2 x top step / T (cm/s) and its
    speed measured over the last two walk cycles before the end or the fall (simulates one walk)."""
    T = np.asarray(best0)[0] / 1000  # float32, as the stored set
    top = MAX_STEP_MM[0.0]
    exp = experiments.get("niehaus2007", direction=0.0, duration=float(duration))
    s = exp.simulator.rollout(jnp.asarray(best0)[None])
    xyz, dt = np.asarray(s.torso_xyz[0]), exp.simulator.record_every * exp.simulator.robot.control_period
    end = int(float(s.fall_time[0]) / dt)
    win = max(1, int(2 * T / dt))
    v_meas = 100 * (xyz[end, 0] - xyz[max(end - win, 0), 0]) / (win * dt)
    return dict(commanded=2 * top / T / 10, measured=float(v_meas), T=float(T), top_mm=top)


def speed_line(speed: dict) -> str:
    return (f"best forward set: T = {speed['T']:.3f} s, commanded top speed 2 x {speed['top_mm']:g} mm / T = "
            f"{speed['commanded']:.1f} cm/s, measured over the last two cycles {speed['measured']:.1f} cm/s "
            f"(paper: about 17 cm/s; KHR-1 of [6]: 22 cm/s)")


def cluster_lines(runs: dict, directions, lower, upper) -> list[str]:
    """sec. VII ("the best 10 % ... form a narrow cluster"): per direction the spread (sd / range) of the better
    half (at least 3) of the seeds' best sets, median over the free parameters and the narrowest one (a uniform
    spread over the range gives 0.29); too few seeds: a line saying so."""
    free = list(gait.NIEHAUS2007_FREE)
    idx = [list(gait.NIEHAUS2007_NAMES).index(n) for n in free]
    lines = []
    for d in directions:
        bx = runs[f"dir{d:g}_best_x"][:, idx]
        if bx.shape[0] < 3:
            lines.append(f"{d:g} deg: {bx.shape[0]} seed(s): too few best sets for a spread")
            continue
        top = bx[np.argsort(runs[f"dir{d:g}_best_f"])[::-1][: max(3, bx.shape[0] // 2)]]
        spread = top.std(0) / (np.asarray(upper) - np.asarray(lower))
        lines.append(f"{d:6g} deg: spread of the better half of the best sets, median over parameters "
                     f"{np.median(spread):.2f} (uniform: 0.29); narrowest {free[int(np.argmin(spread))]} {spread.min():.2f}")
    return lines


SQUARE_STEPS = np.array([[50.0, 0, 0], [0, 25.0, 0], [-35.0, 0, 0], [0, -25.0, 0]], np.float32)
"""sec. VII demo: forward, left, backward, right (mm per step), 4 walk cycles each."""


def omni_square(best: dict, steps: np.ndarray = SQUARE_STEPS, cycles: int = 4) -> dict:
    """sec. VII: :class:`.gait.OmniWalk` over the five best sets walks ``steps`` open loop (native MuJoCo; simulates).
    Returns the torso track ``xy`` (T, 2) cm, the segment ``corners`` (5, 2), the segment displacements ``legs``
    (4, 2), ``fallen``, the ``heading`` change (deg) and the ``duration`` (s)."""
    omni = gait.OmniWalk(best)
    robot = robots.load("kondo_khr1")
    ctrl, dur = omni_controller(robot, omni, steps, cycles=cycles)
    osim = sim.Simulator(robot, ctrl, duration=dur, record_every=5, n_params=22)
    s = osim.rollout(jnp.zeros((1, 22)))
    xy = 100 * np.asarray(s.torso_xyz[0, :, :2])
    seg_t = np.concatenate([[0], np.cumsum(cycles * np.array([float(omni.params(c)[0]) for c in steps]) / 1000)])
    dt = osim.record_every * robot.control_period
    corners = xy[np.minimum((seg_t / dt).astype(int), len(xy) - 1)]
    return dict(xy=xy, corners=corners, legs=np.diff(corners, axis=0), fallen=bool(s.fallen[0]),
                heading=float(np.rad2deg(s.torso_rpy[0, -1, 2] - s.start_yaw[0])), duration=dur)


def omni_lines(om: dict) -> list[str]:
    lines = [f"{name:8s} segment: dx {dx:+.1f} cm, dy {dy:+.1f} cm"
             for name, (dx, dy) in zip(["forward", "left", "backward", "right"], om["legs"])]
    lines.append(f"fallen: {om['fallen']}; heading change over the square {om['heading']:.0f} deg; "
                 f"end {np.linalg.norm(om['xy'][-1] - om['xy'][0]):.1f} cm from the start")
    return lines


# --- figures -----------------------------------------------------------------------------------------

def figure8(runs: dict, study: dict):
    """Fig. 8. Left: the 2 x 2 study, median best-ever against evaluations with the interquartile band; right: the
    forward runs, every seed's best-of-iteration (thin), the median best-ever and the median swarm mean."""
    import matplotlib.pyplot as plt
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 3.8))
    if study:
        for name, (b, e) in study.items():
            a1.plot(e, np.median(b, axis=0), label=name)
            a1.fill_between(e, np.percentile(b, 25, axis=0), np.percentile(b, 75, axis=0), alpha=0.15)
        a1.axvline(200, color="0.5", ls=":", lw=0.8)
        a1.set_xlabel("evaluations"); a1.set_ylabel("best distance (cm)"); a1.legend(); a1.grid(alpha=0.3)
        a1.set_title(f"sec. VI-A study, {int(runs['study_seeds'])} seeds per cell")
    if "dir0_best" in runs:
        k = np.arange(runs["dir0_best"].shape[1])
        for s in range(runs["dir0_best"].shape[0]):
            a2.plot(k, runs["dir0_iteration_best"][s], color="tab:blue", lw=0.5, alpha=0.4)
        a2.plot(k, np.median(runs["dir0_best"], 0), color="k", lw=2, label="median best so far")
        a2.plot(k, np.median(runs["dir0_mean"], 0), color="tab:orange", lw=2, label="median swarm mean")
        a2.axhline(150, color="tab:red", ls="--", lw=1, label="paper: best 150 cm (real robot)")
        a2.set_xlabel("iteration"); a2.set_ylabel("distance (cm)"); a2.legend(fontsize=8); a2.grid(alpha=0.3)
        a2.set_title("forward (0 deg), full-12; thin: each seed's best of iteration")
    fig.tight_layout()
    return fig


def square_figure(om: dict):
    """The omni-directional square's torso track and segment corners."""
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(4.5, 4.5))
    ax.plot(om["xy"][:, 0], om["xy"][:, 1], lw=1)
    ax.plot(om["corners"][:, 0], om["corners"][:, 1], "ko")
    ax.set_aspect("equal"); ax.grid(alpha=0.3); ax.set_xlabel("x (cm)"); ax.set_ylabel("y (cm)")
    ax.set_title(f"square by commands ({om['duration']:.1f} s; fell: {om['fallen']})")
    return fig


# --- verdicts ----------------------------------------------------------------------------------------

def claim1_verdict(study: dict, seeds: int, iterations: int, duration: float) -> str:
    """sec. VI-A ("full-12 converges after about 200 evaluations and performs at least as good as the other
    combinations"): holds when full-12's median final best is >= 0.95 x every other cell's and it has > 90 % of
    its final median at 200 evaluations; partly when one of the two; undecided when the runs end before 200."""
    fin = {k: b[:, -1] for k, (b, e) in study.items()}
    f12 = np.median(fin["full-12"])
    others = {k: np.median(v) for k, v in fin.items() if k != "full-12"}
    holds = all(f12 >= 0.95 * v for v in others.values())
    b, e = study["full-12"]
    at200 = np.median(b[:, np.searchsorted(e, 200, side="right") - 1]) if e[0] <= 200 else np.nan
    frac200 = at200 / max(f12, 1e-9)
    testable = e[-1] >= 200
    conv = (f"full-12 has {100*frac200:.0f} % of its final median at 200 evaluations" if testable else
            f"full-12 ends at {int(e[-1])} evaluations, so convergence by 200 cannot be judged at this budget")
    if testable:
        verdict = "holds" if holds and frac200 > 0.9 else "partly" if holds or frac200 > 0.9 else "not reproduced"
    else:
        verdict = ("undecided at this budget (full-12 as good as the rest, convergence not testable)" if holds else
                   "undecided at this budget (full-12 behind, convergence not testable)")
    return (f"- **Claim 1 (full-12 at least as good, converges in ~200 evaluations)**: {verdict} "
            f"— median final best full-12 {f12:.1f} cm vs " + ", ".join(f"{k} {v:.1f}" for k, v in others.items())
            + f"; {conv} ({seeds} seeds per cell, {iterations} iterations, {duration:g} s walks).")


def claim2_verdict(best: np.ndarray, mean: np.ndarray, best_f: float, speed_measured: float, table2_cm: float) -> str:
    """Fig. 8 right / Table II ("best 150 cm", a rising swarm average, "about 17 cm/s"): ``best``, ``mean``
    (seeds, iterations) the forward best-ever and swarm-mean curves; holds when the median swarm mean rises and the
    measured top speed is within a factor 2 of 17 cm/s."""
    rising = np.median(mean[:, -1]) > np.median(mean[:, 0])
    ok = 0.5 < speed_measured / PAPER_FORWARD_SPEED_CM_S < 2 and rising
    return (f"- **Claim 2 (forward: ~150 cm best, rising swarm mean, ~17 cm/s)**: best forward {best_f:.1f} cm "
            f"(median over {best.shape[0]} seeds {np.median(best[:, -1]):.1f}); median swarm mean "
            f"{np.median(mean[:, 0]):.1f} -> {np.median(mean[:, -1]):.1f} cm ({'rising' if rising else 'not rising'}); "
            f"top speed {speed_measured:.1f} cm/s measured vs ~17: {'holds' if ok else 'partly'} (our simulated robot, "
            f"not the real one; the Table II set walks {table2_cm:.0f} cm here).")


def claim3_verdict(reruns: dict, bestf: dict, noise_deg: float) -> str:
    """Table III ("about 10 % under their best values"): the re-runs' mean / best per direction; holds when every
    ratio is in (0.75, 1.05], partly when some are."""
    ratio = {d: reruns[d].mean() / max(bestf[d], 1e-9) for d in reruns}
    ok = [0.75 < r <= 1.05 for r in ratio.values()]
    return ("- **Claim 3 (re-runs ~10 % under the best, high sd)**: mean/best "
            + ", ".join(f"{d:g}° {r:.2f}" for d, r in ratio.items())
            + f" under servo-offset noise of {noise_deg}°: "
            + ("holds" if all(ok) else "partly" if any(ok) else
               "not reproduced: our noise-free optima sit at the edge of falling, and 1 deg servo offsets make most "
               "re-runs fall early") + ".")


def control_verdict(rerun_cm: np.ndarray, best_f: np.ndarray, trials: int) -> str:
    """Our control for Table III: forward optimised under the noise, its best (trial mean) and its re-runs."""
    top = float(np.max(best_f))
    return (f"- **Control for claim 3**: forward optimised under the same noise ({trials} trials per evaluation): "
            f"best (trial mean) {top:.1f} cm, re-runs {rerun_cm.mean():.1f} +- {rerun_cm.std(ddof=1):.1f} cm "
            f"(min {rerun_cm.min():.0f}, max {rerun_cm.max():.0f}); mean / best {rerun_cm.mean() / max(top, 1e-9):.2f}.")


def claim4_verdict(on_bound: float) -> str:
    """sec. VII / Table II ("the values lie inside the borders"): holds when under 5 % of the best-set entries lie on
    a bound."""
    return (f"- **Claim 4 (bests inside the borders)**: {100*on_bound:.0f} % of the best-set entries lie on a bound: "
            + ("holds" if on_bound < 0.05 else "not reproduced: our bests press against Table I's borders (a finding "
               "about the ranges in our simulation, see the table above)") + ".")


def strict_verdict(report: dict) -> str:
    """Ours: the strict-fall-rule forward best (every fall scores 0)."""
    return (f"- **Must show: a forward walk well over 1 m without falling** (strict fall rule): best "
            f"{report['fitness_cm']:.0f} cm, fallen: {report['fallen']}, drift {report['left_cm']:.0f} cm sideways, "
            f"heading change {report['heading_change_deg']:.0f} deg.")


def directions_verdict(bestf: dict, moving_cm: float = 20.0) -> str:
    """sec. VI-B: every optimised direction's best walks more than ``moving_cm`` its way."""
    moving = {d: f > moving_cm for d, f in bestf.items()}
    if all(moving.values()):
        return ("- **Directions**: " + ", ".join(f"{d:g}° {f:.0f} cm" for d, f in bestf.items())
                + " — every optimised direction moves its way")
    return "- **Directions**: some directions did not move: " + str(moving)


def omni_verdict(om: dict) -> str:
    """sec. VII (omni-directional walking by interpolation): holds when all four segments move their commanded way
    and the robot does not fall."""
    legs = om["legs"]
    ok = [legs[0][0] > 0, legs[1][1] > 0, legs[2][0] < 0, legs[3][1] < 0]
    return (f"- **Omni-directional walking by interpolation**: the square's four segments move {sum(ok)} of 4 in their "
            f"commanded directions, fallen: {om['fallen']}, heading change {om['heading']:.0f} deg "
            f"({'holds' if all(ok) and not om['fallen'] else 'partly'}; open loop, no heading feedback).")


def summary(runs: dict, bestf: dict, bounds_: Bounds, speed: dict | None = None, table2_cm: float | None = None,
            omni: dict | None = None) -> str:
    """The verdicts of every claim the stored runs (and the simulated extras) allow, as Markdown."""
    v = []
    study = study_curves(runs)
    if study:
        v.append(claim1_verdict(study, int(runs["study_seeds"]), int(runs["study_iterations"]),
                                float(runs["study_duration"])))
    if 0.0 in bestf:
        v.append(claim2_verdict(runs["dir0_best"], runs["dir0_mean"], bestf[0.0], speed["measured"], table2_cm))
    reruns = table3_reruns(runs, list(bestf))
    if reruns:
        v.append(claim3_verdict(reruns, bestf, float(runs["rerun_noise_deg"])))
    if "robust0_rerun" in runs:
        v.append(control_verdict(runs["robust0_rerun"], runs["robust0_best_f"], int(runs["robust0_trials"])))
    v.append(claim4_verdict(bounds_.on_bound))
    if "strict0_report" in runs:
        v.append(strict_verdict(ast.literal_eval(str(runs["strict0_report"]))))
    v.append(directions_verdict(bestf))
    if omni is not None:
        v.append(omni_verdict(omni))
    return "### Summary\n" + "\n".join(v)
