"""A force-displacement plot drawn with plotext into a Static.

The drawing itself is :func:`station.reports.terminal.render_fd` (pure, shared with the CLI);
this widget only turns its ANSI text into rich Text. ``Series`` and ``render_fd`` are
re-exported here for the screens that import them from this module.

The plot keeps no data of its own beyond what it was last given: the acquisition thread
stores every sample, and the screen hands this widget a snapshot whenever it repaints (so the
display may skip frames, never data).
"""

from __future__ import annotations

from rich.text import Text
from textual.widgets import Static

from station.reports.terminal import MAX_POINTS, Series, render_fd

__all__ = ["FDPlot", "MAX_POINTS", "Series", "render_fd"]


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
