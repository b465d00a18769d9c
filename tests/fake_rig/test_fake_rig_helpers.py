"""The helpers themselves: the ledger check catches a sample the firmware never sent."""

from __future__ import annotations

import numpy as np

from station.acquire.protocol import SAMPLE_DTYPE

from fake_rig import check_against_ledger

LEDGER = {
    "frames": [
        {"seq": 0, "a0": 10, "a1": 20, "a2": 30, "contact": 0, "boot": 1, "fate": "delivered"},
        {"seq": 1, "a0": 11, "a1": 21, "a2": 30, "contact": 1, "boot": 1, "fate": "dropped"},
        {"seq": 2, "a0": 12, "a1": 22, "a2": 30, "contact": 0, "boot": 1, "fate": "delivered"},
    ]
}


def test_ledger_check_accepts_sent_samples_and_flags_others():
    samples = np.array([(0, 0, 10, 20, 30, 0), (2, 9, 12, 22, 30, 0)], dtype=SAMPLE_DTYPE)
    check = check_against_ledger(samples, LEDGER)
    assert check.unmatched == () and check.accepted == 2 and check.sent == 3 and check.lost_on_wire == 1
    forged = np.array([(2, 9, 12, 22, 31, 0)], dtype=SAMPLE_DTYPE)  # one count off in a2
    assert check_against_ledger(forged, LEDGER).unmatched == ((2, 12, 22, 31, 0),)


def test_ledger_check_reads_dump_rows():
    rows = [{"seq": 0, "a0": 10, "a1": 20, "a2": 30, "contact": 0, "ticks_ms": 5, "stream": 0}]
    assert check_against_ledger(rows, LEDGER).unmatched == ()


def test_ledger_check_flags_a_sample_that_was_lost_on_the_wire():
    dropped = np.array([(1, 0, 11, 21, 30, 1)], dtype=SAMPLE_DTYPE)  # sent, but never delivered
    check = check_against_ledger(dropped, LEDGER)
    assert check.unmatched == () and check.not_delivered == ((1, 11, 21, 30, 1),)


def test_ledger_check_is_boot_aware():
    """After a reset the sequence starts again: boot 2's samples are not boot 1's frames."""
    frame = {"a0": 10, "a1": 20, "a2": 30, "contact": 0, "fate": "delivered"}
    ledger = {"frames": [dict(frame, seq=0, boot=1), dict(frame, seq=1, boot=1),
                         dict(frame, seq=0, boot=2, fate="unread")]}
    boot1_then_boot2 = np.array([(0, 0, 10, 20, 30, 0), (1, 0, 10, 20, 30, 0), (0, 0, 10, 20, 30, 0)],
                                dtype=SAMPLE_DTYPE)
    check = check_against_ledger(boot1_then_boot2, ledger)
    # the third sample can only be boot 2's frame, which never reached the host
    assert check.unmatched == () and check.not_delivered == ((0, 10, 20, 30, 0),)
    twice = np.array([(1, 0, 10, 20, 30, 0), (1, 0, 10, 20, 30, 0)], dtype=SAMPLE_DTYPE)
    assert check_against_ledger(twice, ledger).unmatched == ((1, 10, 20, 30, 0),)  # sent once
