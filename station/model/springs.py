"""Spring coefficients: the paper's Tables 1-2, their interpolation, and lab-calibrated tables.

The FEA slopes (N/mm, before the simulation-to-physical correction) are the published
sandbox's values, which carry one more digit than the paper's tables; ``tests/model`` checks
that they round to the paper's FEA and adjusted columns.

Side springs are indexed by ring thickness T (mm) in three families of different geometry
(A: 1.0-1.5, B: 1.6-2.0, C: 2.1-2.5); base springs by width W x thickness T (mm). Like the
sandbox, side slopes interpolate linearly in T and base slopes bilinearly in W x T. Unlike the
sandbox, a side thickness strictly between two families (e.g. 1.55) is refused: it matches no
spring that can be cut.

A :class:`SpringTable` holds either the paper's values or a lab calibration (written by the
fitting code); it is saved as a versioned JSON file (``schema: station-spring-table``).
"""

from __future__ import annotations

import bisect
import datetime as _dt
import json
import math
import os
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Iterable, Mapping

from station.errors import SpringTableError

#: The paper's average simulation-to-physical multiplication factors.
SIDE_FACTOR = 0.57
BASE_FACTOR = 0.49

SCHEMA = "station-spring-table"
SCHEMA_VERSION = 1

#: Side spring ring thickness T (mm) -> FEA slope (N/mm), Table 1 (sandbox digits).
SIDE_FEA: dict[float, float] = {
    1.0: 0.2296, 1.1: 0.3033, 1.2: 0.3905, 1.3: 0.4991, 1.4: 0.6118, 1.5: 0.7361,
    1.6: 0.5325, 1.7: 0.6360, 1.8: 0.7498, 1.9: 0.8735, 2.0: 1.0115,
    2.1: 0.7729, 2.2: 0.8883, 2.3: 1.0113, 2.4: 1.1454, 2.5: 1.2908,
}  # fmt: skip

#: Side spring families: name -> (first T, last T), mm.
SIDE_FAMILIES: dict[str, tuple[float, float]] = {"A": (1.0, 1.5), "B": (1.6, 2.0), "C": (2.1, 2.5)}

#: Base spring (width W, thickness T) (mm) -> FEA reaction force at 10 mm compression (N).
BASE_FEA_FORCE_AT_10MM_N: dict[tuple[float, float], float] = {
    (16.0, 1.0): 3.176, (16.0, 1.2): 5.52, (16.0, 1.4): 8.838, (16.0, 1.6): 13.285, (16.0, 1.8): 19.08,
    (20.0, 1.0): 1.597, (20.0, 1.2): 2.765, (20.0, 1.4): 4.423, (20.0, 1.6): 6.615, (20.0, 1.8): 9.513,
    (24.0, 1.0): 0.911, (24.0, 1.2): 1.58, (24.0, 1.4): 2.518, (24.0, 1.6): 3.747, (24.0, 1.8): 5.416,
}  # fmt: skip

#: Base spring (W, T) -> FEA slope (N/mm), Table 2: the force above divided by 10, computed
#: exactly as the sandbox does so that its floating-point values are reproduced bit for bit.
BASE_FEA: dict[tuple[float, float], float] = {k: f / 10 for k, f in BASE_FEA_FORCE_AT_10MM_N.items()}

#: Table 2's (B) column: the base spring's arm length, mm (informational).
BASE_ARM_LENGTH_MM: dict[tuple[float, float], float] = {
    (16.0, 1.0): 14.14, (16.0, 1.2): 13.75, (16.0, 1.4): 13.35, (16.0, 1.6): 12.96, (16.0, 1.8): 12.56,
    (20.0, 1.0): 18.11, (20.0, 1.2): 17.71, (20.0, 1.4): 17.32, (20.0, 1.6): 16.92, (20.0, 1.8): 16.52,
    (24.0, 1.0): 22.09, (24.0, 1.2): 21.69, (24.0, 1.4): 21.29, (24.0, 1.6): 20.90, (24.0, 1.8): 20.50,
}  # fmt: skip

_EPS_MM = 1e-9


@dataclass(frozen=True)
class SpringEntry:
    """One spring variant of a table.

    ``fea_slope_n_per_mm`` is the simulated slope, ``factor`` the simulation-to-physical
    multiplication factor; the adjusted slope (the coefficient the estimator uses) is their
    product unless a measured ``adjusted_n_per_mm`` is given.
    """

    fea_slope_n_per_mm: float
    factor: float
    adjusted_n_per_mm: float | None = None
    n_samples: int = 0
    date: str | None = None

    @property
    def k_n_per_mm(self) -> float:
        """The adjusted slope, N/mm."""
        if self.adjusted_n_per_mm is not None:
            return self.adjusted_n_per_mm
        return self.fea_slope_n_per_mm * self.factor


