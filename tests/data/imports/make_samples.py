"""Write the sample exports in this folder and ``expected.json`` (their ground truth).

Each sample is a synthetic FD recording (a key switch or a spring, pressed and released)
written the way one kind of instrument software lays out its export (see ``docs/import.md``
for the formats and where their descriptions come from). Nothing is copied from a real file.
The truth is taken from the values exactly as written (after rounding), converted to N and mm
with press positive, before any station code sees them.

Run from the repository root: ``python tests/data/imports/make_samples.py``.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
GF_N, LBF_N, IN_MM = 9.80665e-3, 4.4482216152605, 25.4


@dataclass
class Stroke:
    """A sampled recording: true displacement (mm, press positive), force (N), contact."""

    t_s: np.ndarray
    d_mm: np.ndarray
    f_n: np.ndarray
    contact: np.ndarray
    phase: np.ndarray  # +1 pressing, -1 releasing, 0 resting (truth, not the station's)


def motion(rate_sps: float, travel_mm: float, speed_mm_s: float, cycles: int,
           rest_s: float = 0.4, dwell_s: float = 0.2) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Displacement of a test stand: rest, press, dwell, release, repeated; then rest."""
    dt = 1.0 / rate_sps
    parts, phases = [np.zeros(int(rest_s * rate_sps))], [np.zeros(int(rest_s * rate_sps))]
    ramp = np.arange(0.0, travel_mm, speed_mm_s * dt)
    for _ in range(cycles):
        parts += [ramp, np.full(int(dwell_s * rate_sps), travel_mm), ramp[::-1],
                  np.zeros(int(rest_s * rate_sps))]
        phases += [np.ones(ramp.size), np.zeros(int(dwell_s * rate_sps)), -np.ones(ramp.size),
                   np.zeros(int(rest_s * rate_sps))]
    d = np.concatenate(parts)
    return np.arange(d.size) * dt, d, np.concatenate(phases)


def tactile_n(d: np.ndarray, releasing: np.ndarray) -> np.ndarray:
    """A tactile key switch: pretravel gap, a bump near 1.1 mm, bottom-out from 3.6 mm."""
    touching = d > 0.15
    f = 0.30 + 0.12 * d + 0.32 * np.exp(-(((d - 1.1) / 0.3) ** 2))
    f = f + np.where(d > 3.6, 9.0 * (d - 3.6) ** 2, 0.0)
    f = np.where(releasing, f - 0.08, f)
    return np.where(touching, f, 0.0)


def spring_n(d: np.ndarray, releasing: np.ndarray, k: float) -> np.ndarray:
    """A compliant POM spring with a little friction hysteresis."""
    return np.where(releasing, 0.93, 1.0) * k * d


def record(rate_sps, travel_mm, speed_mm_s, cycles, kind, seed, k=0.5) -> Stroke:
    t, d, phase = motion(rate_sps, travel_mm, speed_mm_s, cycles)
    releasing = phase < 0
    f = tactile_n(d, releasing) if kind == "tactile" else spring_n(d, releasing, k)
    f = f + np.random.default_rng(seed).normal(0.0, 0.002, f.size)
    # The switch closes at 2.0 mm going down and opens below 1.6 mm coming up.
    contact = np.zeros(d.size, dtype=int)
    state = 0
    for i, x in enumerate(d):
        state = 1 if x >= 2.0 else (0 if x < 1.6 else state)
        contact[i] = state
    return Stroke(t, d, f, contact, phase)


def turn_index(d_mm: np.ndarray) -> int:
    """The first sample after the first bottom hold (the samples at the largest displacement
    of the first cycle): the hold stays with the press."""
    top = float(d_mm.max())
    first = int(np.flatnonzero(d_mm == top)[0])
    low = np.flatnonzero(d_mm[first:] <= d_mm.min())  # back at rest: the end of the cycle
    end = first + (int(low[0]) if low.size else d_mm.size - first)
    return first + int(np.flatnonzero(d_mm[first:end] == top)[-1]) + 1


def truth(name: str, d_mm, f_n, phase, contact=None, cycles: int = 1, **extra) -> dict:
    d_mm, f_n = np.asarray(d_mm, float), np.asarray(f_n, float)
    ipk = int(np.argmax(f_n))
    out = {"file": name, "n_samples": int(d_mm.size), "peak_force_n": float(f_n[ipk]),
           "peak_disp_mm": float(d_mm[ipk]), "travel_mm": float(d_mm.max()), "cycles": cycles,
           "first_release_index": turn_index(d_mm), "press_start_index": int(np.flatnonzero(d_mm > 0)[0]),
           "mm_per_sample": float(np.max(np.abs(np.diff(d_mm)))), **extra}
    if contact is not None:
        c = np.asarray(contact)
        on = int(np.flatnonzero((c == 1) & (np.asarray(phase) > 0))[0])
        off = int(np.flatnonzero((np.diff(c) == -1))[0] + 1)
        out["actuation"] = {"disp_mm": float(d_mm[on]), "force_n": float(f_n[on])}
        out["release_point"] = {"disp_mm": float(d_mm[off]), "force_n": float(f_n[off])}
    return out


