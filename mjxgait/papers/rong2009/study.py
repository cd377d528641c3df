"""The rong2009 study on the study layer: Fig. 2-4 of Rong et al. (2009) from our runs, and its claims.

The paper shows one run per inertia schedule and claims that (1) eq. 8 ends with a better gait than
eq. 7, (2) both runs peak around iteration 25, when w reaches 0, and (3) the eq. 8 learning curve is
less smooth after iteration 10. Three arms — eq. 7, eq. 8 and a constant-w control — differ only in the
PSO's inertia knots, so :data:`STUDY` runs them as **one** paired compiled sweep into one result
folder per arm (``mjxgait study rong2009 --budget paper``; :mod:`mjxgait.study.arms`). Everything
else reads those folders (:func:`load_runs`): the figures, the claims (:data:`CLAIMS`, judged by
:func:`verdicts` with the layer's tests), the bounds, the best gait walked again and the summary.

The claims were moved onto the layer after the stored runs were made; each keeps the test and margin
of the rule that judged it before (claim 1: a two-sided Wilcoxon test; claim 2: the 5 % stall share;
claim 3: the share of falls and the gap to the best, which the old rule required together), none was
chosen from the data. "Partly" is gone: claims 2 and 3 are two claims each.
"""

from __future__ import annotations

import dataclasses
import pathlib

import jax
import jax.numpy as jnp
import numpy as np

from mjxgait import viz
from mjxgait import fitness as measures
from mjxgait.config import param
from mjxgait.papers.rong2009.experiment import ENTRY, INERTIA, INERTIA_KNOTS, space as trot_space
from mjxgait.study import Arm, Claim, Study, StudyBudget, judge, load, markdown, not_testable, presets, stats  # noqa: F401  (markdown: the notebook's verdict table)
from mjxgait.study.arms import read_spec
from mjxgait.study.runs_file import should_run  # noqa: F401  (the notebook's MJXGAIT_RUN)

W_CONTROL = 0.5  # the control's constant inertia: the mean of eq. 7 and eq. 8 over their first 25 moves
K_ZERO = 25  # the iteration at which eq. 7 and eq. 8 reach w = 0
KEY = 7  # the study's base PRNG seed
#: Every arm's inertia as four (k, w) knots, so the three stack as one sweep's params (eq. 7 gets an
#: extra knot (60, 0), which changes nothing: w is constant after the last knot).
ARMS = {"eq7": tuple(INERTIA_KNOTS["eq7"]) + ((60.0, 0.0),), "eq8": tuple(INERTIA_KNOTS["eq8"]),
        "control": tuple((float(k), W_CONTROL) for k in range(4))}
ARM_LABEL = {"eq7": "eq. 7", "eq8": "eq. 8", "control": f"constant w = {W_CONTROL}"}
ARM_COLOR = {"eq7": "tab:green", "eq8": "tab:blue", "control": "tab:orange"}  # the paper's Fig. 4 colours


@dataclasses.dataclass(frozen=True)
class Budget(StudyBudget):
    """``seeds`` paired runs per arm of ``iterations`` iterations (the paper: one run of 30) with walks
    of ``duration`` s (the paper: 5)."""

    seeds: int = param(100, ge=1)
    iterations: int = param(60, ge=1)  # twice the paper's 30, to see what happens after w reaches 0
    duration: float = param(5.0, gt=0.0, le=600.0)


BUDGETS = presets(Budget, paper={}, smoke={"seeds": 2, "iterations": 3, "duration": 0.5})


def knots(arms=None) -> np.ndarray:
    """The knots of ``arms`` (default :data:`ARMS`) stacked: (P, 4, 2), each row (k, w)."""
    arms = ARMS if arms is None else arms
    return np.stack([np.asarray(arms[a], np.float32) for a in arms])


def arms(budget: Budget) -> list[Arm]:
    """The three arms of ``budget``: one experiment config (``schedule`` only names the default knots,
    which every arm replaces), the same seeds and key (paired), other inertia knots."""
    ov = {"schedule": "eq8", "iterations": budget.iterations, "duration": budget.duration}
    return [Arm(a, ENTRY, ov, {"inertia_k": k[:, 0].tolist(), "inertia_w": k[:, 1].tolist()}, budget.seeds, KEY,
                ARM_LABEL[a]) for a, k in zip(ARMS, knots())]


