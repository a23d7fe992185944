"""A run's own flow drawn (``airfoil-cosim animate``): the contour with its deflected flap, the
free vortices coloured by circulation, the surface pressure, and the recorded time histories
with a cursor; written as a GIF (pillow), an MP4 (where ffmpeg is found), a self-contained
HTML page with a slider, or a PNG still of the last frame. Needs matplotlib.

Where the frames come from: the scenario runs once, through the FMI 3.0 standalone FMUs, with
the Aerodynamics FMU's arrays recorded at the frames' times (``cp``, ``x_nodes``, ``y_nodes``,
``wake_x``, ``wake_y``, ``wake_gamma``, ``n_wake``: the same solver state whose loads the FMU
reports, the steps those of the full run). The arrays are in the chord frame (x aft of the
leading edge, y up); the earth frame places them with the body's pose (the BodyDynamics
component's ``x``, ``h``, ``theta`` where the scenario has one, else the reference point's
velocity ``u``, ``w`` and ``theta`` integrated between the frames).
"""
from __future__ import annotations

import math
import shutil
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

ARRAYS = ("cp", "x_nodes", "y_nodes", "wake_x", "wake_y", "wake_gamma")
SCALARS = ("n_wake", "CL", "CM", "delta", "u", "w", "theta")
FORMATS = (".gif", ".mp4", ".html", ".png")
FRAMES = ("body", "earth")
WAKE_VIEW = 8.0  # chords of wake shown behind the trailing edge


class AnimationError(ValueError):
    """What cannot be animated, or how (the message says why)."""


@dataclass
class Flow:
    """The frames' flow: per frame (rows), chord frame [m] unless said.

    ``contour`` (x, y) of the nodes, ``cp`` at the panel midpoints, ``wake`` (x, y, gamma) with
    ``n_wake`` valid entries, ``pose`` the reference point's earth position (X forward, Z up)
    [m] and pitch [rad], ``loads`` CL, CM and delta [rad], ``histories`` the recorded scalars
    {name: values at every recorded time}, ``pivot`` the reference point's chord-frame x [m].
    """

    times: np.ndarray
    x: np.ndarray
    y: np.ndarray
    cp: np.ndarray
    wake_x: np.ndarray
    wake_y: np.ndarray
    wake_gamma: np.ndarray
    n_wake: np.ndarray
    pose: np.ndarray
    loads: np.ndarray
    histories: dict
    chord: float
    pivot: float

    def earth(self, k: int, x, y):
        """Chord-frame points of frame k in the earth frame (X forward, Z up) [m]."""
        X, Z, theta = self.pose[k]
        dx, dy = np.asarray(x) - self.pivot, np.asarray(y)
        c, s = math.cos(theta), math.sin(theta)
        return X - dx * c - dy * s, Z - dx * s + dy * c


def aerodynamics_component(system, variables: dict) -> str:
    """The component whose FMU has the arrays (an FMI 3.0 Aerodynamics FMU), or AnimationError."""
    for c in system.components:
        if all(name in variables[c.name] for name in ARRAYS):
            return c.name
    raise AnimationError("no component of this scenario reports the flow's arrays (cp, wake_x, ...): animate "
                         "runs the FMI 3.0 Aerodynamics FMU (the built-in scenarios use it)")


def body_component(system, variables: dict, aero: str) -> str | None:
    """A component giving the pose (BodyDynamics: x, h, theta outputs), or None."""
    for c in system.components:
        v = variables[c.name]
        if c.name != aero and all(n in v and v[n].causality == "output" for n in ("x", "h", "theta")):
            return c.name
    return None


def record_list(system, variables: dict, aero: str, body: str | None) -> list[tuple[str, str]]:
    """What the run records for the frames (beside the scenario's own record)."""
    wanted = [(aero, n) for n in (*ARRAYS, *SCALARS) if n in variables[aero]]
    if body:
        wanted += [(body, n) for n in ("x", "h", "theta")]
    return [key for key in wanted if key not in system.record]


