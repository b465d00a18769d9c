"""The ``station`` command line.

Each subcommand lives in its own module ``station.cli.<module>``, which defines
``configure(parser)`` (add arguments) and ``run(args) -> int``. Only the module of the
command being run is imported, so ``station estimate`` does not pay for Textual or h5py.

Every :class:`~station.errors.StationError` becomes one line on stderr and exit code 2.
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys
from typing import NoReturn, Sequence

from station import __version__
from station.errors import StationError, UsageError
from station.textsafe import printable

#: command name -> (module under station.cli, one-line help)
COMMANDS: dict[str, tuple[str, str]] = {
    "app": ("app", "open the bench app (the default when no command is given)"),
    "demo": ("demo", "open the app on the virtual rig with a ready demo batch"),
    "estimate": ("estimate", "estimate the FD curve of one or more profiles"),
    "sim": ("sim", "run the virtual rig on a pseudo-terminal"),
    "probe": ("probe", "identify a rig and check its stream"),
    "firmware": ("firmware", "install the rig firmware onto a CIRCUITPY drive"),
    "acquire": ("acquire", "record a run from the rig (headless)"),
    "runs": ("runs", "list the runs in a folder"),
    "show": ("show", "print a run's metadata and FD plot"),
    "recover": ("recover", "finalize runs left open by a crash"),
    "export": ("export", "export a run as CSV"),
    "import": ("import_", "import FD data from another rig as a run"),
    "calibrate": ("calibrate", "show or set the sensor calibrations"),
    "analyze": ("analyze", "key points of a run (peak, actuation, hysteresis)"),
    "fit": ("fit", "fit spring coefficients and correction factors"),
    "compare": ("compare", "compare runs with the built-in estimator"),
    "report": ("report", "write a batch comparison report"),
    "springs": ("springs", "print the spring coefficient tables"),
}


class _Parser(argparse.ArgumentParser):
    """An ArgumentParser whose errors are one-line StationErrors instead of usage dumps."""

    def error(self, message: str) -> NoReturn:
        raise UsageError(f"{self.prog}: {message} (see --help)")


def _top_parser() -> argparse.ArgumentParser:
    lines = [f"  {name:<10} {help_}" for name, (_, help_) in COMMANDS.items()]
    parser = _Parser(
        prog="station",
        usage="station [-h] [--version] [COMMAND [ARGS ...]]",
        description="Shape-Haptics Station: measure, characterize and report on "
        "Shape-Haptics mechanisms.",
        epilog="commands:\n" + "\n".join(lines) + "\n\nWithout a COMMAND, station opens the bench app. "
        "Run 'station COMMAND --help' for details.",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--version", action="version", version=f"station {__version__}")
    return parser


def build_parser(command: str) -> tuple[argparse.ArgumentParser, object]:
    """The parser of one subcommand and the module that runs it."""
    module_name, help_ = COMMANDS[command]
    module = importlib.import_module(f"station.cli.{module_name}")
    parser = _Parser(prog=f"station {command}", description=help_[:1].upper() + help_[1:] + ".")
    module.configure(parser)
    return parser, module


def main(argv: Sequence[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    try:
        if argv and argv[0] in ("-h", "--help", "--version"):
            _top_parser().parse_args(argv[:1])  # prints and exits
        if not argv or argv[0].startswith("-"):
            # `station --port X` is the app with its options
            command, rest = "app", argv
        else:
            command, rest = argv[0], argv[1:]
        if command not in COMMANDS:
            raise UsageError(
                f"station: unknown command {command!r}; commands: {', '.join(COMMANDS)}"
            )
        parser, module = build_parser(command)
        args = parser.parse_args(rest)
        return int(module.run(args) or 0)
    except StationError as exc:
        print(f"error: {printable(exc)}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        # The reader of our stdout went away (e.g. `| head`); not an error of ours.
        try:
            sys.stdout = open(os.devnull, "w")  # noqa: SIM115 - silence the final flush
        except OSError:
            pass
        return 0
    except Exception as exc:  # noqa: BLE001 - the last line of defence against tracebacks
        if os.environ.get("STATION_DEBUG"):
            raise
        print(
            f"error: internal error ({type(exc).__name__}: {printable(exc)}); "
            "rerun with STATION_DEBUG=1 for the traceback and report it",
            file=sys.stderr,
        )
        return 1
