"""``backend="auto"``: native MuJoCo on a CPU (gain commands included: one rollout call per control
period), MuJoCo Warp on one GPU, MJX-JAX where the rollout needs it (gain commands such as hornby2005's
OPEN-R gait on a GPU, model-field variants, ``observe``, several devices, no warp-lang); MuJoCo Warp's kernel cache folder from ``$MJXGAIT_WARP_CACHE``.

JAX is made to report a GPU by monkeypatching ``jax.default_backend`` (as the simulator reads it);
nothing here compiles physics."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import mjxgait as mg
from mjxgait import robots, sim
from mjxgait.sim import simulator as simulator_lib


@pytest.fixture(scope="module")
def aibo():
    return robots.load("aibo_ers7")


def _stand(robot):
    pose = jnp.asarray(robot.default_pose, jnp.float32)
    return lambda p, t: pose + 0.0 * p[0]


@pytest.fixture
def on_one_gpu(monkeypatch):
    """JAX reports one GPU; warp-lang counts as installed."""
    monkeypatch.setattr(jax, "default_backend", lambda: "gpu")
    monkeypatch.setattr(simulator_lib.devices, "count", lambda: 1)
    monkeypatch.setattr(simulator_lib, "warp_available", lambda: True)
    return monkeypatch


def test_auto_is_native_on_a_cpu(aibo, monkeypatch):
    monkeypatch.setattr(jax, "default_backend", lambda: "cpu")
    assert sim.Simulator(aibo, _stand(aibo)).resolve_backend(1) == "native"
    # hornby2005's OPEN-R gait with eq. 1's gain dip too: native MuJoCo rewrites the gains each step
    assert mg.experiments.get("hornby2005-openr-trot", duration=0.2, switch_s=0.0).simulator.resolve_backend(20) == "native"


def test_auto_is_mujoco_warp_on_one_gpu(aibo, on_one_gpu):
    S = sim.Simulator(aibo, _stand(aibo))
    assert S.resolve_backend(1) == "warp" and S.resolved_backend == "warp"
    # calibration offsets are added to the targets, not compiled into the model: still MuJoCo Warp
    assert S.resolve_backend(1, {"ctrl_offset": np.zeros((2, aibo.nu))}) == "warp"
    # a backend named by the user is kept
    assert sim.Simulator(aibo, _stand(aibo), backend="mjx").resolve_backend(1) == "mjx"
    # the paper experiments without gain commands go to MuJoCo Warp too (rong2009's trot)
    assert mg.experiments.get("rong2009", duration=0.2).simulator.resolved_backend == "warp"


def test_auto_keeps_mjx_where_mujoco_warp_cannot_run_the_rollout(aibo, on_one_gpu):
    # hornby2005's OPEN-R gait modulates the servo gains every control period (eq. 1's gain dip)
    openr = mg.experiments.get("hornby2005-openr-trot", duration=0.2, switch_s=0.0)
    assert openr.simulator.resolve_backend(20) == "mjx"
    # without the dip it sends joint targets only: MuJoCo Warp
    assert mg.experiments.get("hornby2005-openr-trot", gain_dip=False, duration=0.2,
                              switch_s=0.0).simulator.resolve_backend(20) == "warp"
    S = sim.Simulator(aibo, _stand(aibo))
    assert S.resolve_backend(1, {"geom_friction": np.ones((2, aibo.model.ngeom, 3))}) == "mjx"
    closed = sim.Simulator(aibo, lambda p, t, obs: obs[:aibo.nu] * 0.0 + p[0], observe=lambda d: d.qpos[7:])
    assert closed.resolve_backend(1) == "mjx"
    on_one_gpu.setattr(simulator_lib.devices, "count", lambda: 2)  # MuJoCo Warp is not sharded
    assert S.resolve_backend(1) == "mjx"
    on_one_gpu.setattr(simulator_lib.devices, "count", lambda: 1)
    on_one_gpu.setattr(simulator_lib, "warp_available", lambda: False)
    assert S.resolve_backend(1) == "mjx"
    on_one_gpu.setattr(simulator_lib, "warp_available", lambda: True)
    on_one_gpu.setattr(jax, "default_backend", lambda: "tpu")
    assert S.resolve_backend(1) == "mjx"


def test_a_rollout_with_model_variants_resolves_to_mjx(aibo, on_one_gpu):
    """The rollout hands its variants to the choice: model fields -> MJX-JAX, offsets only -> MuJoCo Warp
    (the physics is stubbed: only the backend each call resolved to is recorded)."""
    S = sim.Simulator(aibo, _stand(aibo), duration=0.04)
    seen = []

    def frames(self, params, variants, qvel0, backend, layout):
        seen.append(backend)
        return jnp.zeros((params.shape[0], self.steps + 1, layout.width))

    on_one_gpu.setattr(sim.Simulator, "_frames", frames)
    friction = jnp.ones((1, aibo.model.ngeom, 3))
    S.rollout(jnp.zeros((1, 1)), variants={"geom_friction": friction})
    S.rollout(jnp.zeros((1, 1)), variants={"ctrl_offset": jnp.zeros((1, aibo.nu))})
    assert seen == ["mjx", "warp"]


def test_the_warp_kernel_cache_folder_comes_from_the_environment(tmp_path, monkeypatch):
    warp = pytest.importorskip("warp")
    from warp._src import build

    monkeypatch.delenv(simulator_lib.WARP_CACHE_ENV, raising=False)
    assert simulator_lib.warp_cache_dir() is None
    before = warp.config.kernel_cache_dir
    simulator_lib.configure_warp_cache(warp)  # unset: warp's own default is left alone
    assert warp.config.kernel_cache_dir == before
    monkeypatch.setenv(simulator_lib.WARP_CACHE_ENV, str(tmp_path / "kernels"))
    assert simulator_lib.warp_cache_dir() == str(tmp_path / "kernels")
    monkeypatch.setattr(warp.config, "kernel_cache_dir", before)  # restored after the test
    monkeypatch.setattr(build, "_resolved_kernel_cache_dir", build._resolved_kernel_cache_dir)
    simulator_lib.configure_warp_cache(warp)
    assert str(warp.config.kernel_cache_dir).startswith(str(tmp_path / "kernels"))
