"""A standalone reproducer of the MJX-on-CPU deadlock (docs/performance.md: "A known fault, found").

    python scripts/repro_cpu_deadlock.py [--model models/kondo_khr1.xml] [--batch 64] [--steps 100] [--calls 20]

Only mujoco, mujoco-mjx and jax: ``batch`` copies of the model's home keyframe stepped by a jitted
``lax.scan`` of ``vmap(mjx.step)``, called ``calls`` times. On a 2-core machine (jaxlib 0.10.2) a call
can stop inside ``block_until_ready`` with both XLA intra-op workers in the batched LAPACK Cholesky
(``lapack_spotrf_ffi`` -> ``ParallelBatchMap`` -> ``BlockingCounter::Wait``). The script prints each
call's wall time; a call that does not return is the deadlock (attach ``gdb -p PID -batch -ex 'thread
apply all bt'`` to see the stacks).
"""

import argparse
import time

import jax
import mujoco
from mujoco import mjx


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--model", default="models/kondo_khr1.xml")
    ap.add_argument("--batch", type=int, default=64)
    ap.add_argument("--steps", type=int, default=100)
    ap.add_argument("--calls", type=int, default=20)
    a = ap.parse_args()
    m = mujoco.MjModel.from_xml_path(a.model)
    d = mujoco.MjData(m)
    if m.nkey:
        mujoco.mj_resetDataKeyframe(m, d, 0)
    mx, dx = mjx.put_model(m), mjx.put_data(m, d)
    batch = jax.tree.map(lambda x: jax.numpy.broadcast_to(x, (a.batch,) + x.shape), dx)

    @jax.jit
    def run(b):
        return jax.lax.scan(lambda b, _: (jax.vmap(mjx.step, in_axes=(None, 0))(mx, b), None), b, None,
                            length=a.steps)[0]

    print(f"jax {jax.__version__}, {jax.devices()[0].device_kind}, {a.model}: batch {a.batch} x {a.steps} steps per call",
          flush=True)
    for i in range(a.calls):
        t = time.perf_counter()
        batch = jax.block_until_ready(run(batch))
        print(f"call {i}: {time.perf_counter() - t:.2f} s", flush=True)
    print("no deadlock in", a.calls, "calls")


if __name__ == "__main__":
    main()
