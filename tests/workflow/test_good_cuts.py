"""Only good cuts count: a run that is not "ok" is accepted only with a recorded override."""

import json

import pytest

from station.workflow.plan import BatchPlan, ProfileSpec, SideSpec
from station.workflow.runner import (
    STATE_FILE, BatchRunner, NotGoodError, Phase, StepStatus,
)


def _plan(cuts=2):
    spec = ProfileSpec(label="A", name="pA", left=SideSpec(points=((0.0, 0.0), (0.0, 16.5))))
    return BatchPlan(name="b1", profiles=(spec,), cuts=cuts, cycles=2, operator="ana")


def _recorded(runner, name, **status):
    runner.mounted()
    runner.tared()
    path = runner.batch_dir / name
    path.write_bytes(b"run")
    runner.recorded(path, **status)
    return path


def _state(runner):
    return json.loads((runner.batch_dir / STATE_FILE).read_text())["steps"]


def test_an_aborted_run_is_not_accepted_without_an_override(tmp_path):
    runner = BatchRunner.open(_plan(), tmp_path)
    _recorded(runner, "r1.h5", status="aborted", reason="the station was closed after 1 cycles")
    assert runner.review_problem() == "the run is aborted: the station was closed after 1 cycles"
    with pytest.raises(NotGoodError, match="cut A1 is not a good cut"):
        runner.accept()
    with pytest.raises(NotGoodError):
        runner.accept(override="   ")
    assert runner.phase is Phase.REVIEW and runner.step.cut == 1
    assert _state(runner)["A/1"]["status"] == "recorded"
    assert _state(runner)["A/1"]["run_status"] == "aborted"


def test_the_override_is_recorded_with_who_when_why(tmp_path):
    runner = BatchRunner.open(_plan(), tmp_path)
    _recorded(runner, "r1.h5", status="incomplete", reason="rig lost")
    runner.accept(override="only two cycles needed", by="bo")
    step = _state(runner)["A/1"]
    assert step["status"] == "accepted"
    assert step["override"]["reason"] == "only two cycles needed"
    assert step["override"]["by"] == "bo"
    assert step["override"]["run_status"] == "incomplete"
    assert step["override"]["at"].endswith("+00:00")
    resumed = BatchRunner.resume(runner.batch_dir)
    rec = resumed.record(resumed.steps[0])
    assert rec.override is not None and rec.override.reason == "only two cycles needed"
    assert not rec.good


def test_a_good_run_needs_no_override_and_stores_none(tmp_path):
    runner = BatchRunner.open(_plan(), tmp_path)
    _recorded(runner, "r1.h5", status="ok")
    assert runner.review_problem() is None
    runner.accept()
    step = _state(runner)["A/1"]
    assert step["status"] == "accepted" and step["run_status"] == "ok"
    assert step["override"] is None


def test_flagging_a_bad_run_keeps_the_note_as_its_override(tmp_path):
    runner = BatchRunner.open(_plan(), tmp_path)
    _recorded(runner, "r1.h5", status="failed", reason="sensor unplugged")
    runner.flag("kept to show the failure")
    step = _state(runner)["A/1"]
    assert step["status"] == "flagged"
    assert step["override"]["reason"] == "kept to show the failure"
    assert step["override"]["by"] == "ana"  # the plan's operator


def test_retake_clears_the_bad_status(tmp_path):
    runner = BatchRunner.open(_plan(), tmp_path)
    _recorded(runner, "r1.h5", status="aborted")
    runner.retake()
    runner.tared()
    second = runner.batch_dir / "r2.h5"
    second.write_bytes(b"run")
    runner.recorded(second, status="ok")
    runner.accept()
    step = _state(runner)["A/1"]
    assert step["run_status"] == "ok" and step["override"] is None
    assert step["retaken"] == ["retaken/r1.h5"]


def test_a_state_without_run_status_reads_it_from_the_run_file(tmp_path):
    """States written before run statuses were kept: the file decides (here unreadable)."""
    runner = BatchRunner.open(_plan(), tmp_path)
    _recorded(runner, "r1.h5", status="ok")
    path = runner.batch_dir / STATE_FILE
    state = json.loads(path.read_text())
    del state["steps"]["A/1"]["run_status"]
    path.write_text(json.dumps(state))
    resumed = BatchRunner.resume(runner.batch_dir)
    assert resumed.phase is Phase.REVIEW
    assert resumed.review_problem().startswith("the run is unreadable")
    with pytest.raises(NotGoodError):
        resumed.accept()
    assert resumed.record(resumed.steps[0]).status is StepStatus.RECORDED