@dataclass(frozen=True)
class SpringTable:
    """Side and base spring coefficients: the paper's tables or a lab calibration.

    ``side`` maps ring thickness T (mm) to a :class:`SpringEntry`; ``base`` maps
    (width W, thickness T) (mm) to one. ``source`` says where the numbers come from.
    """

    side: Mapping[float, SpringEntry]
    base: Mapping[tuple[float, float], SpringEntry]
    source: str = "paper"
    date: str | None = None
    notes: str = ""
    side_families: Mapping[str, tuple[float, float]] = field(
        default_factory=lambda: dict(SIDE_FAMILIES)
    )

    def with_factors(self, side_factor: float | None = None, base_factor: float | None = None) -> "SpringTable":
        """The same FEA slopes with other correction factors (measured adjusted slopes dropped)."""
        side = self.side
        base = self.base
        if side_factor is not None:
            side = {t: replace(e, factor=side_factor, adjusted_n_per_mm=None) for t, e in side.items()}
        if base_factor is not None:
            base = {wt: replace(e, factor=base_factor, adjusted_n_per_mm=None) for wt, e in base.items()}
        return replace(self, side=side, base=base)

    def to_dict(self) -> dict[str, Any]:
        """The versioned JSON-able form (see :func:`save_table`)."""
        return {
            "schema": SCHEMA,
            "version": SCHEMA_VERSION,
            "source": self.source,
            "date": self.date,
            "notes": self.notes,
            "side_families": {k: list(v) for k, v in self.side_families.items()},
            "side": [
                {"thickness_mm": t, **_entry_dict(e)} for t, e in sorted(self.side.items())
            ],
            "base": [
                {"width_mm": w, "thickness_mm": t, **_entry_dict(e)}
                for (w, t), e in sorted(self.base.items())
            ],
        }

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> "SpringTable":
        """Parse :meth:`to_dict` output; :class:`SpringTableError` on anything malformed."""
        if not isinstance(d, Mapping) or d.get("schema") != SCHEMA:
            raise SpringTableError(f"not a spring table (expected \"schema\": \"{SCHEMA}\")")
        if d.get("version") != SCHEMA_VERSION:
            raise SpringTableError(
                f"spring table version {d.get('version')!r} is not supported (this station reads version {SCHEMA_VERSION})"
            )
        try:
            side = {_mm(r["thickness_mm"]): _entry_from(r) for r in d.get("side", [])}
            base = {(_mm(r["width_mm"]), _mm(r["thickness_mm"])): _entry_from(r) for r in d.get("base", [])}
            families = {str(k): (float(v[0]), float(v[1])) for k, v in (d.get("side_families") or SIDE_FAMILIES).items()}
        except (KeyError, TypeError, ValueError, IndexError) as exc:
            raise SpringTableError(f"spring table entry is malformed: {exc}") from exc
        for entry in [*side.values(), *base.values()]:
            if not (math.isfinite(entry.k_n_per_mm) and entry.k_n_per_mm > 0):
                raise SpringTableError("spring table has a non-positive or non-finite slope")
        return cls(
            side=side,
            base=base,
            source=str(d.get("source", "lab")),
            date=d.get("date"),
            notes=str(d.get("notes", "")),
            side_families=families,
        )


def _mm(x: Any) -> float:
    value = float(x)
    if not math.isfinite(value):
        raise ValueError(f"non-finite dimension {x!r}")
    return round(value, 6)


def _entry_dict(e: SpringEntry) -> dict[str, Any]:
    return {
        "fea_slope_n_per_mm": e.fea_slope_n_per_mm,
        "factor": e.factor,
        "adjusted_n_per_mm": e.k_n_per_mm,
        "n_samples": e.n_samples,
        "date": e.date,
    }


def _entry_from(r: Mapping[str, Any]) -> SpringEntry:
    fea = float(r["fea_slope_n_per_mm"])
    factor = float(r.get("factor", 1.0))
    adjusted = r.get("adjusted_n_per_mm")
    return SpringEntry(
        fea_slope_n_per_mm=fea,
        factor=factor,
        adjusted_n_per_mm=None if adjusted is None else float(adjusted),
        n_samples=int(r.get("n_samples", 0)),
        date=r.get("date"),
    )


