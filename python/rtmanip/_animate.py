"""The arm drawn moving: a 3-D stick figure of its links from the forward kinematics (the
C++ model of the scenario, ``_core.arm_figure``), the tool's path so far, the contact
planes and the contact force as an arrow, rendered headless with matplotlib (Agg) to a GIF
(Pillow) or to PNG frames.

    sc = rtmanip.load("serial_arm/panda_press_force.yaml")
    sc.run().animate("press.gif")                       # or
    rtmanip.animate(sc, "out/panda_press_force_timeseries.csv", "press.gif")

The frames are the run's samples at ``fps`` frames per second of simulated time divided by
``speed`` (speed 2: twice as fast as the run), the first at t = 0 and the last at or before
the run's end. Needs matplotlib (and Pillow for a GIF; matplotlib depends on it)."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from . import _core


def _table(timeseries) -> dict[str, np.ndarray]:
    """The columns of a run: a Result's timeseries, a pandas DataFrame, a dict of arrays or
    the path of a CSV the command line wrote."""
    if hasattr(timeseries, "timeseries"):
        return timeseries.timeseries
    if isinstance(timeseries, (str, Path)):
        with open(timeseries) as f:
            names = f.readline().strip().split(",")
        data = np.loadtxt(timeseries, delimiter=",", skiprows=1, ndmin=2)
        return {n: data[:, i] for i, n in enumerate(names)}
    if hasattr(timeseries, "columns"):
        return {c: timeseries[c].to_numpy() for c in timeseries.columns}
    return dict(timeseries)


def _joint_columns(table: dict, joints: list[str]) -> np.ndarray:
    cols = []
    for j in joints:
        for unit in ("_rad", "_m"):
            if j + unit in table:
                cols.append(np.asarray(table[j + unit], dtype=float))
                break
        else:
            raise _core.ScenarioError(f"the run has no column {j}_rad (or {j}_m) for joint {j}")
    return np.column_stack(cols)


def frame_rows(t: np.ndarray, fps: float, speed: float) -> np.ndarray:
    """The rows of the samples drawn: at k speed / fps of simulated time, k = 0, 1, ... up to
    the run's end, each the last sample at or before its time."""
    if not (fps > 0 and speed > 0):
        raise ValueError("fps and speed must be > 0")
    step = speed / fps
    times = np.arange(0.0, t[-1] + 1e-9 * step, step)
    return np.clip(np.searchsorted(t, times + 1e-9, side="right") - 1, 0, len(t) - 1)


