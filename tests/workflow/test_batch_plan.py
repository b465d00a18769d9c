"""Batch plans round-trip through TOML and refuse bad input with a reason."""

import pytest

from station.errors import StationError
from station.workflow.plan import BatchPlan, ProfileSpec, SideSpec, load_plan, next_label, save_plan


def test_toml_round_trip(tmp_path):
    plan = BatchPlan(
        name="week-12",
        operator="ana",
        cuts=3,
        cycles=4,
        profiles=(
            ProfileSpec(label="A", name="bumps", left=SideSpec.from_dict({"generator": "bump", "height_mm": 1.2}), symmetric=True),
            ProfileSpec(
                label="B",
                name="pair",
                left=SideSpec(points=((0.0, 0.0), (0.5, 8.0), (0.0, 16.5))),
                right=SideSpec(file="right.svg"),
                mechanism=(("base_spring", False),),
            ),
        ),
    )
    path = save_plan(plan, tmp_path / "plan")
    assert path.suffix == ".toml"
    loaded = load_plan(path)
    assert loaded == plan
    assert loaded.base_dir == tmp_path.resolve()
    assert [s.key for s in loaded.steps()][:4] == ["A/1", "A/2", "A/3", "B/1"]
    assert loaded.profiles[0].left.params == (("height_mm", 1.2),)


@pytest.mark.parametrize(
    "text, reason",
    [
        ("name = 'x'\n", "at least one profile"),
        ("name = 'x'\ncuts = 0\n[[profiles]]\nlabel='A'\nleft={points=[[0,0],[0,16.5]]}\n", "cuts"),
        ("name = '../x'\n[[profiles]]\nlabel='A'\nleft={points=[[0,0],[0,16.5]]}\n", "folder name"),
        ("name = 'x'\n[[profiles]]\nlabel='A'\nleft={}\n", "exactly one"),
        ("name = [\n", "not valid TOML"),
    ],
)
def test_bad_plans_say_why(tmp_path, text, reason):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(StationError, match=reason):
        load_plan(path)


def test_next_label():
    assert next_label([]) == "A"
    assert next_label(["A", "B"]) == "C"
