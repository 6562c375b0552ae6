"""Shared look of every figure: sizes, joint colours, titles, knot lines, limits, PNG writing.

matplotlib is used only through :class:`matplotlib.figure.Figure` (no pyplot, no global
state, no backend switch): a bare ``Figure`` renders PNGs with Agg on ``savefig``.
"""

from __future__ import annotations

import io
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib import colormaps
from matplotlib.axes import Axes
from matplotlib.colors import to_hex
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from numpy.typing import NDArray

from jerkplan.errors import InputError
from jerkplan.output.atomic import write_files_atomically
from jerkplan.output.result_data import JointLimits, ResultData

FloatArray = NDArray[np.float64]

#: Every PNG is written at this resolution [dots per inch]; pixel size = inches * DPI.
DPI = 150
#: Figure sizes [in]. One quantity over time: 1200 x 675 px; two stacked panels: 1200 x 900 px;
#: the overview sheet: 1800 x 1650 px.
SIZE_SINGLE = (8.0, 4.5)
SIZE_DOUBLE = (8.0, 6.0)
SIZE_OVERVIEW = (12.0, 11.0)

#: Colour of series that are not a joint (base reaction, end-effector path, GA curves).
INK = "#222222"
KNOT_COLOR = "0.6"
LINE_WIDTH = 1.6
LIMIT_DASH = 5.0  # pt, one dash of a limit line
LIMIT_GAP = 2.5  # pt, the gap after it


def joint_colors(n: int) -> list[str]:
    """One colour per joint, index = model order, the same in every figure (tab10, tab20)."""
    cmap = colormaps["tab10" if n <= 10 else "tab20"]
    k = 10 if n <= 10 else 20
    return [to_hex(cmap(i % k)) for i in range(n)]


def no_columns(result: ResultData, *groups: str) -> str:
    """Why figures of column ``groups`` are skipped: absent, or present but all NaN."""
    blank = [g for g in groups if g in result.blank]
    if blank:
        return f"the {' / '.join(blank)} columns of the CSV hold no numbers (all NaN)"
    return f"no {' / '.join(groups)} columns in the CSV"


def new_figure(size: tuple[float, float]) -> Figure:
    """A figure of fixed size and dpi with constrained layout (nothing clipped)."""
    fig = Figure(figsize=size, dpi=DPI, layout="constrained")
    return fig


def _short(text: str, width: int = 48) -> str:
    """``text`` cut to ``width`` characters with an ellipsis, so that titles never clip."""
    return text if len(text) <= width else text[: width - 1] + "…"


def describe(result: ResultData) -> tuple[str, str]:
    """(who, what): the robot name (else the CSV name), then CSV name, objective and status."""
    document = result.document
    who = _short(result.csv_path.name)
    details: list[str] = []
    if document is not None:
        details.append(who)
        who = _short(document.robot.name)
        objective = document.objective
        details.append(f"{_short(objective.kind, 24)} {objective.value:.4g}")
        details.append(_short(document.status, 16))
    return who, " · ".join(details)


def set_title(fig: Figure, quantity: str, result: ResultData, extra: str = "") -> None:
    """Suptitle "<quantity> — <robot>"; CSV, objective, status below; then ``extra``.

    Infeasible and interrupted results get a red title.
    """
    who, what = describe(result)
    lines = [f"{quantity} — {who}", *(x for x in (what, extra) if x)]
    text = fig.suptitle("\n".join(lines), fontsize=11)
    status = result.document.status if result.document is not None else None
    if status in ("infeasible", "interrupted"):
        text.set_color("#b00000")


def broken(
    time: FloatArray, values: FloatArray, segment: NDArray[np.int64]
) -> tuple[FloatArray, FloatArray]:
    """Insert a NaN between segments so that a jump at a knot is not drawn as a steep line.

    Args:
        time: shape (N,), s.
        values: shape (N,) or (N, k).
        segment: shape (N,), segment index per sample.

    Returns:
        time and values with one NaN row inserted at each segment change: (N + c,), (N + c, ...).
    """
    cuts = np.flatnonzero(np.diff(segment) != 0) + 1
    t = np.insert(time.astype(np.float64), cuts, np.nan)
    v = np.insert(values.astype(np.float64), cuts, np.nan, axis=0)
    return t, v


