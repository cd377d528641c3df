"""Build notebooks/kawai.ipynb from the cells below (run it, then execute the notebook)."""

import pathlib

import nbformat

CELLS = []


def md(s):
    CELLS.append(nbformat.v4.new_markdown_cell(s.strip()))


def code(s):
    CELLS.append(nbformat.v4.new_code_cell(s.strip()))


md(r"""
# kawai reproduction: freeze and release for a humanoid's two-hand throw

**The paper** (Kawai et al., RoboCup 2012, `papers/kawai-throwing-freeze-release.txt`) optimised the
start timings `t = (t_s, t_w, t_k)` of the shoulder, waist and knee motions of a VisiON 4G's
overhead two-hand throw relative to the elbow (which opens the hands and releases the ball):
integers in [−5, +2] steps of 1/30 s, 512 combinations. The score is the distance from the toe to
the ball's first landing point, mean of 2 trials. The robot threw all 512 timings twice; the
optimizers then ran **offline on that table** (§4). The paper claims:

1. the 1-D synchronised objective (t_s = t_w = t_k = t_init) has local maxima at t_init = −1 and −5;
   the global optimum is (−1, −1, 1) = 59 cm (Fig. 7);
2. freeze and release (stage 1: all synchronised; then release one DoF per stage) needs **fewer
   trials at equal performance** than plain hill climbing / PSO (Fig. 6);
3. hill climbing (all 26 neighbours, already-evaluated points not counted) reaches the global optimum
   from every start; PSO with N = 8 falls short (its swarm finds t_init = −5, a trap), N = 20 matches
   hill climbing (§5).

**What we do.** A simulated kid-size humanoid (`models/vision4g_throw.xml`: the four throwing DoFs, a
tennis-ball-class ball held by a weld that the elbow's opening switches off; constants and their
sources in `models/README.md`), the timing gait `mg.papers.kawai.gait.throw_timing` and the fitness
`mg.papers.kawai.fitness.throw_distance`, trials with servo calibration noise. We record the **exhaustive
landscape** in one batch (`mg.landscape.exhaustive`), then run every bar of Fig. 6 on the recorded
table (`mg.landscape.table_problem`) as one compiled `mg.run_seeds` call each, and a live subset in
simulation. Raw results are stored in `kawai_runs.npz` beside this notebook.
""")

code(r"""
%matplotlib inline
import os, pathlib, time
import jax, jax.numpy as jnp, numpy as np
import matplotlib.pyplot as plt
from IPython.display import Markdown, display
import mjxgait as mg
from mjxgait import fitness, studies
from mjxgait.papers import kawai
from mjxgait.optim import freeze_and_release

plt.rcParams.update({"figure.dpi": 85, "savefig.dpi": 85})

PSO_RUNS = int(os.environ.get("MJXGAIT_PSO_RUNS", 10))            # FR-PSO runs per initial value (paper: 10)
RANDOM_STARTS = int(os.environ.get("MJXGAIT_RANDOM_STARTS", 80))  # plain PSO random starts (paper: 80)
ITERATIONS = int(os.environ.get("MJXGAIT_ITERATIONS", 40))        # loop length (every method stops itself)
TRIALS = int(os.environ.get("MJXGAIT_TRIALS", 2))                 # throws per evaluation (paper: 2)
LIVE_ITERATIONS = int(os.environ.get("MJXGAIT_LIVE_ITERATIONS", 25))  # live FR-HC / HC in simulation; 0: skip
SENSITIVITY = os.environ.get("MJXGAIT_SENSITIVITY", "1") != "0"   # servo / ball sensitivity curves
BACKEND = os.environ.get("MJXGAIT_BACKEND", "auto")               # auto: native MuJoCo on CPU, MJX on GPU
BARS = os.environ.get("MJXGAIT_BARS", "all")                      # Fig. 6 bars to run (comma-separated labels) or all
SYNC_STAGE = os.environ.get("MJXGAIT_SYNC_STAGE", "1") != "0"     # the stage-1-alone study
REPEAT = os.environ.get("MJXGAIT_REPEAT", "1") != "0"             # a second, independent landscape (trial noise)
RUNS = pathlib.Path(os.environ.get("MJXGAIT_RUNS", "kawai_runs.npz"))  # raw per-run results
KEY = jax.random.PRNGKey(2012)
DEVICE = f"{jax.device_count()} x {jax.devices()[0].device_kind} (jax backend {jax.default_backend()}), {os.cpu_count()} CPU cores"
CONFIG = kawai.KawaiConfig(trials=TRIALS, backend=BACKEND)
print(f"jax {jax.__version__} | device: {DEVICE}")
print(f"budget: PSO {PSO_RUNS} runs per start, {RANDOM_STARTS} random starts, {ITERATIONS} iterations, "
      f"{TRIALS} trials, live {LIVE_ITERATIONS} iterations; backend {kawai.simulator(CONFIG).resolve_backend(3)}")
""")

