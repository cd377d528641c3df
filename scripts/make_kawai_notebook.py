"""Build notebooks/kawai.ipynb from the cells below (run it, then execute the notebook; the code it
calls is in mjxgait/papers/kawai/study.py)."""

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

**Budget and runs file.** The code lives in `mjxgait.papers.kawai.study`; this notebook calls it.
`MJXGAIT_BUDGET` picks a preset of `study.BUDGETS` (`paper`, the default: the budget this notebook
ran at; `smoke`: a tiny one for the tests); `MJXGAIT_RUNS` moves the runs file; `MJXGAIT_RUN=0`
recomputes every number, table and figure from the stored runs file without simulating, `1` runs
and rewrites it, unset: run only when the runs file is missing.
""")


code(r"""
%matplotlib inline
import os, pathlib
import jax
import matplotlib.pyplot as plt
from IPython.display import Markdown, display
from mjxgait.papers.kawai import study

plt.rcParams.update({"figure.dpi": 85, "savefig.dpi": 85})

BUDGET = study.budget(os.environ.get("MJXGAIT_BUDGET", "paper"))         # a preset of study.BUDGETS
RUNS = pathlib.Path(os.environ.get("MJXGAIT_RUNS", "kawai_runs.npz"))    # raw per-run results
RUN = study.should_run(RUNS, os.environ.get("MJXGAIT_RUN"))              # simulate, or recompute from RUNS
BACKEND = study.simulator(study.study_config(BUDGET)).resolve_backend(3)  # auto: native MuJoCo on CPU, MJX on GPU
print(f"jax {jax.__version__} | device: {study.device()}")
print(study.budget_line(BUDGET, BACKEND))
""")

code(r"""
if RUN:
    study.write_runs(RUNS, study.run(BUDGET))
runs = study.read_runs(RUNS)   # every number below comes from the runs file
print(f"raw results: {RUNS} ({RUNS.stat().st_size / 1e3:.0f} kB)" + ("" if RUN else "; recomputed from the stored runs, nothing simulated"))
""")

md(r"""
## Fig. 7 analogue — the exhaustive landscape

All 8³ = 512 timings, each thrown `BUDGET.trials` times (servo offsets N(0, 1°) per trial), in **one**
batched rollout. A second, independent landscape (other trial noise) measures how repeatable a table
entry is.
""")

code(r"""
st = study.landscape_stats(runs["points"], runs["landscape"], runs["landscape2"])
print(study.landscape_text(st, int(runs["trials"]), float(runs["landscape_wall_s"]), runs.get("landscape_invalid")))
study.landscape_figure(study.grid(runs["landscape"]), study.grid(runs["landscape2"]), st)
plt.show()
""")

md(r"""
## Fig. 6 analogue — trials and throwing performance, offline on the recorded table

Every bar of Fig. 6 over all 8 initial values (t_init on the diagonal): hill climbing once per start
(it is deterministic), freeze-and-release HC with each release order (stage 2 frees the shoulder, the
waist or the knee; stage 3 frees all), the modified PSO (N = 8, normal initialisation of variance 3
around the start, w = c_p = c_g = 0.5, v_max = range/4, stop after 3 iterations without a new gbest)
plain from `BUDGET.random_starts` random starts with N = 8 and N = 20, and freeze-and-release PSO
`BUDGET.pso_runs` times per start. A *trial* is one evaluated timing: for hill climbing a distinct
point (already evaluated points are not counted, §4), for PSO every particle evaluation. Each bar is
one compiled `mg.run_seeds` call on `mg.landscape.table_problem(land)` (`study.fig6`).
""")

code(r"""
res = study.group(runs, "fig6")
print(f"{sum(len(v['best_f']) for v in res.values())} offline runs in {float(runs['fig6_wall_s']):.1f} s")
display(Markdown(study.fig6_table(res, st.best_f, study.space().lower, study.space().upper)))
study.fig6_figure(res, st.best_f)
plt.show()
""")

md(r"""
## The synchronised stage alone — where does each optimizer leave t_init?

The paper explains PSO's shortfall by its 1-D stage: the swarm finds t_init = −5 as gbest and all
particles move there, while hill climbing reaches −1 from any start above −3. We run the first stage
alone (`freeze_and_release(inner, [names], order=[])`: one stage, all three timings tied) from every
start and count where it ends (`study.run_sync_stage`).
""")

code(r"""
sync_stage = study.group(runs, "sync_stage")
if sync_stage:
    display(Markdown(study.sync_stage_table(sync_stage, st.best_sync)))
    print(study.sync_stage_ends(sync_stage))
else:
    print("stage-1 study skipped (Budget.sync_stage is off)")
""")

md(r"""
## Live in simulation: hill climbing with and without freeze and release

The same optimizers on the simulated throw itself (every evaluation a fresh pair of noisy trials), from
all 8 starts, for `BUDGET.live_iterations` iterations (one compiled `mg.run_seeds` call each,
`study.run_live`). With trial noise a re-visited point keeps its first score (HillClimb's memory), as
on the real robot's table.
""")

code(r"""
live = study.group(runs, "live")
print(study.live_text(live) if live else "live runs skipped (Budget.live_iterations = 0)")
""")

md(r"""
## Sensitivity to the estimated constants

The servo's no-load speed and stall torque and the ball's mass are estimates (`models/README.md`). We
re-throw the synchronised curve (8 timings × `BUDGET.trials` trials) with each changed, as model-field
variants of the same batched rollout (`dof_damping` = τ/ω, `actuator_forcerange`, `body_mass`;
`study.run_sensitivity`).
""")

code(r"""
sens = study.group(runs, "sensitivity", fields=False)
if sens:
    print(study.sensitivity_text(sens, int(runs["trials"]), runs.get("sensitivity_unstable")))
    display(Markdown(study.sensitivity_table(sens)))
else:
    print("sensitivity study skipped (Budget.sensitivity is off)")
""")

md("## Verdicts")

code(r"""
display(Markdown(study.summary(st, res, sync_stage, device_=str(runs["device"]), backend=str(runs.get("backend", BACKEND)),
                               trials=int(runs["trials"]), pso_runs=int(runs["pso_runs"]),
                               random_starts=int(runs["random_starts"]), iterations=int(runs["iterations"]))))
""")

nb = nbformat.v4.new_notebook()
nb.cells = CELLS
nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3", "language": "python"}
out = pathlib.Path(__file__).resolve().parent.parent / "notebooks" / "kawai.ipynb"
nbformat.write(nb, out)
print(out)
