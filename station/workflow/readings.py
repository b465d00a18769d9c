"""What the bench reports: readouts for the Rig screen, the live trace, a recording's result.

Frozen values, safe to hand from the bench's threads to the UI thread.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np


@dataclass(frozen=True)
class Readout:
    """The latest readings, for the Rig screen (N, mm, counts)."""

    connected: bool = False
    force_n: float = float("nan")
    disp_mm: float = float("nan")
    tare_n: float = 0.0
    raw_force: int = 0
    raw_wiper: int = 0
    raw_supply: int = 0
    rate_sps: float = 0.0
    frames: int = 0
    corrupt: int = 0
    missing: int = 0
    resets: int = 0


@dataclass(frozen=True)
class Trace:
    """What the live plot draws: displacement (mm), tared force (N), direction per sample."""

    disp_mm: np.ndarray = field(default_factory=lambda: np.empty(0))
    force_n: np.ndarray = field(default_factory=lambda: np.empty(0))
    direction: np.ndarray = field(default_factory=lambda: np.empty(0, dtype="i1"))
    cycles: int = 0
    """Completed press/release cycles."""
    state: int = 0
    """Current direction: +1 press, -1 release, 0 rest."""

    @property
    def samples(self) -> int:
        return len(self.disp_mm)

    @property
    def last_force_n(self) -> float:
        return float(self.force_n[-1]) if len(self.force_n) else float("nan")

    @property
    def last_disp_mm(self) -> float:
        return float(self.disp_mm[-1]) if len(self.disp_mm) else float("nan")

    @property
    def state_label(self) -> str:
        return {1: "PRESS ▼", -1: "RELEASE ▲"}.get(self.state, "rest")


@dataclass(frozen=True)
class RecordResult:
    """One recorded run: its file, final status ("ok", "aborted"...) and why."""

    path: Path
    status: str
    reason: str = ""
    samples: int = 0
    cycles: int = 0
