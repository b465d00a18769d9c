"""The PDF version of the report, drawn with matplotlib's PdfPages (no browser, no network).

A4 portrait pages: a cover with the summary and the flags, one page per profile (profile
drawing, FD overlay, metrics table, flags), one per spring family.
"""

from __future__ import annotations

import datetime as _dt
import html as htmllib
import re
import textwrap
from pathlib import Path
from typing import Sequence

from matplotlib.backends.backend_pdf import PdfPages
from matplotlib.figure import Figure

from station import __version__
from station.model.batch import ProfileSummary
from station.reports import figures, html
from station.reports.collect import BatchData, SpringFamily

A4_IN = (8.27, 11.69)


def _fmt(v: object, digits: int = 3) -> str:
    if v is None:
        return "—"
    try:
        f = float(v)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        return str(v)
    return "—" if f != f else f"{f:.{digits}f}"


def _table(ax, header: Sequence[str], rows: Sequence[Sequence[str]], *, font: float = 7.0,
           align: str = "right") -> None:
    ax.set_axis_off()
    if not rows:
        return
    first = 0.3 if len(header) > 2 else 0.5
    widths = [first] + [(1.0 - first) / (len(header) - 1)] * (len(header) - 1)
    t = ax.table(cellText=[[figures.label(c) for c in r] for r in rows],
                 colLabels=[figures.label(h) for h in header], loc="upper center",
                 cellLoc=align, colLoc=align, colWidths=widths)
    t.auto_set_font_size(False)
    t.set_fontsize(font)
    t.scale(1.0, 1.25)
    for (r, c), cell in t.get_celld().items():
        cell.set_edgecolor("#d0d7de")
        cell.set_linewidth(0.4)
        if r == 0:
            cell.set_text_props(weight="bold")
            cell.set_edgecolor(figures.INK)
        if c == 0:
            cell.set_text_props(ha="left")
            cell._loc = "left"


def _text(ax, lines: Sequence[str], *, size: float = 7.5, width: int = 110) -> None:
    ax.set_axis_off()
    wrapped = [w for ln in lines for w in (textwrap.wrap(ln, width) or [""])]
    ax.text(0, 1, figures.label("\n".join(wrapped)), va="top", ha="left", fontsize=size,
            transform=ax.transAxes, color=figures.INK, linespacing=1.4)


def _page(title: str, subtitle: str = "") -> Figure:
    fig = Figure(figsize=A4_IN)
    fig.text(0.07, 0.955, figures.label(title), fontsize=14, weight="bold", color=figures.INK)
    if subtitle:
        fig.text(0.07, 0.935, figures.label(subtitle), fontsize=8, color=figures.MUTED)
    fig.add_artist(__import__("matplotlib.lines", fromlist=["Line2D"]).Line2D(
        [0.07, 0.93], [0.925, 0.925], color="#0a4a7a", lw=1.5))
    return fig


def _cover(data: BatchData) -> Figure:
    now = _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    fig = _page(f"Batch report: {data.name}",
                f"Shape-Haptics Station {__version__} · {now} · {len(data.runs)} run file(s)")
    rows = []
    for p in data.summary.profiles:
        st = {s.key: s for s in p.stats}
        pk, rm, g = st.get("peak_force_n"), st.get("rmse_rel"), st.get("gain")
        rows.append([p.name, str(p.n_cuts),
                     f"{_fmt(pk.mean)} ± {_fmt(pk.sd)}" if pk else "—",
                     f"{100 * rm.mean:.1f} %" if rm and rm.mean is not None else "—",
                     _fmt(g.mean if g else None, 2),
                     ", ".join(d.label for d in p.deviations) or "—",
                     "—" if p.passed is None else ("PASS" if p.passed else "FAIL")])
    ax = fig.add_axes((0.07, 0.66, 0.86, 0.24))
    _table(ax, ["Profile", "Cuts", "Peak force (N)", "RMSE/peak", "Gain a", "Deviating", "Verdict"], rows)
    flags = list(data.summary.flags) or ["No flags: every cut agrees with its siblings."]
    _text(fig.add_axes((0.07, 0.30, 0.86, 0.34)), ["Flags:"] + [f"• {f}" for f in flags] +
          ([""] + ["Not included:"] + [f"• {s}" for s in data.skipped] if data.skipped else []))
    prov = [[k, _plain(v)] for k, v in html.provenance_pairs(data)]
    _table(fig.add_axes((0.07, 0.04, 0.86, 0.24)), ["Provenance", ""], prov, font=6.5, align="left")
    return fig


