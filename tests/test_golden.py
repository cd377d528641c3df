"""Golden values: a short seed-0 rong2009 run on each backend, pinned. A refactor that changes the
physics (model, servo, contacts), the gait, the fitness, the PSO or the loop's random-number use
fails here. Values measured on a 2-core x86-64 CPU; both backends are deterministic there, and the
tolerances (0.05 cm/s) only absorb float rounding across CPU types. The 5 s speed of an optimised
reference gait is pinned in tests/test_gaits.py (native)."""

import jax
import numpy as np
import pytest

from mjxgait import experiments

pytestmark = pytest.mark.slow  # the whole file is `make test-all` only


GOLDEN = {
    # backend: (walk s, iterations, best so far per iteration, cm/s)
    "native": (1.0, 3, [25.388, 28.833, 34.918]),
    "mjx": (0.5, 2, [36.327, 36.327]),
}


@pytest.mark.parametrize("backend", sorted(GOLDEN))
def test_seed0_run_is_pinned(backend):
    duration, iterations, best = GOLDEN[backend]
    exp = experiments.get("rong2009", duration=duration, iterations=iterations, backend=backend)
    r = exp.run(seeds=1, key=jax.random.PRNGKey(0))
    np.testing.assert_allclose(np.asarray(r.history.best)[0], best, atol=0.05)
