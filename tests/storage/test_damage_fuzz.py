"""Fuzz: a real run file (written by RunWriter, compacted on close) with bytes flipped, zeroed
or cut off at many offsets is either still read in full or named damaged in one line by
`station show` and `station runs`: never an internal error, never a hang. The slowest
diagnosis is printed (pytest -s); issue 10 asks for under 2 s, the bound asserted here is
generous because this runs on loaded CI machines."""

from __future__ import annotations

import random
import time

import pytest
from storage_rows import rows

from station.cli import main
from station.storage import RunWriter

#: offsets per kind of damage; spread over the file, plus random ones (seeded)
N_OFFSETS = 24
GENEROUS_S = 15.0


@pytest.fixture(scope="module")
def good_run(tmp_path_factory):
    folder = tmp_path_factory.mktemp("good")
    with RunWriter.create(folder, sample="fuzz", batch="b", durable=False) as w:
        for start in range(0, 6000, 500):
            w.append(rows(start, 500))
    return w.path


def _cases(size: int):
    rng = random.Random(10)
    offsets = sorted({int(size * k / N_OFFSETS) for k in range(N_OFFSETS)}
                     | {rng.randrange(size) for _ in range(N_OFFSETS // 2)})
    for off in offsets:
        yield f"flip@{off}", lambda raw, o=off: raw[:o] + bytes(b ^ 0xFF for b in raw[o:o + 16]) + raw[o + 16:]
        yield f"zero@{off}", lambda raw, o=off: raw[:o] + bytes(len(raw[o:o + 256])) + raw[o + 256:]
        if off:
            yield f"cut@{off}", lambda raw, o=off: raw[:o]


@pytest.mark.timeout(1800)
def test_damaged_files_are_named_never_internal_errors(good_run, tmp_path, capsys, monkeypatch):
    monkeypatch.delenv("STATION_DEBUG", raising=False)
    raw = good_run.read_bytes()
    slowest, times = (0.0, ""), []
    outcomes = {"read": 0, "named damaged": 0}
    for name, damage in _cases(len(raw)):
        path = tmp_path / f"{name.replace('@', '_')}.h5"
        path.write_bytes(damage(raw))
        for argv in (["show", str(path), "--no-plot"], ["runs", str(path)]):
            t0 = time.monotonic()
            rc = main(argv)
            took = time.monotonic() - t0
            err = capsys.readouterr().err
            assert "internal error" not in err and "Traceback" not in err, (name, argv[0], err)
            assert rc in (0, 2), (name, argv[0], rc, err)
            if rc == 2:
                assert err.count("\n") == 1 and path.name in err, (name, argv[0], err)
                outcomes["named damaged"] += 1
                slowest = max(slowest, (took, f"{argv[0]} {name}"))
                times.append(took)
            else:
                outcomes["read"] += 1
        path.unlink()
    print(f"\n{sum(outcomes.values())} readings of {len(raw)}-byte damaged files: {outcomes}; "
          f"diagnosis median {sorted(times)[len(times) // 2]:.2f} s, "
          f"{sum(t >= 2.0 for t in times)} of {len(times)} took 2 s or more, "
          f"slowest {slowest[0]:.2f} s ({slowest[1]})")
    assert outcomes["named damaged"], "no damage was noticed at all"
    assert slowest[0] < GENEROUS_S, slowest