def flow_of(result, system, variables: dict, aero: str, body: str | None) -> Flow:
    """The frames of a run recorded with :func:`record_list`."""
    table, names = result.table(), result.names
    col = {n: k for k, n in enumerate(names)}

    def array(name):
        cols = [k for n, k in col.items() if n.startswith(f"{aero}.{name}[")]
        return table[:, cols]

    def scalar(comp, name):
        key = f"{comp}.{name}"
        return table[:, col[key]] if key in col else np.zeros(len(result.times))

    params = next(c.parameters for c in system.components if c.name == aero)
    chord = float(params.get("chord", variables[aero]["chord"].start))
    x_cg = float(params.get("x_cg", variables[aero]["x_cg"].start))
    times = np.asarray(result.times)
    theta = scalar(aero, "theta")
    if body:
        pose = np.stack([scalar(body, "x"), scalar(body, "h"), scalar(body, "theta")], axis=1)
    else:  # the reference point's velocity (body axes, z down) integrated between the frames
        u, w = scalar(aero, "u"), scalar(aero, "w")
        vx, vz = u * np.cos(theta) + w * np.sin(theta), u * np.sin(theta) - w * np.cos(theta)
        steps = np.diff(times)
        X = np.concatenate([[0.0], np.cumsum(0.5 * steps * (vx[1:] + vx[:-1]))])
        Z = np.concatenate([[0.0], np.cumsum(0.5 * steps * (vz[1:] + vz[:-1]))])
        pose = np.stack([X, Z, theta], axis=1)
    histories = {n: table[:, col[n]] for n in (f"{c}.{v}" for c, v in system.record) if n in col}
    return Flow(times, array("x_nodes"), array("y_nodes"), array("cp"), array("wake_x"), array("wake_y"),
                array("wake_gamma"), scalar(aero, "n_wake").astype(int), pose,
                np.stack([scalar(aero, "CL"), scalar(aero, "CM"), scalar(aero, "delta")], axis=1),
                histories, chord, x_cg * chord)


def run_flow(system, frames: int, stop: float | None = None, progress=None) -> Flow:
    """Run ``system`` (its FMUs the FMI 3.0 standalone ones) recording ``frames`` frames, evenly
    in time from the start to ``stop`` [s] (default the system's)."""
    from . import fmu as fmulib
    from .master import Master
    if stop is not None:
        system.stop = stop
    variables = {c.name: fmulib.describe(c.fmu)[0] for c in system.components}
    aero = aerodynamics_component(system, variables)
    body = body_component(system, variables, aero)
    steps = max(1, round((system.stop - system.start) / system.step))
    if frames > steps + 1:
        raise AnimationError(f"--frames {frames}: the run has {steps + 1} points from t = {system.start:g} to "
                             f"{system.stop:g} s (step {system.step:g} s)")
    system.record = [*system.record, *record_list(system, variables, aero, body)]
    interval = (system.stop - system.start) / max(frames - 1, 1)
    result = Master(system, record_interval=interval).run(progress=progress)
    return flow_of(result, system, variables, aero, body)


# ---------------------------------------------------------------------------------- drawing
def _limits(flow: Flow, points):
    """Fixed axes limits of the flow panel: from the leading edge to the wake's reach (at most
    WAKE_VIEW chords behind the trailing edge), and the height the drawn points take there."""
    c = flow.chord
    wakes = [points(k, flow.wake_x[k, :n], flow.wake_y[k, :n]) for k, n in enumerate(flow.n_wake)]
    xs = np.concatenate([x for x, _ in wakes] + [np.array([c])])
    right = min(max(float(np.percentile(xs, 99)), 1.5 * c), (1.0 + WAKE_VIEW) * c)
    ys = np.concatenate([y[x <= right] for x, y in wakes]
                        + [points(k, flow.x[k], flow.y[k])[1] for k in range(len(flow.times))])
    height = max(float(np.percentile(np.abs(ys), 99)) * 1.3, 0.4 * c)
    return (-0.5 * c, right), height


