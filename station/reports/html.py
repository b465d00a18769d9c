"""The self-contained HTML report: one file, inline CSS and SVG, no external resource.

Every string that comes from a user or a file (sample names, operators, notes, paths, firmware
names) goes through :func:`esc` (``html.escape`` with quotes), so a sample named
``<script>`` shows as text.
"""

from __future__ import annotations

import datetime as _dt
import html
from pathlib import Path
from typing import Any, Iterable, Sequence

from station import __version__
from station.model.batch import ProfileSummary
from station.reports import sections as sec
from station.reports.collect import BatchData, SpringFamily
from station.reports.sections import TableSpec, describe_mechanism, num, pct  # noqa: F401 (re-exported)
from station.storage.provenance import firmware_label, rig_label, truth_summary, virtual_rig_of

CSS = """
:root { --ink:#1f2328; --muted:#57606a; --rule:#d0d7de; --soft:#f6f8fa; --accent:#0a4a7a;
        --warn:#9a6700; --warnbg:#fff8c5; --bad:#a40e26; --badbg:#ffebe9; --ok:#1a7f37; --okbg:#dafbe1; }
* { box-sizing: border-box; }
html { font-size: 15px; }
body { margin: 0; color: var(--ink); background: #fff;
       font: 1rem/1.5 "Source Sans 3", "Segoe UI", system-ui, -apple-system, "Helvetica Neue", Arial, sans-serif; }
main { max-width: 62rem; margin: 0 auto; padding: 2.5rem 2rem 4rem; }
header.cover { border-bottom: 3px solid var(--accent); padding-bottom: 1rem; margin-bottom: 2rem; }
header.cover .kicker { text-transform: uppercase; letter-spacing: .12em; font-size: .75rem; color: var(--accent); font-weight: 600; }
h1 { font-size: 1.9rem; line-height: 1.2; margin: .2rem 0 .4rem; font-weight: 650; }
h2 { font-size: 1.35rem; margin: 2.6rem 0 .8rem; padding-top: .6rem; border-top: 1px solid var(--rule); font-weight: 650; }
h3 { font-size: 1.08rem; margin: 1.6rem 0 .5rem; font-weight: 650; }
p.meta { color: var(--muted); margin: 0; font-size: .9rem; }
p.lead { font-size: 1.05rem; }
nav.toc { background: var(--soft); border: 1px solid var(--rule); border-radius: 6px; padding: .8rem 1.2rem; font-size: .92rem; }
nav.toc ol { margin: .3rem 0 0; padding-left: 1.2rem; columns: 2; }
nav.toc a { color: var(--accent); text-decoration: none; }
table { border-collapse: collapse; width: 100%; margin: .6rem 0 1rem; font-size: .88rem;
        font-variant-numeric: tabular-nums; }
caption { caption-side: top; text-align: left; font-size: .85rem; color: var(--muted); padding-bottom: .35rem; }
caption b { color: var(--ink); }
th, td { padding: .32rem .55rem; border-bottom: 1px solid var(--rule); vertical-align: top; }
thead th { border-bottom: 1.5px solid var(--ink); text-align: left; font-weight: 600; white-space: nowrap; }
td.n, th.n { text-align: right; white-space: nowrap; }
tbody tr:nth-child(even) td { background: #fbfcfd; }
table.kv th { width: 13rem; text-align: left; font-weight: 600; color: var(--muted); }
.figrow { display: flex; gap: 1.2rem; align-items: flex-start; flex-wrap: wrap; }
figure { margin: .6rem 0 1.2rem; }
figure.wide { flex: 1 1 30rem; }
figure.narrow { flex: 0 0 13rem; }
figure svg.figure { width: 100%; height: auto; display: block; }
figcaption { font-size: .85rem; color: var(--muted); margin-top: .3rem; }
figcaption b { color: var(--ink); }
.badge { display: inline-block; border-radius: 999px; padding: .05rem .6rem; font-size: .78rem; font-weight: 650; letter-spacing: .03em; }
.pass { background: var(--okbg); color: var(--ok); }
.fail { background: var(--badbg); color: var(--bad); }
.none { background: var(--soft); color: var(--muted); }
ul.flags { list-style: none; padding: 0; margin: .4rem 0 1rem; }
ul.flags li { border-left: 4px solid var(--warn); background: var(--warnbg); padding: .4rem .7rem; margin: .3rem 0; font-size: .9rem; }
ul.methods { padding-left: 1.1rem; font-size: .92rem; } ul.methods li { margin: .3rem 0; }
ul.flags li.bad { border-color: var(--bad); background: var(--badbg); }
p.sim { border: 2px solid var(--warn); background: var(--warnbg); padding: .5rem .8rem; margin-top: .8rem; font-weight: 600; }
p.ok { border-left: 4px solid var(--ok); background: var(--okbg); padding: .4rem .7rem; font-size: .9rem; }
.muted { color: var(--muted); }
code { font-family: ui-monospace, "SF Mono", Menlo, Consolas, monospace; font-size: .85em; }
footer { margin-top: 3rem; padding-top: .8rem; border-top: 1px solid var(--rule); color: var(--muted); font-size: .8rem; }
section.profile, section.springs { break-before: page; }
@media print {
  html { font-size: 11pt; } main { max-width: none; padding: 0; } nav.toc { display: none; }
  h2 { border-top: none; } a { color: inherit; text-decoration: none; }
  figure, table { break-inside: avoid; }
}
"""


