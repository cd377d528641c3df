"""A robot of one's own from the command line with no module of one's own: the built-in ``own``
experiment takes an MJCF path and a generic gait (``mjxgait run own --set robot=... --set
gait=cpg:trot``), sweeps, and renders (a collision-only model's geoms, group 3, drawn); each warning
once per run."""

import ctypes.util
import json
import warnings

import mujoco
import numpy as np
import pytest

import mjxgait as mg
from mjxgait import cli, experiments, robots, viz
from mjxgait.config import ConfigError

# a tiny quadruped, collision-only (every robot geom in group 3, as a collection's collision geoms)
_LEG = """<body pos="{x} {y} 0"><joint name="j{i}" axis="0 1 0" range="-0.8 0.8"/>
<geom type="capsule" size=".01" fromto="0 0 0 0 0 -.1" contype="0" conaffinity="0" group="3" mass=".05"/>
<geom type="sphere" size=".015" pos="0 0 -.1" group="3" mass=".02"/></body>"""
_CORNERS = [(0.08, -0.05), (0.08, 0.05), (-0.08, -0.05), (-0.08, 0.05)]
TINY = ('<mujoco model="tiny"><compiler angle="radian"/><option timestep="0.004"/>'
        '<default><joint damping=".1" armature=".002"/></default><worldbody>'
        '<geom type="plane" size="2 2 .1" rgba=".8 .8 .8 1"/><camera name="side" pos="0 -1 .3" xyaxes="1 0 0 0 .3 1"/>'
        '<body name="trunk" pos="0 0 .2"><freejoint/><geom type="box" size=".1 .05 .02" mass="1" group="3" '
        'rgba="1 0 0 1"/>' + "".join(_LEG.format(x=x, y=y, i=i) for i, (x, y) in enumerate(_CORNERS))
        + "</body></worldbody><actuator>" + "".join(f'<position joint="j{i}" name="a{i}" kp="5" kv=".1"/>'
                                                      for i in range(4)) + "</actuator></mujoco>")
FAST = ["--set", "duration=0.2", "--set", "settle=0.1", "--set", "swarm_size=2", "--set", "backend=native"]


@pytest.fixture(scope="module")
def tiny_xml(tmp_path_factory):
    path = tmp_path_factory.mktemp("own") / "scene.xml"
    path.write_text(TINY)
    return path


def test_the_own_experiment_takes_a_path_and_a_generic_gait(tiny_xml):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", robots.MjcfWarning)
        exp = experiments.get("own", robot=str(tiny_xml), gait="keyframe:3")
    assert exp.config.robot == str(tiny_xml.resolve()) and exp.simulator.fall_tilt_deg == 45.0
    assert exp.problem.space.dim == 1 + 3 * 4 and exp.fitness_unit == "cm/s"
    assert "cpg:trot" in mg.experiment.gait_choices() and "keyframe:4" in mg.experiment.gait_choices()
    with pytest.raises(ConfigError, match="gait must be one of"):
        experiments.get("own", robot=str(tiny_xml), gait="cpg:gallop")
    with pytest.raises(ConfigError, match="no such MJCF file"):
        experiments.get("own", robot=str(tiny_xml.parent / "missing.xml"))
    with pytest.raises(ConfigError, match="an MJCF path or one of"):
        experiments.get("own", robot="no_such_robot")


def test_a_collision_only_robot_is_drawn():
    """Group 3 only: the robot's groups are shown (a shipped model keeps MuJoCo's defaults)."""
    m = mujoco.MjModel.from_xml_string(TINY)
    assert viz.scene_option(m).geomgroup[3] == 1
    default = mujoco.MjvOption().geomgroup
    assert viz.scene_option(robots.load("aibo_ers7").model).geomgroup.tolist() == default.tolist()


def _opengl() -> bool:
    return bool(ctypes.util.find_library("EGL") or ctypes.util.find_library("OSMesa"))


