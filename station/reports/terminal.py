"""Force-displacement plots as terminal text (plotext), shared by the UI and the CLI.

Pure functions of their arguments: no widget, no Textual, no rich. The UI's ``FDPlot``
turns the ANSI text into rich ``Text``; ``station show`` and ``station estimate`` print it
(through :func:`uncolorize` when the output is not a terminal).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import plotext as plt


@dataclass(frozen=True)
class Series:
    """One curve: displacement (mm) against force (N), with a legend label and a colour."""

    disp_mm: np.ndarray
    force_n: np.ndarray
    label: str
    color: str = "cyan"
    marker: str = "braille"
    lines: bool = True
    """Join the points (measured curves); False draws the points alone (the estimate's grid)."""


#: most points drawn per series: plotext's cost grows with the point count, a terminal's
#: resolution does not
MAX_POINTS = 1500


def _chunks(x: np.ndarray, y: np.ndarray) -> list[tuple[list[float], list[float]]]:
    """Contiguous finite stretches (NaN breaks a curve), thinned to MAX_POINTS in all."""
    ok = np.isfinite(x) & np.isfinite(y)
    if not ok.any():
        return []
    step = max(1, int(ok.sum()) // MAX_POINTS)
    edges = np.flatnonzero(np.diff(np.concatenate(([0], ok.astype(np.int8), [0]))))
    out = []
    for start, stop in zip(edges[::2], edges[1::2]):
        idx = np.arange(start, stop, step)
        if idx[-1] != stop - 1:
            idx = np.append(idx, stop - 1)
        if len(idx) >= 2:
            out.append((x[idx].tolist(), y[idx].tolist()))
    return out


def render_fd(
    series: list[Series],
    width: int,
    height: int,
    *,
    title: str = "",
    xlim: tuple[float, float] | None = None,
    ylim: tuple[float, float] | None = None,
    xlabel: str = "mm",
    ylabel: str = "N",
) -> str:
    """The plot as ANSI text of ``width`` x ``height`` cells (at least 20 x 6).

    Each series is split at NaN into finite stretches, thinned to about MAX_POINTS points,
    and labelled once in the legend. ``xlabel``/``ylabel`` name the displacement and force
    axes (the UI's compact "mm"/"N" by default).
    """
    fig = plt.figure
    fig.clear()
    fig.theme("simple")
    fig.plot_size(max(width, 20), max(height, 6))
    fig.label(xlabel, axis="x")
    fig.label(ylabel, axis="y")
    if title:
        fig.title(title)
    for s in series:
        chunks = _chunks(np.asarray(s.disp_mm, float), np.asarray(s.force_n, float))
        for i, (x, y) in enumerate(chunks):
            marker = plt.marker(s.marker, pixel=plt.pixel(foreground=s.color))
            sig = fig.signal(x, y, marker=marker)
            if s.lines:
                sig.lines()
            if s.label and i == 0:
                sig.label(s.label)
            fig.draw(sig)
    if xlim:
        fig.ruler("x").lim(*xlim)
    if ylim:
        fig.ruler("y").lim(*ylim)
    return fig.build().string()


def uncolorize(text: str) -> str:
    """``text`` without its ANSI colour codes (for output that is not a terminal)."""
    return plt.uncolorize(text)
