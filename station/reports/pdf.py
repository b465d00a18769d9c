"""The PDF version of the report, drawn with matplotlib's PdfPages (no browser, no network).

The same content as the HTML page (:mod:`station.reports.sections` gives both the same tables
and texts): summary with verdicts and flags, provenance, one part per profile (profile drawing,
FD overlay with the error subplot, metrics with CV, peaks and valleys, hysteresis, flags, run
files), the spring families and the Methods. A4 portrait; blocks flow down the page and a block
that does not fit starts a new one (a long table continues with its header repeated). Column
widths come from the longest text in each column, and long cells wrap, so nothing overlaps or
runs off the page.
"""

from __future__ import annotations

import datetime as _dt
import html as htmllib
import re
import textwrap
from pathlib import Path
from typing import Callable, Sequence

from matplotlib.backends.backend_pdf import PdfPages
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Rectangle

from station import __version__
from station.reports import figures, html
from station.reports import sections as sec
from station.reports.collect import BatchData
from station.reports.sections import TableSpec

A4_IN = (8.27, 11.69)
MARGIN_IN = 0.6
TOP_IN = 0.75
BOTTOM_IN = 0.6
#: advance of a DejaVu Sans character, in em, for widths and wrapping (digits are 0.636 em, an
#: average lower-case letter about 0.55: the estimate errs wide, so columns never touch)
CHAR_EM = 0.62
TEXT_PT = 7.5
TABLE_PT = 6.5
PASS_COLOUR, FAIL_COLOUR = "#1a7f37", "#a40e26"


def _plain(fragment: str) -> str:
    """Text of an HTML table cell from :mod:`station.reports.html` (for the PDF)."""
    text = re.sub(r"<br\s*/?>", "\n", fragment)
    return htmllib.unescape(re.sub(r"<[^>]+>", "", text))


def _chars(width_in: float, size_pt: float) -> int:
    return max(8, int(width_in * 72 / (size_pt * CHAR_EM)))


def _text_width_in(text: str, size_pt: float) -> float:
    return max((len(line) for line in text.split("\n")), default=0) * size_pt * CHAR_EM / 72


def _wrap(text: str, width_chars: int) -> list[str]:
    out: list[str] = []
    for para in str(text).split("\n"):
        # a range too long for its column ("0.38–4.20") breaks after its dash, not mid-number
        words = [w.replace("–", "– ") if len(w) > width_chars else w for w in para.split(" ")]
        out += textwrap.wrap(" ".join(words), width_chars, break_long_words=True,
                             break_on_hyphens=False) or [""]
    return out


