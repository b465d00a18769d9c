"""``station calibrate``: show or set the sensor calibrations in the station config.

::

    station calibrate show
    station calibrate force --sensor DFS-1 --range 50                  # Vernier stock, +/-50 N
    station calibrate force --sensor DFS-1 --mass-kg 0.5 --port auto   # two-point, guided
    station calibrate force --sensor DFS-1 --mass-kg 0.5 --zero-volts 2.50 --loaded-volts 1.50
    station calibrate displacement --sensor pot-1 --at 0:0.167 --at 20:0.833
    station calibrate displacement --sensor pot-1 --at 0 --at 20 --port auto   # guided
    station calibrate displacement --sensor pot-1 --nominal

Guided calibrations read the rig for ``--window`` seconds at each point, after you press Enter.
"""

from __future__ import annotations

import argparse
import sys

import numpy as np

from station.errors import UsageError


def configure(parser: argparse.ArgumentParser) -> None:
    sub = parser.add_subparsers(dest="action", metavar="{show,force,displacement}")
    sub.required = True
    sub.add_parser("show", help="print the calibrations and the config file path")
    force = sub.add_parser("force", help="set a force sensor's calibration (stock or two-point)")
    force.add_argument("--sensor", default=None, help="sensor name or serial (default: the active one)")
    force.add_argument("--range", type=int, choices=(10, 50), default=None,
                       help="Vernier range in N (default: the sensor's current range, else 10)")
    force.add_argument("--mass-kg", type=float, help="known mass for a two-point calibration (kg)")
    force.add_argument("--zero-mass-kg", type=float, default=0.0, help="mass on the sensor at the zero point (default 0)")
    force.add_argument("--zero-volts", type=float, help="sensor output at the zero point (V), instead of reading the rig")
    force.add_argument("--loaded-volts", type=float, help="sensor output with the known mass (V)")
    _rig_options(force)
    disp = sub.add_parser("displacement", help="set a slide pot's two-point calibration")
    disp.add_argument("--sensor", default=None, help="pot name (default: the active one)")
    disp.add_argument("--at", action="append", default=[], metavar="MM[:RATIO]",
                      help="a known position (mm), with its pot ratio or read from the rig; give two")
    disp.add_argument("--nominal", action="store_true", help="reset to the nominal mapping (30 mm x ratio - 5 mm)")
    _rig_options(disp)


def _rig_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--port", help="rig port or auto, to read the points from the rig")
    p.add_argument("--window", type=float, default=1.0, metavar="S", help="seconds averaged per point (default 1)")


def run(args: argparse.Namespace) -> int:
    from station.acquire.config import StationConfig, config_path

    config = StationConfig.load()
    if args.action == "show":
        _show(config, config_path())
        return 0
    if args.action == "force":
        cal = _force(args, config)
        config = config.with_force(cal)
    else:
        cal = _displacement(args, config)
        config = config.with_displacement(cal)
    path = config.save()
    print(f"saved {cal.sensor}: {_describe(cal)} to {path}")
    return 0


def _show(config, path) -> None:
    print(f"config      {path}{'' if path.exists() else ' (not written yet: defaults)'}")
    print(f"operator    {config.operator or '-'}")
    print(f"runs folder {config.runs_dir}")
    f, d = config.force_calibration(), config.displacement_calibration()
    print(f"force        * {f.sensor}: {_describe(f)}")
    for name, cal in config.force_sensors.items():
        if name != f.sensor:
            print(f"               {name}: {_describe(cal)}")
    print(f"displacement * {d.sensor}: {_describe(d)}")
    for name, cal in config.displacement_sensors.items():
        if name != d.sensor:
            print(f"               {name}: {_describe(cal)}")


def _describe(cal) -> str:
    if hasattr(cal, "slope_n_per_v"):
        return (f"F = {cal.slope_n_per_v:.4g} N/V x V + {cal.intercept_n:.4g} N "
                f"(+/-{cal.range_n} N range, {cal.method}, {cal.date})")
    return f"d = {cal.slope_mm:.4g} mm x ratio + {cal.offset_mm:.4g} mm ({cal.method}, {cal.date})"


def _force(args, config):
    from station.acquire.calibration import VOLTS_PER_COUNT, ForceCalibration, two_point_force

    sensor = args.sensor or config.active_force
    range_n = args.range or config.force_calibration(sensor).range_n
    if args.mass_kg is None:
        if args.zero_volts is not None or args.loaded_volts is not None or args.port:
            raise UsageError("a two-point force calibration needs --mass-kg")
        return ForceCalibration.stock(sensor=sensor, range_n=range_n)
    if (args.zero_volts is None) != (args.loaded_volts is None):
        raise UsageError("give both --zero-volts and --loaded-volts, or neither (and --port)")
    if args.zero_volts is not None:
        zero = np.array([args.zero_volts / VOLTS_PER_COUNT])
        loaded = np.array([args.loaded_volts / VOLTS_PER_COUNT])
    else:
        if not args.port:
            raise UsageError("give --port to read the rig, or --zero-volts and --loaded-volts")
        with _client(args.port) as client:
            zero = _point(client, args.window, f"Put {args.zero_mass_kg:g} kg on the force sensor")["a0"]
            loaded = _point(client, args.window, f"Put the {args.mass_kg:g} kg mass on the force sensor")["a0"]
    return two_point_force(zero, loaded, args.mass_kg, sensor=sensor, range_n=range_n,
                           zero_mass_kg=args.zero_mass_kg)


def _displacement(args, config):
    from station.acquire.calibration import DisplacementCalibration, pot_ratio, two_point_displacement

    sensor = args.sensor or config.active_displacement
    if args.nominal:
        if args.at:
            raise UsageError("--nominal takes no --at points")
        return DisplacementCalibration(sensor=sensor)
    if len(args.at) != 2:
        raise UsageError("give exactly two --at MM[:RATIO] points (or --nominal)")
    points = []
    for spec in args.at:
        mm, _, ratio = spec.partition(":")
        try:
            points.append((float(mm), float(ratio) if ratio else None))
        except ValueError:
            raise UsageError(f"--at {spec!r}: use MM or MM:RATIO, e.g. 0:0.167") from None
    if any(r is None for _, r in points):
        if not args.port:
            raise UsageError("--at without a ratio reads the rig: give --port")
        with _client(args.port) as client:
            points = [(mm, r if r is not None else pot_ratio(*_wiper_supply(
                _point(client, args.window, f"Move the slider to {mm:g} mm")))) for mm, r in points]
    (d_a, r_a), (d_b, r_b) = points
    return two_point_displacement(r_a, d_a, r_b, d_b, sensor=sensor)


def _wiper_supply(samples):
    return samples["a1"], samples["a2"]


def _client(port: str):
    from station.acquire.acquisition import configure_for_runs
    from station.acquire.client import RigClient
    from station.acquire.discovery import discover_rig
    from station.acquire.transport import open_transport

    client = RigClient(open_transport(discover_rig() if port == "auto" else port))
    client.identify()
    configure_for_runs(client)  # the gain the calibration's volts assume
    return client


def _point(client, window_s: float, prompt: str):
    from station.acquire.acquisition import read_window

    print(f"{prompt}, then press Enter: ", end="", file=sys.stderr, flush=True)
    if not sys.stdin.readline():
        raise UsageError("no answer on standard input; give the values with options instead")
    samples = read_window(client, window_s)
    print(f"  read {len(samples)} samples", file=sys.stderr)
    return samples
