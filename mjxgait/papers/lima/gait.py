"""The lima gait: the paper's printed x0 (eq. 3) read as a keyframe cycle for 10 joints
(:func:`mjxgait.gaits.keyframes.keyframe_angles`).

The paper's printed ``x0`` (eq. 3) is :data:`LIMA_X0`: 11 rows (time instants) of 10 values
(joints). The text calls the rows joints and the columns instants, but there are 10 joints and 11
rows; the values only make sense the other way round (see :data:`LIMA_COLUMNS`). Row 0 is the
start pose (every roll joint 0, both legs in the same crouch), rows 1-10 the 10 keyframes of the
cycle: ``D = 100``, search index ``10 k + c`` = keyframe ``k`` (row ``k + 1``), paper column ``c``.
"""

from __future__ import annotations

import jax
import jax.numpy as jnp
import numpy as np

from mjxgait import robots, sim
from mjxgait.gaits import keyframes as kf

KEYFRAMES, JOINTS = 10, 10

#: Lima et al. eq. 3, as printed (degrees): 11 time instants (rows) x 10 joints (columns).
LIMA_X0 = np.array([
    [-26, 15, 0, -25, 15, 0, 10, 0, 10, 0],
    [-26, 15, -10, -55, 25, -10, 10, 10, 35, 10],
    [-26, 15, -10, -30, -10, -10, 10, 10, 45, 10],
    [-26, 25, 10, -30, 0, 10, 10, -10, 45, -10],
    [-40, 40, 10, -15, 5, 10, 15, -10, 25, -10],
    [-55, 25, 10, -15, 5, 10, 45, -10, 25, -10],
    [-30, -10, 10, -15, 5, 10, 45, -10, 15, -10],
    [-30, -10, 10, -40, 30, 10, 45, -10, 15, -10],
    [-30, -5, -10, -40, 30, -10, 40, 10, 15, 10],
    [-30, 0, -10, -45, 33, -10, 35, 10, 20, 10],
    [-30, 0, -10, -55, 10, -10, 35, 10, 50, 10],
], dtype=np.float64)
LIMA_X0.setflags(write=False)


#: The joint of each printed column (the paper does not label them). Identified with native MuJoCo
#: rollouts (``scripts/identify_lima.py``, models/README.md "lima") and read off the numbers:
#:
#: * columns 0 and 3 only ever bend one way (-55 ... -15) and in row 0 equal minus the sum of two
#:   others (-26 ~ -(15 + 10)): the knees; columns (0, 1, 6) and (3, 4, 8) are the two legs' pitch
#:   joints (their sums, the foot's pitch relative to the torso, are 5-15 degrees: a forward lean);
#: * the roll columns come in pairs of opposite sign, 7 = -2 and 9 = -5 (hip roll r, ankle roll -r:
#:   the foot stays flat), with 2 = 5 (both legs sway together);
#: * **per leg the lower chain comes first**: (knee, ankle pitch, ankle roll) for leg A, then leg
#:   B, then the hips (pitch, roll) of A and B. Read this way each leg swings *forward* while its
#:   knee is bent (A in rows 4-6: the ankle moves from 0.16 thigh lengths behind the hip to 0.97
#:   ahead) and moves backward while it carries the robot (rows 7-10, 1-3): a forward walk. The
#:   committed reading (hip pitch in columns 1 / 4) swings each lifted leg *backwards* (a backward
#:   walk that fell forward after 1-2 s); under it keyframe row 3 tips over in every geometry of
#:   the identification's bounds, under this one every keyframe stands (models/README.md);
#: * a positive ankle roll coincides with leg A's swing, so it must shift the weight onto leg B:
#:   with the roll axes along +x that makes A the right leg. (Which of the two roll columns is the
#:   hip and which the ankle cannot be told apart: hip r / ankle -r read the other way round is
#:   this gait mirrored left-right, which simulates identically.)
#:
#: With these signs (pitch axes along -y: positive hip pitch = thigh forward, negative knee = shank
#: backward) x0 is a crouched walk leaning 5-15 degrees forward that walks forward without falling
#: on the identified MIPSD-like model (tests/test_lima.py).
LIMA_COLUMNS = (
    "right_knee", "right_ankle_pitch", "right_ankle_roll",
    "left_knee", "left_ankle_pitch", "left_ankle_roll",
    "right_hip_pitch", "right_hip_roll",
    "left_hip_pitch", "left_hip_roll",
)


def names() -> tuple[str, ...]:
    """The 100 search coordinates: ``k{keyframe}_{joint}`` in row-major order of eq. 3 rows 1-10."""
    return tuple(f"k{k}_{j}" for k in range(KEYFRAMES) for j in LIMA_COLUMNS)


def x0() -> np.ndarray:
    """(100,) the paper's x0 (eq. 3 rows 1-10, row-major), degrees."""
    return np.asarray(LIMA_X0[1:], np.float32).reshape(-1)


def controller(robot: robots.Robot, interval: float) -> sim.Controller:
    """Search vector (100,) degrees -> servo targets (rad) in actuator order: start pose (eq. 3
    row 0), then the periodic Catmull-Rom cycle through the 10 keyframes."""
    perm = np.array([LIMA_COLUMNS.index(j) for j in robot.joint_names])
    start = jnp.asarray(np.deg2rad(LIMA_X0[0, perm]), jnp.float32)

    def control(params: jax.Array, t: jax.Array) -> jax.Array:
        keys = jnp.deg2rad(params.reshape(KEYFRAMES, JOINTS)[:, perm])
        return kf.keyframe_angles(keys, t, interval, start)

    return control
