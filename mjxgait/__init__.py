"""mjxgait: gait and motor-skill optimisation with whole swarms evaluated at once in MuJoCo MJX.

The pipeline (see docs/optimizers.md)::

    ParamSpace -> Optimizer.ask -> x[n, D] -> Problem.evaluate(key, x) -> fitness[n] -> Optimizer.tell
                 (all inside one jitted lax.scan over iterations; run_seeds vmaps it over seeds)
"""

import ctypes.util as _ctypes_util
import os as _os

# headless rendering (viz.render_frames) through EGL unless the user chose; only where libEGL exists,
# since mujoco fails to import with MUJOCO_GL=egl and no EGL library
if "MUJOCO_GL" not in _os.environ and not _os.environ.get("DISPLAY") and _ctypes_util.find_library("EGL"):
    _os.environ["MUJOCO_GL"] = "egl"

from mjxgait import benchmarks, devices, optim
from mjxgait import experiments, fitness, gaits, kinematics, landscape, papers, robots, sim, study, terrain, viz
from mjxgait.config import ConfigError
from mjxgait.loop import History, Result, run, run_seeds, run_sweep
from mjxgait.problem import Problem
from mjxgait.space import ParamSpace

__version__ = "0.1.0"

__all__ = [
    "ConfigError", "History", "ParamSpace", "Problem", "Result", "benchmarks", "devices", "experiments", "fitness",
    "gaits", "kinematics", "landscape", "optim", "papers", "robots", "run", "run_seeds", "run_sweep", "sim", "study", "terrain", "viz",
]
