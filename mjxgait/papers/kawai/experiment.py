"""Kawai et al., "Throwing Skill Optimization through Synchronization and Desynchronization of
Degree of Freedom" (RoboCup 2012): freeze-and-release search for a humanoid's two-hand throw.

What the paper fixes (§3-4): the VisiON 4G's four throwing DoFs (``models/vision4g_throw.xml``),
the 10-step throw whose parameters are the start timings ``t = (t_s, t_w, t_k)`` of shoulder,
waist and knee relative to the elbow, integers in [-5, +2] (:func:`.gait.throw_timing`); the score = distance from the toe to the ball's first landing point, mean of 2
trials (:func:`.fitness.throw_distance`); the optimizers, run offline on the exhaustive
512-point table (§4):

* hill climbing (§2.2): all 26 neighbours, move to the best, stop when none is better; points
  evaluated before are not counted (:class:`~mjxgait.optim.HillClimb`);
* the modified PSO (§2.2, §4): N = 8 particles drawn from a normal distribution around the initial
  value (variance 3), w = c_p = c_g = 0.5, v_max = k x_max with k = 0.25, stop when gbest is
  unchanged for 3 iterations (:func:`pso`); N = 20 as the larger swarm of §5.1;
* freeze and release (§2.1, Fig. 4): stage 1 all three timings tied (t_init), stage 2 releases one
  (shoulder, waist or knee: Fig. 6's three bars), stage 3 all free
  (:func:`~mjxgait.optim.freeze_and_release`).

Trial noise (not in the paper, which repeats real throws): each trial adds a servo calibration
offset ``N(0, noise_deg^2)`` to every servo target (``ctrl_offset``), drawn per trial.
"""

from __future__ import annotations

import dataclasses
import math

import chex
import jax
import jax.numpy as jnp
import numpy as np

from mjxgait import fitness as fitness_lib
from mjxgait import sim
from mjxgait.config import ConfigError
from mjxgait.experiment import Entry, Experiment, gait_problem, load_robot
from mjxgait.optim import PSO, HillClimb, freeze_and_release, wrappers
from mjxgait.optim import memory as mem_
from mjxgait.optim.base import Ask, check_composable
from mjxgait.papers.kawai import fitness, gait
from mjxgait.papers.kawai.config import KawaiConfig
from mjxgait.space import ParamSpace

NAMES = gait.THROW_NAMES
#: the paper's global optimum (§5.2, Fig. 7): (t_s, t_w, t_k) = (-1, -1, 1), 59 cm
PAPER_OPTIMUM = (-1.0, -1.0, 1.0)
PAPER_OPTIMUM_CM = 59.0
#: Fig. 6's release orders: which timing stage 2 frees (the other two stay tied), then all free
RELEASE_ORDERS = {"shoulder": (("t_s",), ("t_w",)), "waist": (("t_w",), ("t_s",)), "knee": (("t_k",), ("t_s",))}
METHODS = ("hc", "pso", "fr_hc", "fr_pso")
#: PSO initial swarms: "normal" (the proposed, modified PSO) and "uniform" (the existing PSO, §2.2)
PSO_STARTS = ("normal", "uniform")


def pso(variance: float = 3.0, swarm_size: int = 8, patience: int = 3, start: str = "normal"):
    """The PSO of §2.2/§4: w = c_p = c_g = 0.5, v_max = k x_max with k = 0.25, stop when gbest is
    unchanged for ``patience`` = 3 iterations. ``start``: ``"normal"`` — the *modified* (proposed)
    PSO, particles ~ N(x0, variance) around the run's warm start ``x0`` (per seed); ``"uniform"`` —
    the *existing* PSO, which "gives randomly the positions of initial particles" (§2.2): uniform in
    the box (a given ``x0``, §4's "randomly-selected initial parameters", is particle 0). The paper
    gives no initial velocity: zero."""
    if not (isinstance(variance, (int, float)) and math.isfinite(variance) and variance > 0):
        raise ValueError(f"kawai pso variance must be a positive number, got {variance!r}")
    if start not in PSO_STARTS:
        raise ValueError(f"kawai pso start must be one of {PSO_STARTS}, got {start!r}")
    inner = PSO(swarm_size=swarm_size, inertia=0.5, c1=0.5, c2=0.5, vmax_fraction=0.25, topology="full",
                init_velocity="zero", init_positions=start, init_std=math.sqrt(variance))
    return wrappers.with_patience(inner, patience)


