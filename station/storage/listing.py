"""``list_runs``: every run file under a folder, with its headline metadata."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from station.errors import StationError
from station.storage import layout
from station.storage.reader import open_run_file


@dataclass(frozen=True)
class RunInfo:
    """One line of the runs table."""

    path: Path
    batch: str
    sample: str
    cut: int
    status: str
    n_samples: int
    start_time: str
    rig: str = ""
    source: str = ""
    flagged: bool = False
    note: str = ""
    status_reason: str = ""
    #: Why the file could not be read, when ``status == "unreadable"``.
    error: str = ""


def run_files(folder: str | Path) -> list[Path]:
    """Every ``*.h5`` under ``folder`` (recursive), skipping hidden and partial files."""
    root = Path(folder)
    if root.is_file():
        return [root]
    return sorted(
        p for p in root.rglob("*.h5")
        if not any(part.startswith(".") for part in p.relative_to(root).parts)
    )


def read_info(path: Path) -> RunInfo:
    """The :class:`RunInfo` of one file (status ``unreadable`` if it is not a run)."""
    try:
        with open_run_file(path) as h5:
            attrs = h5[layout.ENTRY].attrs

            def text(key: str) -> str:
                value = attrs.get(key, "")
                return value.decode("utf-8", "replace") if isinstance(value, bytes) else str(value)

            return RunInfo(
                path=path, batch=text("batch"), sample=text("sample"), cut=int(attrs.get("cut", 0)),
                status=text("status"), n_samples=int(h5[layout.DATA]["time"].shape[0]),
                start_time=text("start_time"), rig=text("rig"), source=text("source"),
                flagged=bool(attrs.get("flagged", 0)), note=text("note"),
                status_reason=text("status_reason"),
            )
    except StationError as exc:
        return RunInfo(path=path, batch="", sample=path.stem, cut=0, status="unreadable",
                       n_samples=0, start_time="", error=str(exc))


def list_runs(folder: str | Path) -> list[RunInfo]:
    """Runs under ``folder`` (recursive), oldest first."""
    return sorted((read_info(p) for p in run_files(folder)), key=lambda r: (r.start_time, str(r.path)))
