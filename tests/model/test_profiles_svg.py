"""Profiles from files (JSON, SVG) and the parametric generators."""

from __future__ import annotations

import json

import numpy as np
import pytest

from station.errors import ProfileError
from station.model import generators
from station.model.profile import load_profile

SVG = """<svg xmlns="http://www.w3.org/2000/svg" width="30mm" height="30mm" viewBox="0 0 30 30">
  <g transform="translate(2, 0)">
  <path id="profile" d="{d}"/>
  </g>
  <path id="frame" d="M 0 0 L 1 1"/>
</svg>"""


def _svg(tmp_path, d, name="p.svg"):
    p = tmp_path / name
    p.write_text(SVG.format(d=d))
    return p


def test_svg_lines_beziers_and_arcs_map_to_u_s(tmp_path):
    # Drawn as the sandbox's LEFT profile: P0 at the bottom (y = 20), s up, u to the left.
    d = "M 10 20 L 10 10 Q 9 9.5 9 9 A 1 1 0 0 1 10 8 C 10 7.5 10 7 10 6.5 L 10 3.5"
    prof = load_profile(_svg(tmp_path, d))
    arr = prof.array
    assert arr[0].tolist() == [0.0, 0.0] and arr[-1].tolist() == [0.0, 16.5]
    assert np.all(np.diff(arr[:, 1]) > 0)
    assert arr[:, 0].max() == pytest.approx(1.0, abs=1e-6)  # the quadratic's and arc's far point
    # The arc is a quarter circle of radius 1 centred at u = 0, s = 11 (SVG (10, 9)).
    on_arc = (arr[:, 1] > 11.0) & (arr[:, 1] < 12.0)
    r = np.hypot(arr[on_arc, 0] - 0.0, arr[on_arc, 1] - 11.0)
    np.testing.assert_allclose(r, 1.0, atol=1e-6)
    assert prof.name == "p"


def test_svg_drawn_top_down_and_mirrored(tmp_path):
    d = "M 10 3.5 L 10 12 L 11 13 L 10 14 L 10 20"
    left = load_profile(_svg(tmp_path, d))
    assert left.array[:, 0].min() == pytest.approx(-1.0)  # to the right of the edge = into the slider
    from station.model.svg import load_svg_profile

    right = load_svg_profile(_svg(tmp_path, d), length_mm=16.5, mirror=True)
    assert right.array[:, 0].max() == pytest.approx(1.0)


@pytest.mark.parametrize(
    "d, match",
    [
        ("M 10 20 L 10 10 L 12 12 L 8 12 L 10 3.5", "crosses itself|increase strictly"),
        ("M 10 20 L 10 3.5 Z", "closed"),
        ("M 10 20 L 10 12 M 10 10 L 10 3.5", "subpaths"),
        ("M 10 20 L 10 5", "must end at s = 16.5"),
        ("M 10 20 L 5 10 L 10 3.5", r"\|u\|"),
    ],
)
def test_bad_svg_profiles_are_profile_errors(tmp_path, d, match):
    with pytest.raises(ProfileError, match=match):
        load_profile(_svg(tmp_path, d))


def test_svg_without_marked_profile_and_several_paths(tmp_path):
    p = tmp_path / "two.svg"
    p.write_text('<svg xmlns="http://www.w3.org/2000/svg"><path d="M 0 0 L 0 1"/><path d="M 1 0 L 1 1"/></svg>')
    with pytest.raises(ProfileError, match='id="profile"'):
        load_profile(p)
    q = tmp_path / "broken.svg"
    q.write_text("<svg")
    with pytest.raises(ProfileError):
        load_profile(q)


def test_json_profile_files(tmp_path):
    p = tmp_path / "a.json"
    p.write_text(json.dumps([[0, 0], [0.5, 8], [0, 16.5]]))
    assert load_profile(p).name == "a"
    p.write_text("{not json")
    with pytest.raises(ProfileError, match="not valid JSON"):
        load_profile(p)
    p.write_text(json.dumps({"pts": []}))
    with pytest.raises(ProfileError, match="points"):
        load_profile(p)
    with pytest.raises(ProfileError, match="unknown profile format"):
        load_profile(tmp_path / "a.txt")


@pytest.mark.parametrize("name", sorted(generators.GENERATORS))
def test_generators_make_valid_profiles_with_their_feature(name):
    prof = generators.GENERATORS[name]()
    arr = prof.array
    assert arr[0, 1] == 0 and arr[-1, 1] == 16.5 and arr[0, 0] == 0 and arr[-1, 0] == 0
    if name != "flat":
        assert np.abs(arr[:, 0]).max() > 0.1
    if name in ("detent", "notch"):
        assert arr[:, 0].min() < 0
    longer = generators.GENERATORS[name](length_mm=20.5)
    assert longer.array[-1, 1] == 20.5


def test_generator_arguments_are_checked():
    with pytest.raises(ProfileError):
        generators.triangle(12, 10)
    with pytest.raises(ProfileError):
        generators.sawtooth(teeth=0)
    with pytest.raises(ProfileError):
        generators.bump(height_mm=5.0)
