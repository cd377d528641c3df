"""The lima study (Lima et al., "Optimization of a humanoid robot gait: multilocal optimization
approach"): the paper's reference numbers (§4) and the notebook's study (``notebooks/lima.ipynb``):
its :class:`Budget`, the runs (:func:`run`: SSA and the plain-SA control, every seed warm-started
at x0, then every best re-simulated: falls, noise, the other backend, the rigid-joint control),
the runs file, the statistics, the verdicts and summary text and the figures, as small functions
over explicit inputs. One command runs it and writes the runs file::

    python -m mjxgait.papers.lima.study --budget paper --out notebooks/lima_runs.npz

**Budget** (§4: "The solution was obtained after 2942 iterations"): the paper ran one
point-to-point SA chain, 2942 walks in sequence. Here a run is 64 chains side by side x 46 steps =
2944 walks (iteration 0 evaluates x0 in every chain): the same number of walks, but each chain
anneals 46 steps instead of 2942 (a sequence of 2942 walks of 4.4 s is 6.5 M dependent physics
steps, hours of GPU time for one seed). SSA's outer iteration is an SA of 15 steps; with
patience 2 the stopping rule ends a run after two outer iterations without a new solution, which
at this budget happens at step 46 when the first SA's result is the only solution (as in the paper).
"""

from __future__ import annotations

import ast
import dataclasses
import pathlib
import time

import jax
import jax.numpy as jnp
import numpy as np

from mjxgait import loop
from mjxgait.experiment import build, gait_report
from mjxgait.optim import SimulatedAnnealing
from mjxgait.papers.lima import fitness
from mjxgait.papers.lima.config import RIGID_ROBOT, LimaConfig
from mjxgait.papers.lima.experiment import ENTRY
from mjxgait.papers.lima.gait import JOINTS, LIMA_COLUMNS, x0 as lima_x0
from mjxgait.study.runs_file import device, other_backend, read_runs, should_run, write_runs  # noqa: F401  (the study's runs-file helpers)

PAPER_F_X0 = 0.089202  # m, f(x0) (§4)
PAPER_BEST = 0.174153  # m, the SSA optimum (§4)
PAPER_SECONDS = 3030.0  # s on an Intel Core i7-2600 3.4 GHz (§4)
PAPER_ITERATIONS = 2942  # (§4)

# ----------------------------------------------------------------------------------------------
# The notebook's study (notebooks/lima.ipynb): budget, runs, runs file, statistics, text, figures
# ----------------------------------------------------------------------------------------------

#: the PRNG key of every arm's runs (the same key for SSA and the control: paired seeds)
KEY_SEED = 12
#: the key of the single evaluation of f(x0) (the walk is deterministic; the key is unused noise)
F_X0_KEY_SEED = 0
#: the key of the noisy re-evaluations
NOISE_KEY_SEED = 7
#: a best coordinate counts as on a bound within this many degrees of x0 +- alpha
BOUND_TOL_DEG = 0.01
#: the noisy system (§5: the results "validate the optimizations method even in a noisily system"):
#: the noise the paper's model names is the servo's and its gearbox's (§2.1-2.2: the AX-12 model,
#: "the backlash of the gearbox"); modelled as a random offset of every servo's target, drawn per
#: walk, of this standard deviation (degrees; the AX-12 resolves 0.29 degree per step)
NOISE_DEG = 0.5
#: the (epsilon, accept_tol) grid of the solution-count sensitivity table
EPSILONS = (2.0, 5.0, 10.0, 20.0)
EPSILON_USED, TOL_USED = LimaConfig().epsilon, LimaConfig().accept_tol
TOLERANCES = (0.005, 0.01, 0.02, float("inf"))


@dataclasses.dataclass(frozen=True)
class Budget:
    """The notebook's budget (§4 gives the paper's: one run of 2942 iterations).

    Attributes:
      seeds: independent SSA runs (and control runs), all in one compiled call per arm.
      chains: SA chains side by side = evaluations per loop iteration.
      iterations: loop iterations (``chains x iterations`` walks per seed at most).
      steps: SA steps per SSA outer iteration.
      duration: walk time per evaluation, s.
      control: also run the plain-SA control (same chains, schedule and budget, no stretching).
      noise_trials: noisy re-walks of x0 and of every best (:data:`NOISE_DEG`).
    """

    seeds: int = 32
    chains: int = 64
    iterations: int = 46
    steps: int = 15
    duration: float = 4.4
    control: bool = True
    noise_trials: int = 8

    def __post_init__(self):
        for f in ("seeds", "chains", "iterations", "steps", "noise_trials"):
            if int(getattr(self, f)) < 1:
                raise ValueError(f"lima Budget.{f} must be >= 1, got {getattr(self, f)!r}")
        if not self.duration > 0:
            raise ValueError(f"lima Budget.duration must be > 0, got {self.duration!r}")


#: "paper": 32 seeds x 46 iterations x 64 chains = 2944 walks per seed (the paper's 2942), 4.4 s walks
#: (start transition + one cycle at the identified 0.4 s interval); "smoke": the tiny one of
#: tests/test_notebooks.py; "cpu": the paper's 46 steps with 16 chains, 2 seeds (14 min natively on 2 busy cores);
#: "cpu6": 46 steps with 8 chains, 6 seeds (the fewest the paired tests take; 4 min on 2 idle cores);
#: "cpu8": 46 steps with 16 chains, 8 seeds (about 12 min there); "paper8": the paper's 2944 walks per seed
#: at 8 seeds (the paired tests' smallest p is 1/128; a 2-core CPU job of about 55 min); "paper6": the same at
#: 6 seeds (the fewest the tests take); "paper-ssa": "paper" without the SA control (the SSA arm alone)
BUDGETS = {
    "paper": Budget(),
    "cpu": Budget(seeds=2, chains=16, iterations=46, noise_trials=4),
    "cpu6": Budget(seeds=6, chains=8, iterations=46, noise_trials=4),
    "cpu8": Budget(seeds=8, chains=16, iterations=46, noise_trials=4),
    "paper8": Budget(seeds=8),
    "paper6": Budget(seeds=6),
    "paper-ssa": Budget(control=False),
    "smoke": Budget(seeds=2, chains=4, iterations=3, steps=2, duration=0.5, noise_trials=2),
}