def _plain(fragment: str) -> str:
    """Text of an HTML table cell from :mod:`station.reports.html` (for the PDF)."""
    text = re.sub(r"<br\s*/?>", "; ", fragment)
    return htmllib.unescape(re.sub(r"<[^>]+>", "", text))


def _profile_page(p: ProfileSummary, mechanism: object | None) -> Figure:
    fig = _page(f"Profile {p.name}", f"{p.n_cuts} cut(s)"
                + ("" if p.passed is None else f" · verdict {'PASS' if p.passed else 'FAIL'}"))
    figures.draw_profile(fig.add_axes((0.08, 0.60, 0.20, 0.27)), mechanism)
    figures.draw_overlay(fig.add_axes((0.37, 0.60, 0.56, 0.30)), p)
    header = ["Metric"] + [f"Cut {c.label}" for c in p.cuts] + ["Mean", "SD"]
    rows = [[s.label + (f" ({s.unit})" if s.unit else "")] + [_fmt(v) for v in s.values]
            + [_fmt(s.mean), _fmt(s.sd)] for s in p.stats]
    _table(fig.add_axes((0.07, 0.22, 0.86, 0.32)), header, rows, font=6.5)
    _text(fig.add_axes((0.07, 0.03, 0.86, 0.16)),
          ["Flags:"] + ([f"• {f}" for f in p.flags] or ["• none"]), size=7)
    return fig


def _spring_page(fam: SpringFamily) -> Figure:
    s = fam.summary
    fig = _page(f"Spring characterization: {fam.kind} springs",
                f"{s.n_samples} sample(s) · factor {_fmt(s.factor_mean)} ± {_fmt(s.factor_sd)} "
                f"(paper {_fmt(s.paper_factor, 2)} ± {_fmt(s.paper_sd)})")
    figures.draw_spring_scatter(fig.add_axes((0.09, 0.58, 0.84, 0.32)), fam.kind, fam.samples)
    rows = [[f.label, _fmt(f.k_n_per_mm, 4), _fmt(f.r2, 5), _fmt(f.residual_rms_n, 4),
             _fmt(f.onset_mm), _fmt(f.fea_slope_n_per_mm, 4), _fmt(f.factor)] for f in fam.fits]
    _table(fig.add_axes((0.07, 0.25, 0.86, 0.27)),
           ["Sample", "k (N/mm)", "R²", "Resid. RMS (N)", "Onset (mm)", "FEA slope", "Factor"], rows)
    _text(fig.add_axes((0.07, 0.05, 0.86, 0.15)), [
        f"k mean {_fmt(s.k_mean_n_per_mm, 4)} N/mm, SD {_fmt(s.k_sd_n_per_mm, 4)} N/mm.",
        f"Correction factor mean {_fmt(s.factor_mean)}, SD {_fmt(s.factor_sd)}; "
        f"the paper: {_fmt(s.paper_factor, 2)}, SD {_fmt(s.paper_sd)}.",
    ])
    return fig


def write_pdf(data: BatchData, path: Path) -> Path:
    """Write the PDF report to ``path``."""
    with PdfPages(path, metadata={"Title": f"Batch report: {data.name}",
                                  "Creator": f"Shape-Haptics Station {__version__}"}) as pdf:
        pdf.savefig(_cover(data))
        for p in data.summary.profiles:
            pdf.savefig(_profile_page(p, data.mechanisms.get(p.name)))
        for fam in data.springs:
            pdf.savefig(_spring_page(fam))
    return path
