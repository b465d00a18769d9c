"""``build_report``: a batch folder in, a report folder out (HTML, CSVs, optional PDF).

The HTML file is self-contained (inline CSS and SVG). Nothing in the batch folder is written;
in the output folder only the report's own files are (re)written.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping

from station.errors import ReportError, StationError
from station.model.batch import Limits
from station.model.compare import JND
from station.reports import figures, html, tables
from station.reports.collect import BatchData, collect_batch

REPORT_NAME = "report.html"


@dataclass(frozen=True)
class ReportFiles:
    """What :func:`build_report` wrote."""

    html: Path
    csvs: tuple[Path, ...]
    pdf: Path | None
    spring_table: Path | None
    data: BatchData


def _prepare_out(out_dir: Path, batch_dir: Path) -> Path:
    out = Path(out_dir)
    if out.resolve() == batch_dir.resolve():
        raise ReportError(f"--out must not be the batch folder itself ({batch_dir}); use e.g. {batch_dir / 'report'}")
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ReportError(f"cannot create the report folder {out}: {exc.strerror or exc}") from exc
    if not os.access(out, os.W_OK):
        raise ReportError(f"the report folder {out} is not writable")
    return out


def write_spring_table(data: BatchData, path: Path) -> Path | None:
    """A lab-calibrated spring table from the batch's spring samples (one entry per variant:
    the FEA slope, the mean factor of its samples and their mean k), over the paper's table."""
    if not data.springs:
        return None
    from station.model import springs

    side: dict = {}
    base: dict = {}
    for fam in data.springs:
        by_variant: dict[tuple, list] = {}
        for fit, info in zip(fam.fits, fam.infos):
            if info is None or info.assumed or fit.factor is None or fit.fea_slope_n_per_mm is None:
                continue
            spec = info.spec
            key = ((float(spec["thickness_mm"]),) if fam.kind == "side" and "thickness_mm" in spec
                   else (float(spec["width_mm"]), float(spec["thickness_mm"]))
                   if fam.kind == "base" and {"width_mm", "thickness_mm"} <= set(spec) else None)
            if key is not None:
                by_variant.setdefault(key, []).append(fit)
        for key, fits in by_variant.items():
            n = len(fits)
            entry = springs.SpringEntry(
                fea_slope_n_per_mm=fits[0].fea_slope_n_per_mm,
                factor=sum(f.factor for f in fits) / n,
                adjusted_n_per_mm=sum(f.k_n_per_mm for f in fits) / n,
                n_samples=n,
            )
            (side if fam.kind == "side" else base)[key[0] if fam.kind == "side" else key] = entry
    if not side and not base:
        return None
    table = springs.new_lab_table(side=side, base=base, notes=f"fitted from batch {data.name}")
    return springs.save_table(table, path)


def build_report(
    batch_dir: str | Path,
    out_dir: str | Path,
    *,
    pdf: bool = False,
    limits: Mapping[str, Limits] | None = None,
    jnd: JND | None = None,
    mode: str = "sandbox",
    table: Any = None,
) -> ReportFiles:
    """Analyse ``batch_dir`` and write ``report.html``, the CSVs and (``pdf``) ``report.pdf``."""
    batch = Path(batch_dir)
    data = collect_batch(batch, limits=limits, jnd=jnd, mode=mode, table=table)
    out = _prepare_out(Path(out_dir), batch)
    try:
        csvs = tables.write_all(data, out)
        table_path = None
        try:
            table_path = write_spring_table(data, out / "spring_table.json")
        except StationError as exc:
            data = _with_skip(data, f"spring table not written ({exc})")
        with figures.quiet_glyphs():
            page = render_html(data, table_file=table_path.name if table_path else None)
        html_path = out / REPORT_NAME
        tmp = html_path.with_name(html_path.name + ".tmp")
        tmp.write_text(page, encoding="utf-8")
        os.replace(tmp, html_path)
        pdf_path = None
        if pdf:
            from station.reports.pdf import write_pdf

            with figures.quiet_glyphs():
                pdf_path = write_pdf(data, out / "report.pdf",
                                     table_file=table_path.name if table_path else None)
    except OSError as exc:
        raise ReportError(f"cannot write the report into {out}: {exc.strerror or exc}") from exc
    return ReportFiles(html_path, tuple(csvs), pdf_path, table_path, data)


def _with_skip(data: BatchData, reason: str) -> BatchData:
    from dataclasses import replace

    return replace(data, skipped=data.skipped + (reason,))


def render_html(data: BatchData, *, table_file: str | None = None) -> str:
    """The report page for analysed batch data."""
    n = html.Figures()
    sections = [html.summary_section(data, n), html.provenance_section(data, n)]
    toc = [("summary", "Summary"), ("provenance", "Provenance")]
    i = 3
    for p in data.summary.profiles:
        mech = data.mechanisms.get(p.name)
        pfig = figures.profile_figure(mech)
        ofig = figures.overlay_figure(p)
        sections.append(html.profile_section(i, p, data.profile_runs.get(p.name, ()),
                                             figures.to_svg(pfig), figures.to_svg(ofig), n))
        toc.append((html.anchor(p.name), f"Profile {p.name}"))
        i += 1
    for fam in data.springs:
        sfig = figures.spring_scatter_figure(fam.kind, fam.samples)
        ffig = figures.factor_figure(
            fam.kind, [f.label for f in fam.fits], [f.k_n_per_mm for f in fam.fits],
            [f.factor for f in fam.fits],
            None if fam.summary.paper_factor is None else (fam.summary.paper_factor, fam.summary.paper_sd),
        )
        sections.append(html.spring_section(i, fam, figures.to_svg(sfig), figures.to_svg(ffig), n,
                                            table_file))
        toc.append((f"springs-{fam.kind}", f"{fam.kind.capitalize()} springs"))
        i += 1
    sections.append(html.methods_section(i, data))
    toc.append(("methods", "Methods"))
    return html.document(data, sections, toc)
