"""Finite-difference policy gradient of Kohl & Stone (2004), cited by Kawai et al. (RoboCup 2012) §1.

N. Kohl and P. Stone, "Machine learning for fast quadrupedal locomotion", AAAI 2004, §4 (policy
gradient). Each iteration, around the current policy ``pi`` (D,):

1. draw ``t`` policies ``R_i = pi + eps_i``, each component ``eps_id`` uniformly one of
   ``-e_d, 0, +e_d``;
2. score them; for each parameter d average the scores of the ``R_i`` with ``+e_d``, ``0`` and
   ``-e_d`` (``Avg+``, ``Avg0``, ``Avg-``);
3. ``A_d = 0`` if ``Avg0`` beats both ``Avg+`` and ``Avg-``, else ``A_d = Avg+ - Avg-``;
4. normalise ``A`` and step ``pi <- pi + eta * A / |A|``.

Units (a departure, documented): Kohl & Stone work in raw parameter units with per-parameter
``e_d`` and a scalar ``eta = 2``. Here both are fractions of each parameter's range
(``upper_d - lower_d``), so one pair of numbers suits any space: ``e_d = epsilon * range_d`` and
the step is taken in range-normalised coordinates. An empty sign class (no ``R_i`` drew it) counts
as absent: Avg0 takes its place (a one-sided difference, e.g. at a bound, where ``pi -+ e_d`` is
clipped back onto ``pi``); with two classes empty ``A_d = 0``. The signs are read back from the
evaluated points (``|x_d - pi_d| > e_d / 2``), so a wrapper's ties and the bounds' clipping are
seen as they were evaluated.

The step may go through an optax optimizer (``optimizer=optax.adam(0.05)``, say): it receives the
negated normalised gradient ``-A/|A|`` (optax minimises) and its update is added to the normalised
policy; then ``eta`` is not used. Its hyperparameters live in its closure (not sweepable).

``t`` (population size) is static. The policy itself is not evaluated (as in Kohl & Stone); every
candidate counts. ``done`` is never true; wrap with :func:`~mjxgait.optim.wrappers.with_patience`.
"""

from __future__ import annotations

import math
import dataclasses
from typing import Any

import chex
import jax
import jax.numpy as jnp

from mjxgait.optim.base import PARAM_RANGES
from mjxgait.optim.base import Ask, PopulationMetrics, Record, Strategy, check_int, check_positive, fresh_record


@chex.dataclass(frozen=True)
class PolicyGradientParams:
    epsilon: jax.Array  # () perturbation e_d as a fraction of each parameter's range
    eta: jax.Array  # () step along the normalised gradient, fraction of the range


PARAM_RANGES[PolicyGradientParams] = {"epsilon": (0.0, math.inf, True), "eta": (0.0, math.inf, True)}


@chex.dataclass(frozen=True)
class PolicyGradientState(Record):
    policy: jax.Array  # (D,) current policy pi
    opt_state: Any  # the optax optimizer's state (None without one)
    iteration: jax.Array  # () int32


@chex.dataclass(frozen=True)
class PolicyGradientMetrics(PopulationMetrics):
    gradient_norm: jax.Array  # () |A| before normalisation