@chex.dataclass(frozen=True)
class TimingMemoryState(wrappers.MemoryState):
    inner_mask: jax.Array  # (n,) bool, the inner optimizer's own mask of its last ask


@dataclasses.dataclass(frozen=True, eq=False)
class TimingMemory(wrappers.WithMemory):
    """:func:`~mjxgait.optim.wrappers.with_memory` keyed on the **integer timing** a candidate is
    thrown at: a PSO moves continuously and the space rounds (§4: "we do not count the evaluations
    of the parameters where the robot once searched"), so two positions that round to the same
    timing are one trial. Put outside :func:`~mjxgait.optim.freeze_and_release`, it sees the tied
    (mapped) candidates. A repeated timing is not counted but told to the inner optimizer as
    evaluated, with its first score, under the inner's own mask (a PSO skips the pbest update of a
    masked particle, which would change its path); on a table the path is the one without memory."""

    def init(self, key, space, params, x0=None) -> TimingMemoryState:
        st = super().init(key, space, params, x0)
        return TimingMemoryState(inner=st.inner, memory=st.memory, tol=st.tol,
                                 inner_mask=jnp.ones((self.inner.population_size,), bool))

    def ask(self, key, state, params):
        ask, inner = self.inner.ask(key, state.inner, params)
        mask = mem_.new_points(state.memory, jnp.round(ask.x), ask.mask, state.tol)
        return Ask(x=ask.x, mask=mask), state.replace(inner=inner, inner_mask=ask.mask)

    def tell(self, key, state, ask, fitness, params):
        memory, recalled = mem_.remember(state.memory, jnp.round(ask.x), jnp.asarray(fitness), ask.mask, state.tol)
        inner, metrics = self.inner.tell(key, state.inner, Ask(x=ask.x, mask=state.inner_mask), recalled, params)
        return state.replace(inner=inner, memory=memory), metrics

    def seen(self, state, x, params):
        return mem_.seen(state.memory, jnp.round(x), state.tol) | self.inner.seen(state.inner, x, params)


def timing_memory(inner, capacity: int = 1024) -> TimingMemory:
    """``inner`` counting each integer timing once (:class:`TimingMemory`)."""
    check_composable(inner)
    return TimingMemory(inner, capacity, 1e-6)


def optimizer(method: str = "hc", release: str = "shoulder", swarm_size: int = 8, memory: bool | None = None):
    """The optimizer of one Fig. 6 bar: ``method`` in :data:`METHODS` (plain or freeze-and-release
    hill climbing / PSO), ``release`` the timing stage 2 frees (:data:`RELEASE_ORDERS`). Plain
    ``"pso"`` is the existing PSO (uniform start, §2.2), ``"fr_pso"`` the modified one (normal start).

    ``memory``: count each timing once (§4 for HC: "we do not count the evaluations of the
    parameters where the robot once searched": HillClimb's own memory; PSO through :func:`timing_memory`
    around the whole optimizer, freeze and release included);
    ``False``: count every evaluation (HC without its visited-point memory; plain PSO); ``None``
    (default): HC with its memory, PSO without (the paper's own counting of each). On a
    deterministic table both follow the same path, so the two runs give both trial counts."""
    if method not in METHODS:
        raise ConfigError(f"kawai method must be one of {METHODS}, got {method!r}")
    if release not in RELEASE_ORDERS:
        raise ConfigError(f"kawai release must be one of {tuple(RELEASE_ORDERS)}, got {release!r}")
    if method.endswith("hc"):
        inner = HillClimb(dim=3, integer=True, memory=0 if memory is False else 1024)
    else:
        inner = pso(swarm_size=swarm_size, start="uniform" if method == "pso" else "normal")
    opt = freeze_and_release(inner, [NAMES], RELEASE_ORDERS[release], space=NAMES) if method.startswith("fr_") else inner
    return timing_memory(opt) if memory and not method.endswith("hc") else opt


def space() -> ParamSpace:
    """t = (t_s, t_w, t_k), integers in [-5, +2] (§4)."""
    return ParamSpace(NAMES, gait.THROW_LOWER, gait.THROW_UPPER, integer=NAMES,
                      units={n: "x 1/30 s" for n in NAMES})  # steps of 1/30 s after the elbow (§4)