class Drawing:
    """The figure of one run's frames: ``draw(k)`` sets frame k (artists updated in place)."""

    def __init__(self, flow: Flow, frame: str = "body", dpi: int = 80):
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        from matplotlib import colors
        self.flow, self.frame = flow, frame
        self.fig = plt.figure(figsize=(10, 6.4), dpi=dpi)
        grid = self.fig.add_gridspec(2, 2, height_ratios=[1.25, 1.0], width_ratios=[1.0, 0.025], hspace=0.3,
                                     wspace=0.03, left=0.07, right=0.92, top=0.9, bottom=0.08)
        self.ax = self.fig.add_subplot(grid[0, 0])
        cbar_ax = self.fig.add_subplot(grid[0, 1])
        n_hist = max(1, min(3, len(flow.histories)))
        strip = grid[1, :].subgridspec(1, n_hist + 1, wspace=0.4)
        self.ax_cp = self.fig.add_subplot(strip[0, 0])
        self.ax_hist = [self.fig.add_subplot(strip[0, i + 1]) for i in range(n_hist)]
        g = np.abs(flow.wake_gamma[flow.wake_gamma != 0])
        # the colours span the bulk of the wake: the starting vortex, far stronger, saturates
        scale = float(np.percentile(g, 90)) if g.size else 1.0
        self.norm = colors.Normalize(vmin=-scale, vmax=scale)
        self.limits = _limits(flow, self.points)
        # equal scales: the panel's shape sets the height shown (at least what the wake needs)
        (x0, x1), height = self.limits
        box = self.ax.get_position()
        ratio = (box.height * self.fig.get_figheight()) / (box.width * self.fig.get_figwidth())
        half = max(height, 0.5 * (x1 - x0) * ratio)
        self.limits = ((x0, max(x1, x0 + 2 * half / ratio)), (-half, half))
        self.ax.set_aspect("equal", adjustable="box")
        self.ax.set_xlabel("x aft [m]" if frame == "body" else "flight direction: left; x [m]")
        self.ax.set_ylabel("y [m]")
        (self.contour,) = self.ax.plot([], [], color="k", lw=1.2)
        self.wake = self.ax.scatter([], [], c=[], s=16, cmap="coolwarm", norm=self.norm, edgecolors="none")
        self.fig.colorbar(self.wake, cax=cbar_ax, extend="both", label="vortex circulation [m²/s], clockwise +")
        xm = 0.5 * (flow.x[:, 1:] + flow.x[:, :-1]) / flow.chord
        (self.cp_line,) = self.ax_cp.plot([], [], color="tab:blue", lw=1.0)
        cp = flow.cp[np.isfinite(flow.cp)]
        self.ax_cp.set_xlim(-0.05, 1.05)
        self.ax_cp.set_ylim(max(cp.max(), 1.0) + 0.1 if cp.size else 1.1, min(cp.min(), -1.0) - 0.2 if cp.size else -1)
        self.ax_cp.set_xlabel("x / c")
        self.ax_cp.set_ylabel("cp (suction up)")
        self.ax_cp.grid(True, alpha=0.3)
        self._xm = xm
        self.cursors = []
        for ax, (name, values) in zip(self.ax_hist, list(flow.histories.items())[:n_hist]):
            ax.plot(flow.times, values, lw=1.0)
            ax.set_title(name, fontsize=9)
            ax.tick_params(labelsize=8)
            ax.grid(True, alpha=0.3)
            self.cursors.append(ax.axvline(flow.times[0], color="tab:red", lw=1.0))
        self.caption = self.fig.suptitle("")

    def points(self, k: int, x, y):
        """Frame k's chord-frame points as drawn (the earth frame's flight goes to the left)."""
        if self.frame == "body":
            return np.asarray(x), np.asarray(y)
        X, Z = self.flow.earth(k, x, y)
        X0, Z0, _ = self.flow.pose[k]
        return -(X - X0) + self.flow.pivot, Z - Z0  # the view follows the airfoil

    def draw(self, k: int):
        f = self.flow
        cx, cy = self.points(k, f.x[k], f.y[k])
        self.contour.set_data(cx, cy)
        n = int(f.n_wake[k])
        wx, wy = self.points(k, f.wake_x[k, :n], f.wake_y[k, :n])
        self.wake.set_offsets(np.column_stack([wx, wy]) if n else np.empty((0, 2)))
        self.wake.set_array(f.wake_gamma[k, :n])
        self.ax.set_xlim(*self.limits[0])
        self.ax.set_ylim(*self.limits[1])
        self.cp_line.set_data(self._xm[k], f.cp[k])
        for cursor in self.cursors:
            cursor.set_xdata([f.times[k], f.times[k]])
        cl, cm, delta = f.loads[k]
        self.caption.set_text(f"t = {f.times[k]:.2f} s    CL = {cl:.3f}    CM = {cm:.3f}    "
                              f"δ = {math.degrees(delta):.2f}°    {n} free vortices ({self.frame} frame)")
        return [self.contour, self.wake, self.cp_line, *self.cursors, self.caption]

    def pixels(self, k: int) -> np.ndarray:
        """Frame k as an RGB array (rows from the top)."""
        self.draw(k)
        self.fig.canvas.draw()
        return np.asarray(self.fig.canvas.buffer_rgba())[:, :, :3].copy()

    def to_pixel(self, x, y):
        """Data coordinates of the flow panel as pixel (column, row from the top) after a draw."""
        xy = self.ax.transData.transform(np.column_stack([x, y]))
        height = self.fig.canvas.get_width_height()[1]
        return xy[:, 0], height - xy[:, 1]


