"""Run files synthesized from the virtual rig's physics, without the pty and the firmware.

The virtual rig moves at hand speed (a 3-cycle run takes ~20 s of rig time), far too slow to
record 21 runs for a benchmark or a test. This samples the same bench source the virtual rig's
emulated ADS1115 reads, at the ADC's rate, turns volts into counts at gain 2/3 exactly as the
ADS1115 does, calibrates, tares and segments them with the station's own acquisition code, and
stores them with the real :class:`~station.storage.RunWriter`. Only the wire is skipped.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from station.acquire.calibration import VOLTS_PER_COUNT, Calibration, tare
from station.acquire.segment import segment
from station.firmware import protocol as wire
from station.sim.physics import make_source
from station.storage import RunWriter
from station.storage.layout import empty_rows


def synth_rows(*, seconds: float, rate_sps: float, rig: str = "mechanism", seed: int = 0) -> np.ndarray:
    """``seconds`` of run rows at ``rate_sps`` from a bench that cycles for as long as that takes."""
    cycles = 3
    src = make_source(rig, None, seed=seed, cycles=cycles)
    while src.cycle_start_s(cycles) < seconds:
        cycles *= 2
        src = make_source(rig, None, seed=seed, cycles=cycles)
    return _rows_of(src, seconds, rate_sps)[0]


def _rows_of(src: Any, end_s: float, rate_sps: float) -> tuple[np.ndarray, Calibration, int]:
    t = np.arange(0.0, end_s, 1.0 / rate_sps)
    volts = np.array([src.pin_voltages(x) for x in t.tolist()])
    counts = np.clip(np.round(volts / VOLTS_PER_COUNT), -32768, 32767).astype(np.int16)
    contact = np.fromiter((src.contact(x) for x in t.tolist()), dtype=np.uint8, count=t.size)
    cal = Calibration()
    untared = cal.force_n(counts[:, 0])
    quiet = t < src.config.lead_in_s * 0.8
    cal = cal.with_tare(tare(untared[quiet]).offset_n)
    disp = cal.disp_mm(counts[:, 1], counts[:, 2])
    direction, stroke, n_cycles = segment(t, disp)

    rows = empty_rows(t.size)
    rows["time_s"] = t
    rows["seq"] = np.arange(t.size)
    rows["force_n"] = cal.force_n(counts[:, 0])
    rows["disp_mm"] = disp
    rows["raw_force"] = counts[:, 0]
    rows["raw_displacement"] = counts[:, 1]
    rows["raw_supply"] = counts[:, 2]
    rows["stroke"] = stroke
    rows["direction"] = direction
    rows["contact"] = contact
    return rows, cal, n_cycles


def synth_run(
    runs_dir: str | Path,
    *,
    sample: str,
    cut: int = 1,
    batch: str = "bench",
    mechanism: Any = None,
    rig: str = "mechanism",
    seed: int = 0,
    cycles: int = 3,
    rate_sps: float = 250.0,
    operator: str = "bench",
    speed_mm_s: float = 5.0,
    **options: Any,
) -> tuple[Path, dict[str, Any]]:
    """Write one run file; returns its path and the bench's ground truth."""
    src = make_source(rig, mechanism, seed=seed, cut=cut, cycles=cycles, speed_mm_s=speed_mm_s, **options)
    rows, cal, n_cycles = _rows_of(src, src.cycle_start_s(cycles) + 0.5, rate_sps)
    truth = src.truth()
    spring = None
    if rig != "mechanism":
        spring = {"kind": truth["spring_kind"], **{k: v for k, v in truth["spring"].items()
                                                  if k in ("thickness_mm", "width_mm", "fea_slope_n_per_mm")}}
    writer = RunWriter.create(
        runs_dir, sample=sample, batch=batch, cut=cut, operator=operator, mechanism=mechanism,
        rig=rig, spring=spring, calibration=cal.to_dict(),
        firmware={"firmware": wire.FIRMWARE_NAME, "firmware_version": wire.FIRMWARE_VERSION,
                  "protocol_version": wire.PROTOCOL_VERSION, "board": "trinket_m0 (synthesized)"},
        source="virtual-rig-synth", durable=False,
        extra={"virtual_rig": {"rig": "virtual", "seed": seed, "faults": "", "truth": truth,
                               "synthesized": True}},
    )
    with writer:
        writer.append(rows)
        writer.close("ok", cycles=n_cycles)
    return writer.path, truth
