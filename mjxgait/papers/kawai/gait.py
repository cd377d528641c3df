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
* elbows (roll) open from the grip to -30 deg over one step; at the same instant the weld "grip"
  that holds the ball is switched off (``Command.eq_active``), and the ball flies under physics.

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

SHOULDER = (np.deg2rad(200.0), np.deg2rad(70.0))
WAIST = (np.deg2rad(-20.0), np.deg2rad(30.0))
KNEE = (np.deg2rad(60.0), np.deg2rad(10.0))
ELBOW_OPEN = np.deg2rad(-30.0)


def _ramp(t, start_step, steps, a, b):
    s = jnp.clip((t - THROW_START - start_step * STEP) / (steps * STEP), 0.0, 1.0)
    return a + s * (b - a)


def release_time(t_s=None) -> float:
    """Time of the elbow opening (the ball's release), s."""
    del t_s
    return THROW_START + ELBOW_STEP * STEP


def throw_timing(params: jnp.ndarray, t: jnp.ndarray, elbow_grip: float) -> Command:
    """Servo targets and the grip switch at time ``t`` for timings ``params = (t_s, t_w, t_k)``
    (steps, rounded to integers as the paper's are).

    Args:
      params: (3,) start timings of shoulder, waist and knee relative to the elbow, steps.
      t: time, s.
      elbow_grip: the elbows' holding angle (rad, the model's start pose).

    Returns:
      ``Command(ctrl (11,), eq_active (1,))``: the weld ``grip`` is active until the elbow opens.
    """
    ts, tw, tk = (jnp.round(params[i]) for i in range(3))
    shoulder = _ramp(t, ELBOW_STEP + ts, MOVE_STEPS, *SHOULDER)
    waist = _ramp(t, ELBOW_STEP + tw, MOVE_STEPS, *WAIST)
    knee = _ramp(t, ELBOW_STEP + tk, MOVE_STEPS, *KNEE)
    elbow = _ramp(t, ELBOW_STEP, 1, elbow_grip, ELBOW_OPEN)
    hip = -knee / 2
    ctrl = jnp.stack([shoulder, shoulder, elbow, elbow, waist, hip, knee, hip, hip, knee, hip])
    holding = t < release_time()
    return Command(ctrl=ctrl.astype(jnp.float32), eq_active=jnp.reshape(holding, (1,)))