@pytest.mark.slow  # native compiles and a render of the walk
def test_run_sweep_and_render_from_the_cli(tiny_xml, tmp_path, capsys):
    out = tmp_path / "run"
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        assert cli.main(["run", "own", "--set", f"robot={tiny_xml}", "--set", "gait=cpg:trot", "--iterations", "1",
                         "--no-video", "--quiet", "--out", str(out), *FAST]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert np.isfinite(summary["best_fitness"])
    texts = [str(w.message) for w in caught if issubclass(w.category, robots.MjcfWarning)]
    assert len(texts) == len(set(texts))  # each warning once

    spec = tmp_path / "grid.toml"
    spec.write_text(f'experiment = "own"\nseeds = 1\nout = "{tmp_path / "sweep"}"\n[set]\nrobot = "{tiny_xml}"\n'
                    'iterations = 1\nduration = 0.2\nsettle = 0.1\nswarm_size = 2\nbackend = "native"\n'
                    '[grid]\ngait = ["cpg:trot", "cpg:pace"]\n')
    robots.load.cache_clear()  # the sweep loads the robot again: its warnings come once, not per cell
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        assert cli.main(["sweep", str(spec), "--quiet"]) == 0
    for cell in ("gait=cpg:trot", "gait=cpg:pace"):
        assert np.isfinite(json.loads((tmp_path / "sweep" / cell / "summary.json").read_text())["best_fitness"])
    assert len((tmp_path / "sweep" / "sweep.csv").read_text().splitlines()) == 3
    texts = [str(w.message) for w in caught]
    assert len(texts) == len(set(texts)), texts

    gif = tmp_path / "best.gif"
    code = cli.main(["render", str(out), "--out", str(gif)])
    if code != 0 and not _opengl():
        pytest.skip("no OpenGL library: the render itself is not checked")
    assert code == 0 and gif.read_bytes()[:6] in (b"GIF89a", b"GIF87a")
    from PIL import Image

    frame = np.asarray(Image.open(gif).convert("RGB")).astype(int)
    red = frame[..., 0] - np.maximum(frame[..., 1], frame[..., 2])
    assert (red > 100).sum() > 50  # the red trunk (a group-3 geom) is drawn, not only the grey floor


def test_render_of_an_unregistered_folder_says_how(tmp_path):
    (tmp_path / "config.toml").write_text('experiment = "my_trot"\nseeds = 1\nkey = 0\n[config]\nrobot = "x.xml"\n')
    (tmp_path / "best.json").write_text("{}")
    with pytest.raises(ConfigError, match="'my_trot' is not registered.*mjxgait run own"):
        mg.runs.render(tmp_path)


def test_render_takes_the_experiment_of_an_unregistered_folder(tiny_xml, tmp_path, monkeypatch):
    """A folder written from Python for an unregistered experiment renders with the experiment passed in;
    one whose best does not fit that experiment's space is refused by name."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", robots.MjcfWarning)
        exp = experiments.get("own", robot=str(tiny_xml), gait="keyframe:3")
    d = exp.problem.space.dim
    (tmp_path / "config.toml").write_text('experiment = "my_trot"\nseeds = 1\nkey = 0\n[config]\nrobot = "x.xml"\n')
    (tmp_path / "best.json").write_text(json.dumps({"search_vector": [0.1] * d}))
    drawn = {}

    def fake_gif(sim, x, path):
        drawn.update(sim=sim, x=np.asarray(x))
        open(path, "wb").write(b"GIF89a")

    monkeypatch.setattr(viz, "render_gait_gif", fake_gif)
    out = mg.runs.render(tmp_path, experiment=exp)
    assert out.read_bytes() == b"GIF89a" and drawn["sim"] is exp.simulator
    np.testing.assert_allclose(drawn["x"], np.asarray(exp.problem.space.expand(np.full(d, 0.1, np.float32))))
    (tmp_path / "best.json").write_text(json.dumps({"search_vector": [0.1] * (d + 1)}))
    with pytest.raises(ConfigError, match="not the experiment that wrote this folder"):
        mg.runs.render(tmp_path, experiment=exp)