md(r"""
## Fig. 7 analogue — the exhaustive landscape

All 8³ = 512 timings, each thrown `TRIALS` times (servo offsets N(0, 1°) per trial), in **one** batched
rollout. A second, independent landscape (other trial noise) measures how repeatable a table entry is.
""")

code(r"""
problem = kawai.problem(CONFIG)
t0 = time.time()
land = mg.landscape.exhaustive(problem, key=jax.random.fold_in(KEY, 1))
t_land = time.time() - t0
land2 = mg.landscape.exhaustive(problem, key=jax.random.fold_in(KEY, 2)) if REPEAT else land
G = land.grid()                      # G[t_s + 5, t_w + 5, t_k + 5], cm
T = np.arange(-5, 3)
best_x, best_f = land.argmax()
sync = np.array([G[i, i, i] for i in range(8)])
paper_opt = land.value(kawai.PAPER_OPTIMUM)
noise_sd = np.std(land.fitness - land2.fitness) / np.sqrt(2)
r_repeat = np.corrcoef(land.fitness, land2.fitness)[0, 1]
second = np.sort(land.fitness)[-2]
print(f"512 timings x {TRIALS} trials in {t_land:.1f} s (one batch); invalid: {int(land.invalid.sum())}")
print(f"global optimum {tuple(int(v) for v in best_x)} = {best_f:.1f} cm (paper: (-1, -1, 1) = 59 cm; ours there: {paper_opt:.1f} cm); "
      f"runner-up {second:.1f} cm")
print(f"synchronised curve t_init -5..2: {np.round(sync, 1).tolist()} cm")
if REPEAT:
    print(f"repeatability: sd of one table entry {noise_sd:.1f} cm, correlation of two landscapes {r_repeat:.3f}")
    print(f"landscape 2 optimum: {tuple(int(v) for v in land2.argmax()[0])} = {land2.argmax()[1]:.1f} cm")
local_max = [int(T[i]) for i in range(8) if sync[i] > 0 and (i == 0 or sync[i] > sync[i - 1]) and (i == 7 or sync[i] >= sync[i + 1])]
print("local maxima of the synchronised curve at t_init =", local_max)

fig, ax = plt.subplots(1, 3, figsize=(13, 3.6))
ax[0].plot(T, sync, "o-", label="ours (mean of trials)")
ax[0].plot(T, [land2.grid()[i, i, i] for i in range(8)], "x--", color="0.5", label="ours, other trials")
ax[0].axvline(-1, color="tab:red", ls=":", label="paper's best t_init (-1)")
ax[0].set_xlabel("t_init (steps of 1/30 s)"); ax[0].set_ylabel("throw distance (cm)"); ax[0].set_title("(a) synchronised: t_s = t_w = t_k")
ax[0].legend(fontsize=7); ax[0].grid(alpha=0.3)
for a, (j, name) in zip(ax[1:], [(int(best_x[1]) + 5, f"t_w = {int(best_x[1])} (our optimum's)"), (4, "t_w = -1 (paper's Fig. 7b)")]):
    im = a.imshow(G[:, j, :].T, origin="lower", extent=[-5.5, 2.5, -5.5, 2.5], cmap="viridis", vmin=0, vmax=best_f)
    a.set_xlabel("t_s"); a.set_ylabel("t_k"); a.set_title(f"(b) {name}")
    a.plot(*kawai.PAPER_OPTIMUM[::2], "r+", ms=12, mew=2, label="paper's optimum")
    if j == int(best_x[1]) + 5:
        a.plot(best_x[0], best_x[2], "w*", ms=12, label="our optimum")
    a.legend(fontsize=7, loc="upper left")
fig.colorbar(im, ax=ax[1:], label="cm")
plt.show()
""")

