"""One sharding policy: the seed axis of run_seeds is split over the devices, padded when it does
not divide, and a gait run needs no collectives between devices (forced CPU devices)."""

import json
import os
import subprocess
import sys

import jax.numpy as jnp
import numpy as np
import pytest

import mjxgait as mg

pytestmark = pytest.mark.slow  # the whole file is `make test-all` only

SCRIPT = r"""
import json, re, jax, jax.numpy as jnp, numpy as np
import mjxgait as mg
from mjxgait import experiments, loop
assert jax.local_device_count() == 2
exp = experiments.get("rong2009", duration=0.024, iterations=2, backend="mjx")
keys = jax.random.split(jax.random.PRNGKey(0), 4)
params, _ = loop.check_params(exp.optimizer, None, 4)
args = mg.devices.shard((keys, params))
hlo = loop._compiled(exp.problem, exp.optimizer, 2, False, None).lower(*args).compile().as_text()
counts = {op: len(re.findall(op + r"(-start)?\(", hlo)) for op in ("all-gather", "all-to-all", "all-reduce", "collective-permute")}
odd = mg.run_seeds(mg.benchmarks.sphere(3), mg.optim.PSO(swarm_size=4), seeds=3, iterations=5, key=jax.random.PRNGKey(1))

import os, tempfile
ck = mg.run_seeds(mg.benchmarks.sphere(3), mg.optim.PSO(swarm_size=4), seeds=3, iterations=5, key=jax.random.PRNGKey(1),
                  checkpoint=os.path.join(tempfile.mkdtemp(), "ck.npz"), checkpoint_every=2)  # padded, chunked
print(json.dumps({"counts": counts, "odd_best": np.asarray(odd.best_f).tolist(), "ck_best": np.asarray(ck.best_f).tolist()}))
"""


def test_gait_run_seeds_on_two_devices_has_no_collectives_and_pads_odd_seed_counts():
    env = dict(os.environ, XLA_FLAGS="--xla_force_host_platform_device_count=2")
    p = subprocess.run([sys.executable, "-c", SCRIPT], env=env, capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr[-3000:]
    out = json.loads(p.stdout.strip().splitlines()[-1])
    # the only cross-device op left: the one-byte "any still iterating" flag of MJX's batched solver
    # while loop (all devices must agree when to stop iterating)
    assert out["counts"] == {"all-gather": 0, "all-to-all": 0, "all-reduce": 1, "collective-permute": 0}, out
    one = mg.run_seeds(mg.benchmarks.sphere(3), mg.optim.PSO(swarm_size=4), seeds=3, iterations=5,
                       key=jnp.asarray(np.array([0, 1], np.uint32)))
    np.testing.assert_allclose(out["odd_best"], np.asarray(one.best_f), rtol=1e-5)
    np.testing.assert_array_equal(out["ck_best"], out["odd_best"])  # checkpointed chunks on 2 devices


def test_pad_and_unpad():
    x = jnp.arange(5.0)
    assert mg.devices.unpad(mg.devices.pad(x, 5), 5).shape == (5,)