def arm_inertia(k, arms_=None) -> dict[str, np.ndarray]:
    """w(k) of every arm (linear interpolation between its knots, constant outside them)."""
    arms_ = ARMS if arms_ is None else arms_
    kn, k = knots(arms_), np.asarray(k)
    return {a: np.interp(k, kn[p, :, 0], kn[p, :, 1]) for p, a in enumerate(arms_)}


def mean_inertia(moves: int = K_ZERO) -> dict[str, float]:
    """Mean w of eq. 7 and eq. 8 over moves 1 ... ``moves`` (iteration 0 evaluates the random swarm)."""
    w = arm_inertia(np.arange(moves + 1))
    return {a: float(w[a][1:].mean()) for a in ("eq7", "eq8")}


def inertia_text() -> str:  # the control's w beside the schedules' mean w
    w = mean_inertia()
    return (f"mean w over moves 1-{K_ZERO}: eq. 7 {w['eq7']:.3f}, eq. 8 {w['eq8']:.3f}, "
            f"both {np.mean(list(w.values())):.3f} -> control w = {W_CONTROL}")


def plot_schedules(ax=None, k_max: int = 30):
    """Fig. 2: the inertia weight w(k) of eq. 7 and eq. 8 for k = 0 ... k_max."""
    ax = viz.axes(ax)
    k = np.arange(int(k_max) + 1)
    for eq, style, c in (("eq7", "o-", "tab:green"), ("eq8", "s-", "tab:blue")):
        ax.plot(k, np.asarray(INERTIA[eq](k)), style, ms=3, color=c, label=f"eq. {eq[2:]}")
    ax.set(xlabel="iteration k", ylabel="inertia weight w", xlim=(0, k_max))
    ax.set_ylim(bottom=0)
    ax.grid(alpha=0.3)
    ax.legend()
    return ax


def plot_arm_inertia(iterations: int = 60, ax=None):
    """Fig. 2 for the three arms: w(k) for k = 0 ... max(iterations, 31) - 1; dotted: iteration 25."""
    ax = viz.axes(ax, figsize=(6.5, 3.2))
    k = np.arange(max(int(iterations), 31))
    for a, w in arm_inertia(k).items():
        ax.plot(k, w, "o-", ms=2.5, color=ARM_COLOR[a], label=ARM_LABEL[a])
    ax.axvline(K_ZERO, color="0.5", lw=0.8, ls=":")
    ax.set(xlabel="iteration k", ylabel="inertia weight w", title="inertia weight w(k) of the three arms")
    ax.set_ylim(bottom=0)
    ax.grid(alpha=0.3)
    ax.legend()
    ax.figure.tight_layout()
    return ax


STUDY = Study("rong2009", BUDGETS, arms, description="APSO inertia schedules eq. 7 / eq. 8 and a constant-w control",
              timings={"paper": "168 s on one NVIDIA H100 (MJX); 1299 s on a quiet 2-core CPU (native); compilation included",
                       "smoke": "26 s on a 2-core CPU shared with other jobs (native, compilation included)"})


# --- the runs as the analysis reads them --------------------------------------------------------
@dataclasses.dataclass(frozen=True)
class Runs:
    """A study folder read back, every array float64 and keyed by arm."""

    path: pathlib.Path
    arms: tuple[str, ...]
    history: dict  # {arm: {field: (S, K)}}: best, iteration_best, mean, best_half_mean, evaluations, invalid
    best_f: dict  # {arm: (S,)}
    best_x: dict  # {arm: (S, D)}
    names: tuple[str, ...]  # the D search parameters
    lower: np.ndarray  # (D,)
    upper: np.ndarray  # (D,)
    seeds: int
    iterations: int
    duration: float  # s per walk
    device: str
    backend: str
    wall_s: float


