"""SVG path -> Profile.

The SVG is read with svgelements (transforms, units and viewBox applied), so coordinates are
physical: svgelements yields CSS pixels at 96 per inch, converted here to mm. The path is
taken as drawn in the sandbox for the LEFT side of a vertical slider whose head points up
(SVG y grows downward, like Paper.js):

- the end with the larger y (the lower end in the drawing) is P0, the end nearest the base
  spring: s = 0, u = 0;
- s = y(P0) - y: distance up the drawing, mm;
- u = x(P0) - x: offset to the LEFT of the straight edge through P0, toward the left arm, mm
  (``mirror=True`` for a drawing of a right-hand profile: u = x - x(P0)).

Lines are kept exact; quadratic and cubic Beziers and elliptical arcs are flattened with
chords of at most ``chord_mm`` (default 0.05 mm, so the sandbox keeps them unrounded, as it
keeps densely sampled profiles). The path used is the element with id "profile", else the
only path/polyline/line in the file.
"""

from __future__ import annotations

import math
import os
from pathlib import Path

import numpy as np

from station.errors import ProfileError
from station.model.profile import Profile, validate_points

#: svgelements' own mm -> px factor (96 px per inch, rounded as svgelements rounds it).
PX_PER_MM = 3.7795296
DEFAULT_CHORD_MM = 0.05
SNAP_MM = 1e-4


def _shapes(doc):
    import svgelements as se

    for el in doc.elements():
        if isinstance(el, se.Path):
            yield el
        elif isinstance(el, (se.Polyline, se.Polygon, se.SimpleLine)):
            yield se.Path(el)


def load_svg_profile(
    path: str | os.PathLike[str],
    *,
    length_mm: float | None = None,
    mirror: bool = False,
    chord_mm: float = DEFAULT_CHORD_MM,
    fit_length: bool = False,
) -> Profile:
    """Load the profile path of an SVG file (see the module docstring for the axis mapping).

    ``fit_length`` scales s so the profile spans exactly ``length_mm`` (as the sandbox does
    with imported paths); otherwise a path of another length is an error.
    """
    import svgelements as se

    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise ProfileError(f"cannot read profile {path}: {exc.strerror or exc}") from exc
    except UnicodeDecodeError as exc:
        raise ProfileError(f"{path}: not a text SVG file") from exc
    try:
        import io

        doc = se.SVG.parse(io.StringIO(text))
        shapes = list(_shapes(doc))
    except Exception as exc:  # svgelements raises assorted parse errors
        raise ProfileError(f"{path}: not a readable SVG ({type(exc).__name__}: {exc})") from exc
    if not shapes:
        raise ProfileError(f"{path}: no <path>, <polyline> or <line> element found")
    chosen = [s for s in shapes if getattr(s, "id", None) == "profile"]
    if chosen:
        shape = chosen[0]
    elif len(shapes) == 1:
        shape = shapes[0]
    else:
        ids = ", ".join(str(getattr(s, "id", None) or "?") for s in shapes[:6])
        raise ProfileError(f"{path}: {len(shapes)} paths ({ids}); mark the profile with id=\"profile\"")
    pts = _flatten(shape, chord_mm, path)
    return _to_profile(pts, path.stem, length_mm=length_mm, mirror=mirror, fit_length=fit_length, where=str(path))


def _flatten(shape, chord_mm: float, where) -> np.ndarray:
    import svgelements as se

    out: list[tuple[float, float]] = []
    moves = 0
    for seg in shape.segments():
        if isinstance(seg, se.Move):
            moves += 1
            if moves > 1:
                raise ProfileError(f"{where}: the profile path has several subpaths; draw it as one open path")
            out.append((seg.end.x, seg.end.y))
            continue
        if isinstance(seg, se.Close):
            raise ProfileError(f"{where}: the profile path is closed (Z); draw it as an open path")
        if isinstance(seg, se.Line):
            out.append((seg.end.x, seg.end.y))
            continue
        length_px = seg.length(error=1e-6)
        n = max(4, int(math.ceil(length_px / (chord_mm * PX_PER_MM))))
        for t in np.linspace(0.0, 1.0, n + 1)[1:]:
            p = seg.point(float(t))
            out.append((p.x, p.y))
    if len(out) < 2:
        raise ProfileError(f"{where}: the profile path has fewer than 2 points")
    arr = np.asarray(out, dtype=float) / PX_PER_MM
    keep = np.r_[True, np.hypot(*np.diff(arr, axis=0).T) > 1e-9]
    return arr[keep]


def _to_profile(xy_mm: np.ndarray, name: str, *, length_mm, mirror: bool, fit_length: bool, where: str) -> Profile:
    if not np.isfinite(xy_mm).all():
        raise ProfileError(f"{where}: the path has non-finite coordinates")
    from shapely.geometry import LineString

    if len(xy_mm) >= 3 and not LineString(xy_mm).is_simple:
        raise ProfileError(f"{where}: the profile path crosses itself")
    if xy_mm[-1, 1] > xy_mm[0, 1]:
        xy_mm = xy_mm[::-1]  # start at the lower end (larger SVG y)
    x0, y0 = xy_mm[0]
    s = y0 - xy_mm[:, 1]
    u = (xy_mm[:, 0] - x0) if mirror else (x0 - xy_mm[:, 0])
    if fit_length and length_mm is not None and s[-1] > 0:
        s = s * (length_mm / s[-1])
    pts = np.column_stack([u, s])
    # Unit conversions leave ~1e-7 mm of noise; snap the ends to the exact frame values.
    pts[np.abs(pts) < SNAP_MM] = 0.0
    if length_mm is not None and abs(pts[-1, 1] - length_mm) < SNAP_MM:
        pts[-1, 1] = length_mm
    if abs(pts[-1, 0]) < SNAP_MM:
        pts[-1, 0] = 0.0
    try:
        validate_points(pts, name=name, length_mm=length_mm)
    except ProfileError as exc:
        raise ProfileError(f"{where}: {exc} (SVG mapping: s up the drawing from the lower end, u to the left)") from exc
    return Profile(tuple(map(tuple, pts.tolist())), name=name)
