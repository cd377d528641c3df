"""The lima study's ``after`` stage: x0 and every arm's bests walked again once the arms are complete.

The gaits ``[x0, ssa bests, sa bests]`` are re-walked in one batch on the native backend (falls,
support vs torso distance; against the run's own scores, the transfer between backends), with
``noise_trials`` noisy copies each (:data:`NOISE_DEG`), each alone on the backend the run did not
use, at half the timestep (a run in the converged world), and on the rigid-joint control model; then
the best gait of the best seed is reported. Everything goes into ``OUT/rewalks.npz``
(:data:`.records.REWALKS`), written last: a study cut short here does it again whole. Then the noise
curve (:func:`noise_curve`): x0 and every best walked under each servo-offset SD of
:data:`NOISE_LEVELS_DEG` (ours: the paper names no level), into ``OUT/noise_curve.npz``
(:data:`.records.CURVE`), done once.
"""

from __future__ import annotations

import dataclasses
import pathlib

import jax
import jax.numpy as jnp
import numpy as np

from mjxgait.experiment import build, gait_report
from mjxgait.papers.lima import fitness, records
from mjxgait.papers.lima.config import RIGID_TWIN
from mjxgait.papers.lima.experiment import ENTRY
from mjxgait.study.runs_file import other_backend, write_runs

#: the key of the noisy re-walks
NOISE_KEY_SEED = 7
#: the noisy system (§5: the results "validate the optimizations method even in a noisily system"):
#: the noise the paper's model names is the servo's and its gearbox's (§2.1-2.2: the AX-12 model,
#: "the backlash of the gearbox"); modelled as a random offset of every servo's target, drawn per
#: walk, of this standard deviation (degrees; the AX-12 resolves 0.29 degree per step)
NOISE_DEG = 0.5
#: the noise curve's servo-offset SDs, degrees (ours; :data:`NOISE_DEG` among them)
NOISE_LEVELS_DEG = (0.1, 0.25, 0.5, 1.0)


def noise_offsets(level_deg: float, trials: int, n: int, nu: int) -> np.ndarray:
    """(trials, n, nu) servo-target offsets, radians: one set of unit draws (key :data:`NOISE_KEY_SEED`) scaled
    to ``level_deg`` (at :data:`NOISE_DEG` the re-walks' own offsets)."""
    unit = np.asarray(jax.random.normal(jax.random.PRNGKey(NOISE_KEY_SEED), (trials, n, nu)))
    return np.deg2rad(level_deg) * unit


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


def _report(sim, p_full) -> dict:
    """:func:`mjxgait.experiment.gait_report` of one gait plus its fitness and its feet's and torso's distance."""
    out = gait_report(sim, p_full)
    w = _walks(sim, np.asarray(p_full)[None])
    out.update(walk_distance_m=float(w["f"][0]), support_m=float(w["support"][0]), torso_m=float(w["torso"][0]))
    return out


def _experiment_and_gaits(runs: dict, world: str):
    """The run's experiment in ``world`` and its gaits ``[x0, every arm's bests]`` expanded to (n, 100)."""
    ov = dict(chains=int(runs["chains"]), iterations=int(runs["iterations"]), steps=int(runs["steps"]),
              duration=float(runs["duration"]), world=world, robot=str(runs["robot"]), interval=float(runs["interval"]))
    exp = build(ENTRY, **ov, backend=str(runs["backend"]))
    gaits = np.concatenate([np.asarray(runs["x0"])[None]] + [runs[f"{a}_best_x"] for a in runs["arms"]])
    return exp, np.asarray(exp.problem.space.expand(jnp.asarray(gaits)))


def noise_curve(runs: dict, noise_trials: int, world: str = "shipped", levels=NOISE_LEVELS_DEG) -> dict:
    """x0 and every best of ``runs`` walked natively ``noise_trials`` times at each servo-offset SD of ``levels``
    (degrees, :func:`noise_offsets`), in one batch: ``curve_deg`` (L,), ``curve_f`` / ``curve_fallen``
    (L, noise_trials, 1 + arms x seeds)."""
    exp, full = _experiment_and_gaits(runs, world)
    n, k, nu, m = len(full), int(noise_trials), exp.simulator.robot.nu, len(levels)
    native = dataclasses.replace(exp.simulator, backend="native")
    off = np.concatenate([noise_offsets(d, k, n, nu) for d in levels]).reshape(-1, nu)
    w = _walks(native, np.concatenate([full] * (k * m)), off)
    return dict(curve_deg=np.asarray(levels, np.float64), curve_f=w["f"].reshape(m, k, n),
                curve_fallen=w["fallen"].reshape(m, k, n))