def load_runs(path) -> Runs:
    """The study folder ``path`` (one result folder per arm, :func:`mjxgait.study.load`) as :class:`Runs`."""
    path = pathlib.Path(path)
    meta, box = read_spec(path)["study"], trot_space()
    runs = load(path, search_names=box.search_names)
    first = next(iter(runs.values()))
    return Runs(path=path, arms=tuple(runs), history={a: r.history for a, r in runs.items()},
                best_f={a: r.best_f for a, r in runs.items()}, best_x={a: r.best_x for a, r in runs.items()},
                names=tuple(box.search_names), lower=np.asarray(box.lower, np.float64),
                upper=np.asarray(box.upper, np.float64), seeds=first.seeds, iterations=first.iterations,
                duration=float(first.config["config"]["duration"]), device=str(meta.get("device")),
                backend=str(meta.get("backend", first.config["backend"])), wall_s=float(first.summary["wall_s"]))


def pairing(runs: Runs) -> dict:
    """How identical the arms' identical initial swarms scored: |swarm mean at iteration 0 of an arm
    minus the first arm's|, its median and max (cm/s) and the share of seeds above 0.01 cm/s (0 on a
    CPU; on a GPU a candidate can score differently at another batch position)."""
    first = runs.history[runs.arms[0]]["mean"][:, 0]
    d0 = np.stack([np.abs(runs.history[a]["mean"][:, 0] - first) for a in runs.arms[1:]])
    return dict(median=float(np.median(d0)), max=float(d0.max()), share=float(np.mean(d0 > 0.01)))


def initial_swarm(runs: Runs) -> dict:  # the random initial particles (iteration 0, the same for every arm)
    h = runs.history[runs.arms[0]]
    return {"mean": float(np.median(h["mean"][:, 0])), "best": float(np.median(h["iteration_best"][:, 0]))}


def runs_text(runs: Runs) -> str:
    p = pairing(runs)
    return (f"iteration 0 (identical swarms): |swarm mean of an arm - {runs.arms[0]}'s| median {p['median']:.3f}, "
            f"max {p['max']:.2f} cm/s; {100 * p['share']:.0f} % of seeds differ by > 0.01 cm/s\n"
            f"{runs.path}: {len(runs.arms)} arms x {runs.seeds} seeds x {runs.iterations} iterations, "
            f"{runs.duration} s walks, run on {runs.device} ({runs.backend}) in {runs.wall_s:.1f} s")


def final_table_markdown(runs: Runs) -> str:
    """Per arm: the final best's median, IQR and max over seeds, and the invalid (NaN) evaluations."""
    rows = [f"| {ARM_LABEL.get(a, a)} | {np.median(f):.2f} | {np.percentile(f, 25):.2f} - {np.percentile(f, 75):.2f} "
            f"| {f.max():.2f} | {int(runs.history[a]['invalid'].sum())} |" for a, f in runs.best_f.items()]
    return ("| arm | final best, median (cm/s) | IQR | max | invalid (NaN) evaluations |\n|:--|--:|--:|--:|--:|\n"
            + "\n".join(rows))


def plot_learning_curves(runs: Runs, seed: int = 0):
    """Fig. 3, a row per arm: the median and IQR over seeds of the best so far, the swarm mean and the
    better half's mean (left) and one seed (right, the kind of single run the paper shows)."""
    import matplotlib.pyplot as plt

    n = len(runs.arms)
    fig, axes = plt.subplots(n, 2, figsize=(11, 3.3 * n), sharex=True, sharey=True, squeeze=False)
    for row, a in enumerate(runs.arms):
        viz.plot_learning_curves(runs.history[a], ax=axes[row, 0])
        axes[row, 0].set_title(f"{ARM_LABEL.get(a, a)}: median and IQR over {runs.seeds} seeds")
        viz.plot_single_run(runs.history[a], seed=seed, ax=axes[row, 1])
        axes[row, 1].set_title(f"{ARM_LABEL.get(a, a)}: seed {seed}")
        for ax in axes[row]:
            ax.set_ylabel("forward speed (cm/s)")
            ax.axvline(K_ZERO, color="0.5", lw=0.8, ls=":")
            if row < n - 1:
                ax.set_xlabel("")
    fig.tight_layout()
    return fig


