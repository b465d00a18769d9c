"""Only good cuts count in a report: a cut whose run did not end "ok" is in the statistics
only when the batch kept it by an override (shown with its reason, who and when); otherwise it
is left out, with a note. Real run files (RunWriter) and the batch state the runner writes."""

import json

import numpy as np
import pytest
from report_runs import cycles_of, write_run

from station.model import generators
from station.model.estimator import estimate
from station.model.mechanism import Mechanism
from station.reports.collect import collect_batch
from station.reports.sections import summary_table


def _profile_batch(runs_dir, statuses, *, batch="ov", sample="A"):
    """Cuts 1..N of one profile; cut i is a run closed with statuses[i-1] (status, reason)."""
    rng = np.random.default_rng(3)
    mech = Mechanism(left=generators.bump(), symmetric=True)
    est = estimate(mech)
    paths = []
    for cut, (status, reason) in enumerate(statuses, start=1):
        x, d, s = cycles_of(mech.travel_mm)
        curve = np.where(d >= 0, np.interp(x, est.d_mm, est.forward_n), np.interp(x, est.d_mm, est.reverse_n))
        # the bad cuts are far off, so that counting them would show in the mean peak
        scale = 1.0 if status == "ok" else 0.3
        f = scale * curve + rng.normal(0, 0.004, x.size)
        paths.append(write_run(runs_dir, sample=sample, cut=cut, batch=batch, disp=x + 1.5, force=f,
                               direction=d, stroke=s, mechanism=mech, status=status, reason=reason))
    return paths


def _state(paths, overrides):
    """batch-state.json as BatchRunner writes it: each cut accepted, ``overrides`` maps a cut
    number to the override kept with it."""
    steps = {}
    for cut, p in enumerate(paths, start=1):
        ov = overrides.get(cut)
        steps[f"0:{cut}"] = {"status": "accepted", "run": p.name, "note": "", "retaken": [],
                             "updated": "2026-12-19T00:00:00+00:00", "run_status": "ok" if ov is None else ov["run_status"],
                             "run_reason": "", "override": ov}
    (paths[0].parent / "batch-state.json").write_text(json.dumps({"version": 1, "steps": steps}))


def _peak(data):
    (profile,) = data.summary.profiles
    st = {s.key: s for s in profile.stats}
    return profile, st["peak_force_n"]


def test_a_cut_kept_by_override_counts_and_says_who_why_when(tmp_path):
    paths = _profile_batch(tmp_path / "runs", [("ok", ""), ("aborted", "stopped by the operator after 1 cycles"), ("ok", "")])
    override = {"reason": "the sample broke; this is all it gives", "by": "ada",
                "at": "2026-12-19T00:10:00+00:00", "run_status": "aborted"}
    _state(paths, {2: override})
    data = collect_batch(paths[0].parent)
    profile, peak = _peak(data)
    assert profile.n_cuts == 3 and len(peak.values) == 3
    (flag,) = [f for f in profile.flags if f.startswith("cut 2: run status")]
    for words in ("run status aborted", "stopped by the operator", "kept by override",
                  "the sample broke; this is all it gives", "by ada", "at 2026-12-19T00:10:00+00:00",
                  "counted in the statistics"):
        assert words in flag, (words, flag)


def test_a_cut_not_ok_without_override_is_left_out_with_a_note(tmp_path):
    paths = _profile_batch(tmp_path / "runs", [("ok", ""), ("aborted", "stopped by the operator after 1 cycles"), ("ok", "")])
    _state(paths, {})  # e.g. a state that lost the override, or a run recorded outside the app
    data = collect_batch(paths[0].parent)
    profile, peak = _peak(data)
    assert profile.n_cuts == 2 and [c.label for c in profile.cuts] == ["1", "3"]
    # the aborted cut (30 % of the force) is in no statistic: the good cuts agree within 5 %
    assert len(peak.values) == 2 and min(peak.values) > 0.95 * max(peak.values)
    assert peak.mean == pytest.approx(np.mean(peak.values))
    (flag,) = [f for f in profile.flags if f.startswith("cut 2:")]
    assert "run status aborted" in flag and "left out of the statistics" in flag
    assert summary_table(data).rows[0][1] == "2"


def test_a_profile_without_any_good_cut_is_named_not_analysed(tmp_path):
    runs = tmp_path / "runs"
    paths = _profile_batch(runs, [("ok", "")], batch="mixed", sample="A")
    _profile_batch(runs, [("failed", "the rig was disconnected")], batch="mixed", sample="B")
    data = collect_batch(paths[0].parent)
    assert [p.name for p in data.summary.profiles] == ["A"]
    (note,) = [s for s in data.skipped if s.startswith("B:")]
    assert "not analysed" in note and "run status failed (the rig was disconnected)" in note


def test_the_html_and_the_pdf_show_the_override(tmp_path):
    import html
    import re

    from test_reports_content import pdf_pages

    from station.reports.build import build_report

    paths = _profile_batch(tmp_path / "runs", [("ok", ""), ("aborted", "stopped by the operator after 1 cycles")])
    _state(paths, {2: {"reason": "the sample broke", "by": "ada", "at": "2026-12-19T00:10:00+00:00",
                       "run_status": "aborted"}})
    res = build_report(paths[0].parent, tmp_path / "out", pdf=True)
    page = html.unescape(res.html.read_text(encoding="utf-8"))
    assert 'kept by override: "the sample broke" (by ada at 2026-12-19T00:10:00+00:00)' in page
    text = re.sub(r"\s+", " ", " ".join(t for t, _, _ in pdf_pages(res.pdf)))
    assert "the sample broke" in text and "by ada" in text
