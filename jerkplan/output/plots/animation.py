"""``motion.gif``: the motion picture animated, one pose per frame (matplotlib's PillowWriter).

Each frame draws the arm and the base box at one instant (evenly spaced in time, start and
end included), over the same background as the still picture (end-effector path, base origin
path, centre of mass, start and goal) with the start pose as a grey ghost, so the base's turn
reads against it; the strip below moves a marker along the base's turn. The frames are
rendered into memory and the GIF written atomically (:mod:`jerkplan.output.atomic`).
"""

from __future__ import annotations

import math
import tempfile
from pathlib import Path

import numpy as np
from matplotlib.animation import PillowWriter
from matplotlib.artist import Artist
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Polygon

from jerkplan.errors import InputError
from jerkplan.output.atomic import write_files_atomically
from jerkplan.output.plots._common import INK
from jerkplan.output.plots.motion import (
    box_xy,
    chain_xy,
    draw_background,
    draw_pose,
    draw_turn,
    extent,
    views_of,
)
from jerkplan.output.plots.motion_data import RobotMotion, motion_from_result
from jerkplan.output.result_data import ResultData

__all__ = [
    "GIF_DPI",
    "GIF_FRAMES",
    "GIF_SIZE",
    "animation_frames",
    "frame_delay_cs",
    "motion_gif_bytes",
    "write_motion_gif",
    "write_result_gif",
]

#: Frames of the GIF by default.
GIF_FRAMES = 36
#: Shortest frame delay [1/100 s]: browsers show a GIF frame shorter than 2 cs for 10 cs.
MIN_DELAY_CS = 2
#: Size [in] and resolution of the GIF: 640 x 400 px per frame.
GIF_SIZE = (8.0, 5.0)
GIF_DPI = 80
MAX_FRAMES = 400
GHOST = "0.78"


def animation_frames(motion: RobotMotion, frames: int) -> np.ndarray[tuple[int], np.dtype[np.intp]]:
    """The sample shown in each of ``frames`` frames, shape (frames,): the samples nearest
    to evenly spaced times from start to end."""
    times = np.linspace(float(motion.times[0]), float(motion.times[-1]), frames)
    return motion.sample_at(times)


def frame_delay_cs(motion: RobotMotion, frames: int, speed: float = 1.0) -> int:
    """The delay of each frame, in 1/100 s (GIF's unit), so that the GIF plays the motion
    ``speed`` times as fast as it is (1 = real time): the motion's duration / speed over
    ``frames - 1`` intervals, rounded to the centisecond, at least `MIN_DELAY_CS`."""
    duration = float(motion.times[-1] - motion.times[0])
    return max(MIN_DELAY_CS, round(100.0 * duration / (speed * (frames - 1))))


class _Delayed(PillowWriter):
    """PillowWriter with the frame delay in whole centiseconds (it rounds 1000 / fps down)."""

    def __init__(self, delay_cs: int) -> None:
        super().__init__(fps=max(1, round(100 / delay_cs)))  # finish() uses delay_cs
        self.delay_cs = delay_cs

    def finish(self) -> None:
        frames = self._frames  # type: ignore[attr-defined]
        frames[0].save(
            self.outfile, save_all=True, append_images=frames[1:],
            duration=10 * self.delay_cs, loop=0,
        )  # fmt: skip


