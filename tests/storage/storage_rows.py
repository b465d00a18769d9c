"""Synthetic run rows for the storage tests."""

from __future__ import annotations

import numpy as np

from station.storage.layout import empty_rows


def rows(start: int, n: int, rate_sps: float = 860.0) -> np.ndarray:
    """``n`` synthetic rows with seq ``start..start+n-1`` and a triangle stroke."""
    block = empty_rows(n)
    seq = np.arange(start, start + n)
    block["seq"] = seq
    block["time_s"] = seq / rate_sps
    block["disp_mm"] = 5 - np.abs((seq % 200) - 100) / 20
    block["force_n"] = 0.3 * block["disp_mm"]
    block["raw_force"] = (seq % 3000).astype("i2")
    return block
