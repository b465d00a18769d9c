"""Slider edge profiles in the (u, s) frame, their validation and JSON loading.

Frame (``shared/reference/sandbox-estimator.md``): ``s`` (mm) runs along the slider from the
end nearest the base spring (s = 0) toward the slider head; ``u`` (mm) is the outward offset
of the edge from the straight base profile, positive toward that side's arm. A profile is a
polyline with strictly increasing s, starting at (0, 0) and ending at u = 0.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterable, Mapping, Sequence

import numpy as np

from station.errors import ProfileError

#: Default profile length, mm: base buffer 4.5 + travel 10 + top buffer 2 (the sandbox's).
BASE_BUFFER_MM = 4.5
TOP_BUFFER_MM = 2.0
DEFAULT_LENGTH_MM = BASE_BUFFER_MM + 10.0 + TOP_BUFFER_MM
#: The sandbox's UI limit on |u|, mm (also the side spring's maximum deflection).
MAX_OFFSET_MM = 4.0
#: Tolerance on the endpoint conditions, mm.
END_TOL_MM = 1e-6


def profile_length_mm(travel_mm: float) -> float:
    """Profile length for a slider travel, mm."""
    return BASE_BUFFER_MM + travel_mm + TOP_BUFFER_MM


@dataclass(frozen=True)
class Profile:
    """One side's edge profile: ``points`` are (u_mm, s_mm) with strictly increasing s.

    Construct through :meth:`validated` (or :func:`load_profile`) to get the checks; the
    bare constructor only normalises the points to float tuples.
    """

    points: tuple[tuple[float, float], ...]
    name: str = "profile"
    _array: np.ndarray = field(init=False, repr=False, compare=False, hash=False)

    def __post_init__(self) -> None:
        pts = tuple((float(u), float(s)) for u, s in self.points)
        object.__setattr__(self, "points", pts)
        arr = np.array(pts, dtype=float).reshape(-1, 2)
        arr.setflags(write=False)
        object.__setattr__(self, "_array", arr)

    @property
    def array(self) -> np.ndarray:
        """The points as a read-only (N, 2) array of (u_mm, s_mm)."""
        return self._array

    @property
    def u_mm(self) -> np.ndarray:
        return self._array[:, 0]

    @property
    def s_mm(self) -> np.ndarray:
        return self._array[:, 1]

    @property
    def length_mm(self) -> float:
        """The s extent (last s), mm."""
        return float(self._array[-1, 1]) if len(self._array) else 0.0

    def to_dict(self) -> dict[str, Any]:
        return {"name": self.name, "points": [list(p) for p in self.points]}

    @classmethod
    def from_dict(cls, d: Mapping[str, Any], *, length_mm: float | None = None) -> "Profile":
        """Parse ``{"points": [[u, s], ...], "name": ...}`` and validate."""
        if not isinstance(d, Mapping):
            raise ProfileError("a profile must be a JSON object with a \"points\" list")
        points = d.get("points", d.get("points_us"))
        if points is None:
            raise ProfileError("profile has no \"points\" list of [u, s] pairs (mm)")
        name = d.get("name", "profile")
        return cls.validated(points, name=str(name), length_mm=length_mm)

    @classmethod
    def validated(
        cls,
        points: Iterable[Sequence[float]],
        *,
        name: str = "profile",
        length_mm: float | None = None,
    ) -> "Profile":
        """Build a profile and run every check (see :func:`validate_points`)."""
        arr = _as_array(points, name)
        validate_points(arr, name=name, length_mm=length_mm)
        return cls(tuple(map(tuple, arr.tolist())), name=name)


def _as_array(points: Any, name: str) -> np.ndarray:
    try:
        rows = list(points)
    except TypeError as exc:
        raise ProfileError(f"profile {name!r}: points must be a list of [u, s] pairs") from exc
    for i, row in enumerate(rows):
        if isinstance(row, (str, bytes)) or not hasattr(row, "__len__") or len(row) != 2:
            raise ProfileError(f"profile {name!r}: point {i} is not a [u, s] pair: {row!r}")
    try:
        arr = np.array(rows, dtype=float).reshape(-1, 2)
    except (TypeError, ValueError) as exc:
        raise ProfileError(f"profile {name!r}: points must be numbers ({exc})") from exc
    return arr


def validate_points(arr: np.ndarray, *, name: str = "profile", length_mm: float | None = None) -> None:
    """Raise :class:`ProfileError` naming the first problem of a (u, s) polyline.

    Checks: at least 2 points, finite numbers, s strictly increasing, first point at s = 0,
    endpoints at u = 0, |u| <= 4 mm, s within [0, length_mm] (and the last point at
    length_mm when given), no self-intersection.
    """
    where = f"profile {name!r}"
    if arr.ndim != 2 or arr.shape[1] != 2 or len(arr) < 2:
        raise ProfileError(f"{where}: needs at least 2 [u, s] points")
    bad = ~np.isfinite(arr).all(axis=1)
    if bad.any():
        i = int(np.argmax(bad))
        raise ProfileError(f"{where}: point {i} has a non-finite number {arr[i].tolist()}")
    u, s = arr[:, 0], arr[:, 1]
    if abs(s[0]) > END_TOL_MM:
        raise ProfileError(f"{where}: must start at s = 0 (starts at s = {s[0]:g} mm)")
    ds = np.diff(s)
    if (ds <= 0).any():
        i = int(np.argmax(ds <= 0)) + 1
        raise ProfileError(
            f"{where}: s must increase strictly along the profile (point {i} at s = {s[i]:g} mm "
            f"follows s = {s[i - 1]:g} mm)"
        )
    if length_mm is not None:
        if s[-1] > length_mm + END_TOL_MM:
            i = int(np.argmax(s > length_mm + END_TOL_MM))
            raise ProfileError(
                f"{where}: point {i} at s = {s[i]:g} mm is outside [0, {length_mm:g}] mm "
                f"(the profile length is base buffer {BASE_BUFFER_MM:g} + travel "
                f"{length_mm - BASE_BUFFER_MM - TOP_BUFFER_MM:g} + top buffer {TOP_BUFFER_MM:g} mm); "
                "move it inside, or give the travel the profile was drawn for (--travel)"
            )
        if abs(s[-1] - length_mm) > END_TOL_MM:
            raise ProfileError(
                f"{where}: must end at s = {length_mm:g} mm (the profile length: base buffer "
                f"{BASE_BUFFER_MM:g} + travel {length_mm - BASE_BUFFER_MM - TOP_BUFFER_MM:g} + top buffer "
                f"{TOP_BUFFER_MM:g} mm), ends at s = {s[-1]:g} mm; add a last point [0, {length_mm:g}] "
                "(see docs/estimator.md, Profiles)"
            )
    big = np.abs(u) > MAX_OFFSET_MM + END_TOL_MM
    if big.any():
        i = int(np.argmax(big))
        raise ProfileError(f"{where}: point {i} has |u| = {abs(u[i]):g} mm > {MAX_OFFSET_MM:g} mm")
    if abs(u[0]) > END_TOL_MM or abs(u[-1]) > END_TOL_MM:
        raise ProfileError(
            f"{where}: the first and last points must be at u = 0 (they are at u = {u[0]:g} and {u[-1]:g} mm)"
        )
    # With s strictly increasing a polyline cannot cross itself; this guards the invariant for
    # callers that build arrays by other means (e.g. the SVG loader checks before sorting).
    if not _is_simple(arr):
        raise ProfileError(f"{where}: the profile crosses itself")


def _is_simple(arr: np.ndarray) -> bool:
    if np.all(np.diff(arr[:, 1]) > 0):
        return True
    from shapely.geometry import LineString

    return bool(LineString(arr).is_simple)


def load_profile(path: str | os.PathLike[str], *, length_mm: float | None = DEFAULT_LENGTH_MM) -> Profile:
    """Load a .json or .svg profile file and validate it against ``length_mm`` (None: any length)."""
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix == ".svg":
        from station.model.svg import load_svg_profile

        return load_svg_profile(path, length_mm=length_mm)
    if suffix != ".json":
        raise ProfileError(f"{path}: unknown profile format {suffix or '(no suffix)'!r}; use .json or .svg")
    from station.model.jsonfile import load_json

    data = load_json(path, what="profile", error=ProfileError)
    if isinstance(data, list):
        data = {"points": data}
    elif isinstance(data, Mapping) and "points" not in data and "profiles" in data:
        # A sandbox export (like the reference fixtures): take the left profile.
        try:
            data = {"name": data.get("case", path.stem), "points": data["profiles"]["left"]["points_us"]}
        except (KeyError, TypeError) as exc:
            raise ProfileError(f"{path}: has \"profiles\" but no profiles.left.points_us") from exc
    if isinstance(data, Mapping) and "name" not in data:
        data = {**data, "name": path.stem}
    try:
        return Profile.from_dict(data, length_mm=length_mm)
    except ProfileError as exc:
        raise ProfileError(f"{path}: {exc}") from exc


def load_sandbox_spring(path: str | os.PathLike[str]) -> bool | None:
    """Whether a sandbox export had its base spring enabled (``spring_enabled``), else None."""
    path = Path(path)
    if path.suffix.lower() != ".json":
        return None
    try:
        value = json.loads(path.read_text(encoding="utf-8")).get("spring_enabled")
    except (OSError, ValueError, AttributeError, RecursionError):
        return None
    return value if isinstance(value, bool) else None


def load_sandbox_right(path: str | os.PathLike[str], *, length_mm: float | None = DEFAULT_LENGTH_MM) -> Profile | None:
    """The RIGHT profile of a double-sided sandbox export (``profiles.right.points_us``), else None.

    Plain profile files (``{"points": ...}``) and single-sided exports give None.
    """
    path = Path(path)
    if path.suffix.lower() != ".json":
        return None
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
        points = data["profiles"]["right"]["points_us"]
    except (OSError, ValueError, KeyError, TypeError, RecursionError):
        return None
    if points is None:
        return None
    try:
        return Profile.validated(points, name=f"{data.get('case', path.stem)}-right", length_mm=length_mm)
    except ProfileError as exc:
        raise ProfileError(f"{path}: right profile: {exc}") from exc


def save_profile(profile: Profile, path: str | os.PathLike[str]) -> Path:
    """Write a profile as JSON."""
    path = Path(path)
    try:
        path.write_text(json.dumps(profile.to_dict()) + "\n", encoding="utf-8")
    except OSError as exc:
        raise ProfileError(f"cannot write profile {path}: {exc.strerror or exc}") from exc
    return path
