"""The paper reproductions, one package each, found by :mod:`mjxgait.registry`:

* ``rong2009`` — Rong et al. (2009), adaptive PSO for an Aibo ERS-7 trot;
* ``niehaus2007`` — Niehaus et al. (2007), SPSO-2006 for a Kondo KHR-1 humanoid walk;
* ``hornby2005`` — Hornby et al. (2005), the steady-state EA on the Sony OPEN-R prototype and ERS-110
  (five experiments: ``hornby2005-openr-pace``, ``-openr-trot``, ``-ers110``, ``-ers110-obstructed``,
  ``-ers110-seeded``);
* ``lima`` — Lima et al., stretched simulated annealing on a 10-joint humanoid;
* ``kawai`` — Kawai et al. (RoboCup 2012), freeze-and-release search for a two-hand throw.

Each package holds ``config.py`` (its config dataclass), ``gait.py``, ``fitness.py``,
``experiment.py`` (builds the :class:`mjxgait.experiment.Experiment`) and ``study.py`` (the
paper's studies: budgets, statistics, verdicts), and its ``__init__`` defines ``ENTRIES`` (a tuple of
:class:`mjxgait.experiment.Entry`). A new paper is one new package here plus its MJCF in ``models/``.
"""

import importlib as _importlib


def __getattr__(name: str):
    """``mjxgait.papers.rong2009`` without an explicit import (each package is imported on first use)."""
    try:
        return _importlib.import_module(f"{__name__}.{name}")
    except ModuleNotFoundError:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}") from None
