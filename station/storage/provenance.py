"""What recorded a run: the rig (physical or virtual) and its firmware, in words.

A run stores the firmware's identity as ``DeviceIdentity.to_json_dict()`` (keys ``firmware``,
``firmware_version``, ``protocol_version``, ``board``, ``adc``, ``port``); older or synthesized
runs may use ``name``/``version``. Both read the same here.

The virtual rig (:class:`station.sim.rig.VirtualRig`) runs the real firmware, so the wire cannot
tell it from the board. It leaves a note beside its device link, ``<link>.virtual.json``, with
its seed, its fault plan and the ground truth of the specimen mounted now; the acquisition
copies that note into the run (``extra.virtual_rig``), so the run itself says it was simulated.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any, Mapping

#: beside the virtual rig's device link: ``/tmp/station-sim-…/rig`` → ``….rig.virtual.json``
VIRTUAL_NOTE_SUFFIX = ".virtual.json"


def virtual_note_path(port: str | os.PathLike[str]) -> Path:
    return Path(str(port) + VIRTUAL_NOTE_SUFFIX)


def write_virtual_note(port: str | os.PathLike[str], note: Mapping[str, Any]) -> Path:
    """Write the virtual rig's note beside its link (atomically: a reader never sees half)."""
    path = virtual_note_path(port)
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(json.dumps(note, default=float), encoding="utf-8")
    os.replace(tmp, path)
    return path


def read_virtual_note(port: str | os.PathLike[str] | None) -> dict[str, Any] | None:
    """The note of the virtual rig at ``port``, or None (a physical rig has none)."""
    if not port:
        return None
    try:
        doc = json.loads(virtual_note_path(port).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    return doc if isinstance(doc, dict) else None


def firmware_label(fw: Any) -> str:
    """"station-rig 1.0.0 (protocol 1) on trinket_m0, ads1115 at 0x48" from a run's firmware
    metadata; "" when there is none."""
    if not fw:
        return ""
    if not isinstance(fw, Mapping):
        return str(fw)
    name = fw.get("firmware") or fw.get("name") or "firmware"
    version = fw.get("firmware_version") or fw.get("version")
    text = f"{name} {version}" if version else str(name)
    if fw.get("protocol_version") not in (None, ""):
        text += f" (protocol {fw['protocol_version']})"
    if fw.get("board"):
        text += f" on {fw['board']}"
    adc = fw.get("adc")
    if isinstance(adc, Mapping) and adc.get("chip"):
        text += f", {adc['chip']}" + (f" at {adc['address']}" if adc.get("address") else "")
    elif isinstance(adc, str) and adc:
        text += f", {adc}"
    return text


def virtual_rig_of(meta: Mapping[str, Any]) -> dict[str, Any] | None:
    """The virtual rig's note stored in a run's metadata, or None for a physical rig."""
    extra = meta.get("extra")
    note = extra.get("virtual_rig") if isinstance(extra, Mapping) else None
    return dict(note) if isinstance(note, Mapping) else None


def rig_label(meta: Mapping[str, Any]) -> str:
    """"virtual rig (seed 0, cut 2 drawn …)", "physical rig" or "imported (…)"."""
    source = str(meta.get("source") or "")
    if source.startswith("import:"):
        return f"imported ({source[len('import:'):]})"
    note = virtual_rig_of(meta)
    if note is None:
        return "physical rig" if source.startswith("rig:") else (source or "unknown")
    return "virtual rig, " + truth_summary(note)


def truth_summary(note: Mapping[str, Any]) -> str:
    """The virtual rig's seed and the truth of the mounted specimen, in one line."""
    parts = [f"seed {note.get('seed')}"]
    if note.get("faults"):
        parts.append(f"faults {note['faults']}")
    truth = note.get("truth")
    if isinstance(truth, Mapping):
        if truth.get("cut") is not None:
            parts.append(f"cut draw {truth['cut']}")
        for key, label, fmt in (("k_n_per_mm", "true k", "{:.4f} N/mm"), ("factor", "factor", "{:.3f}"),
                                ("kerf_mm", "kerf", "{:.3f} mm"), ("friction", "friction", "{:.3f}")):
            v = truth.get(key)
            if isinstance(v, (int, float)):
                parts.append(f"{label} {fmt.format(v)}")
    else:
        parts.append("no specimen mounted")
    return ", ".join(parts)
