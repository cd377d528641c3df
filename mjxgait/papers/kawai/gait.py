"""The overhead two-hand throw of Kawai et al. (RoboCup 2012), §3-4 and Fig. 4: start timings.

"It takes 10 steps to execute throwing motion, where 1 step is 1/30 sec. The range of exploration
is set to [-5, +2] based on start timing of the elbow" (§4). The parameters are the start timings
``t = (t_s, t_w, t_k)`` of the shoulder, waist and knee motions relative to the elbow's (Fig. 4),
integers in [-5, +2]; the elbow's opening releases the ball.

The paper gives the timings, not the joint trajectories; ours (documented choices):

* the motion starts at ``THROW_START`` s (after the robot has settled in the start pose); the
  elbow opens at step ``ELBOW_STEP = 5`` of the 10 (so every start ``5 + t`` lies in steps 0-7
  and every motion ends by step 10);
* each DoF ramps its servo target linearly from the start pose to the end pose over
  ``MOVE_STEPS = 3`` steps (100 ms); the servos' speed limit (models/README.md) shapes the real
  motion;
* shoulders (both, pitch) 200 deg -> 70 deg: from overhead-and-behind to forward;
* waist (pitch) -20 deg -> +30 deg: from leaning back to leaning forward ("more force by the
  reaction", §3);
* knees: the knee DoF bends both legs by ``k`` (hip = ankle = -k/2, knee = k: six motors, one
  command, the feet stay flat), 60 deg -> 10 deg: "stretching the both knees" (§3);
* elbows (roll) open from the grip to -30 deg over one step (the command; the servo takes about
  85 ms to get there);
* the release is a **hand opening** (issue 25): the weld "grip" that holds the ball is switched off
  (``Command.eq_active``) once the hands have opened past a threshold, ``open_deg`` of elbow roll
  beyond the grip angle; then the ball flies under physics. The controller is open loop, so the
  threshold is turned into its delay after the elbow command by :func:`opening_delay` (a native
  MuJoCo step response of the model's elbow servo, the same in every throw to one control period:
  ``tests/test_kawai.py``). The paper gives no release instant (its text has no timing figure with
  numbers; Fig. 4 only defines the parameters), so the threshold is ours:
  :data:`RELEASE_OPEN_DEG` = 10 deg, the opening at which the hand spheres' gap exceeds the ball's
  diameter by one hand radius (the hands no longer hold it); ``notebooks/kawai.ipynb`` gives the
  sensitivity of the landscape to it (0 deg = the release at the command itself, the model before
  issue 25).

The controller returns a :class:`~mjxgait.sim.Command` in the actuator order of
``models/vision4g_throw.xml``: l_shoulder, r_shoulder, l_elbow, r_elbow, waist, l_hip, l_knee,
l_ankle, r_hip, r_knee, r_ankle.
"""

from __future__ import annotations

import jax.numpy as jnp
import numpy as np

from mjxgait.sim.commands import Command

THROW_NAMES = ("t_s", "t_w", "t_k")
THROW_LOWER = (-5.0, -5.0, -5.0)
THROW_UPPER = (2.0, 2.0, 2.0)
STEP = 1.0 / 30.0  # s, one motion step (§4)
STEPS = 10  # the motion's length in steps (§4)
ELBOW_STEP = 5  # the elbow (release) starts at this step
MOVE_STEPS = 3  # each DoF's target ramp, steps
THROW_START = 0.2  # s, the motion begins after this settling time
RELEASE_OPEN_DEG = 10.0  # deg of elbow opening beyond the grip at which the hands let the ball go (estimate)

SHOULDER = (np.deg2rad(200.0), np.deg2rad(70.0))
WAIST = (np.deg2rad(-20.0), np.deg2rad(30.0))
KNEE = (np.deg2rad(60.0), np.deg2rad(10.0))
ELBOW_OPEN = np.deg2rad(-30.0)


def _ramp(t, start_step, steps, a, b):
    s = jnp.clip((t - THROW_START - start_step * STEP) / (steps * STEP), 0.0, 1.0)
    return a + s * (b - a)


