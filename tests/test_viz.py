"""mjxgait.viz on fake histories (fast, no simulation)."""

import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402
import pytest  # noqa: E402

from mjxgait import ParamSpace, viz  # noqa: E402
import mjxgait as mg


def _fake_history(seeds=7, iterations=12, seed=0):
    rng = np.random.default_rng(seed)
    mean = rng.normal(size=(seeds, iterations)).cumsum(axis=1)
    best = np.maximum.accumulate(mean + rng.uniform(0, 2, size=mean.shape), axis=1)
    half = (mean + best) / 2
    return dict(best=best, iteration_best=best, mean=mean, best_half_mean=half)


def test_median_line_and_band_match_numpy():
    import matplotlib.pyplot as plt

    h = _fake_history()
    fig, ax = plt.subplots()
    viz.plot_learning_curves(h, ax=ax)
    lines = ax.get_lines()
    assert len(lines) == 3
    for line, name in zip(lines, ("best", "mean", "best_half_mean")):
        x, y = line.get_data()
        np.testing.assert_array_equal(x, np.arange(12))
        np.testing.assert_allclose(y, np.median(h[name], axis=0))
        assert matplotlib.colors.same_color(line.get_color(), viz.COLORS[name])
    assert len(ax.collections) == 3  # one IQR band per field
    med, lo, hi = viz.curve_stats(h["mean"])
    np.testing.assert_allclose(lo, np.percentile(h["mean"], 25, axis=0))
    np.testing.assert_allclose(hi, np.percentile(h["mean"], 75, axis=0))
    assert np.all(lo <= med) and np.all(med <= hi)
    plt.close(fig)


def test_single_run_and_1d_history():
    import matplotlib.pyplot as plt

    h = _fake_history()
    fig, (a, b) = plt.subplots(1, 2)
    viz.plot_single_run(h, seed=3, ax=a)
    np.testing.assert_allclose(a.get_lines()[0].get_ydata(), h["best"][3])
    assert len(a.collections) == 0  # no band for one seed
    viz.plot_learning_curves({k: v[2] for k, v in h.items()}, ax=b, fields=("mean",))
    np.testing.assert_allclose(b.get_lines()[0].get_ydata(), h["mean"][2])
    plt.close(fig)
    with pytest.raises(ValueError):
        viz.curve_stats(np.zeros((2, 3, 4)))


def test_schedules_plot_matches_eq7_eq8():
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots()
    mg.papers.rong2009.plot_schedules(ax=ax, k_max=30)
    (l7, l8) = ax.get_lines()
    np.testing.assert_allclose(l7.get_ydata(), np.asarray(mg.papers.rong2009.inertia_eq7(np.arange(31))))
    np.testing.assert_allclose(l8.get_ydata()[[0, 10, 20, 25, 30]], [1.2, 1.0, 0.15, 0.0, 0.0], atol=1e-6)
    plt.close(fig)


def test_save_learning_curve_writes_png(tmp_path):
    path = tmp_path / "curve.png"
    viz.save_learning_curve(_fake_history(), path, title="fake")
    data = path.read_bytes()
    assert len(data) > 1000 and data[:8] == b"\x89PNG\r\n\x1a\n"


def test_param_table_has_every_name_and_rounded_value():
    space = ParamSpace(["alpha", "beta_long_name", "c"], [0, -1, 5], [1, 1, 5], constants={"c": 5.0},
                       units={"alpha": "mm"})
    x = np.array([0.123456, -0.98765])
    text = viz.param_table(space, x, digits=3)
    lines = text.splitlines()
    assert len(lines) == 2 + 3
    for name, value in [("alpha", "0.123"), ("beta_long_name", "-0.988"), ("c", "5.000")]:
        row = next(line for line in lines if line.startswith(name + " "))
        assert value in row.split()
    assert len({len(line) for line in lines}) == 1  # aligned columns
    md = viz.param_table_markdown(space, x, digits=2)
    assert md.splitlines()[0].startswith("| parameter")
    assert "| beta_long_name | -0.99 | -1.00 - 1.00 |  |" in md and "| alpha | 0.12 | 0.00 - 1.00 | mm |" in md
    assert text.splitlines()[2].split()[-1] == "mm"


