"""``list_runs``: every run file under a folder, with its headline metadata."""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

from station.errors import StationError
from station.storage import layout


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
    found: list[str] = []
    # os.walk, not Path.rglob: an archive has thousands of files and pathlib costs per path.
    for dirpath, dirnames, filenames in os.walk(root):
        dirnames[:] = [d for d in dirnames if not d.startswith(".")]
        found.extend(os.path.join(dirpath, f) for f in filenames if f.endswith(".h5") and not f.startswith("."))
    found.sort(key=lambda p: p.split(os.sep))  # the order of sorted Paths
    return [Path(p) for p in found]


def read_info(path: Path) -> RunInfo:
    """The :class:`RunInfo` of one file (status ``unreadable`` if it is not a run)."""
    from station.storage.reader import open_run_file  # h5py and pandas: only when a file is read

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


def list_runs(folder: str | Path, *, use_index: bool = True) -> list[RunInfo]:
    """Runs under ``folder`` (recursive), oldest first.

    Files unchanged since the last listing come from the folder's summary index
    (:mod:`station.storage.index`); the others are read and the index updated.
    """
    root = Path(folder)
    paths = run_files(root)
    if use_index and root.is_dir():
        from station.storage.index import indexed_infos

        infos = indexed_infos(root, paths, read_info, RunInfo)
    else:
        infos = [read_info(p) for p in paths]
    return sorted(infos, key=lambda r: (r.start_time, str(r.path)))
