"""Plots and tables for optimisation results (matplotlib; safe under the Agg backend).

matplotlib is imported inside the functions, and :mod:`matplotlib.pyplot` only where a new figure
is needed (``ax=None``), so importing this module has no plotting side effects.

* :func:`plot_learning_curves` -- Rong et al. (2009) Fig. 3: best so far (green), swarm mean (red) and
  best-half mean (blue) per iteration; with a leading seed axis the median over seeds and an
  interquartile band.
* :func:`plot_single_run` -- the same curves for one seed.
* :func:`plot_seed_distributions` -- per-seed results of several methods as box plots or violins.
* :func:`plot_parallel_coordinates` -- parameter clusters of the top candidates, scaled to the bounds.
* :func:`param_table` / :func:`param_table_markdown` -- one parameter vector as an aligned table.
* :func:`save_learning_curve` -- :func:`plot_learning_curves` written to a PNG file.
* :func:`render_frames`, :func:`save_gif`, :func:`render_gait_gif` -- a video of one gait, with the
  torso's ground track drawn; :func:`ensure_headless_gl` makes them work without a display in
  either import order of mujoco and mjxgait.

x is the iteration index as in :mod:`mjxgait.loop`: iteration 0 evaluates the initial swarm.
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "axes",
    "COLORS",
    "FIELD_LABELS",
    "curve_stats",
    "ensure_headless_gl",
    "param_table",
    "param_table_markdown",
    "plot_learning_curves",
    "plot_parallel_coordinates",
    "plot_seed_distributions",
    "plot_single_run",
    "render_frames",
    "gif_frame_step",
    "render_gait_gif",
    "save_gif",
    "save_learning_curve",
]

COLORS = {"best": "tab:green", "mean": "tab:red", "best_half_mean": "tab:blue", "iteration_best": "tab:purple"}
"""Line colours per History field (Rong et al. 2009, Fig. 3: best green, swarm mean red, best half blue)."""

FIELD_LABELS = {
    "best": "best so far",
    "iteration_best": "best of iteration",
    "mean": "swarm mean",
    "best_half_mean": "best-half mean",
    "evaluations": "evaluations",
}


def axes(ax, figsize=(6.0, 4.0)):
    """``ax``, or the axes of a new figure when it is None."""
    if ax is not None:
        return ax
    import matplotlib.pyplot as plt

    _, ax = plt.subplots(figsize=figsize)
    return ax


def _field(history, name) -> np.ndarray:
    value = history[name] if isinstance(history, dict) else getattr(history, name)
    return np.asarray(value, dtype=np.float64)


def curve_stats(values, band=(25, 75)):
    """Median and percentile band over the leading (seed) axis of ``values`` (seeds, iterations).

    A 1-D ``values`` (one run) is returned as its own median with no band: ``(values, None, None)``.
    Returns ``(median, low, high)``, each (iterations,).
    """
    v = np.asarray(values, dtype=np.float64)
    if v.ndim == 1:
        return v, None, None
    if v.ndim != 2:
        raise ValueError(f"expected (iterations,) or (seeds, iterations), got shape {v.shape}")
    lo, hi = np.percentile(v, band, axis=0)
    return np.median(v, axis=0), lo, hi


def plot_learning_curves(history, ax=None, fields=("best", "mean", "best_half_mean"), label=None,
                         band=(25, 75), colors=None, linestyle="-"):
    """Learning curves of a :class:`mjxgait.History` (or a dict of arrays).

    Fields with a leading seed axis (seeds, iterations) are drawn as the median over seeds with a
    shaded ``band`` (percentiles, default the interquartile range; ``band=None`` for none); fields
    of shape (iterations,) as a single curve. ``label`` prefixes the legend entries (e.g. "eq. 7");
    ``colors`` overrides :data:`COLORS` per field. Returns the axes; the line data are the medians.
    """
    ax = axes(ax)
    colors = {**COLORS, **(colors or {})}
    for name in fields:
        med, lo, hi = curve_stats(_field(history, name), band if band is not None else (50, 50))
        x = np.arange(med.shape[0])
        text = FIELD_LABELS.get(name, name)
        if label:
            text = f"{label}: {text}"
        color = colors.get(name)
        ax.plot(x, med, linestyle, color=color, label=text)
        if lo is not None and band is not None:
            ax.fill_between(x, lo, hi, color=color, alpha=0.2, linewidth=0)
    ax.set_xlabel("iteration")
    ax.set_ylabel("fitness")
    ax.grid(alpha=0.3)
    ax.legend(fontsize="small")
    return ax


def plot_single_run(history, seed: int = 0, ax=None, fields=("best", "mean", "best_half_mean"), label=None):
    """The learning curves of one seed (row ``seed`` of a seed-batched history)."""
    one = {name: _field(history, name) for name in fields}
    one = {name: (v[seed] if v.ndim == 2 else v) for name, v in one.items()}
    return plot_learning_curves(one, ax=ax, fields=fields, label=label, band=None)


def plot_seed_distributions(values: dict, ax=None, kind: str = "box", ylabel: str = "best fitness"):
    """Per-seed values of several methods or settings side by side: ``values = {label: (seeds,)}``
    as box plots (median, IQR, whiskers at 1.5 IQR, outliers) or violins (``kind="violin"``), with
    every seed drawn as a dot. Returns the axes."""
    if kind not in ("box", "violin"):
        raise ValueError(f"kind must be 'box' or 'violin', got {kind!r}")
    ax = axes(ax)
    labels = list(values)
    data = [np.asarray(values[k], np.float64).reshape(-1) for k in labels]
    pos = np.arange(1, len(labels) + 1)
    if kind == "box":
        ax.boxplot(data, positions=pos, widths=0.5, showfliers=False)
    else:
        ax.violinplot(data, positions=pos, showmedians=True)
    rng = np.random.default_rng(0)
    for x, d in zip(pos, data):
        ax.plot(x + rng.uniform(-0.12, 0.12, d.shape), d, ".", color="k", alpha=0.35, markersize=3)
    ax.set_xticks(pos)
    ax.set_xticklabels(labels, rotation=20, ha="right", fontsize="small")
    ax.set_ylabel(ylabel)
    ax.grid(alpha=0.3, axis="y")
    return ax


def plot_parallel_coordinates(space, x, fitness, ax=None, top: float = 0.1, names=None):
    """Parameter clusters: the top ``top`` fraction of candidates ``x`` (N, D) by ``fitness`` (N,)
    as lines over the search coordinates, each scaled to its bounds (0 = lower, 1 = upper), coloured
    by fitness; a cluster shows as a narrow bundle, a parameter at a bound as lines at 0 or 1.
    Returns the axes."""
    import matplotlib as mpl

    ax = axes(ax, figsize=(max(6.0, 0.5 * space.dim), 4.0))
    x, f = np.asarray(x, np.float64), np.asarray(fitness, np.float64).reshape(-1)
    if x.ndim != 2 or x.shape != (f.shape[0], space.dim):
        raise ValueError(f"x must be (N, {space.dim}) with fitness (N,), got {x.shape} and {f.shape}")
    ok = np.isfinite(f)
    x, f = x[ok], f[ok]
    k = max(1, int(round(top * f.shape[0])))
    idx = np.argsort(f)[::-1][:k]
    u = (x[idx] - space.lower) / (space.upper - space.lower)
    norm = mpl.colors.Normalize(f[idx].min(), f[idx].max() if f[idx].max() > f[idx].min() else f[idx].min() + 1)
    cmap = mpl.colormaps["viridis"]
    for row, fv in zip(u[::-1], f[idx][::-1]):  # the best drawn last, on top
        ax.plot(np.arange(space.dim), row, color=cmap(norm(fv)), alpha=0.5, linewidth=1)
    ax.set_xticks(np.arange(space.dim))
    ax.set_xticklabels(names or space.search_names, rotation=60, ha="right", fontsize="x-small")
    ax.set_ylim(-0.05, 1.05)
    ax.set_ylabel("position in range (0 = lower bound, 1 = upper)")
    ax.set_title(f"top {k} of {f.shape[0]} by fitness", fontsize="small")
    ax.figure.colorbar(mpl.cm.ScalarMappable(norm=norm, cmap=cmap), ax=ax, label="fitness")
    ax.grid(alpha=0.3)
    return ax


def _rows(space, x, digits):
    d = space.to_dict(np.asarray(x))
    lo = dict(zip(space.names, np.asarray(space.full_lower)))
    hi = dict(zip(space.names, np.asarray(space.full_upper)))
    fmt = f"{{:.{int(digits)}f}}"
    return [(n, fmt.format(v), f"{fmt.format(lo[n])} - {fmt.format(hi[n])}", space.units.get(n, ""))
            for n, v in d.items()]


def param_table(space, x, digits: int = 3, markdown: bool = False) -> str:
    """One search vector ``x`` (D,) of ``space`` as a table: name, value, range, unit.

    Every parameter of ``space.to_dict(x)`` (constants included) gets a row; values and bounds are
    formatted with ``digits`` decimals (``f"{v:.{digits}f}"``). Plain text columns are aligned
    (value and range right-aligned); ``markdown=True`` gives a Markdown (GFM) table.
    """
    rows = _rows(space, x, digits)
    head = ("parameter", "value", "range", "unit")
    if markdown:
        lines = ["| " + " | ".join(head) + " |", "|:--|--:|--:|:--|"]
        lines += ["| " + " | ".join(r) + " |" for r in rows]
        return "\n".join(lines)
    w = [max(len(r[i]) for r in [head, *rows]) for i in range(4)]
    fmt = lambda r: f"{r[0]:<{w[0]}}  {r[1]:>{w[1]}}  {r[2]:>{w[2]}}  {r[3]:<{w[3]}}"  # noqa: E731
    return "\n".join([fmt(head), "  ".join("-" * n for n in w), *[fmt(r) for r in rows]])


def param_table_markdown(space, x, digits: int = 3) -> str:
    """:func:`param_table` as Markdown."""
    return param_table(space, x, digits=digits, markdown=True)


def save_learning_curve(history, path, title: str | None = None, ylabel: str = "fitness",
                        fields=("best", "mean", "best_half_mean"), dpi: int = 100):
    """Write :func:`plot_learning_curves` of ``history`` to a PNG at ``path``; returns the path.

    Uses a figure not registered with pyplot (no GUI backend needed, nothing left open).
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(6.0, 4.0))
    FigureCanvasAgg(fig)
    ax = fig.add_subplot(1, 1, 1)
    plot_learning_curves(history, ax=ax, fields=fields)
    ax.set_ylabel(ylabel)
    if title:
        ax.set_title(title)
    fig.tight_layout()
    fig.savefig(path, dpi=dpi, format="png")
    return path


