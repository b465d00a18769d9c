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


def test_sides_as_typed():
    side = SideSpec.parse("sawtooth teeth=4 height_mm=0.8 rising=false")
    assert side.generator == "sawtooth"
    assert dict(side.params) == {"teeth": 4, "height_mm": 0.8, "rising": False}
    assert SideSpec.parse("left.svg").file == "left.svg"
    with pytest.raises(StationError, match="name=value"):
        SideSpec.parse("bump 1.2")


def test_a_plan_copied_into_the_batch_folder_still_finds_its_files(tmp_path):
    from station.workflow.runner import BatchRunner

    (tmp_path / "plans").mkdir()
    (tmp_path / "plans" / "left.json").write_text(
        '{"points": [[0, 0], [0, 4.5], [0.8, 10], [0, 14.5], [0, 16.5]], "name": "left"}'
    )
    plan_path = tmp_path / "plans" / "p.toml"
    plan_path.write_text('name = "files"\n[[profiles]]\nlabel = "A"\nleft = { file = "left.json" }\n')
    plan = load_plan(plan_path)
    runner = BatchRunner.open(plan, tmp_path / "runs")
    resumed = BatchRunner.resume(runner.batch_dir)
    mech = resumed.plan.profiles[0].build(resumed.plan.base_dir)
    assert mech.left.points[2] == (0.8, 10.0)
    assert BatchRunner.open(plan, tmp_path / "runs").plan.name == "files"  # same plan: resumes