def plot_iteration_best(runs: Runs, ax=None):
    """Fig. 4: the best particle of every iteration (solid, IQR band) and the best so far (dashed),
    median over seeds, one colour per arm."""
    ax = viz.axes(ax, figsize=(9, 4.4))
    for a in runs.arms:
        c, label = ARM_COLOR.get(a, "0.3"), ARM_LABEL.get(a, a)
        viz.plot_learning_curves(runs.history[a], ax=ax, fields=("iteration_best",), label=label,
                                 colors={"iteration_best": c})
        viz.plot_learning_curves(runs.history[a], ax=ax, fields=("best",), label=label, colors={"best": c},
                                 linestyle="--", band=None)
    ax.axvline(K_ZERO, color="0.5", lw=0.8, ls=":")
    ax.set(ylabel="forward speed (cm/s)",
           title=f"best of every iteration (solid, IQR band) and best so far (dashed), median of {runs.seeds} seeds")
    ax.figure.tight_layout()
    return ax


# --- the claims ---------------------------------------------------------------------------------
STALL = 0.05  # "peaks at 25": a seed makes less than 5 % of its total gain after iteration 25
K_MIN = 40  # runs must go on >= 15 iterations past 25, or a run still improving at the end looks like a peak
W0, W1 = 10, 30  # claim 3's window: after iteration 10, to the paper's 30 iterations

CLAIMS = (
    Claim("1", "eq. 8 ends with a better gait than eq. 7", "final best f8 − f7 per seed, cm/s",
          "wilcoxon", "greater", effect=0.3),
    Claim("2a", "eq. 7 finds its best around iteration 25, when w reaches 0",
          "share of a seed's total gain made after iteration 25 (eq. 7)", "wilcoxon", "less", STALL, effect=0.5),
    Claim("2b", "eq. 8 finds its best around iteration 25, when w reaches 0",
          "share of a seed's total gain made after iteration 25 (eq. 8)", "wilcoxon", "less", STALL, effect=0.5),
    Claim("3a", "eq. 8's curve is less smooth after iteration 10: its swarm mean falls more often",
          "share of moves 11-29 in which the swarm mean falls, eq. 8 − eq. 7", "wilcoxon", "greater", effect=0.3),
    Claim("3b", "eq. 8's curve is less smooth after iteration 10: its swarm tries poorer sets",
          "mean gap (best − swarm mean) / best over iterations 10-29, eq. 8 − eq. 7", "wilcoxon", "greater",
          effect=0.3),
)
"""The paper's claims, each with its statistic and test (see the module docstring)."""


def plateau(best) -> dict:
    """Per seed of ``best`` (S, K): ``found``, the iteration of the first visit of the final best;
    ``after``, the gain after iteration 25; ``share``, that gain over the seed's total gain (NaN without gain)."""
    best = np.asarray(best, np.float64)
    final = best[:, -1]
    total, after = final - best[:, 0], final - best[:, K_ZERO]
    return dict(found=np.argmax(best >= final[:, None], axis=1), after=after,
                share=np.where(total > 0, after / np.where(total > 0, total, 1.0), np.nan))


def roughness(h: dict, w0: int = W0, w1: int = W1) -> dict:
    """Scale-free roughness of the swarm mean over iterations w0 ... w1 - 1, per seed: ``falls``, the
    share of moves in which it falls; ``gap``, the mean of (best so far − swarm mean) / best so far."""
    m, b = h["mean"][:, w0:w1], h["best"][:, w0:w1]
    return dict(falls=np.mean(np.diff(m, axis=1) < 0, axis=1), gap=np.mean((b - m) / np.where(b > 0, b, np.nan), axis=1))


def verdicts(runs: Runs, checks: dict | None = None) -> list:
    """Every claim of :data:`CLAIMS` judged on ``runs`` (:func:`mjxgait.study.judge`)."""
    c1, c2a, c2b, c3a, c3b = CLAIMS
    out = [judge(c1, runs.best_f["eq8"], runs.best_f["eq7"], checks=checks)]
    for c, a in ((c2a, "eq7"), (c2b, "eq8")):
        if runs.iterations < K_MIN:
            out.append(not_testable(c, f"the runs have {runs.iterations} iterations; the claim needs {K_MIN}"))
        else:
            out.append(judge(c, plateau(runs.history[a]["best"])["share"], checks=checks))
    for c, m in ((c3a, "falls"), (c3b, "gap")):
        if runs.iterations < W0 + 3:
            out.append(not_testable(c, f"the runs have {runs.iterations} iterations; the claim needs {W0 + 3}"))
        else:
            u = {a: roughness(runs.history[a], W0, min(W1, runs.iterations)) for a in ("eq7", "eq8")}
            out.append(judge(c, u["eq8"][m], u["eq7"][m], checks=checks))
    return out


