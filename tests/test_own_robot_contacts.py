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
_PAIR_ONLY = """<mujoco><default><geom contype="0" conaffinity="0" mass=".05"/><joint damping=".1" armature=".002"/></default>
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


def pair_only(*, pairs=True, kp=5.0, mass=1.0, key=False):
    legs = "".join(_LEG.format(x=x, y=y, i=i) for i, (x, y) in enumerate(_CORNERS))
    pair = "".join(f'<pair geom1="foot{i}" geom2="floor"/>' for i in range(4)) if pairs else ""
    act = "".join(f'<position joint="{j}{i}" name="{j}{i}" kp="{kp}" kv="{0.05 * kp}"/>'
                  for i in range(4) for j in "jk")
    z = 0.165 + 0.0005
    home = ""
    if key:
        q = " ".join(map(str, [0, 0, z, 1, 0, 0, 0] + [0.0] * 8))
        home = f'<keyframe><key name="home" qpos="{q}" ctrl="{" ".join(["0"] * 8)}"/></keyframe>'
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