def paper_table(side_factor: float = SIDE_FACTOR, base_factor: float = BASE_FACTOR) -> SpringTable:
    """The paper's Tables 1-2 with the given correction factors."""
    return SpringTable(
        side={t: SpringEntry(s, side_factor) for t, s in SIDE_FEA.items()},
        base={wt: SpringEntry(s, base_factor) for wt, s in BASE_FEA.items()},
        source="paper",
        notes="Shape-Haptics (CHI '22) Tables 1-2, FEA slopes as in the published sandbox",
    )


PAPER_TABLE = paper_table()


def save_table(table: SpringTable, path: str | os.PathLike[str]) -> Path:
    """Write ``table`` as versioned JSON, atomically (a crash never leaves half a file)."""
    path = Path(path)
    tmp = path.with_name(path.name + ".tmp")
    try:
        tmp.write_text(json.dumps(table.to_dict(), indent=2) + "\n", encoding="utf-8")
        os.replace(tmp, path)
    except OSError as exc:
        raise SpringTableError(f"cannot write spring table {path}: {exc.strerror or exc}") from exc
    return path


def load_table(path: str | os.PathLike[str]) -> SpringTable:
    """Read a spring table written by :func:`save_table`."""
    path = Path(path)
    from station.model.jsonfile import load_json

    data = load_json(path, what="spring table", error=SpringTableError)
    try:
        return SpringTable.from_dict(data)
    except SpringTableError as exc:
        raise SpringTableError(f"{path}: {exc}") from exc


def new_lab_table(
    side: Mapping[float, SpringEntry] | None = None,
    base: Mapping[tuple[float, float], SpringEntry] | None = None,
    *,
    notes: str = "",
    date: str | None = None,
) -> SpringTable:
    """A lab-calibrated table: the given entries over the paper's (for the variants not measured)."""
    merged_side = dict(PAPER_TABLE.side)
    merged_side.update({_mm(t): e for t, e in (side or {}).items()})
    merged_base = dict(PAPER_TABLE.base)
    merged_base.update({(_mm(w), _mm(t)): e for (w, t), e in (base or {}).items()})
    return SpringTable(
        side=merged_side,
        base=merged_base,
        source="lab",
        date=date or _dt.date.today().isoformat(),
        notes=notes,
    )


def _family_of(t: float, families: Mapping[str, tuple[float, float]]) -> str | None:
    for name, (lo, hi) in families.items():
        if lo - _EPS_MM <= t <= hi + _EPS_MM:
            return name
    return None


def _interp(x: float, xs: list[float], ys: list[float]) -> float:
    j = bisect.bisect_left(xs, x - _EPS_MM)
    if j < len(xs) and abs(xs[j] - x) <= _EPS_MM:
        return ys[j]
    x0, x1, y0, y1 = xs[j - 1], xs[j], ys[j - 1], ys[j]
    r = (x - x0) / (x1 - x0)
    return r * y1 + (1 - r) * y0


def _side_values(thickness_mm: float, table: SpringTable, attr: str) -> float:
    t = float(thickness_mm)
    if not math.isfinite(t):
        raise SpringTableError(f"side spring thickness {thickness_mm!r} is not a number")
    ts = sorted(table.side)
    if not ts:
        raise SpringTableError("the spring table has no side springs")
    if t < ts[0] - _EPS_MM or t > ts[-1] + _EPS_MM:
        raise SpringTableError(
            f"side spring thickness {t:g} mm is outside the table ({ts[0]:g}-{ts[-1]:g} mm)"
        )
    family = _family_of(t, table.side_families)
    if family is None:
        names = ", ".join(f"{n}: {lo:g}-{hi:g} mm" for n, (lo, hi) in table.side_families.items())
        raise SpringTableError(
            f"side spring thickness {t:g} mm lies between two spring families ({names}) "
            "and matches no spring that can be cut"
        )
    lo, hi = table.side_families[family]
    fam = [x for x in ts if lo - _EPS_MM <= x <= hi + _EPS_MM]
    values = [getattr(table.side[x], attr) for x in fam]
    if t < fam[0] - _EPS_MM or t > fam[-1] + _EPS_MM:
        raise SpringTableError(f"side spring thickness {t:g} mm has no table entries in family {family}")
    return _interp(t, fam, values)


