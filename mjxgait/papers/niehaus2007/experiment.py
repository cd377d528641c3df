"""Niehaus, Roefer and Laue (2007), "Gait optimization on a humanoid robot using particle swarm
optimization": SPSO-2006 on the Kondo KHR-1 humanoid.

The paper fixes: the walking engine of sec. IV with the 22 parameters of Table I (14 searched, 8
constants; :mod:`.gait`), the robot of sec. III (``models/kondo_khr1.xml``), the
acceleration walk of sec. VI-B (20 s; the step grows by a fixed margin, 20 mm forward, every two walk
cycles from 0; :mod:`.fitness`), Standard PSO 2006 with the recommended settings (sec. V-VI:
:meth:`mjxgait.optim.PSO.spso2006`), 25 iterations, swarm 12 with the full neighbourhood for the real
robot (sec. VI-A), the walk directions 0, 90, 180, -45 and -135 deg (sec. VI-B, Fig. 6).

Our choices (the paper gives no number): the margin of the directions other than forward
(:data:`.config.MARGIN_MM`), the trial noise of the real robot (servo offsets, :data:`NOISE_DEG`, calibrated
on the paper's own Table II sets: ``scripts/niehaus2007_noise.py``), the fitness constants of :mod:`.fitness`.

One physics path: every walk is simulated with the *walk vector* (24,) = the 22 Table I parameters, the
direction (deg) and the margin (mm) (:data:`WALK_EXTRA`), so that walks of several directions share one
batched rollout (:func:`walk_simulator`, :func:`walk_fitness`, :func:`walk_evaluate`).
"""

from __future__ import annotations

import jax
import jax.numpy as jnp
import numpy as np

from mjxgait import robots, sim
from mjxgait.experiment import Entry, Experiment, load_robot
from mjxgait.optim import PSO, with_candidates
from mjxgait.papers.niehaus2007 import fitness, gait
from mjxgait.papers.niehaus2007.config import MARGIN_MM, Niehaus2007Config
from mjxgait.problem import Problem
from mjxgait.space import ParamSpace


RAMP_S = 0.3
"""The joint targets are blended in from the standing pose over the first 0.3 s."""

WALK_EXTRA: tuple[str, ...] = ("direction_deg", "margin_mm")
"""The two entries after the 22 Table I parameters in a walk vector."""
N_WALK = len(gait.NIEHAUS2007_NAMES) + len(WALK_EXTRA)

NOISE_DEG = 0.1
"""The trial noise of a walk on the real robot: per-walk servo offsets ~ N(0, 0.1 deg) on every joint. Chosen
so that the paper's Table II sets re-run in our simulation with the paper's scatter (Table III: sd / mean 0.09 at
0 deg, 0.16 at 90 deg); the calibration curve is ``scripts/niehaus2007_noise.py`` (README, niehaus2007)."""


def geometry(robot: robots.Robot) -> gait.HumanoidGeometry:
    """The left leg of a KHR-1-like model read from the MJCF (thigh, shank, ankle-sole, hip offset), m."""
    m = robot.model
    try:
        l1 = -float(m.body("l_shank").pos[2])
        l2 = -float(m.body("l_foot").pos[2])
        h = -float(m.site("l_sole").pos[2])
        hip_y = float(m.body("l_thigh").pos[1])
    except KeyError as e:
        raise ValueError(f"{robot.name} is not a KHR-1-like humanoid (needs bodies l_thigh, l_shank, l_foot and site "
                         f"l_sole): {e}") from None
    return gait.HumanoidGeometry(l1, l2, h, hip_y)


def space() -> ParamSpace:
    """The 22 Table I parameters: the 8 constants fixed, the 14 others searched in the Table I ranges."""
    return ParamSpace(gait.NIEHAUS2007_NAMES, gait.NIEHAUS2007_LOWER, gait.NIEHAUS2007_UPPER,
                      constants=gait.NIEHAUS2007_CONSTANTS, units=gait.NIEHAUS2007_UNITS)


