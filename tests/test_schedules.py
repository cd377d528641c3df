import numpy as np
import pytest

from mjxgait.optim import schedules
import mjxgait as mg


@pytest.mark.parametrize(
    "k, w7, w8",
    [(0, 1.0, 1.2), (5, 0.7, 1.1), (10, 0.4, 1.0), (15, 0.1, 0.575), (20, 0.05, 0.15),
     (23, 0.02, 0.06), (25, 0.0, 0.0), (26, 0.0, 0.0), (40, 0.0, 0.0)],
)
def test_rong2009_schedules(k, w7, w8):
    assert float(mg.papers.rong2009.inertia_eq7(k)) == pytest.approx(w7, abs=1e-6)
    assert float(mg.papers.rong2009.inertia_eq8(k)) == pytest.approx(w8, abs=1e-6)


def test_piecewise_linear_reproduces_the_paper_schedules():
    k = np.arange(0, 40)
    eq7 = schedules.piecewise_linear([(0, 1.0), (15, 0.1), (25, 0.0)])
    eq8 = schedules.piecewise_linear([(0, 1.2), (10, 1.0), (20, 0.15), (25, 0.0)])
    np.testing.assert_allclose(eq7(k), mg.papers.rong2009.inertia_eq7(k), atol=1e-6)
    np.testing.assert_allclose(eq8(k), mg.papers.rong2009.inertia_eq8(k), atol=1e-6)
    with pytest.raises(ValueError, match="increasing"):
        schedules.piecewise_linear([(0, 1.0), (0, 0.5)])