def side_family(thickness_mm: float, table: SpringTable | None = None) -> str:
    """The family (A, B or C) of a side spring thickness; SpringTableError if none."""
    table = table or PAPER_TABLE
    family = _family_of(float(thickness_mm), table.side_families)
    if family is None:
        raise SpringTableError(f"side spring thickness {thickness_mm:g} mm matches no spring family")
    return family


def side_fea_slope(thickness_mm: float, table: SpringTable | None = None) -> float:
    """FEA slope (N/mm) of the side spring of ring thickness ``thickness_mm``, interpolated."""
    return _side_values(thickness_mm, table or PAPER_TABLE, "fea_slope_n_per_mm")


def side_k(thickness_mm: float, table: SpringTable | None = None, factor: float | None = None) -> float:
    """Side spring coefficient (N/mm): the adjusted slope, or FEA slope x ``factor`` if given."""
    table = table or PAPER_TABLE
    if factor is not None:
        return factor * side_fea_slope(thickness_mm, table)
    return _side_values(thickness_mm, table, "k_n_per_mm")


def _base_values(width_mm: float, thickness_mm: float, table: SpringTable, attr: str) -> float:
    w, t = float(width_mm), float(thickness_mm)
    if not (math.isfinite(w) and math.isfinite(t)):
        raise SpringTableError("base spring width and thickness must be numbers")
    ws = sorted({k[0] for k in table.base})
    ts = sorted({k[1] for k in table.base})
    if not ws:
        raise SpringTableError("the spring table has no base springs")
    if not (ws[0] - _EPS_MM <= w <= ws[-1] + _EPS_MM):
        raise SpringTableError(f"base spring width {w:g} mm is outside the table ({ws[0]:g}-{ws[-1]:g} mm)")
    if not (ts[0] - _EPS_MM <= t <= ts[-1] + _EPS_MM):
        raise SpringTableError(
            f"base spring thickness {t:g} mm is outside the table ({ts[0]:g}-{ts[-1]:g} mm)"
        )
    missing = [k for k in ((x, y) for x in ws for y in ts) if k not in table.base]
    if missing:
        raise SpringTableError(f"the base spring table is not a full W x T grid (missing {missing[0]})")
    rows = [_interp(t, ts, [getattr(table.base[(x, y)], attr) for y in ts]) for x in ws]
    return _interp(w, ws, rows)


def base_fea_slope(width_mm: float, thickness_mm: float, table: SpringTable | None = None) -> float:
    """FEA slope (N/mm) of the base spring W x T, bilinear in the table."""
    return _base_values(width_mm, thickness_mm, table or PAPER_TABLE, "fea_slope_n_per_mm")


def base_k(
    width_mm: float, thickness_mm: float, table: SpringTable | None = None, factor: float | None = None
) -> float:
    """Base spring coefficient (N/mm): the adjusted slope, or FEA slope x ``factor`` if given."""
    table = table or PAPER_TABLE
    if factor is not None:
        return factor * base_fea_slope(width_mm, thickness_mm, table)
    return _base_values(width_mm, thickness_mm, table, "k_n_per_mm")


def side_rows(table: SpringTable | None = None) -> list[dict[str, Any]]:
    """Table 1 as rows: family, thickness_mm, fea_n_per_mm, factor, adjusted_n_per_mm."""
    table = table or PAPER_TABLE
    return [
        {
            "family": _family_of(t, table.side_families),
            "thickness_mm": t,
            "fea_n_per_mm": e.fea_slope_n_per_mm,
            "factor": e.factor,
            "adjusted_n_per_mm": e.k_n_per_mm,
            "n_samples": e.n_samples,
        }
        for t, e in sorted(table.side.items())
    ]


def base_rows(table: SpringTable | None = None) -> list[dict[str, Any]]:
    """Table 2 as rows: width_mm, thickness_mm, arm_mm, fea_n_per_mm, factor, adjusted_n_per_mm."""
    table = table or PAPER_TABLE
    return [
        {
            "width_mm": w,
            "thickness_mm": t,
            "arm_mm": BASE_ARM_LENGTH_MM.get((w, t)),
            "fea_n_per_mm": e.fea_slope_n_per_mm,
            "factor": e.factor,
            "adjusted_n_per_mm": e.k_n_per_mm,
            "n_samples": e.n_samples,
        }
        for (w, t), e in sorted(table.base.items())
    ]


def known_thicknesses(table: SpringTable | None = None) -> Iterable[float]:
    """The tabulated side spring thicknesses, mm."""
    return sorted((table or PAPER_TABLE).side)