def write(name: str, text: str, encoding: str = "utf-8", newline: str = "\n") -> None:
    (HERE / name).write_bytes(text.replace("\n", newline).encode(encoding))


def imada_raw() -> dict:
    """Imada force gauge + stand via Force Recorder: summary lines with trailing commas, a
    ``Unit`` column after each value, gf and mm, a clock time with one-second resolution, a
    slow stand (0.05 mm/s at 10 samples/s)."""
    s = record(10, 4.0, 0.05, 1, "tactile", 1)
    gf = np.round(s.f_n / GF_N, 1)
    # A slow stand read in 0.005 mm counts: the count often repeats or skips one.
    jitter = np.where(s.phase != 0, np.random.default_rng(101).uniform(-0.003, 0.003, s.d_mm.size), 0.0)
    mm = np.round((s.d_mm + jitter) / 0.005) * 0.005
    lines = [f"Maximum,{gf.max():.1f},@,No.{int(np.argmax(gf)) + 1},,,,,,",
             f"Minimum,{gf.min():.1f},@,No.{int(np.argmin(gf)) + 1},,,,,,",
             f"Average,{gf.mean():.2f},,,,,,,,", f"Data Quantity,{gf.size},,,,,,,,",
             "Number of NG,0,,,,,,,,", "No.,Force,Unit,Displacement,Unit,Judge,Position,Time,Date,"]
    for i, (f, d) in enumerate(zip(gf, mm)):
        sec = 52 + i // 10
        lines.append(f"{i + 1},{f:.1f},gf,{d:.3f},mm,OK,--,10:{30 + sec // 60:02d}:{sec % 60:02d} AM,12/01/2026,")
    write("imada_raw_gf_mm.csv", "\n".join(lines) + "\n", newline="\r\n")
    return truth("imada_raw_gf_mm.csv", mm, gf * GF_N, s.phase, format="imada-force-recorder")


def imada_highres() -> dict:
    """Imada high-resolution export: ``KEY = value,value`` summary lines, then bare
    ``force,displacement`` rows; the units and the sampling interval are in the summary."""
    s = record(500, 4.0, 2.0, 2, "tactile", 2)
    gf = np.round(s.f_n / GF_N, 1)
    mm = np.round(s.d_mm, 3)
    i = int(np.argmax(gf))
    head = [f"MAX FORCE = {gf[i]:.1f},{mm[i]:.3f}", f"MIN FORCE = {gf.min():.1f},0.000",
            f"AVERAGE FORCE = {gf.mean():.2f},", "UNIT = gf,mm", f"DATA COUNT = {gf.size},",
            "RECORDING RATE = 0.002,", "FILE DATE = 12/1/2026 9:07:03 PM,", "COMMENT = ,",
            "MARK POINT ON = ---,---", "MARK POINT OFF = ---,---", "THRESHOLD = ---,",
            "1ST PEAK FORCE = ---,---", "2ND PEAK FORCE = ---,---"]
    body = [f"{f:.1f},{d:.3f}" for f, d in zip(gf, mm)]
    write("imada_highres_gf.csv", "\n".join(head + body) + "\n", newline="\r\n")
    return truth("imada_highres_gf.csv", mm, gf * GF_N, s.phase, cycles=2, format="imada-highres",
                 rate_sps=500.0)


def imada_sjis() -> dict:
    """A Japanese-language Imada export (Shift-JIS): compression negative, N and mm."""
    s = record(50, 5.0, 2.5, 1, "spring", 3, k=0.45)
    n = np.round(-s.f_n, 3)
    mm = np.round(s.d_mm, 3)
    lines = ["機種,ZTA-20N", "日付,2026/12/01", "最大,{:.3f},N".format(n.min()), "",
             "No.,荷重,単位,変位,単位,判定,時間"]
    for i, (f, d) in enumerate(zip(n, mm)):
        lines.append(f"{i + 1},{f:.3f},N,{d:.3f},mm,OK,{i * 0.02:.2f}")
    write("imada_sjis.csv", "\n".join(lines) + "\n", encoding="cp932", newline="\r\n")
    return truth("imada_sjis.csv", mm, -n, s.phase, format="imada-force-recorder", sign_force="flipped")