def budget(name: str = "paper") -> Budget:
    """The preset ``name`` of :data:`BUDGETS` (the notebook's ``MJXGAIT_BUDGET``)."""
    if name not in BUDGETS:
        raise ValueError(f"unknown lima budget {name!r}; choose one of {sorted(BUDGETS)}")
    return BUDGETS[name]


def overrides(budget_: Budget) -> dict:
    """The lima experiment's config overrides at ``budget_`` (``build(ENTRY, **...)``)."""
    return {"chains": budget_.chains, "iterations": budget_.iterations, "steps": budget_.steps,
            "duration": budget_.duration}


def recorded_budget(runs: dict) -> Budget:
    """The budget a runs file records (its ``control``: whether the "sa" arm is in it)."""
    return Budget(seeds=int(runs["seeds"]), chains=int(runs["chains"]), iterations=int(runs["iterations"]),
                  steps=int(runs["steps"]), duration=float(runs["duration"]), control="sa" in arms(runs),
                  noise_trials=int(runs["noise_trials"]))


def budget_line(budget_: Budget) -> str:
    """The notebook's budget line."""
    return (f"budget: {budget_.seeds} seeds x {budget_.iterations} iterations x {budget_.chains} chains, "
            f"{budget_.steps} SA steps per outer iteration, {budget_.duration} s walks, control={budget_.control}, "
            f"{budget_.noise_trials} noisy re-walks")


def control(ssa, iterations: int) -> SimulatedAnnealing:
    """The control arm: plain simulated annealing with SSA's chains and schedule over the whole
    budget (one annealing of ``iterations`` steps: no stretching, no restarts; §3 without eq. 1-2)."""
    return SimulatedAnnealing(chains=ssa.chains, steps=iterations, t0=ssa.t0, t_final=ssa.t_final, step0=ssa.step0,
                              step_final=ssa.step_final, start="x0")


def _walks(sim, x_full, offsets=None, backend=None):
    """Re-simulate gaits (n, 100): fitness, fallen, fall time, support and torso distance (numpy)."""
    v = None if offsets is None else {"ctrl_offset": jnp.asarray(offsets, jnp.float32)}
    s = sim.rollout(jnp.asarray(x_full, jnp.float32), variants=v, backend=backend)
    return dict(f=np.asarray(fitness.walk_distance(s)), fallen=np.asarray(s.fallen), fall_time=np.asarray(s.fall_time),
                support=np.asarray(s.measures[fitness.SUPPORT][:, 0]),
                torso=np.asarray(s.final_xyz[:, 0] - s.torso_xyz[:, 0, 0]))


def transfer_walks(simulator, x_full, run_backend: str) -> dict:
    """The gaits (n, 100) each walked **alone** (one rollout per call) on the backend the run did not
    use (MJX after a native run, native after an MJX run): ``transfer_f``/``transfer_fallen`` (n,) and
    ``transfer_backend``."""
    other = other_backend(run_backend)
    sim = dataclasses.replace(simulator, backend=other)
    walks = [_walks(sim, row[None]) for row in np.asarray(x_full)]
    return dict(transfer_f=np.concatenate([w["f"] for w in walks]),
                transfer_fallen=np.concatenate([w["fallen"] for w in walks]), transfer_backend=np.array(other))


#: the record fields a resumed study must share with its partial file (:func:`run`'s ``resume``)
RESUME_FIELDS = ("seeds", "chains", "iterations", "steps", "duration", "key", "x0")


def _resumed_arms(resume: dict | None, record: dict, arm_names) -> list[str]:
    """The arms of ``resume`` (a partial record) that :func:`run` keeps: all of its arms, after checking
    that it is this run's (same budget, key and x0, and the same backend where an arm is still to run;
    else ``ValueError``)."""
    if resume is None:
        return []
    kept = [a for a in arm_names if f"{a}_best_x" in resume]
    for f in RESUME_FIELDS + (("backend",) if len(kept) < len(arm_names) else ()):
        if f not in resume or not np.array_equal(np.asarray(resume[f]), np.asarray(record[f])):
            got = resume.get(f, "missing")
            raise ValueError(f"the partial lima runs file belongs to another run: its {f} is {got!r}, this run's "
                             f"{record[f]!r} (delete it, or run with that budget on that backend)")
    return kept


#: iterations between an arm's checkpoints (:func:`run` with ``partial``)
CHECKPOINT_EVERY = 5


