"""Answers matched to cycles by sequence: overlapping images, skipped cycles, late answers."""

from __future__ import annotations

from backends.shadow_can.answers import AnswerMatcher

STATUS = {0x101, 0x102}


def _close(echo: int) -> dict[str, float]:
    return {"Echo": echo, "MissedTargets": 0}


def test_overlapping_images_each_complete_by_their_sequence():
    m = AnswerMatcher(STATUS, answer_timeout=0.05)
    m.sent(1, 0.000)
    m.sent(2, 0.004)  # sent before cycle 1's answer came
    # Cycle 2's first frame arrives before cycle 1's close.
    m.frame(0x101, {"Seq": 1, "A": 1.0})
    m.frame(0x102, {"Seq": 1, "B": 1.0})
    m.frame(0x101, {"Seq": 2, "A": 2.0})
    one = m.close(_close(1), 0.006)
    m.frame(0x102, {"Seq": 2, "B": 2.0})
    two = m.close(_close(2), 0.009)
    assert one is not None and one.complete and one.signals["A"] == 1.0
    assert two is not None and two.complete and two.signals["A"] == 2.0 and two.signals["B"] == 2.0
    assert m.counts["complete"] == 2 and m.counts["lost"] == 0
    assert m.counts["after_next_sync"] == 1  # cycle 1's answer came after cycle 2 went out


def test_a_skipped_cycle_is_lost_when_a_newer_one_is_answered():
    m = AnswerMatcher(STATUS, answer_timeout=0.05)
    for cycle in (1, 2, 3):
        m.sent(cycle, cycle * 0.004)
    for frame_id in STATUS:
        m.frame(frame_id, {"Seq": 3})
    assert m.close(_close(3), 0.015) is not None
    assert m.counts["lost"] == 2 and not m.inflight  # not after answer_timeout: at once


def test_an_answer_after_the_timeout_is_late_with_its_delay():
    m = AnswerMatcher(STATUS, answer_timeout=0.05)
    m.sent(7, 0.0)
    assert m.expire(0.06) == 1
    for frame_id in STATUS:
        m.frame(frame_id, {"Seq": 7})
    assert m.close(_close(7), 0.08) is None
    assert m.counts["late_answered"] == 1 and abs(m.late_delay - 0.08) < 1e-12


def test_the_counter_wraps():
    m = AnswerMatcher(STATUS, answer_timeout=0.05)
    m.sent(0xFFFF, 0.0)
    m.sent(0x0000, 0.004)
    for frame_id in STATUS:
        m.frame(frame_id, {"Seq": 0})
    assert m.close(_close(0), 0.006) is not None
    assert m.counts["lost"] == 1 and not m.inflight  # 0xFFFF came before 0x0000