def simulator(config: KawaiConfig) -> sim.Simulator:
    """The throw's simulator: ``config.world`` "as_built" (:func:`.gait.throw_timing`, release at
    ``config.release_open_deg``) or "identified" (the constants of ``identified.json`` through
    :func:`.gait.throw_command`, the hands' friction on the ball as a robot edit)."""
    if config.world == "identified":
        return _identified_simulator(config)
    r = load_robot(config)
    for n in ("grip",):
        if r.model.neq < 1 or r.model.equality(n).name != n:
            raise ValueError(f"{r.name}: the throw needs the weld equality {n!r} holding the ball")
    grip = float(r.default_pose[list(r.actuator_names).index("l_elbow")])
    delay = gait.opening_delay(r, config.release_open_deg)

    def controller(params, t):
        return gait.throw_timing(params, t, grip, delay)

    return sim.Simulator(r, controller, duration=config.duration, measures=[fitness_lib.ball_landing()],
                         backend=config.backend, n_params=3)


def _identified_simulator(config: KawaiConfig) -> sim.Simulator:
    from mjxgait.papers.kawai import world as identified

    w = identified.identified_world()
    r = identified.with_hand_friction(load_robot(config), w["hand_friction"])
    grip = float(r.default_pose[list(r.actuator_names).index("l_elbow")])
    vec = jnp.asarray(gait.world_vector({k: w[k] for k in gait.WORLD_FIELDS}), jnp.float32)

    def controller(params, t):
        return gait.throw_command(jnp.concatenate([params[:3], vec]), t, grip)

    return sim.Simulator(r, controller, duration=config.duration, measures=[fitness_lib.ball_landing()],
                         backend=config.backend, n_params=3)


def world_simulator(config: KawaiConfig) -> sim.Simulator:
    """A simulator whose parameter vector carries the world's constants after the timings (13,):
    :func:`.gait.throw_command`, so one batch throws many worlds
    (``scripts/identify_kawai.py``)."""
    r = load_robot(config)
    if r.model.neq < 1 or r.model.equality("grip").name != "grip":
        raise ValueError(f"{r.name}: the throw needs the weld equality 'grip' holding the ball")
    grip = float(r.default_pose[list(r.actuator_names).index("l_elbow")])

    def controller(params, t):
        return gait.throw_command(params, t, grip)

    return sim.Simulator(r, controller, duration=config.duration, measures=[fitness_lib.ball_landing()],
                         backend=config.backend, n_params=3 + len(gait.WORLD_FIELDS))


def problem(config: KawaiConfig, simulator_: sim.Simulator | None = None):
    """The live problem: every candidate thrown ``config.trials`` times with servo offset noise."""
    s = simulator_ or simulator(config)
    nu, std = s.robot.nu, float(np.deg2rad(config.noise_deg))

    def variants(key, n):
        return {"ctrl_offset": std * jax.random.normal(key, (n, nu), jnp.float32)}

    return gait_problem(space(), s, fitness.throw_distance, trials=config.trials,
                        sample_variants=variants if std > 0 else None, name="kawai_throw")


def report(simulator_: sim.Simulator, params_full) -> dict:
    """One noiseless throw of a timing: distance (cm), whether and when (s) the ball landed, and
    whether the robot fell (Kawai et al. score the throw "regardless of the posture after throwing")."""
    s = simulator_.rollout(jnp.asarray(params_full, jnp.float32)[None])
    m = np.asarray(s.measures["ball_landing"][0])
    return {"throw_distance_cm": float(fitness.throw_distance(s)[0]), "landed": bool(m[1] > 0.5),
            "landing_time_s": float(m[2]), "robot_fell": bool(s.fallen[0])}


def experiment(config: KawaiConfig) -> Experiment:
    s = simulator(config)
    return Experiment("kawai", config, problem(config, s),
                      optimizer(config.method, config.release, config.swarm_size), config.iterations, s,
                      fitness_label="throw distance (cm)", fitness_unit=fitness.UNIT,
                      report=lambda p: report(s, p))


ENTRY = Entry("kawai", KawaiConfig, experiment,
              "freeze-and-release throw timing on a VisiON 4G-class humanoid (Kawai et al. 2012)",
              smoke={"iterations": 1, "duration": 0.8})
"""The registry's entry (the paper never looks itself up by name)."""
