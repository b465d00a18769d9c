"""The batch state machine and its crash-safe state file (no rig needed)."""

import json

import pytest

from station.workflow.plan import BatchPlan, ProfileSpec, SideSpec
from station.workflow.runner import STATE_FILE, BatchRunner, Phase, StepStatus, TransitionError


def _plan(name="b1", cuts=3, labels=("A", "B")):
    profiles = tuple(
        ProfileSpec(label=l, name=f"p{l}", left=SideSpec(points=((0.0, 0.0), (0.0, 16.5))))
        for l in labels
    )
    return BatchPlan(name=name, profiles=profiles, cuts=cuts, cycles=2)


def _record(runner, tmp_path, name):
    runner.mounted()
    runner.tared()
    path = runner.batch_dir / name
    path.write_bytes(b"run")
    runner.recorded(path, status="ok")
    return path


def test_walks_profiles_cut_by_cut_with_prompts(tmp_path):
    runner = BatchRunner.open(_plan(), tmp_path)
    assert runner.phase is Phase.MOUNT
    assert runner.prompt().startswith("Mount profile A (pA), cut 1 of 3")
    for i in range(6):
        _record(runner, tmp_path, f"r{i}.h5")
        assert runner.phase is Phase.REVIEW
        runner.accept()
    assert runner.finished
    assert runner.progress == (6, 6)
    assert len(runner.accepted_runs()) == 6
    assert json.loads((tmp_path / "b1" / STATE_FILE).read_text())["finished"] is True


def test_second_prompt_names_the_next_cut(tmp_path):
    runner = BatchRunner.open(_plan(), tmp_path)
    _record(runner, tmp_path, "r0.h5")
    runner.accept()
    assert "profile A (pA), cut 2 of 3" in runner.prompt()
    assert runner.sample_id() == "A-pA"


def test_retake_keeps_the_old_file_and_records_the_same_cut(tmp_path):
    runner = BatchRunner.open(_plan(cuts=1, labels=("A",)), tmp_path)
    first = _record(runner, tmp_path, "first.h5")
    runner.retake()
    assert runner.phase is Phase.TARE and runner.step.cut == 1
    assert not first.exists() and (runner.batch_dir / "retaken" / "first.h5").exists()
    runner.tared()
    second = runner.batch_dir / "second.h5"
    second.write_bytes(b"x")
    runner.recorded(second, status="ok")
    runner.flag("edge chipped")
    rec = runner.record(runner.steps[0])
    assert rec.status is StepStatus.FLAGGED and rec.note == "edge chipped"
    assert rec.retaken == ("retaken/first.h5",) and rec.run == "second.h5"
    assert runner.finished


def test_resume_after_crash_continues_where_it_stopped(tmp_path):
    plan = _plan()
    runner = BatchRunner.open(plan, tmp_path)
    _record(runner, tmp_path, "r0.h5")
    runner.accept()
    _record(runner, tmp_path, "r1.h5")
    del runner  # the crash: nothing but the files survive

    resumed = BatchRunner.open(plan, tmp_path)
    assert resumed.phase is Phase.REVIEW  # recorded, not yet reviewed
    assert resumed.step.key == "A/2"
    assert resumed.run_path(resumed.step).name == "r1.h5"
    resumed.accept()
    assert resumed.step.key == "A/3" and resumed.phase is Phase.MOUNT
    assert BatchRunner.find_resumable(tmp_path) == [tmp_path / "b1"]


def test_a_different_plan_under_the_same_name_is_refused(tmp_path):
    BatchRunner.open(_plan(), tmp_path)
    with pytest.raises(Exception, match="different batch"):
        BatchRunner.open(_plan(cuts=2), tmp_path)


def test_out_of_order_actions_change_nothing(tmp_path):
    runner = BatchRunner.open(_plan(), tmp_path)
    with pytest.raises(TransitionError):
        runner.accept()
    assert runner.phase is Phase.MOUNT


def test_resume_sets_aside_a_recording_cut_short(tmp_path):
    plan = _plan()
    runner = BatchRunner.open(plan, tmp_path)
    _record(runner, tmp_path, "r0.h5")
    runner.accept()
    orphan = runner.batch_dir / "cut-short.h5"  # the app died while recording cut 2
    orphan.write_bytes(b"partial")
    resumed = BatchRunner.open(plan, tmp_path)
    assert resumed.set_aside == ("interrupted/cut-short.h5",)
    assert (runner.batch_dir / "interrupted" / "cut-short.h5").read_bytes() == b"partial"
    assert (runner.batch_dir / "r0.h5").exists()
    assert resumed.step.key == "A/2" and resumed.phase is Phase.MOUNT
