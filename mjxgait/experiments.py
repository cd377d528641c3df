"""Paper reproductions by name: ``mg.experiments.get(name, **overrides)``.

An :class:`Experiment` bundles what a paper fixes: the problem (robot, gait, fitness, trials), the
optimizer and the iteration count. ``exp.run(seeds=...)`` runs it, over many seeds at once.

Registered: ``"rong2009"`` (APSO trot on the Aibo ERS-7).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable

import jax
import jax.numpy as jnp

from mjxgait import fitness as fitness_lib
from mjxgait import loop, robots, sim
from mjxgait.gaits import rong2009 as rong2009_gait
from mjxgait.optim import PSO
from mjxgait.problem import Problem
from mjxgait.space import ParamSpace


def gait_problem(space: ParamSpace, simulator: sim.Simulator, fitness: Callable, *, trials: int = 1,
                 sample_variants: Callable | None = None, name: str = "gait") -> Problem:
    """A :class:`Problem` whose fitness is ``fitness(summary)`` of a simulated rollout.

    Every candidate is simulated ``trials`` times (with variants drawn by
    ``sample_variants(key, n_rollouts)`` if given) and scores the mean over its trials, all in one
    batched rollout of ``n * trials`` candidates. Falls and unstable simulations score
    :data:`mjxgait.fitness.FALL_SCORE`.
    """
    if int(trials) < 1:
        raise ValueError(f"trials must be >= 1, got {trials}")

    def evaluate(key: jax.Array, x: jax.Array) -> jax.Array:
        n = x.shape[0]
        params = jnp.repeat(space.expand(x), trials, axis=0)
        variants = sample_variants(key, n * trials) if sample_variants is not None else None
        summary = simulator.rollout(params, variants=variants)
        return jnp.mean(fitness(summary).reshape(n, trials), axis=1)

    return Problem(space, evaluate, invalid_fitness=fitness_lib.FALL_SCORE, name=name)


@dataclasses.dataclass(frozen=True, eq=False)
class Experiment:
    name: str
    problem: Problem
    optimizer: object
    iterations: int
    simulator: sim.Simulator | None = None
    config: dict = dataclasses.field(default_factory=dict)
    fitness_label: str = "fitness"

    def run(self, seeds: int | jax.Array = 1, *, key: jax.Array | None = None, progress: bool = False) -> loop.Result:
        """Run the experiment; ``seeds`` independent runs at once (a leading seed axis)."""
        return loop.run_seeds(self.problem, self.optimizer, seeds=seeds, iterations=self.iterations,
                              key=key, progress=progress)


def rong2009_controller(robot: robots.Robot, ramp: float = 0.25) -> sim.Controller:
    """The rong2009 trot as a controller: Table 1 parameters -> joint targets through the leg IK
    (eq. 6), blended in from the standing pose over the first ``ramp`` seconds."""
    if robot.legs is None:
        raise ValueError(f"{robot.name} has no 3-DoF legs for the rong2009 trot")
    l1 = jnp.asarray(robot.legs.l1, jnp.float32)
    l2 = jnp.asarray(robot.legs.l2, jnp.float32)
    default = jnp.asarray(robot.default_pose, jnp.float32)

    def controller(params: jax.Array, t: jax.Array) -> jax.Array:
        a = jnp.clip(t / ramp, 0.0, 1.0) if ramp > 0 else 1.0
        return default + a * (rong2009_gait.rong2009_trot(params, t, l1, l2) - default)

    return controller


def rong2009(schedule: str = "eq7", *, swarm_size: int = 10, iterations: int = 30, duration: float = 5.0,
             robot: str = "aibo_ers7", backend: str = "auto", surface: str | None = None) -> Experiment:
    """rong2009: APSO (N = 10, c1 = c2 = 2, Vmax = range/4, inertia eq. 7 or 8) on the 17
    parameters of Table 1, fitness = forward speed (cm/s) of a 5 s walk, 30 iterations."""
    from mjxgait import terrain

    r = robots.load(robot)
    if surface is not None:
        r = terrain.on_surface(r, surface)
    space = ParamSpace(rong2009_gait.RONG2009_NAMES, rong2009_gait.RONG2009_LOWER, rong2009_gait.RONG2009_UPPER)
    simulator = sim.Simulator(r, rong2009_controller(r), duration=duration, backend=backend)
    problem = gait_problem(space, simulator, fitness_lib.forward_speed, name=f"rong2009_{schedule}")
    config = dict(schedule=schedule, swarm_size=swarm_size, iterations=iterations, duration=duration,
                  robot=robot, backend=simulator.resolved_backend, surface=surface)
    return Experiment("rong2009", problem, PSO.rong2009(schedule, swarm_size=swarm_size), iterations,
                      simulator, config, fitness_label="forward speed (cm/s)")


REGISTRY: dict[str, Callable[..., Experiment]] = {"rong2009": rong2009}


def available() -> tuple[str, ...]:
    return tuple(sorted(REGISTRY))


def get(name: str, **overrides) -> Experiment:
    """The paper reproduction ``name`` with keyword overrides (e.g. ``schedule="eq8"``)."""
    if name not in REGISTRY:
        raise ValueError(f"unknown experiment {name!r}; choose from {available()}")
    try:
        return REGISTRY[name](**overrides)
    except TypeError as e:  # an unknown override: say which
        raise ValueError(f"experiment {name!r}: {e}") from None