def esc(value: Any) -> str:
    return html.escape(str(value), quote=True)


def table(header: Sequence[str], rows: Iterable[Sequence[str]], *, caption: str = "",
          numeric: Sequence[int] = (), cls: str = "") -> str:
    """An HTML table; header and caption are escaped here, cells must already be HTML."""
    ncols = set(numeric)
    head = "".join(f'<th{" class=n" if i in ncols else ""}>{esc(h)}</th>' for i, h in enumerate(header))
    body = "".join(
        "<tr>" + "".join(f'<td{" class=n" if i in ncols else ""}>{c}</td>' for i, c in enumerate(r)) + "</tr>"
        for r in rows
    )
    cap = f"<caption>{caption}</caption>" if caption else ""
    return f'<table class="{cls}">{cap}<thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>'


def spec_table(spec: TableSpec, n: "Figures", cls: str = "") -> str:
    """A :class:`~station.reports.sections.TableSpec` as an HTML table (cells escaped here;
    verdict cells as badges)."""
    verdicts = set(spec.verdicts)
    rows = [[_badge_text(c) if i in verdicts or c in ("PASS", "FAIL") else esc(c) for i, c in enumerate(r)]
            for r in spec.rows]
    return table(spec.header, rows, numeric=spec.numeric, caption=n.caption(esc(spec.caption)), cls=cls)


def _badge_text(text: str) -> str:
    return badge(None if text == "no limits" else text == "PASS") if text in ("PASS", "FAIL", "no limits") else esc(text)


def kv_table(pairs: Iterable[tuple[str, str]], caption: str = "") -> str:
    body = "".join(f"<tr><th>{esc(k)}</th><td>{v}</td></tr>" for k, v in pairs)
    cap = f"<caption>{caption}</caption>" if caption else ""
    return f'<table class="kv">{cap}<tbody>{body}</tbody></table>'


def badge(passed: bool | None) -> str:
    if passed is None:
        return '<span class="badge none">no limits</span>'
    return '<span class="badge pass">PASS</span>' if passed else '<span class="badge fail">FAIL</span>'


def anchor(name: str) -> str:
    return "p-" + "".join(c if c.isalnum() else "-" for c in name)


# -------------------------------------------------------------------------------------------
# provenance


def _distinct(values: Iterable[Any]) -> list[str]:
    out: list[str] = []
    for v in values:
        if v in (None, "", {}, []):
            continue
        s = _describe(v)
        if s not in out:
            out.append(s)
    return out


def _describe(v: Any) -> str:
    if isinstance(v, dict):
        keys = ("name", "sensor", "serial", "version", "protocol", "board", "kind", "range",
                "slope", "intercept", "method", "date")
        parts = [f"{k} {v[k]}" for k in keys if k in v and not isinstance(v[k], (dict, list))]
        nested = [f"{k}: {_describe(x)}" for k, x in v.items() if isinstance(x, dict)]
        if not parts and not nested:
            parts = [f"{k} {x}" for k, x in list(v.items())[:6] if not isinstance(x, (dict, list))]
        return "; ".join(parts + nested)
    return str(v)


def _when(iso: str) -> str:
    try:
        t = _dt.datetime.fromisoformat(iso.replace("Z", "+00:00"))
    except ValueError:
        return iso
    if t.tzinfo is not None:
        t = t.astimezone(_dt.timezone.utc)
    return t.strftime("%Y-%m-%d %H:%M UTC")


def any_virtual(data: BatchData) -> bool:
    """Was any run of the batch recorded on the virtual rig (simulated data)?"""
    return any(virtual_rig_of(r.meta) is not None for r in data.runs)


def simulated_notice(data: BatchData) -> str:
    n = sum(virtual_rig_of(r.meta) is not None for r in data.runs)
    return (f"Simulated data: {n} of {len(data.runs)} run(s) were recorded on the virtual rig (the real "
            "firmware on an emulated ADS1115 and a physical model of the bench), not on a physical "
            "specimen. Seed and ground truth are in the provenance.")


