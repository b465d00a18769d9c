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


def test_options_without_a_command_go_to_the_app(capsys):
    # `station --port X` opens the app on port X; a bad option is the app's one-line error
    assert main(["--no-such-option"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: station app:")
    assert err.count("\n") == 1


def test_help_lists_the_commands(capsys):
    try:
        main(["--help"])
    except SystemExit as exc:
        assert exc.code == 0
    out = capsys.readouterr().out
    assert "estimate" in out and "report" in out