@dataclasses.dataclass(frozen=True, eq=False)
class PolicyGradient(Strategy):
    """Kohl & Stone's finite-difference policy gradient.

    Args:
      perturbations: t, policies evaluated per iteration (Kohl & Stone: 15).
      epsilon: perturbation size, fraction of each parameter's range.
      eta: step size along the normalised gradient, fraction of the range.
      optimizer: optional ``optax.GradientTransformation`` for the step (replaces ``eta``).
    """

    perturbations: int = 15
    epsilon: float = 0.05
    eta: float = 0.1
    optimizer: Any = None

    Metrics = PolicyGradientMetrics

    def __post_init__(self):
        check_int("PolicyGradient perturbations", self.perturbations, 2)
        check_positive("PolicyGradient epsilon", self.epsilon)
        check_positive("PolicyGradient eta", self.eta)
        if self.optimizer is not None and not (hasattr(self.optimizer, "init") and hasattr(self.optimizer, "update")):
            raise ValueError("PolicyGradient optimizer must be an optax GradientTransformation (init/update)")

    @property
    def population_size(self) -> int:
        return int(self.perturbations)

    @property
    def default_params(self) -> PolicyGradientParams:
        return PolicyGradientParams(epsilon=jnp.asarray(self.epsilon, jnp.float32),
                                    eta=jnp.asarray(self.eta, jnp.float32))

    def _init(self, key, b, params, x0) -> PolicyGradientState:
        d, dtype = b.lower.shape[0], b.lower.dtype
        k_x, _ = jax.random.split(key)
        pi = jax.random.uniform(k_x, (d,), dtype, minval=b.init_lower, maxval=b.init_upper) if x0 is None \
            else jnp.clip(x0.astype(dtype), b.lower, b.upper)
        opt_state = None if self.optimizer is None else self.optimizer.init(jnp.zeros((d,), dtype))
        return PolicyGradientState(policy=pi, opt_state=opt_state, iteration=jnp.zeros((), jnp.int32),
                                   **fresh_record(b))

    def _ask(self, key, state, params):
        b = state.bounds
        t, d = self.population_size, state.policy.shape[0]
        signs = jax.random.randint(key, (t, d), -1, 2).astype(jnp.int8)
        e = params.epsilon.astype(state.policy.dtype) * (b.upper - b.lower)
        x = state.policy + signs * e  # confined to the box by Strategy.ask
        return Ask(x=x, mask=jnp.ones((t,), bool)), state

    def gradient(self, signs: jax.Array, fitness: jax.Array) -> jax.Array:
        """(D,) the adjustment A of Kohl & Stone step 3 from signs (t, D) and scores (t,)."""
        f = fitness[:, None]

        def avg(s):
            sel = signs == s
            n = jnp.sum(sel, axis=0)
            return jnp.where(n > 0, jnp.sum(jnp.where(sel, f, 0.0), axis=0) / jnp.maximum(n, 1), -jnp.inf), n > 0

        (plus, has_p), (zero, has_z), (minus, has_m) = avg(1), avg(0), avg(-1)
        keep = (zero > plus) & (zero > minus)
        # a side nobody drew (or that the bounds clipped onto pi) is replaced by Avg0: one-sided
        hi = jnp.where(has_p, plus, zero)
        lo = jnp.where(has_m, minus, zero)
        ok = (has_p & has_m) | (has_z & (has_p | has_m))
        return jnp.where(keep | ~ok, 0.0, hi - lo)

    def _tell(self, key, state, ask, fitness, params):
        del key
        b = state.bounds
        dtype = state.policy.dtype
        # a non-finite score (-inf here: the base's) would poison the averages: the worst finite one
        finite = jnp.isfinite(fitness)
        floor = jnp.min(jnp.where(finite, fitness, jnp.inf))
        f = jnp.where(finite, fitness, jnp.where(jnp.isfinite(floor), floor, 0.0))
        # the signs are read back from the evaluated points (a wrapper may have tied coordinates:
        # then a tied coordinate carries its group's sign and the group moves as one)
        e = params.epsilon.astype(dtype) * (b.upper - b.lower)
        dx = ask.x.astype(dtype) - state.policy
        signs = jnp.where(jnp.abs(dx) > e / 2, jnp.sign(dx), 0.0).astype(jnp.int8)
        a = self.gradient(signs, f)
        norm = jnp.linalg.norm(a)
        direction = jnp.where(norm > 0, a / jnp.maximum(norm, 1e-30), 0.0)
        width = b.upper - b.lower
        u = (state.policy - b.lower) / width
        if self.optimizer is None:
            u = u + params.eta.astype(dtype) * direction
            opt_state = state.opt_state
        else:
            updates, opt_state = self.optimizer.update(-direction, state.opt_state, u)
            u = u + updates
        policy = jnp.clip(b.lower + u * width, b.lower, b.upper)
        return state.replace(policy=policy, opt_state=opt_state, iteration=state.iteration + 1), \
            dict(gradient_norm=norm)
