"""Report figures, drawn with matplotlib (Agg backend; no display, no network).

Each ``*_figure`` function returns a matplotlib ``Figure`` so the same drawing goes into the
HTML report (as inline SVG, :func:`to_svg`) and into the PDF. Text the user typed (sample names)
is passed through :func:`label`, which keeps matplotlib from reading it as mathtext.
"""

from __future__ import annotations

import contextlib
import io
import re
import warnings
from typing import Iterator, Sequence

import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from station.model.batch import ProfileSummary  # noqa: E402
from station.model.fit import SpringFit  # noqa: E402

#: The report's palette: ink, estimate, cuts (colour-blind safe, Okabe-Ito), band.
INK = "#1f2328"
MUTED = "#6e7781"
ESTIMATE = "#1f2328"
CUT_COLOURS = ("#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#F0E442")
BAND = "#0072B2"

SVG_FONTS = "'DejaVu Sans', 'Segoe UI', 'Helvetica Neue', Helvetica, Arial, sans-serif"

RC = {
    "font.family": ["DejaVu Sans"],
    "font.size": 8.5,
    "axes.titlesize": 9.5,
    "axes.labelsize": 8.5,
    "axes.edgecolor": "#57606a",
    "axes.labelcolor": INK,
    "axes.linewidth": 0.6,
    "axes.spines.top": False,
    "axes.spines.right": False,
    "axes.grid": True,
    "grid.color": "#d0d7de",
    "grid.linewidth": 0.4,
    "xtick.color": "#57606a",
    "ytick.color": "#57606a",
    "xtick.major.width": 0.6,
    "ytick.major.width": 0.6,
    "legend.frameon": False,
    "legend.fontsize": 7.5,
    "svg.fonttype": "none",
    "svg.hashsalt": "station",
}
matplotlib.rcParams.update(RC)


@contextlib.contextmanager
def quiet_glyphs() -> Iterator[None]:
    """Silence matplotlib's "Glyph ... missing from font" warnings while drawing a report.

    Sample names in scripts DejaVu Sans lacks (CJK, say) still show in the HTML, whose SVG
    text the browser draws with its own fonts; only the PDF shows boxes for them."""
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=r"Glyph .* missing from", category=UserWarning)
        yield


def label(text: object) -> str:
    """User text safe for matplotlib: ``$`` would start mathtext."""
    return str(text).replace("\\", "\\\\").replace("$", r"\$")


_svg_counter = iter(range(1, 1 << 62))


def to_svg(fig: Figure) -> str:
    """The figure as an inline ``<svg>`` element: no XML prolog, DOCTYPE or metadata links,
    and element ids made unique to this figure (many figures share one HTML page)."""
    buf = io.StringIO()
    fig.savefig(buf, format="svg", metadata={"Date": None, "Creator": None, "Format": None,
                                              "Type": None})
    svg = buf.getvalue()
    svg = svg[svg.index("<svg"):]
    svg = re.sub(r"<metadata>.*?</metadata>", "", svg, flags=re.S)
    # Text stays text (svg.fonttype none): name fallbacks so that a browser without DejaVu Sans
    # uses a sans-serif face, not its default serif.
    svg = svg.replace("font-family: 'DejaVu Sans'", f"font-family: {SVG_FONTS}")
    prefix = f"f{next(_svg_counter)}-"
    ids = set(re.findall(r'\bid="([^"]+)"', svg))
    if ids:
        pattern = re.compile(r'(\bid="|#)(' + "|".join(re.escape(i) for i in sorted(ids, key=len, reverse=True)) + r')(?=[")])')
        svg = pattern.sub(lambda m: m.group(1) + prefix + m.group(2), svg)
    # Responsive: let CSS size it, keep the aspect ratio from the viewBox.
    svg = re.sub(r'<svg([^>]*?) width="[^"]*" height="[^"]*"', r'<svg\1', svg, count=1)
    return svg.replace("<svg", '<svg role="img" class="figure"', 1)


def short_names(names: Sequence[str]) -> list[str]:
    """Drop the words all names share in front ("side T1.2 cut 1" -> "cut 1")."""
    words = [n.split(" ") for n in names]
    k = 0
    while len(names) > 1 and all(len(w) > k + 2 for w in words) and len({w[k] for w in words}) == 1:
        k += 1
    return [" ".join(w[k:]) for w in words]


def _figure(w_in: float, h_in: float, **margins: float) -> Figure:
    """A figure with fixed margins (fractions); constrained layout would double the drawing time."""
    fig = Figure(figsize=(w_in, h_in))
    fig.subplots_adjust(**{"left": 0.11, "right": 0.98, "bottom": 0.14, "top": 0.96, **margins})
    return fig


