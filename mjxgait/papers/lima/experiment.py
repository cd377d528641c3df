"""Lima et al., "Optimization of a humanoid robot gait: multilocal optimization approach": stretched
simulated annealing (SSA) on a 10-joint humanoid's keyframe gait.

What the paper fixes (§2.3, §3, §4):

* the gait: 10 joint angles (degrees) at 10 time instants, D = 100; the printed x0 (eq. 3) with 11
  rows: row 0 is taken as the fixed start pose, rows 1-10 as the 10 keyframes of the cycle
  (:mod:`.gait`, which also documents the column -> joint mapping);
* bounds ``l = x0 - alpha``, ``u = x0 + alpha``, alpha = 2 degrees;
* objective: distance walked in metres, maximised (:func:`.fitness.walk_distance`);
* SSA with delta1 = 100, delta2 = 1, kappa = 1e-3 (:class:`mjxgait.optim.StretchedSA`);
* result: f(x0) = 0.089202 m -> 0.174153 m (+95 %) after 2942 iterations (3030 s on a Core
  i7-2600), one solution found.

What it leaves open, chosen here and exposed in :class:`LimaConfig`: the robot's geometry and
the time between keyframes (``interval`` = 0.4 s), identified so that x0 is what §2.3 says it is,
an open-loop stable walk (``scripts/identify_lima.py``, models/README.md "lima"); the walk time
(``duration`` = 11 intervals: the start transition plus one 10-keyframe cycle, the gait the 100
parameters describe); the fall rule (:mod:`.fitness`: distance at the feet up to the fall onset);
the SA's schedules (temperatures in metres), the neighbourhood radius epsilon (degrees, Euclidean
over the 100 coordinates), SSA's acceptance tolerance and patience. The paper ran SA
point-to-point; here ``chains`` chains run side by side (one batched evaluation per step), so one
"iteration" of the loop is ``chains`` evaluations. The joint model is MIPSD-like (§2.2, §5: a P servo
+ series spring, no backlash, no omega_ref loop; :mod:`.world`); the rigid model is the control
``robot="simtwo_humanoid10"``; ``world="converged"`` integrates it at 1 ms instead of the model's 2 ms.
"""

from __future__ import annotations

import jax.numpy as jnp
import numpy as np

from mjxgait import sim
from mjxgait.experiment import Entry, Experiment, gait_problem, gait_report, load_robot
from mjxgait.optim import SimulatedAnnealing, StretchedSA
from mjxgait.papers.lima import fitness, world
from mjxgait.papers.lima.config import LimaConfig
from mjxgait.papers.lima.gait import JOINTS, KEYFRAMES, controller, names, x0
from mjxgait.space import ParamSpace

#: fallen (and the fall onset) when the torso is lower than this share of its standing height
FALL_HEIGHT = 0.5


def space(alpha: float = 2.0) -> ParamSpace:
    """Bounds x0 +- alpha degrees (§4). The experiment warm-starts every chain exactly at x0
    (``Experiment.x0``, as the paper's SSA does); the initial range x0 +- 0.01 degree is what a run
    of this space without a warm start draws from."""
    c = x0().astype(np.float64)
    return ParamSpace(names(), c - alpha, c + alpha, init_lower=c - 0.01, init_upper=c + 0.01,
                      units=dict.fromkeys(names(), "deg"))


def ssa(config: LimaConfig | None = None) -> StretchedSA:
    """The SSA of §3 with the config's SA schedule (every chain starts at x0)."""
    c = config or LimaConfig()
    return StretchedSA(chains=c.chains, steps=c.steps, max_solutions=c.max_solutions, patience=c.patience, t0=c.t0,
                       t_final=c.t_final, step0=c.step0, step_final=c.step_final, start="x0", delta1=c.delta1,
                       delta2=c.delta2, kappa=c.kappa, epsilon=c.epsilon, accept_tol=c.accept_tol)


def control(ssa_: StretchedSA, iterations: int) -> SimulatedAnnealing:
    """The control arm: plain simulated annealing with SSA's chains and schedule over the whole
    budget (one annealing of ``iterations`` steps: no stretching, no restarts; §3 without eq. 1-2)."""
    return SimulatedAnnealing(chains=ssa_.chains, steps=iterations, t0=ssa_.t0, t_final=ssa_.t_final, step0=ssa_.step0,
                              step_final=ssa_.step_final, start="x0")


def optimizer(config: LimaConfig):
    """The config's optimizer: :func:`ssa`, or with ``optimizer="sa"`` its :func:`control`."""
    return ssa(config) if config.optimizer == "ssa" else control(ssa(config), config.iterations)


def walk_simulator(config: LimaConfig, robot=None) -> sim.Simulator:
    """The config's walk: its robot in its world (or ``robot``, a variant of it), the start pose
    then the keyframe cycle, the fall rule and the centre-of-support measure."""
    r = world.in_world(load_robot(config), config.world) if robot is None else robot
    support = fitness.support_measure(config.fall_tilt_deg, FALL_HEIGHT * r.stand_height)
    return sim.Simulator(r, controller(r, config.interval), duration=config.duration, backend=config.backend,
                         fall_tilt_deg=config.fall_tilt_deg, fall_height=FALL_HEIGHT, measures=(support,),
                         n_params=KEYFRAMES * JOINTS)


def experiment(config: LimaConfig) -> Experiment:
    simulator = walk_simulator(config)
    problem = gait_problem(space(config.alpha), simulator, fitness.walk_distance, name="lima_ssa")

    def report(p):
        out = gait_report(simulator, p)
        s = simulator.rollout(jnp.asarray(p, jnp.float32)[None])
        out["walk_distance_m"] = float(fitness.walk_distance(s)[0])
        out["support_m"] = float(s.measures[fitness.SUPPORT][0, 0])  # centre of support, x, to the fall onset
        out["torso_m"] = float(s.final_xyz[0, 0] - s.torso_xyz[0, 0, 0])  # torso, x, to the fall (includes a lunge)
        return out

    return Experiment("lima", config, problem, optimizer(config), config.iterations, simulator,
                      fitness_label="distance walked (m)", fitness_unit=fitness.UNIT, report=report,
                      x0=np.asarray(x0()))  # every chain starts exactly at x0 (§4)


ENTRY = Entry("lima", LimaConfig, experiment, "SSA keyframe gait on a 10-joint humanoid (Lima et al.)",
              smoke={"iterations": 1, "chains": 4, "duration": 1.0})
"""The registry's entry; the study builds from it (the paper never looks itself up by name)."""
