"""Generic gait generators: pure JAX maps ``(params, t) -> joint targets`` for any robot.

* :mod:`.keyframes` — joint angles at K keyframes, interpolated in time and repeated as a cycle.

A paper's own gait lives in its package, ``mjxgait/papers/<paper>/gait.py``.
"""

from mjxgait.gaits import keyframes
from mjxgait.gaits.keyframes import catmull_rom_periodic, keyframe_angles

__all__ = ["catmull_rom_periodic", "keyframe_angles", "keyframes"]
