"""Spring tables: the sandbox's FEA slopes round to the paper's Tables 1-2; lookups; lab tables."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from station.errors import SpringTableError
from station.model import springs

#: Tables 1-2 of the paper as printed (source named in the file and in tests/data/paper/README.md).
PAPER_TABLES = Path(__file__).resolve().parents[1] / "data" / "paper" / "tables_1_2.json"


def _paper_tables() -> tuple[dict, dict]:
    """Side springs {T: (fea, adjusted)} and base springs {(W, T): (fea, adjusted)}."""
    doc = json.loads(PAPER_TABLES.read_text(encoding="utf-8"))
    side = {r["thickness_mm"]: (r["fea_slope_n_per_mm"], r["adjusted_slope_n_per_mm"]) for r in doc["side_springs"]}
    base = {
        (r["width_mm"], r["thickness_mm"]): (r["fea_slope_n_per_mm"], r["adjusted_slope_n_per_mm"])
        for r in doc["base_springs"]
    }
    return side, base


def test_paper_tables_parse_to_16_and_15_springs():
    side, base = _paper_tables()
    assert len(side) == 16 and len(base) == 15


def test_side_fea_and_adjusted_slopes_round_to_table_1():
    side, _ = _paper_tables()
    for t, (fea, adjusted) in side.items():
        assert round(springs.side_fea_slope(t), 2) == pytest.approx(fea, abs=1e-9), t
        assert round(springs.side_k(t), 2) == pytest.approx(adjusted, abs=1e-9), t


#: Table 2 cells whose last printed digit differs from the sandbox's FEA slope rounded (the
#: paper rounded from other digits); documented in docs/estimator.md.
KNOWN_TABLE_2_LAST_DIGIT = {("fea", 16.0, 1.4), ("fea", 24.0, 1.6), ("adjusted", 16.0, 1.8)}


def test_base_fea_and_adjusted_slopes_round_to_table_2():
    _, base = _paper_tables()
    off = set()
    for (w, t), (fea, adjusted) in base.items():
        for kind, ours, paper in (("fea", springs.base_fea_slope(w, t), fea), ("adjusted", springs.base_k(w, t), adjusted)):
            assert abs(ours - paper) <= 0.0101, (kind, w, t)
            if round(ours, 2) != paper:
                off.add((kind, w, t))
    assert off == KNOWN_TABLE_2_LAST_DIGIT


def test_defaults_are_the_sandbox_coefficients():
    assert springs.side_k(1.2) == pytest.approx(0.222585, abs=1e-12)
    assert springs.base_k(20, 1.4) == pytest.approx(0.216727, abs=1e-12)
    assert springs.SIDE_FACTOR == 0.57 and springs.BASE_FACTOR == 0.49


def test_interpolation_is_linear_within_a_family_and_bilinear_for_base():
    assert springs.side_fea_slope(1.25) == pytest.approx((0.3905 + 0.4991) / 2)
    assert springs.base_fea_slope(18, 1.3) == pytest.approx((0.5520 + 0.8838 + 0.2765 + 0.4423) / 4)
    assert springs.side_k(1.25, factor=0.6) == pytest.approx(0.6 * (0.3905 + 0.4991) / 2)


@pytest.mark.parametrize("t", [0.9, 2.6, 1.55, 2.05, float("nan")])
def test_side_thickness_outside_or_between_families_is_refused(t):
    with pytest.raises(SpringTableError):
        springs.side_k(t)


def test_between_families_message_says_no_cuttable_spring():
    with pytest.raises(SpringTableError, match="matches no spring that can be cut"):
        springs.side_k(1.55)


@pytest.mark.parametrize("w,t", [(15, 1.4), (25, 1.4), (20, 0.8), (20, 2.0)])
def test_base_outside_the_table_is_refused(w, t):
    with pytest.raises(SpringTableError):
        springs.base_k(w, t)


def test_lab_table_round_trips_and_overrides(tmp_path):
    entry = springs.SpringEntry(fea_slope_n_per_mm=0.3905, factor=0.61, n_samples=3, date="2026-12-01")
    table = springs.new_lab_table({1.2: entry}, notes="three cuts", date="2026-12-01")
    path = springs.save_table(table, tmp_path / "lab.json")
    data = json.loads(path.read_text())
    assert data["schema"] == "station-spring-table" and data["version"] == 1
    loaded = springs.load_table(path)
    assert springs.side_k(1.2, loaded) == pytest.approx(0.3905 * 0.61)
    assert springs.side_k(1.3, loaded) == pytest.approx(springs.side_k(1.3))
    assert loaded.side[1.2].n_samples == 3
    assert loaded.to_dict() == table.to_dict()


@pytest.mark.parametrize(
    "content",
    ["not json", json.dumps({"schema": "other"}), json.dumps({"schema": "station-spring-table", "version": 9}),
     json.dumps({"schema": "station-spring-table", "version": 1, "side": [{"thickness_mm": 1.2}]})],
)
def test_bad_table_files_are_spring_table_errors(tmp_path, content):
    p = tmp_path / "t.json"
    p.write_text(content)
    with pytest.raises(SpringTableError):
        springs.load_table(p)


def test_estimate_uses_a_lab_table(tmp_path):
    from station.model.estimator import estimate
    from station.model.generators import flat
    from station.model.mechanism import Mechanism

    lab = springs.new_lab_table({1.2: springs.SpringEntry(0.3905, 1.0)})
    a = estimate(Mechanism(flat()), fabrication_checks=False)
    b = estimate(Mechanism(flat()), table=lab, fabrication_checks=False)
    assert b.k_side_n_per_mm == pytest.approx(0.3905)
    assert b.sides["left"].friction_n[5] == pytest.approx(a.sides["left"].friction_n[5] / 0.57)