def mark_knots(ax: Axes, result: ResultData) -> None:
    """Thin vertical lines at the knot times; time axis fitted to the samples."""
    for t in result.knot_times:
        ax.axvline(float(t), color=KNOT_COLOR, lw=0.8, zorder=0.5)
    ax.set_xlim(float(result.time[0]), float(result.time[-1]))
    ax.grid(True, color="0.92", lw=0.6, zorder=0)
    ax.set_axisbelow(True)


def plot_joints(
    ax: Axes,
    result: ResultData,
    values: FloatArray,
    *,
    lw: float = LINE_WIDTH,
    alpha: float = 1.0,
    linestyle: str | tuple[float, tuple[float, ...]] = "-",
    suffix: str = "",
) -> None:
    """Each joint's column of ``values`` (shape (N, n)) over time in its colour, label = name."""
    colors = joint_colors(result.n_joints)
    t, v = broken(result.time, values, result.segment)
    for i, name in enumerate(result.joint_names):
        ax.plot(t, v[:, i], color=colors[i], lw=lw, alpha=alpha, ls=linestyle, label=name + suffix)


OFF_SCALE = 5.0
"""A limit more than this many times the largest |value| is named, not drawn: drawing it
would squash the data into a flat line (a slow arm far from its torque limits)."""


def draw_joint_limits(
    ax: Axes, limits: JointLimits | None, n: int, values: FloatArray | None = None
) -> bool:
    """Dashed horizontal lines at each joint's bounds, in the joint's colour.

    Joints that share a bound take turns along one dashed line (each its own dash), so that
    every joint's colour shows. With ``values`` (shape (N, n)), bounds beyond `OFF_SCALE`
    times the largest |value| are left out and named in a corner note. Returns True when
    any limit was drawn.
    """
    if limits is None:
        return False
    colors = joint_colors(n)
    drawn = False
    reach = float(np.nanmax(np.abs(values))) * OFF_SCALE if values is not None else math.inf
    off_scale: list[float] = []
    for bound in (limits.lower, limits.upper):
        done = np.zeros(n, dtype=bool)
        for i in range(n):
            if done[i] or not math.isfinite(float(bound[i])):
                continue
            if reach > 0.0 and abs(float(bound[i])) > reach:
                off_scale.append(abs(float(bound[i])))
                done[i] = True
                continue
            same = [k for k in range(n) if not done[k] and np.isclose(bound[k], bound[i])]
            step = LIMIT_DASH + LIMIT_GAP
            for rank, k in enumerate(same):
                dash: tuple[float, tuple[float, ...]] = (
                    rank * step,
                    (LIMIT_DASH, step * len(same) - LIMIT_DASH),
                )
                ax.axhline(float(bound[k]), color=colors[k], lw=1.1, ls=dash, zorder=1.5)
                done[k] = True
            drawn = True
    if off_scale:
        ax.text(
            0.01,
            0.97,
            f"limits up to ±{max(off_scale):.4g} off scale",
            transform=ax.transAxes,
            ha="left",
            va="top",
            fontsize=8,
            color="0.35",
        )
    return drawn


def scalar_limit(ax: Axes, value: float | None, *, symmetric: bool = False) -> bool:
    """A dashed line at ``value`` (and ``-value`` if symmetric) in the non-joint ink."""
    if value is None or not math.isfinite(value):
        return False
    for v in (value, -value) if symmetric else (value,):
        ax.axhline(v, color=INK, lw=1.1, ls=(0, (LIMIT_DASH, LIMIT_GAP)), zorder=1.5)
    return True


BINDING = 1e-6
"""A limit binds when its margin (result.json, every instant) is at most this times its bound
(at least 1e-6 in its unit), or it is broken."""

BINDS_COLOR = "crimson"


def binding_instant(result: ResultData, kind: str | None) -> tuple[int | None, float, float] | None:
    """Where limit ``kind`` binds: (joint index or None for a norm, time [s], value), from
    the ``peak`` of result.json's limit entry; None when it does not bind (or no record)."""
    if kind is None or result.document is None:
        return None
    entry = result.document.limits.get(kind)
    if entry is None or entry.peak is None or entry.worst_margin is None:
        return None
    peak = entry.peak
    if entry.worst_margin > BINDING * max(abs(peak.bound), 1.0):
        return None
    joint = result.joint_names.index(peak.channel) if peak.channel in result.joint_names else None
    return joint, peak.time, peak.value