md(r"""
## Fig. 6 analogue — trials and throwing performance, offline on the recorded table

Every bar of Fig. 6 over all 8 initial values (t_init on the diagonal): hill climbing once per start
(it is deterministic), freeze-and-release HC with each release order (stage 2 frees the shoulder, the
waist or the knee; stage 3 frees all), the modified PSO (N = 8, normal initialisation of variance 3
around the start, w = c_p = c_g = 0.5, v_max = range/4, stop after 3 iterations without a new gbest)
plain from `RANDOM_STARTS` random starts with N = 8 and N = 20, and freeze-and-release PSO `PSO_RUNS`
times per start. A *trial* is one evaluated timing: for hill climbing a distinct point (already
evaluated points are not counted, §4), for PSO every particle evaluation. Each bar is one compiled
`mg.run_seeds` call on `mg.landscape.table_problem(land)`.
""")

code(r"""
table = kawai.table(land)
t0 = time.time()
bars = [b for b in kawai.FIG6_BARS if BARS == "all" or b[0] in BARS.split(",")]
res = kawai.fig6(table, iterations=ITERATIONS, pso_runs=PSO_RUNS, random_starts=RANDOM_STARTS, key=jax.random.fold_in(KEY, 3), bars=bars)
t_fig6 = time.time() - t0
print(f"{sum(len(v['best_f']) for v in res.values())} offline runs in {t_fig6:.1f} s")
lo, hi = np.array(kawai.space().lower), np.array(kawai.space().upper)
rows = ["| method | runs | trials (mean ± sd) | distance cm (mean ± sd) | found global optimum | best on a bound | stopped itself |", "|---|---|---|---|---|---|---|"]
for k, v in res.items():
    on_bound = np.any((v["best_x"] == lo) | (v["best_x"] == hi), axis=1)
    rows.append(f"| {k} | {len(v['best_f'])} | {v['evaluations'].mean():.1f} ± {v['evaluations'].std():.1f} | "
                f"{v['best_f'].mean():.1f} ± {v['best_f'].std():.1f} | {np.mean(v['best_f'] >= best_f - 1e-4):.0%} | "
                f"{on_bound.mean():.0%} | {v['done'].mean():.0%} |")
display(Markdown("\n".join(rows)))

labels = list(res)
fig, ax = plt.subplots(1, 2, figsize=(13, 3.8))
xs = np.arange(len(labels))
ax[0].bar(xs, [res[k]["evaluations"].mean() for k in labels], yerr=[res[k]["evaluations"].std() for k in labels], color="tab:pink", capsize=3)
ax[0].set_ylabel("number of trials")
ax[1].bar(xs, [res[k]["best_f"].mean() for k in labels], yerr=[res[k]["best_f"].std() for k in labels], color="tab:blue", capsize=3)
ax[1].axhline(best_f, color="k", ls="--", lw=1, label=f"our global optimum ({best_f:.0f} cm)")
ax[1].axhline(kawai.PAPER_OPTIMUM_CM, color="tab:red", ls=":", lw=1, label="paper's optimum (59 cm)")
ax[1].set_ylabel("throw distance (cm)"); ax[1].legend(fontsize=7)
for a in ax:
    a.set_xticks(xs, labels, rotation=35, ha="right", fontsize=8); a.grid(alpha=0.3, axis="y")
fig.suptitle("Fig. 6 analogue (offline on the recorded table)"); fig.tight_layout(); plt.show()
""")

md(r"""
## The synchronised stage alone — where does each optimizer leave t_init?

The paper explains PSO's shortfall by its 1-D stage: the swarm finds t_init = −5 as gbest and all
particles move there, while hill climbing reaches −1 from any start above −3. We run the first stage
alone (`freeze_and_release(inner, [names], order=[])`: one stage, all three timings tied) from every
start and count where it ends.
""")

