"""Generic gait generators: pure JAX maps ``(params, t) -> joint targets`` for any robot.

* :mod:`.keyframes` — joint angles at K keyframes, interpolated in time and repeated as a cycle.
* :mod:`.generic` — gaits for any leg structure :func:`mjxgait.robots.from_mjcf` finds:
  :func:`cpg_gait` (phase oscillators in a trot, pace, bound or walk, any quadruped) and
  :func:`keyframe_gait` (keyframes of the leg joints, any humanoid), each a :class:`Gait` with a
  ``space`` from the joint ranges and a ``controller``.

A paper's own gait lives in its package, ``mjxgait/papers/<paper>/gait.py``.
"""

from mjxgait.gaits import generic, keyframes
from mjxgait.gaits.generic import PATTERNS, Gait, cpg_gait, joint_signs, keyframe_gait
from mjxgait.gaits.keyframes import catmull_rom_periodic, keyframe_angles

__all__ = ["PATTERNS", "Gait", "catmull_rom_periodic", "cpg_gait", "generic", "joint_signs", "keyframe_angles",
           "keyframe_gait", "keyframes"]