def mark_binding(
    ax: Axes, result: ResultData, kind: str | None, *, scale: float = 1.0, absolute: bool = False
) -> bool:
    """Ring the instant where limit ``kind`` binds (value times ``scale``; its magnitude when
    ``absolute``), labelled "binds"; True when one was drawn."""
    instant = binding_instant(result, kind)
    if instant is None:
        return False
    _, time, value = instant
    y = (abs(value) if absolute else value) * scale
    ax.plot(
        [time], [y], ls="none", marker="o", ms=11, mfc="none", mec=BINDS_COLOR, mew=2.0, zorder=6
    )
    ax.annotate(
        "binds",
        (time, y),
        xytext=(8, 8),
        textcoords="offset points",
        color=BINDS_COLOR,
        fontsize=9,
        zorder=6,
    )
    return True


def key_handles(
    *, limit: bool, knots: bool, limit_color: str = "0.35", binds: bool = False
) -> list[Line2D]:
    """Legend keys for the limit and knot lines (and the ring where a limit binds)."""
    handles: list[Line2D] = []
    if limit:
        handles.append(
            Line2D(
                [], [], color=limit_color, lw=1.1, ls=(0, (LIMIT_DASH, LIMIT_GAP)), label="limit"
            )
        )
    if binds:
        handles.append(
            Line2D(
                [],
                [],
                ls="none",
                marker="o",
                ms=9,
                mfc="none",
                mec=BINDS_COLOR,
                mew=2.0,
                label="limit binds",
            )
        )
    if knots:
        handles.append(Line2D([], [], color=KNOT_COLOR, lw=0.8, label="knot"))
    return handles


def side_legend(
    ax: Axes, extra: Sequence[Line2D] = (), title: str = "", *, own: bool = True
) -> None:
    """A legend right of ``ax``, outside it (never on the data; constrained layout makes room).

    Holds the axes' labelled lines (when ``own``) followed by ``extra``.
    """
    handles: list[Any] = []
    labels: list[str] = []
    if own:
        handles, labels = ax.get_legend_handles_labels()
    ax.legend(
        handles=[*handles, *extra],
        labels=[*labels, *(str(h.get_label()) for h in extra)],
        loc="upper left",
        bbox_to_anchor=(1.015, 1.0),
        borderaxespad=0.0,
        title=title or None,
        fontsize=9,
        title_fontsize=9,
        frameon=False,
        alignment="left",
    )


def plot_folder(out_dir: Path) -> Path:
    """``out_dir``, created if needed.

    Raises:
        InputError: it cannot be created.
    """
    out_dir = Path(out_dir)
    try:
        out_dir.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(f"cannot create the plot folder: {exc.strerror}", file=out_dir) from None
    return out_dir


def save_png(fig: Figure, path: Path) -> None:
    """Write ``fig`` to ``path`` atomically (`jerkplan.output.atomic`)."""
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=DPI, metadata={"Software": "jerkplan"})
    write_files_atomically([(path, buffer.getvalue())])


def hull(points: FloatArray) -> FloatArray:
    """Convex hull (counter-clockwise, shape (h, 2)) of ``points`` (k, 2): the silhouette of
    a projected box (monotone chain)."""
    pts = sorted({(float(x), float(y)) for x, y in np.round(points, 12)})
    if len(pts) <= 2:
        return np.array(pts, dtype=np.float64).reshape(-1, 2)

    def half(seq: list[tuple[float, float]]) -> list[tuple[float, float]]:
        out: list[tuple[float, float]] = []
        for p in seq:
            while len(out) >= 2:
                (ax, ay), (bx, by) = out[-2], out[-1]
                if (bx - ax) * (p[1] - ay) - (by - ay) * (p[0] - ax) > 0.0:
                    break
                out.pop()
            out.append(p)
        return out

    lower, upper = half(pts), half(pts[::-1])
    return np.array(lower[:-1] + upper[:-1], dtype=np.float64)
