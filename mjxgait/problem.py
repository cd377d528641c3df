"""The optimisation problem: a parameter space and a batched, jittable fitness function."""

from __future__ import annotations

import dataclasses
import math
import numbers
from collections.abc import Callable

import jax
import jax.numpy as jnp

from mjxgait.space import ParamSpace

Evaluate = Callable[[jax.Array, jax.Array], jax.Array]


@dataclasses.dataclass(frozen=True, eq=False)
class Problem:
    """What to maximise.

    Args:
      space: the search space; candidates are search vectors of length ``space.dim``.
      evaluate: ``evaluate(key, x) -> fitness`` with ``x`` of shape (n, D) and fitness (n,),
        **maximised**, pure and jittable. It must evaluate the whole batch at once (a ``vmap``),
        never loop over candidates in Python.
      invalid_fitness: the score a candidate gets when ``evaluate`` returns NaN or Inf for it
        (a simulation that blew up). ``-inf`` (the default) means it can never become a best;
        gait problems use the paper's fall score (0). The number of such candidates is kept in
        ``Result.history.invalid``, so nothing is swallowed silently.
      name: for result folders and tables.
      definition: text that identifies what ``evaluate`` computes beyond its code (an experiment's
        full config: robot, walk time, surface, ...); part of a checkpoint's fingerprint, so that a
        checkpoint of a differently configured run is refused. ``experiments.get`` sets it.
    """

    space: ParamSpace
    evaluate: Evaluate
    invalid_fitness: float = -float("inf")
    name: str = "problem"
    definition: str = ""

    def __post_init__(self):
        if not isinstance(self.space, ParamSpace):
            raise TypeError(f"Problem.space must be a ParamSpace, got {type(self.space).__name__}")
        if not callable(self.evaluate):
            raise TypeError("Problem.evaluate must be callable as evaluate(key, x[n, D]) -> fitness[n]")
        v = self.invalid_fitness
        if not isinstance(v, numbers.Real) or isinstance(v, bool) or math.isnan(v) or v == math.inf:
            raise ValueError(f"Problem.invalid_fitness must be a real number or -inf (a blown-up candidate may "
                             f"never outrank the others), got {v!r}")

    def sanitized(self, key: jax.Array, x: jax.Array) -> tuple[jax.Array, jax.Array]:
        """Evaluate and replace non-finite fitness by ``invalid_fitness``.

        Returns ``(fitness (n,), invalid (n,) bool)``.
        """
        f = jnp.asarray(self.evaluate(key, x))
        if jnp.issubdtype(f.dtype, jnp.complexfloating):
            raise TypeError(f"{self.name}: evaluate returned complex fitness ({f.dtype}); return real numbers")
        if not jnp.issubdtype(f.dtype, jnp.floating):  # integer or bool scores: rank them as floats
            f = f.astype(x.dtype if jnp.issubdtype(x.dtype, jnp.floating) else jnp.float32)
        if f.shape != x.shape[:1]:
            raise ValueError(f"{self.name}: evaluate returned shape {f.shape} for {x.shape[0]} candidates")
        bad = ~jnp.isfinite(f)
        return jnp.where(bad, jnp.asarray(self.invalid_fitness, f.dtype), f), bad
