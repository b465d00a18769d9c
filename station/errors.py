"""The station's one error hierarchy.

Every error the station raises on purpose derives from :class:`StationError`. Each carries a
message a technician can act on and a short ``title`` for dialogs. The CLI prints a
``StationError`` as one line on stderr and exits with code 2; the app shows it as a
notification. Foreign exceptions are wrapped with ``raise ... from exc`` so the cause is kept.
"""

from __future__ import annotations


class StationError(Exception):
    """Base of every error the station raises deliberately."""

    title = "Station error"

    def __init__(self, message: str, *, title: str | None = None) -> None:
        super().__init__(message)
        self.message = message
        if title is not None:
            self.title = title

    def __str__(self) -> str:
        return self.message


class UsageError(StationError):
    """Bad command-line input or option combination."""

    title = "Invalid input"


class ProfileError(StationError):
    """A profile file or profile geometry is invalid."""

    title = "Invalid profile"


class SpringTableError(StationError):
    """A spring lookup outside the tables, or a bad spring table file."""

    title = "Spring table"


class EstimatorError(StationError):
    """The estimator cannot compute a curve for these parameters."""

    title = "Estimator"


class ProtocolError(StationError):
    """The bytes on the wire do not follow the station protocol."""

    title = "Wire protocol"


class DeviceError(StationError):
    """The device answered, but with an error or not as a station rig."""

    title = "Rig"


class NotAStationRigError(DeviceError):
    """Something answered on the port, but it is not a station rig."""

    title = "Not a station rig"


class RigTimeoutError(DeviceError, TimeoutError):
    """The rig did not answer in time."""

    title = "Rig not answering"


class TransportError(StationError):
    """The serial port could not be opened, or it went away."""

    title = "Serial port"


class DisconnectedError(TransportError):
    """The port vanished while in use (cable pulled, device reset)."""

    title = "Rig disconnected"


class DiscoveryError(TransportError):
    """No rig, or more than one, was found on USB."""

    title = "Rig not found"


class CalibrationError(StationError):
    """A calibration or tare cannot be made or is invalid."""

    title = "Calibration"


class ConfigError(StationError):
    """The station configuration file is unreadable or invalid."""

    title = "Configuration"


class StorageError(StationError):
    """A run file cannot be written or read."""

    title = "Run storage"


class RunFormatError(StorageError):
    """A file is not a station run, or its schema is unknown."""

    title = "Not a run file"


class ImportFormatError(StationError):
    """A file to import has a format the station cannot read."""

    title = "Import"


class AnalysisError(StationError):
    """An analysis (fit, comparison, key points) cannot be made from this data."""

    title = "Analysis"


class ReportError(StationError):
    """A report cannot be generated."""

    title = "Report"


class FirmwareInstallError(StationError):
    """The firmware cannot be installed to the given drive."""

    title = "Firmware install"


class SimulationError(StationError):
    """The virtual rig cannot run with this configuration."""

    title = "Virtual rig"