def release_time(delay: float = 0.0) -> float:
    """Time of the ball's release, s: the elbow command (step :data:`ELBOW_STEP`) plus ``delay``
    (the hands' opening time, :func:`opening_delay`)."""
    if not (np.isfinite(delay) and delay >= 0.0):
        raise ValueError(f"kawai release delay must be a finite number >= 0 s, got {delay!r}")
    return THROW_START + ELBOW_STEP * STEP + float(delay)


def opening_delay(robot, open_deg: float = RELEASE_OPEN_DEG) -> float:
    """The time (s) from the elbow command until the left elbow has opened ``open_deg`` beyond the
    grip angle, from a native MuJoCo step response of ``robot`` (start pose, every other servo
    held, the weld holding the ball): the first control instant at which it has (the grip switch
    acts once per control period). ``open_deg = 0``: no delay (the release at the command)."""
    import mujoco

    if not (np.isfinite(open_deg) and 0.0 <= open_deg <= 55.0):
        raise ValueError(f"kawai release open_deg must be in [0, 55] deg (the elbow opens 55.8 deg), got {open_deg!r}")
    if open_deg == 0.0:
        return 0.0
    m = robot.model
    d = mujoco.MjData(m)
    d.qpos[:] = robot.qpos0
    el = m.jnt_qposadr[m.joint("l_elbow").id]
    i_el = list(robot.actuator_names).index("l_elbow")
    grip = float(robot.default_pose[i_el])
    dt = robot.control_period
    sub = int(round(dt / m.opt.timestep))
    t0 = release_time()
    for k in range(int(round(0.6 / dt))):
        t = k * dt
        ctrl = np.array(robot.default_pose, np.float64)
        opened = float(np.clip((t - t0) / STEP, 0.0, 1.0))
        ctrl[i_el] = ctrl[list(robot.actuator_names).index("r_elbow")] = grip + opened * (ELBOW_OPEN - grip)
        d.ctrl[:] = ctrl
        for _ in range(sub):
            mujoco.mj_step(m, d)
        if t + dt > t0 and grip - d.qpos[el] >= np.deg2rad(open_deg):
            return round(t + dt - t0, 6)
    raise ValueError(f"{robot.name}: the elbow did not open {open_deg} deg within 0.6 s")


def throw_timing(params: jnp.ndarray, t: jnp.ndarray, elbow_grip: float, release_delay: float = 0.0) -> Command:
    """Servo targets and the grip switch at time ``t`` for timings ``params = (t_s, t_w, t_k)``
    (steps, rounded to integers as the paper's are).

    Args:
      params: (3,) start timings of shoulder, waist and knee relative to the elbow, steps.
      t: time, s.
      elbow_grip: the elbows' holding angle (rad, the model's start pose).
      release_delay: s from the elbow command to the release (the hands' opening, :func:`opening_delay`).

    Returns:
      ``Command(ctrl (11,), eq_active (1,))``: the weld ``grip`` is active until the release.
    """
    ts, tw, tk = (jnp.round(params[i]) for i in range(3))
    shoulder = _ramp(t, ELBOW_STEP + ts, MOVE_STEPS, *SHOULDER)
    waist = _ramp(t, ELBOW_STEP + tw, MOVE_STEPS, *WAIST)
    knee = _ramp(t, ELBOW_STEP + tk, MOVE_STEPS, *KNEE)
    elbow = _ramp(t, ELBOW_STEP, 1, elbow_grip, ELBOW_OPEN)
    hip = -knee / 2
    ctrl = jnp.stack([shoulder, shoulder, elbow, elbow, waist, hip, knee, hip, hip, knee, hip])
    holding = t < release_time(release_delay)
    return Command(ctrl=ctrl.astype(jnp.float32), eq_active=jnp.reshape(holding, (1,)))


#: The throw's unknown constants (the paper prints none of them), in the order of a world vector
#: (:func:`throw_command`): the release delay after the elbow command (s); each DoF's motor dead time
#: (steps of 1/30 s, shoulder / waist / knee, relative to the elbow's); each DoF's ramp length
#: (steps); the end angles of shoulder, waist and knee (deg). ``scripts/identify_kawai.py``
#: identifies them from Fig. 5/6 (``identified.json`` beside this module).
WORLD_FIELDS = ("release_delay_s", "delay_s", "delay_w", "delay_k", "ramp_s", "ramp_w", "ramp_k",
                "shoulder_end_deg", "waist_end_deg", "knee_end_deg")
