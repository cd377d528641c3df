"""The lima world (issue 39): the shipped and the converged integration setting, the world edits, and
the plain-MuJoCo walk record's measures (stand time, unloaded share of the soles' travel). The slow
tests walk x0 natively (scripts/lima_world.py prints the full tables)."""

import jax.numpy as jnp
import mujoco
import numpy as np
import pytest

from mjxgait import robots
from mjxgait.config import ConfigError, make_config
from mjxgait.papers import lima
from mjxgait.papers.lima import fitness, world
from mjxgait.papers.lima.experiment import FALL_HEIGHT, walk_simulator


def test_worlds_shipped_is_the_default_and_converged_halves_the_timestep():
    r = robots.load(lima.config.MIPSD_ROBOT)
    assert lima.LimaConfig().world == "shipped" and world.in_world(r, "shipped") is r
    c = world.in_world(r, "converged")
    assert c.timestep == pytest.approx(0.001) and r.timestep == pytest.approx(0.002)
    assert c.model.opt.integrator == mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    assert c.substeps == 8 and c.control_period == pytest.approx(r.control_period)
    assert np.array_equal(c.model.jnt_stiffness, r.model.jnt_stiffness)  # only the integration changes
    assert world.in_world(r, "fine").timestep == pytest.approx(c.timestep / 2)
    with pytest.raises(ValueError, match="unknown lima world"):
        world.in_world(r, "moon")
    with pytest.raises(ConfigError):
        make_config(lima.LimaConfig, {"world": "moon"})


def test_mjx_takes_the_converged_world():
    """MJX steps Euler, RK4 and implicitfast: the converged world is one of them."""
    from mujoco import mjx

    c = world.in_world(robots.load(lima.config.MIPSD_ROBOT), "converged")
    mm = mjx.put_model(c.model)
    assert int(mm.opt.integrator) == int(mujoco.mjtIntegrator.mjINT_IMPLICITFAST)
    assert float(mm.opt.timestep) == pytest.approx(world.CONVERGED_TIMESTEP)


@pytest.mark.slow
def test_mjx_does_not_step_the_discrete_integrator():
    """MuJoCo's discrete integrator (implicit stiffness, converged at 2 ms natively) is put on MJX but
    not stepped: why it is a native cross-check and not a world (an eager trace: slow)."""
    from mujoco import mjx

    m = mujoco.MjModel.from_xml_string('<mujoco><option integrator="discrete"/><worldbody><body><joint/>'
                                       '<geom size="0.1" mass="1"/></body></worldbody></mujoco>')
    mm = mjx.put_model(m)
    with pytest.raises(NotImplementedError):
        mjx.step(mm, mjx.make_data(mm))


def test_stiffness_and_friction_edits_change_only_their_fields():
    r = robots.load(lima.config.MIPSD_ROBOT)
    k = robots.with_edits(r, world.stiffness_edit(2.0)).model
    gear = np.array([n.endswith("_gearbox") for n in (k.joint(i).name for i in range(k.njnt))])
    assert np.allclose(k.jnt_stiffness[gear], 80.0) and np.array_equal(k.jnt_stiffness[~gear], r.model.jnt_stiffness[~gear])
    f = robots.with_edits(r, world.floor_friction_edit(1.5)).model
    floor = mujoco.mj_name2id(f, mujoco.mjtObj.mjOBJ_GEOM, "floor")
    assert f.geom_friction[floor, 0] == pytest.approx(1.5)
    assert np.array_equal(np.delete(f.geom_friction, floor, 0), np.delete(r.model.geom_friction, floor, 0))
    with pytest.raises(ValueError):
        world.stiffness_edit(0.0)
    with pytest.raises(ValueError):
        world.floor_friction_edit(-1.0)


def _record(xs, loads, tilt=None):
    """A hand-made record: left sole at x = xs, right sole fixed, left load = loads (weight 10 N)."""
    n = len(xs)
    soles = np.zeros((n, 2, 3))
    soles[:, 0, 0] = xs
    load = np.zeros((n, 2))
    load[:, 0], load[:, 1] = loads, 10.0
    tilt = np.zeros(n) if tilt is None else np.asarray(tilt)
    return world.WalkRecord(0.1, soles, load, tilt, np.full(n, 0.2), 10.0)


def test_unloaded_share_counts_forward_travel_by_the_load_it_moves_under():
    # 1 cm forward under full load (a slide), 2 cm in the air, 1 cm at 0.2 N (< 5 % of 10 N), 1 cm back
    rec = _record([0.0, 0.01, 0.02, 0.03, 0.04, 0.05, 0.04], [10.0, 10.0, 0.0, 0.0, 0.2, 0.2, 0.2])
    light, air = world.unloaded_share(rec, until_s=1.0)
    # steps (load averaged over each step): 10 | 5 | 0 | 0.1 | 0.2 ; the backward step is not travel
    assert light[0] == pytest.approx(3 / 5) and air[0] == pytest.approx(1 / 5)
    assert np.isnan(light[1])  # the right sole never moves
    light2, _ = world.unloaded_share(rec, until_s=0.2)  # only the first two steps
    assert light2[0] == pytest.approx(0.0)


