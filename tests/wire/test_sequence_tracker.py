"""SequenceTracker: unwrapping, gaps, exact missing counts and restarts (pure bookkeeping)."""

from __future__ import annotations

import numpy as np

from station.acquire.protocol import SAMPLE_DTYPE, SequenceTracker
from station.firmware import protocol as wire


def samples(seqs, ticks=None) -> np.ndarray:
    out = np.zeros(len(seqs), dtype=SAMPLE_DTYPE)
    out["seq"] = np.asarray(seqs, dtype=np.int64) % wire.SEQ_MODULUS
    t = np.asarray(ticks if ticks is not None else [3 * s for s in seqs], dtype=np.int64)
    out["ticks_ms"] = t % wire.TICKS_MODULUS
    return out


def test_gaps_and_missing_are_exact_across_blocks():
    tracker = SequenceTracker()
    tracker.update(samples([0, 1, 2, 5, 6]))
    block = tracker.update(samples([9, 10, 11]))
    assert block.gaps == 1 and block.missing == 2
    assert tracker.stats.gaps == 2 and tracker.stats.missing == 4 and tracker.stats.received == 8


def test_samples_lost_at_the_start_and_end_of_a_stream_are_counted():
    tracker = SequenceTracker()
    tracker.update(samples([2, 3, 4]))
    assert tracker.stats.missing == 2
    assert tracker.finish(frames_sent=8) == 3  # seq 5, 6, 7 never arrived
    assert tracker.stats.missing == 5


def test_sequence_and_ticks_unwrap_across_the_2_29_wrap():
    m = wire.SEQ_MODULUS
    seqs = [m - 2, m - 1, m, m + 1]
    ticks = [wire.TICKS_MODULUS - 5, wire.TICKS_MODULUS - 2, wire.TICKS_MODULUS + 1, wire.TICKS_MODULUS + 4]
    tracker = SequenceTracker(first_seq=None)
    block = tracker.update(samples(seqs, ticks))
    assert block.seq.tolist() == seqs
    assert block.ticks_ms.tolist() == ticks
    assert tracker.stats.missing == 0 and tracker.stats.resets == 0


def test_a_boot_notice_starts_a_new_stream():
    tracker = SequenceTracker()
    block = tracker.update(samples([0, 1, 2, 0, 1]), resets_at=[3])
    assert block.stream.tolist() == [0, 0, 0, 1, 1]
    assert tracker.stats.resets == 1 and tracker.stats.missing == 0


def test_a_backwards_jump_is_taken_as_an_unannounced_reset():
    tracker = SequenceTracker()
    tracker.update(samples([0, 1, 2, 3]))
    block = tracker.update(samples([1, 2]))
    assert tracker.stats.resets == 1
    assert tracker.stats.missing == 1  # seq 0 of the new stream
    assert block.stream.tolist() == [1, 1]


def test_duplicates_are_counted_not_missing():
    tracker = SequenceTracker()
    tracker.update(samples([0, 1, 1, 2]))
    assert tracker.stats.duplicates == 1 and tracker.stats.missing == 0
