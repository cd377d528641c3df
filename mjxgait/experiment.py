"""What an experiment is: the :class:`Experiment` a paper (or a user) builds, its registry record
:class:`Entry`, and the builders papers use (:func:`gait_problem`, :func:`gait_report`,
:func:`load_robot`, :func:`build`; :func:`walk_problem`, the generic gait problem of one's own
robot). Papers import this module; only :mod:`mjxgait.registry` finds
and loads the papers, so nothing here imports a paper. :data:`OWN_ENTRY` is the one built-in
experiment: a robot of one's own (any MJCF path) under a generic gait, ``mjxgait run own --set
robot=path/scene.xml --set gait=cpg:trot``.
"""

from __future__ import annotations

import dataclasses
import functools
import numbers
import os
import pathlib
from collections.abc import Callable
from typing import Any

import jax
import jax.numpy as jnp
import numpy as np

from mjxgait import fitness as fitness_lib
from mjxgait import loop, robots, sim, terrain
from mjxgait.config import BaseConfig, ConfigError, make_config, param
from mjxgait.problem import Problem
from mjxgait.space import ParamSpace

__all__ = ["OWN_ENTRY", "Entry", "Experiment", "OwnConfig", "build", "gait_problem", "gait_report", "gait_choices",
           "load_robot", "own_experiment", "walk_problem"]


def gait_problem(space: ParamSpace, simulator: sim.Simulator, fitness: Callable, *, trials: int = 1,
                 sample_variants: Callable | None = None, name: str = "gait",
                 invalid_fitness: float = fitness_lib.FALL_SCORE) -> Problem:
    """A :class:`Problem` whose fitness is ``fitness(summary)`` of a simulated rollout.

    Every candidate is simulated ``trials`` times (with variants drawn by
    ``sample_variants(key, n_rollouts)`` if given) and scores the mean over its trials, all in one
    batched rollout of ``n * trials`` candidates. A candidate with an unstable trial (NaN/Inf
    state) is *invalid*: it is counted in ``history.invalid`` and scores ``invalid_fitness``
    (default the fall score, so it ranks with a fall; pass ``-inf`` to rank it below every
    candidate that simulated). Falls score what ``fitness`` gives them.
    """
    if isinstance(trials, bool) or not isinstance(trials, numbers.Integral) or int(trials) < 1:
        raise ConfigError(f"trials must be an integer >= 1, got {trials!r}")
    trials = int(trials)

    def evaluate(key: jax.Array, x: jax.Array) -> jax.Array:
        n = x.shape[0]
        params = jnp.repeat(space.expand(x), trials, axis=0)
        variants = sample_variants(key, n * trials) if sample_variants is not None else None
        summary = simulator.rollout(params, variants=variants)
        f = jnp.where(summary.unstable, jnp.nan, fitness(summary))  # -> invalid in Problem.sanitized
        return jnp.mean(f.reshape(n, trials), axis=1)

    return Problem(space, evaluate, invalid_fitness=invalid_fitness, name=name)


def walk_problem(space: ParamSpace, simulator: sim.Simulator, *, settle: float = fitness_lib.GENERIC_SETTLE_S,
                 fall_tilt_deg: float = fitness_lib.GENERIC_FALL_TILT_DEG,
                 fall_height: float = fitness_lib.GENERIC_FALL_HEIGHT, trials: int = 1,
                 sample_variants: Callable | None = None, name: str = "walk",
                 invalid_fitness: float = fitness_lib.FALL_SCORE) -> Problem:
    """The generic gait problem of one's own robot (``../shared/STUDY_RULES.md`` rule 7): maximise the
    forward speed over ``simulator.duration`` s (the window, cm/s), a fall scoring
    :data:`~mjxgait.fitness.FALL_SCORE`.

    The fall rule is the generic one, documented in :mod:`mjxgait.fitness`: the torso tilts more
    than ``fall_tilt_deg`` (45 degrees) or sinks below ``fall_height`` x its standing height, at any
    instant of the window **or of** ``settle`` s past it, the gait still running
    (:func:`~mjxgait.fitness.settled_forward_speed`). A gait timed to fall just after the window is
    a fall. The rollout runs ``duration + settle`` s; the optimizer sees the window's speed. Blown-up
    rollouts are invalid (:func:`gait_problem`; the loop never reports one as the best)."""
    if not (isinstance(settle, numbers.Real) and settle >= 0):
        raise ConfigError(f"settle must be a number of seconds >= 0, got {settle!r}")
    window = simulator.duration
    walk = dataclasses.replace(simulator, duration=window + float(settle), fall_tilt_deg=float(fall_tilt_deg),
                               fall_height=float(fall_height),
                               measures=tuple(simulator.measures) + (fitness_lib.window_speed(window),))
    return gait_problem(space, walk, fitness_lib.settled_forward_speed, trials=trials,
                        sample_variants=sample_variants, name=name, invalid_fitness=invalid_fitness)


