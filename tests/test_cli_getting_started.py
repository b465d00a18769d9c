"""What a new user meets first: the help's usage line, `station show`'s firmware line, the
compare summary's wording, and the error of a hand-written profile that is too short."""

import json
import sys
from pathlib import Path

from station.cli import main
from station.firmware import protocol as wire

sys.path.insert(0, str(Path(__file__).parent / "reports"))
from report_runs import mechanism_batch  # noqa: E402


def test_help_usage_names_the_command(capsys):
    try:
        main(["--help"])
    except SystemExit:
        pass
    out = capsys.readouterr().out
    assert out.splitlines()[0] == "usage: station [-h] [--version] [COMMAND [ARGS ...]]"
    assert "Without a COMMAND, station opens the bench app" in out


def test_show_prints_the_firmware_as_text_and_the_rig(tmp_path, capsys):
    run = mechanism_batch(tmp_path / "runs", samples=("A",), scales=(1.0,))[0]
    assert main(["show", str(run), "--no-plot"]) == 0
    lines = {ln[:16].strip(): ln[16:].strip() for ln in capsys.readouterr().out.splitlines()}
    assert lines["firmware"] == (f"{wire.FIRMWARE_NAME} {wire.FIRMWARE_VERSION} (protocol "
                                 f"{wire.PROTOCOL_VERSION}) on trinket_m0, ads1115 at 0x48")
    assert lines["recorded on"] == "physical rig"


def test_compare_says_none_without_a_unit(tmp_path, capsys):
    run = mechanism_batch(tmp_path / "runs", samples=("A",), scales=(1.0,))[0]
    assert main(["compare", str(run)]) == 0
    out = capsys.readouterr().out
    assert "none mm" not in out
    assert "sticking measured none, estimated none" in out


def test_a_short_hand_written_profile_says_what_to_do(tmp_path, capsys):
    prof = tmp_path / "mine.json"
    prof.write_text(json.dumps({"points": [[0, 0], [1, 8], [0, 15]]}))
    assert main(["estimate", str(prof)]) == 2
    err = capsys.readouterr().err.strip()
    assert "must end at s = 16.5 mm" in err and "add a last point [0, 16.5]" in err
    assert "\n" not in err
