"""Per-problem measures of a rollout, added to :class:`mjxgait.sim.Summary` without editing the core.

A :class:`Measure` names the recorded channels it needs (built-in channels or MuJoCo sensors by
name, see :mod:`mjxgait.sim.channels`) and a pure reduce function
``reduce(channels: dict[name, (steps + 1, size)], dt) -> array`` over one rollout; ``dt`` is the
control period in s. Frames of a rollout that went unstable (NaN/Inf) are zeroed before the
reduction, and ``Summary.unstable`` says so. Results appear in ``Summary.measures[name]`` with the
candidate axes in front.

Examples: :func:`path_length` (distance travelled along a channel's path) and :func:`max_value`
(highest value of one channel component, e.g. the torso's or a ball's height).

The standard gait measures a reviewer checks first (:func:`gait_stats`: duty factor and swing
clearance per foot, foot slip while loaded, mechanical cost of transport) come from named channels
(:func:`gait_measure`, over the sensors of :func:`mjxgait.sim.channels.with_gait_sensors`), so both
backends compute them alike; :func:`walk_check` re-walks a reported best at twice its duration
with them, as every result folder records (``best.json["walk"]``).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Mapping

import jax
import jax.numpy as jnp
import numpy as np

Reduce = Callable[[Mapping[str, jax.Array], float], jax.Array]


@dataclasses.dataclass(frozen=True, eq=False)
class Measure:
    """A named reduction of recorded channels.

    Attributes:
      name: key in ``Summary.measures``.
      channels: channel names the reduction reads (recorded in addition to the built-in ones).
      reduce: ``reduce({channel: (steps + 1, size)}, dt) -> array`` for one rollout, pure JAX.
    """

    name: str
    channels: tuple[str, ...]
    reduce: Reduce

    def __post_init__(self):
        object.__setattr__(self, "channels", tuple(self.channels))


def path_length(channel: str = "torso_pos", name: str | None = None) -> Measure:
    """Length of the polyline through a position channel's samples, m: () per rollout."""
    return Measure(name or f"{channel}_path_length", (channel,),
                   lambda ch, dt: jnp.sum(jnp.linalg.norm(jnp.diff(ch[channel], axis=0), axis=-1)))


def max_value(channel: str = "torso_pos", component: int = 2, name: str | None = None) -> Measure:
    """Largest value of ``channel[:, component]`` over the rollout (default: the torso's height): ()."""
    return Measure(name or f"max_{channel}_{component}", (channel,),
                   lambda ch, dt: jnp.max(ch[channel][:, component]))


# --- the standard gait measures ------------------------------------------------------------------
#: the fields of :func:`gait_stats`, in the order :func:`gait_measure` packs them (F = feet)
GAIT_FIELDS = ("duty_factor", "swing_clearance_m", "slip_m", "slip_fraction", "travel_m",
               "cost_of_transport")
_PER_FOOT = ("duty_factor", "swing_clearance_m", "slip_m", "slip_fraction")
_MIN_TRAVEL_M = 1e-3  # travel below 1 mm counts as 1 mm in the ratios (a robot standing still)


def _swing_peak(height: jax.Array, swing: jax.Array) -> jax.Array:
    """Median over the swing phases (maximal runs of unloaded frames) of each phase's peak
    ``height``; 0 without a swing phase. ``height``, ``swing``: (T,) of one foot."""
    t = height.shape[0]
    start = swing & ~jnp.concatenate([jnp.zeros((1,), bool), swing[:-1]])
    seg = jnp.where(swing, jnp.cumsum(start), 0)  # phase id, 0 = loaded
    peak = jax.ops.segment_max(jnp.where(swing, height, -jnp.inf), seg, num_segments=t + 1)
    valid = (jnp.arange(t + 1) >= 1) & (jnp.arange(t + 1) <= jnp.sum(start))
    med = jnp.nanmedian(jnp.where(valid, peak, jnp.nan))
    return jnp.where(jnp.any(valid), med, 0.0)


def gait_stats(foot_pos: jax.Array, loaded: jax.Array, torso_pos: jax.Array, power: jax.Array, mass: float,
               gravity: float, dt: float) -> dict:
    """The standard gait measures of one walk (pure JAX), from frames ``t = 0 .. T``:

    * ``duty_factor`` (F,): fraction of frames 1..T in which the foot is loaded (touches something);
    * ``swing_clearance_m`` (F,): per swing phase (a run of unloaded frames) the foot's peak height
      above its loaded height (the median of its height over its loaded frames), median over the
      phases; 0 for a foot that never swings. A 0 mm-lift shuffle reads ~0;
    * ``slip_m`` (F,): horizontal distance the foot moves between consecutive frames in which it is
      loaded (a planted foot does not move: slip is 0); ``slip_fraction`` (F,) the same over the
      torso's travel;
    * ``travel_m`` (): the torso's net horizontal displacement, start to end;
    * ``cost_of_transport`` (): mechanical cost of transport, ``sum_t sum_a |f_a v_a| dt / (m g d)``
      (the absolute actuator power: positive and negative work both cost), d = travel.

    Args: ``foot_pos`` (T + 1, F, 3) m; ``loaded`` (T + 1, F) bool; ``torso_pos`` (T + 1, 3) m;
    ``power`` (T + 1,) W, the summed absolute actuator power at each frame; ``mass`` kg;
    ``gravity`` m/s^2; ``dt`` s between frames. Frame 0 (the start pose) only anchors positions.
    """
    foot_pos, loaded = jnp.asarray(foot_pos), jnp.asarray(loaded, bool)
    ld = loaded[1:]  # (T, F)
    duty = jnp.mean(ld.astype(jnp.float32), axis=0)
    z = foot_pos[:, :, 2]
    ground = jnp.nanmedian(jnp.where(loaded, z, jnp.nan), axis=0)
    ground = jnp.where(jnp.any(loaded, axis=0), ground, jnp.min(z, axis=0))
    height = (z - ground)[1:]  # (T, F)
    clearance = jax.vmap(_swing_peak, in_axes=(1, 1))(height, ~ld)
    step = jnp.linalg.norm(jnp.diff(foot_pos[:, :, :2], axis=0), axis=-1)  # (T, F)
    slip = jnp.sum(jnp.where(loaded[1:] & loaded[:-1], step, 0.0), axis=0)
    travel = jnp.linalg.norm(torso_pos[-1, :2] - torso_pos[0, :2])
    d = jnp.maximum(travel, _MIN_TRAVEL_M)
    cot = jnp.sum(jnp.asarray(power)[1:]) * dt / (mass * gravity * d)
    return {"duty_factor": duty, "swing_clearance_m": clearance, "slip_m": slip, "slip_fraction": slip / d,
            "travel_m": travel, "cost_of_transport": cot}


