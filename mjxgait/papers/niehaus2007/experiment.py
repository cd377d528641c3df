"""Niehaus, Roefer and Laue (2007), "Gait optimization on a humanoid robot using particle swarm
optimization": SPSO-2006 on the Kondo KHR-1 humanoid.

The paper fixes: the walking engine of sec. IV with the 22 parameters of Table I (14 searched, 8
constants; :mod:`.gait`), the robot of sec. III (``models/kondo_khr1.xml``), the
acceleration walk of sec. VI-B (20 s; the step grows every two walk cycles from 0 to the maximum at the
end; :func:`.fitness.acceleration_walk`), Standard PSO 2006 with the recommended settings (sec.
V-VI: :meth:`mjxgait.optim.PSO.spso2006`), 25 iterations, swarm 12 with the full neighbourhood for the
real robot (sec. VI-A), the walk directions 0, 90, 180, -45 and -135 deg (sec. VI-B, Fig. 6).

Our choices (the paper gives no number): the theoretical maximum step per direction
(:data:`.config.MAX_STEP_MM`; forward 120 mm follows from the paper's 20 mm margin at its ~1.4 s cycle and its
17 cm/s), the trial noise of the Table III re-runs (servo calibration offsets, ``noise_deg``).
"""

from __future__ import annotations

import jax
import jax.numpy as jnp
import numpy as np

from mjxgait import robots, sim
from mjxgait.experiments import Experiment, gait_problem, load_robot
from mjxgait.optim import PSO
from mjxgait.papers.niehaus2007 import fitness, gait
from mjxgait.papers.niehaus2007.config import Niehaus2007Config
from mjxgait.space import ParamSpace


RAMP_S = 0.3
"""The joint targets are blended in from the standing pose over the first 0.3 s."""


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
                      constants=gait.NIEHAUS2007_CONSTANTS)


def table2(direction: int = 0) -> np.ndarray:
    """(22,) the full parameter vector of a Table II set (0 or 90 deg)."""
    values = {**gait.NIEHAUS2007_CONSTANTS, **gait.NIEHAUS2007_TABLE2[direction]}
    return np.array([values[n] for n in gait.NIEHAUS2007_NAMES], np.float32)


def acceleration_command(direction_deg: float, period, duration: float, max_step_mm: float):
    """The acceleration walk's command ``t -> (forward mm, sideways mm, 0)`` per step (sec. VI-B)."""
    a = np.deg2rad(direction_deg)
    unit = jnp.array([np.cos(a), np.sin(a), 0.0], jnp.float32)

    def command(t):
        return unit * gait.niehaus2007_acceleration_step(t, period, duration, max_step_mm)

    return command


def controller(robot: robots.Robot, direction_deg: float = 0.0, duration: float = 20.0,
               max_step_mm: float = 120.0) -> sim.Controller:
    """The acceleration walk as an open-loop controller ``(params (22,), t) -> (17,)`` targets."""
    geom = geometry(robot)
    default = jnp.asarray(robot.default_pose, jnp.float32)

    def control(params: jax.Array, t: jax.Array) -> jax.Array:
        cmd = acceleration_command(direction_deg, gait.niehaus2007_period(params), duration, max_step_mm)
        a = jnp.clip(t / RAMP_S, 0.0, 1.0)
        return default + a * (gait.niehaus2007_walk(params, t, cmd, geom) - default)

    return control


def spso(swarm_size: int = 12, topology: str = "full") -> PSO:
    """SPSO-2006 with Clerc's recommended settings (sec. V-VI): full-12 by default, or k-random (K = 3)."""
    return PSO.spso2006(swarm_size, topology=topology)


def noise_variants(robot: robots.Robot, noise_deg: float):
    """``sample_variants(key, n)``: per-rollout servo calibration offsets ~ N(0, noise_deg) on every joint."""
    sd = float(np.deg2rad(noise_deg))

    def sample(key, n):
        return {"ctrl_offset": sd * jax.random.normal(key, (n, robot.nu))}

    return sample


def report(simulator: sim.Simulator, direction: float, params_full: np.ndarray) -> dict:
    """Re-simulate one set: fitness, fall, final displacement in the start frame, heading change."""
    s = simulator.rollout(jnp.asarray(params_full, jnp.float32)[None])
    dt = simulator.record_every * simulator.robot.control_period
    f = fitness.acceleration_walk(s, direction, dt)
    yaw0 = float(s.start_yaw[0])
    d = np.asarray(s.final_xyz[0, :2] - s.torso_xyz[0, 0, :2])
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


def experiment(config: Niehaus2007Config) -> Experiment:
    r = load_robot(config)
    ctrl = controller(r, config.direction, config.duration, config.top_step_mm)
    simulator = sim.Simulator(r, ctrl, duration=config.duration, backend=config.backend, n_params=len(gait.NIEHAUS2007_NAMES))
    dt = simulator.record_every * r.control_period
    direction = config.direction
    min_fall = fitness.NIEHAUS2007_MIN_FALL_DISTANCE_CM if config.fall_rule == "paper" else float("inf")

    def fit(summary):
        return fitness.acceleration_walk(summary, direction, dt, min_fall)

    variants = noise_variants(r, config.noise_deg) if config.noise_deg > 0 else None
    problem = gait_problem(space(), simulator, fit, trials=config.trials, sample_variants=variants,
                           name=f"niehaus2007_{direction:g}deg")
    return Experiment("niehaus2007", config, problem, spso(config.swarm_size, config.topology), config.iterations,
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