#: the world as built before identification (issue 25): release 10 deg open (its delay is the elbow
#: servo's, :func:`opening_delay`: 29.3 ms on the shipped model), no dead time, 3-step ramps, the end
#: angles of the module docstring
AS_BUILT = {"release_delay_s": 0.0293, "delay_s": 0.0, "delay_w": 0.0, "delay_k": 0.0, "ramp_s": float(MOVE_STEPS),
            "ramp_w": float(MOVE_STEPS), "ramp_k": float(MOVE_STEPS), "shoulder_end_deg": 70.0, "waist_end_deg": 30.0,
            "knee_end_deg": 10.0}
#: plausible bounds of each constant (estimates for a kid-size hobby-servo humanoid, not data sheets:
#: the VisiON 4G's servo data are not published with the paper): the hands open within 150 ms of the
#: command (the elbow servo needs ~85 ms to open fully, models/README.md); a servo's dead time up to
#: 2 steps (67 ms, command latency of a serial servo bus at 30 Hz); a ramp of 2-5 steps (the servos'
#: speed limit, 12 rad/s no-load, covers 130 deg in ~190 ms); end angles within the joints' ranges
WORLD_BOUNDS = {"release_delay_s": (0.0, 0.15), "delay_s": (0.0, 2.0), "delay_w": (0.0, 2.0), "delay_k": (0.0, 2.0),
                "ramp_s": (2.0, 5.0), "ramp_w": (2.0, 5.0), "ramp_k": (2.0, 5.0), "shoulder_end_deg": (40.0, 110.0),
                "waist_end_deg": (-10.0, 40.0), "knee_end_deg": (0.0, 50.0)}


def world_vector(world: dict) -> np.ndarray:
    """A world's constants (a dict over :data:`WORLD_FIELDS`, missing ones :data:`AS_BUILT`) as the
    (10,) vector :func:`throw_command` reads after the three timings; refuses values outside
    :data:`WORLD_BOUNDS` (a ramp must stay >= 1 step, a delay >= 0)."""
    unknown = set(world) - set(WORLD_FIELDS)
    if unknown:
        raise ValueError(f"kawai world has unknown constants {sorted(unknown)}; known: {WORLD_FIELDS}")
    v = np.array([float(world.get(k, AS_BUILT[k])) for k in WORLD_FIELDS])
    for k, x in zip(WORLD_FIELDS, v):
        lo, hi = WORLD_BOUNDS[k]
        if not (np.isfinite(x) and lo - 1e-9 <= x <= hi + 1e-9):
            raise ValueError(f"kawai world constant {k} = {x!r} is outside its plausible bounds [{lo}, {hi}]")
    return v


def throw_command(params: jnp.ndarray, t: jnp.ndarray, elbow_grip: float) -> Command:
    """:func:`throw_timing` with the world's constants in the parameter vector: ``params`` (13,) =
    the timings (t_s, t_w, t_k) (rounded) then a :func:`world_vector`. DoF ``j`` starts its ramp at
    step ``ELBOW_STEP + t_j + delay_j`` and takes ``ramp_j`` steps to its end angle; the elbow opens
    over one step at ``ELBOW_STEP``; the grip lets go ``release_delay_s`` after the elbow command.
    One batch may hold many worlds (the identification's batched search)."""
    ts, tw, tk = (jnp.round(params[i]) for i in range(3))
    rel, ds, dw, dk, rs, rw, rk, se, we, ke = (params[3 + i] for i in range(len(WORLD_FIELDS)))
    shoulder = _ramp(t, ELBOW_STEP + ts + ds, rs, SHOULDER[0], jnp.deg2rad(se))
    waist = _ramp(t, ELBOW_STEP + tw + dw, rw, WAIST[0], jnp.deg2rad(we))
    knee = _ramp(t, ELBOW_STEP + tk + dk, rk, KNEE[0], jnp.deg2rad(ke))
    elbow = _ramp(t, ELBOW_STEP, 1, elbow_grip, ELBOW_OPEN)
    hip = -knee / 2
    ctrl = jnp.stack([shoulder, shoulder, elbow, elbow, waist, hip, knee, hip, hip, knee, hip])
    holding = t < THROW_START + ELBOW_STEP * STEP + rel
    return Command(ctrl=ctrl.astype(jnp.float32), eq_active=jnp.reshape(holding, (1,)))
