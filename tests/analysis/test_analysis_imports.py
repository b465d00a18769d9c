"""station analyze on other labs' exports (the import fixtures of tests/data/imports).

Each file is imported with `station import` and analysed with `station analyze --json`; the
numbers must match what the fixture's expected.json says about the file.
"""

import json
from pathlib import Path

import pytest

from station.cli import main

DATA = Path(__file__).parent.parent / "data" / "imports"
EXPECTED = json.loads((DATA / "expected.json").read_text()) if (DATA / "expected.json").exists() else {}


@pytest.mark.skipif(not EXPECTED, reason="no import fixtures")
@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_analyze_an_export_from_another_lab(tmp_path, capsys, name):
    e = EXPECTED[name]
    assert main(["import", str(DATA / name), "--runs-dir", str(tmp_path), "--batch", "labs"]) == 0
    run = capsys.readouterr().out.strip().splitlines()[-1]
    assert main(["analyze", run, "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["n_samples"] == e["n_samples"]
    assert d["peak_force_n"] == pytest.approx(e["peak_force_n"], rel=1e-6)
    assert d["peak_disp_mm"] == pytest.approx(e["peak_disp_mm"], abs=1e-6)
    assert d["travel_mm"] == pytest.approx(e["travel_mm"], abs=0.02)
    if "first_release_index" in e:
        assert d["release"][0] == e["first_release_index"]
    for key in ("actuation", "release_point"):
        if key in e:
            assert d[key]["disp_mm"] == pytest.approx(e[key]["disp_mm"], abs=1e-6)
            assert d[key]["force_n"] == pytest.approx(e[key]["force_n"], rel=1e-6)