def run(budget_: Budget, key: jax.Array | None = None, partial=None, resume: dict | None = None,
        progress: bool = False) -> dict:
    """Every run of the notebook at ``budget_``: f(x0), then one compiled :func:`mjxgait.run_seeds`
    call per arm ("ssa", with ``control`` also "sa"), ``budget_.seeds`` runs each, all warm-started
    at x0 (iteration 0 evaluates x0, so ``<arm>_best[:, 0]`` is f(x0)); wall times include
    compilation; f(x0) is iteration 0's walk of x0. Then the gaits ``[x0, ssa bests, sa bests]`` are
    re-walked in one batch on the native backend (falls, support vs torso distance, and against the
    run's own scores the transfer between backends), with ``noise_trials`` noisy copies each
    (:data:`NOISE_DEG`), and on the rigid-joint control model.

    ``partial``: a path to write the record to before the first arm and after each (a study cut short
    keeps its arms); each arm then checkpoints beside it every :data:`CHECKPOINT_EVERY` iterations, so
    that a study cut short mid-arm goes on from the last checkpoint (its wall time is then the rest's).
    ``progress``: a progress bar per arm.
    ``resume``: such a partial record (:func:`read_runs`); its arms are kept, not run again (it must be
    this run's: same budget, key and x0, and the same backend if an arm is still to run), and the study
    goes on from there (the re-simulations run on this machine).

    Returns the runs file's contents, a flat dict of numpy arrays: the budget (``seeds``, ``chains``,
    ``iterations``, ``steps``, ``duration``, ``noise_trials``), ``f_x0``, ``x0`` (100,),
    ``lower``/``upper`` (100,), ``device``, ``backend``, ``robot``, ``key``, ``arms``; per arm
    ``<arm>_best``/``_mean``/``_evaluations``/``_done`` (seeds, iterations), ``_best_x`` (seeds, 100),
    ``_best_f`` (seeds,), ``_wall_s``; for SSA ``ssa_n_solutions``/``_outer`` (seeds,),
    ``ssa_solutions_x`` (seeds, max_solutions, 100), ``ssa_solutions_f`` (seeds, max_solutions),
    ``ssa_n_solutions_trace`` (seeds, iterations), the outer iterations' results ``ssa_outer_end``
    (an outer iteration ended at this iteration, before the stop: the loop repeats the last record
    after an optimizer is done)/
    ``_outer_f``/``_outer_added`` (seeds, iterations), ``ssa_outer_x`` (seeds, iterations, 100), ``ssa_stopped`` (seeds,) whether the stopping
    rule had fired by the end;
    the re-simulations ``resim_<field>`` (1 + arms x seeds,) for field in f, fallen, fall_time,
    support, torso (native), ``noisy_f``/``noisy_fallen`` (noise_trials, 1 + arms x seeds), ``rigid_f`` and
    ``rigid_fallen`` (1 + arms x seeds,), ``transfer_f``/``transfer_fallen``/``transfer_backend``
    (:func:`transfer_walks`); and ``report`` (the repr of ``{"x0": ..., "best": ...}``, native).
    """
    key = jax.random.PRNGKey(KEY_SEED) if key is None else key
    exp = build(ENTRY, **overrides(budget_))
    x0 = jnp.asarray(lima_x0())
    arms_ = {"ssa": exp.optimizer}
    if budget_.control:
        arms_["sa"] = control(exp.optimizer, budget_.iterations)
    record = dict(f_x0=np.float64(0.0), x0=np.asarray(x0), lower=exp.problem.space.lower, upper=exp.problem.space.upper,
                  seeds=np.int64(budget_.seeds), chains=np.int64(budget_.chains),
                  iterations=np.int64(budget_.iterations), steps=np.int64(budget_.steps),
                  duration=np.float64(budget_.duration), noise_trials=np.int64(budget_.noise_trials),
                  device=np.array(device()), backend=np.array(exp.simulator.resolved_backend),
                  robot=np.array(exp.config.robot), key=np.asarray(key), arms=np.array(list(arms_)))
    kept = _resumed_arms(resume, record, arms_)
    if partial is not None and not kept:  # the run's budget, key and backend, before the first arm
        write_runs(partial, record)
    for name, opt in arms_.items():
        if name in kept:
            record.update({k: v for k, v in resume.items() if k.startswith(f"{name}_")})
            record.update({f: resume[f] for f in ("f_x0", "device", "backend")})
            continue
        # beside a partial file, the arm checkpoints every CHECKPOINT_EVERY iterations: a run cut short
        # mid-arm goes on from there (the same numbers as one call; the checkpoint knows its run)
        ckpt = None if partial is None else pathlib.Path(partial).with_suffix(f".{name}.ckpt.npz")
        t0 = time.perf_counter()
        res = loop.run_seeds(exp.problem, opt, seeds=budget_.seeds, iterations=budget_.iterations, key=key, x0=x0,
                             progress=progress, checkpoint=ckpt, checkpoint_every=CHECKPOINT_EVERY if ckpt else None)
        jax.block_until_ready(res)
        wall = time.perf_counter() - t0
        h = jax.tree.map(np.asarray, res.history)
        record.update({f"{name}_best": h.best, f"{name}_mean": h.mean, f"{name}_evaluations": h.evaluations,
                       f"{name}_done": h.done, f"{name}_best_x": np.asarray(res.best_x),
                       f"{name}_best_f": np.asarray(res.best_f), f"{name}_wall_s": np.float64(wall)})
        if name == "ssa":
            st, mt = res.state, h.metrics
            record.update(ssa_n_solutions=np.asarray(st.n_solutions), ssa_solutions_x=np.asarray(st.solutions_x),
                          ssa_solutions_f=np.asarray(st.solutions_f), ssa_outer=np.asarray(st.outer),
                          ssa_n_solutions_trace=mt.n_solutions, ssa_outer_end=mt.outer_end & ~h.done,
                          ssa_outer_f=mt.outer_f, ssa_outer_added=mt.outer_added & ~h.done, ssa_outer_x=mt.outer_x,
                          ssa_stopped=np.asarray(opt.done(st, None)))  # the stopping rule, after the last tell
            # iteration 0 walks x0 in every chain of every seed: f(x0) on the run's backend, no extra compile
            record["f_x0"] = np.float64(h.best[0, 0])
        if partial is not None:  # what finished so far, should a time limit end the study
            write_runs(partial, record)
            ckpt.unlink(missing_ok=True)  # the arm is in the partial file now
    # every best re-walked on the native backend (the host's cores; no further GPU compile), as
    # [x0, ssa bests, sa bests]: noiseless (falls, feet vs torso; against the run's scores: the
    # transfer between backends), with noise_trials noisy copies each, and on the rigid-joint control
    gaits = np.concatenate([np.asarray(x0)[None]] + [record[f"{a}_best_x"] for a in arms_])
    full = np.asarray(exp.problem.space.expand(jnp.asarray(gaits)))
    n, k, nu = len(full), budget_.noise_trials, exp.simulator.robot.nu
    native = dataclasses.replace(exp.simulator, backend="native")
    off = np.deg2rad(NOISE_DEG) * np.asarray(jax.random.normal(jax.random.PRNGKey(NOISE_KEY_SEED), (k, n, nu)))
    both = _walks(native, np.concatenate([full] * (k + 1)),
                  np.concatenate([np.zeros((1, n, nu)), off]).reshape(-1, nu))  # one batch: noiseless, then noisy
    record.update({f"resim_{f}": v[:n] for f, v in both.items()})
    record["noisy_f"] = both["f"][n:].reshape(k, n)
    record["noisy_fallen"] = both["fallen"][n:].reshape(k, n)
    record.update(transfer_walks(exp.simulator, full, str(record["backend"])))
    rigid = build(ENTRY, robot=RIGID_ROBOT, backend="native", duration=budget_.duration).simulator
    rw = _walks(rigid, full)
    record.update(rigid_f=rw["f"], rigid_fallen=rw["fallen"])
    # the best gait of the best seed: does it fall? (native)
    i = int(np.argmax(record["ssa_best_f"]))
    record["report"] = np.array(repr({"x0": _report(native, full[0]), "best": _report(native, full[1 + i])}))
    return record


