"""The runs folder's summary index: listings equal a full read, whatever happened to the files."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

from station.storage import RunWriter, list_runs, set_run_note
from station.storage.index import INDEX_NAME, SETTLE_S
from station.storage.layout import empty_rows

LONG_AGO_NS = int((time.time() - 3600) * 1e9)


def _make(root: Path, n: int) -> list[Path]:
    paths = []
    for i in range(n):
        with RunWriter.create(root, sample=f"S{i}", batch="b", cut=i + 1) as w:
            rows = empty_rows(5 + i)
            rows["time_s"] = np.arange(5 + i) * 0.01
            w.append(rows)
        paths.append(w.path)
    return paths


def _age(paths, later_s: int = 0) -> None:
    """Make files look long settled (the index trusts only files quiet for SETTLE_S);
    ``later_s``: modified that much after the first aging (still long ago)."""
    when = LONG_AGO_NS + later_s * 10**9
    for p in paths:
        os.utime(p, ns=(when, when))


def _full(root: Path):
    return list_runs(root, use_index=False)


def _entries(root: Path) -> dict:
    if not (root / INDEX_NAME).exists():
        return {}
    return json.loads((root / INDEX_NAME).read_text(encoding="utf-8"))["entries"]


def test_the_index_is_built_and_the_listing_equals_a_full_read(tmp_path):
    paths = _make(tmp_path, 4)
    _age(paths)
    first = list_runs(tmp_path)
    assert first == _full(tmp_path)
    assert len(_entries(tmp_path)) == 4
    assert list_runs(tmp_path) == first  # now from the index


def test_a_file_changed_after_indexing_is_listed_with_its_new_values(tmp_path):
    paths = _make(tmp_path, 2)
    w = RunWriter.create(tmp_path, sample="live", batch="b")
    rows = empty_rows(7)
    rows["time_s"] = np.arange(7) * 0.01
    w.append(rows)
    w.flush()
    _age(paths + [w.path])
    before = {i.sample: i for i in list_runs(tmp_path)}
    assert before["live"].status == "incomplete" and before["live"].n_samples == 7
    assert len(_entries(tmp_path)) == 3  # cached while still being written
    w.append(rows)
    w.close("ok")
    set_run_note(paths[0], "re-cut", flagged=True)
    after = {i.sample: i for i in list_runs(tmp_path)}
    assert after["live"].status == "ok" and after["live"].n_samples == 14
    assert after["S0"].flagged and after["S0"].note == "re-cut"
    assert list_runs(tmp_path) == _full(tmp_path)


def test_damaged_and_removed_files_after_indexing(tmp_path):
    paths = _make(tmp_path, 4)
    _age(paths)
    list_runs(tmp_path)
    # Damage one in place (same size, the HDF5 signature overwritten), truncate one, remove one.
    size = paths[0].stat().st_size
    with open(paths[0], "r+b") as fh:
        fh.write(b"\0" * 8)
    assert paths[0].stat().st_size == size
    with open(paths[1], "r+b") as fh:
        fh.truncate(size // 3)
    paths[2].unlink()
    _age(paths[:2], later_s=60)  # damaged a minute after the first listing, long ago
    infos = {i.path: i for i in list_runs(tmp_path)}
    assert set(infos) == {paths[0], paths[1], paths[3]}
    assert infos[paths[0]].status == "unreadable" and infos[paths[1]].status == "unreadable"
    assert infos[paths[3]].status == "ok"
    # The removed file's entry is gone; the damaged ones are cached as unreadable, by their new stat.
    assert set(_entries(tmp_path)) == {p.relative_to(tmp_path).as_posix() for p in (paths[0], paths[1], paths[3])}
    assert list_runs(tmp_path) == _full(tmp_path)
    # A damaged file that is replaced by a good one is read again.
    good = _make(tmp_path / "other", 1)[0]
    os.replace(good, paths[0])
    _age([paths[0]], later_s=120)
    assert {i.path: i.status for i in list_runs(tmp_path)}[paths[0]] == "ok"
    assert list_runs(tmp_path) == _full(tmp_path)


def test_a_recent_file_is_read_again_until_it_has_settled(tmp_path):
    """A file modified within SETTLE_S of being read is not cached (its mtime may not move)."""
    (path,) = _make(tmp_path, 1)
    recent = time.time_ns() + 10**10  # "modified" after the read, whatever the machine's load
    os.utime(path, ns=(recent, recent))
    assert [i.sample for i in list_runs(tmp_path)] == ["S0"]
    assert _entries(tmp_path) == {}
    _age([path])
    list_runs(tmp_path)
    assert len(_entries(tmp_path)) == 1


def test_a_damaged_or_deleted_index_loses_nothing(tmp_path):
    paths = _make(tmp_path, 3)
    _age(paths)
    expected = list_runs(tmp_path)
    (tmp_path / INDEX_NAME).write_bytes(b'{"format": "station-run-index v1", "entries": {"b/')
    assert list_runs(tmp_path) == expected
    assert len(_entries(tmp_path)) == 3  # rebuilt
    (tmp_path / INDEX_NAME).write_text(json.dumps({"format": "station-run-index v1", "fields": ["x"], "entries": {}}))
    assert list_runs(tmp_path) == expected
    (tmp_path / INDEX_NAME).unlink()
    assert list_runs(tmp_path) == expected


def test_an_index_entry_for_another_file_is_not_used(tmp_path):
    """Swap two files' names: their sizes differ, so neither keeps the other's summary."""
    a, b = _make(tmp_path, 2)
    _age([a, b])
    list_runs(tmp_path)
    tmp = a.with_name("swap.tmp")
    a.rename(tmp)
    b.rename(a)
    tmp.rename(b)
    assert list_runs(tmp_path) == _full(tmp_path)
    assert {i.path: i.sample for i in list_runs(tmp_path)} == {a: "S1", b: "S0"}


def test_concurrent_listers_never_see_or_leave_a_broken_index(tmp_path):
    paths = _make(tmp_path, 6)
    _age(paths)
    expected = [(str(i.path), i.status, i.n_samples) for i in _full(tmp_path)]
    code = (
        "import sys, json\n"
        "from station.storage import list_runs\n"
        "for _ in range(15):\n"
        "    infos = list_runs(sys.argv[1])\n"
        "print(json.dumps([(str(i.path), i.status, i.n_samples) for i in infos]))\n"
    )
    procs = [subprocess.Popen([sys.executable, "-c", code, str(tmp_path)], stdout=subprocess.PIPE, text=True)
             for _ in range(3)]
    # Meanwhile this process keeps invalidating entries (new notes) and listing too.
    for k in range(10):
        set_run_note(paths[k % len(paths)], f"n{k}")
        list_runs(tmp_path)
    outs = [p.communicate(timeout=120)[0] for p in procs]
    assert all(p.returncode == 0 for p in procs)
    for out in outs:
        assert [tuple(x) for x in json.loads(out)] == expected
    json.loads((tmp_path / INDEX_NAME).read_text(encoding="utf-8"))  # whole, valid JSON
    assert not [p for p in tmp_path.iterdir() if p.name.endswith(".tmp")]
    assert list_runs(tmp_path) == _full(tmp_path)
