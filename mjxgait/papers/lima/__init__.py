"""Lima et al., "Optimization of a humanoid robot gait: multilocal optimization approach": stretched
simulated annealing on a 10-joint humanoid's keyframe gait (:mod:`.experiment`; x0 and its
keyframe reading in :mod:`.gait`; the paper's numbers and the notebook's study in :mod:`.study`)."""

from mjxgait.papers.lima import config, fitness, gait, study, world
from mjxgait.papers.lima.config import LimaConfig
from mjxgait.papers.lima.experiment import ENTRY, experiment, space, ssa
from mjxgait.papers.lima.gait import JOINTS, KEYFRAMES, LIMA_COLUMNS, LIMA_X0, controller, names, x0
from mjxgait.papers.lima.study import BUDGETS, PAPER_BEST, PAPER_F_X0, PAPER_ITERATIONS, PAPER_SECONDS, Budget

ENTRIES = (ENTRY,)

__all__ = ["BUDGETS", "Budget", "ENTRIES", "ENTRY", "JOINTS", "KEYFRAMES", "LIMA_COLUMNS", "LIMA_X0", "LimaConfig", "PAPER_BEST",
           "PAPER_F_X0", "PAPER_ITERATIONS", "PAPER_SECONDS", "config", "controller", "experiment", "fitness", "gait",
           "names", "space", "ssa", "study", "world", "x0"]
