"""Hornby et al. (2005), "Autonomous evolution of dynamic gaits with two quadruped robots", IEEE
Trans. Robotics 21(3): the steady-state EA on the Sony OPEN-R prototype and the ERS-110.

The paper fixes: the locomotion modules of Tables I/II (:func:`.gait.hornby_openr`,
:func:`.gait.hornby_ers110`; trot and pace as fixed patterns on the OPEN-R, Table III), the
trial of §II-C (7 s walk towards a strip, ending within 20 cm of the wall, score = v x s of eq. 2-5,
fall = 0, mean of 3 trials: :func:`.fitness.hornby_trial`), and the steady-state EA of §II-D
(:class:`mjxgait.optim.SteadyStateEA`: P = 30, initial fallers replaced).

Experiments (``mg.experiments.get``):

* ``hornby2005-openr-pace`` / ``hornby2005-openr-trot`` — §III, Fig. 4;
* ``hornby2005-ers110`` — §IV on the regular (office) carpet;
* ``hornby2005-ers110-obstructed`` — §IV on the carpet with six rods across the path
  (:func:`mjxgait.terrain.obstructed`);
* ``hornby2005-ers110-seeded`` — §IV's second run seeded by small perturbations of one good gait
  (default seed: Table II's best gait; ``exp.x0``), on the obstructed carpet.

An initial draw "stands" when its mean score is > 0 (``viable_min = 0``): the paper replaces gaits
that fall; a fall scores 0 in every trial, and so here does a gait that walks backwards or loses the
target (which the paper would have kept): a documented deviation, since the fitness is all the EA sees.
"""

from __future__ import annotations

import functools

import jax
import jax.numpy as jnp
import numpy as np

from mjxgait import fitness as fitness_lib
from mjxgait import robots, sim, terrain
from mjxgait.experiment import Entry, Experiment
from mjxgait.optim import SteadyStateEA
from mjxgait.papers.hornby2005 import fitness, gait
from mjxgait.papers.hornby2005.config import PRESETS, Hornby2005Config
from mjxgait.papers.hornby2005.gait import BEST_ERS110
from mjxgait.papers.hornby2005.fitness import walk_outcome, walk_stats
from mjxgait.problem import Problem
from mjxgait.space import ParamSpace


def space(gait_name: str) -> ParamSpace:
    """Table I (20) or Table II (21) parameters: the paper's initial ranges inside our bounds."""
    if gait_name.startswith("openr"):
        names = gait.HORNBY_OPENR_NAMES
        return ParamSpace(names, gait.HORNBY_OPENR_LOWER, gait.HORNBY_OPENR_UPPER,
                          gait.HORNBY_OPENR_INIT_LOWER, gait.HORNBY_OPENR_INIT_UPPER,
                          units={n: gait.HORNBY_UNITS[n] for n in names})
    names = gait.HORNBY_ERS110_NAMES
    return ParamSpace(names, gait.HORNBY_ERS110_LOWER, gait.HORNBY_ERS110_UPPER,
                      gait.HORNBY_ERS110_INIT_LOWER, gait.HORNBY_ERS110_INIT_UPPER,
                      units={n: gait.HORNBY_UNITS[n] for n in names})


def controller(robot: robots.Robot, gait_name: str, gain_dip: bool = True, reading: str = "plain") -> sim.Controller:
    """The locomotion module as a controller: OPEN-R -> :class:`~mjxgait.sim.Command` with the eq. 1
    gains (``gain_dip=False``: joint targets only, kp at the maximum, the stored runs' deviation);
    ERS-110 -> joint targets. ``reading``: a name of :data:`.gait.HORNBY_READINGS` (the module's
    unstated semantics; ``"plain"``: the stored runs')."""
    if reading not in gait.HORNBY_READINGS:
        raise ValueError(f"unknown hornby2005 reading {reading!r}; choose from {sorted(gait.HORNBY_READINGS)}")
    body, rd = gait.hornby_body(robot), gait.HORNBY_READINGS[reading][0]
    if gait_name.startswith("openr"):
        pattern = gait_name.split("-")[1]
        if not gain_dip:
            return lambda params, t: gait.hornby_openr(params, t, body, pattern, rd)[0]

        def control(params, t):
            ctrl, kp = gait.hornby_openr(params, t, body, pattern, rd)
            return sim.Command(ctrl=ctrl, gain=kp)

        return control
    return lambda params, t: gait.hornby_ers110(params, t, body, rd)


