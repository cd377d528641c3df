"""Lima et al., "Optimization of a humanoid robot gait: multilocal optimization approach": stretched
simulated annealing on a 10-joint humanoid's keyframe gait (:mod:`.experiment`; x0 and its
keyframe reading in :mod:`.gait`; the study's budgets, arms and claims in :mod:`.study`, its folder read back
in :mod:`.records`, the paper's numbers and the notebook's tables in :mod:`.analysis`)."""

from mjxgait.papers.lima import analysis, config, fitness, gait, records, study, world
from mjxgait.papers.lima.config import LimaConfig
from mjxgait.papers.lima.experiment import ENTRY, experiment, space, ssa
from mjxgait.papers.lima.gait import JOINTS, KEYFRAMES, LIMA_COLUMNS, LIMA_X0, controller, names, x0
from mjxgait.papers.lima.analysis import PAPER_BEST, PAPER_F_X0, PAPER_ITERATIONS, PAPER_SECONDS
from mjxgait.papers.lima.study import BUDGETS, Budget

ENTRIES = (ENTRY,)

__all__ = ["BUDGETS", "Budget", "ENTRIES", "ENTRY", "JOINTS", "KEYFRAMES", "LIMA_COLUMNS", "LIMA_X0", "LimaConfig", "PAPER_BEST",
           "PAPER_F_X0", "PAPER_ITERATIONS", "PAPER_SECONDS", "analysis", "config", "controller", "experiment", "fitness", "gait",
           "names", "records", "space", "ssa", "study", "world", "x0"]