def ffmpeg_available() -> bool:
    """Whether matplotlib can write MP4 here (an ffmpeg on the PATH)."""
    from matplotlib import animation
    return bool(shutil.which("ffmpeg")) and animation.writers.is_available("ffmpeg")


def default_suffix() -> str:
    """The animation's default format: MP4 where ffmpeg is found, GIF (pillow) otherwise."""
    return ".mp4" if ffmpeg_available() else ".gif"


def write(flow: Flow, path, fps: int = 20, frame: str = "body", progress: bool | None = None) -> Path:
    """Render the frames into ``path``: by its suffix an animation (.gif, .mp4, .html) or the last
    frame as a still (.png)."""
    from matplotlib import animation
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in FORMATS:
        raise AnimationError(f"{path}: write a {', '.join(FORMATS)} file")
    if suffix == ".mp4" and not ffmpeg_available():
        raise AnimationError(f"{path}: no ffmpeg found for MP4: install ffmpeg, or write a .gif or .html")
    drawing = Drawing(flow, frame)
    count = len(flow.times)
    path.parent.mkdir(parents=True, exist_ok=True)
    import matplotlib.pyplot as plt
    if suffix == ".png":
        drawing.draw(count - 1)
        drawing.fig.savefig(path)
        plt.close(drawing.fig)
        return path
    anim = animation.FuncAnimation(drawing.fig, drawing.draw, frames=count, interval=1000 / fps, blit=False)
    show = sys.stderr.isatty() if progress is None else progress

    def report(i, n):
        if show:
            sys.stderr.write(f"\r[{'#' * (25 * (i + 1) // max(n, 1)):<25}] frame {i + 1}/{n}")
            if i + 1 == n:
                sys.stderr.write("\n")
            sys.stderr.flush()
    if suffix == ".html":
        text = anim.to_jshtml(fps=fps, default_mode="once")
        path.write_text(f"<!DOCTYPE html>\n<html><head><meta charset='utf-8'><title>{path.stem}</title></head>"
                        f"<body>{text}</body></html>\n", encoding="utf-8")
    else:
        writer = animation.PillowWriter(fps=fps) if suffix == ".gif" else animation.FFMpegWriter(fps=fps)
        anim.save(str(path), writer=writer, progress_callback=report)
    plt.close(drawing.fig)
    return path