def _report(sim, p_full) -> dict:
    """:func:`mjxgait.experiment.gait_report` of one gait plus its fitness and its feet's and torso's distance."""
    out = gait_report(sim, p_full)
    w = _walks(sim, np.asarray(p_full)[None])
    out.update(walk_distance_m=float(w["f"][0]), support_m=float(w["support"][0]), torso_m=float(w["torso"][0]))
    return out


def arms(runs: dict) -> list[str]:
    """The arms of a runs file, in run order ("ssa", then "sa" when the control ran)."""
    return [str(a) for a in runs["arms"]]


def report(runs: dict) -> dict:
    """The stored re-simulation of x0 and of the best gait: ``{"x0": {...}, "best": {...}}``."""
    return ast.literal_eval(str(runs["report"]))


def config_line(budget_: Budget) -> str:
    """The experiment's config at ``budget_`` (its repr: every other field at its default)."""
    return repr(LimaConfig(**overrides(budget_)))


def arm_line(name: str, evaluations: np.ndarray, wall_s: float, budget_: Budget, device_: str, backend: str) -> str:
    """One arm's run line: walks (the sum of every seed's last evaluation count) and wall time."""
    return (f"{name}: {budget_.seeds} seeds x {budget_.iterations} iterations x {budget_.chains} chains = "
            f"{int(evaluations[:, -1].sum())} walks of {budget_.duration} s in {wall_s:.1f} s wall (compilation included) "
            f"on {device_}, backend {backend}")


def runs_text(runs: dict, path) -> str:
    """The runs' printed lines, from the runs file ``path`` alone: the recorded budget and config, one line per arm, the
    file's arms, device and backend, and the re-simulated x0 and best gait."""
    b, dev, backend = recorded_budget(runs), str(runs["device"]), str(runs["backend"])
    lines = [budget_line(b), config_line(b)]
    lines += [arm_line(a, runs[f"{a}_evaluations"], float(runs[f"{a}_wall_s"]), b, dev, backend) for a in arms(runs)]
    lines.append(f"runs file: {path} | arms: {arms(runs)} | recorded on: {dev} | backend: {backend}")
    lines.append(f"x0 and best gait (re-simulated): {runs['report']}")
    return "\n".join(lines)


def improvement(best_f: np.ndarray, f_x0: float) -> np.ndarray:
    """Per seed, best / f(x0) - 1 in percent (§4: the paper's +95 % = 0.174153 / 0.089202 - 1)."""
    return 100 * (best_f / float(f_x0) - 1)


def evaluations_to_gain(best: np.ndarray, evaluations: np.ndarray, f_x0: float, gain: float = 0.25) -> int | None:
    """Evaluations until the median seed's best-so-far reaches ``(1 + gain) f(x0)`` (medians over
    seeds of ``best`` and ``evaluations``, both (seeds, iterations)); None if it never does."""
    med = np.median(best, axis=0)
    hit = np.nonzero(med >= (1 + gain) * float(f_x0))[0]
    return int(np.median(evaluations, axis=0)[hit[0]]) if len(hit) else None


def numbers_table(runs: dict) -> str:
    """Our numbers beside the paper's (§4: f(x0), best, improvement, iterations, time) as Markdown:
    per arm the median [min, max] over seeds of the best and of the improvement."""
    f_x0 = float(runs["f_x0"])
    rows = ["| | f(x0) (m) | best (m), median [min, max] over seeds | improvement, median [min, max] | evaluations per seed | wall time |",
            "|---|---|---|---|---|---|",
            f"| paper (SimTwo, 1 run) | {PAPER_F_X0:.4f} | {PAPER_BEST:.4f} | +95 % | {PAPER_ITERATIONS} | {PAPER_SECONDS:.0f} s, Core i7-2600 |"]
    for a in arms(runs):
        bf = runs[f"{a}_best_f"]
        imp = improvement(bf, f_x0)
        ev = int(np.median(runs[f"{a}_evaluations"][:, -1]))
        rows.append(f"| {a.upper()} (ours, {len(bf)} seeds) | {f_x0:.4f} | {np.median(bf):.4f} [{bf.min():.4f}, {bf.max():.4f}] | "
                    f"+{np.median(imp):.0f} % [{imp.min():+.0f}, {imp.max():+.0f}] | {ev} | "
                    f"{float(runs[f'{a}_wall_s']):.1f} s for all seeds, {runs['device']} |")
    return "\n".join(rows)


