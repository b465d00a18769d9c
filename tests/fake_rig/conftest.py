"""Make the virtual-rig test helpers (tests/fake_rig/fake_rig.py) and their fixtures available."""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "fake_rig"))

from fake_rig import rig_factory, sim_factory  # noqa: E402,F401  (pytest fixtures)