def rig_kinds(data: BatchData) -> list[str]:
    """"21 run(s) on the virtual rig (seed 0)", "3 run(s) on a physical rig", ... ."""
    counts: dict[str, int] = {}
    for r in data.runs:
        note = virtual_rig_of(r.meta)
        if note is not None:
            key = f"the virtual rig (simulated data; seed {note.get('seed')}" + (
                f", faults {note['faults']}" if note.get("faults") else "") + ")"
        else:
            label = rig_label(r.meta)
            key = "a physical rig" if label == "physical rig" else label
        counts[key] = counts.get(key, 0) + 1
    return [f"{n} run(s) on {k}" if not k.startswith("imported") else f"{n} run(s) {k}"
            for k, n in counts.items()]


def virtual_truths(data: BatchData) -> list[str]:
    """Per virtual run: the truth the simulator used for that cut."""
    out = []
    for r in data.runs:
        note = virtual_rig_of(r.meta)
        if note is not None:
            out.append(f"{Path(r.path).name}: {truth_summary(note)}")
    return out


def provenance_pairs(data: BatchData) -> list[tuple[str, str]]:
    metas = [r.meta for r in data.runs]
    starts = sorted(_when(str(m.get("start_time"))) for m in metas if m.get("start_time"))
    ends = sorted(_when(str(m.get("end_time"))) for m in metas if m.get("end_time"))
    join = lambda xs: "<br>".join(esc(x) for x in xs) or '<span class="muted">not recorded</span>'  # noqa: E731
    statuses: dict[str, int] = {}
    for m in metas:
        statuses[str(m.get("status") or "unknown")] = statuses.get(str(m.get("status") or "unknown"), 0) + 1
    return [
        ("Batch", esc(data.name)),
        ("Folder", f"<code>{esc(data.folder)}</code>"),
        ("Run files", f"{len(data.runs)} ("
         + ", ".join(f"{n} {esc(s)}" for s, n in sorted(statuses.items())) + ")"),
        *([("Files skipped", join(data.unreadable))] if data.unreadable else []),
        ("Measured", join([f"{starts[0]} to {ends[-1] if ends else '…'}"] if starts else [])),
        ("Operators", join(_distinct(m.get("operator") for m in metas))),
        ("Station versions", join(_distinct(m.get("station_version") for m in metas))),
        ("Rig", join(rig_kinds(data))),
        *([("Virtual rig truth", join(virtual_truths(data)))] if any_virtual(data) else []),
        ("Firmware", join(_distinct(firmware_label(m.get("firmware")) for m in metas))),
        ("Calibrations", join(_distinct(m.get("calibration") for m in metas))),
        ("Estimates", esc(data.estimator) if data.estimator else '<span class="muted">—</span>'),
        ("Rigs and sources", join(_distinct(f"{m.get('rig') or '?'} / {m.get('source') or '?'}" for m in metas))),
        ("Report generated", esc(f"{_dt.datetime.now(_dt.timezone.utc).strftime('%Y-%m-%d %H:%M UTC')} "
                                 f"by station {__version__}")),
    ]


# -------------------------------------------------------------------------------------------
# sections


class Figures:
    """Numbers figures and tables in document order."""

    def __init__(self) -> None:
        self.fig = 0
        self.tab = 0

    def figure(self, svg: str, caption: str, cls: str = "wide") -> str:
        self.fig += 1
        return (f'<figure class="{cls}">{svg}<figcaption><b>Figure {self.fig}.</b> {caption}'
                "</figcaption></figure>")

    def caption(self, text: str) -> str:
        self.tab += 1
        return f"<b>Table {self.tab}.</b> {text}"


def summary_section(data: BatchData, n: Figures) -> str:
    n_flags = sum(len(p.flags) for p in data.summary.profiles)
    intro = (f"<p class=lead>{len(data.summary.profiles)} profile(s), {data.summary.n_cuts} cut(s)"
             + (f", {sum(len(f.fits) for f in data.springs)} spring sample(s)" if data.springs else "")
             + f". {n_flags} flag(s) to review.</p>")
    tab = spec_table(sec.summary_table(data), n)
    skipped = ""
    if data.skipped:
        skipped = ("<h3>Files not included</h3><ul class=flags>"
                   + "".join(f"<li>{esc(s)}</li>" for s in data.skipped) + "</ul>")
    flag_html = flag_list(data.summary.flags, "No flags: every cut agrees with its siblings.")
    return f'<section id="summary"><h2>1. Summary</h2>{intro}{tab}{flag_html}{skipped}</section>'


