"""Simulated annealing (SA) and stretched simulated annealing (SSA, a multilocal method).

Both run ``chains`` independent annealing chains side by side: one ``ask`` proposes one neighbour
for every chain (the population is the set of chains, so a GPU evaluates them all at once), one
``tell`` applies the Metropolis rule to each chain.

**SA step** (maximisation). Chain ``b`` at ``x_b`` with fitness ``g_b`` proposes::

    y_b = reflect(x_b + s_k (u - l) * N(0, I))             (neighbour: Gaussian, all coordinates)

reflected back into the box ``[l, u]`` at the bounds (then clipped, for steps larger than the box),
and accepts it with probability ``min(1, exp((g(y_b) - g_b) / T_k))`` (Metropolis for
maximisation: a better point is always accepted, a worse one with a probability that falls with
the loss and with the temperature). Schedules, with ``k = 0 .. steps - 1`` the annealing step::

    T_k = t0 (t_final / t0) ** (k / (steps - 1))          (geometric cooling, t0 -> t_final)
    s_k = step0 (step_final / step0) ** (k / (steps - 1))  (neighbourhood shrinks the same way)

both constant at their final values after ``steps`` steps (plain SA). Temperatures are in fitness
units. The first ``ask`` evaluates the chains' starting points: uniform in the initial range, chain 0
at ``x0`` when a warm start is given (or every chain at ``x0`` with ``start="x0"``).

**SSA** (Lima et al., "Optimization of a humanoid robot gait: multilocal optimization approach",
§3, Algorithm 1; Pereira & Fernandes 2009). Outer iteration ``j`` runs one SA of ``steps`` steps
(restarted from the chains' starting points at ``T = t0``) on the *stretched* objective, which
lowers ``f`` around every solution found so far. In maximisation form (eq. 1-2), with
``x^l`` the nearest known solution and ``d = f(x^l) - f(x)``::

    fbar(x) = f(x) - delta1 / 2 * ||x - x^l|| * (sign(d) + 1)                          (eq. 2)
    f_l(x)  = fbar(x) - delta2 * (sign(d) + 1) / (2 tanh(kappa d))   if ||x - x^l|| <= epsilon
    f_l(x)  = f(x)                                                   otherwise           (eq. 1)

(``sign(d) + 1`` is 0 where ``f(x) > f(x^l)``: better points are never lowered; at ``d = 0``
the eq. 1 term is infinite: we use ``tanh(max(kappa d, 1e-30))``, a huge finite penalty, so no
NaN appears). Where ``x`` lies in several neighbourhoods the nearest solution's one applies. At
the end of an outer iteration the SA's result (the best stretched point any chain visited) is
recorded as a new solution when it is farther than ``epsilon`` from every known solution and its
raw fitness is within ``accept_tol`` of the best known solution's (``accept_tol = inf``: every
distinct SA result counts; the paper's own acceptance test is not printed). SSA is ``done`` after
``patience`` consecutive outer iterations without a new solution, or when ``max_solutions``
(static: the state keeps its shape) are known. The stretching is computed in ``tell`` from
``ask.x`` and the raw fitness the loop hands over; :meth:`StretchedSA.best` is the best *raw*
fitness ever told and :meth:`StretchedSA.solutions` the solutions with their raw fitness. Every
tell's :class:`SSAMetrics` carry the outer iteration's result (``outer_x``, ``outer_f``) and whether
it ended there (``outer_end``) and was added (``outer_added``), so the counting rule can be re-applied
to a finished run under other ``epsilon`` / ``accept_tol`` (a sensitivity table without re-running).

One implementation: :class:`StretchedSA` is the chains of :class:`SimulatedAnnealing` (the shared
``_Annealing``) on the stretched objective, plus the outer controller; its params, state and
metrics extend SA's (``SSAParams(SAParams)``, ...).
"""

from __future__ import annotations

import dataclasses
import math

import chex
import jax
import jax.numpy as jnp

from mjxgait.optim.base import PARAM_RANGES
from mjxgait.optim.base import (Ask, PopulationMetrics, Record, Strategy, check_choice, check_int, check_positive,
                                fresh_record)

STARTS = ("uniform", "x0")


@chex.dataclass(frozen=True)
class SAParams:
    t0: jax.Array  # () initial temperature, fitness units (SSA: per outer iteration)
    t_final: jax.Array  # () temperature at the last annealing step
    step0: jax.Array  # () initial neighbour std, fraction of each coordinate's range
    step_final: jax.Array  # () neighbour std at the last step


