"""The path's u(s) by np.interp equals the plain segment formula bit for bit."""

from __future__ import annotations

import numpy as np
import pytest

from station.model import generators
from station.model._path import CubicPath, fillet_corners, round_corners


@pytest.mark.parametrize("name", sorted(generators.GENERATORS))
@pytest.mark.parametrize("build", [round_corners, fillet_corners, CubicPath.polyline])
def test_u_inside_equals_the_segment_formula(name, build):
    path = build(generators.GENERATORS[name]().array)
    if not path.monotone:
        pytest.skip("u(s) is defined on monotone paths only")
    rng = np.random.default_rng(7)
    lo, hi = path.node_s[0], path.node_s[-1]
    nodes = path.node_s
    s = np.concatenate([rng.uniform(lo, hi, 20_000), nodes, np.nextafter(nodes, -np.inf), np.nextafter(nodes, np.inf)])
    s = np.clip(s, lo, hi)
    np.testing.assert_array_equal(path._u_inside(s), path._u_inside_reference(s))