def speed_text(runs: dict) -> str:
    """SSA's time per walk (all seeds at once, compilation included) against the paper's 3030 s for
    one run (§4, claim 3), and the evaluations until the median seed is 25 % above f(x0)."""
    ev_all = runs["ssa_evaluations"][:, -1]
    per_walk = float(runs["ssa_wall_s"]) / ev_all.sum()
    ev25 = evaluations_to_gain(runs["ssa_best"], runs["ssa_evaluations"], float(runs["f_x0"]))
    return (f"SSA: {per_walk * 1e3:.2f} ms per walk of {float(runs['duration'])} s (all seeds at once, compilation included); "
            f"one run of {int(np.median(ev_all))} walks would take {per_walk * np.median(ev_all):.1f} s at that rate vs the paper's "
            f"{PAPER_SECONDS:.0f} s\nmedian seed reaches +25 % after {ev25} evaluations")


@dataclasses.dataclass(frozen=True)
class OnBound:
    """Where the bests lie relative to the bounds x0 +- alpha (shares of all coordinates)."""

    share: float  # on either bound
    lower: float
    upper: float
    seeds: int  # seeds with at least one coordinate on a bound
    n: int  # seeds
    mean_deviation: float  # mean |best - x0|, degrees


def on_bound(best_x: np.ndarray, lower, upper, x0, tol: float = BOUND_TOL_DEG) -> OnBound:
    """The bests ``best_x`` (seeds, D) against the bounds (§4: ``l = x0 - 2``, ``u = x0 + 2``): a
    coordinate within ``tol`` degrees of a bound is on it."""
    lo, hi = np.abs(best_x - lower) < tol, np.abs(best_x - upper) < tol
    on = lo | hi
    return OnBound(share=float(on.mean()), lower=float(lo.mean()), upper=float(hi.mean()), seeds=int(on.any(axis=1).sum()),
                   n=len(best_x), mean_deviation=float(np.abs(best_x - x0).mean()))


def on_bound_line(name: str, ob: OnBound) -> str:
    """One arm's bound line."""
    return (f"{name.upper()}: share of best coordinates on a bound {100 * ob.share:.1f} % "
            f"(lower {100 * ob.lower:.1f} %, upper {100 * ob.upper:.1f} %); "
            f"seeds with at least one coordinate on a bound: {ob.seeds} of {ob.n}; "
            f"mean |best - x0| = {ob.mean_deviation:.2f} deg")


def on_bounds(runs: dict) -> dict[str, OnBound]:
    """:func:`on_bound` of every arm of a runs file."""
    return {a: on_bound(runs[f"{a}_best_x"], runs["lower"], runs["upper"], runs["x0"]) for a in arms(runs)}


def recount(outer_end: np.ndarray, outer_x: np.ndarray, outer_f: np.ndarray, epsilon: float, accept_tol: float) -> np.ndarray:
    """SSA's counting rule (:class:`mjxgait.optim.StretchedSA`: a result becomes a solution when it
    is farther than ``epsilon`` from every known one and within ``accept_tol`` of the best known)
    re-applied to the recorded outer-iteration results: ``outer_end`` (seeds, iterations) bool,
    ``outer_x`` (seeds, iterations, D), ``outer_f`` (seeds, iterations). Returns (seeds,) counts.
    (The run's stretching used the configured epsilon; this recount asks how many of the results
    it produced another (epsilon, accept_tol) would call distinct.)"""
    counts = []
    for ends, xs, fs in zip(outer_end, outer_x, outer_f):
        sol_x, sol_f = [], []
        for x, f in zip(xs[ends], fs[ends]):
            if not np.isfinite(f):
                continue
            distinct = all(np.linalg.norm(x - y) > epsilon for y in sol_x)
            good = not sol_f or f >= max(sol_f) - accept_tol
            if distinct and good:
                sol_x.append(x)
                sol_f.append(f)
        counts.append(len(sol_x))
    return np.array(counts, np.int64)


def sensitivity_table(runs: dict, epsilons=EPSILONS, tolerances=TOLERANCES) -> str:
    """Markdown: share of seeds with exactly one solution (median count) for every (epsilon,
    accept_tol) of the grid, recounted from the recorded outer results (:func:`recount`)."""
    head = "| ε (deg) | " + " | ".join(f"tol {t:g} m" if np.isfinite(t) else "tol ∞" for t in tolerances) + " |"
    rows = [head, "|---|" + "---|" * len(tolerances)]
    for e in epsilons:
        cells = []
        for t in tolerances:
            c = recount(runs["ssa_outer_end"], runs["ssa_outer_x"], runs["ssa_outer_f"], e, t)
            cells.append(f"{100 * np.mean(c == 1):.0f} % ({np.median(c):g})")
        rows.append(f"| {e:g} | " + " | ".join(cells) + " |")
    return "\n".join(rows)


def outer_distances(runs: dict) -> np.ndarray:
    """Per seed, the distance (degrees) between its first outer iteration's result and the later
    ones (pooled): the spread epsilon must span for "one solution"."""
    out = []
    for ends, xs in zip(runs["ssa_outer_end"], runs["ssa_outer_x"]):
        r = xs[ends]
        out += [np.linalg.norm(r[j] - r[0]) for j in range(1, len(r))]
    return np.array(out)


