"""Starting where the space says (issue 42): the evosax adapter's step from the space's initial box,
the warning when a method's whole first iteration scored the fall or invalid score, the reason a
small-n confidence interval is missing, and each warning once per run."""

import warnings

import jax
import jax.numpy as jnp
import numpy as np
import pytest
from evosax.algorithms import CMA_ES

import mjxgait as mg
from mjxgait import runs
from mjxgait import study as studies
from mjxgait.study.comparison import FirstIterationWarning, first_iteration_fell


@pytest.fixture(scope="module")
def cma():
    return mg.optim.from_evosax(CMA_ES(population_size=8, solution=jnp.zeros(4)))


def test_cma_es_steps_from_the_initial_box(cma):
    """Initial box [1, 2] in the box [-5, 5]: the step is 0.3 of the initial box's width (0.03 box
    widths), the mean inside it, every first candidate within a few steps of it; the whole box as the
    initial box: the step std_init exactly (as before)."""
    narrow = mg.ParamSpace([f"x{i}" for i in range(4)], [-5.0] * 4, [5.0] * 4, init_lower=[1.0] * 4,
                           init_upper=[2.0] * 4)
    state = cma.init(jax.random.PRNGKey(0), narrow, cma.default_params)
    assert float(state.inner.std) == pytest.approx(0.3 * 0.1)
    ask, _ = cma.ask(jax.random.PRNGKey(1), state, cma.default_params)
    assert np.all((np.asarray(ask.x) > 0.0) & (np.asarray(ask.x) < 3.0))  # 0.3 of the box (the old step): +-3 units
    full = mg.ParamSpace([f"x{i}" for i in range(4)], [-5.0] * 4, [5.0] * 4)
    assert float(cma.init(jax.random.PRNGKey(0), full, cma.default_params).inner.std) == np.float32(0.3)


def _flat(score):
    space = mg.ParamSpace(["a", "b"], [-1.0, -1.0], [1.0, 1.0])
    return mg.Problem(space, lambda k, x: jnp.full((x.shape[0],), score, x.dtype), name=f"flat{score}")


def test_a_first_iteration_that_all_fell_is_found():
    r = mg.run_seeds(_flat(mg.fitness.FALL_SCORE), mg.optim.PSO(swarm_size=4), seeds=3, iterations=2)
    assert first_iteration_fell(r.history).tolist() == [True] * 3
    r = mg.run_seeds(_flat(1.0), mg.optim.PSO(swarm_size=4), seeds=3, iterations=2)
    assert first_iteration_fell(r.history).tolist() == [False] * 3


def test_compare_warns_once_and_says_why_a_ci_is_missing():
    methods = {"PSO": lambda p: mg.optim.PSO(swarm_size=4), "PSO6": lambda p: mg.optim.PSO(swarm_size=6)}
    with pytest.warns(FirstIterationWarning, match=r"PSO on fell \(3 of 3 seeds\); PSO6 on fell") as caught:
        rows, _ = studies.compare({"fell": _flat(mg.fitness.FALL_SCORE), "ok": _flat(1.0)}, methods,
                                  evaluations=12, seeds=3)
    assert sum(issubclass(w.category, FirstIterationWarning) for w in caught) == 1 and "on ok" not in str(caught[0].message)
    text = studies.comparison_markdown(rows)
    assert "nan" not in text and "no CI: n = 3: no 95 % interval below n = 6" in text


def test_warnings_once_shows_each_warning_once_and_keeps_the_filters():
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        with runs.warnings_once():
            for _ in range(3):  # three sweep cells
                warnings.warn("the robot's home pose was guessed", UserWarning)
            warnings.warn("another", UserWarning)
    assert [str(w.message) for w in caught] == ["the robot's home pose was guessed", "another"]
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with runs.warnings_once(), pytest.raises(UserWarning):
            warnings.warn("still an error", UserWarning)


def test_a_run_whose_first_iteration_fell_warns_and_says_on_how_many_seeds(capsys):
    problem, opt = _flat(mg.fitness.FALL_SCORE), mg.optim.PSO(swarm_size=4)
    exp = mg.experiments.Experiment("flat", None, problem, opt, 2)
    with pytest.warns(FirstIterationWarning, match="every candidate of the first iteration fell"):
        runs.check_first_iteration(exp, exp.run(seeds=2), "flat")
    assert "on 2 of 2 seed(s)" in capsys.readouterr().out
    ok = mg.experiments.Experiment("ok", None, _flat(1.0), opt, 2)
    with warnings.catch_warnings():
        warnings.simplefilter("error", FirstIterationWarning)
        runs.check_first_iteration(ok, ok.run(seeds=2), "ok")
