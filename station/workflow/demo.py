"""The demo batch: seven double-sided profiles in the spirit of the paper's test set (Fig. 7).

A two bumps, B a sawtooth, C two detents, D a wave, E a ramp (all symmetric), F the bumps of A
staggered between the two sides, G a mix of A's bumps on one side and C's detents on the
other (the paper's "A + C = G"). Every side is built with :mod:`station.model.generators`;
the multi-feature sides join single features of a generator into one profile.
"""

from __future__ import annotations

from station.workflow.plan import BatchPlan, ProfileSpec, SideSpec

DEMO_BATCH = "demo"


def _features(generator: str, centers_mm: tuple[float, ...], **params) -> SideSpec:
    """One side with a feature of ``generator`` at each centre (features must not overlap)."""
    from station.model import generators

    fn = generators.GENERATORS[generator]
    points: list[tuple[float, float]] = [(0.0, 0.0)]
    length_mm = 0.0
    for center in centers_mm:
        prof = fn(center_mm=center, **params)
        length_mm = prof.length_mm
        half = params.get("width_mm", 4.0) / 2
        inside = [(u, s) for u, s in prof.points if center - half - 1e-9 <= s <= center + half + 1e-9]
        points += inside
    points.append((0.0, length_mm))
    return SideSpec(points=tuple((round(u, 6), round(s, 6)) for u, s in points))


def demo_plan(cuts: int = 3, cycles: int = 3, name: str = DEMO_BATCH) -> BatchPlan:
    """The seven-profile demo batch (3 cuts x 3 cycles by default)."""
    bumps = _features("bump", (9.0, 12.5), width_mm=3.0, height_mm=0.8)
    detents = _features("detent", (9.0, 12.5), width_mm=2.5, depth_mm=0.5)
    staggered = _features("bump", (10.75, 14.0), width_mm=3.0, height_mm=0.8)
    profiles = (
        ProfileSpec("A", "bumps", bumps, symmetric=True),
        ProfileSpec(
            "B", "sawtooth", SideSpec.from_dict({"generator": "sawtooth", "teeth": 3, "height_mm": 0.7}),
            symmetric=True,
        ),
        ProfileSpec("C", "detents", detents, symmetric=True),
        ProfileSpec(
            "D", "wave", SideSpec.from_dict({"generator": "wave", "periods": 2, "amplitude_mm": 0.4}),
            symmetric=True,
        ),
        ProfileSpec(
            "E", "ramp", SideSpec.from_dict({"generator": "ramp", "height_mm": 1.2}), symmetric=True
        ),
        ProfileSpec("F", "staggered", bumps, right=staggered),
        ProfileSpec("G", "bumps+detents", bumps, right=detents),
    )
    return BatchPlan(name=name, profiles=profiles, cuts=cuts, cycles=cycles, operator="demo")
