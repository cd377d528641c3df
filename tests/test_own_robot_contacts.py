"""from_mjcf on models from public collections: explicit <pair> contacts (a humanoid such as the G1
collides only through <contact><pair>) and a home pose checked under the model's own servos."""

import warnings

import mujoco
import numpy as np
import pytest

from mjxgait import robots

pytestmark = pytest.mark.filterwarnings("ignore::mjxgait.robots.MjcfWarning")

# a quadruped of the G1's contact structure: every geom contype=conaffinity=0 (the class defaults of
# a collection's model), the feet touching the floor only through explicit <pair> elements
_PAIR_ONLY = """<mujoco><compiler angle="radian"/><default><geom contype="0" conaffinity="0" mass=".05"/><joint damping=".1" armature=".002"/></default>
<worldbody><geom name="floor" type="plane" size="1 1 .1"/>
<body name="pelvis" pos="0 0 {z}"><freejoint/><geom type="box" size=".1 .05 .02" mass="{mass}"/>
{legs}</body></worldbody>
<contact>{pairs}</contact>
<actuator>{act}</actuator>{key}</mujoco>"""
_LEG = """<body name="leg{i}" pos="{x} {y} 0"><joint name="j{i}" axis="0 1 0" range="-1 1"/>
<geom type="capsule" size=".01" fromto="0 0 0 0 0 -.1"/>
<body name="ankle{i}" pos="0 0 -.1"><joint name="k{i}" axis="0 1 0" range="-1 1"/>
<geom name="foot{i}" type="sphere" size=".015" pos="0 0 -.05"/></body></body>"""
_CORNERS = [(0.08, -0.05), (0.08, 0.05), (-0.08, -0.05), (-0.08, 0.05)]


def pair_only(*, pairs=True, kp=5.0, mass=1.0, key=False, bend=0.0):
    """The pair-only quadruped; ``key``: with a ``home`` keyframe, hips at ``bend`` and knees at
    ``-2 bend`` rad (a crouch the servos must hold against gravity), its feet on the floor."""
    legs = "".join(_LEG.format(x=x, y=y, i=i) for i, (x, y) in enumerate(_CORNERS))
    pair = "".join(f'<pair geom1="foot{i}" geom2="floor"/>' for i in range(4)) if pairs else ""
    act = "".join(f'<position joint="{j}{i}" name="{j}{i}" kp="{kp}" kv="{0.05 * kp}" ctrlrange="-1 1"/>'
                  for i in range(4) for j in "jk")
    z = 0.15 * np.cos(bend) + 0.015 + 0.0005
    home = ""
    if key:
        angles = [bend, -2 * bend] * 4
        q = " ".join(map(str, [0, 0, z, 1, 0, 0, 0] + angles))
        home = f'<keyframe><key name="home" qpos="{q}" ctrl="{" ".join(map(str, angles))}"/></keyframe>'
    return _PAIR_ONLY.format(z=z, mass=mass, legs=legs, pairs=pair, act=act, key=home)


def _load(xml, **kw):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", robots.MjcfWarning)
        return robots.from_mjcf(xml, **kw)


def test_feet_are_found_through_explicit_pairs():
    r = _load(pair_only())
    assert sorted(r.foot_geoms) == [f"foot{i}" for i in range(4)]
    assert [c.name for c in r.chains] == ["rf", "lf", "rh", "lh"]
    assert all(c.joints == (f"j{i}", f"k{i}") for c, i in zip(r.chains, (0, 1, 2, 3), strict=True))
    m = r.model
    assert np.all(m.geom_contype == 0) and np.all(m.geom_conaffinity == 0) and m.npair == 4  # nothing glued on
    d = mujoco.MjData(m)
    d.qpos[:], d.ctrl[:] = r.qpos0, r.default_pose
    for _ in range(250):
        mujoco.mj_step(m, d)
    for g in r.foot_geoms:  # the contact sensors read the pair contacts
        assert d.sensor(f"{g}_contact").data[0] > 0


def test_without_pairs_the_refusal_names_them():
    with pytest.raises(ValueError, match="no <contact><pair>"):
        _load(pair_only(pairs=False))


def test_a_home_pose_the_servos_cannot_hold_is_refused_with_the_gain_that_holds_it():
    """A crouch under servos too weak for the trunk: after a brief native settle the trunk has fallen
    by the generic rule; the refusal gives the measured height and tilt and the gain factor (found on
    a copy: x2 and x4 tried, x4 holds), which servo_gain= applies."""
    weak = pair_only(kp=0.2, key=True, bend=0.45)
    with pytest.raises(ValueError, match=r"sank to -?\d\.\d{3} m \(from 0\.151 m.*tilted up to \d+ degrees.*"
                                         r"servo gains x4: pass servo_gain=4"):
        _load(weak)
    with pytest.warns(robots.MjcfWarning, match=r"servo kp and kv x4"):
        r = robots.from_mjcf(weak, servo_gain=4)
    np.testing.assert_allclose(r.model.actuator_gainprm[:, 0], 0.8)
    np.testing.assert_allclose(r.model.actuator_biasprm[:, 1:3], np.tile([-0.8, -0.04], (8, 1)))
    assert r.rebuildable and robots.with_edits(r).model.actuator_gainprm[0, 0] == pytest.approx(0.8)
    assert _load(pair_only(kp=5.0, key=True, bend=0.45)).stand_height == pytest.approx(0.1506, abs=1e-4)