def robot_for(config: Hornby2005Config) -> robots.Robot:
    r = robots.load(config.robot)
    return terrain.obstructed(r, surface=config.surface) if config.obstructed else terrain.on_surface(r, config.surface)


def trial_variants(key: jax.Array, robot: robots.Robot, n: int, config: Hornby2005Config, variants=None) -> dict:
    """Per-trial variation of the walk itself (§II-C: "the same set of parameters can receive a
    moderately wide range of fitness scores", which is why the paper averages three trials and
    re-evaluates at age 4): every servo target of each of the ``n`` rollouts is offset by
    ``U(-servo_noise_deg, servo_noise_deg)`` for the whole trial (potentiometer and backlash
    scatter; an estimate) and the floor's sliding friction is scaled by ``U(1 - friction_jitter,
    1 + friction_jitter)`` (the patch of carpet walked on; an estimate). ``variants`` (rows of
    model fields, e.g. Table VI's surfaces and robots) are kept: the offsets add to their
    ``ctrl_offset``, the jitter multiplies their floor friction."""
    k_s, k_f = jax.random.split(key)
    out = dict(variants or {})
    m = robot.model
    off = jnp.deg2rad(config.servo_noise_deg) * jax.random.uniform(k_s, (n, m.nu), minval=-1.0, maxval=1.0)
    out["ctrl_offset"] = off + (out["ctrl_offset"] if "ctrl_offset" in out else 0.0)
    if config.friction_jitter > 0:
        fid = terrain.floor_id(m)
        fr = out.get("geom_friction", jnp.broadcast_to(jnp.asarray(m.geom_friction, jnp.float32), (n,) + m.geom_friction.shape))
        scale = jax.random.uniform(k_f, (n,), minval=1 - config.friction_jitter, maxval=1 + config.friction_jitter)
        out["geom_friction"] = jnp.asarray(fr, jnp.float32).at[:, fid, 0].multiply(scale)
    return out


def _trials(config: Hornby2005Config, simulator: sim.Simulator, key: jax.Array, summary) -> jax.Array:
    dt = simulator.robot.control_period * simulator.record_every
    n = summary.fallen.shape[0]
    k_d, k_t = jax.random.split(key)
    d_start = jax.random.uniform(k_d, (n,), minval=config.d_start_min_cm, maxval=config.d_start_max_cm)
    trial = lambda k, one, d0: fitness.hornby_trial(
        k, one, d_start_cm=d0, record_dt=dt, psd_noise_cm=config.psd_noise_cm,
        heading_noise_deg=config.heading_noise_deg, start_heading_deg=config.start_heading_deg,
        start_time=config.switch_s)
    return jax.vmap(trial)(jax.random.split(k_t, n), summary, d_start)


def trial_rollout(config: Hornby2005Config, simulator: sim.Simulator, key: jax.Array, params_full, variants=None):
    """The walks of n trials (:class:`mjxgait.sim.Summary`, leading axis n): each row of ``params_full``
    rolled out with its own :func:`trial_variants` drawn from ``key``."""
    params_full = jnp.asarray(params_full, jnp.float32)
    v = trial_variants(key, simulator.robot, params_full.shape[0], config, variants)
    return simulator.rollout(params_full, variants=v)


def trial_scores(config: Hornby2005Config, simulator: sim.Simulator, key: jax.Array, params_full: jax.Array,
                 variants=None) -> jax.Array:
    """(n,) trial scores (cm/min) of n full parameter vectors, one independent §II-C trial each: its
    own walk (:func:`trial_variants`), start distance ``U(d_start_min_cm, d_start_max_cm)``, centring
    error and measurement noise (:func:`.fitness.hornby_trial`)."""
    k_w, k_t = jax.random.split(key)
    return _trials(config, simulator, k_t, trial_rollout(config, simulator, k_w, params_full, variants))