def details_markdown(runs: Runs) -> str:
    """The numbers behind the claims, per arm and for the control: paired final-best differences with a
    bootstrap CI, where each arm finds its best and how much it gains after 25, and the roughness."""
    lines = ["| comparison | median paired difference (cm/s) [bootstrap 95 % CI] | Wilcoxon p | seeds the first wins |",
             "|:--|--:|--:|--:|"]
    for a, b in (("eq8", "eq7"), ("control", "eq7"), ("control", "eq8")):
        d = runs.best_f[a] - runs.best_f[b]
        med, lo, hi = stats.bootstrap_median_ci(d)
        lines.append(f"| {ARM_LABEL[a]} − {ARM_LABEL[b]} | {med:+.2f} [{lo:+.2f}, {hi:+.2f}] | "
                     f"{stats.wilcoxon(d).p:.2g} | {100 * np.mean(d > 0):.0f} % |")
    lines += ["", "| arm | final best first found at, median (IQR) | seeds improving after 25 | gain after 25, median "
              "(cm/s) | share of gain after 25, median | swarm mean falls, 10-29 | gap to the best, 10-29 |",
              "|:--|--:|--:|--:|--:|--:|--:|"]
    for a in runs.arms:
        p = plateau(runs.history[a]["best"]) if runs.iterations > K_ZERO else None
        u = roughness(runs.history[a], W0, min(W1, runs.iterations))
        cells = ("— | — | — | —" if p is None else
                 f"{np.median(p['found']):.0f} ({np.percentile(p['found'], 25):.0f} - {np.percentile(p['found'], 75):.0f})"
                 f" | {100 * np.mean(p['after'] > 0):.0f} % | {np.median(p['after']):.2f} | "
                 f"{100 * np.nanmedian(p['share']) if np.any(np.isfinite(p['share'])) else np.nan:.1f} %")
        lines.append(f"| {ARM_LABEL.get(a, a)} | {cells} | {100 * np.median(u['falls']):.0f} % | "
                     f"{100 * np.nanmedian(u['gap']):.0f} % |")
    return "\n".join(lines)


def bounds(runs: Runs, margin: float = 0.01) -> tuple[dict, str]:
    """Per arm, the share of (seed, parameter) pairs of the best gaits within ``margin`` x the range of a
    bound, and a Markdown table of it per parameter."""
    span = runs.upper - runs.lower
    on = {a: (runs.best_x[a] <= runs.lower + margin * span, runs.best_x[a] >= runs.upper - margin * span)
          for a in runs.arms}
    rows = ["| parameter | range | " + " | ".join(f"{ARM_LABEL.get(a, a)}: lower / upper" for a in runs.arms) + " |",
            "|:--|--:|" + "--:|" * len(runs.arms)]
    for j, n in enumerate(runs.names):
        rows.append(f"| {n} | {runs.lower[j]:g} - {runs.upper[j]:g} | " + " | ".join(
            f"{100 * lo[:, j].mean():.0f} % / {100 * hi[:, j].mean():.0f} %" for lo, hi in on.values()) + " |")
    share = {a: float((lo | hi).mean()) for a, (lo, hi) in on.items()}
    rows.append("| **all parameters** | | " + " | ".join(f"**{100 * share[a]:.0f} %** on a bound" for a in runs.arms) + " |")
    return share, "\n".join(rows)


@dataclasses.dataclass(frozen=True)
class BestGait:
    """The best run of all arms walked once more alone (the runs' walk duration) on both backends."""

    arm: str
    seed: int
    x: np.ndarray  # (D,) search vector
    f: float  # the fitness the optimiser recorded, cm/s
    speed: float  # re-walked forward speed, cm/s
    fell: bool
    max_tilt_deg: float
    forward_cm: float
    lateral_cm: float
    heading_deg: float
    period_s: float
    paws: tuple[str, ...]
    contact: np.ndarray  # (paws,) share of control steps each paw touches the floor
    backend: str
    other_backend: str
    speed_other: float

    @property
    def walks_alone(self) -> bool:
        """The world check ``best_walks_alone``: no fall, and both backends within 5 % of the record."""
        return (not self.fell) and all(abs(v - self.f) <= 0.05 * abs(self.f) for v in (self.speed, self.speed_other))