def profile_figure(mechanism: object | None) -> Figure:
    """The slider's edge profile(s) in the (u, s) frame: s along the slider, u outward."""
    fig = _figure(2.2, 3.2, left=0.3, right=0.95, top=0.9)
    draw_profile(fig.add_subplot(), mechanism)
    return fig


def draw_profile(ax, mechanism: object | None) -> None:
    drawn = False
    if mechanism is not None:
        profiles = getattr(mechanism, "profiles", {}) or {}
        for i, (side, prof) in enumerate(profiles.items()):
            pts = np.asarray(getattr(prof, "array", prof), dtype=float)
            sign = -1.0 if side == "left" else 1.0
            ax.fill_betweenx(pts[:, 1], 0, sign * pts[:, 0], color=CUT_COLOURS[i], alpha=0.15,
                             linewidth=0)
            ax.plot(sign * pts[:, 0], pts[:, 1], color=CUT_COLOURS[i], lw=1.2, label=side)
            drawn = True
    if drawn:
        ax.axvline(0, color=MUTED, lw=0.6, ls=":")
        ax.set_xlabel("u (mm), outward →")
        ax.set_ylabel("s along the slider (mm)")
        ax.set_aspect("equal", adjustable="datalim")
        ax.legend(loc="upper center", ncols=2, bbox_to_anchor=(0.5, 1.12))
    else:
        ax.text(0.5, 0.5, "no profile\nin the run files", ha="center", va="center",
                color=MUTED, transform=ax.transAxes)
        ax.set_axis_off()


def overlay_figure(p: ProfileSummary) -> Figure:
    """Measured cuts (press solid, release dashed) on the estimate, with the cuts' SD band;
    below, when there is an estimate, each cut's press error with the JND band."""
    if p.estimate is None:
        fig = _figure(5.0, 3.2)
        draw_overlay(fig.add_subplot(), p)
        return fig
    fig = _figure(5.0, 4.1, top=0.97, bottom=0.11, hspace=0.08, left=0.13)
    draw_overlay_with_errors(fig, p)
    return fig


def draw_overlay_with_errors(fig: Figure, p: ProfileSummary, rect: tuple[float, float, float, float] | None = None
                             ) -> None:
    """The overlay above the error subplot, sharing d; in ``rect`` (figure fractions left,
    bottom, width, height) or in the figure's subplot area. The y-labels are aligned."""
    kw = {"height_ratios": (3, 1.15)}
    if rect is not None:
        gs = fig.add_gridspec(2, 1, left=rect[0], bottom=rect[1], right=rect[0] + rect[2],
                              top=rect[1] + rect[3], hspace=0.08, **kw)
        top = fig.add_subplot(gs[0])
        bottom = fig.add_subplot(gs[1], sharex=top)
    else:
        top, bottom = fig.subplots(2, 1, sharex=True, gridspec_kw=kw)
    draw_overlay(top, p)
    top.set_xlabel("")
    top.tick_params(labelbottom=False)
    draw_errors(bottom, p)
    fig.align_ylabels([top, bottom])


def draw_errors(ax, p: ProfileSummary) -> None:
    """Press error (measured − forward estimate) per cut, over the ±JND band of the estimate."""
    g = p.grid_mm
    fwd = np.asarray(p.estimate.forward_n, dtype=float)
    jnd = next((c.comparison.jnd for c in p.cuts if c.comparison is not None), None)
    if jnd is not None:
        thr = jnd.threshold_n(fwd)
        ax.fill_between(g, -thr, thr, color=MUTED, alpha=0.15, linewidth=0,
                        label=f"JND ({jnd.weber:.0%}, ≥ {jnd.floor_n:g} N)")
    ax.axhline(0, color=ESTIMATE, lw=0.8)
    past_rest = g > 1e-9  # the preload step at d = 0 is no error of the curve (see Methods)
    for i, cut in enumerate(p.cuts):
        err = cut.press.force_n - fwd
        ok = past_rest & np.isfinite(err)  # empty bins are skipped, not drawn as gaps
        ax.plot(g[ok], err[ok], color=CUT_COLOURS[i % len(CUT_COLOURS)], lw=0.9)
    ax.set_xlabel("displacement d (mm)")
    ax.set_ylabel("error (N)")
    ax.set_xlim(g[0], g[-1])
    ax.legend(loc="upper left", fontsize=6.5)