code(r"""
sync_stage = {}
for label, inner, runs in [] if not SYNC_STAGE else [("HC", mg.optim.HillClimb(dim=3), 1), ("PSO N=8", kawai.pso(swarm_size=8), PSO_RUNS),
                           ("PSO N=20", kawai.pso(swarm_size=20), PSO_RUNS)]:
    x0 = kawai.initial_values("fr_pso", runs)
    r = mg.run_seeds(table, freeze_and_release(inner, [kawai.NAMES], []), seeds=len(x0), key=jax.random.fold_in(KEY, 4),
                     iterations=ITERATIONS, x0=jnp.asarray(x0))
    sync_stage[label] = {"x0": x0[:, 0], "t_init": np.round(np.asarray(r.best_x))[:, 0], "evaluations": np.asarray(r.evaluations)}
best_sync = int(T[np.argmax(sync)])
rows = ["| stage-1 optimizer | runs | ends at our best t_init (" + str(best_sync) + ") | ends at -5 | ends elsewhere | trials |", "|---|---|---|---|---|---|"]
for k, v in sync_stage.items():
    t = v["t_init"]
    rows.append(f"| {k} | {len(t)} | {np.mean(t == best_sync):.0%} | {np.mean(t == -5):.0%} | {np.mean((t != best_sync) & (t != -5)):.0%} | {v['evaluations'].mean():.1f} |")
display(Markdown("\n".join(rows)))
for k, v in sync_stage.items():
    print(k, "start -> end t_init:", {int(a): sorted(set(int(b) for b in v['t_init'][v['x0'] == a])) for a in T})
""")

md(r"""
## Live in simulation: hill climbing with and without freeze and release

The same optimizers on the simulated throw itself (every evaluation a fresh pair of noisy trials), from
all 8 starts, for `LIVE_ITERATIONS` iterations (one compiled `mg.run_seeds` call each). With trial noise a
re-visited point keeps its first score (HillClimb's memory), as on the real robot's table.
""")

code(r"""
live = {}
if LIVE_ITERATIONS > 0:
    x0 = kawai.initial_values("hc", 1)
    for label, opt in [("HC", kawai.optimizer("hc")), ("FR-HC knee", kawai.optimizer("fr_hc", "knee"))]:
        t0 = time.time()
        r = mg.run_seeds(problem, opt, seeds=len(x0), key=jax.random.fold_in(KEY, 5), iterations=LIVE_ITERATIONS, x0=jnp.asarray(x0))
        live[label] = {"evaluations": np.asarray(r.evaluations), "best_f": np.asarray(r.best_f), "best_x": np.asarray(r.best_x),
                       "done": np.asarray(r.history.done[:, -1]), "wall_s": time.time() - t0}
        # the live best re-scored on the table (the recorded landscape): did it find a good timing?
        live[label]["table_f"] = np.array([land.value(b) for b in live[label]["best_x"]])
    for k, v in live.items():
        print(f"{k:12s} live: trials {v['evaluations'].mean():.1f} ± {v['evaluations'].std():.1f}, best {v['best_f'].mean():.1f} ± {v['best_f'].std():.1f} cm "
              f"(table value of that timing {v['table_f'].mean():.1f} cm), stopped itself {v['done'].mean():.0%}, {v['wall_s']:.0f} s")
else:
    print("MJXGAIT_LIVE_ITERATIONS=0: live runs skipped")
""")

md(r"""
## Sensitivity to the estimated constants

The servo's no-load speed and stall torque and the ball's mass are estimates (`models/README.md`). We
re-throw the synchronised curve (8 timings × `TRIALS` trials) with each changed, as model-field
variants of the same batched rollout (`dof_damping` = τ/ω, `actuator_forcerange`, `body_mass`).
""")

