"""SampleProcessor: decoded blocks in, run rows out (pure: no I/O)."""

from __future__ import annotations

import numpy as np

from station.acquire.calibration import VOLTS_PER_COUNT, Calibration
from station.acquire.pipeline import SampleProcessor
from station.acquire.protocol import SAMPLE_DTYPE, BootNotice, Decoded, ErrorNotice


def samples(seqs, ticks0=1000, dt_ms=2):
    out = np.zeros(len(seqs), dtype=SAMPLE_DTYPE)
    out["seq"] = seqs
    out["ticks_ms"] = ticks0 + np.arange(len(seqs)) * dt_ms
    out["a0"] = round(2.5 / VOLTS_PER_COUNT)  # 0 N on the stock calibration
    out["a1"] = 13000
    out["a2"] = 26000
    return out


def test_rows_are_calibrated_and_timed_from_the_first_sample():
    p = SampleProcessor(Calibration())
    rows = p.process(Decoded(samples(range(5)))).rows
    assert rows["seq"].tolist() == [0, 1, 2, 3, 4]
    assert np.allclose(rows["time_s"], [0, 0.002, 0.004, 0.006, 0.008])
    assert np.allclose(rows["force_n"], 0, atol=1e-3)
    assert np.allclose(rows["disp_mm"], 30 * 0.5 - 5)
    assert rows["raw_force"][0] == round(2.5 / VOLTS_PER_COUNT)


def test_duplicates_are_dropped_and_gaps_counted():
    p = SampleProcessor(Calibration())
    a = p.process(Decoded(samples([0, 1, 2]))).rows
    b = p.process(Decoded(samples([2, 3, 6, 7], ticks0=1004))).rows
    assert a["seq"].tolist() + b["seq"].tolist() == [0, 1, 2, 3, 6, 7]
    assert p.duplicates == 1
    assert p.tracker.stats.missing == 2 and p.tracker.stats.gaps == 1


def test_a_reset_continues_seq_after_the_last_stored_and_records_an_event():
    p = SampleProcessor(Calibration())
    p.process(Decoded(samples(range(10))))
    boot = BootNotice(fields={}, at_sample=0)
    error = ErrorNotice(code="i2c", message="bus error", command=None, fields={}, at_sample=2)
    out = p.process(Decoded(samples([0, 1, 2, 3], ticks0=50), (boot, error)))
    assert out.rows["seq"].tolist() == [10, 11, 12, 13]
    assert np.all(np.diff(out.rows["time_s"]) > 0)
    assert out.rows["time_s"][0] > 0.018  # after the last sample of the first stream
    assert [e.kind for e in out.events] == ["reset", "device-error"]
    assert p.tracker.stats.resets == 1