def mark10() -> dict:
    """Mark-10 MESUR Lite style: ``Reading,Load [lbF],Travel [in],Time``, three cycles."""
    s = record(20, 5.0, 2.0, 3, "spring", 4, k=0.8)
    lbf = np.round(s.f_n / LBF_N, 4)
    inch = np.round(s.d_mm / IN_MM, 4)
    lines = ["Reading,Load [lbF],Travel [in],Time"]
    for i, (f, d) in enumerate(zip(lbf, inch)):
        lines.append(f"{i + 1},{f:.4f},{d:.4f},{s.t_s[i]:.2f}")
    write("mark10_lbf_in.csv", "\n".join(lines) + "\n", newline="\r\n")
    return truth("mark10_lbf_in.csv", inch * IN_MM, lbf * LBF_N, s.phase, cycles=3, format="mark-10")


def bluehill() -> dict:
    """Instron Bluehill raw-data CSV of a compression test: a quoted header block, names, a
    units row, compression as negative extension and load; UTF-8 with a BOM."""
    s = record(25, 3.0, 1.0, 2, "spring", 5, k=1.6)
    ext = np.round(-s.d_mm, 5)
    load = np.round(-s.f_n, 5)
    lines = ['"Results Table 1"', '"Sample ID","POM side spring T1.2"', '"Operator","JK"',
             '"Rate 1","60.00000","mm/min"', "",
             '"Time","Extension","Load"', '"(s)","(mm)","(N)"']
    for t, e, f in zip(s.t_s, ext, load):
        lines.append(f'"{t:.5f}","{e:.5f}","{f:.5f}"')
    write("bluehill_compression.csv", "\ufeff" + "\n".join(lines) + "\n", newline="\r\n")
    return truth("bluehill_compression.csv", -ext, -load, s.phase, cycles=2, format="bluehill",
                 sign_force="flipped", sign_disp="flipped")


def bluehill_universal() -> dict:
    """Instron Bluehill Universal raw data: a ``Name : Value`` parameters block, a results
    table, a ``Raw Data`` line, then ``"Time (s)","Displacement (mm)","Force (N)"``; numbers
    quoted with thousands separators (a stiff part: over 1,000 N)."""
    s = record(20, 3.0, 0.5, 1, "spring", 14, k=500.0)
    disp = np.round(s.d_mm, 4)
    force = np.round(s.f_n, 2)
    i = int(np.argmax(force))
    lines = ['"General : Method file name","Compression 3mm.im_tens"', '"Specimen label : 1","base spring"',
             '"Rate 1 : ","0.5 mm/s"', "", '"Results Table 1"',
             '"Specimen #","Maximum Force (N)","Displacement at Maximum Force (mm)"',
             f'"1","{force[i]:,.2f}","{disp[i]:.4f}"', "", '"Raw Data"',
             '"Time (s)","Displacement (mm)","Force (N)"']
    lines += [f'"{t:,.3f}","{d:.4f}","{f:,.2f}"' for t, d, f in zip(s.t_s, disp, force)]
    write("bluehill_universal.csv", "\n".join(lines) + "\n", newline="\r\n")
    return truth("bluehill_universal.csv", disp, force, s.phase, format="bluehill")


def vernier() -> dict:
    """Vernier Graphical Analysis CSV with two runs side by side (``Run 1: Force (N)``...);
    the Dual-Range Force Sensor reads a push as negative; run 2 is shorter."""
    s1 = record(50, 4.0, 2.0, 1, "spring", 6, k=0.7)
    s2 = record(50, 3.0, 2.0, 1, "spring", 7, k=0.7)
    f1, m1 = np.round(-s1.f_n, 3), np.round(s1.d_mm / 1000, 6)
    f2, m2 = np.round(-s2.f_n, 3), np.round(s2.d_mm / 1000, 6)
    lines = ['"Run 1: Time (s)","Run 1: Force (N)","Run 1: Position (m)",'
             '"Run 2: Time (s)","Run 2: Force (N)","Run 2: Position (m)"']
    for i in range(f1.size):
        second = (f"{s2.t_s[i]:.2f},{f2[i]:.3f},{m2[i]:.6f}" if i < f2.size else ",,")
        lines.append(f"{s1.t_s[i]:.2f},{f1[i]:.3f},{m1[i]:.6f},{second}")
    write("vernier_two_runs.csv", "\n".join(lines) + "\n")
    return truth("vernier_two_runs.csv", m1 * 1000, -f1, s1.phase, format="vernier",
                 sign_force="flipped")


def vernier_force_time() -> None:
    """A force-vs-time recording (no displacement): must be refused with a clear message."""
    s = record(50, 4.0, 2.0, 1, "spring", 8)
    lines = ['"Latest: Time (s)","Latest: Force (N)"']
    lines += [f"{t:.2f},{-f:.3f}" for t, f in zip(s.t_s, s.f_n)]
    write("vernier_force_time.csv", "\n".join(lines) + "\n")


