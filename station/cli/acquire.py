"""``station acquire``: record one run from the rig, headless.

Prints a progress line on stderr while recording and the run file's path LAST on stdout.
With ``--tare`` the force is zeroed from a quiet window first (the slider must be at rest;
otherwise the command stops with the numbers, before any run is created).
Without ``--cycles`` or ``--duration`` it records until Ctrl-C (the run is then ``ok``);
Ctrl-C before a given stop condition is reached, or SIGTERM, ends it ``aborted``. Whatever
ends the run, the samples received are in the file.
"""

from __future__ import annotations

import argparse
import math
import signal
import sys
import time
from typing import Any

from station.errors import UsageError

RIGS = ("mechanism", "side-spring", "base-spring")


def configure(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--port", default="auto", help="serial port, pyserial URL, or auto (find the rig on USB)")
    parser.add_argument("--wait-port", type=float, default=0.0, metavar="S",
                        help="wait up to S seconds for the port to appear (a virtual rig still starting; default 0)")
    parser.add_argument("--sample", required=True, help="sample ID (e.g. the profile name)")
    parser.add_argument("--cut", type=int, default=1, help="cut number (default 1)")
    parser.add_argument("--batch", default="default", help="batch name: the folder under the runs folder")
    parser.add_argument("--operator", default=None, help="operator (default: from the station config)")
    parser.add_argument("--profile", metavar="FILE", help="the mounted profile (.json/.svg), stored with the run")
    parser.add_argument("--rig", choices=RIGS, default=None,
                        help="what is mounted (default: side-/base-spring with --spring, else mechanism)")
    parser.add_argument("--spring", metavar="SPEC",
                        help="spring under test: side:THICKNESS_MM (e.g. side:1.2) or base:WIDTHxTHICKNESS (e.g. base:20x1.4)")
    stop = parser.add_mutually_exclusive_group()
    stop.add_argument("--cycles", type=int, metavar="N",
                      help="stop after N complete press-release cycles from rest "
                           "(a partial stroke at the start is stored as lead-in)")
    stop.add_argument("--duration", type=float, metavar="S", help="stop after S seconds")
    parser.add_argument("--rate", type=int, metavar="SPS", help="ADC data rate (8, 16, 32, 64, 128, 250, 475, 860; default 860)")
    parser.add_argument("--runs-dir", help="runs folder (default: from the station config)")
    parser.add_argument("--tare", action="store_true",
                        help="tare from a quiet window before recording (refused if the force is not quiet)")
    parser.add_argument("--tare-window", type=float, default=0.5, metavar="S", help="tare window (default 0.5 s)")
    parser.add_argument("--tare-wait", type=float, default=10.0, metavar="S",
                        help="wait up to S seconds for the force to settle before refusing the tare (default 10)")
    parser.add_argument("--min-free-mb", type=float, default=16.0, metavar="MB",
                        help="stop the run when the disk has less free space (default 16 MB)")
    parser.add_argument("--progress-every", type=float, default=None, metavar="S",
                        help="seconds between progress lines (default 0.25 on a terminal, 1 otherwise)")
    try:
        from station.cli._mechanism_args import add_mechanism_arguments
    except ImportError:  # pragma: no cover - the model package is part of the station
        return
    add_mechanism_arguments(parser)


def parse_spring(spec: str) -> dict[str, Any]:
    """``side:1.2`` -> side spring 1.2 mm thick; ``base:20x1.4`` -> base spring 20 mm wide, 1.4 mm thick."""
    kind, _, dims = spec.partition(":")
    kind = kind.strip().lower()
    try:
        if kind == "side" and dims:
            return {"kind": "side", "thickness_mm": _positive(float(dims))}
        if kind == "base" and "x" in dims:
            width, thickness = (float(v) for v in dims.lower().split("x", 1))
            return {"kind": "base", "width_mm": _positive(width), "thickness_mm": _positive(thickness)}
    except ValueError:
        pass
    raise UsageError(f"--spring {spec!r}: use side:THICKNESS_MM (side:1.2) or base:WIDTHxTHICKNESS_MM (base:20x1.4)")


def _positive(value: float) -> float:
    if not value > 0:
        raise ValueError(value)
    return value


def _spring_from_mechanism_args(rig: str, args: argparse.Namespace) -> dict[str, Any]:
    """The spring under test from --side-thickness / --base-width / --base-thickness, as
    ``station sim --rig ...-spring`` reads them."""
    if rig == "side-spring":
        return {"kind": "side", "thickness_mm": float(getattr(args, "side_thickness", 1.2))}
    return {"kind": "base", "width_mm": float(getattr(args, "base_width", 20.0)),
            "thickness_mm": float(getattr(args, "base_thickness", 1.4))}


def _check_args(args: argparse.Namespace) -> None:
    if args.cut < 1:
        raise UsageError(f"--cut must be 1 or more, got {args.cut}")
    if args.cycles is not None and args.cycles < 1:
        raise UsageError(f"--cycles must be 1 or more, got {args.cycles}")
    if args.duration is not None and not 0 < args.duration < math.inf:
        raise UsageError(f"--duration must be a positive number of seconds, got {args.duration:g}")
    for option, value in (("--tare-window", args.tare_window), ("--progress-every", args.progress_every)):
        if value is not None and not 0 < value < math.inf:
            raise UsageError(f"{option} must be a positive number of seconds, got {value:g}")
    if not 0 <= args.tare_wait < math.inf:
        raise UsageError(f"--tare-wait must be 0 or more seconds, got {args.tare_wait:g}")
    if not 0 <= args.min_free_mb < math.inf:
        raise UsageError(f"--min-free-mb must be 0 or more, got {args.min_free_mb:g}")
    if args.rate is not None and args.rate not in (8, 16, 32, 64, 128, 250, 475, 860):
        raise UsageError(f"--rate must be one of 8, 16, 32, 64, 128, 250, 475, 860 SPS, got {args.rate}")
    if not args.sample.strip():
        raise UsageError("--sample must not be empty")


def run(args: argparse.Namespace) -> int:
    _check_args(args)
    spring = parse_spring(args.spring) if args.spring else None
    rig = args.rig or (f"{spring['kind']}-spring" if spring else "mechanism")
    if spring and rig != f"{spring['kind']}-spring":
        raise UsageError(f"--rig {rig} does not match --spring {args.spring}")
    if spring is None and rig != "mechanism":
        spring = _spring_from_mechanism_args(rig, args)
    mechanism = profile = None
    if args.profile:
        from station.cli._mechanism_args import load_left_profile, mechanism_from_args

        profile = load_left_profile(args.profile, args)
        mechanism = mechanism_from_args(args, profile)

    from station.acquire.acquisition import AcquisitionSettings, configure_for_runs, measure_tare, start_run
    from station.acquire.client import RigClient
    from station.acquire.config import StationConfig
    from station.acquire.discovery import discover_rig
    from station.acquire.transport import open_transport

    config = StationConfig.load()
    runs_dir = args.runs_dir or config.runs_dir
    port = discover_rig() if args.port == "auto" else args.port
    if args.wait_port and "://" not in port:
        from pathlib import Path

        if not math.isfinite(args.wait_port) or args.wait_port < 0:
            raise UsageError(f"--wait-port must be >= 0 seconds, got {args.wait_port:g}")
        deadline = time.monotonic() + args.wait_port
        while not Path(port).exists() and time.monotonic() < deadline:
            time.sleep(0.1)  # polling a path that a starting process creates; the deadline bounds it
    client = RigClient(open_transport(port))
    try:
        client.identify()
        # before the tare: gain 2/3 and 860 SPS (or --rate), whatever an earlier session left set
        configure_for_runs(client, args.rate or 860)
        calibration, tare_info = config.calibration(), None
        if args.tare:
            calibration, tare_info = measure_tare(client, calibration, window_s=args.tare_window,
                                                  wait_s=args.tare_wait)
            print(f"tare {tare_info.offset_n:+.4f} N (SD {tare_info.sd_n:.4f} N over "
                  f"{tare_info.n_samples} samples)", file=sys.stderr)
        settings = AcquisitionSettings(rate_sps=args.rate, cycles=args.cycles, duration_s=args.duration)
        acq = start_run(
            client, runs_dir, sample=args.sample, calibration=calibration, settings=settings,
            batch=args.batch, cut=args.cut,
            operator=args.operator if args.operator is not None else config.operator,
            mechanism=mechanism, rig=rig, spring=spring, profile=profile, tare_info=tare_info,
            min_free_bytes=int(args.min_free_mb * 1e6),
        )
        result = _supervise(acq, args, bounded=bool(args.cycles or args.duration))
    finally:
        client.close()
    print(f"{result.status}: {result.reason}; {result.n_samples} samples, {result.cycles} cycles, "
          f"{result.wire.get('missing', 0)} missing, {result.wire.get('corrupt', 0)} corrupt frames",
          file=sys.stderr)
    print(result.path, flush=True)
    return 0 if result.status == "ok" else 1


def _supervise(acq, args: argparse.Namespace, *, bounded: bool):
    """Wait for the run, printing progress; Ctrl-C and SIGTERM end it cleanly."""
    tty = sys.stderr.isatty()
    every = args.progress_every if args.progress_every else (0.25 if tty else 1.0)
    previous = signal.signal(signal.SIGTERM, lambda *_: acq.abort("terminated (SIGTERM)"))
    try:
        next_line = time.monotonic()
        while True:
            try:
                result = acq.wait(timeout=min(every, 0.25))
                if result is not None:
                    break
                if time.monotonic() >= next_line:
                    next_line += every
                    _progress(acq.snapshot(), tty)
            except KeyboardInterrupt:
                if bounded:
                    acq.abort("interrupted (Ctrl-C) before the stop condition")
                else:
                    acq.stop("stopped with Ctrl-C")
    finally:
        signal.signal(signal.SIGTERM, previous)
        if tty:
            print(file=sys.stderr)
    return result


def _progress(s, tty: bool) -> None:
    state = {1: "press", -1: "release", 0: "rest"}.get(s.direction, "?")
    line = (f"{s.state} {s.n_samples} samples {s.time_s:6.1f} s  cycle {s.cycles}  {state:7} "
            f"F {s.force_n:+7.3f} N  d {s.disp_mm:6.2f} mm  {s.rate_sps:4.0f} SPS  "
            f"missing {s.wire.get('missing', 0)} corrupt {s.wire.get('corrupt', 0)}")
    if tty:
        print("\r" + line, end="", file=sys.stderr, flush=True)
    else:
        print(line, file=sys.stderr, flush=True)