PARAM_RANGES[SAParams] = {"t0": (0.0, math.inf, True), "t_final": (0.0, math.inf, True), "step0": (0.0, math.inf, True), "step_final": (0.0, math.inf, True)}


@chex.dataclass(frozen=True)
class SSAParams(SAParams):
    delta1: jax.Array  # () eq. 2 (paper: 100)
    delta2: jax.Array  # () eq. 1 (paper: 1)
    kappa: jax.Array  # () eq. 1 (paper: 1e-3)
    epsilon: jax.Array  # () radius of the stretched neighbourhood V_eps, search units (Euclidean)
    accept_tol: jax.Array  # () a new solution must score >= best known - accept_tol (inf: any)


PARAM_RANGES[SSAParams] = {**PARAM_RANGES[SAParams], "delta1": (0.0, math.inf, False), "delta2": (0.0, math.inf, False), "kappa": (0.0, math.inf, True), "epsilon": (0.0, math.inf, True), "accept_tol": (0.0, math.inf, True)}


@chex.dataclass(frozen=True)
class SAState(Record):
    start_x: jax.Array  # (B, D) the chains' starting points
    start_f: jax.Array  # (B,) their raw fitness (-inf before the first tell)
    x: jax.Array  # (B, D) current points
    f: jax.Array  # (B,) their raw fitness
    iteration: jax.Array  # () int32, tells so far (0: the starting points are asked next)


@chex.dataclass(frozen=True)
class SSAState(SAState):
    solutions_x: jax.Array  # (M, D) the solutions found (rows >= n_solutions unused)
    solutions_f: jax.Array  # (M,) their raw fitness (-inf where unused)
    n_solutions: jax.Array  # () int32
    outer_x: jax.Array  # (D,) this outer iteration's SA result so far (best stretched point)
    outer_fs: jax.Array  # () its stretched fitness (at the time it was visited)
    outer_f: jax.Array  # () its raw fitness
    outer: jax.Array  # () int32, outer iterations completed
    no_new: jax.Array  # () int32, consecutive outer iterations without a new solution


@chex.dataclass(frozen=True)
class SAMetrics(PopulationMetrics):
    # mean, best_half_mean: of the proposals' raw fitness
    temperature: jax.Array  # () T_k of this step (nan for the starting points)
    acceptance: jax.Array  # () share of chains that moved


@chex.dataclass(frozen=True)
class SSAMetrics(SAMetrics):
    stretched_mean: jax.Array  # () mean stretched fitness of the proposals
    n_solutions: jax.Array  # () int32, solutions known after this tell
    outer: jax.Array  # () int32, outer iterations completed after this tell
    outer_end: jax.Array  # () bool, this tell ended an outer iteration
    outer_x: jax.Array  # (D,) the outer iteration's SA result so far (at outer_end: the result judged)
    outer_f: jax.Array  # () its raw fitness
    outer_added: jax.Array  # () bool, outer_x became a new solution at this tell


# --- the formulas ---------------------------------------------------------------------------------
def stretch(x: jax.Array, f: jax.Array, solutions_x: jax.Array, solutions_f: jax.Array, n_solutions: jax.Array,
            *, delta1, delta2, kappa, epsilon) -> jax.Array:
    """The stretched objective of Lima et al. eq. 1-2 (maximisation form; module docstring).

    Args:
      x: (n, D) points; f: (n,) their raw fitness (maximised).
      solutions_x: (M, D) known solutions, the first ``n_solutions`` rows valid; solutions_f: (M,).
      delta1, delta2, kappa: the eq. 1-2 constants (paper: 100, 1, 1e-3); epsilon: radius of V_eps.

    Returns:
      (n,) ``f_l(x)`` for the nearest valid solution ``x^l`` when ``||x - x^l|| <= epsilon``,
      else ``f``. Never NaN for finite inputs.
    """
    x = jnp.asarray(x)
    f = jnp.asarray(f, x.dtype)
    m = solutions_x.shape[0]
    dist = jnp.linalg.norm(x[:, None, :] - solutions_x[None, :, :], axis=-1)  # (n, M)
    dist = jnp.where(jnp.arange(m)[None, :] < n_solutions, dist, jnp.inf)
    nearest = jnp.argmin(dist, axis=1)
    dn = jnp.take_along_axis(dist, nearest[:, None], axis=1)[:, 0]
    fj = solutions_f[nearest]
    d = fj - f
    s1 = jnp.sign(d) + 1.0  # 0 (f above the solution), 1 (equal) or 2 (below)
    fbar = f - delta1 / 2.0 * dn * s1  # eq. 2
    tanh = jnp.maximum(jnp.tanh(kappa * jnp.maximum(d, 0.0)), 1e-30)
    fl = fbar - jnp.where(s1 > 0, delta2 * s1 / (2.0 * tanh), 0.0)  # eq. 1, inside V_eps
    inside = jnp.isfinite(dn) & (dn <= epsilon) & jnp.isfinite(f)
    return jnp.where(inside, fl, f)