def _camera(model, camera):
    """A named camera if the model has it (``"track"`` by default), else a free camera tracking
    the torso (robots without a ``track`` camera render too)."""
    import mujoco

    name = "track" if camera is None else camera
    if isinstance(name, str) and mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_CAMERA, name) >= 0:
        return name
    if camera is not None:
        raise ValueError(f"the model has no camera {camera!r}")
    cam = mujoco.MjvCamera()
    cam.type = mujoco.mjtCamera.mjCAMERA_TRACKING
    cam.trackbodyid = 1  # the floating base, the first body after the world
    cam.distance, cam.elevation, cam.azimuth = 1.2 * max(model.stat.extent, 0.3), -20.0, 120.0
    return cam


def _add_trace(scene, points, rgba=(0.9, 0.2, 0.1, 1.0), radius=0.004):
    """Append the torso path so far (points (k, 3)) to a MuJoCo scene as small spheres on the floor."""
    import mujoco

    eye = np.eye(3).reshape(-1)
    for q in points:
        if scene.ngeom >= scene.maxgeom:
            break
        mujoco.mjv_initGeom(scene.geoms[scene.ngeom], mujoco.mjtGeom.mjGEOM_SPHERE, np.array([radius, 0, 0]),
                            np.array([q[0], q[1], radius]), eye, np.asarray(rgba, np.float32))
        scene.ngeom += 1


