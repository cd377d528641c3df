"""The study layer: every paper's arms, budgets, statistics and claims over standard result folders.

* :mod:`.arms` — an :class:`Arm` is data (experiment, overrides, optimizer params, seeds); :func:`run`
  writes one result folder per arm, fused where only optimizer params differ, resumable after any cut;
  a :class:`Step` is a part that is no optimizer run (a landscape, offline runs on tables), its arrays in a folder;
* :mod:`.budget` — a study's budgets as checked presets of one config dataclass;
* :mod:`.stats` — every test and interval once (Wilcoxon, Mann-Whitney, bootstrap and order-statistic
  CIs, equivalence, power and seed counts), ties as ties;
* :mod:`.claims` — a :class:`Claim` with its world checks and test, judged into a :class:`Verdict`
  (holds / fails / inconclusive / not testable);
* :mod:`.paper` — a paper's :class:`Study` record and the studies that exist (``mjxgait study``);
* :mod:`.comparison` — every method on every problem at equal budgets (``mjxgait compare``), seed statistics
  of result folders;
* :mod:`.runs_file` — the ``.npz`` runs files of the studies not yet on result folders.

The rules it implements are the project's study rules (docs/studies.md, "Studies and claims").
"""

from mjxgait.study import arms, budget, claims, comparison, paper, runs_file, stats
from mjxgait.study.arms import Arm, ArmRun, Step, StepRun, StudyRun, load, run
from mjxgait.study.budget import StudyBudget, lookup, presets
from mjxgait.study.claims import Claim, Verdict, judge, markdown, not_testable
from mjxgait.study.comparison import (best_at_budget, compare, comparison_markdown, default_methods,
                                      evaluations_to_reach, paired_tests, plot_comparison, seed_statistics,
                                      write_table)
from mjxgait.study.paper import Study, studies

__all__ = ["Arm", "ArmRun", "Claim", "Step", "StepRun", "Study", "StudyBudget", "StudyRun", "Verdict", "arms", "best_at_budget", "budget",
           "claims", "compare", "comparison", "comparison_markdown", "default_methods", "evaluations_to_reach",
           "judge", "load", "lookup", "markdown", "not_testable", "paired_tests", "paper", "plot_comparison",
           "presets", "run", "runs_file", "seed_statistics", "stats", "studies", "write_table"]