def assess(config: Hornby2005Config, simulator: sim.Simulator, key: jax.Array, params_full, variants=None) -> dict:
    """One trial per row (:func:`trial_scores`' walk variation and noise): its trial score (cm/min),
    the forward speed of that walk after the switch (cm/min, no measurement noise), the heading change
    over the walk (deg), whether it fell, each paw's contact share ``foot_contact`` (n, 4) and the
    noiseless straightness of eq. 4 where a trial towards a strip ``d_start_max_cm`` straight ahead stops."""
    k_w, k_t = jax.random.split(key)
    s = trial_rollout(config, simulator, k_w, params_full, variants)
    out = walk_outcome(simulator, s, config.switch_s)
    out["score"] = np.asarray(_trials(config, simulator, k_t, s))
    out["foot_contact"] = np.asarray(s.foot_contact)  # (n, 4) share of control steps each paw touched something
    # noiseless straightness s(theta, d_stop) of eq. 4 where the trial stops (strip d_start_max ahead, centred)
    dt = simulator.robot.control_period * simulator.record_every
    geometry = lambda one: fitness.trial_geometry(one, config.d_start_max_cm, 0.0, record_dt=dt, start_time=config.switch_s)
    _, d_stop, _, theta = jax.vmap(geometry)(s)
    out["straightness"] = np.asarray(fitness.hornby_straightness(theta, d_stop))
    return out


def problem(config: Hornby2005Config, simulator: sim.Simulator, name: str) -> Problem:
    """Fitness = mean of ``config.trials`` §II-C trials (each its own walk, start distance and noise:
    :func:`trial_scores`) in one batched rollout of n x trials walks; falls and unstable simulations
    score 0."""
    sp = space(config.gait)
    trials = int(config.trials)

    def evaluate(key, x):
        n = x.shape[0]
        full = jnp.repeat(sp.expand(x), trials, axis=0)
        return jnp.mean(trial_scores(config, simulator, key, full).reshape(n, trials), axis=1)

    return Problem(sp, evaluate, invalid_fitness=fitness_lib.FALL_SCORE, name=name)


def optimizer(config: Hornby2005Config) -> SteadyStateEA:
    """§II-D's EA. With ``batch = 10`` about 3-4 parents a iteration reach age 4, so 6 re-evaluation
    slots (instead of the exact 20) rarely defer one and save 14 of 30 simulations per iteration.
    ``config.post_fill``: done after that many evaluations counted once the population stood (§III)."""
    slots = config.reeval_slots
    if slots is None:
        slots = 2 * config.batch if config.batch <= 3 else config.batch // 2 + 1
    return SteadyStateEA(population=config.population, batch=config.batch, viable_min=0.0, reeval_slots=slots,
                         post_fill_budget=config.post_fill)


def experiment(config: Hornby2005Config, name: str = "hornby2005") -> Experiment:
    r = robot_for(config)
    simulator = sim.Simulator(r, controller(r, config.gait, config.gain_dip, config.reading), duration=config.switch_s + config.duration,
                              backend=config.backend)
    x0 = BEST_ERS110 if config.seeded else None

    def report(p):
        walk = walk_stats(simulator, np.asarray(p, np.float32)[None], switch_s=config.switch_s)
        return {"fallen": bool(walk["fallen"][0]), "forward_speed_cm_min": float(walk["speed"][0]),
                "heading_change_deg": float(walk["heading_deg"][0])}

    return Experiment(name, config, problem(config, simulator, name.replace("-", "_")), optimizer(config),
                      config.iterations, simulator, fitness_label="score (cm/min)", fitness_unit=fitness.UNIT,
                      report=report, x0=x0)


ENTRIES = tuple(Entry(name, Hornby2005Config, functools.partial(experiment, name=name),
                      f"steady-state EA, {name.split('-', 1)[1]} (Hornby et al. 2005)", preset,
                      smoke={"iterations": 1, "duration": 0.5, "switch_s": 0.2, "trials": 1, "gain_dip": False})
                for name, preset in PRESETS.items())
ENTRY = {e.name: e for e in ENTRIES}
"""The registry's entries by name; the study builds from them (``build(ENTRY[name], ...)``), so the paper
never looks itself up in the registry."""
