"""Build notebooks/kawai.ipynb from the cells below (run it, then execute the notebook; the code it
calls is in mjxgait/papers/kawai/: study.py, landscapes.py, analysis.py)."""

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
   trials at equal performance** than plain hill climbing / PSO, and the proposed PSO has less
   variance (Fig. 6, §5.1);
3. all hill-climbing results reach the global optimum; PSO needs much fewer trials than the proposed
   hill climbing; PSO with N = 8 falls short (its swarm finds t_init = −5, a trap), N = 20 matches
   hill climbing (§5);
4. releasing the knee first (t_s and t_w, equal at the optimum, stay tied) gives the fewest trials (§5.2).

**What we do.** A simulated kid-size humanoid (`models/vision4g_throw.xml`: the four throwing DoFs, a
tennis-ball-class ball held by a weld; constants and their sources in `models/README.md`), the timing
gait `mg.papers.kawai.gait.throw_timing` and the fitness `mg.papers.kawai.fitness.throw_distance`, trials
with servo calibration noise. The **release is a hand opening**: the grip lets the ball go once the
hands have opened `KawaiConfig.release_open_deg` = 10° beyond the grip (the paper gives no release
instant; a sensitivity table below covers 0–45°). The landing distance is **signed** (a ball behind the
toe scores negative; the paper states no rule for it). We record **several independent landscapes**
(each 512 timings × 2 trials in one batch, `mg.landscape.exhaustive`), run every bar of Fig. 6 on every
recorded table (`mg.landscape.run_on_tables`: one compilation per bar for all tables), count trials
both as *distinct timings* (§4's rule) and *all evaluations*, and run a live subset in simulation. The
"existing" PSO starts uniformly at random (§2.2); the proposed one around the start (normal, variance 3).
Raw results are stored in the study folder `kawai/` beside this notebook (one folder per step).

**Budget and study folder.** The study is on the study layer: `mjxgait.papers.kawai.study` declares its
budgets, steps and claims, `.landscapes` runs the steps and reads the folder back, `.analysis` makes every
table, verdict and figure; this notebook calls them. `MJXGAIT_BUDGET` picks a preset of `study.BUDGETS`
(`paper`, the default: the budget this notebook ran at; `smoke`: a tiny one for the tests);
`MJXGAIT_RUNS` moves the study folder; `MJXGAIT_RUN=0` recomputes every number, table and figure from the
stored folder without simulating, `1` runs the steps the folder lacks, unset: run only when the folder is
missing. From the command line: `mjxgait study kawai --budget paper --out notebooks/kawai --resume`
(resumable step by step; `mjxgait study --list` gives each budget's cost).
""")


code(r"""
%matplotlib inline
import os, pathlib
import jax
import matplotlib.pyplot as plt
from IPython.display import Markdown, display
from mjxgait.papers.kawai import analysis, landscapes, study
from mjxgait.study.runs_file import device

plt.rcParams.update({"figure.dpi": 85, "savefig.dpi": 85})

BUDGET_NAME = os.environ.get("MJXGAIT_BUDGET", "paper")                  # a preset of study.BUDGETS
BUDGET = study.budget(BUDGET_NAME)
RUNS = pathlib.Path(os.environ.get("MJXGAIT_RUNS", "kawai"))             # the study folder: one folder per step
RUN = study.should_run(RUNS, os.environ.get("MJXGAIT_RUN"))              # simulate, or recompute from RUNS
BACKEND = landscapes.simulator(landscapes.KawaiConfig(backend=BUDGET.backend)).resolve_backend(3)  # auto: native on CPU, MJX on GPU
print(f"jax {jax.__version__} | device: {device()}")
print(analysis.budget_line(BUDGET, BACKEND))
""")

code(r"""
if RUN:
    study.STUDY.run(BUDGET_NAME, RUNS, progress=False)  # the steps the folder lacks (finished ones are kept)
runs = landscapes.load_runs(RUNS)   # every number below comes from the study folder
size = sum(f.stat().st_size for f in RUNS.rglob("arrays.npz"))
print(f"raw results: {RUNS}/ ({size / 1e3:.0f} kB), recorded on {runs['device']} (backend {runs['backend']})"
      + ("" if RUN else "; recomputed from the stored runs, nothing simulated"))
""")

md(r"""
## Fig. 7 analogue — the exhaustive landscapes

All 8³ = 512 timings, each thrown `BUDGET.trials` times (servo offsets N(0, 1°) per trial), in **one**
batched rollout per landscape; `BUDGET.landscapes` independent landscapes (each its own trial noise).
The figure shows landscape 1 (and landscape 2's synchronised curve).
""")

code(r"""
stats = analysis.all_stats(runs)
st = stats[0]
print(analysis.landscape_text(st, int(runs["trials"]), float(runs["landscape_wall_s"]), runs.get("landscape_invalid")))
display(Markdown(analysis.landscapes_table(stats)))
lands = analysis.landscapes(runs)
analysis.landscape_figure(analysis.grid(lands[0]), analysis.grid(lands[min(1, len(lands) - 1)]), st)
plt.show()
""")

md(r"""
## The release model — how much the hand opening moves the landscape

The grip is a weld that lets the ball go once the hands have opened past a threshold; the
controller is open loop, so the threshold becomes its delay after the elbow command (the model's
elbow-servo step response, `gait.opening_delay`; in every throw it matches the simulated opening to
one 4 ms control period). One landscape per threshold (0°: the ball leaves at the elbow command itself).
""")

code(r"""
rows = analysis.release_rows(runs)
print(analysis.release_table(rows, float(runs["release_open_deg"])) if rows else "release sweep skipped (Budget.release_sweep is empty)")
print(analysis.falls_text(runs))
""")

md(r"""
## Fig. 6 analogue — trials and throwing performance, offline on every recorded table

Every bar of Fig. 6 over all 8 initial values (t_init on the diagonal) on every landscape: hill
climbing once per start (it is deterministic), freeze-and-release HC with each release order (stage 2
frees the shoulder, the waist or the knee; stage 3 frees all), the **existing PSO** (uniform random
initial swarm, §2.2; N = 8 and N = 20, from `BUDGET.random_starts` random starts; w = c_p = c_g = 0.5,
v_max = range/4, stop after 3 iterations without a new gbest) and the **proposed FR-PSO** (normal
initial swarm of variance 3 around the start) `BUDGET.pso_runs` times per start. Trials are counted
twice, the same way for HC and PSO: *distinct timings* (a timing evaluated before is not counted again,
§4) and *all evaluations* (every neighbour / particle evaluated); the two runs of a bar follow one path
(`same_path`).
""")

code(r"""
bars = analysis.group(runs, "bars")
best = [s.best_f for s in stats]
print(f"{sum(v['best_f'].size for v in bars.values())} offline runs x 2 counts in {float(runs['fig6_wall_s']):.1f} s; "
      f"same path with and without memory: {all(bool(v['same_path'].all()) for v in bars.values())}")
display(Markdown(analysis.bars_table(bars, best)))
analysis.fig6_figure(bars, best)
plt.show()
""")

md(r"""
## The synchronised stage alone — where does each optimizer leave t_init?

The paper explains PSO's shortfall by its 1-D stage: the swarm finds t_init = −5 as gbest and all
particles move there, while hill climbing reaches −1 from any start above −3. We run the first stage
alone (`freeze_and_release(inner, [names], order=[])`) from every start on every landscape.
""")

code(r"""
sync_stage = analysis.group(runs, "sync_stage")
if sync_stage:
    display(Markdown(analysis.sync_stage_table(sync_stage, [s.best_sync for s in stats])))
else:
    print("stage-1 study skipped (Budget.sync_stage is off)")
""")

md(r"""
## Live in simulation: hill climbing with and without freeze and release

The same optimizers on the simulated throw itself (every evaluation a fresh pair of noisy trials), from
all 8 starts, for `BUDGET.live_iterations` iterations (one compiled `mg.run_seeds` call each,
`landscapes.run_live`). With trial noise a re-visited point keeps its first score (HillClimb's memory), as
on the real robot's table; live trials are distinct timings.
""")

code(r"""
live = analysis.group(runs, "live")
print(analysis.live_text(live) if live else "live runs skipped (Budget.live_iterations = 0)")
""")

md(r"""
## Sensitivity to the estimated constants

The servo's no-load speed and stall torque and the ball's mass are estimates (`models/README.md`). We
re-throw the synchronised curve (8 timings × `BUDGET.trials` trials) with each changed, as model-field
variants of the same batched rollout (`landscapes.run_sensitivity`).
""")

code(r"""
sens = analysis.group(runs, "sensitivity", fields=False)
if sens:
    print(analysis.sensitivity_text(sens, int(runs["trials"]), runs.get("sensitivity_unstable")))
    display(Markdown(analysis.sensitivity_table(sens)))
else:
    print("sensitivity study skipped (Budget.sensitivity is off)")
""")

md(r"""
## Identification: a throw world grounded in the paper (issue 38)

The model's release, motor dead times, ramps, end angles and the hands' friction on the ball are not
in the paper. `scripts/identify_kawai.py` searches them within plausible bounds against three fitted
targets only — the argmax within one step of (−1, −1, 1), f(−1, −1, 1) = 59 ± 5 cm, at most 10 % of
throws falling after the ball has landed — and holds the synchronised curve's maxima (−1, −5) and
Fig. 6's orderings out as checks. Its result, `mjxgait/papers/kawai/identified.json`, also gives every
Fig. 6 claim on the identified world and on six worlds spanning its uncertainty (release ± 10 ms,
ramps ± 1 step, dead times ± 0.5 step), each a landscape of 512 timings × 2 trials with its falls per
throw. The verdicts on the stored as-built landscapes above follow: they need the world check
`targets`, which the as-built world misses.
""")

code(r"""
import json
from mjxgait.papers.kawai import identify
ident = json.loads((pathlib.Path(identify.__file__).parent / "identified.json").read_text())
display(Markdown(identify.result_markdown(ident)))
""")

md("## Verdicts")

code(r"""
display(Markdown(analysis.summary(runs)))
""")

nb = nbformat.v4.new_notebook()
nb.cells = CELLS
nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3", "language": "python"}
out = pathlib.Path(__file__).resolve().parent.parent / "notebooks" / "kawai.ipynb"
nbformat.write(nb, out)
print(out)
