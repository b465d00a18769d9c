"""Key points of an FD curve, for keys and buttons.

From the samples of one run (displacement in mm from rest, force in N, the stroke direction and
the optional contact channel): the maximum force and where it is, the tactile peak and the force
drop after it, the actuation and release points where the contact switch closes and opens, the
bottom-out and the force at a given displacement. Hysteresis is the loop area ∮F dx of each
complete press/release cycle on the samples themselves (:mod:`station.model.hysteresis`), N·mm.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.signal import find_peaks

from station.errors import AnalysisError
from station.model.curves import (
    BinnedCurve,
    bin_curve,
    direction_masks,
    ranges_of,
    rest_zero_mm,
)
from station.model.hysteresis import hysteresis as loop_hysteresis

#: Grid step for the binned curves used by the key points, mm.
KEYPOINT_STEP_MM = 0.1


@dataclass(frozen=True)
class Point:
    """A point on an FD curve: displacement (mm from rest) and force (N)."""

    disp_mm: float
    force_n: float

    def to_dict(self) -> dict:
        return {"disp_mm": self.disp_mm, "force_n": self.force_n}


@dataclass(frozen=True)
class KeyPoints:
    """Key points of one run."""

    n_samples: int
    press: tuple[int, int] | None
    """First and last sample index of the press samples (inclusive), or None."""
    release: tuple[int, int] | None
    """First and last sample index of the release samples (inclusive), or None."""
    n_press: int
    n_release: int
    zero_mm: float
    """Recorded displacement of the rest position, mm."""
    frame: str
    """Frame of every displacement here: "recorded" (as stored in the run, the calibrated
    zero) or "rest" (mm from the rest position ``zero_mm``)."""
    peak: Point
    """Maximum force of the run and its displacement (what a force gauge reports as peak)."""
    tactile_peak: Point | None
    """First prominent local maximum of the press curve followed by a drop (the click)."""
    valley: Point | None
    """Minimum of the press curve after the tactile peak, before bottom-out."""
    bottom_out: Point | None
    """Where the press curve stiffens into the hard stop, if it does."""
    actuation: Point | None
    """Press sample where the contact channel first closes."""
    release_point: Point | None
    """Release sample where the contact channel opens again."""
    hysteresis_nmm: float | None
    """Mean loop area ∮F dx over the complete press/release cycles, N·mm (None without one)."""
    travel_mm: float
    """Largest displacement reached, mm from the rest position (in either frame)."""
    has_contact_channel: bool
    press_curve: BinnedCurve | None = None
    release_curve: BinnedCurve | None = None
    hysteresis_cycles_nmm: tuple[float, ...] = ()
    """Loop area of each complete cycle, N·mm, in recording order."""

    @property
    def drop_n(self) -> float | None:
        """Force drop after the tactile peak, N."""
        if self.tactile_peak is None or self.valley is None:
            return None
        return self.tactile_peak.force_n - self.valley.force_n

    @property
    def snap_ratio(self) -> float | None:
        """Drop over tactile peak force (the keyboard world's "snap ratio")."""
        d = self.drop_n
        if d is None or self.tactile_peak is None or self.tactile_peak.force_n <= 0:
            return None
        return d / self.tactile_peak.force_n

    def force_at(self, disp_mm: float) -> float | None:
        """Mean press force at ``disp_mm`` (in this object's frame), or None outside the data."""
        if self.press_curve is None:
            return None
        shift = self.zero_mm if self.frame == "recorded" else 0.0
        return self.press_curve.force_at(disp_mm - shift)

    def to_dict(self) -> dict:
        p = lambda pt: None if pt is None else pt.to_dict()  # noqa: E731
        return {
            "n_samples": self.n_samples,
            "press": None if self.press is None else list(self.press),
            "release": None if self.release is None else list(self.release),
            "n_press": self.n_press,
            "n_release": self.n_release,
            "zero_mm": self.zero_mm,
            "frame": self.frame,
            "peak_force_n": self.peak.force_n,
            "peak_disp_mm": self.peak.disp_mm,
            "tactile_peak": p(self.tactile_peak),
            "valley": p(self.valley),
            "drop_n": self.drop_n,
            "snap_ratio": self.snap_ratio,
            "bottom_out": p(self.bottom_out),
            "travel_mm": self.travel_mm,
            "hysteresis_nmm": self.hysteresis_nmm,
            "hysteresis_cycles_nmm": list(self.hysteresis_cycles_nmm),
            "has_contact_channel": self.has_contact_channel,
            "actuation": p(self.actuation),
            "release_point": p(self.release_point),
        }


def _span(mask: np.ndarray) -> tuple[int, int] | None:
    idx = np.flatnonzero(mask)
    return None if idx.size == 0 else (int(idx[0]), int(idx[-1]))


def _first_change(contact: np.ndarray, mask: np.ndarray, to_state: int) -> int | None:
    """Index of the first sample in ``mask`` where contact becomes ``to_state``; the state
    before the first masked sample counts, so a switch closed from the start is no event."""
    idx = np.flatnonzero(mask)
    if idx.size == 0:
        return None
    c = contact[idx]
    prev = np.concatenate(([contact[idx[0] - 1] if idx[0] > 0 else c[0]], c[:-1]))
    hits = np.flatnonzero((c == to_state) & (prev != to_state))
    return int(idx[hits[0]]) if hits.size else None


def find_bottom_out(curve: BinnedCurve, *, stiffening: float = 4.0) -> Point | None:
    """The start of a final stiff stretch of the press curve.

    Local stiffness is the slope between neighbouring filled bins. Bottom-out is the first bin
    of the last run of bins, within the last third of the travel, whose stiffness exceeds
    ``stiffening`` × the median |stiffness| of the curve (and is positive), provided that run
    reaches the end of the data.
    """
    ok = curve.filled
    d, f = curve.d_mm[ok], curve.force_n[ok]
    if d.size < 6:
        return None
    slope = np.diff(f) / np.diff(d)
    ref = float(np.median(np.abs(slope)))
    if ref <= 0:
        ref = float(np.mean(np.abs(slope))) or 1e-9
    steep = slope > stiffening * ref
    runs = ranges_of(steep)
    if not runs or runs[-1][1] != slope.size - 1:
        return None
    a = runs[-1][0]
    if d[a] < d[0] + (d[-1] - d[0]) * (2.0 / 3.0) or runs[-1][1] - a < 1:
        return None
    return Point(float(d[a]), float(f[a]))


def tactile(curve: BinnedCurve, *, until_mm: float | None = None,
            prominence: float = 0.05) -> tuple[Point | None, Point | None]:
    """The tactile peak (first local maximum whose prominence is at least ``prominence`` × the
    force span) and the minimum after it (up to ``until_mm``, e.g. the bottom-out)."""
    ok = curve.filled
    d, f = curve.d_mm[ok], curve.force_n[ok]
    if d.size < 5:
        return None, None
    span = float(np.ptp(f))
    if span <= 0:
        return None, None
    peaks, _ = find_peaks(f, prominence=prominence * span)
    if peaks.size == 0:
        return None, None
    i = int(peaks[0])
    stop = d.size if until_mm is None else int(np.searchsorted(d, until_mm, side="right"))
    if stop <= i + 1:
        return Point(float(d[i]), float(f[i])), None
    j = i + 1 + int(np.argmin(f[i + 1 : stop]))
    if f[j] >= f[i]:
        return Point(float(d[i]), float(f[i])), None
    return Point(float(d[i]), float(f[i])), Point(float(d[j]), float(f[j]))


def key_points(
    disp_mm: np.ndarray,
    force_n: np.ndarray,
    *,
    direction: np.ndarray | None = None,
    contact: np.ndarray | None = None,
    step_mm: float = KEYPOINT_STEP_MM,
    frame: str = "recorded",
) -> KeyPoints:
    """Key points of one run's samples (recorded displacement in mm, force in N).

    The analysis runs on displacements from the rest position (see
    :func:`~station.model.curves.rest_zero_mm`); the points are reported in ``frame``:
    "recorded" (as stored in the run, so that they match the file and the rig's calibrated
    zero) or "rest". A contact channel that never changes state counts as absent. The binned
    ``press_curve``/``release_curve`` are always on the rest frame.
    """
    if frame not in ("recorded", "rest"):
        raise AnalysisError(f"key points: frame must be 'recorded' or 'rest', not {frame!r}")
    x = np.asarray(disp_mm, dtype=float)
    y = np.asarray(force_n, dtype=float)
    if x.shape != y.shape or x.ndim != 1:
        raise AnalysisError("key points: displacement and force must be 1-D and equal length")
    finite = np.isfinite(x) & np.isfinite(y)
    if np.count_nonzero(finite) < 2:
        raise AnalysisError("key points: the run has fewer than two valid samples")
    zero = rest_zero_mm(np.where(finite, x, np.nan), direction)
    x = x - zero
    press, release = direction_masks(np.where(finite, x, np.nan), direction)
    press &= finite
    release &= finite

    shift = zero if frame == "recorded" else 0.0

    def pt(d: float, f: float) -> Point:
        return Point(float(d) + shift, float(f))

    ipk = int(np.flatnonzero(finite)[np.argmax(y[finite])])
    peak = pt(x[ipk], y[ipk])
    travel = float(np.nanmax(x[finite]))

    press_curve = release_curve = None
    tact = valley = bottom = None
    loops = loop_hysteresis(np.where(finite, x, np.nan), np.where(finite, y, np.nan), direction)
    if np.count_nonzero(press) >= 2 and travel > 0:
        grid = np.arange(0.0, travel + step_mm / 2, step_mm)
        if grid.size >= 2:
            press_curve = bin_curve(x[press], y[press], grid)
            bottom = find_bottom_out(press_curve)
            tact, valley = tactile(press_curve, until_mm=None if bottom is None else bottom.disp_mm)
            if np.count_nonzero(release) >= 2:
                release_curve = bin_curve(x[release], y[release], grid)

    has_contact = False
    actuation = release_pt = None
    if contact is not None:
        c = (np.asarray(contact) != 0).astype(np.int8)
        if c.shape == x.shape and c.min() != c.max():
            has_contact = True
            ia = _first_change(c, press, 1)
            ir = _first_change(c, release, 0)
            if ia is not None:
                actuation = pt(x[ia], y[ia])
            if ir is not None:
                release_pt = pt(x[ir], y[ir])

    return KeyPoints(
        n_samples=int(x.size),
        press=_span(press),
        release=_span(release),
        n_press=int(np.count_nonzero(press)),
        n_release=int(np.count_nonzero(release)),
        zero_mm=zero,
        frame=frame,
        peak=peak,
        tactile_peak=None if tact is None else pt(tact.disp_mm, tact.force_n),
        valley=None if valley is None else pt(valley.disp_mm, valley.force_n),
        bottom_out=None if bottom is None else pt(bottom.disp_mm, bottom.force_n),
        actuation=actuation,
        release_point=release_pt,
        hysteresis_nmm=loops.mean_nmm,
        travel_mm=travel,
        has_contact_channel=has_contact,
        press_curve=press_curve,
        release_curve=release_curve,
        hysteresis_cycles_nmm=loops.areas_nmm,
    )