def ensure_headless_gl() -> str | None:
    """Make MuJoCo's renderer work without a display, whatever the import order.

    MuJoCo picks its OpenGL backend once, when ``mujoco`` is first imported, from ``MUJOCO_GL``;
    unset, it picks GLFW, which needs a display. :mod:`mjxgait` sets ``MUJOCO_GL=egl`` at import
    where it is unset and there is no display, but that is too late when ``mujoco`` was imported
    first. On Linux without ``DISPLAY``/``WAYLAND_DISPLAY``, if mujoco chose GLFW because
    ``MUJOCO_GL`` was unset, this switches its renderer to EGL (or OSMesa where only that exists).
    A ``MUJOCO_GL`` the user set is left alone.

    Returns:
      The backend switched to (``"egl"``, ``"osmesa"``) or None (nothing to do).

    Raises:
      RuntimeError: without a display and with neither an EGL nor an OSMesa library (what to
        install or set is in the message), or where MuJoCo's rendering is disabled.
    """
    import ctypes.util
    import os
    import sys

    if not sys.platform.startswith("linux") or os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"):
        return None
    try:
        from mujoco.rendering.classic import gl_context
    except ImportError:  # an older mujoco
        from mujoco import gl_context
    ctx = getattr(gl_context, "GLContext", None)
    seen = str(getattr(gl_context, "_MUJOCO_GL", os.environ.get("MUJOCO_GL", ""))).lower().strip()
    if ctx is None:
        raise RuntimeError(f"MuJoCo's rendering is disabled (MUJOCO_GL={seen!r} when mujoco was imported): set "
                           f"MUJOCO_GL=egl (or osmesa) before importing mujoco")
    if not ctx.__module__.startswith("mujoco.glfw") or seen not in ("", "glfw"):
        return None  # EGL or OSMesa already, or a choice of the user's
    if seen == "glfw":
        raise RuntimeError("MUJOCO_GL=glfw needs a display, and there is none (no DISPLAY): set MUJOCO_GL=egl "
                           "(or osmesa) before importing mujoco")
    for backend, lib in (("egl", "EGL"), ("osmesa", "OSMesa")):
        if not ctypes.util.find_library(lib):
            continue
        try:
            if backend == "egl":
                from mujoco.egl import GLContext
            else:
                from mujoco.osmesa import GLContext
        except (ImportError, OSError, RuntimeError) as e:
            raise RuntimeError(f"mujoco was imported before mjxgait without MUJOCO_GL and there is no display, so it "
                               f"chose GLFW; switching to {backend} failed ({e}): set MUJOCO_GL={backend} before "
                               f"importing mujoco") from None
        gl_context.GLContext = GLContext
        import mujoco

        if hasattr(mujoco, "gl_context"):
            mujoco.gl_context.GLContext = GLContext
        os.environ["MUJOCO_GL"] = backend
        return backend
    raise RuntimeError("no display (DISPLAY unset) and no EGL or OSMesa library for headless rendering: install "
                       "one (e.g. apt-get install libegl1 or libosmesa6) and set MUJOCO_GL=egl or osmesa before "
                       "importing mujoco")


