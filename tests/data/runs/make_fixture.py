"""Write tests/data/runs/station-run-v<N>.h5 for the current schema version.

Run it once when the schema version changes (``python tests/data/runs/make_fixture.py``)
and commit the new file beside the old ones: every committed version must keep loading.
"""

from __future__ import annotations

import shutil
import sys
import tempfile
from pathlib import Path

import numpy as np

from station.acquire.calibration import Calibration
from station.acquire.segment import segment
from station.model.generators import bump
from station.model.mechanism import Mechanism
from station.storage import RunWriter
from station.storage.layout import SCHEMA_VERSION, empty_rows


def main() -> int:
    n = 600
    rows = empty_rows(n)
    rows["seq"] = np.arange(n)
    rows["time_s"] = np.arange(n) / 200
    c = rows["time_s"] % 1.5
    d = np.where(c < 0.6, c / 0.6 * 8, np.where(c < 1.2, 8 - (c - 0.6) / 0.6 * 8, 0))
    rows["disp_mm"] = d
    rows["force_n"] = 0.3 * d
    rows["raw_force"] = (2.5 - 0.3 * d / 4.9) / (6.144 / 32768)
    rows["raw_supply"] = 26000
    rows["raw_displacement"] = ((d + 5) / 30 * 26000).astype("i2")
    rows["direction"], rows["stroke"], cycles = segment(rows["time_s"], d)
    with tempfile.TemporaryDirectory() as tmp:
        w = RunWriter.create(tmp, sample="fixture-bump", batch="fixtures", cut=1, operator="engineer D",
                             mechanism=Mechanism(left=bump()), rig="mechanism", calibration=Calibration(),
                             firmware={"name": "station-rig", "version": "fixture", "protocol": 1}, durable=False)
        w.append(rows)
        w.add_event("note", f"schema v{SCHEMA_VERSION} fixture")
        w.update_wire({"frames": n})
        w.close("ok", cycles=cycles)
        target = Path(__file__).with_name(f"station-run-v{SCHEMA_VERSION}.h5")
        shutil.copy(w.path, target)
    print(target)
    return 0


if __name__ == "__main__":
    sys.exit(main())
