"""The hornby2005 studies: the paper's numbers, Table VI's surface x robot variants, and walk
statistics of given gaits."""

from __future__ import annotations

import jax
import jax.numpy as jnp
import numpy as np

from mjxgait import robots, sim, terrain

#: Paper numbers, cm/min: §III and Table VI (evolved on regular / obstructed carpet).
PAPER = {
    "openr_pace_cm_min": 1020.0, "openr_trot_cm_min": 650.0, "hand_crawl_cm_min": (500.0, 600.0),
    "openr_pace_initial_draws": 84, "ers110_seeded_cm_min": 900.0,
    "table6": {"office_carpet": (387.0, 600.0), "robocup_carpet": (369.0, 598.0), "tatami": (369.0, 576.0),
               "wood": (387.0, 443.0)},
}


SURFACES = ("office_carpet", "robocup_carpet", "tatami", "wood")  # Table VI columns


BODY_LENGTH_CM = {"sony_openr": 25.0, "sony_ers110": 27.0}  # models/README.md (OPEN-R: 1020 cm/min = 40 bl/min)


def table6_variants(robot: robots.Robot, key: jax.Array, n_robots: int = 3) -> tuple[dict, list]:
    """Model-field variants for Table VI: every surface of :data:`SURFACES` x ``n_robots`` robot variants
    (:func:`mjxgait.terrain.sample_variants`), rows surface-major; and the row labels."""
    surf = terrain.surface_variants(robot, [s for s in SURFACES for _ in range(n_robots)])
    rv = terrain.sample_variants(key, robot, n_robots)
    rv = jax.tree.map(lambda a: jnp.tile(a, (len(SURFACES),) + (1,) * (a.ndim - 1)), rv)
    labels = [(s, i) for s in SURFACES for i in range(n_robots)]
    return {**surf, **rv}, labels


def speed_cm_min(simulator: sim.Simulator, params_full, variants=None, switch_s: float = 0.0) -> np.ndarray:
    """Forward speed (cm/min) of gaits along the start heading, from ``switch_s`` s (the end of the
    gait switch) to the end of the walk; falls count 0."""
    return walk_stats(simulator, params_full, variants, switch_s)["speed"]


def walk_stats(simulator: sim.Simulator, params_full, variants=None, switch_s: float = 0.0) -> dict:
    """One noiseless rollout per gait: forward speed (cm/min) after ``switch_s``, heading change (deg)
    over the walk, fallen."""
    return walk_outcome(simulator, simulator.rollout(jnp.asarray(params_full, jnp.float32), variants=variants), switch_s)


def walk_outcome(simulator, s, switch_s):
    """Forward speed (cm/min) after ``switch_s``, heading change (deg) and fallen of rolled-out
    summaries ``s`` (a fall or a blown-up simulation counts speed 0)."""
    dt = simulator.robot.control_period * simulator.record_every
    i0 = int(round(switch_s / dt))
    yaw = s.start_yaw
    head = jnp.stack([jnp.cos(yaw), jnp.sin(yaw)], axis=-1)
    d = jnp.sum((s.final_xyz[:, :2] - s.torso_xyz[:, i0, :2]) * head, axis=-1)
    speed = 60.0 * 100.0 * d / (s.duration - i0 * dt)
    bad = s.fallen | s.unstable
    return {"speed": np.asarray(jnp.where(bad, 0.0, speed)),
            "heading_deg": np.rad2deg(np.asarray(s.torso_rpy[:, -1, 2] - s.start_yaw)),
            "fallen": np.asarray(bad)}
