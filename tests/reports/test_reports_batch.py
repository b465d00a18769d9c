"""The batch report: self-contained HTML, escaped user text, CSVs that parse, a PDF."""

import csv
import json
import re
from html.parser import HTMLParser

import numpy as np
import pytest
from report_runs import mechanism_batch, spring_batch

from station.cli import main
from station.reports.build import build_report

EVIL = '<script>alert("x")</script>&$\\frac{1}{0}$'


class Collector(HTMLParser):
    """Every src/href attribute and every <script> of a page."""

    def __init__(self):
        super().__init__()
        self.links, self.scripts = [], 0

    def handle_starttag(self, tag, attrs):
        if tag == "script":
            self.scripts += 1
        for k, v in attrs:
            if k in ("src", "href", "xlink:href") and v:
                self.links.append(v)


def test_report_is_self_contained_with_every_section(batch_dir, tmp_path):
    res = build_report(batch_dir, tmp_path / "out", pdf=True)
    page = res.html.read_text(encoding="utf-8")
    c = Collector()
    c.feed(page)
    assert c.scripts == 0
    assert all(not re.match(r"(?i)(https?:)?//", link) for link in c.links), c.links
    assert all(link.startswith("#") for link in c.links)  # only in-page anchors
    assert "<link" not in page and "@import" not in page
    assert set(re.findall(r"url\((.)", page)) <= {"#"}  # only in-page references (SVG clip paths)
    ids = re.findall(r'\bid="([^"]+)"', page)
    assert len(ids) == len(set(ids))  # the figures' ids do not collide
    assert page.count("<svg") == 2 * 2 + 2  # per profile: drawing + overlay; springs: 2
    for text in ("Summary", "Provenance", "Profile A", "Profile B", "Side springs",
                 "correction factor", "0.57", "0.022", "tester", "station-rig"):
        assert text in page
    assert res.pdf is not None and res.pdf.read_bytes().startswith(b"%PDF")
    assert res.pdf.stat().st_size > 10_000


def test_malicious_sample_name_is_escaped(tmp_path):
    runs = tmp_path / "runs"
    mechanism_batch(runs, batch="evil", samples=(EVIL,))
    res = build_report(runs / "evil", tmp_path / "out", pdf=True)
    page = res.html.read_text(encoding="utf-8")
    assert "<script" not in page
    assert "&lt;script&gt;alert(&quot;x&quot;)&lt;/script&gt;" in page
    c = Collector()
    c.feed(page)
    assert c.scripts == 0


def test_csvs_parse_and_agree_with_the_analysis(batch_dir, tmp_path):
    res = build_report(batch_dir, tmp_path / "out")
    names = {p.name for p in res.csvs}
    assert {"summary.csv", "metrics.csv", "curves.csv", "springs.csv", "extrema.csv"} <= names
    rows = list(csv.DictReader((tmp_path / "out" / "summary.csv").open()))
    assert [r["profile"] for r in rows] == ["A", "B"]
    p = res.data.summary.profiles[0]
    peak = next(s for s in p.stats if s.key == "peak_force_n")
    assert float(rows[0]["peak_force_mean_n"]) == pytest.approx(peak.mean, rel=1e-5)
    metrics = list(csv.DictReader((tmp_path / "out" / "metrics.csv").open()))
    assert len(metrics) == 6 and all(float(m["rmse_n"]) >= 0 for m in metrics)
    curves = list(csv.DictReader((tmp_path / "out" / "curves.csv").open()))
    assert len(curves) == 2 * p.grid_mm.size
    springs = list(csv.DictReader((tmp_path / "out" / "springs.csv").open()))
    assert [float(s["k_n_per_mm"]) for s in springs] == pytest.approx([0.221, 0.224, 0.219], rel=0.01)
    table = json.loads(res.spring_table.read_text())
    assert table["schema"] == "station-spring-table" and table["source"] == "lab"
    t12 = next(e for e in table["side"] if e["thickness_mm"] == 1.2)
    assert t12["n_samples"] == 3
    assert t12["factor"] == pytest.approx(np.mean([0.221, 0.224, 0.219]) / 0.3905, abs=0.005)


def test_lab_table_loads_back_for_the_estimator(batch_dir, tmp_path):
    from station.model.springs import load_table, side_k

    res = build_report(batch_dir, tmp_path / "out")
    table = load_table(res.spring_table)
    assert side_k(1.2, table) == pytest.approx(np.mean([0.221, 0.224, 0.219]), rel=0.01)


