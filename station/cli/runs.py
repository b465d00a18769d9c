"""``station runs [DIR]``: list the runs under a folder as a table."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from station.errors import UsageError
from station.textsafe import printable


def configure(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("dir", nargs="?", help="folder to search (recursive; default: the configured runs folder)")
    parser.add_argument("--json", action="store_true", help="print one JSON object per run")


def run(args: argparse.Namespace) -> int:
    from station.storage.listing import list_runs

    if args.dir:
        folder = Path(args.dir)
    else:
        from station.acquire.config import StationConfig

        folder = Path(StationConfig.load().runs_dir)
    if not folder.exists():
        raise UsageError(f"no such folder: {folder}")
    infos = list_runs(folder)
    if folder.is_file() and infos and infos[0].status == "unreadable":
        raise UsageError(infos[0].error or f"{folder} is not a run file")
    if args.json:
        for info in infos:
            print(json.dumps({**info.__dict__, "path": str(info.path)}))
        return 0
    if not infos:
        print(f"no runs under {folder}")
        return 0
    header = ("batch", "sample", "cut", "status", "samples", "start (UTC)", "file")
    table = [header] + [
        tuple(map(printable, row)) for row in (
        (i.batch, i.sample + (" [flag]" if i.flagged else ""), str(i.cut), i.status,
         str(i.n_samples), i.start_time[:19].replace("T", " "), _rel(i.path, folder))
        for i in infos)
    ]
    widths = [max(len(row[k]) for row in table) for k in range(len(header))]
    lines = ["  ".join(cell.ljust(w) for cell, w in zip(row, widths)).rstrip() for row in table]
    lines.insert(1, "  ".join("-" * w for w in widths))
    print("\n".join(lines))
    return 0


def _rel(path: Path, folder: Path) -> str:
    if path == folder:
        return str(path)
    text, prefix = str(path), str(folder).rstrip("/") + "/"
    if text.startswith(prefix):
        return text[len(prefix):]
    try:
        return str(path.relative_to(folder))
    except ValueError:
        return str(path)