def motion_gif_bytes(
    motion: RobotMotion, *, frames: int = GIF_FRAMES, speed: float = 1.0, title: str = ""
) -> bytes:
    """The animated GIF of ``motion`` with ``frames`` frames, as bytes (see the module);
    it plays ``speed`` times real time (`frame_delay_cs`), which its title says unless 1."""
    if not 2 <= frames <= MAX_FRAMES:
        raise InputError(f"expected 2 to {MAX_FRAMES} frames, found {frames}", field="frames")
    if not (math.isfinite(speed) and 0.01 <= speed <= 100.0):
        raise InputError(f"expected a speed in [0.01, 100], found {speed:g}", field="speed")
    delay = frame_delay_cs(motion, frames, speed)
    views = views_of(motion)
    fig = Figure(figsize=GIF_SIZE, dpi=GIF_DPI, layout="constrained")
    FigureCanvasAgg(fig)  # a canvas whose pixels can be read back
    grid = fig.add_gridspec(2, len(views), height_ratios=[4.0, 1.2])
    axes = [fig.add_subplot(grid[0, c]) for c in range(len(views))]
    strip = fig.add_subplot(grid[1, :])
    corners = motion.box_corners()
    samples = animation_frames(motion, frames)
    poses: list[tuple[Line2D, Polygon | None]] = []
    for ax, view in zip(axes, views, strict=True):
        draw_pose(ax, motion, corners, 0, view, GHOST, zorder=3.5)  # the start, as a ghost
        draw_background(ax, motion, view, labels=False)
        x0, x1, y0, y1 = extent([motion], view)
        ax.set_xlim(x0, x1)
        ax.set_ylim(y0, y1)
        ax.set_aspect("equal", adjustable="box")
        poses.append(draw_pose(ax, motion, corners, 0, view, "#1f5f8b", zorder=4.5))
    draw_turn(strip, motion, motion.times[[0]])
    strip.set_ylabel("base turn [rad]", fontsize=9)
    (cursor,) = strip.plot([], [], "o", ms=7, color="#1f5f8b", mec=INK, zorder=4)
    turn = motion.base_turn()
    sign = "+" if motion.planar else ""  # a signed yaw, or an angle from the start
    label = fig.suptitle("t = 0.00 s, base turn +0.000 rad", fontsize=10)
    fig.canvas.draw()  # lay out once; every frame keeps that layout
    fig.set_layout_engine("none")
    moving: list[Artist] = [cursor, label, *(a for pair in poses for a in pair if a is not None)]
    _freeze_background(fig, moving)
    with tempfile.TemporaryDirectory(prefix="jerkplan-gif-") as folder:
        path = Path(folder) / "motion.gif"
        writer = _Delayed(delay)
        with writer.saving(fig, str(path), dpi=GIF_DPI):
            for sample in samples:
                s = int(sample)
                for (arm, patch), view in zip(poses, views, strict=True):
                    arm.set_data(*chain_xy(motion, s, view))
                    if patch is not None:
                        patch.set_xy(box_xy(motion, corners, s, view))
                cursor.set_data([motion.times[s]], [turn[s]])
                head = f"{title} — " if title else ""
                if speed != 1.0:
                    head += f"{speed:g}x real time — "
                angle = f"{turn[s]:{sign}.3f} rad"
                label.set_text(f"{head}t = {motion.times[s]:.2f} s, base turn {angle}")
                writer.grab_frame()
        return path.read_bytes()


def _freeze_background(fig: Figure, moving: list[Artist]) -> None:
    """Render everything but ``moving`` once, as a figure image, and hide it: a frame then
    draws one image and the moving artists (about 10 times faster than a full redraw with
    ticks and text)."""
    for artist in moving:
        artist.set_visible(False)
    fig.canvas.draw()
    canvas = fig.canvas
    assert isinstance(canvas, FigureCanvasAgg)
    background = np.asarray(canvas.buffer_rgba()).copy()  # type: ignore[no-untyped-call]
    for ax in fig.axes:
        for child in ax.get_children():
            if child not in moving:
                child.set_visible(False)
        ax.set_axis_off()
    fig.figimage(background, xo=0, yo=0, origin="upper", zorder=-10)
    for artist in moving:
        artist.set_visible(True)


def write_result_gif(
    result: ResultData, folder: Path, *, frames: int | None = None, speed: float = 1.0
) -> Path:
    """``<stem>-motion.gif`` of a result into ``folder`` (``frames`` default ``GIF_FRAMES``),
    playing ``speed`` times real time; returns the file written.

    Raises:
        InputError: the result cannot feed the motion (no result.json, a robot that does not
            load, no base pose), with the reason; nothing is written.
    """
    motion = motion_from_result(result)
    count = GIF_FRAMES if frames is None else frames
    path = Path(folder) / f"{result.csv_path.stem}-motion.gif"
    return write_motion_gif(motion, path, frames=count, speed=speed, title=motion.robot_name)


def write_motion_gif(
    motion: RobotMotion,
    path: Path,
    *,
    frames: int = GIF_FRAMES,
    speed: float = 1.0,
    title: str = "",
) -> Path:
    """Write ``motion``'s animated GIF to ``path`` atomically; returns ``path``.

    Raises:
        InputError: ``frames`` outside 2..400, or ``path`` cannot be written.
    """
    data = motion_gif_bytes(motion, frames=frames, speed=speed, title=title)
    path = Path(path)
    try:
        write_files_atomically([(path, data)])
    except OSError as exc:
        raise InputError(f"cannot write: {exc.strerror}", file=path) from None
    return path
