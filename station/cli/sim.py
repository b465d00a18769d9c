"""``station sim``: run the virtual rig on a pseudo-terminal until interrupted.

The first line of stdout is the device path (open it like a serial port); the rig runs the
real firmware against the bench physics of :mod:`station.sim.physics`. SIGINT or SIGTERM end
it cleanly, writing the ledger (``--ledger``) of every frame sent and every fault injected.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import signal
import sys
import threading
from pathlib import Path

from station.errors import SimulationError, UsageError

RIGS = ("mechanism", "side-spring", "base-spring")


def configure(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--profile", metavar="FILE", help="profile of the mechanism under test (.json/.svg)")
    parser.add_argument("--rig", choices=RIGS, default="mechanism", help="what is mounted (default mechanism)")
    parser.add_argument("--seed", type=int, default=0, help="seed of the cut draws, noise and faults (default 0)")
    parser.add_argument("--cut", type=int, default=1, help="which cut of the specimen (1, 2, 3...; default 1)")
    parser.add_argument("--truth", metavar="FILE", help="write the simulator's ground truth as JSON")
    parser.add_argument("--faults", metavar="SPEC", default="",
                        help="wire faults, e.g. drop=0.01,corrupt=0.01,garbage=0.001,reset_at=5s (docs/protocol.md)")
    parser.add_argument("--ledger", metavar="FILE", help="on exit, write every frame sent and every fault injected (JSON)")
    parser.add_argument("--link", metavar="PATH",
                        help="put the device at PATH (a symlink to the pty), e.g. ~/rig")
    parser.add_argument("--time-scale", type=float, default=1.0, metavar="X",
                        help="run the rig's clock X times faster than the wall clock (default 1)")
    parser.add_argument("--speed", type=float, default=None, metavar="MM_S",
                        help="probe speed (default per rig: mechanism 5, side spring 2, base spring 4 mm/s)")
    parser.add_argument("--dwell", type=float, default=0.3, metavar="S", help="dwell at each end (default 0.3 s)")
    parser.add_argument("--cycles", type=int, default=None, metavar="N", help="stop pressing after N cycles")
    try:
        from station.cli._mechanism_args import add_mechanism_arguments
    except ImportError:  # pragma: no cover - the shared options module is optional
        return
    add_mechanism_arguments(parser)


def _build_source(args: argparse.Namespace):
    from station.sim import physics

    mechanism = None
    if args.profile:
        from station.cli._mechanism_args import load_left_profile, mechanism_from_args

        mechanism = mechanism_from_args(args, load_left_profile(args.profile, args))
    elif args.rig == "mechanism" and getattr(args, "right", None):
        raise UsageError("--right needs --profile (the left profile)")
    variant = {}  # the spring under test on the spring rigs: --side-thickness, --base-width/--base-thickness
    if args.rig == "side-spring":
        variant = {"side_thickness_mm": getattr(args, "side_thickness", None)}
    elif args.rig == "base-spring":
        variant = {"base_width_mm": getattr(args, "base_width", None),
                   "base_thickness_mm": getattr(args, "base_thickness", None)}
    return physics.make_source(
        rig=args.rig, mechanism=mechanism, seed=args.seed, cut=args.cut,
        speed_mm_s=args.speed, dwell_s=args.dwell, cycles=args.cycles,
        **{k: v for k, v in variant.items() if v is not None},
    )


def run(args: argparse.Namespace) -> int:
    from station.sim.faults import FaultPlan, Ledger
    from station.sim.rig import VirtualRig

    if args.cut < 1:
        raise UsageError(f"--cut counts from 1, got {args.cut}")
    if not 0 < args.time_scale < math.inf:
        raise UsageError(f"--time-scale must be a positive number, got {args.time_scale:g}")
    plan = FaultPlan.parse(args.faults)
    for option in ("truth", "ledger"):
        path = getattr(args, option)
        if path and not Path(path).resolve().parent.is_dir():
            raise UsageError(f"--{option}: folder of {path} does not exist")
        if path and Path(path).is_dir():
            raise UsageError(f"--{option}: {path} is a folder; give a file name")
        if path and not os.access(Path(path).resolve().parent, os.W_OK):
            raise UsageError(f"--{option}: cannot write in the folder of {path}")
    source = _build_source(args)
    if args.truth:
        truth = getattr(source, "truth", None)
        if truth is None:
            raise SimulationError("this bench has no ground truth to write")
        Path(args.truth).write_text(json.dumps(truth(), indent=1, default=float))

    done = threading.Event()
    previous = {}

    def _on_signal(signum, frame):  # noqa: ARG001
        done.set()

    for sig in (signal.SIGINT, signal.SIGTERM):
        previous[sig] = signal.signal(sig, _on_signal)
    rig = VirtualRig(source, faults=plan, seed=args.seed, time_scale=args.time_scale,
                     ledger=Ledger(plan, args.seed, record_frames=bool(args.ledger)),
                     link_path=args.link)
    try:
        path = rig.start()
        print(path, flush=True)
        print(f"virtual rig running ({args.rig}, seed {args.seed}, cut {args.cut}"
              f"{', faults ' + plan.to_spec() if plan.any else ''}); Ctrl-C to stop",
              file=sys.stderr, flush=True)
        while not done.wait(0.5):
            pass
    finally:
        try:
            rig.stop()
        finally:  # the ledger is written even if the firmware thread would not stop
            if args.ledger:
                rig.ledger.write(args.ledger)
            for sig, handler in previous.items():
                signal.signal(sig, handler)
    return 0