def scene_option(model):
    """The ``mujoco.MjvOption`` frames are drawn with: MuJoCo's defaults (geom groups 0-2 shown),
    and, where none of the robot's geoms (those not on the world body) is in a shown group — a
    collision-only model, its geoms in group 3 or above, as a collection's collision meshes are —
    every group that holds one of them, so the robot is drawn rather than an empty floor."""
    import mujoco

    option = mujoco.MjvOption()
    groups = {int(g) for g, b in zip(model.geom_group, model.geom_bodyid, strict=True) if b != 0}
    if groups and not any(option.geomgroup[g] for g in groups if g < len(option.geomgroup)):
        for g in groups:
            if g < len(option.geomgroup):
                option.geomgroup[g] = 1
    return option


def render_frames(robot, qpos, *, width: int = 480, height: int = 320, camera: str | None = None, every: int = 1,
                  trace: bool = True):
    """RGB frames (T, height, width, 3) uint8 of a recorded trajectory ``qpos`` (T, nq), e.g. from
    :meth:`mjxgait.sim.Simulator.record_qpos`, seen from ``camera`` (default: the model's
    ``track`` camera, else a camera tracking the torso), with the torso's ground track drawn
    (``trace``), in the geom groups of :func:`scene_option` (a collision-only model's robot is
    drawn). Needs an OpenGL context: on a machine without a display, EGL (GPU or Mesa) or
    OSMesa, chosen by ``MUJOCO_GL``, which :mod:`mjxgait` sets to ``egl`` where it is unset; if
    mujoco was imported first (and so chose GLFW, which needs a display) it is switched here
    (:func:`ensure_headless_gl`)."""
    import mujoco

    ensure_headless_gl()
    model = robot.model
    data = mujoco.MjData(model)
    renderer = mujoco.Renderer(model, height, width)
    cam = _camera(model, camera)
    option = scene_option(model)
    qpos = np.asarray(qpos)
    try:
        frames = []
        for t in range(0, qpos.shape[0], every):
            data.qpos[:] = qpos[t]
            mujoco.mj_forward(model, data)
            renderer.update_scene(data, camera=cam, scene_option=option)
            if trace:
                _add_trace(renderer.scene, qpos[: t + 1 : max(1, every), :3])
            frames.append(renderer.render().copy())
    finally:
        renderer.close()
    return np.stack(frames)


