"""A force-displacement plot drawn with plotext into a Static.

The plot keeps no data of its own beyond what it was last given: the acquisition thread
stores every sample, and the screen hands this widget a snapshot whenever it repaints (so the
display may skip frames, never data).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import plotext as plt
from rich.text import Text
from textual.widgets import Static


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
) -> str:
    """The plot as ANSI text of ``width`` x ``height`` cells (pure: no widget involved)."""
    fig = plt.figure
    fig.clear()
    fig.theme("simple")
    fig.plot_size(max(width, 20), max(height, 6))
    fig.label("mm", axis="x")
    fig.label("N", axis="y")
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


class FDPlot(Static):
    """Displays a list of :class:`Series`; call :meth:`show` with new data to repaint."""

    DEFAULT_CSS = """
    FDPlot { height: 1fr; min-height: 8; width: 1fr; }
    """

    def __init__(self, *, title: str = "", xlim=None, ylim=None, **kwargs) -> None:
        super().__init__("", **kwargs)
        self._series: list[Series] = []
        self._title = title
        self.xlim = xlim
        self.ylim = ylim

    def show(self, series: list[Series], title: str | None = None) -> None:
        self._series = list(series)
        if title is not None:
            self._title = title
        self._redraw()

    def on_resize(self) -> None:
        self._redraw()

    def _redraw(self) -> None:
        width, height = self.size.width, self.size.height
        if width < 10 or height < 4:
            return
        ansi = render_fd(
            self._series, width, height, title=self._title, xlim=self.xlim, ylim=self.ylim
        )
        self.update(Text.from_ansi(ansi, no_wrap=True))
