"""Regenerate ``tests/data/estimator_reference.npz``: the estimator's outputs on a broad matrix.

The file pins the estimator's curves as computed by the commit named inside it (``commit``),
so a faster implementation can be proven to give the same forces (``test_estimator_reference``
compares to 1e-9 N). Regenerate only when the estimator's output is meant to change:

    .venv/bin/python tests/model/make_estimator_reference.py

The matrix: every generator profile with its defaults plus a few variants and the published
sandbox fixtures' profiles; single-sided (base spring on and off), double-sided asymmetric and
symmetric; steps 0.2, 0.05 and 0.01 mm; both modes (exact mode also with sharp corners and a
kerf).
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
OUT = HERE.parent / "data" / "estimator_reference.npz"
FIXTURES = sorted((HERE.parent / "data" / "reference").glob("fixture_*.json"))
STEPS_MM = (0.2, 0.05, 0.01)


def profiles():
    from station.model import generators as g
    from station.model.profile import Profile

    out = [
        g.flat(), g.triangle(), g.triangle(height_mm=-0.8, name="v_notch"), g.bump(), g.detent(), g.notch(),
        g.sawtooth(), g.sawtooth(teeth=7, height_mm=0.8, name="saw7"), g.wave(), g.wave(periods=5, amplitude_mm=0.9, name="wave5"),
        g.ramp(), g.bump(height_mm=2.5, width_mm=3.0, name="tall_bump"),
        g.wave(amplitude_mm=0.5, step_mm=9.0 / 96.5, name="wave100"),
    ]
    for path in FIXTURES:
        fx = json.loads(path.read_text(encoding="utf-8"))
        out.append(Profile.validated(fx["profiles"]["left"]["points_us"], name="fixture_" + fx["case"]))
    return out


def mechanisms():
    from station.model.mechanism import Mechanism

    profs = profiles()
    for i, p in enumerate(profs):
        yield f"{p.name}/single", Mechanism(p)
        yield f"{p.name}/single_nospring", Mechanism(p, base_spring=False)
        yield f"{p.name}/symmetric", Mechanism(p, symmetric=True)
        other = profs[(i + 3) % len(profs)]
        yield f"{p.name}/double_{other.name}", Mechanism(p, right=other)


def cases():
    """(key, mechanism, estimate keyword arguments)."""
    for name, mech in mechanisms():
        for step in STEPS_MM:
            if step == 0.01 and not name.endswith("/single") and "/double_" not in name:
                continue  # the fine step on the single and double cases only (file size)
            yield f"{name}/sandbox/{step:g}", mech, dict(mode="sandbox", step_mm=step)
            if step != 0.01:
                yield f"{name}/exact/{step:g}", mech, dict(mode="exact", step_mm=step)
        if name.endswith("/single"):
            yield f"{name}/exact_sharp/0.05", mech, dict(mode="exact", step_mm=0.05, corner_radius_mm=0.0)
            yield f"{name}/sandbox_noavg_f0.3/0.2", mech, dict(mode="sandbox", step_mm=0.2, average=False, friction=0.3)


def arrays(est) -> dict[str, np.ndarray]:
    from station.model.estimator import STATUS_NAMES

    out = {"forward_n": est.forward_n, "reverse_n": est.reverse_n}
    for side, s in est.sides.items():
        out[f"{side}.friction_n"] = s.friction_n
        out[f"{side}.angle_deg"] = s.angle_deg
        out[f"{side}.status"] = np.array([STATUS_NAMES.index(x) for x in s.status], dtype=np.int8)
    return out


def main() -> int:
    from station.model.estimator import estimate

    commit = subprocess.run(["git", "rev-parse", "HEAD"], capture_output=True, text=True, cwd=HERE, check=True).stdout.strip()
    dirty = subprocess.run(["git", "status", "--porcelain", "--", "station/model"], capture_output=True, text=True, cwd=HERE.parents[1]).stdout.strip()
    data: dict[str, np.ndarray] = {"commit": np.array(commit + (" (with uncommitted station/model changes)" if dirty else ""))}
    keys = []
    for key, mech, kw in cases():
        est = estimate(mech, fabrication_checks=False, **kw)
        for name, arr in arrays(est).items():
            data[f"{key}|{name}"] = np.asarray(arr)
        keys.append(key)
    data["cases"] = np.array(keys)
    np.savez_compressed(OUT, **data)
    print(f"{len(keys)} curves from commit {data['commit']} -> {OUT} ({OUT.stat().st_size / 1e3:.0f} kB)")
    return 0


if __name__ == "__main__":
    sys.path.insert(0, str(HERE.parents[1]))
    raise SystemExit(main())