def solutions_text(runs: dict) -> str:
    """SSA's distinct solutions per seed (§4: the paper found one), its completed outer iterations,
    the stopping rule, the spread of the outer results, then every arm's :func:`on_bound_line`."""
    ns = runs["ssa_n_solutions"]
    d = outer_distances(runs)
    lines = [f"distinct solutions per seed: {np.bincount(ns, minlength=int(ns.max()) + 1).tolist()} "
             "(count of seeds with 0, 1, 2, ... solutions)",
             f"outer iterations completed: {np.bincount(runs['ssa_outer']).tolist()} | stopping rule fired (patience or "
             f"capacity) by the end: {int(runs['ssa_stopped'].sum())} of {len(ns)}",
             (f"distance of later outer results from the first one: median {np.median(d):.1f} deg "
              f"[{d.min():.1f}, {d.max():.1f}]" if len(d) else "no seed completed a second outer iteration")]
    lines += [on_bound_line(a, ob) for a, ob in on_bounds(runs).items()]
    return "\n".join(lines)


def median_ci(values: np.ndarray, level: float = 0.95, resamples: int = 2000, seed: int = 0) -> tuple[float, float]:
    """Bootstrap percentile interval of the median (fixed seed: the same file gives the same text)."""
    v = np.asarray(values, np.float64)
    rng = np.random.default_rng(seed)
    med = np.median(v[rng.integers(0, len(v), (resamples, len(v)))], axis=1)
    a = (1 - level) / 2
    return float(np.quantile(med, a)), float(np.quantile(med, 1 - a))


PAPER_IMPROVEMENT = 95.0
"""§4: SSA's best walks 95 % further than x0 (0.174 against 0.089 m)."""


def claim1_verdict(improvement: np.ndarray) -> str:
    """Claim 1 (§4: +95 %) from the seeds' improvements (%): "not reproduced" when they lie below
    +95 % (one-sided Wilcoxon signed-rank test of improvement - 95, p < 0.05), "holds" when they do
    not and their median reaches +95 %, else "inconclusive" (also with fewer than 6 seeds)."""
    imp = np.asarray(improvement, np.float64)
    p = _wilcoxon(imp - PAPER_IMPROVEMENT, alternative="less")
    if p is None:
        return "inconclusive (too few seeds for a test)"
    if p < 0.05:
        return "not reproduced"
    return "holds" if np.median(imp) >= PAPER_IMPROVEMENT else "inconclusive"


def claim2_verdict(n_solutions: np.ndarray) -> tuple[str, float]:
    """Claim 2 (§4: SSA "was capable to identify only one solution"): the share of seeds with
    exactly one solution; "holds" when at least half, "partly" when any, else "not reproduced"."""
    one = float(np.mean(n_solutions == 1))
    return ("holds" if one >= 0.5 else "partly" if one > 0 else "not reproduced"), one


def _wilcoxon(d: np.ndarray, alternative: str = "two-sided", min_seeds: int = 6):
    from scipy import stats

    d = np.asarray(d, np.float64)
    if len(d) < min_seeds:
        return None
    if np.all(d == 0):
        return 1.0
    return float(stats.wilcoxon(d, alternative=alternative).pvalue)


def paired_test(ssa_best_f: np.ndarray, sa_best_f: np.ndarray, min_seeds: int = 6):
    """Wilcoxon signed-rank p of SSA against the control, paired by seed; None below ``min_seeds``."""
    return _wilcoxon(np.asarray(ssa_best_f) - np.asarray(sa_best_f), min_seeds=min_seeds)


def compare_verdict(p: float | None, median_diff: float) -> str:
    """SSA vs plain SA at equal walks: which is better at p < 0.05 (paired), else no difference."""
    if p is None:
        return "not tested (too few seeds)"
    if p >= 0.05:
        return "no significant difference"
    return "SSA better" if median_diff > 0 else "plain SA better"


def resim(runs: dict, field: str, arm: str | None = None) -> np.ndarray:
    """A re-simulation field (``resim_f``, ``noisy_f``, ``rigid_f``, ...) of x0 (``arm=None``) or of
    an arm's bests (seeds,): the gaits were simulated as ``[x0, ssa bests, sa bests]``."""
    v = runs[field]
    if arm is None:
        return v[..., 0]
    i = arms(runs).index(arm)
    n = int(runs["seeds"])
    return v[..., 1 + i * n: 1 + (i + 1) * n]


@dataclasses.dataclass(frozen=True)
class Noisy:
    """The bests re-walked in the noisy system (:data:`NOISE_DEG`): per seed the mean over the
    noisy walks, against x0's mean over its noisy walks."""

    x0: float  # mean noisy f(x0), m
    best: np.ndarray  # (seeds,) mean noisy f(best)
    improvement: np.ndarray  # (seeds,) percent over the noisy x0
    retained: float  # median noisy gain / median noiseless gain
    p: float | None  # Wilcoxon, one-sided: noisy f(best) > noisy f(x0)
    falls: int  # noisy walks of the bests that fell (of seeds x trials)


def noisy(runs: dict, arm: str = "ssa") -> Noisy:
    fx0 = float(np.mean(resim(runs, "noisy_f")))
    best = resim(runs, "noisy_f", arm).mean(axis=0)
    gain0 = np.median(runs[f"{arm}_best_f"]) - float(runs["f_x0"])
    retained = float((np.median(best) - fx0) / gain0) if gain0 != 0 else float("nan")
    falls = int(resim(runs, "noisy_fallen", arm).sum())
    return Noisy(x0=fx0, best=best, improvement=100 * (best / fx0 - 1), retained=retained,
                 p=_wilcoxon(best - fx0, alternative="greater"), falls=falls)