def gait_measure(robot, name: str = "gait") -> Measure:
    """A :class:`Measure` of :func:`gait_stats` from named channels: the sensors of
    :func:`mjxgait.sim.channels.with_gait_sensors` (``robot`` must have them), ``foot_contact`` (a
    foot is loaded where its contact count is > 0.5) and ``torso_pos``. Its value per rollout is
    the fields of :data:`GAIT_FIELDS` packed into one vector (4 F + 2,); :func:`unpack_gait` names them."""
    from mjxgait.sim import channels as channels_lib

    if not channels_lib.has_gait_sensors(robot):
        raise ValueError(f"{robot.name} lacks the gait sensors: use sim.channels.with_gait_sensors(robot)")
    names = channels_lib.gait_channels(robot)
    n_feet, nu = len(robot.foot_geoms), robot.model.nu
    feet, frc, vel = names[:n_feet], names[n_feet:n_feet + nu], names[n_feet + nu:]
    mass = float(np.sum(robot.model.body_mass))
    gravity = float(np.linalg.norm(robot.model.opt.gravity))

    def reduce(ch, dt):
        foot_pos = jnp.stack([ch[f] for f in feet], axis=1)
        force = jnp.concatenate([ch[f] for f in frc], -1)  # (T + 1, nu)
        velocity = jnp.concatenate([ch[v] for v in vel], -1)
        power = jnp.sum(jnp.abs(force * velocity), -1)
        s = gait_stats(foot_pos, ch["foot_contact"] > 0.5, ch["torso_pos"], power, mass, gravity, dt)
        return jnp.concatenate([jnp.ravel(s[k]) for k in GAIT_FIELDS])

    return Measure(name, ("foot_contact", "torso_pos") + names, reduce)


def unpack_gait(packed, foot_names) -> dict:
    """The packed vector of :func:`gait_measure` as ``{field: value}``: per-foot fields as
    ``{foot: value}``, the others as floats (plain Python numbers, for a JSON file)."""
    v = np.asarray(packed, np.float64).reshape(-1)
    f = len(foot_names)
    out, i = {}, 0
    for k in GAIT_FIELDS:
        if k in _PER_FOOT:
            out[k] = {str(n): float(x) for n, x in zip(foot_names, v[i:i + f])}
            i += f
        else:
            out[k] = float(v[i])
            i += 1
    return out


def walk_check(simulator, params_full, *, factor: float = 2.0) -> dict:
    """Walk one gait (a full parameter vector (P,)) alone and noise-free for ``factor`` x the
    simulator's duration, in one rollout, and describe the window (the first ``duration`` s, what
    the fitness saw) and the whole re-walk: ``{"window": {...}, "rewalk": {...}}``, each with
    ``duration_s``, ``fallen``, ``fall_time_s``, ``unstable``, ``max_tilt_deg`` (degrees),
    ``min_height_m`` and, where the robot can be rebuilt with the gait sensors, the
    :func:`gait_stats` fields (``gait``; feet named by their geoms). A gait that stands in its window
    and falls in the re-walk shows it here (``../shared/STUDY_RULES.md`` rule 6)."""
    import dataclasses

    from mjxgait.sim import channels as channels_lib

    robot, note = simulator.robot, None
    try:
        robot = channels_lib.with_gait_sensors(robot)
    except ValueError as e:  # a robot whose model was swapped in memory cannot be rebuilt
        note = f"no gait measures: {e}"
    measures = (gait_measure(robot),) if note is None else ()
    long = dataclasses.replace(simulator, robot=robot, duration=factor * simulator.duration, measures=measures)
    window = dataclasses.replace(long, duration=simulator.duration)
    fr = np.asarray(long.record(jnp.asarray(params_full, jnp.float32)[None]))[0]
    out = {}
    for label, sim_, frames in (("window", window, fr[:window.steps + 1]), ("rewalk", long, fr)):
        s = jax.jit(sim_.summarize)(jnp.asarray(frames))
        d = {"duration_s": float(s.duration), "fallen": bool(s.fallen), "fall_time_s": float(s.fall_time),
             "unstable": bool(s.unstable), "max_tilt_deg": float(s.max_tilt_deg),
             "min_height_m": float(s.min_height)}
        if note is None:
            d["gait"] = unpack_gait(s.measures["gait"], robot.foot_geoms)
        else:
            d["gait"] = note
        out[label] = d
    return out