def best_gait(runs: Runs, **overrides) -> BestGait:
    """The best run of all arms walked once more (``overrides`` go to the rong2009 experiment)."""
    from mjxgait.experiment import build

    flat = np.stack([runs.best_f[a] for a in runs.arms])
    p, seed = np.unravel_index(int(np.argmax(flat)), flat.shape)
    arm = runs.arms[p]
    x = runs.best_x[arm][seed]
    exp = build(ENTRY, duration=runs.duration, **overrides)
    full = exp.problem.space.expand(jnp.asarray(x, jnp.float32))[None]
    s = jax.tree.map(np.asarray, exp.simulator.rollout(full))
    backend = exp.simulator.resolved_backend
    other = "native" if backend == "mjx" else "mjx"
    start = s.torso_xyz[0, 0]
    return BestGait(arm=arm, seed=int(seed), x=x, f=float(runs.best_f[arm][seed]),
                    speed=float(np.asarray(measures.forward_speed(s))[0]), fell=bool(s.fallen[0]),
                    max_tilt_deg=float(np.rad2deg(s.max_tilt[0])), forward_cm=100 * float(s.final_xyz[0, 0] - start[0]),
                    lateral_cm=100 * float(s.final_xyz[0, 1] - start[1]),
                    heading_deg=float(np.rad2deg(np.angle(np.exp(1j * (s.torso_rpy[0, -1, 2] - s.start_yaw[0]))))),
                    period_s=0.008 * float(exp.problem.space.to_dict(x)["step_length"]),
                    paws=tuple(exp.simulator.robot.foot_geoms), contact=np.asarray(s.foot_contact[0], np.float64),
                    backend=backend, other_backend=other,
                    speed_other=float(np.asarray(measures.forward_speed(exp.simulator.rollout(full, backend=other)))[0]))


def best_gait_text(g: BestGait) -> str:
    return (f"best run: {ARM_LABEL.get(g.arm, g.arm)}, seed {g.seed}: {g.f:.2f} cm/s recorded; walked again alone "
            f"{g.speed:.2f} cm/s ({g.backend}) and {g.speed_other:.2f} cm/s ({g.other_backend}), fell: {g.fell}, "
            f"max tilt {g.max_tilt_deg:.1f} deg\nin {g.period_s:.3f} s steps: x {g.forward_cm:.1f} cm, lateral "
            f"{g.lateral_cm:+.1f} cm, heading change {g.heading_deg:+.1f} deg; paw contact fractions "
            + ", ".join(f"{p} {c:.2f}" for p, c in zip(g.paws, g.contact)))


def summary_markdown(runs: Runs, vs: list, g: BestGait) -> str:
    """The runs, every verdict and the best gait in one list."""
    init, f = initial_swarm(runs), runs.best_f
    lines = [f"- **Runs**: {len(runs.arms)} arms × **{runs.seeds} seeds** × {runs.iterations} iterations × 10 particles, "
             f"{runs.duration:g} s walks, one paired compiled sweep on {runs.device} ({runs.backend}): "
             f"{runs.wall_s:.0f} s including compilation.",
             "- **Final best**, median (IQR): " + "; ".join(
                 f"{ARM_LABEL.get(a, a)} {np.median(f[a]):.2f} ({np.percentile(f[a], 25):.2f} - "
                 f"{np.percentile(f[a], 75):.2f}) cm/s" for a in runs.arms)
             + f"; random initial particles: median swarm mean {init['mean']:.2f} cm/s."]
    lines += [f"- **({v.claim.id}) {v.claim.paper_text}: {v.verdict}** — {v.why}." for v in vs]
    lines.append(f"- **Best gait**: {ARM_LABEL.get(g.arm, g.arm)}, seed {g.seed}, {g.f:.2f} cm/s; walked again "
                 f"{g.speed:.2f} cm/s ({g.backend}) / {g.speed_other:.2f} cm/s ({g.other_backend}), "
                 f"{'fell' if g.fell else 'did not fall'} (world check best_walks_alone: {g.walks_alone}).")
    return "\n".join(lines)