def noise_verdict(nz: Noisy) -> str:
    """§5 "even in a noisily system": "holds" when the bests beat x0 under noise (p < 0.05) by a
    median of at least +25 %, "partly" when they beat it (p < 0.05) by less, else "not reproduced"."""
    if nz.p is None:
        return "not tested (too few seeds)"
    if nz.p >= 0.05:
        return "not reproduced"
    return "holds" if np.median(nz.improvement) >= 25 else "partly"


def falls_text(runs: dict) -> str:
    """Falls of x0 and of every arm's bests on the headline model (re-walked natively), with the
    distance at the feet (the fitness) against the torso's (which a fall's lunge would inflate)."""
    lines = [f"x0: {'falls' if resim(runs, 'resim_fallen') else 'does not fall'} in the {float(runs['duration'])} s walk; "
             f"feet {resim(runs, 'resim_support'):.3f} m, torso {resim(runs, 'resim_torso'):.3f} m"]
    for a in arms(runs):
        fl = resim(runs, "resim_fallen", a)
        lunge = resim(runs, "resim_torso", a) - resim(runs, "resim_support", a)
        lines.append(f"{a.upper()} bests: {int(fl.sum())} of {len(fl)} fall; torso - feet distance median "
                     f"{1000 * np.median(lunge):+.1f} mm [{1000 * lunge.min():+.1f}, {1000 * lunge.max():+.1f}]")
    return "\n".join(lines)


def transfer_text(runs: dict) -> str:
    """The bests re-walked on the other backend (:func:`transfer_walks`; files without it: natively)
    against their scores in the run (the transfer between backends), and on the rigid-joint control model."""
    lines = []
    field, other = ("transfer_f", str(runs["transfer_backend"])) if "transfer_f" in runs else ("resim_f", "native")
    for a in arms(runs):
        d = resim(runs, field, a) - runs[f"{a}_best_f"]
        imp_n = improvement(resim(runs, field, a), resim(runs, field))
        imp_r = improvement(resim(runs, "rigid_f", a), resim(runs, "rigid_f"))
        lines.append(f"{a.upper()}: {other} - {runs['backend']} per best median {1000 * np.median(d):+.1f} mm "
                     f"[{1000 * d.min():+.1f}, {1000 * d.max():+.1f}]; improvement on {other} +{np.median(imp_n):.0f} %; "
                     f"on the rigid-joint control {np.median(imp_r):+.0f} % (x0 {resim(runs, 'rigid_f'):.3f} m, "
                     f"{int(resim(runs, 'rigid_fallen', a).sum())} bests fall)")
    return "\n".join(lines)


def summary(runs: dict) -> str:
    """The verdicts on the paper's claims (§4-5) and the control, falls, transfer and speed
    findings, as Markdown, from a runs file's contents alone."""
    f_x0 = float(runs["f_x0"])
    imp = {a: improvement(runs[f"{a}_best_f"], f_x0) for a in arms(runs)}
    ns = runs["ssa_n_solutions"]
    mi = np.median(imp["ssa"])
    lo, hi = median_ci(imp["ssa"])
    ev25 = evaluations_to_gain(runs["ssa_best"], runs["ssa_evaluations"], f_x0)
    lines = ["### Summary",
             f"- **f(x0) = {f_x0:.3f} m** (paper 0.089 m) on the {runs['robot']} model, "
             f"{'falling' if resim(runs, 'resim_fallen') else 'without falling'} in the {float(runs['duration'])} s walk.",
             f"- **Claim 1, SSA improves x0 by 95 % (2942 iterations): {claim1_verdict(imp['ssa'])}** at this budget. Median over {len(imp['ssa'])} seeds of "
             f"best / f(x0) - 1 = +{mi:.0f} % (95 % CI {lo:+.0f} … {hi:+.0f} %, range {imp['ssa'].min():+.0f} … {imp['ssa'].max():+.0f} %"
             + (f"; below +95 %: Wilcoxon p = {p1:.2g}" if (p1 := _wilcoxon(imp['ssa'] - PAPER_IMPROVEMENT, alternative="less")) is not None else "")
             + ") with "
             f"{int(np.median(runs['ssa_evaluations'][:, -1]))} walks per seed; best walk {runs['ssa_best_f'].max():.3f} m. "
             + (f"The median seed is +25 % after {ev25} walks." if ev25 is not None else "The median seed never reaches +25 %.")]
    if "sa" in imp:
        p = paired_test(runs["ssa_best_f"], runs["sa_best_f"])
        dm = float(np.median(runs["ssa_best_f"] - runs["sa_best_f"]))
        lines.append(f"- **SSA vs plain SA at equal walks (paired by seed): {compare_verdict(p, dm)}.** SA median "
                     f"+{np.median(imp['sa']):.0f} %; SSA − SA per seed median {1000 * dm:+.1f} mm"
                     + (f", Wilcoxon p = {p:.2g}" if p is not None else " (too few seeds for a test)") + ".")
    v2, one = claim2_verdict(ns)
    lines.append(f"- **Claim 2, one solution: {v2}** ({100 * one:.0f} % of seeds found exactly one; counts {np.bincount(ns).tolist()}; "
                 f"stopping rule fired in {int(runs['ssa_stopped'].sum())} of {len(ns)} runs). ε = {EPSILON_USED:g}° and "
                 f"accept_tol = {TOL_USED:g} m; the sensitivity table shows the count under other choices.")
    nz = noisy(runs)
    lines.append(f"- **Works in a noisy system (§5): {noise_verdict(nz)}.** {int(runs['noise_trials'])} walks each with "
                 f"{NOISE_DEG}° servo offsets: x0 {nz.x0:.3f} m, SSA bests median {np.median(nz.best):.3f} m "
                 f"({np.median(nz.improvement):+.0f} % over the noisy x0, {100 * nz.retained:.0f} % of the noiseless gain kept)"
                 + (f", Wilcoxon p = {nz.p:.2g}" if nz.p is not None else " (too few seeds for a test)") + ".")
    lines.append(f"- **Claim 3, 3030 s on a Core i7: not comparable as a claim, measured:** {float(runs['ssa_wall_s']):.1f} s for "
                 f"{len(ns)} runs at once on {runs['device']} (compilation included).")
    fl = resim(runs, "resim_fallen", "ssa")
    lines.append(f"- **Falls:** {int(fl.sum())} of {len(fl)} SSA bests fall; the distance is taken at the feet up to the "
                 f"fall onset, so no best scores a lunge.")
    share = on_bound(runs["ssa_best_x"], runs["lower"], runs["upper"], runs["x0"]).share
    lines.append(f"- Bests on a bound: {100 * share:.1f} % of SSA's coordinates — "
                 + ("the ±2° box constrains the search (a finding about the paper's ranges)." if share > 0.1
                    else "the ±2° box is rarely binding."))
    rep, duration = report(runs), float(runs["duration"])
    lines.append(f"- **Speed.** The best gait walks {rep['best']['walk_distance_m']:.3f} m in {duration} s "
                 f"({100 * rep['best']['walk_distance_m'] / duration:.1f} cm/s); the paper gives no walk time.")
    return "\n".join(lines)


