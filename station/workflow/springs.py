"""Spring characterization on the bench: a family and variant, three samples, a fit each.

A side spring is a ring of thickness T (paper Table 1); a base spring a leaf of width W and
thickness T (Table 2). Each sample is one run on the spring rig, fitted (N/mm) exactly as the
report fits it, and compared with the FEA slope of the variant to give the correction factor.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path

from station.errors import UsageError

SAMPLES_PER_VARIANT = 3


@dataclass(frozen=True)
class SpringVariant:
    """One spring design: ``kind`` "side" or "base", dimensions in mm."""

    kind: str = "side"
    thickness_mm: float = 1.2
    width_mm: float = 20.0
    """Base springs only."""

    def __post_init__(self) -> None:
        if self.kind not in ("side", "base"):
            raise UsageError(f"spring family must be 'side' or 'base', not {self.kind!r}")
        if not (self.thickness_mm > 0 and self.width_mm > 0):
            raise UsageError("spring dimensions must be positive (mm)")

    @property
    def label(self) -> str:
        if self.kind == "side":
            return f"side spring T {self.thickness_mm:g} mm"
        return f"base spring W {self.width_mm:g} x T {self.thickness_mm:g} mm"

    @property
    def batch(self) -> str:
        if self.kind == "side":
            return f"springs-side-T{self.thickness_mm:g}"
        return f"springs-base-W{self.width_mm:g}-T{self.thickness_mm:g}"

    @property
    def rig(self) -> str:
        return f"{self.kind}-spring"

    def fea_slope_n_per_mm(self) -> float:
        """The FEA slope of this variant from the paper's tables (N/mm)."""
        from station.model import springs

        if self.kind == "side":
            return springs.side_fea_slope(self.thickness_mm)
        return springs.base_fea_slope(self.width_mm, self.thickness_mm)

    def to_dict(self) -> dict:
        d = {"kind": self.kind, "thickness_mm": self.thickness_mm}
        if self.kind == "base":
            d["width_mm"] = self.width_mm
        return d

    @classmethod
    def parse(cls, kind: str, text: str) -> SpringVariant:
        """'1.2' (side: T) or '20 x 1.4' (base: W x T), in mm."""
        try:
            parts = [float(p) for p in text.lower().replace("×", "x").split("x")]
        except ValueError as exc:
            raise UsageError(f"cannot read the spring size {text!r}; e.g. 1.2 or 20 x 1.4") from exc
        if kind == "side" and len(parts) == 1:
            return cls("side", thickness_mm=parts[0])
        if kind == "base" and len(parts) == 2:
            return cls("base", width_mm=parts[0], thickness_mm=parts[1])
        raise UsageError("give T for a side spring (e.g. 1.2) or W x T for a base spring (20 x 1.4)")


def fit_run(path: str | Path, variant: SpringVariant, label: str | None = None):
    """Fit one spring run as the report does (:func:`station.reports.collect.fit_run`: press
    and release samples, automatic range, per stroke), with this variant's FEA slope; a
    :class:`station.model.fit.SpringFit`."""
    from station.reports.collect import fit_run as fit_spring_run
    from station.storage.reader import load_run

    fit, _ = fit_spring_run(
        load_run(path), kind=variant.kind, fea_slope_n_per_mm=variant.fea_slope_n_per_mm()
    )
    return replace(fit, label=label) if label else fit


def summarize(variant: SpringVariant, fits):
    """Mean and SD of k and of the correction factor (a FactorSummary)."""
    from station.model.fit import summarize_factors

    return summarize_factors(variant.kind, fits)