code(r"""
sens = {}
if SENSITIVITY:
    sim_ = kawai.simulator(CONFIG)
    m = sim_.robot.model
    robot_dofs = np.arange(m.nv) >= 6
    robot_dofs[m.jnt_dofadr[m.joint("ball").id]:m.jnt_dofadr[m.joint("ball").id] + 6] = False
    tau0, w0 = float(m.actuator_forcerange[0, 1]), float(m.actuator_forcerange[0, 1] / m.dof_damping[6])
    xs = np.stack([T, T, T], 1).astype(np.float32)
    cases = {"as built": {}}
    for w in (7.0, 9.5, 15.0):
        cases[f"no-load speed {w} rad/s"] = {"dof_damping": np.where(robot_dofs, tau0 / w, 0.0)}
    for tau in (2.0, 3.0):
        cases[f"stall torque {tau} N m"] = {"dof_damping": np.where(robot_dofs, tau / w0, 0.0),
                                             "actuator_forcerange": np.tile([-tau, tau], (m.nu, 1))}
    for scale in (0.7, 1.3):
        bm = np.array(m.body_mass); bm[m.body("ball").id] *= scale
        cases[f"ball mass x{scale}"] = {"body_mass": bm}
    # every case sets the same three fields, so all cases go through ONE batched rollout (one compilation)
    base = {"dof_damping": np.array(m.dof_damping), "actuator_forcerange": np.array(m.actuator_forcerange), "body_mass": np.array(m.body_mass)}
    per = len(xs) * TRIALS
    fields = {k: np.concatenate([np.broadcast_to(c.get(k, a), (per,) + a.shape) for c in cases.values()]) for k, a in base.items()}
    v = {k: jnp.asarray(a, jnp.float32) for k, a in fields.items()}
    v["ctrl_offset"] = np.deg2rad(CONFIG.noise_deg) * jax.random.normal(jax.random.fold_in(KEY, 6), (per * len(cases), m.nu))
    s = sim_.rollout(jnp.tile(jnp.repeat(jnp.asarray(xs), TRIALS, axis=0), (len(cases), 1)), variants=v)
    d = np.asarray(mg.papers.kawai.fitness.throw_distance(s)).reshape(len(cases), len(xs), TRIALS).mean(-1)
    unstable = int(np.asarray(s.unstable).sum())
    sens = dict(zip(cases, d))
    print(f"{len(cases)} cases x {len(xs)} timings x {TRIALS} trials in one rollout; unstable simulations: {unstable}")
    rows = ["| case | synchronised curve t_init = -5 ... 2 (cm) | best t_init | best (cm) |", "|---|---|---|---|"]
    for k, c in sens.items():
        rows.append(f"| {k} | {' / '.join(f'{v:.0f}' for v in c)} | {int(T[np.argmax(c)])} | {c.max():.1f} |")
    display(Markdown("\n".join(rows)))
""")

md("## Raw results and verdicts")