def _fraction_schedule(a0, a1, k, steps):
    """Geometric interpolation a0 -> a1 over steps annealing steps (k clipped to [0, steps - 1])."""
    frac = jnp.clip(k.astype(jnp.float32) / max(steps - 1, 1), 0.0, 1.0)
    return a0 * (a1 / a0) ** frac


def _reflect(y, lo, hi):
    width = hi - lo
    z = jnp.mod(y - lo, 2.0 * width)
    z = jnp.where(z > width, 2.0 * width - z, z)
    return jnp.clip(lo + z, lo, hi)


def _metropolis(key, g_new, g_cur, temperature):
    """(B,) accept masks for maximisation; non-finite proposals are never accepted over finite points."""
    diff = jnp.where(jnp.isfinite(g_new), g_new - jnp.where(jnp.isfinite(g_cur), g_cur, -jnp.inf), -jnp.inf)
    diff = jnp.where(jnp.isnan(diff), -jnp.inf, diff)
    u = jax.random.uniform(key, g_new.shape, g_new.dtype)
    return (diff >= 0) | (u < jnp.exp(jnp.minimum(diff, 0.0) / temperature))


def _check_common(cls_name, opt):
    check_int(f"{cls_name} chains", opt.chains, 1)
    check_int(f"{cls_name} steps", opt.steps, 1)
    for name in ("t0", "t_final", "step0", "step_final"):
        check_positive(f"{cls_name} {name}", getattr(opt, name))
    check_choice(f"{cls_name} start", opt.start, STARTS)


class _Annealing(Strategy):
    """The chains shared by :class:`SimulatedAnnealing` and :class:`StretchedSA` (abstract): start,
    neighbour, Metropolis rule and schedules of the module docstring, on the objective
    :meth:`_objective` (raw fitness for SA, stretched for SSA) at the annealing step :meth:`_step`."""

    @property
    def population_size(self) -> int:
        return int(self.chains)

    def temperature(self, k, params) -> jax.Array:
        """T_k at annealing step k (0-based)."""
        return _fraction_schedule(params.t0, params.t_final, jnp.asarray(k), self.steps)

    def _step(self, state: SAState) -> jax.Array:
        """Annealing step k of the next tell (the tell of the starting points counts as step 0)."""
        return jnp.maximum(state.iteration - 1, 0)

    def _objective(self, state, x, f, params) -> jax.Array:
        del state, x, params
        return f

    def _chains(self, key, box, x0) -> dict:
        d = box.lower.shape[0]
        dtype = box.lower.dtype
        x = jax.random.uniform(key, (self.chains, d), dtype, minval=box.init_lower, maxval=box.init_upper)
        if x0 is not None:
            x0 = jnp.clip(x0.astype(dtype), box.lower, box.upper)
            x = jnp.broadcast_to(x0, (self.chains, d)) if self.start == "x0" else x.at[0].set(x0)
        neg = jnp.full((self.chains,), -jnp.inf, dtype)
        return dict(start_x=x, start_f=neg, x=x, f=neg, iteration=jnp.zeros((), jnp.int32), **fresh_record(box))

    def _ask(self, key, state: SAState, params):
        b = state.bounds
        step = _fraction_schedule(params.step0, params.step_final, self._step(state), self.steps)
        noise = jax.random.normal(key, state.x.shape, state.x.dtype)
        y = _reflect(state.x + step.astype(state.x.dtype) * (b.upper - b.lower) * noise, b.lower, b.upper)
        y = jnp.where(state.iteration == 0, state.start_x, y)  # the first ask evaluates the starting points
        return Ask(x=y, mask=jnp.ones((self.chains,), bool)), state

    def _anneal(self, key, state, ask: Ask, f, params):
        """One Metropolis step of every chain on the objective: (state, objective of the proposals,
        extra metrics)."""
        first = state.iteration == 0
        temp = self.temperature(self._step(state), params).astype(f.dtype)
        g_new = self._objective(state, ask.x, f, params)
        g_cur = self._objective(state, state.x, state.f, params)  # SSA: the solution set may have grown
        acc = _metropolis(key, g_new, g_cur, temp) | first
        new = state.replace(x=jnp.where(acc[:, None], ask.x, state.x), f=jnp.where(acc, f, state.f),
                            start_f=jnp.where(first, f, state.start_f), iteration=state.iteration + 1)
        extra = dict(temperature=jnp.where(first, jnp.nan, temp),
                     acceptance=jnp.where(first, jnp.nan, jnp.mean(acc & ~first)))
        return new, g_new, extra


