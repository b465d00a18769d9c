"""Batch comparison and spring characterization reports (HTML with inline SVG, CSV, PDF).

    build_report(batch_dir, out_dir, *, pdf=False, limits=None, jnd=None, mode="sandbox")
        -> ReportFiles(html, csvs, pdf, spring_table, data)
    collect_batch(batch_dir, ...) -> BatchData      # the analyses without writing anything

Imported lazily: ``import station.reports`` does not load matplotlib.
"""

from __future__ import annotations

from typing import Any

_EXPORTS = {
    "build_report": "station.reports.build",
    "ReportFiles": "station.reports.build",
    "collect_batch": "station.reports.collect",
    "BatchData": "station.reports.collect",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str) -> Any:
    if name in _EXPORTS:
        import importlib

        return getattr(importlib.import_module(_EXPORTS[name]), name)
    raise AttributeError(f"module 'station.reports' has no attribute {name!r}")
