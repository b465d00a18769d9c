"""station probe when the rig goes away mid-stream: one line on stderr, exit 2, and still the
summary and the dump of every sample that did arrive."""

from __future__ import annotations

import json

from fake_rig import SineBench, check_against_ledger, read_dump

from station.cli import main


def test_a_rig_that_does_not_come_back_still_gets_its_summary_and_dump(rig_factory, tmp_path, capsys):
    rig = rig_factory(SineBench(), faults="disconnect_at=1.0s,down_s=30")
    dump = tmp_path / "samples.csv"
    code = main(["probe", rig.path, "--samples", "100000", "--timeout", "1", "--dump", str(dump)])
    captured = capsys.readouterr()
    assert code == 2
    assert captured.err.startswith("error:") and captured.err.count("\n") == 1
    identity, summary = (json.loads(line) for line in captured.out.splitlines())
    assert identity["firmware"] == "station-rig"
    assert summary["incomplete"] and summary["missing_exact"] is False
    rows = read_dump(dump)
    assert len(rows) == summary["received"] > 100
    assert check_against_ledger(rows, rig.stop().to_json_dict()).unmatched == ()


def test_a_rig_whose_every_frame_is_lost_is_still_counted_exactly(rig_factory, tmp_path, capsys):
    rig = rig_factory(SineBench(), faults="drop=1")  # a stream that never arrives
    code = main(["probe", rig.path, "--samples", "100", "--timeout", "1"])
    captured = capsys.readouterr()
    assert code == 2 and "no samples" in captured.err
    summary = json.loads(captured.out.splitlines()[1])
    ledger = rig.stop().to_json_dict()
    assert summary["received"] == 0 and summary["missing_exact"] is True
    assert summary["missing"] == ledger["sent"] > 100  # counted from the stop reply


def test_a_rig_whose_every_frame_is_damaged_is_not_called_foreign(rig_factory, capsys):
    rig = rig_factory(SineBench(), faults="corrupt=1")
    assert main(["probe", rig.path]) == 2
    err = capsys.readouterr().err
    assert "damaged" in err and "not a station rig" not in err and err.count("\n") == 1