def rewalk(runs: dict, noise_trials: int, world: str = "shipped") -> dict:
    """The re-walks of the arms of ``runs`` (:func:`.records.load_runs` without them): ``noise_trials``,
    ``resim_<field>`` (1 + arms x seeds,) for field in f, fallen, fall_time, support, torso (native),
    ``noisy_f``/``noisy_fallen`` (noise_trials, 1 + arms x seeds), :func:`transfer_walks`' fields,
    ``fine_f``/``fine_fallen`` (1 + arms x seeds,; natively at half the timestep, only for a run in the
    ``"converged"`` world: issue 39's check that the bests, not only x0, keep their scores within 2 %),
    ``rigid_f``/``rigid_fallen`` (1 + arms x seeds,; only for a robot with a rigid twin,
    :data:`~mjxgait.papers.lima.config.RIGID_TWIN`) and ``report`` (the repr of ``{"x0": ..., "best": ...}``,
    native)."""
    exp, full = _experiment_and_gaits(runs, world)
    n, k, nu = len(full), int(noise_trials), exp.simulator.robot.nu
    native = dataclasses.replace(exp.simulator, backend="native")
    off = noise_offsets(NOISE_DEG, k, n, nu)
    both = _walks(native, np.concatenate([full] * (k + 1)),
                  np.concatenate([np.zeros((1, n, nu)), off]).reshape(-1, nu))  # one batch: noiseless, then noisy
    out = {"noise_trials": np.int64(k)}
    out.update({f"resim_{f}": v[:n] for f, v in both.items()})
    out["noisy_f"] = both["f"][n:].reshape(k, n)
    out["noisy_fallen"] = both["fallen"][n:].reshape(k, n)
    out.update(transfer_walks(exp.simulator, full, str(runs["backend"])))
    if world == "converged":  # the convergence check on the optimised gaits: each walked again at half the timestep
        fine_exp, _ = _experiment_and_gaits(runs, "fine")
        fw = _walks(dataclasses.replace(fine_exp.simulator, backend="native"), full)
        out.update(fine_f=fw["f"], fine_fallen=fw["fallen"])
    twin = RIGID_TWIN.get(str(runs["robot"]))
    if twin is not None:  # the rigid-joint control exists for the robot it was built beside
        rigid = build(ENTRY, robot=twin, backend="native", duration=float(runs["duration"]),
                      interval=float(runs["interval"]), world=world).simulator
        rw = _walks(rigid, full)
        out.update(rigid_f=rw["f"], rigid_fallen=rw["fallen"])
    i = int(np.argmax(runs["ssa_best_f"]))  # the best gait of the best seed: does it fall? (native)
    out["report"] = np.array(repr({"x0": _report(native, full[0]), "best": _report(native, full[1 + i])}))
    return out


def run(budget, out, log=print) -> pathlib.Path:
    """The ``after`` stage of the study folder ``out`` at ``budget`` (the study's ``Budget``): its
    :func:`rewalk` into ``out/rewalks.npz``, then its :func:`noise_curve` into ``out/noise_curve.npz``; each
    skipped when its file is there."""
    out = pathlib.Path(out)
    path, curve = out / records.REWALKS, out / records.CURVE
    if path.exists():
        log(f"rewalks: complete ({path})")
    else:
        log(f"rewalks: x0 and every best walked again ({budget.noise_trials} noisy re-walks each) -> {path}")
        write_runs(path, rewalk(records.load_runs(out, rewalks=None), budget.noise_trials, budget.world))
    if curve.exists():
        log(f"noise curve: complete ({curve})")
    else:
        log(f"noise curve: {budget.noise_trials} walks at each of {NOISE_LEVELS_DEG} deg -> {curve}")
        write_runs(curve, noise_curve(records.load_runs(out, rewalks=None), budget.noise_trials, budget.world))
    return path