@dataclasses.dataclass(frozen=True, eq=False)
class SimulatedAnnealing(_Annealing):
    """``chains`` independent SA chains (module docstring: neighbour, Metropolis, schedules).

    Args:
      chains: B, chains per ask (the population size).
      steps: annealing steps of the schedules (temperature and neighbourhood reach their final
        values after ``steps`` tells and stay there).
      t0, t_final: initial and final temperature (fitness units).
      step0, step_final: initial and final neighbour std as a fraction of each coordinate's range.
      start: ``"uniform"`` (chains start uniform in the initial range; ``x0`` replaces chain 0) or
        ``"x0"`` (every chain starts at ``x0``).
    """

    chains: int = 32
    steps: int = 100
    t0: float = 1.0
    t_final: float = 1e-3
    step0: float = 0.1
    step_final: float = 0.01
    start: str = "uniform"

    Metrics = SAMetrics

    def __post_init__(self):
        _check_common("SimulatedAnnealing", self)

    @property
    def default_params(self) -> SAParams:
        f = lambda v: jnp.asarray(v, jnp.float32)  # noqa: E731
        return SAParams(t0=f(self.t0), t_final=f(self.t_final), step0=f(self.step0), step_final=f(self.step_final))

    def _init(self, key, box, params, x0) -> SAState:
        del params
        return SAState(**self._chains(key, box, x0))

    def _tell(self, key, state: SAState, ask: Ask, fitness, params):
        new, _, extra = self._anneal(key, state, ask, fitness, params)
        return new, extra


