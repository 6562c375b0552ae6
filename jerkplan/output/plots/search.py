"""The search's figure: GA convergence (the paper's figure 4, plus the best individual)."""

from __future__ import annotations

import math

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.ticker import FuncFormatter

from jerkplan.output.plots._common import (
    INK,
    LINE_WIDTH,
    SIZE_SINGLE,
    new_figure,
    set_title,
    side_legend,
)
from jerkplan.output.result_data import ResultData, ga_history

MEAN_COLOR = "0.55"


def _plain(value: float, _pos: int | None = None) -> str:
    """Tick label of a log axis as a plain number (``20``, ``0.5``, ``3e+05``)."""
    return f"{value:.3g}"


def _sparse(decades: float) -> FuncFormatter:
    """Minor tick labels of a log axis spanning ``decades``: 2, 3, 5 (2, 5 beyond two decades).

    So that labels never crowd; below 0.7 decades every minor tick is labelled.
    """
    keep = (2, 5) if decades > 2 else (2, 3, 5)

    def label(value: float, _pos: int | None = None) -> str:
        mantissa = value / 10 ** math.floor(math.log10(value) + 1e-9)
        return _plain(value) if decades < 0.7 or round(mantissa) in keep else ""

    return FuncFormatter(label)


def missing_history(result: ResultData) -> str | None:
    """Why the convergence figure cannot be drawn, or None."""
    if result.document is None:
        return f"no JSON summary beside the CSV ({result.json_path.name})"
    if all(series is None for series in ga_history(result.document)):
        return f"no GA history in {result.json_path.name} (the GA did not run for this result)"
    return None


def convergence_panel(ax: Axes, result: ResultData) -> None:
    """Best and mean objective per generation (log y when all positive), baseline and bound."""
    document = result.document
    assert document is not None
    best, mean = ga_history(document)
    values: list[np.ndarray[tuple[int], np.dtype[np.float64]]] = []
    for series, label, color, lw in (
        (mean, "population mean", MEAN_COLOR, 1.2),
        (best, "best", INK, LINE_WIDTH),
    ):
        if series is not None:
            ax.plot(np.arange(series.size), series, color=color, lw=lw, label=label)
            values.append(series)
    for value, label, style in (
        (document.baseline.objective, "baseline", (0, (6.0, 2.0, 1.0, 2.0))),
        (document.lower_bound, "lower bound", (0, (1.0, 2.0))),
    ):
        if value is not None:
            ax.axhline(value, color="0.3", lw=1.1, ls=style, label=label)
            values.append(np.array([value]))
    finite = np.concatenate(values)
    finite = finite[np.isfinite(finite)]
    if finite.size and float(finite.min()) > 0:
        ax.set_yscale("log")
        decades = math.log10(float(finite.max()) / float(finite.min()))
        ax.yaxis.set_major_formatter(FuncFormatter(_plain))
        ax.yaxis.set_minor_formatter(_sparse(decades))
    generations = max(v.size for v in (best, mean) if v is not None)
    ax.set_xlim(0, max(generations - 1, 1))
    ax.set_xlabel("generation")
    kind = document.objective.kind
    ax.set_ylabel(f"objective{f' ({kind})' if kind else ''}")
    ax.grid(True, which="major", color="0.9", lw=0.6)
    ax.set_axisbelow(True)


def convergence_figure(result: ResultData) -> Figure:
    """GA convergence over generations, log y (1200 x 675 px)."""
    ga = result.document.ga if result.document is not None else None
    assert ga is not None
    fig = new_figure(SIZE_SINGLE)
    ax = fig.add_subplot()
    convergence_panel(ax, result)
    side_legend(ax)
    settings = [
        text.format(value)
        for text, value in (
            ("seed {}", ga.seed),
            ("population {}", ga.population),
            ("{} generations", ga.generations),
            ("{} evaluations", ga.evaluations),
        )
    ]
    set_title(fig, "GA convergence", result, ", ".join(settings))
    return fig