def gait_report(simulator: sim.Simulator, params_full: np.ndarray) -> dict:
    """Re-simulate one gait (full parameter vector) and say whether it fell, drifted or turned."""
    s = simulator.rollout(jnp.asarray(params_full, jnp.float32)[None])
    return {
        "fallen": bool(s.fallen[0]),
        "forward_speed_cm_s": float(fitness_lib.forward_speed(s)[0]),
        "lateral_drift_m": float(s.final_xyz[0, 1] - s.torso_xyz[0, 0, 1]),
        "heading_change_deg": float(np.rad2deg(s.torso_rpy[0, -1, 2] - s.start_yaw[0])),
        "foot_contact": np.asarray(s.foot_contact[0]).round(3).tolist(),
    }


def load_robot(config) -> robots.Robot:
    """The config's robot (``config.robot``) under its physics setting (``config.fidelity``, where
    the config has one) on its surface (``config.surface``, where set)."""
    r = robots.load(config.robot)
    fidelity = getattr(config, "fidelity", None)
    if fidelity is not None:
        r = robots.with_fidelity(r, fidelity)
    if getattr(config, "surface", None) is not None:
        r = terrain.on_surface(r, config.surface)
    return r


@dataclasses.dataclass(frozen=True, eq=False)
class Experiment:
    """A reproduction (or a user's experiment): what it fixes, ready to run.

    Attributes:
      name: registry name.
      config: the experiment's config dataclass (what result folders record; re-running
        ``experiments.get(name, **dataclasses.asdict(config))`` rebuilds the same experiment).
      problem, optimizer, iterations: what :func:`mjxgait.run_seeds` gets.
      simulator: the simulator behind the problem, for reports and videos (None for table problems).
      fitness_label: axis label with its unit, e.g. ``"forward speed (cm/s)"``.
      fitness_unit: the fitness's unit alone (``"cm/s"``), for tables and the run line.
      report: ``report(params_full) -> dict``: what a results folder says about the best candidate.
      x0: (D,) the experiment's own warm start (e.g. a seeded run), used by :meth:`run` when no
        ``x0`` is passed; None for none.
    """

    name: str
    config: Any
    problem: Problem
    optimizer: Any
    iterations: int
    simulator: sim.Simulator | None = None
    fitness_label: str = "fitness"
    fitness_unit: str = ""
    report: Callable[[np.ndarray], dict] | None = None
    x0: np.ndarray | None = None

    def run(self, seeds: int | jax.Array = 1, *, key: jax.Array | None = None, params=None, x0=None,
            progress: bool = False, checkpoint=None, checkpoint_every: int | None = None,
            deadline: float | None = None) -> loop.Result:
        """Run the experiment; ``seeds`` independent runs at once (a leading seed axis). The other
        arguments are those of :func:`mjxgait.run_seeds`."""
        return loop.run_seeds(self.problem, self.optimizer, seeds=seeds, iterations=self.iterations,
                              key=key, params=params, x0=self.x0 if x0 is None else x0, progress=progress,
                              checkpoint=checkpoint, checkpoint_every=checkpoint_every, deadline=deadline)


    def rescore_alone(self, x: jax.Array, key: jax.Array | None = None) -> np.ndarray:
        """(n,) the fitness of each search vector of ``x`` (n, D) simulated **alone**: one candidate
        per batched call (a ``lax.map`` over the points), the canonical batch against which an
        in-batch score is compared (GPU kernels may round a candidate differently at another batch
        position or size). Noisy problems draw their noise from ``key`` (default ``PRNGKey(0)``)."""
        key = jax.random.PRNGKey(0) if key is None else key
        x = jnp.atleast_2d(jnp.asarray(x, self.problem.space.bounds().lower.dtype))
        f = jax.jit(lambda xs: jax.lax.map(lambda xi: self.problem.sanitized(key, xi[None])[0][0], xs))(x)
        return np.asarray(f)


@dataclasses.dataclass(frozen=True)
class Entry:
    """One experiment of the registry.

    Attributes:
      name: the name ``get`` and the command line take.
      config: the config dataclass (a :class:`mjxgait.config.BaseConfig`).
      build: ``config -> Experiment``.
      description: one line for ``mjxgait list``.
      preset: config values this entry fixes (e.g. one of a paper's experiments); overrides may not
        change them.
      demo: the overrides of ``mjxgait demo`` if this entry is the demo (a small real run, about a
        minute on a CPU), else None.
      smoke: the overrides of the registry-wide smoke test (``tests/test_registry_smoke.py``): one
        iteration of the cheapest run that still builds everything (default ``{"iterations": 1}``).
    """

    name: str
    config: type
    build: Callable
    description: str
    preset: dict = dataclasses.field(default_factory=dict)
    demo: dict | None = None
    smoke: dict = dataclasses.field(default_factory=lambda: {"iterations": 1})