def table2(direction: int = 0) -> np.ndarray:
    """(22,) the full parameter vector of a Table II set (0 or 90 deg)."""
    values = {**gait.NIEHAUS2007_CONSTANTS, **gait.NIEHAUS2007_TABLE2[direction]}
    return np.array([values[n] for n in gait.NIEHAUS2007_NAMES], np.float32)


def acceleration_command(direction_deg, period, margin_mm, max_step_mm=None):
    """The acceleration walk's command ``t -> (forward mm, sideways mm, 0)`` per step (sec. VI-B);
    ``direction_deg``, ``period`` and ``margin_mm`` may be traced scalars."""
    a = jnp.deg2rad(jnp.asarray(direction_deg, jnp.float32))
    unit = jnp.stack([jnp.cos(a), jnp.sin(a), jnp.zeros_like(a)])

    def command(t):
        return unit * gait.niehaus2007_acceleration_step(t, period, margin_mm, max_step_mm)

    return command


def walk_vector(params_full, direction_deg, margin_mm=None):
    """(..., 24) walk vectors: (..., 22) Table I sets with the direction and margin (default
    :data:`.config.MARGIN_MM` of the direction) appended."""
    p = jnp.asarray(params_full, jnp.float32)
    if margin_mm is None:
        margin_mm = MARGIN_MM[float(direction_deg)]
    extra = jnp.broadcast_to(jnp.stack([jnp.asarray(direction_deg, jnp.float32), jnp.asarray(margin_mm, jnp.float32)],
                                       axis=-1), p.shape[:-1] + (2,))
    return jnp.concatenate([p, extra], axis=-1)


def walk_controller(robot: robots.Robot, max_step_mm: float | None = None) -> sim.Controller:
    """The acceleration walk as an open-loop controller ``(walk vector (24,), t) -> (17,)`` targets."""
    geom = geometry(robot)
    default = jnp.asarray(robot.default_pose, jnp.float32)
    n = len(gait.NIEHAUS2007_NAMES)

    def control(w: jax.Array, t: jax.Array) -> jax.Array:
        params = w[:n]
        cmd = acceleration_command(w[n], gait.niehaus2007_period(params), w[n + 1], max_step_mm)
        a = jnp.clip(t / RAMP_S, 0.0, 1.0)
        return default + a * (gait.niehaus2007_walk(params, t, cmd, geom) - default)

    return control


def controller(robot: robots.Robot, direction_deg: float = 0.0, margin_mm: float | None = None,
               max_step_mm: float | None = None) -> sim.Controller:
    """The acceleration walk of one direction as a controller ``(params (22,), t) -> (17,)`` targets."""
    walk = walk_controller(robot, max_step_mm)
    return lambda params, t: walk(walk_vector(params, direction_deg, margin_mm), t)


def walk_simulator(robot: robots.Robot, duration: float = 20.0, backend: str = "auto",
                   max_step_mm: float | None = None, direction_deg: float | None = None,
                   margin_mm: float | None = None, **kwargs) -> sim.Simulator:
    """The Simulator of the acceleration walk, recording the feet midpoint (:func:`.fitness.feet_measure`): of walk
    vectors (24,) (``direction_deg`` None), or of Table I sets (22,) walking ``direction_deg`` (the experiment's, so
    that generic tools hand it ``space.expand(x)``)."""
    record_every = kwargs.pop("record_every", 5)
    if direction_deg is None:
        ctrl, n = walk_controller(robot, max_step_mm), N_WALK
    else:
        ctrl, n = controller(robot, direction_deg, margin_mm, max_step_mm), len(gait.NIEHAUS2007_NAMES)
    return sim.Simulator(robot, ctrl, duration=duration, backend=backend, n_params=n, record_every=record_every,
                         measures=(fitness.feet_measure(record_every),), **kwargs)