def flag_list(flags: Sequence[str], none_text: str) -> str:
    """Flags as a list (deviations and failures marked), or a green note when there are none."""
    if not flags:
        return f"<p class=ok>{esc(none_text)}</p>"
    items = "".join(
        f'<li class="{"bad" if "FAIL" in f or "deviates" in f else ""}">{esc(f)}</li>' for f in flags
    )
    return f"<h3>Flags</h3><ul class=flags>{items}</ul>"


def metrics_table(p: ProfileSummary, n: Figures) -> str:
    return spec_table(sec.metrics_table(p), n)


def extrema_table(p: ProfileSummary, n: Figures) -> str:
    spec = sec.extrema_table(p)
    return "" if spec is None else spec_table(spec, n)


def hysteresis_table(p: ProfileSummary, n: Figures) -> str:
    spec = sec.hysteresis_table(p)
    return "" if spec is None else spec_table(spec, n)


def profile_section(i: int, p: ProfileSummary, runs: Sequence[Any], profile_svg: str,
                    overlay_svg: str, n: Figures) -> str:
    meta = esc(sec.profile_meta(p))
    if p.limits is not None:
        meta += " " + badge(p.passed)
    figs = ('<div class="figrow">'
            + n.figure(profile_svg, f"Edge profile of {esc(p.name)} in the (u, s) frame.", "narrow")
            + n.figure(overlay_svg, esc(sec.overlay_caption(p))) + "</div>")
    files = ", ".join(f"<code>{esc(Path(r.path).name)}</code>" for r in runs)
    return (f'<section class="profile" id="{anchor(p.name)}"><h2>{i}. Profile {esc(p.name)}</h2>'
            f'<p class="meta">{meta}</p>{figs}'
            + metrics_table(p, n) + extrema_table(p, n) + hysteresis_table(p, n)
            + flag_list(p.flags, "No flags for this profile.")
            + f'<p class="meta">Run files: {files}</p></section>')


def spring_section(i: int, fam: SpringFamily, scatter_svg: str, factor_svg: str, n: Figures,
                   table_file: str | None) -> str:
    note = (f'<p class="meta">Lab-calibrated table written to <code>{esc(table_file)}</code>.</p>'
            if table_file else "")
    return (f'<section class="springs" id="springs-{esc(fam.kind)}"><h2>{i}. Spring characterization: '
            f"{esc(fam.kind)} springs</h2>"
            + n.figure(scatter_svg, "Force vs displacement of each sample (decimated), fitted lines "
                       "from the onset over the fit range (shaded).")
            + spec_table(sec.spring_table(fam), n)
            + n.figure(factor_svg, "Spring coefficient per sample and the correction factor with its "
                       "mean, beside the paper's mean ± SD (grey band).")
            + spec_table(sec.factor_table(fam), n) + note + "</section>")


def document(data: BatchData, sections: Sequence[str], toc: Sequence[tuple[str, str]]) -> str:
    now = _dt.datetime.now(_dt.timezone.utc).strftime("%d %B %Y")
    toc_html = "".join(f'<li><a href="#{esc(a)}">{esc(t)}</a></li>' for a, t in toc)
    return (
        "<!DOCTYPE html>\n<html lang=en><head><meta charset=utf-8>"
        '<meta name=viewport content="width=device-width, initial-scale=1">'
        f"<title>Batch report: {esc(data.name)}</title><style>{CSS}</style></head><body><main>"
        '<header class="cover"><div class="kicker">Shape-Haptics Station · batch report</div>'
        f"<h1>{esc(data.name)}</h1>"
        f'<p class="meta">{now} · {len(data.runs)} run file(s) · station {esc(__version__)}</p>'
        + (f'<p class="sim">{esc(simulated_notice(data))}</p>' if any_virtual(data) else "")
        + "</header>"
        f'<nav class="toc"><b>Contents</b><ol>{toc_html}</ol></nav>'
        + "".join(sections)
        + '<footer>Generated by Shape-Haptics Station. Forces in N, displacements in mm from the rest '
          "position. Methods: docs/analysis.md. CSV tables of every number in this report are in the "
          "same folder.</footer></main></body></html>\n"
    )


def methods_section(i: int, data: BatchData) -> str:
    """How the numbers were made, in a few lines (the full text is docs/analysis.md)."""
    body = "".join(f"<li><b>{esc(lead)}</b> {esc(text)}</li>" for lead, text in sec.methods_items(data))
    return (f'<section id="methods"><h2>{i}. Methods</h2><ul class="methods">{body}</ul>'
            '<p class="meta">Full definitions: docs/analysis.md of Shape-Haptics Station.</p></section>')


def provenance_section(data: BatchData, n: Figures) -> str:
    return ('<section id="provenance"><h2>2. Provenance</h2>'
            + kv_table(provenance_pairs(data), n.caption("Where these numbers come from."))
            + "</section>")