def save_gif(frames, path, fps: float = 25.0):
    """Write RGB frames (T, H, W, 3) to an animated GIF (Pillow, a matplotlib dependency)."""
    from PIL import Image

    images = [Image.fromarray(f) for f in np.asarray(frames, np.uint8)]
    images[0].save(path, save_all=True, append_images=images[1:], duration=int(round(1000 / fps)), loop=0)
    return path


def gif_frame_step(control_period: float, fps: float = 20.0) -> int:
    """Control steps per GIF frame for real-time playback near ``fps``: GIF delays are whole
    centiseconds, so the frame time (``step x control_period``) is chosen to be one."""
    target = 1.0 / fps
    steps = range(1, 1 + max(1, int(round(4 * target / control_period))))
    exact = [s for s in steps if abs(s * control_period * 100 - round(s * control_period * 100)) < 1e-6]
    pool = exact or list(steps)
    return min(pool, key=lambda s: abs(s * control_period - target))


def render_gait_gif(simulator, params, path, *, fps: float = 20.0, width: int = 360, height: int = 240):
    """Simulate one candidate (full parameter vector (P,)) through the simulator's rollout path
    (:meth:`mjxgait.sim.Simulator.record_qpos`, its backend) and write a GIF of it that plays in
    real time (the frame time is a whole number of centiseconds, as GIF delays are)."""
    qpos = simulator.record_qpos(params)
    every = gif_frame_step(simulator.robot.control_period, fps)
    frames = render_frames(simulator.robot, qpos, width=width, height=height, every=every)
    return save_gif(frames, path, fps=1.0 / (every * simulator.robot.control_period))