class Document:
    """A4 pages with a cursor: blocks are placed top-down, a new page when one does not fit."""

    def __init__(self, pdf: PdfPages, title: str) -> None:
        self.pdf = pdf
        self.title = title
        self.fig: Figure | None = None
        self.y_in = 0.0
        self.pages = 0
        self.width_in = A4_IN[0] - 2 * MARGIN_IN

    # -- pages -----------------------------------------------------------------------------
    def new_page(self) -> None:
        self.flush()
        self.fig = Figure(figsize=A4_IN)
        self.pages += 1
        self.fig.text(MARGIN_IN / A4_IN[0], 0.35 / A4_IN[1], figures.label(f"{self.title} · page {self.pages}"),
                      fontsize=6.5, color=figures.MUTED)
        self.y_in = TOP_IN

    def flush(self) -> None:
        if self.fig is not None:
            self.pdf.savefig(self.fig)
            self.fig = None

    def room_in(self) -> float:
        return A4_IN[1] - BOTTOM_IN - self.y_in

    def need(self, height_in: float) -> None:
        if self.fig is None or (height_in > self.room_in() and self.y_in > TOP_IN + 0.01):
            self.new_page()

    def _fy(self, y_in: float) -> float:
        return 1.0 - y_in / A4_IN[1]

    def _fx(self, x_in: float) -> float:
        return (MARGIN_IN + x_in) / A4_IN[0]

    # -- blocks ----------------------------------------------------------------------------
    def heading(self, text: str, size: float = 13.0, rule: bool = True) -> None:
        h = size / 72 * 1.5 + 0.12
        self.need(h + 0.6)  # keep a heading with what follows it
        assert self.fig is not None
        self.fig.text(self._fx(0), self._fy(self.y_in + size / 72), figures.label(text),
                      fontsize=size, weight="bold", color=figures.INK, va="baseline")
        self.y_in += h
        if rule:
            self.fig.add_artist(Line2D([self._fx(0), self._fx(self.width_in)],
                                       [self._fy(self.y_in - 0.06)] * 2, color="#0a4a7a", lw=1.2))

    def paragraph(self, text: str, size: float = TEXT_PT, color: str = figures.INK, bold: bool = False,
                  box: str | None = None) -> None:
        width = self.width_in - (0.2 if box else 0.0)
        lines = _wrap(text, _chars(width, size))
        line_in = size / 72 * 1.45
        for i in range(len(lines)):
            self.need(line_in)
            assert self.fig is not None
            if box:
                self.fig.add_artist(Rectangle((self._fx(0), self._fy(self.y_in + line_in)),
                                              self.width_in / A4_IN[0], line_in / A4_IN[1],
                                              transform=self.fig.transFigure, color=box, zorder=0))
            self.fig.text(self._fx(0.1 if box else 0.0), self._fy(self.y_in + size / 72 * 1.1),
                          figures.label(lines[i]), fontsize=size, color=color,
                          weight="bold" if bold else "normal")
            self.y_in += line_in
        self.y_in += 0.08

    def bullets(self, items: Sequence[str], size: float = TEXT_PT, none: str = "none") -> None:
        for item in items or [none]:
            self.paragraph(f"• {item}", size=size)
            self.y_in -= 0.05

    def space(self, inches: float) -> None:
        self.y_in += inches

    def figure(self, height_in: float, draw: Callable[[Figure, tuple[float, float, float, float]], None],
               width_in: float | None = None, x_in: float = 0.0, advance: bool = True) -> None:
        """Call ``draw(fig, rect)`` with a rect (figure fractions) for a block of this height."""
        self.need(height_in)
        assert self.fig is not None
        w = self.width_in if width_in is None else width_in
        rect = (self._fx(x_in), self._fy(self.y_in + height_in), w / A4_IN[0], height_in / A4_IN[1])
        draw(self.fig, rect)
        if advance:
            self.y_in += height_in + 0.1

    def table(self, spec: TableSpec | None, *, caption_no: str = "", first_col_max_in: float | None = None) -> None:
        if spec is None:
            return
        ncols = len(spec.header)
        size = TABLE_PT if ncols <= 10 else 5.8  # wide tables (the springs') in a smaller face
        pad = 0.08
        # natural widths: longest cell (header words may wrap onto two lines)
        nat = []
        for c in range(ncols):
            texts = [spec.header[c]] + [r[c] for r in spec.rows]
            head_words = max((len(w) for w in spec.header[c].split()), default=0)
            longest = max([len(line) for t in texts[1:] for line in str(t).split("\n")] + [head_words,
                          min(len(spec.header[c]), 14)])
            nat.append(longest * size * CHAR_EM / 72 + 2 * pad)
        if first_col_max_in is not None:
            nat[0] = min(nat[0], first_col_max_in)
        total = sum(nat)
        if total > self.width_in:  # shrink the widest columns first: their cells wrap
            excess = total - self.width_in
            order = sorted(range(ncols), key=lambda i: -nat[i])
            for i in order:
                floor = max(0.45, sum(nat) / ncols * 0.6)
                cut = min(excess, max(0.0, nat[i] - floor))
                nat[i] -= cut
                excess -= cut
                if excess <= 1e-6:
                    break
            if excess > 1e-6:
                scale = self.width_in / sum(nat)
                nat = [w * scale for w in nat]
        elif ncols > 3:
            nat = [w + (self.width_in - total) / ncols for w in nat]
        else:  # a key-value table: the last column takes the rest of the line
            nat[-1] += self.width_in - total
        widths = nat
        chars = [_chars(max(0.2, w - 2 * pad), size) for w in widths]
        line_in = size / 72 * 1.35

        def cells(row: Sequence[str]) -> list[list[str]]:
            return [_wrap(str(t), chars[i]) for i, t in enumerate(row)]

        header = cells(spec.header)
        head_h = max(len(c) for c in header) * line_in + 0.06
        caption = f"{caption_no} {spec.caption}".strip()
        cap_lines = _wrap(caption, _chars(self.width_in, 6.8))
        cap_h = len(cap_lines) * 6.8 / 72 * 1.4 + 0.05
        rows = [cells(r) for r in spec.rows]
        row_hs = [max(len(c) for c in r) * line_in + 0.05 for r in rows]
        self.need(cap_h + head_h + (row_hs[0] if row_hs else 0) + 0.1)
        assert self.fig is not None
        for ln in cap_lines:
            self.fig.text(self._fx(0), self._fy(self.y_in + 6.8 / 72 * 1.1), figures.label(ln),
                          fontsize=6.8, color=figures.MUTED)
            self.y_in += 6.8 / 72 * 1.4
        self.y_in += 0.05
        numeric = set(spec.numeric)
        verdicts = set(spec.verdicts)

        def draw_row(texts: list[list[str]], h: float, bold: bool, rule: str, lw: float) -> None:
            assert self.fig is not None
            x = 0.0
            for i, lines in enumerate(texts):
                right = i in numeric
                for j, ln in enumerate(lines):
                    colour = figures.INK
                    if not bold and (i in verdicts or ln in ("PASS", "FAIL")):
                        colour = PASS_COLOUR if ln == "PASS" else FAIL_COLOUR if ln == "FAIL" else figures.MUTED
                    tx = x + widths[i] - pad if right else x + pad
                    self.fig.text(self._fx(tx), self._fy(self.y_in + 0.03 + (j + 0.8) * line_in),
                                  figures.label(ln), fontsize=size, ha="right" if right else "left",
                                  weight="bold" if bold or colour in (PASS_COLOUR, FAIL_COLOUR) else "normal",
                                  color=colour)
                x += widths[i]
            self.y_in += h
            self.fig.add_artist(Line2D([self._fx(0), self._fx(sum(widths))], [self._fy(self.y_in)] * 2,
                                       color=rule, lw=lw))

        draw_row(header, head_h, True, figures.INK, 0.8)
        for r, h in zip(rows, row_hs):
            if h > self.room_in():
                self.new_page()
                draw_row(header, head_h, True, figures.INK, 0.8)
            draw_row(r, h, False, "#d0d7de", 0.4)
        self.y_in += 0.18