def animate(scenario, timeseries, path, fps: float = 20.0, speed: float = 1.0,
            size_in: float = 4.0, dpi: int = 80, force_scale_m_per_n: float | None = None,
            elev: float = 25.0, azim: float = -60.0) -> dict:
    """Draws the scenario's arm along a run (``timeseries``: a Result, a DataFrame, a dict of
    columns or a CSV path) and writes ``path``: a GIF where it ends in ``.gif``, else PNG
    frames ``<stem>_0000.png``, ... beside it. Returns a dict: path (the GIF, or the list of
    PNGs), frames, times_s (the sample time of each frame), points (the figure's point
    names), tip_xyz_m (frames x 3) and tip_px (frames x 2: the tip's pixel, column and row
    from the image's top left, where matplotlib projects it)."""
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.figure import Figure
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from mpl_toolkits.mplot3d import proj3d
    from PIL import Image

    from ._scenario import Scenario, load

    sc = scenario if isinstance(scenario, Scenario) else load(scenario)
    table = _table(timeseries)
    t = np.asarray(table["t_s"], dtype=float)
    joints = list(sc.model().joint_names)
    rows = frame_rows(t, fps, speed)
    q = _joint_columns(table, joints)[rows]
    names, xyz, planes = _core.arm_figure(sc.text, sc.file, sc.overrides,
                                          [float(v) for v in q.ravel()])
    pts = np.asarray(xyz, dtype=float).reshape(len(rows), len(names), 3)
    force = None
    if all(f"contact_f{a}_n" in table for a in "xyz"):
        force = np.column_stack([np.asarray(table[f"contact_f{a}_n"], dtype=float)[rows]
                                 for a in "xyz"])

    # Axis limits: a cube around every point drawn (and the tool's whole path).
    lo, hi = pts.reshape(-1, 3).min(axis=0), pts.reshape(-1, 3).max(axis=0)
    centre, half = (lo + hi) / 2, max(float((hi - lo).max()) / 2, 0.05) * 1.1
    if force_scale_m_per_n is None:
        peak = float(np.linalg.norm(force, axis=1).max()) if force is not None else 0.0
        force_scale_m_per_n = 0.5 * half / peak if peak > 0 else 0.0

    fig = Figure(figsize=(size_in, size_in), dpi=dpi)
    canvas = FigureCanvasAgg(fig)
    ax = fig.add_subplot(projection="3d")
    ax.set_xlim(centre[0] - half, centre[0] + half)
    ax.set_ylim(centre[1] - half, centre[1] + half)
    ax.set_zlim(centre[2] - half, centre[2] + half)
    ax.set_box_aspect((1, 1, 1))
    ax.view_init(elev=elev, azim=azim)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_zlabel("z (m)")
    for point, normal in planes:
        # The plane within the axes' cube: a square about the point nearest the cube's centre.
        p, n = np.asarray(point, float), np.asarray(normal, float)
        n = n / np.linalg.norm(n)
        c = centre - np.dot(centre - p, n) * n
        u = np.cross(n, [1.0, 0.0, 0.0] if abs(n[0]) < 0.9 else [0.0, 1.0, 0.0])
        u /= np.linalg.norm(u)
        v = np.cross(n, u)
        s = np.linspace(-half, half, 2)
        a, b = np.meshgrid(s, s)
        sq = c[:, None, None] + u[:, None, None] * a + v[:, None, None] * b
        ax.plot_surface(sq[0], sq[1], sq[2], color="tab:brown", alpha=0.25, linewidth=0)
    (arm,) = ax.plot([], [], [], "o-", color="tab:blue", lw=3, ms=4)
    (trail,) = ax.plot([], [], [], "-", color="tab:orange", lw=1)
    title = ax.set_title("")
    arrow = None

    out = Path(path)
    images, files, tip_px = [], [], []
    for k in range(len(rows)):
        p = pts[k]
        arm.set_data_3d(p[:, 0], p[:, 1], p[:, 2])
        trail.set_data_3d(pts[: k + 1, -1, 0], pts[: k + 1, -1, 1], pts[: k + 1, -1, 2])
        if arrow is not None:
            arrow.remove()
            arrow = None
        if force is not None and np.linalg.norm(force[k]) > 0:
            f = force[k] * force_scale_m_per_n
            arrow = ax.quiver(p[-1, 0], p[-1, 1], p[-1, 2], f[0], f[1], f[2], color="tab:red")
        title.set_text(f"{sc.name}  t = {t[rows[k]]:.2f} s")
        canvas.draw()
        x2, y2, _ = proj3d.proj_transform(p[-1, 0], p[-1, 1], p[-1, 2], ax.get_proj())
        px, py = ax.transData.transform((x2, y2))
        height = canvas.get_width_height()[1]
        tip_px.append((float(px), float(height - py)))
        image = Image.fromarray(np.asarray(canvas.buffer_rgba())[:, :, :3].copy())
        if out.suffix.lower() == ".gif":
            images.append(image)
        else:
            f = out.with_name(f"{out.stem}_{k:04d}.png")
            image.save(f)
            files.append(str(f))
    if images:
        images[0].save(out, save_all=True, append_images=images[1:],
                       duration=max(int(round(1000.0 / fps)), 10), loop=0)
    return {"path": str(out) if images else files, "frames": len(rows),
            "times_s": t[rows], "points": list(names), "tip_xyz_m": pts[:, -1, :],
            "tip_px": np.asarray(tip_px)}
