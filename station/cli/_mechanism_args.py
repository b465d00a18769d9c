"""Command-line options that describe a mechanism, shared by ``estimate``, ``acquire`` and ``sim``.

``add_mechanism_arguments(parser)`` adds the options; ``mechanism_from_args(args, left)``
builds the :class:`~station.model.mechanism.Mechanism` (loading ``--right`` and
``--spring-table`` files). ``spring_table_from_args(args)`` returns the lab table or None.
"""

from __future__ import annotations

import argparse

from station.errors import UsageError
from station.model.mechanism import Mechanism
from station.model.profile import Profile, load_profile, profile_length_mm
from station.model.springs import BASE_FACTOR, SIDE_FACTOR, SpringTable, load_table


def add_mechanism_arguments(parser: argparse.ArgumentParser) -> None:
    """Add --right, --symmetric, --no-base-spring/--base-spring, --side-thickness, --base-width,
    --base-thickness, --travel, --side-factor, --base-factor, --kerf and --spring-table."""
    g = parser.add_argument_group("mechanism")
    sides = g.add_mutually_exclusive_group()
    sides.add_argument("--right", metavar="PROFILE", help="right profile (.json/.svg): double-sided, asymmetric")
    sides.add_argument("--symmetric", action="store_true", help="double-sided, the right side mirrors the left")
    base = g.add_mutually_exclusive_group()
    base.add_argument("--no-base-spring", dest="base_spring", action="store_const", const=False, default=None,
                      help="no base (return) spring")
    base.add_argument("--base-spring", dest="base_spring", action="store_const", const=True,
                      help="with the base spring (the default, unless a sandbox export says otherwise)")
    g.add_argument("--side-thickness", type=float, default=1.2, metavar="MM", help="side spring ring thickness T (default 1.2)")
    g.add_argument("--base-width", type=float, default=20.0, metavar="MM", help="base spring width W (default 20)")
    g.add_argument("--base-thickness", type=float, default=1.4, metavar="MM", help="base spring thickness T (default 1.4)")
    g.add_argument("--travel", type=float, default=10.0, metavar="MM", help="slider travel (default 10)")
    g.add_argument("--side-factor", type=float, default=SIDE_FACTOR, metavar="F", help=f"side spring FEA correction (default {SIDE_FACTOR})")
    g.add_argument("--base-factor", type=float, default=BASE_FACTOR, metavar="F", help=f"base spring FEA correction (default {BASE_FACTOR})")
    g.add_argument("--kerf", type=float, default=0.0, metavar="MM", help="laser kerf: edge moved toward the slider interior (exact mode)")
    g.add_argument("--spring-table", metavar="FILE", help="lab-calibrated spring table (JSON, station-spring-table v1)")


def profile_length_from_args(args: argparse.Namespace) -> float:
    """The profile length (mm) implied by --travel."""
    return profile_length_mm(getattr(args, "travel", 10.0))


def load_left_profile(path: str, args: argparse.Namespace) -> Profile:
    """Load a profile file checked against the slider length implied by --travel."""
    return load_profile(path, length_mm=profile_length_from_args(args))


def spring_table_from_args(args: argparse.Namespace) -> SpringTable | None:
    path = getattr(args, "spring_table", None)
    return load_table(path) if path else None


def mechanism_from_args(args: argparse.Namespace, left_profile: Profile) -> Mechanism:
    """The mechanism described by the options for ``left_profile``."""
    travel = getattr(args, "travel", 10.0)
    right = None
    if getattr(args, "right", None):
        right = load_profile(args.right, length_mm=profile_length_mm(travel))
    for opt in ("side_thickness", "base_width", "base_thickness", "travel"):
        value = getattr(args, opt, None)
        if value is not None and not value > 0:
            raise UsageError(f"--{opt.replace('_', '-')} must be positive, got {value:g}")
    return Mechanism(
        left=left_profile,
        right=right,
        symmetric=bool(getattr(args, "symmetric", False)),
        base_spring=getattr(args, "base_spring", None) is not False,
        side_thickness_mm=getattr(args, "side_thickness", 1.2),
        base_width_mm=getattr(args, "base_width", 20.0),
        base_thickness_mm=getattr(args, "base_thickness", 1.4),
        travel_mm=travel,
        side_factor=getattr(args, "side_factor", SIDE_FACTOR),
        base_factor=getattr(args, "base_factor", BASE_FACTOR),
        kerf_mm=getattr(args, "kerf", 0.0),
    )