def _skip_only_without_opengl(error):
    """A machine with an OpenGL library (EGL or OSMesa) must render: its failure fails the test; only a
    machine without any skips."""
    import ctypes.util

    if ctypes.util.find_library("EGL") or ctypes.util.find_library("OSMesa"):
        raise error
    pytest.skip(f"no OpenGL library: {error}")


def test_render_frames_of_a_gait(tmp_path):
    """Two frames of the standing Aibo, off-screen (EGL: Mesa on a CPU). The robot is in view: the
    frame is not a uniform image, and the GIF is written."""
    import mujoco

    from mjxgait import robots

    robot = robots.load("aibo_ers7")
    qpos = np.stack([robot.qpos0, robot.qpos0])
    try:
        frames = viz.render_frames(robot, qpos, width=64, height=48)
    except mujoco.FatalError as e:  # pragma: no cover - machines without any OpenGL
        _skip_only_without_opengl(e)
    assert frames.shape == (2, 48, 64, 3) and frames.dtype == np.uint8
    assert frames[0].std() > 5.0
    path = viz.save_gif(frames, tmp_path / "g.gif", fps=10)
    assert path.read_bytes()[:6] in (b"GIF89a", b"GIF87a")


def test_gif_frames_play_in_real_time():
    """GIF delays are whole centiseconds: the frame step makes a frame last exactly that long, so an
    8 ms control period gives 5 steps (40 ms, 25 fps) rather than 6 (48 ms, played as 40 ms: 1.2x)."""
    from mjxgait import viz

    for period, fps in [(0.008, 20.0), (0.012, 20.0), (1 / 30, 10.0), (0.004, 25.0)]:
        step = viz.gif_frame_step(period, fps)
        centis = step * period * 100
        assert abs(centis - round(centis)) < 1e-6, (period, step)
        assert abs(step * period - 1 / fps) <= 0.5 / fps
    assert viz.gif_frame_step(0.008, 20.0) == 5


def test_torso_trace_and_a_model_without_a_track_camera():
    """The ground track is drawn (frames differ with and without it), and a model with no ``track``
    camera renders through a camera that follows its torso."""
    import types

    import mujoco

    from mjxgait import robots, viz

    robot = robots.load("aibo_ers7")
    qpos = np.stack([robot.qpos0] * 3)
    qpos[:, 0] += np.array([0.0, 0.05, 0.10])  # the torso walks 10 cm
    try:
        with_trace = viz.render_frames(robot, qpos, width=64, height=48)
    except mujoco.FatalError as e:  # pragma: no cover - machines without any OpenGL
        _skip_only_without_opengl(e)
    without = viz.render_frames(robot, qpos, width=64, height=48, trace=False)
    assert np.abs(with_trace[-1].astype(int) - without[-1]).sum() > 0
    bare = mujoco.MjModel.from_xml_string(
        "<mujoco><worldbody><geom type='plane' size='1 1 .1'/><body pos='0 0 .1'><freejoint/>"
        "<geom type='box' size='.05 .05 .05' rgba='1 0 0 1'/></body></worldbody></mujoco>")
    frames = viz.render_frames(types.SimpleNamespace(model=bare), np.tile(bare.qpos0, (2, 1)), width=64, height=48)
    assert frames[0].std() > 5.0
    with pytest.raises(ValueError, match="no camera 'side'"):
        viz.render_frames(types.SimpleNamespace(model=bare), bare.qpos0[None], camera="side")


def test_seed_distributions_and_parallel_coordinates():
    import matplotlib

    matplotlib.use("Agg")
    from mjxgait import viz

    ax = viz.plot_seed_distributions({"a": [1.0, 2.0, 3.0], "b": [2.0, 4.0]}, kind="violin")
    assert [t.get_text() for t in ax.get_xticklabels()] == ["a", "b"]
    with pytest.raises(ValueError, match="kind"):
        viz.plot_seed_distributions({"a": [1.0]}, kind="bar")
    space = ParamSpace(["p", "q"], [0, -10], [2, 10])
    x = np.array([[1.0, 0.0], [2.0, 10.0], [0.0, -10.0], [0.5, 5.0]])
    f = np.array([1.0, 3.0, np.nan, 2.0])
    ax = viz.plot_parallel_coordinates(space, x, f, top=0.5)
    lines = [ln.get_ydata().tolist() for ln in ax.lines]
    assert lines == [[0.25, 0.75], [1.0, 1.0]]  # the top 2 of the 3 finite, scaled to the bounds, best last