def _cover(doc: Document, data: BatchData, n: html.Figures) -> None:
    now = _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    doc.new_page()
    doc.heading(f"Batch report: {data.name}", size=15)
    doc.paragraph(f"Shape-Haptics Station {__version__} · {now} · {len(data.runs)} run file(s)",
                  color=figures.MUTED)
    if html.any_virtual(data):
        doc.paragraph(html.simulated_notice(data), bold=True, box="#fff8c5", size=8)
    doc.heading("1. Summary", size=11, rule=False)
    n_flags = sum(len(p.flags) for p in data.summary.profiles)
    doc.paragraph(f"{len(data.summary.profiles)} profile(s), {data.summary.n_cuts} cut(s)"
                  + (f", {sum(len(f.fits) for f in data.springs)} spring sample(s)" if data.springs else "")
                  + f". {n_flags} flag(s) to review.")
    doc.table(sec.summary_table(data), caption_no=_cap(n), first_col_max_in=1.6)
    doc.paragraph("Flags", bold=True)
    doc.bullets(list(data.summary.flags), none="No flags: every cut agrees with its siblings.")
    if data.skipped:
        doc.paragraph("Files not included", bold=True)
        doc.bullets(list(data.skipped))


def _cap(n: html.Figures) -> str:
    n.tab += 1
    return f"Table {n.tab}."


def _fig_no(n: html.Figures) -> str:
    n.fig += 1
    return f"Figure {n.fig}."


