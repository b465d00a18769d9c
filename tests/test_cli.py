"""The CLI's contract: StationErrors are one line on stderr and exit 2, never a traceback."""

import subprocess
import sys

from station.cli import main


def test_unknown_command_is_one_line_exit_2(capsys):
    assert main(["no-such-command"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1
    assert "unknown command" in err
    assert "Traceback" not in err


def test_version_in_a_real_process():
    out = subprocess.run(
        [sys.executable, "-m", "station", "--version"], capture_output=True, text=True, check=True
    )
    assert out.stdout.startswith("station ")