@dataclasses.dataclass(frozen=True, eq=False)
class StretchedSA(_Annealing):
    """Stretched simulated annealing (Lima et al., §3, Algorithm 1; module docstring): the SA of
    :class:`SimulatedAnnealing` on the stretched objective, restarted every ``steps`` steps by an
    outer controller that records the solutions.

    Args:
      chains: B, SA chains per ask.
      steps: SA steps per outer iteration (one SA solve of the stretched problem).
      max_solutions: M, the most solutions kept (static shape); done when M are known.
      patience: done after this many consecutive outer iterations without a new solution.
      t0, t_final, step0, step_final, start: the SA of every outer iteration (:class:`SimulatedAnnealing`).
      delta1, delta2, kappa: eq. 1-2 (paper: 100, 1, 1e-3).
      epsilon: radius of the stretched neighbourhood (Euclidean, search units).
      accept_tol: a distinct SA result becomes a solution only when its raw fitness is at least the
        best known solution's minus ``accept_tol`` (``inf``: always).
    """

    chains: int = 32
    steps: int = 100
    max_solutions: int = 8
    patience: int = 3
    t0: float = 1.0
    t_final: float = 1e-3
    step0: float = 0.1
    step_final: float = 0.01
    start: str = "uniform"
    delta1: float = 100.0
    delta2: float = 1.0
    kappa: float = 1e-3
    epsilon: float = 1.0
    accept_tol: float = math.inf

    Metrics = SSAMetrics

    def __post_init__(self):
        _check_common("StretchedSA", self)
        check_int("StretchedSA max_solutions", self.max_solutions, 1)
        check_int("StretchedSA patience", self.patience, 1)
        for name in ("delta1", "delta2", "kappa", "epsilon"):
            check_positive(f"StretchedSA {name}", getattr(self, name))
        check_positive("StretchedSA accept_tol", self.accept_tol, allow_inf=True)

    @property
    def default_params(self) -> SSAParams:
        f = lambda v: jnp.asarray(v, jnp.float32)  # noqa: E731
        return SSAParams(t0=f(self.t0), t_final=f(self.t_final), step0=f(self.step0), step_final=f(self.step_final),
                         delta1=f(self.delta1), delta2=f(self.delta2), kappa=f(self.kappa), epsilon=f(self.epsilon),
                         accept_tol=f(self.accept_tol))

    def _step(self, state: SSAState) -> jax.Array:
        """Annealing step k within the current outer iteration (the tell that evaluates the
        starting points belongs to outer iteration 0 as its step -1, clipped to 0)."""
        return super()._step(state) % self.steps

    def _objective(self, state: SSAState, x, f, params) -> jax.Array:
        return self.stretched(state, x, f, params)

    def stretched(self, state: SSAState, x, f, params) -> jax.Array:
        """The stretched fitness (eq. 1-2) of points ``x`` (n, D) with raw fitness ``f`` (n,)
        around the solutions known in ``state``."""
        return stretch(x, f, state.solutions_x, state.solutions_f, state.n_solutions, delta1=params.delta1,
                       delta2=params.delta2, kappa=params.kappa, epsilon=params.epsilon)

    def _init(self, key, box, params, x0) -> SSAState:
        del params
        chains = self._chains(key, box, x0)
        m, d = self.max_solutions, box.lower.shape[0]
        dtype = box.lower.dtype
        neg = jnp.asarray(-jnp.inf, dtype)
        return SSAState(solutions_x=jnp.zeros((m, d), dtype), solutions_f=jnp.full((m,), -jnp.inf, dtype),
                        n_solutions=jnp.zeros((), jnp.int32), outer_x=chains["x"][0], outer_fs=neg, outer_f=neg,
                        outer=jnp.zeros((), jnp.int32), no_new=jnp.zeros((), jnp.int32), **chains)

    def _tell(self, key, state: SSAState, ask: Ask, fitness, params):
        f = fitness
        first = state.iteration == 0
        k = self._step(state)
        new, g_new, extra = self._anneal(key, state, ask, f, params)
        # the outer controller: this outer iteration's SA result, the best stretched point visited
        gm = jnp.where(ask.mask, g_new, -jnp.inf)
        i = jnp.argmax(gm)
        better = gm[i] > state.outer_fs
        outer_x = jnp.where(better, ask.x[i], state.outer_x)
        outer_fs = jnp.where(better, gm[i], state.outer_fs)
        outer_f = jnp.where(better, f[i], state.outer_f)
        # end of an outer iteration: record a distinct solution, restart the chains
        end = (~first) & (k == self.steps - 1)
        m = self.max_solutions
        valid = jnp.arange(m) < state.n_solutions
        dist = jnp.where(valid, jnp.linalg.norm(state.solutions_x - outer_x[None], axis=-1), jnp.inf)
        distinct = jnp.all(dist > params.epsilon)
        top = jnp.max(jnp.where(valid, state.solutions_f, -jnp.inf))
        good = (state.n_solutions == 0) | (outer_f >= top - params.accept_tol)
        add = end & distinct & good & jnp.isfinite(outer_f) & (state.n_solutions < m)
        slot = jnp.minimum(state.n_solutions, m - 1)
        n_solutions = state.n_solutions + add.astype(jnp.int32)
        neg = jnp.asarray(-jnp.inf, f.dtype)
        new = new.replace(
            x=jnp.where(end, new.start_x, new.x), f=jnp.where(end, new.start_f, new.f),
            solutions_x=jnp.where(add, state.solutions_x.at[slot].set(outer_x), state.solutions_x),
            solutions_f=jnp.where(add, state.solutions_f.at[slot].set(outer_f), state.solutions_f),
            n_solutions=n_solutions, outer_x=outer_x, outer_fs=jnp.where(end, neg, outer_fs),
            outer_f=jnp.where(end, neg, outer_f), outer=state.outer + end.astype(jnp.int32),
            no_new=jnp.where(end, jnp.where(add, 0, state.no_new + 1), state.no_new))
        extra.update(stretched_mean=jnp.mean(jnp.where(jnp.isfinite(g_new), g_new, jnp.nan)),
                     n_solutions=n_solutions, outer=new.outer, outer_end=end, outer_x=outer_x, outer_f=outer_f,
                     outer_added=add)
        return new, extra

    def done(self, state: SSAState, params):
        del params
        return (state.no_new >= self.patience) | (state.n_solutions >= self.max_solutions)

    @staticmethod
    def solutions(state: SSAState):
        """The distinct solutions found: ``(x (n, D), f (n,))`` with their raw fitness, in the
        order found (NumPy; concrete state). For a state with leading seed axes (``run_seeds``) a
        list of such pairs, one per seed (flattened over the leading axes)."""
        import numpy as np

        n = np.asarray(state.n_solutions)
        xs, fs = np.asarray(state.solutions_x), np.asarray(state.solutions_f)
        if n.ndim == 0:
            return xs[: int(n)], fs[: int(n)]
        xs, fs = xs.reshape((-1,) + xs.shape[-2:]), fs.reshape((-1, fs.shape[-1]))
        return [(x[: int(k)], f[: int(k)]) for x, f, k in zip(xs, fs, n.reshape(-1))]