def _provenance(doc: Document, data: BatchData, n: html.Figures) -> None:
    doc.heading("2. Provenance", size=11, rule=False)
    rows = tuple((k, _plain(v)) for k, v in html.provenance_pairs(data))
    doc.table(TableSpec(("Item", "Value"), rows, "Where these numbers come from."),
              caption_no=_cap(n), first_col_max_in=1.4)


def _profile(doc: Document, i: int, p, mechanism, runs, n: html.Figures) -> None:
    doc.new_page()
    doc.heading(f"{i}. Profile {p.name}")
    doc.paragraph(sec.profile_meta(p))
    height = 3.6 if p.estimate is not None else 2.8

    def draw(fig: Figure, rect: tuple[float, float, float, float]) -> None:
        x0, y0, w, h = rect
        figures.draw_profile(fig.add_axes((x0 + 0.06 * w, y0 + 0.1 * h, 0.2 * w, 0.78 * h)), mechanism)
        box = (x0 + 0.38 * w, y0 + 0.08 * h, 0.6 * w, 0.9 * h)
        if p.estimate is not None:
            figures.draw_overlay_with_errors(fig, p, box)
        else:
            figures.draw_overlay(fig.add_axes(box), p)

    doc.figure(height, draw)
    fno_a, fno_b = _fig_no(n), _fig_no(n)
    doc.paragraph(f"{fno_a} Edge profile of {p.name} in the (u, s) frame. {fno_b} {sec.overlay_caption(p)}",
                  size=6.8, color=figures.MUTED)
    doc.table(sec.metrics_table(p), caption_no=_cap(n), first_col_max_in=1.7)
    ext = sec.extrema_table(p)
    if ext is not None:
        doc.table(ext, caption_no=_cap(n))
    hyst = sec.hysteresis_table(p)
    if hyst is not None:
        doc.table(hyst, caption_no=_cap(n))
    doc.paragraph("Flags", bold=True)
    doc.bullets(list(p.flags), none="No flags for this profile.")
    doc.paragraph("Run files: " + sec.run_files_text(runs), size=6.8, color=figures.MUTED)


def _springs(doc: Document, i: int, fam, n: html.Figures, table_file: str | None) -> None:
    doc.new_page()
    doc.heading(f"{i}. Spring characterization: {fam.kind} springs")
    doc.figure(3.0, lambda fig, r: figures.draw_spring_scatter(
        fig.add_axes((r[0] + 0.08 * r[2], r[1] + 0.12 * r[3], 0.9 * r[2], 0.8 * r[3])), fam.kind, fam.samples))
    doc.paragraph(f"{_fig_no(n)} Force vs displacement of each sample (decimated), fitted lines from "
                  "the onset over the fit range (shaded).", size=6.8, color=figures.MUTED)
    doc.table(sec.spring_table(fam), caption_no=_cap(n), first_col_max_in=1.2)
    doc.table(sec.factor_table(fam), caption_no=_cap(n))
    if table_file:
        doc.paragraph(f"Lab-calibrated table written to {table_file}.", size=6.8, color=figures.MUTED)


def _methods(doc: Document, i: int, data: BatchData) -> None:
    doc.new_page()
    doc.heading(f"{i}. Methods")
    for lead, text in sec.methods_items(data):
        doc.paragraph(f"{lead} {text}")
    doc.paragraph("Full definitions: docs/analysis.md of Shape-Haptics Station.", color=figures.MUTED)


def write_pdf(data: BatchData, path: Path, *, table_file: str | None = None) -> Path:
    """Write the PDF report to ``path``."""
    n = html.Figures()
    with PdfPages(path, metadata={"Title": f"Batch report: {data.name}",
                                  "Creator": f"Shape-Haptics Station {__version__}"}) as pdf:
        doc = Document(pdf, f"Batch report: {data.name}")
        _cover(doc, data, n)
        _provenance(doc, data, n)
        i = 3
        for p in data.summary.profiles:
            _profile(doc, i, p, data.mechanisms.get(p.name), data.profile_runs.get(p.name, ()), n)
            i += 1
        for fam in data.springs:
            _springs(doc, i, fam, n, table_file)
            i += 1
        _methods(doc, i, data)
        doc.flush()
    return path
