"""HillClimb (Kawai et al. §2.2) on lookup-table landscapes: hand-traced paths, distinct-point
counting, and its interplay with freeze-and-release (ties, masks, memory across stages)."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import mjxgait as mg
from mjxgait.optim import HillClimb, freeze_and_release
from mjxgait.landscape import grid_points, table_problem

# f[x, y] on the integer grid [0, 4]^2: a local optimum 9 at (2, 2), the global 10 at (4, 4)
TABLE_2D = np.array([[1, 2, 3, 4, 5],
                     [2, 3, 4, 5, 6],
                     [3, 4, 9, 6, 7],
                     [4, 5, 6, 7, 8],
                     [5, 6, 7, 8, 10]], float)
SPACE_2D = mg.ParamSpace(["x", "y"], [0, 0], [4, 4], integer=["x", "y"])

NAMES = ["t_s", "t_w", "t_k"]
SPACE_3D = mg.ParamSpace(NAMES, [-5] * 3, [2] * 3, integer=NAMES)
OPT = np.array([-1.0, -1.0, 1.0])  # near the synchronised diagonal, like Kawai's (-1, -1, 1)
TABLE_3D = -np.sum((grid_points(SPACE_3D) - OPT) ** 2, axis=1)


def test_hand_traced_path_and_distinct_count():
    """From (0, 0): 4 clipped points -> move to (1, 1); 5 new -> (2, 2); 5 new, none better -> stop.
    Path (0,0) (1,1) (2,2), 4 + 5 + 5 = 14 distinct evaluations, best 9 (a local optimum)."""
    problem = table_problem(SPACE_2D, TABLE_2D)
    r = mg.run(problem, HillClimb(dim=2), x0=jnp.array([0.0, 0.0]), iterations=6)
    np.testing.assert_array_equal(r.history.evaluations, [4, 9, 14, 14, 14, 14])
    np.testing.assert_array_equal(r.history.best, [3, 9, 9, 9, 9, 9])
    np.testing.assert_array_equal(r.history.done, [False, False, False, True, True, True])
    np.testing.assert_array_equal(r.best_x, [2, 2])
    assert int(r.evaluations) == 14 and int(r.state.moves) == 2
    np.testing.assert_array_equal(r.state.centre, [2, 2])


def test_axis_neighbourhood_hand_traced():
    """2 D + 1 = 5 candidates: (0,0) -> (1,0) [f 2, tie with (0,1): the first in offset order
    -x, -y, +x, +y wins] -> (2,0) -> (3,0) -> (4,0) -> (4,1) ... along the border to (4,4)."""
    problem = table_problem(SPACE_2D, TABLE_2D)
    r = mg.run(problem, HillClimb(dim=2, neighbourhood="axis"), x0=jnp.array([0.0, 0.0]), iterations=12)
    np.testing.assert_array_equal(r.best_x, [4, 4])
    assert float(r.best_f) == 10
    # (0,0): 3 points; each later centre adds its 1-2 unseen in-range neighbours
    assert int(r.history.evaluations[0]) == 3


def test_continuous_step():
    """Continuous space: lattice step 0.5 from x0 = (0.2, 0.2) on -|x - (1.2, 0.7)|^2 ends at the
    lattice point (1.2, 0.7)."""
    space = mg.ParamSpace(["a", "b"], [-2, -2], [2, 2])
    problem = mg.Problem(space, lambda k, x: -jnp.sum((x - jnp.array([1.2, 0.7])) ** 2, axis=-1))
    r = mg.run(problem, HillClimb(dim=2, step=0.5), x0=jnp.array([0.2, 0.2]), iterations=8)
    np.testing.assert_allclose(r.best_x, [1.2, 0.7], atol=1e-6)
    assert bool(r.history.done[-1])


def _manual(opt, problem, x0, iterations=40):
    """ask/tell by hand; returns every asked point and which were counted."""
    key = jax.random.PRNGKey(0)
    p = opt.default_params
    state = opt.init(key, problem.space, p, x0)
    asked, counted = [], []
    for _ in range(iterations):
        if bool(opt.done(state, p)):
            break
        ask, state = opt.ask(key, state, p)
        f = problem.evaluate(key, ask.x)
        asked.append(np.asarray(ask.x))
        counted.append(np.asarray(ask.mask))
        state, _ = opt.tell(key, state, ask, f, p)
    return np.concatenate(asked), np.concatenate(counted), state


@pytest.mark.slow
@pytest.mark.parametrize("order", [["t_s", "t_w"], ["t_w", "t_k"], ["t_k", "t_s"]])
def test_freeze_and_release_counts_each_distinct_point_once(order):
    problem = table_problem(SPACE_3D, TABLE_3D)
    opt = freeze_and_release(HillClimb(dim=3), [NAMES], order)
    x, mask, state = _manual(opt, problem, jnp.full(3, -5.0))
    distinct = {tuple(r) for r in x}
    counted = [tuple(r) for r in x[mask]]
    assert len(counted) == len(set(counted)) == len(distinct)  # every point once, across stages
    assert int(state.evaluations) == len(distinct)
    assert int(state.stage) == 2 and bool(opt.done(state, opt.default_params))
    np.testing.assert_array_equal(state.best_x, OPT)  # the convex table: the optimum is reached


def test_freeze_and_release_needs_fewer_distinct_evaluations_than_plain():
    """Optimum (-1, -1, 1) near the diagonal: the synchronised stage walks the diagonal with 1-2 new
    points per step instead of 19 new points per diagonal step in 3-D."""
    problem = table_problem(SPACE_3D, TABLE_3D)
    x0 = jnp.full(3, -5.0)
    plain = mg.run(problem, HillClimb(dim=3), x0=x0, iterations=30)
    staged = mg.run(problem, freeze_and_release(HillClimb(dim=3), [NAMES], ["t_k", "t_s"]), x0=x0, iterations=30)
    np.testing.assert_array_equal(plain.best_x, OPT)
    np.testing.assert_array_equal(staged.best_x, OPT)
    assert bool(plain.history.done[-1]) and bool(staged.history.done[-1])
    assert int(staged.evaluations) < int(plain.evaluations) / 2
    # plain from (-5,-5,-5): 8 + 3 * 19 + ... distinct points; staged: the 8 diagonal points first
    assert int(staged.history.evaluations[0]) == 2  # (-5,-5,-5), (-4,-4,-4): the tie collapses 27 to 2


def test_memory_capacity_is_validated():
    with pytest.raises(ValueError, match="memory"):
        HillClimb(dim=3, memory=10)
    with pytest.raises(ValueError, match="dim"):
        HillClimb(dim=0)
    with pytest.raises(ValueError, match="dim=2"):
        HillClimb(dim=2).init(jax.random.PRNGKey(0), SPACE_3D, HillClimb(dim=2).default_params)


def test_memory_passes_through_nested_wrappers():
    """freeze_and_release(with_patience(HillClimb)): the seen/carry hooks are forwarded, so the count
    is the same distinct-point count as without the patience wrapper."""
    problem = table_problem(SPACE_3D, TABLE_3D)
    x0 = jnp.full(3, -5.0)
    direct = freeze_and_release(HillClimb(dim=3), [NAMES], ["t_k", "t_s"])
    nested = freeze_and_release(mg.optim.with_patience(HillClimb(dim=3), 50), [NAMES], ["t_k", "t_s"])
    a = mg.run(problem, direct, x0=x0, iterations=30)
    b = mg.run(problem, nested, x0=x0, iterations=30)
    assert int(a.evaluations) == int(b.evaluations) == 36
    np.testing.assert_array_equal(b.best_x, OPT)


def test_the_next_stage_starts_from_the_climbers_own_solution_not_a_tied_best():
    """Kawai et al. start each stage "from the previous stage's solution". On a table where the
    synchronised stage ends at its start (2, 2, 2) beside a tie (1, 1, 1), the released stage must
    climb from (2, 2, 2) (score 0), not from the tie that came first in ask order, whose released
    neighbour (0, 1, 1) scores 5: the old rule (``start="best"``) found it."""
    space = mg.ParamSpace(["t_s", "t_w", "t_k"], [-5.0] * 3, [2.0] * 3, integer=["t_s", "t_w", "t_k"])
    pts = grid_points(space)
    f = -np.abs(pts - 2).sum(1) - 10.0
    f[(pts == 1).all(1) | (pts == 2).all(1)] = 0.0
    f[(pts == [0, 1, 1]).all(1)] = 5.0
    table = table_problem(space, f)

    def final(start):
        opt = mg.optim.freeze_and_release(mg.optim.HillClimb(dim=3, integer=True), [["t_s", "t_w", "t_k"]],
                                          [["t_s"], ["t_w"]], space=space, start=start)
        return float(mg.run(table, opt, key=jax.random.PRNGKey(0), iterations=20, x0=jnp.array([2.0] * 3)).best_f)

    assert final("solution") == 0.0
    assert final("best") == 5.0