def test_stand_time_is_the_first_frame_past_the_fall_rule():
    rec = _record(np.zeros(6), np.full(6, 10.0), tilt=np.deg2rad([0, 10, 20, 31, 5, 0]))
    assert world.stand_time(rec, 30.0, 0.1) == pytest.approx(0.3)
    assert world.stand_time(rec, 40.0, 0.1) == pytest.approx(0.5)  # never falls: the record's length
    assert world.stand_time(rec, 40.0, 0.25) == pytest.approx(0.0)  # lower than the height limit from the start


def _f_x0(robot, name=lima.config.MIPSD_ROBOT):
    cfg = lima.config.robot_config(name, backend="native")
    out = walk_simulator(cfg, robot).rollout(jnp.asarray(lima.x0()[None], jnp.float32))
    assert not bool(out.fallen[0])
    return float(fitness.walk_distance(out)[0])


@pytest.mark.slow
def test_x0_is_converged_in_the_converged_world_not_in_the_shipped_one():
    """Issue 39 item 1: f(x0) changes by < 2 % between the converged timestep (1 ms) and half of it
    (measured 0.0818 / 0.0807 m: 1.3 %); at the shipped 2 ms it is 0.1148 m, 40 % above the 1 ms walk
    (the gearbox springs are integrated explicitly)."""
    r = robots.load(lima.config.MIPSD_ROBOT)
    shipped, conv = _f_x0(r), _f_x0(world.in_world(r, "converged"))
    half = _f_x0(robots.with_edits(r, robots.option_edit("half", timestep=world.CONVERGED_TIMESTEP / 2)))
    assert abs(conv / half - 1) < 0.02
    assert shipped / conv - 1 > 0.2
    assert shipped == pytest.approx(0.1148, abs=5e-4) and conv == pytest.approx(0.0818, abs=5e-4)


@pytest.mark.slow
def test_walk_record_reproduces_the_pipeline_and_x0_needs_soft_friction():
    """Issue 39 item 2 as measured (neither world passes it yet): the plain loop walks x0 as the
    pipeline does; x0 stands at floor friction 1.0 (here 10 s) but falls before 2 s at 2.0, in the
    converged world as in the shipped one; and most of each sole's forward travel is under load."""
    cfg = lima.LimaConfig()
    base = world.in_world(robots.load(lima.config.MIPSD_ROBOT), "converged")
    out = {}
    for mu, seconds in ((1.0, 10.0), (2.0, 3.0)):
        r = robots.with_edits(base, world.floor_friction_edit(mu)) if mu != 1.0 else base
        sim = walk_simulator(lima.LimaConfig(backend="native", duration=seconds), r)
        rec = world.walk_record(r, np.asarray(sim.controls(jnp.asarray(lima.x0()[None], jnp.float32))[0]))
        out[mu] = (rec, world.stand_time(rec, cfg.fall_tilt_deg, FALL_HEIGHT * r.stand_height))
    rec, t = out[1.0]
    assert world.support_distance(rec, cfg.duration) == pytest.approx(_f_x0(base), abs=2e-4)
    assert t == pytest.approx(10.0)
    assert out[2.0][1] < 2.0
    light, _ = world.unloaded_share(rec, t)
    assert np.all(light < 0.5)  # a slide, not a step: the bar is >= 0.5 per sole


@pytest.mark.slow
def test_the_reidentified_robot_is_converged_and_x0_steps_and_stands_on_every_floor():
    """Issue 39 items 1-2 on the robot re-identified at 1 ms (``models/simtwo_humanoid10_mipsd_1ms.xml``,
    ``scripts/lima_reidentify_probe.py``), with the paper's printed x0: f(x0) changes by < 2 % between its own 1 ms
    and 0.5 ms and lies near the paper's 0.089 m; x0 stands 30 s at floor friction 0.6, 1.0, 1.5 and 2.0; at
    friction 1.0 at least half of each sole's forward travel is unloaded (a step, not a slide). At 2 ms, the
    old robot's timestep, it is not converged (f(x0) over 10 % above the 1 ms walk)."""
    name = lima.config.REIDENTIFIED_ROBOT
    r = robots.load(name)
    assert r.timestep == pytest.approx(world.CONVERGED_TIMESTEP) and world.in_world(r, "converged").timestep == r.timestep
    f1, f_half = _f_x0(r, name), _f_x0(world.in_world(r, "fine"), name)
    assert abs(f1 / f_half - 1) < 0.02
    assert f1 == pytest.approx(0.0892, rel=0.25)
    cfg = lima.config.robot_config(name, backend="native", duration=30.0)
    controls = np.asarray(walk_simulator(cfg, r).controls(jnp.asarray(lima.x0()[None], jnp.float32))[0])
    for mu in (0.6, 1.0, 1.5, 2.0):
        rm = robots.with_edits(r, world.floor_friction_edit(mu))
        rec = world.walk_record(rm, controls)
        t = world.stand_time(rec, cfg.fall_tilt_deg, FALL_HEIGHT * rm.stand_height)
        assert t == pytest.approx(30.0), mu
        if mu == 1.0:
            light, _ = world.unloaded_share(rec, t)
            assert np.all(light >= 0.5), light
    assert _f_x0(robots.with_edits(r, robots.option_edit("2ms", timestep=0.002)), name) / f1 - 1 > 0.1