code(r"""
out = {"landscape": land.fitness, "landscape2": land2.fitness, "points": land.points, "trials": TRIALS,
       "iterations": ITERATIONS, "pso_runs": PSO_RUNS, "random_starts": RANDOM_STARTS, "device": DEVICE,
       "landscape_wall_s": t_land, "fig6_wall_s": t_fig6}
for k, v in res.items():
    for f, a in v.items():
        out[f"fig6/{k}/{f}"] = a
for k, v in sync_stage.items():
    for f, a in v.items():
        out[f"sync_stage/{k}/{f}"] = a
for k, v in live.items():
    for f, a in v.items():
        out[f"live/{k}/{f}"] = np.asarray(a)
for k, v in sens.items():
    out[f"sensitivity/{k}"] = v
tmp = RUNS.with_name(RUNS.name + ".tmp.npz")
np.savez_compressed(tmp, **out)
os.replace(tmp, RUNS)
print(f"raw results: {RUNS} ({RUNS.stat().st_size / 1e3:.0f} kB)")

def mean(a): return float(np.mean(a))
def bar(k): return res.get(k)
lines = [f"### Summary (device: {DEVICE}; backend {kawai.simulator(CONFIG).resolve_backend(3)}; budget: {TRIALS} trials, "
         f"PSO {PSO_RUNS} runs per start, {RANDOM_STARTS} random starts, {ITERATIONS} iterations)", ""]
v1 = "holds" if tuple(int(v) for v in best_x) == kawai.PAPER_OPTIMUM else "not reproduced"
lines.append(f"* **Landscape (claim 1): {v1}.** Our global optimum is {tuple(int(v) for v in best_x)} = {best_f:.1f} cm (paper: (-1, -1, 1) = 59 cm; "
             f"ours there {paper_opt:.1f} cm; runner-up {second:.1f} cm). The synchronised curve peaks at t_init = {best_sync} ({sync.max():.1f} cm), "
             f"local maxima at {local_max} (paper: -1 and -5). Good timings throw tens of centimetres and the optimum is clear, but it sits at "
             f"earlier shoulder and waist starts than the paper's: our ball leaves the hands at the elbow command itself (the weld is switched off), "
             f"so shoulder and waist must already be moving, and a knee start after the release cannot matter (t_k >= 1 is flat); "
             f"the real hands take time to open. " + (f"One table entry repeats to +-{noise_sd:.1f} cm (two independent landscapes, r = {r_repeat:.3f})." if REPEAT else ""))
hc = bar("HC"); fr_hc = {k: bar(f"FR-HC {k}") for k in ("shoulder", "waist", "knee") if bar(f"FR-HC {k}")}
if hc and fr_hc:
    fewer = [k for k, v in fr_hc.items() if mean(v["evaluations"]) < mean(hc["evaluations"])]
    equal = [k for k, v in fr_hc.items() if mean(v["best_f"]) >= mean(hc["best_f"]) - 2.0]
    both = [k for k in fewer if k in equal]
    v2 = "holds" if len(both) == len(fr_hc) else ("partly" if both or fewer else "not reproduced")
    lines.append(f"* **Freeze and release needs fewer trials at equal performance (claim 2), hill climbing: {v2}.** Plain HC "
                 f"{mean(hc['evaluations']):.1f} trials, {mean(hc['best_f']):.1f} cm; FR-HC " + "; ".join(
                 f"{k} first {mean(v['evaluations']):.1f} trials, {mean(v['best_f']):.1f} cm" for k, v in fr_hc.items())
                 + f" (statistic: means over the 8 starts; fewer trials and within 2 cm or better: {both or 'none'}).")
    hc_all = mean(hc["best_f"] >= best_f - 1e-4)
    v3 = "holds" if hc_all == 1.0 else ("partly" if hc_all > 0.5 else "not reproduced")
    lines.append(f"* **Hill climbing reaches the global optimum from every start (claim 3a): {v3}** ({hc_all:.0%} of the plain-HC starts; "
                 f"from late timings the ball drops behind on a flat zero plateau and HC stops at once: no neighbour is strictly better).")
p8, p20 = bar("PSO N=8"), bar("PSO N=20")
fr_pso = {k: bar(f"FR-PSO {k}") for k in ("shoulder", "waist", "knee") if bar(f"FR-PSO {k}")}
if p8 and fr_pso:
    fewer = [k for k, v in fr_pso.items() if mean(v["evaluations"]) < mean(p8["evaluations"])]
    better = [k for k, v in fr_pso.items() if mean(v["best_f"]) >= mean(p8["best_f"]) - 2.0]
    v2p = "holds" if fewer and set(fewer) <= set(better) and len(fewer) == len(fr_pso) else ("partly" if fewer or better else "not reproduced")
    fr_d = " / ".join(f"{mean(v['best_f']):.1f}" for v in fr_pso.values())
    cmp20 = "" if not p20 else (f" Against plain PSO N = 20 at about the same trials ({mean(p20['evaluations']):.1f}), FR-PSO throws "
                                f"{fr_d} cm vs {mean(p20['best_f']):.1f} cm.")
    lines.append(f"* **Claim 2 for PSO: {v2p}.** Plain PSO N = 8 {mean(p8['evaluations']):.1f} trials, {mean(p8['best_f']):.1f} cm; FR-PSO (N = 8, "
                 f"three stages of up to 3 idle iterations each) " + "; ".join(f"{k} first {mean(v['evaluations']):.1f} trials, {mean(v['best_f']):.1f} cm"
                 for k, v in fr_pso.items()) + f": better throws, but more trials, not fewer." + cmp20)
if p8 and p20:
    trap = "" if not sync_stage else (f" Stage 1 alone ends at t_init = -5 in {mean(sync_stage['PSO N=8']['t_init'] == -5):.0%} of the N = 8 runs "
                                      f"({mean(sync_stage['PSO N=8']['t_init'] == best_sync):.0%} at our best {best_sync}; HC {mean(sync_stage['HC']['t_init'] == best_sync):.0%}).")
    has_trap = -5 in local_max
    v4 = ("holds" if has_trap and sync_stage and mean(sync_stage["PSO N=8"]["t_init"] == -5) > 0.2 else
          ("partly" if mean(p8["best_f"]) < mean(p20["best_f"]) - 2.0 else "not reproduced"))
    lines.append(f"* **PSO N = 8 falls short, N = 20 matches HC; the t_init = -5 trap (claim 3b): {v4}.** Plain PSO N = 8 {mean(p8['best_f']):.1f} cm vs "
                 f"N = 20 {mean(p20['best_f']):.1f} cm" + (f" (HC {mean(hc['best_f']):.1f} cm)" if hc else "") + "." + trap +
                 (" Our synchronised curve has no local maximum at -5, so the paper's trap cannot arise here: N = 8 falls short by a small swarm's "
                  "premature convergence (3 idle iterations), not by a trap." if not has_trap else ""))
display(Markdown("\n".join(lines)))
""")

nb = nbformat.v4.new_notebook()
nb.cells = CELLS
nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3", "language": "python"}
out = pathlib.Path(__file__).resolve().parent.parent / "notebooks" / "kawai.ipynb"
nbformat.write(nb, out)
print(out)