def test_a_home_pose_no_gain_holds_is_refused():
    with pytest.raises(ValueError, match=r"not even servo gains x16 hold it"):
        _load(pair_only(kp=0.01, mass=3.0, key=True, bend=0.45))


def test_the_home_check_uses_the_generic_fall_rule():
    from mjxgait import fitness
    from mjxgait.robots import discover

    assert (discover.GENERIC_FALL_TILT_DEG, discover.GENERIC_FALL_HEIGHT) == (fitness.GENERIC_FALL_TILT_DEG,
                                                                               fitness.GENERIC_FALL_HEIGHT)


# --- a pair-only humanoid of the G1's structure (no network here: the public G1 cannot be fetched) ---

_G1_LEG = """<body name="{s}_hip" pos="0 {y} -.05"><joint name="{s}_hip_pitch" axis="0 1 0" range="-1 1"/>
<geom type="capsule" size=".02" fromto="0 0 0 0 0 -.2" mass=".5"/>
<body name="{s}_knee" pos="0 0 -.2"><joint name="{s}_knee" axis="0 1 0" range="-1 1"/>
<geom type="capsule" size=".02" fromto="0 0 0 0 0 -.2" mass=".4"/>
<body name="{s}_ankle_roll_link" pos="0 0 -.2"><joint name="{s}_ankle_pitch" axis="0 1 0" range="-1 1"/>
<geom type="box" size=".07 .03 .01" pos=".02 0 -.02" mass=".2"/>
{spheres}</body></body></body>"""
_G1_SPHERE = '<geom name="{s}_foot{k}" type="sphere" size=".005" pos="{x} {y} -.03"/>'
def g1_like(kp=60.0, bend=0.3):
    """A biped of the G1's contact structure: every geom contype=conaffinity=0, four small spheres
    under each foot paired with the floor (<contact><pair>), a pelvis trunk, a crouched ``home``
    keyframe (hips -bend, knees 2 bend, ankles -bend) the servos of stiffness ``kp`` must hold."""
    legs, pairs = "", ""
    for s, y in (("left", .08), ("right", -.08)):
        sp = "".join(_G1_SPHERE.format(s=s, k=k, x=x, y=yy) for k, (x, yy) in enumerate([(.08, .025), (.08, -.025), (-.04, .025), (-.04, -.025)]))
        legs += _G1_LEG.format(s=s, y=y, spheres=sp)
        pairs += "".join(f'<pair geom1="{s}_foot{k}" geom2="floor"/>' for k in range(4))
    acts = "".join(f'<position joint="{s}_{j}" name="{s}_{j}" kp="{kp}" kv="{kp/20}" ctrlrange="-1 1"/>' for s in ("left", "right") for j in ("hip_pitch", "knee", "ankle_pitch"))
    z = .05 + .4 * np.cos(bend) + .0305
    angles = [-bend, 2 * bend, -bend] * 2
    q = " ".join(map(str, [0, 0, z, 1, 0, 0, 0] + angles))
    return f"""<mujoco model="g1_like"><compiler angle="radian"/><option timestep="0.002"/>
<default><geom contype="0" conaffinity="0"/><joint damping="1" armature=".01"/></default>
<worldbody><geom name="floor" type="plane" size="2 2 .1"/><body name="pelvis" pos="0 0 {z}"><freejoint/>
<geom type="box" size=".06 .1 .05" mass="5"/><body name="torso_link" pos="0 0 .1"><geom type="box" size=".05 .1 .1" mass="5"/></body>
{legs}</body></worldbody><contact>{pairs}</contact><actuator>{acts}</actuator>
<keyframe><key name="home" qpos="{q}" ctrl="{' '.join(map(str, angles))}"/></keyframe></mujoco>"""


def test_a_pair_only_biped_of_the_g1s_structure_loads_and_its_weak_home_names_the_gain():
    r = _load(g1_like(kp=60.0))
    assert [c.name for c in r.chains] == ["r", "l"] and r.torso_body == "pelvis" and r.model.npair == 8
    assert {g.rsplit("_", 1)[0] for g in r.foot_geoms} == {"right", "left"}  # a sphere of each foot's pairs
    assert r.chains[0].joints == ("right_hip_pitch", "right_knee", "right_ankle_pitch")
    with pytest.raises(ValueError, match=r"does not stand in its home pose.*servo gains x16: pass servo_gain=16"):
        _load(g1_like(kp=5.0))
    assert _load(g1_like(kp=5.0), servo_gain=16).model.actuator_gainprm[0, 0] == pytest.approx(80.0)
