"""What a lab sends: provenance (virtual or physical rig, firmware), a default verdict, limits
files, and a PDF that carries the HTML's content on pages it does not run off."""

import json
import re

import pypdf
import pytest
from report_runs import rig_identity

from station.bench._synth import synth_run
from station.cli import main
from station.firmware import protocol as wire
from station.model import generators
from station.model.mechanism import Mechanism
from station.reports.build import build_report

FIRMWARE_TEXT = f"{wire.FIRMWARE_NAME} {wire.FIRMWARE_VERSION} (protocol {wire.PROTOCOL_VERSION}) on trinket_m0"


def pdf_pages(path):
    """(text, [(x, y, text)], (width, height)) per page: every text run and where it starts."""
    out = []
    for page in pypdf.PdfReader(path).pages:
        spots = []

        def visit(text, cm, tm, font, size, spots=spots):
            if text.strip():
                x = tm[4] * cm[0] + cm[4]
                y = tm[5] * cm[3] + cm[5]
                spots.append((x, y, text.strip(), size * (tm[0] or 1) * (cm[0] or 1)))

        text = page.extract_text(visitor_text=visit)
        out.append((text, spots, (float(page.mediabox.width), float(page.mediabox.height))))
    return out


def test_provenance_names_the_firmware_from_the_runs_own_metadata(batch_dir, tmp_path):
    assert rig_identity()["firmware"] == wire.FIRMWARE_NAME  # the keys the acquisition stores
    res = build_report(batch_dir, tmp_path / "out", pdf=True)
    page = res.html.read_text(encoding="utf-8")
    assert FIRMWARE_TEXT in page
    assert "on a physical rig" in page and "Simulated data" not in page
    text = "\n".join(t for t, _, _ in pdf_pages(res.pdf))
    assert FIRMWARE_TEXT in text


def test_virtual_rig_runs_are_called_simulated_with_seed_and_truth(tmp_path):
    runs = tmp_path / "runs"
    mech = Mechanism(left=generators.bump(), symmetric=True)
    truths = [synth_run(runs, sample="A", cut=cut, batch="virt", seed=11, mechanism=mech, cycles=2)[1]
              for cut in (1, 2)]
    res = build_report(runs / "virt", tmp_path / "out", pdf=True)
    page = res.html.read_text(encoding="utf-8")
    assert "Simulated data: 2 of 2 run(s) were recorded on the virtual rig" in page
    assert "the virtual rig (simulated data; seed 11)" in page
    for t in truths:
        assert f"true k {t['k_n_per_mm']:.4f} N/mm" in page and f"kerf {t['kerf_mm']:.3f} mm" in page
    text = "\n".join(t for t, _, _ in pdf_pages(res.pdf))
    assert "Simulated data" in text and "seed 11" in text


def test_a_default_verdict_without_a_limits_file(batch_dir, tmp_path):
    res = build_report(batch_dir, tmp_path / "out")
    for p in res.data.summary.profiles:
        assert p.passed is True, p.flags  # cuts within 2 % of the estimate: inside the JND band
        assert p.limits.source.startswith("default")
    page = res.html.read_text(encoding="utf-8")
    assert "no limits" not in page and "PASS" in page
    assert "default (JND band around the estimate)" in page


def test_a_limits_file_overrides_the_default_per_profile(batch_dir, tmp_path, capsys):
    limits = tmp_path / "limits.json"
    limits.write_text(json.dumps({"profiles": {"A": {"tolerance_rel": 0.001, "tolerance_n": 0.001}}}))
    out = tmp_path / "out"
    assert main(["report", str(batch_dir), "--out", str(out), "--limits", str(limits)]) == 0
    capsys.readouterr()
    summary = (out / "summary.csv").read_text(encoding="utf-8").splitlines()
    verdicts = {line.split(",")[0]: line.split(",")[10] for line in summary[1:]}
    assert verdicts == {"A": "fail", "B": "pass"}


@pytest.mark.parametrize("content,message", [
    ('{"default": {"tolerance_rel": "ten"}}', "must be a number"),
    ('{"defaults": {}}', "unknown top-level keys: defaults"),
    ('{"profiles": [1, 2]}', "profiles must be an object"),
    ("{not json", "is not valid JSON"),
])
def test_bad_limits_files_are_one_line_errors(batch_dir, tmp_path, capsys, content, message):
    limits = tmp_path / "limits.json"
    limits.write_text(content)
    assert main(["report", str(batch_dir), "--out", str(tmp_path / "o"), "--limits", str(limits)]) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1


def test_the_pdf_carries_the_htmls_content_and_stays_on_its_pages(batch_dir, tmp_path):
    res = build_report(batch_dir, tmp_path / "out", pdf=True)
    page = res.html.read_text(encoding="utf-8")
    pages = pdf_pages(res.pdf)
    # cover (summary, provenance) ... one part per profile, the springs, the Methods
    assert 5 <= len(pages) <= 12, len(pages)
    text = "\n".join(t for t, _, _ in pages)
    flat = re.sub(r"\s+", " ", text)
    html_tables = len(re.findall(r"<b>Table \d+\.</b>", page))
    pdf_tables = len(set(re.findall(r"Table (\d+)\.", flat)))
    assert pdf_tables == html_tables, (pdf_tables, html_tables)
    for needed in ("Provenance", "Verdict", "PASS", "CV", "Peaks and valleys", "Hysteresis meas.",
                   "Complete cycles", "Preload step at rest", "k ± SE", "Methods", "Profile A",
                   "Profile B", "Spring characterization"):
        assert needed in flat, needed
    assert "Methods" in pages[-1][0]
    for n, (_, spots, (w, h)) in enumerate(pages, start=1):
        assert len(spots) > 20, n
        for x, y, s, size in spots:
            assert 0 <= x and 0 <= y <= h, (n, x, y, s)
            # a text run starting near the right edge would run off the page
            assert x + 0.45 * abs(size) * len(s) <= w + 1, (n, x, s)
