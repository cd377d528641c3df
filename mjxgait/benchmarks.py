"""Benchmark functions, negated so that they are maximised, on the ranges of Clerc's SPSO-2006
reference runs (M. Clerc, "Standard PSO 2006": sphere ±100, rastrigin ±5.12, rosenbrock ±30,
griewank ±600, ackley ±32).

They serve optimizer tests and the SPSO-2006 parity script (Niehaus et al. 2007 §III cite Clerc's
results). Under ``jax_enable_x64`` they evaluate in float64.
"""

from __future__ import annotations

import jax
import jax.numpy as jnp

from mjxgait.problem import Problem
from mjxgait.space import ParamSpace


def _sphere(x):
    return jnp.sum(x**2, axis=-1)


def _rastrigin(x):
    return jnp.sum(x**2 - 10.0 * jnp.cos(2 * jnp.pi * x) + 10.0, axis=-1)


def _rosenbrock(x):
    return jnp.sum(100.0 * (x[..., 1:] - x[..., :-1] ** 2) ** 2 + (x[..., :-1] - 1.0) ** 2, axis=-1)


def _griewank(x):
    i = jnp.arange(1, x.shape[-1] + 1, dtype=x.dtype)
    return 1.0 + jnp.sum(x**2, axis=-1) / 4000.0 - jnp.prod(jnp.cos(x / jnp.sqrt(i)), axis=-1)


def _ackley(x):
    d = x.shape[-1]
    return (
        -20.0 * jnp.exp(-0.2 * jnp.sqrt(jnp.sum(x**2, axis=-1) / d))
        - jnp.exp(jnp.sum(jnp.cos(2 * jnp.pi * x), axis=-1) / d)
        + 20.0
        + jnp.e
    )


BENCHMARKS = {
    "sphere": (_sphere, 100.0),
    "rastrigin": (_rastrigin, 5.12),
    "rosenbrock": (_rosenbrock, 30.0),
    "griewank": (_griewank, 600.0),
    "ackley": (_ackley, 32.0),
}


def benchmark(name: str, dim: int) -> Problem:
    """The negated benchmark ``name`` in ``dim`` dimensions (maximum 0 at the optimum)."""
    if name not in BENCHMARKS:
        raise ValueError(f"unknown benchmark {name!r}; choose from {sorted(BENCHMARKS)}")
    if int(dim) < 1 or (name == "rosenbrock" and int(dim) < 2):
        raise ValueError(f"{name} needs dim >= {2 if name == 'rosenbrock' else 1}, got {dim}")
    fn, r = BENCHMARKS[name]
    space = ParamSpace([f"x{i}" for i in range(dim)], [-r] * dim, [r] * dim)

    def evaluate(key: jax.Array, x: jax.Array) -> jax.Array:
        del key
        return -fn(x)

    return Problem(space, evaluate, name=f"{name}{dim}")


def sphere(dim: int) -> Problem:
    return benchmark("sphere", dim)


def rastrigin(dim: int) -> Problem:
    return benchmark("rastrigin", dim)


def rosenbrock(dim: int) -> Problem:
    return benchmark("rosenbrock", dim)


def griewank(dim: int) -> Problem:
    return benchmark("griewank", dim)


def ackley(dim: int) -> Problem:
    return benchmark("ackley", dim)
