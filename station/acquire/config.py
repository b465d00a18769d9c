"""The station configuration file (TOML): operator, runs folder and sensor calibrations.

Path: ``$STATION_CONFIG`` if set, else ``~/.config/station/station.toml``. A missing file
means defaults (Vernier stock +/-10 N and the nominal pot mapping). Calibrations are kept
per sensor name, each with its date; ``active`` names the sensors on the bench::

    [station]
    operator = "ana"
    runs_dir = "runs"

    [active]
    force = "vernier-dfs"
    displacement = "slide-pot"

    [force.vernier-dfs]
    range_n = 10
    slope_n_per_v = -4.9
    intercept_n = 12.25
    method = "stock"
    date = "2026-12-12"

    [displacement.slide-pot]
    slope_mm = 30.0
    offset_mm = -5.0
    method = "nominal"
    date = "2026-12-12"
"""

from __future__ import annotations

import os
import tomllib
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Mapping

import tomli_w

from station.acquire.calibration import Calibration, DisplacementCalibration, ForceCalibration
from station.errors import ConfigError


def config_path() -> Path:
    """Where the configuration lives (``$STATION_CONFIG`` or the user's config folder)."""
    env = os.environ.get("STATION_CONFIG")
    return Path(env) if env else Path.home() / ".config" / "station" / "station.toml"


@dataclass(frozen=True)
class StationConfig:
    """The station configuration. Change it with the ``with_*`` methods, then :meth:`save`."""

    operator: str = ""
    runs_dir: str = "runs"
    active_force: str = "vernier-dfs"
    active_displacement: str = "slide-pot"
    force_sensors: Mapping[str, ForceCalibration] = field(default_factory=dict)
    displacement_sensors: Mapping[str, DisplacementCalibration] = field(default_factory=dict)

    @classmethod
    def load(cls, path: str | Path | None = None) -> "StationConfig":
        """Read the file; a missing file gives the defaults. :class:`ConfigError` if bad."""
        path = Path(path) if path else config_path()
        if not path.exists():
            return cls()
        try:
            doc = tomllib.loads(path.read_text(encoding="utf-8"))
        except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError) as exc:
            raise ConfigError(f"cannot read the station config {path}: {exc}") from exc
        try:
            station = doc.get("station", {})
            active = doc.get("active", {})
            return cls(
                operator=str(station.get("operator", "")),
                runs_dir=str(station.get("runs_dir", "runs")),
                active_force=str(active.get("force", "vernier-dfs")),
                active_displacement=str(active.get("displacement", "slide-pot")),
                force_sensors={name: ForceCalibration.from_dict({**d, "sensor": name})
                               for name, d in doc.get("force", {}).items()},
                displacement_sensors={name: DisplacementCalibration.from_dict({**d, "sensor": name})
                                      for name, d in doc.get("displacement", {}).items()},
            )
        except (TypeError, ValueError, AttributeError) as exc:
            raise ConfigError(f"the station config {path} has a bad entry: {exc}") from exc

    def save(self, path: str | Path | None = None) -> Path:
        """Write the file atomically (a temp file renamed over it); returns the path."""
        path = Path(path) if path else config_path()
        doc: dict[str, Any] = {
            "station": {"operator": self.operator, "runs_dir": self.runs_dir},
            "active": {"force": self.active_force, "displacement": self.active_displacement},
            "force": {n: _without_sensor(c.to_dict()) for n, c in self.force_sensors.items()},
            "displacement": {n: _without_sensor(c.to_dict()) for n, c in self.displacement_sensors.items()},
        }
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            tmp = path.with_name(path.name + ".tmp")
            tmp.write_text(tomli_w.dumps(doc), encoding="utf-8")
            os.replace(tmp, path)
        except OSError as exc:
            raise ConfigError(f"cannot write the station config {path}: {exc.strerror or exc}") from exc
        return path

    def force_calibration(self, sensor: str | None = None) -> ForceCalibration:
        name = sensor or self.active_force
        return self.force_sensors.get(name) or ForceCalibration.stock(sensor=name)

    def displacement_calibration(self, sensor: str | None = None) -> DisplacementCalibration:
        name = sensor or self.active_displacement
        return self.displacement_sensors.get(name) or DisplacementCalibration(sensor=name)

    def calibration(self) -> Calibration:
        """The calibration of the active sensors (tare 0; tare is per run)."""
        return Calibration(force=self.force_calibration(), displacement=self.displacement_calibration())

    def with_force(self, cal: ForceCalibration, *, activate: bool = True) -> "StationConfig":
        sensors = dict(self.force_sensors, **{cal.sensor: cal})
        return replace(self, force_sensors=sensors,
                       active_force=cal.sensor if activate else self.active_force)

    def with_displacement(self, cal: DisplacementCalibration, *, activate: bool = True) -> "StationConfig":
        sensors = dict(self.displacement_sensors, **{cal.sensor: cal})
        return replace(self, displacement_sensors=sensors,
                       active_displacement=cal.sensor if activate else self.active_displacement)


def _without_sensor(d: dict[str, Any]) -> dict[str, Any]:
    return {k: v for k, v in d.items() if k != "sensor" and v is not None}