def walk_fitness(simulator: sim.Simulator, summary, params, direction_deg=None,
                 min_fall_distance_cm=fitness.NIEHAUS2007_MIN_FALL_DISTANCE_CM, **constants):
    """(n,) acceleration-walk fitness (cm) of the rollouts ``summary`` of ``params``: walk vectors (n, 24) (their
    direction), or Table I sets (n, 22) walking ``direction_deg``."""
    dt = simulator.record_every * simulator.robot.control_period
    n = len(gait.NIEHAUS2007_NAMES)
    params = jnp.asarray(params)
    direction = params[:, n] if direction_deg is None else direction_deg
    return fitness.acceleration_walk(summary, direction, gait.niehaus2007_period(params[:, :n]), dt,
                                     min_fall_distance_cm, **constants)


def servo_offsets(key, robot: robots.Robot, noise_deg) -> jax.Array:
    """(n, nu) per-walk servo offsets ~ N(0, noise_deg) rad; ``noise_deg`` (n,) per walk."""
    sd = jnp.deg2rad(jnp.asarray(noise_deg, jnp.float32))
    return sd[:, None] * jax.random.normal(key, (sd.shape[0], robot.nu))


def walk_evaluate(simulator: sim.Simulator, key, walks, noise_deg=0.0,
                  min_fall_distance_cm=fitness.NIEHAUS2007_MIN_FALL_DISTANCE_CM, **constants):
    """(n,) fitness of walk vectors (n, 24), each walk with servo offsets ~ N(0, noise_deg) (scalar or (n,));
    NaN where the simulation blew up. One batched rollout (jittable)."""
    walks = jnp.asarray(walks, jnp.float32)
    noise = jnp.broadcast_to(jnp.asarray(noise_deg, jnp.float32), walks.shape[:1])
    variants = {"ctrl_offset": servo_offsets(key, simulator.robot, noise)}
    s = simulator.rollout(walks, variants=variants)
    f = walk_fitness(simulator, s, walks, None, min_fall_distance_cm, **constants)
    return jnp.where(s.unstable, jnp.nan, f)


def spso(swarm_size: int = 12, topology: str = "full") -> PSO:
    """SPSO-2006 with Clerc's recommended settings (sec. V-VI): full-12 by default, or k-random (K = 3)."""
    return PSO.spso2006(swarm_size, topology=topology)


def report(simulator: sim.Simulator, direction: float, params_full: np.ndarray) -> dict:
    """Re-simulate one set (noise-free) with the experiment's simulator (Table I sets walking ``direction``):
    fitness, fall, final feet displacement in the start frame, heading change."""
    p = jnp.asarray(params_full, jnp.float32)[None]
    s = simulator.rollout(p)
    f = walk_fitness(simulator, s, p, direction)
    yaw0 = float(s.torso_rpy[0, 0, 2])
    feet = np.asarray(s.measures[fitness.FEET_MEASURE][0])
    d = feet[-1] - feet[0]
    rel = np.array([np.cos(yaw0) * d[0] + np.sin(yaw0) * d[1], -np.sin(yaw0) * d[0] + np.cos(yaw0) * d[1]])
    return {
        "fitness_cm": float(f[0]),
        "fallen": bool(s.fallen[0]),
        "fall_time_s": float(s.fall_time[0]),
        "forward_cm": float(100 * rel[0]),
        "left_cm": float(100 * rel[1]),
        "heading_change_deg": float(np.rad2deg(np.arctan2(np.sin(s.torso_rpy[0, -1, 2] - yaw0),
                                                          np.cos(s.torso_rpy[0, -1, 2] - yaw0)))),
    }


