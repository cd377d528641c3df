"""Rong et al. (2009), "Quadruped gait optimisation with adaptive PSO": APSO on the Sony Aibo ERS-7.

The paper fixes: the 17 trot parameters of Table 1 (:func:`.gait.rong2009_trot`, leg IK of
eq. 5/6), fitness = forward speed of a 5 s walk (§4.2), and the PSO of §4.1/4.3: N = 10,
c1 = c2 = 2, |v| <= Vmax = range/4, initial positions uniform, initial velocities uniform in half
the range, gbest updated after the whole swarm, inertia eq. 7 or eq. 8, 30 iterations.
"""

from __future__ import annotations

import jax
import jax.numpy as jnp

from mjxgait import robots, sim
from mjxgait.config import ConfigError
from mjxgait.experiment import Entry, Experiment, gait_problem, gait_report, load_robot
from mjxgait.optim import PSO
from mjxgait.papers.rong2009 import fitness
from mjxgait.papers.rong2009 import gait
from mjxgait.papers.rong2009.config import Rong2009Config
from mjxgait.space import ParamSpace

#: Eq. 7 and eq. 8 are continuous polylines: these knots (k, w) reproduce them exactly with linear
#: interpolation (``PSO(inertia=INERTIA_KNOTS["eq7"])``; sweepable as params).
INERTIA_KNOTS = {"eq7": ((0.0, 1.0), (15.0, 0.1), (25.0, 0.0)),
                 "eq8": ((0.0, 1.2), (10.0, 1.0), (20.0, 0.15), (25.0, 0.0))}


def inertia_eq7(k):
    """Eq. (7): w = 1 - 0.06 k (k <= 15); 0.1 - 0.01 (k - 15) (15 < k <= 25); 0 (k > 25)."""
    k = jnp.asarray(k, jnp.float32)
    return jnp.where(k <= 15, 1.0 - 0.06 * k, jnp.where(k <= 25, 0.1 - 0.01 * (k - 15), 0.0))


def inertia_eq8(k):
    """Eq. (8): w = 1.2 - 0.02 k (k <= 10); 1 - 0.085 (k - 10) (10 < k <= 20);
    0.15 - 0.03 (k - 20) (20 < k <= 25); 0 (k > 25)."""
    k = jnp.asarray(k, jnp.float32)
    return jnp.where(
        k <= 10,
        1.2 - 0.02 * k,
        jnp.where(k <= 20, 1.0 - 0.085 * (k - 10), jnp.where(k <= 25, 0.15 - 0.03 * (k - 20), 0.0)),
    )


INERTIA = {"eq7": inertia_eq7, "eq8": inertia_eq8}


def apso(schedule: str = "eq7", swarm_size: int = 10) -> PSO:
    """The APSO of §4.1/4.3: N = 10, c1 = c2 = 2, Vmax = range/4, inertia eq. 7 or eq. 8 (as
    sweepable knots), uniform initial positions, initial velocities uniform in half the range,
    gbest topology."""
    if schedule not in INERTIA_KNOTS:
        raise ConfigError(f"unknown inertia schedule {schedule!r}; choose 'eq7' or 'eq8'")
    return PSO(swarm_size=swarm_size, inertia=INERTIA_KNOTS[schedule], c1=2.0, c2=2.0, vmax_fraction=0.25,
               topology="full", init_velocity="half_range")


def controller(robot: robots.Robot, ramp: float = 0.25) -> sim.Controller:
    """The trot as a controller: Table 1 parameters -> joint targets through the leg IK (eq. 6),
    blended in from the standing pose over the first ``ramp`` seconds."""
    if robot.legs is None:
        raise ValueError(f"{robot.name} has no 3-DoF legs for the Table 1 trot")
    l1 = jnp.asarray(robot.legs.l1, jnp.float32)
    l2 = jnp.asarray(robot.legs.l2, jnp.float32)
    default = jnp.asarray(robot.default_pose, jnp.float32)

    def control(params: jax.Array, t: jax.Array) -> jax.Array:
        a = jnp.clip(t / ramp, 0.0, 1.0) if ramp > 0 else 1.0
        return default + a * (gait.rong2009_trot(params, t, l1, l2) - default)

    return control


def space() -> ParamSpace:
    """The 17 Table-1 parameters with the ranges documented in :mod:`.gait`."""
    return ParamSpace(gait.RONG2009_NAMES, gait.RONG2009_LOWER, gait.RONG2009_UPPER, units=gait.RONG2009_UNITS)


def experiment(config: Rong2009Config) -> Experiment:
    r = load_robot(config)
    simulator = sim.Simulator(r, controller(r), duration=config.duration, backend=config.backend,
                              n_params=len(gait.RONG2009_NAMES))
    problem = gait_problem(space(), simulator, fitness.fitness, trials=config.trials,
                           name=f"rong2009_{config.schedule}")
    return Experiment("rong2009", config, problem, apso(config.schedule, config.swarm_size), config.iterations,
                      simulator, fitness_label=fitness.LABEL, fitness_unit=fitness.UNIT,
                      report=lambda p: gait_report(simulator, p))


ENTRY = Entry("rong2009", Rong2009Config, experiment, "APSO trot on the Aibo ERS-7 (Rong et al. 2009)",
              demo={"schedule": "eq8"}, smoke={"iterations": 1, "duration": 0.5})
"""The registry's entry (``mjxgait run rong2009``); the study's arms hold it, so the paper never looks
itself up by name."""
