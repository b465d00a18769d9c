"""Regenerate the figures and the comparison table of docs/estimator.md.

    /work/venv/bin/python docs/figures/estimator_figures.py
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from station.model import generators  # noqa: E402
from station.model._path import fillet_corners, round_corners  # noqa: E402
from station.model.estimator import estimate  # noqa: E402
from station.model.mechanism import Mechanism  # noqa: E402

HERE = Path(__file__).resolve().parent


def curves_figure() -> None:
    fig, axes = plt.subplots(1, 3, figsize=(11, 3.4), sharey=False)
    cases = [
        ("triangle bump, no base spring", Mechanism(generators.triangle(), base_spring=False)),
        ("sawtooth, no base spring", Mechanism(generators.sawtooth(), base_spring=False)),
        ("bump, base spring", Mechanism(generators.bump())),
    ]
    for ax, (title, mech) in zip(axes, cases):
        sb = estimate(mech, fabrication_checks=False)
        ex = estimate(mech, mode="exact", fabrication_checks=False)
        ax.plot(sb.d_mm, sb.forward_n, color="tab:red", label="sandbox press")
        ax.plot(sb.d_mm, sb.reverse_n, color="tab:blue", label="sandbox release")
        ax.plot(ex.d_mm, ex.forward_n, "--", color="tab:red", alpha=0.7, label="exact press")
        ax.plot(ex.d_mm, ex.reverse_n, "--", color="tab:blue", alpha=0.7, label="exact release")
        ax.axhline(0, color="0.6", lw=0.6)
        ax.set_title(title, fontsize=9)
        ax.set_xlabel("displacement d (mm)")
    axes[0].set_ylabel("force (N)")
    axes[0].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(HERE / "estimator_modes.svg")
    plt.close(fig)


def rounding_figure() -> None:
    prof = generators.triangle()
    path = round_corners(prof.array)
    mech = Mechanism(prof, base_spring=False)
    arm = mech.arm()
    sb = estimate(mech, fabrication_checks=False)
    ex = estimate(mech, mode="exact", fabrication_checks=False)
    i = 24
    d = sb.d_mm[i]
    fig, ax = plt.subplots(figsize=(4.2, 4.2))
    pts = path.flatten(32)
    ax.plot(prof.u_mm, prof.s_mm - d, color="0.5", lw=1, label="profile polyline (sharp)")
    ax.plot(pts[:, 0], pts[:, 1] - d, color="k", lw=1.4, label="cut edge, both modes: fillets R = 0.3")
    for est, color, name in ((sb, "tab:orange", "sandbox"), (ex, "tab:green", "exact")):
        tip = arm.outline(est.sides["left"].angle_deg[i])[2:]
        ax.plot(tip[:, 0], tip[:, 1], color=color, lw=1.4, label=f"arm tip, {name} ({est.sides['left'].angle_deg[i]:.3f} deg)")
        ax.plot(est.sides["left"].contact_u_mm[i], est.sides["left"].contact_s_mm[i] - d, "o", color=color, ms=4)
    ax.set_xlim(-1.5, 2.2)
    ax.set_ylim(2.5, 7.5)
    ax.set_aspect("equal")
    ax.set_xlabel("u (mm), toward the arm")
    ax.set_ylabel("s - d (mm), arm frame")
    ax.set_title(f"triangle bump at d = {d:.1f} mm", fontsize=9)
    ax.legend(fontsize=6.5, loc="lower right")
    fig.tight_layout()
    fig.savefig(HERE / "estimator_contact.svg")
    plt.close(fig)


def _rms_pct(a: np.ndarray, b: np.ndarray) -> float:
    return float(100 * np.sqrt(np.mean((a - b) ** 2)) / np.abs(b).max())


def parting_figure() -> None:
    """Where exact and sandbox part on the sawtooth without base spring, and why."""
    mech = Mechanism(generators.sawtooth(), base_spring=False)
    sb = estimate(mech, fabrication_checks=False)
    ex = estimate(mech, mode="exact", friction=0.2, fabrication_checks=False)
    avg = estimate(mech, mode="exact", friction=0.2, average=True, fabrication_checks=False)
    sharp = estimate(mech, mode="exact", friction=0.2, corner_radius_mm=0, fabrication_checks=False)
    fine = estimate(mech, mode="exact", friction=0.2, step_mm=0.02, fabrication_checks=False)
    fig, (top, bot) = plt.subplots(2, 1, figsize=(8, 6.0), sharex=True, gridspec_kw={"height_ratios": [3, 2]})
    top.plot(fine.d_mm, fine.forward_n, color="0.75", lw=3, label="exact, every 0.02 mm")
    top.plot(sb.d_mm, sb.forward_n, "o-", color="tab:red", ms=3, lw=1.2, label="sandbox")
    top.plot(ex.d_mm, ex.forward_n, "s--", color="tab:green", ms=3, lw=1, label="exact (default: fillets, no averaging)")
    top.plot(avg.d_mm, avg.forward_n, "^-", color="tab:blue", ms=3, lw=1, label="exact + the sandbox's 3-sample averaging")
    top.plot(sharp.d_mm, sharp.forward_n, ":", color="tab:purple", lw=1.2, label="exact, sharp corners")
    top.axhline(0, color="0.6", lw=0.6)
    top.set_ylabel("press force (N), mu = 0.2")
    top.set_title("sawtooth, single-sided, no base spring", fontsize=9)
    top.set_ylim(-0.17, 0.47)
    top.legend(fontsize=7, ncol=2, loc="upper center")
    peak = np.abs(sb.forward_n).max()
    for est, color, label in ((ex, "tab:green", "exact"), (avg, "tab:blue", "exact + averaging"), (sharp, "tab:purple", "exact, sharp")):
        bot.plot(sb.d_mm, 100 * (est.forward_n - sb.forward_n) / peak, color=color, lw=1,
                 label=f"{label}: RMS {_rms_pct(est.forward_n, sb.forward_n):.1f} %")
    bot.axhline(0, color="0.6", lw=0.6)
    bot.set_ylabel("minus sandbox (% of peak)")
    bot.set_xlabel("displacement d (mm)")
    bot.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(HERE / "estimator_parting.svg")
    plt.close(fig)


def comparison_table() -> str:
    """RMS of exact minus sandbox, % of the sandbox's peak, press / release."""
    rows = [
        "| profile | base spring | exact defaults (mu 0.21) | exact, mu 0.2 | exact, mu 0.2, averaged | exact, mu 0.2, sharp corners | peak shift, defaults (mm) |",
        "|---|---|---|---|---|---|---|",
    ]
    for name in ("flat", "bump", "triangle", "sawtooth", "notch", "ramp", "wave", "detent"):
        for base in (False, True):
            mech = Mechanism(generators.GENERATORS[name](), base_spring=base)
            sb = estimate(mech, fabrication_checks=False)
            cells = []
            for kw in ({}, {"friction": 0.2}, {"friction": 0.2, "average": True}, {"friction": 0.2, "corner_radius_mm": 0.0}):
                ex = estimate(mech, mode="exact", fabrication_checks=False, **kw)
                cells.append(f"{_rms_pct(ex.forward_n, sb.forward_n):.1f} / {_rms_pct(ex.reverse_n, sb.reverse_n):.1f}")
            ex = estimate(mech, mode="exact", fabrication_checks=False)
            if np.ptp(sb.forward_n) < 1e-9:
                shift = "—"
            else:
                shift = f"{abs(sb.d_mm[np.argmax(sb.forward_n)] - ex.d_mm[np.argmax(ex.forward_n)]):.1f}"
            rows.append(f"| {name} | {'on' if base else 'off'} | " + " | ".join(cells) + f" | {shift} |")
    return "\n".join(rows)


def double_table() -> str:
    """The same for symmetric double-sided sliders (press / release)."""
    rows = [
        "| profile (symmetric, double) | base spring | exact, mu 0.2 | exact, mu 0.2, averaged |",
        "|---|---|---|---|",
    ]
    for name in ("triangle", "sawtooth", "wave"):
        for base in (False, True):
            mech = Mechanism(generators.GENERATORS[name](), symmetric=True, base_spring=base)
            sb = estimate(mech, fabrication_checks=False)
            cells = []
            for kw in ({"friction": 0.2}, {"friction": 0.2, "average": True}):
                ex = estimate(mech, mode="exact", fabrication_checks=False, **kw)
                cells.append(f"{_rms_pct(ex.forward_n, sb.forward_n):.1f} / {_rms_pct(ex.reverse_n, sb.reverse_n):.1f}")
            rows.append(f"| {name} | {'on' if base else 'off'} | " + " | ".join(cells) + " |")
    return "\n".join(rows)


if __name__ == "__main__":
    curves_figure()
    rounding_figure()
    parting_figure()
    print(comparison_table())
    print()
    print(double_table())