def walk_problem(space_: ParamSpace, simulator: sim.Simulator, direction: float, *, trials: int = 1,
                 noise_deg: float = 0.0, min_fall_distance_cm: float = fitness.NIEHAUS2007_MIN_FALL_DISTANCE_CM,
                 name: str = "") -> Problem:
    """The Problem of one direction on a simulator of Table I sets walking ``direction``: each candidate walks
    ``trials`` times (servo offsets ~ N(0, noise_deg)) and scores the mean; a blown-up walk is invalid (scores 0,
    counted in ``history.invalid``)."""
    def evaluate(key, x):
        n = x.shape[0]
        params = jnp.repeat(space_.expand(x), trials, axis=0)
        offsets = servo_offsets(key, simulator.robot, jnp.full(n * trials, noise_deg))
        s = simulator.rollout(params, variants={"ctrl_offset": offsets})
        f = jnp.where(s.unstable, jnp.nan, walk_fitness(simulator, s, params, direction, min_fall_distance_cm))
        return jnp.mean(f.reshape(n, trials), axis=1)

    return Problem(space_, evaluate, invalid_fitness=0.0, name=name or f"niehaus2007_{direction:g}deg")


def experiment(config: Niehaus2007Config) -> Experiment:
    r = load_robot(config)
    direction, margin = config.direction, config.step_margin_mm
    simulator = walk_simulator(r, config.duration, config.backend, config.max_step_mm, direction, margin)
    min_fall = fitness.NIEHAUS2007_MIN_FALL_DISTANCE_CM if config.fall_rule == "paper" else float("inf")
    problem = walk_problem(space(), simulator, direction, trials=config.trials, noise_deg=config.noise_deg,
                           min_fall_distance_cm=min_fall)
    opt = spso(config.swarm_size, config.topology)
    opt = with_candidates(opt) if config.record_candidates else opt
    return Experiment("niehaus2007", config, problem, opt, config.iterations,
                      simulator, fitness_label=f"acceleration-walk distance at {direction:g} deg (cm)", fitness_unit=fitness.UNIT,
                      report=lambda p: report(simulator, direction, p))


def omni_controller(robot: robots.Robot, omni: gait.OmniWalk, commands, cycles: int = 4):
    """An open-loop walk through a sequence of commands with :class:`mjxgait.gaits.OmniWalk` sets.

    Args:
      robot: the KHR-1 model; omni: the interpolated sets; commands: ``(K, 3)`` walk commands (forward mm,
        sideways mm per step, rotation rad per step), one per segment; cycles: walk cycles per segment
        (each segment lasts ``cycles`` cycles of its own set, so every segment starts at phase 0).

    Returns:
      ``(controller, duration)``: ``controller(params, t)`` ignores ``params`` (pass any (22,) vector) and
      walks segment k with the set ``omni.params(commands[k])``; the total duration in s.
    """
    cmds = np.asarray(commands, np.float32).reshape(-1, 3)
    sets = np.stack([np.asarray(omni.params(c)) for c in cmds])  # (K, 22)
    periods = sets[:, 0] * 1e-3
    starts = np.concatenate([[0.0], np.cumsum(cycles * periods)])  # (K + 1,)
    geom = geometry(robot)
    default = jnp.asarray(robot.default_pose, jnp.float32)
    sets_j, cmds_j, starts_j = jnp.asarray(sets), jnp.asarray(cmds), jnp.asarray(starts[:-1], jnp.float32)

    def control(params, t):
        k = jnp.clip(jnp.searchsorted(starts_j, t, side="right") - 1, 0, len(cmds) - 1)
        tau = t - starts_j[k]
        new, old = cmds_j[k], cmds_j[jnp.maximum(k - 1, 0)]
        target = gait.niehaus2007_walk(sets_j[k], tau, lambda s: jnp.where(s >= 0.0, new, old), geom)
        a = jnp.clip(t / RAMP_S, 0.0, 1.0)
        return default + a * (target - default)

    return control, float(starts[-1])


ENTRY = Entry("niehaus2007", Niehaus2007Config, experiment,
              "SPSO-2006 acceleration walk on the Kondo KHR-1 (Niehaus et al. 2007)",
              smoke={"iterations": 1, "duration": 2.0})
"""The registry's entry (the paper never looks itself up by name)."""
