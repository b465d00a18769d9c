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
from station.model._path import round_corners  # noqa: E402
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
    ax.plot(prof.u_mm, prof.s_mm - d, color="0.5", lw=1, label="profile (exact)")
    ax.plot(pts[:, 0], pts[:, 1] - d, color="k", lw=1.4, label="sandbox: rounded R = 0.3")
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


def comparison_table() -> str:
    rows = ["| profile | base spring | RMS diff, mu 0.2 (% of peak) | RMS diff, exact defaults (% of peak) | peak shift (mm) |",
            "|---|---|---|---|---|"]
    for name, gen in sorted(generators.GENERATORS.items()):
        for base in (False, True):
            mech = Mechanism(gen(), base_spring=base)
            sb = estimate(mech, fabrication_checks=False)
            ex_same = estimate(mech, mode="exact", friction=0.2, fabrication_checks=False)
            ex = estimate(mech, mode="exact", fabrication_checks=False)
            peak = np.abs(sb.forward_n).max()
            rms_same = 100 * np.sqrt(np.mean((ex_same.forward_n - sb.forward_n) ** 2)) / peak
            rms = 100 * np.sqrt(np.mean((ex.forward_n - sb.forward_n) ** 2)) / peak
            shift = abs(sb.d_mm[np.argmax(sb.forward_n)] - ex.d_mm[np.argmax(ex.forward_n)])
            rows.append(f"| {name} | {'on' if base else 'off'} | {rms_same:.1f} | {rms:.1f} | {shift:.1f} |")
    return "\n".join(rows)


if __name__ == "__main__":
    curves_figure()
    rounding_figure()
    print(comparison_table())