def build(entry: Entry, **overrides) -> Experiment:
    """The experiment of ``entry`` with config overrides, checked as :func:`get` checks them (what a
    study's arms use: a paper holds its own entries and needs no lookup of itself by name)."""
    name = entry.name
    fixed = sorted(k for k in entry.preset if k in overrides and overrides[k] != entry.preset[k])
    if fixed:
        raise ConfigError(f"experiment {name} fixes {', '.join(fixed)} "
                          f"({', '.join(f'{k}={entry.preset[k]!r}' for k in fixed)})")
    config = make_config(entry.config, {**overrides, **entry.preset})
    try:
        exp = entry.build(config)
    except (ValueError, KeyError) as e:  # a config the robot or gait cannot take (e.g. a walk shorter than one control period)
        raise ConfigError(f"{name}: {e}") from e
    # the checkpoint fingerprint then covers the whole config (robot, walk time, surface, ...)
    problem = dataclasses.replace(exp.problem, definition=f"{name}: {config!r}")
    return dataclasses.replace(exp, problem=problem)


# --- the built-in experiment: a robot of one's own ----------------------------------------------

#: keyframe counts the ``own`` experiment's ``gait=keyframe:K`` takes
KEYFRAME_COUNTS = tuple(range(2, 9))


def gait_choices() -> tuple[str, ...]:
    """The generic gaits of :mod:`mjxgait.gaits` by name: ``cpg:PATTERN`` (:func:`~mjxgait.gaits.cpg_gait`,
    a quadruped; patterns of :data:`~mjxgait.gaits.PATTERNS`) and ``keyframe:K``
    (:func:`~mjxgait.gaits.keyframe_gait`, any leg structure, K keyframes)."""
    from mjxgait.gaits import PATTERNS

    return tuple(f"cpg:{p}" for p in PATTERNS) + tuple(f"keyframe:{k}" for k in KEYFRAME_COUNTS)


def _is_mjcf_path(robot: str) -> bool:
    return robot.endswith(".xml") or os.path.isfile(robot)


@dataclasses.dataclass(frozen=True)
class OwnConfig(BaseConfig):
    """The ``own`` experiment: forward speed of a generic gait on any robot (an MJCF path, loaded
    by :func:`mjxgait.robots.from_mjcf`, or a shipped model's name), under the generic fall rule
    (:func:`walk_problem`), optimised by SPSO-2006 (:meth:`mjxgait.optim.PSO.spso2006`)."""

    duration: float = 4.0  # walk window, s (the rollout runs settle s longer)
    robot: str = param("aibo_ers7")  # an MJCF path (path/scene.xml) or a models/*.xml robot
    gait: str = param("cpg:trot", choices=gait_choices)  # cpg:trot|pace|bound|walk (a quadruped), keyframe:K
    swarm_size: int = param(16, ge=2)  # SPSO-2006 particles (evaluations per iteration)
    settle: float = param(fitness_lib.GENERIC_SETTLE_S, ge=0.0)  # s past the window the gait must not fall
    fall_tilt_deg: float = param(fitness_lib.GENERIC_FALL_TILT_DEG, gt=0.0, le=180.0)  # generic fall rule
    fall_height: float = param(fitness_lib.GENERIC_FALL_HEIGHT, gt=0.0, le=1.0)  # x the standing height

    def check(self) -> None:
        super().check()
        if not self.robot:
            raise ConfigError("OwnConfig.robot: give an MJCF path (--set robot=path/scene.xml) or a shipped robot")
        if _is_mjcf_path(self.robot):
            if not os.path.isfile(os.path.expanduser(self.robot)):
                raise ConfigError(f"OwnConfig.robot: no such MJCF file {self.robot}")
        elif self.robot not in robots.available():
            raise ConfigError(f"OwnConfig.robot must be an MJCF path or one of {robots.available()}, got {self.robot!r}")


def own_experiment(config: OwnConfig) -> Experiment:
    """The ``own`` experiment of ``config``: the robot (an MJCF path is recorded absolute, so a result
    folder rebuilds it from anywhere: ``mjxgait render``), the generic gait ``config.gait`` and
    :func:`walk_problem`'s forward speed under the generic fall rule."""
    from mjxgait import gaits, optim

    if _is_mjcf_path(config.robot):
        config = dataclasses.replace(config, robot=str(pathlib.Path(config.robot).expanduser().resolve()))
    robot = load_robot(config)
    kind, _, arg = config.gait.partition(":")
    gait = gaits.cpg_gait(robot, pattern=arg) if kind == "cpg" else gaits.keyframe_gait(robot, int(arg))
    simulator = gait.simulator(duration=config.duration, backend=config.backend, fall_tilt_deg=config.fall_tilt_deg,
                               fall_height=config.fall_height)  # the walk's fall rule for reports and videos too
    problem = walk_problem(gait.space, simulator, settle=config.settle, fall_tilt_deg=config.fall_tilt_deg,
                           fall_height=config.fall_height, trials=config.trials, name=f"own {config.gait}")
    return Experiment("own", config, problem, optim.PSO.spso2006(config.swarm_size), config.iterations, simulator,
                      fitness_label="forward speed (cm/s)", fitness_unit="cm/s",
                      report=functools.partial(gait_report, simulator))


#: The built-in experiment of a robot of one's own (registered by :mod:`mjxgait.registry`).
OWN_ENTRY = Entry("own", OwnConfig, own_experiment,
                  "a robot of one's own (--set robot=path/scene.xml) under a generic gait (--set gait=cpg:trot)",
                  smoke={"iterations": 1, "swarm_size": 2, "duration": 0.5, "settle": 0.2})
