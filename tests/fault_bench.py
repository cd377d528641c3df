"""A benchmark experiment for the file-fault tests (tests/test_file_faults.py): PSO on a small
rastrigin, no physics, so a run compiles in a second; ``--module fault_bench`` registers it in a
subprocess (tests/ on PYTHONPATH)."""

import dataclasses

from mjxgait import experiments
from mjxgait.config import BaseConfig, param

NAME = "fault-bench"


@dataclasses.dataclass(frozen=True)
class FaultBenchConfig(BaseConfig):
    iterations: int = 4
    robot: str = "aibo_ers7"  # unused: a table problem
    swarm_size: int = param(4, ge=2)
    c1: float = param(1.5, ge=0.0)
    inertia: float = param(0.7, ge=0.0)


def _build(config):
    import mjxgait as mg

    problem = mg.benchmarks.rastrigin(3)
    opt = mg.optim.PSO(swarm_size=config.swarm_size, inertia=config.inertia, c1=config.c1, c2=1.5)
    return experiments.Experiment(NAME, config, problem, opt, config.iterations, fitness_label="negated rastrigin")


ENTRY = experiments.Entry(NAME, FaultBenchConfig, _build, "PSO on rastrigin (the file-fault tests)")
ENTRIES = (ENTRY,)