def test_deviating_cut_is_flagged_in_the_report(tmp_path):
    runs = tmp_path / "runs"
    mechanism_batch(runs, batch="dev", samples=("A",), scales=(1.0, 1.01, 0.75))
    res = build_report(runs / "dev", tmp_path / "out")
    page = res.html.read_text(encoding="utf-8")
    assert "cut 3 deviates" in page and "re-cut" in page


def test_limits_give_a_verdict(batch_dir, tmp_path):
    limits = tmp_path / "limits.json"
    limits.write_text(json.dumps({"default": {"tolerance_rel": 0.01, "tolerance_n": 0.0}}))
    out = tmp_path / "out"
    assert main(["report", str(batch_dir), "--out", str(out), "--limits", str(limits)]) == 0
    page = (out / "report.html").read_text()
    assert "FAIL" in page


def test_cli_prints_the_report_path_last(batch_dir, tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["report", str(batch_dir), "--out", str(out), "--pdf"]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    assert lines[-1] == str(out / "report.html")
    assert (out / "report.pdf").exists()


@pytest.mark.parametrize("setup,message", [
    (lambda tmp: tmp / "missing", "no such batch folder"),
    (lambda tmp: (tmp / "empty").mkdir() or tmp / "empty", "no readable run files"),
])
def test_bad_batch_folders_are_one_line_errors(tmp_path, capsys, setup, message):
    assert main(["report", str(setup(tmp_path)), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1


def test_a_broken_file_in_the_batch_is_listed_not_fatal(batch_dir, tmp_path):
    (batch_dir / "broken.h5").write_bytes(b"not hdf5")
    res = build_report(batch_dir, tmp_path / "out")
    assert any("broken.h5" in s for s in res.data.skipped)
    assert "broken.h5" in res.html.read_text()


def test_run_status_and_operator_notes_become_flags(tmp_path):
    from station.storage import set_run_note

    runs = tmp_path / "runs"
    paths = mechanism_batch(runs, batch="notes", samples=("A",))
    set_run_note(paths[1], "burr on the left flank <b>", flagged=True)
    res = build_report(runs / "notes", tmp_path / "out")
    flags = res.data.summary.profiles[0].flags
    assert any("cut 2" in f and "flagged by the operator" in f and "burr" in f for f in flags)
    page = res.html.read_text()
    assert "burr on the left flank &lt;b&gt;" in page and "Methods" in page


def test_golden_run_limits(tmp_path):
    runs = tmp_path / "runs"
    golden = mechanism_batch(runs, batch="gold", samples=("A",), scales=(1.0,))[0]
    mechanism_batch(runs, batch="lot", samples=("A",), scales=(1.0, 0.99, 0.8))
    limits = tmp_path / "limits.json"
    limits.write_text(json.dumps({"profiles": {"A": {"golden_run": str(golden), "tolerance_rel": 0.05}}}))
    out = tmp_path / "out"
    assert main(["report", str(runs / "lot"), "--out", str(out), "--limits", str(limits)]) == 0
    rows = list(csv.DictReader((out / "metrics.csv").open()))
    assert [r["passed"] for r in rows] == ["yes", "yes", "no"]


def test_batches_without_estimates_or_without_profiles(tmp_path):
    from report_runs import cycles_of, write_run

    runs = tmp_path / "runs"
    x, d, s = cycles_of(4.0)
    write_run(runs, sample="imported", cut=1, batch="noest", disp=x, force=0.3 * x, direction=d, stroke=s)
    res = build_report(runs / "noest", tmp_path / "o1", pdf=True)
    page = res.html.read_text()
    assert "no estimate" in page and res.pdf.exists()
    spring_batch(runs, batch="springs_only")
    res = build_report(runs / "springs_only", tmp_path / "o2")
    assert res.data.summary.profiles == () and len(res.data.springs) == 1
    assert "Side springs" in res.html.read_text()


def test_non_latin_sample_names_without_font_warnings(tmp_path):
    import warnings

    runs = tmp_path / "runs"
    mechanism_batch(runs, batch="jp", samples=("試料A",))
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        res = build_report(runs / "jp", tmp_path / "out", pdf=True)
    assert not [w for w in caught if "Glyph" in str(w.message)]
    assert "試料A" in res.html.read_text(encoding="utf-8")
