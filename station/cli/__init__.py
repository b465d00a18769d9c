"""The ``station`` command line.

Each subcommand lives in its own module ``station.cli.<module>``, which defines
``configure(parser)`` (add arguments) and ``run(args) -> int``. Only the module of the
command being run is imported, so ``station estimate`` does not pay for Textual or h5py.

Every :class:`~station.errors.StationError` becomes one line on stderr and exit code 2, and so
does what bad input makes Python raise before a command can name it (an ``OSError`` for a path
the system refuses, text that is not UTF-8, nesting too deep to parse); integer options are
range-checked as they are parsed.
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


#: Integers a command accepts: what fits the 64-bit fields they end up in (HDF5 attributes,
#: NumPy arrays); a larger one is refused as input instead of overflowing later.
INT_MIN, INT_MAX = -(2**63), 2**63 - 1


def _int(text: str) -> int:
    value = int(text)  # ValueError: argparse's "invalid int value"
    if not INT_MIN <= value <= INT_MAX:
        raise argparse.ArgumentTypeError(f"{text[:24]}{'…' if len(text) > 24 else ''} is out of range")
    return value


class _Parser(argparse.ArgumentParser):
    """An ArgumentParser whose errors are one-line StationErrors instead of usage dumps, and
    whose ``type=int`` arguments are range-checked (:func:`_int`)."""

    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self.register("type", int, _int)  # groups share the registry, so every int argument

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
    except OSError as exc:
        # a path the command was given that the system refuses (read-only, missing, /proc ...)
        if os.environ.get("STATION_DEBUG"):
            raise
        print(f"error: {printable(_os_error_line(exc))}", file=sys.stderr)
        return 2
    except (UnicodeDecodeError, RecursionError) as exc:
        # input that is not text, or nested deeper than a parser recurses
        if os.environ.get("STATION_DEBUG"):
            raise
        what = "not UTF-8 text" if isinstance(exc, UnicodeDecodeError) else "nested too deeply"
        print(f"error: the input is {what} ({printable(exc)})", file=sys.stderr)
        return 2
    except Exception as exc:  # noqa: BLE001 - the last line of defence against tracebacks
        if os.environ.get("STATION_DEBUG"):
            raise
        print(
            f"error: internal error ({type(exc).__name__}: {printable(exc)}); "
            "rerun with STATION_DEBUG=1 for the traceback and report it",
            file=sys.stderr,
        )
        return 1


def report_skipped(skipped: Sequence[str]) -> int:
    """Print each file a command had to leave out as one ``error:`` line on stderr; the exit
    code: 2 when any was left out (the others' results are printed), else 0."""
    for line in skipped:
        print(f"error: {printable(line)}", file=sys.stderr)
    return 2 if skipped else 0


def _os_error_line(exc: OSError) -> str:
    """``cannot use PATH: Read-only file system`` from an OSError (both paths when it has two)."""
    why = exc.strerror or str(exc)
    if exc.filename is None:
        return why
    paths = f"{exc.filename}" + (f" -> {exc.filename2}" if exc.filename2 is not None else "")
    return f"cannot use {paths}: {why}"