def texture_analyser() -> dict:
    """Stable Micro Systems Exponent text export: tab separated, a title line, names, a units
    row (g, mm, sec); cp1252 (the ``Ø`` of the probe name)."""
    s = record(100, 2.5, 1.0, 1, "spring", 9, k=1.2)
    g = np.round(s.f_n / GF_N, 3)
    mm = np.round(s.d_mm, 4)
    lines = ["Test: POM base spring W20 T1.4\tProbe: P/5 Ø5 mm cylinder", "",
             "Force\tDistance\tTime", "g\tmm\tsec"]
    lines += [f"{f:.3f}\t{d:.4f}\t{t:.3f}" for f, d, t in zip(g, mm, s.t_s)]
    write("texture_analyser.txt", "\n".join(lines) + "\n", encoding="cp1252", newline="\r\n")
    return truth("texture_analyser.txt", mm, g * GF_N, s.phase, format="texture-analyser")


def sauter() -> dict:
    """A German-language gauge export (Sauter-like): semicolons, decimal commas, cp1252."""
    s = record(40, 4.0, 2.0, 2, "tactile", 10)
    n = np.round(s.f_n, 3)
    mm = np.round(s.d_mm, 3)
    lines = ["Prüfprotokoll;FH 10", "Datum;01.12.2026", "", "Zeit [s];Kraft [N];Weg [mm]"]
    lines += [f"{t:.3f};{f:.3f};{d:.3f}".replace(".", ",") for t, f, d in zip(s.t_s, n, mm)]
    write("sauter_semicolon_comma.csv", "\n".join(lines) + "\n", encoding="cp1252", newline="\r\n")
    return truth("sauter_semicolon_comma.csv", mm, n, s.phase, cycles=2, format="csv-with-preamble")


def keyswitch_contact() -> dict:
    """A key-switch tester export with an electrical contact column (0/1), two cycles, time
    in ms and units in the names (``force_gf``, ``distance_mm``)."""
    s = record(200, 4.0, 2.0, 2, "tactile", 11)
    gf = np.round(s.f_n / GF_N, 2)
    mm = np.round(s.d_mm, 3)
    lines = ["time_ms,distance_mm,force_gf,contact"]
    lines += [f"{t * 1000:.0f},{d:.3f},{f:.2f},{c}" for t, d, f, c in zip(s.t_s, mm, gf, s.contact)]
    write("keyswitch_contact.csv", "\n".join(lines) + "\n")
    return truth("keyswitch_contact.csv", mm, gf * GF_N, s.phase, contact=s.contact, cycles=2,
                 format="csv")


def keyswitch_onoff() -> dict:
    """The same kind of tester, tab separated, ``Position (mm)``/``Force (N)`` and a switch
    column written ON/OFF."""
    s = record(100, 3.8, 1.5, 1, "tactile", 12)
    n = np.round(s.f_n, 4)
    mm = np.round(s.d_mm, 3)
    lines = ["Position (mm)\tForce (N)\tSwitch"]
    lines += [f"{d:.3f}\t{f:.4f}\t{'ON' if c else 'OFF'}" for d, f, c in zip(mm, n, s.contact)]
    write("keyswitch_onoff.tsv", "\n".join(lines) + "\n")
    return truth("keyswitch_onoff.tsv", mm, n, s.phase, contact=s.contact, format="csv",
                 rate_sps=100.0)


def per_row_units() -> dict:
    """A gauge's own USB-memory file (no column row): an interval line, a date line, then
    ``force,unit,displacement,unit`` rows."""
    s = record(10, 4.0, 0.5, 1, "spring", 13, k=0.6)
    n = np.round(s.f_n, 3)
    mm = np.round(s.d_mm, 2)
    lines = ["001", "2026,12,01,10,15,22"]
    lines += [f"{f:+.3f},N,{d:.2f},mm" for f, d in zip(n, mm)]
    write("gauge_per_row_units.csv", "\n".join(lines) + "\n", newline="\r\n")
    return truth("gauge_per_row_units.csv", mm, n, s.phase, format="gauge-per-row-units")


def main() -> None:
    samples = [imada_raw(), imada_highres(), imada_sjis(), mark10(), bluehill(), bluehill_universal(), vernier(),
               texture_analyser(), sauter(), keyswitch_contact(), keyswitch_onoff(),
               per_row_units()]
    vernier_force_time()
    (HERE / "expected.json").write_text(json.dumps({s["file"]: s for s in samples}, indent=1) + "\n")


if __name__ == "__main__":
    main()