def draw_overlay(ax, p: ProfileSummary) -> None:
    g = p.grid_mm
    if p.estimate is not None:
        ax.plot(g, p.estimate.forward_n, color=ESTIMATE, lw=1.8, label="estimate, forward", zorder=5)
        ax.plot(g, p.estimate.reverse_n, color=ESTIMATE, lw=1.3, ls=(0, (4, 2)),
                label="estimate, reverse", zorder=5)
    for mean, sd, name in ((p.press_mean_n, p.press_sd_n, "press"),
                           (p.release_mean_n, p.release_sd_n, "release")):
        ok = np.isfinite(mean) & np.isfinite(sd)
        if ok.any():
            ax.fill_between(g, np.where(ok, mean - sd, np.nan), np.where(ok, mean + sd, np.nan),
                            color=BAND, alpha=0.16, linewidth=0,
                            label="mean ± SD of cuts" if name == "press" else None)
    for i, cut in enumerate(p.cuts):
        c = CUT_COLOURS[i % len(CUT_COLOURS)]
        pk, rl = np.isfinite(cut.press.force_n), np.isfinite(cut.release.force_n)
        ax.plot(g[pk], cut.press.force_n[pk], color=c, lw=0.9, label=f"cut {label(cut.label)}")
        ax.plot(g[rl], cut.release.force_n[rl], color=c, lw=0.9, ls=(0, (2, 1.5)))
    ax.set_xlabel("displacement d (mm)")
    ax.set_ylabel("force (N)")
    ax.set_xlim(g[0], g[-1])
    ax.legend(loc="upper left", ncols=2)


def spring_scatter_figure(kind: str, samples: Sequence[tuple[str, np.ndarray, np.ndarray, SpringFit]]
                          ) -> Figure:
    """Force vs displacement of each spring sample (decimated) with its fitted line."""
    fig = _figure(5.0, 3.2, top=0.92)
    draw_spring_scatter(fig.add_subplot(), kind, samples)
    return fig


def draw_spring_scatter(ax, kind: str, samples: Sequence[tuple[str, np.ndarray, np.ndarray, SpringFit]]
                        ) -> None:
    for i, (name, x, y, fit) in enumerate(samples):
        c = CUT_COLOURS[i % len(CUT_COLOURS)]
        step = max(1, x.size // 600)
        ax.scatter(x[::step], y[::step], s=2.5, color=c, alpha=0.45, linewidths=0)
        lo, hi = fit.range_mm
        xs = np.array([fit.onset_mm, hi])
        ax.plot(xs, fit.k_n_per_mm * (xs - fit.onset_mm), color=c, lw=1.2,
                label=f"{label(name)}: k = {fit.k_n_per_mm:.4f} N/mm, R² = {fit.r2:.4f}")
        ax.axvspan(lo, hi, color=c, alpha=0.04, linewidth=0)
    ax.set_xlabel("displacement (mm)")
    ax.set_ylabel("force (N)")
    ax.set_title(f"{kind.capitalize()} springs: force vs deflection and fits", loc="left")
    ax.legend(loc="upper left")


def factor_figure(kind: str, names: Sequence[str], ks: Sequence[float],
                  factors: Sequence[float | None], paper: tuple[float, float] | None) -> Figure:
    """k per sample (left) and the correction factor per sample beside the paper's (right)."""
    fig = _figure(5.0, 2.4, bottom=0.2, top=0.9, wspace=0.45, left=0.13)
    ax1, ax2 = fig.subplots(1, 2)
    xs = np.arange(len(names))
    ticks = [label(n) for n in short_names(names)]
    ax1.bar(xs, ks, color=CUT_COLOURS[0], width=0.6)
    ax1.set_xticks(xs, ticks, rotation=30, ha="right")
    ax1.set_ylabel("k (N/mm)")
    ax1.set_title("Spring coefficient per sample", loc="left")
    fs = np.array([np.nan if f is None else f for f in factors], dtype=float)
    if np.isfinite(fs).any():
        ax2.scatter(xs, fs, color=CUT_COLOURS[1], zorder=3, s=18, label="measured")
        m = float(np.nanmean(fs))
        ax2.axhline(m, color=CUT_COLOURS[1], lw=1.0, label=f"mean {m:.3f}")
        if paper is not None:
            ax2.axhspan(paper[0] - paper[1], paper[0] + paper[1], color=MUTED, alpha=0.18,
                        linewidth=0)
            ax2.axhline(paper[0], color=MUTED, lw=1.0, ls="--",
                        label=f"paper {paper[0]:.2f} ± {paper[1]:.3f}")
        lo = float(np.nanmin(fs))
        hi = float(np.nanmax(fs))
        if paper is not None:
            lo, hi = min(lo, paper[0] - paper[1]), max(hi, paper[0] + paper[1])
        pad = max(0.01, 0.3 * (hi - lo))
        ax2.set_ylim(lo - 4.0 * pad, hi + pad)  # room for the legend below the points
        ax2.set_xlim(-0.6, len(names) - 0.4)
        ax2.set_xticks(xs, ticks, rotation=30, ha="right")
        ax2.set_ylabel("correction factor")
        ax2.set_title("Correction factor", loc="left")
        ax2.legend(loc="lower left", ncols=1, fontsize=6.5)
    else:
        ax2.text(0.5, 0.5, "no FEA data:\nno correction factor", ha="center", va="center",
                 color=MUTED, transform=ax2.transAxes)
        ax2.set_axis_off()
    return fig
