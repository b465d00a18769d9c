"""Turn the bench's live trace and an estimate into plot series (press, release, estimate)."""

from __future__ import annotations

import numpy as np

from station.ui.widgets.fdplot import Series

PRESS_COLOR = "cyan"
RELEASE_COLOR = "magenta"
ESTIMATE_COLORS = ("orange", "green")
#: the key to the curves (plotext's own legend box would hide the start of the stroke)
MEASURED_KEY = f"[{PRESS_COLOR}]━ press[/]  [{RELEASE_COLOR}]━ release[/]"
PLOT_KEY = f"{MEASURED_KEY}  [{ESTIMATE_COLORS[0]}]•••[/] [{ESTIMATE_COLORS[1]}]•••[/] estimate"


def fmt_reading(value: float, unit: str) -> str:
    """A reading for a status line: fixed width, a dash when there is none."""
    if value != value:  # NaN: nothing measured yet
        return f"{'–':>7} {unit}"
    return f"{value:7.2f} {unit}"


def trace_series(trace, estimate=None) -> list[Series]:
    """The estimate's two curves, then measured press and release (as far as measured)."""
    # the estimate first: the measured curve is drawn over it and stays readable
    series: list[Series] = estimate_series(estimate) if estimate is not None else []
    if trace is not None and trace.samples:
        d = np.asarray(trace.disp_mm)
        f = np.asarray(trace.force_n)
        direction = np.asarray(trace.direction)
        press = np.where(direction >= 0, f, np.nan)
        release = np.where(direction < 0, f, np.nan)
        series.append(Series(d, press, "", PRESS_COLOR))
        if np.isfinite(release).any():
            series.append(Series(d, release, "", RELEASE_COLOR))
    return series


def estimate_series(estimate) -> list[Series]:
    d = np.asarray(estimate.d_mm)
    return [
        Series(d, np.asarray(estimate.forward_n), "", ESTIMATE_COLORS[0], "dot", lines=False),
        Series(d, np.asarray(estimate.reverse_n), "", ESTIMATE_COLORS[1], "dot", lines=False),
    ]