#: the figures' colour of each arm
COLORS = {"ssa": "tab:blue", "sa": "tab:orange"}


def progress_figure(runs: dict):
    """Fig. 6 analogue: every seed's best-so-far against evaluations (thin), the median over seeds
    (thick), per arm; the paper's f(x0) and optimum (dotted), our f(x0), the paper's 2942 iterations."""
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 3.8))
    for a in arms(runs):
        ev, b = runs[f"{a}_evaluations"], runs[f"{a}_best"]
        for s in range(b.shape[0]):
            ax.plot(ev[s], b[s], color=COLORS[a], lw=0.5, alpha=0.35)
        ax.plot(np.median(ev, axis=0), np.median(b, axis=0), color=COLORS[a], lw=2.2,
                label=f"{a.upper()} (median of {b.shape[0]} seeds)")
    ax.axhline(PAPER_F_X0, color="0.3", ls=":", lw=1)
    ax.text(0, PAPER_F_X0, " paper f(x0)", va="bottom", fontsize=8)
    ax.axhline(PAPER_BEST, color="0.3", ls=":", lw=1)
    ax.text(0, PAPER_BEST, " paper optimum", va="bottom", fontsize=8)
    ax.axhline(float(runs["f_x0"]), color="k", lw=0.8)
    ax.text(0, float(runs["f_x0"]), " our f(x0)", va="top", fontsize=8)
    ax.axvline(PAPER_ITERATIONS, color="0.6", ls="--", lw=0.8)
    ax.set_xlabel("evaluations (walks)")
    ax.set_ylabel("best distance walked (m)")
    ax.grid(alpha=0.3)
    ax.legend(loc="lower right")
    ax.set_title("best-so-far distance (Fig. 6 analogue)")
    fig.tight_layout()
    return fig


def deviation_figure(best_x: np.ndarray, x0: np.ndarray, alpha: float = 2.0):
    """SSA's bests relative to x0 per joint (eq. 3's columns), all keyframes and seeds pooled, with
    the bounds +- ``alpha`` (§4)."""
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 2.6))
    d = best_x - x0
    ax.boxplot(d.reshape(-1, JOINTS))  # rows: (seed, keyframe), columns: eq. 3 columns
    ax.set_xticks(range(1, JOINTS + 1), [c.replace("_", "\n") for c in LIMA_COLUMNS])
    ax.axhline(alpha, color="r", lw=0.6)
    ax.axhline(-alpha, color="r", lw=0.6)
    ax.set_ylabel("best - x0 (deg)")
    ax.tick_params(axis="x", labelsize=6)
    ax.set_title("SSA bests relative to x0, per joint (all keyframes, seeds)")
    fig.tight_layout()
    return fig


def main(argv=None):
    """``python -m mjxgait.papers.lima.study --budget paper --out notebooks/lima_runs.npz``: run the
    study at a preset budget and write its runs file (then print the verdicts)."""
    import argparse

    ap = argparse.ArgumentParser(description=main.__doc__)
    ap.add_argument("--budget", default="paper", choices=sorted(BUDGETS))
    ap.add_argument("--out", default="notebooks/lima_runs.npz")
    a = ap.parse_args(argv)
    t0 = time.perf_counter()
    out = pathlib.Path(a.out)
    partial = out.with_suffix(".partial.npz")
    resume = read_runs(partial) if partial.exists() else None  # a study cut short goes on from its arms
    if resume is not None:
        print(f"resuming from {partial}: arms {[a for a in ('ssa', 'sa') if f'{a}_best_x' in resume]} kept")
    path = write_runs(out, run(budget(a.budget), partial=partial, resume=resume, progress=True))
    partial.unlink(missing_ok=True)  # everything is in the runs file now
    runs = read_runs(path)
    print(runs_text(runs, path))
    print(numbers_table(runs))
    print(solutions_text(runs))
    print(sensitivity_table(runs))
    print(falls_text(runs))
    print(transfer_text(runs))
    print(summary(runs))
    print(f"study wall time {time.perf_counter() - t0:.1f} s")


if __name__ == "__main__":
    main()
