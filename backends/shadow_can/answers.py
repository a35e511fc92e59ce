"""Matching the hand's status images to the host's command images, by sequence.

The host pipelines its cycles: it sends each cycle's command image in its slot whether or not
the previous one has been answered, as an EtherCAT master sends a frame every cycle whatever the
slaves' latency. Each status frame carries the 4-bit ``Seq`` of the cycle it answers and the
closing frame the full 16-bit ``Echo``; an image is complete when every status frame of its
sequence came before its close. So a round trip longer than a period costs latency, not cycles:
several cycles may be in flight at once.

A cycle is *lost* when its complete image has not come within ``answer_timeout`` of its send
(or came with a frame missing); an image that comes after that counts as *late*, with its delay.
An image that came complete and in time, but after the next cycle's command had gone out, is
counted as ``after_next_sync``: the strict "answered before the next sync" measure of issue 30
counts those as lost, the pipelined host uses them.

Not thread-safe by itself: the driver calls it under its lock.
"""

from __future__ import annotations

from collections import OrderedDict, deque
from dataclasses import dataclass

COUNTS = (
    "sent",
    "complete",
    "lost",
    "lost_frames",
    "late",
    "late_answered",
    "hand_missed",
    "after_next_sync",
)
"""The matcher's counters (:attr:`AnswerMatcher.counts`)."""


@dataclass(frozen=True)
class Answer:
    """A status image that answered a cycle in flight.

    Attributes:
        echo: the cycle counter it echoes.
        sent_at: when that cycle's command went out, s (``perf_counter``).
        signals: its signals, merged over its frames (only those that came, when incomplete).
        complete: every status frame of the image came.
    """

    echo: int
    sent_at: float
    signals: dict[str, float]
    complete: bool


class AnswerMatcher:
    """Cycles in flight, status frames waiting for their close, and the counts.

    Args:
        status_ids: arbitration ids of the status frames other than the close.
        answer_timeout: seconds a cycle may wait for its complete image.
        history: round trips kept.
    """

    def __init__(self, status_ids: frozenset[int] | set[int], answer_timeout: float, history: int = 100_000) -> None:
        self.status_ids = frozenset(status_ids)
        self.answer_timeout = answer_timeout
        self.counts = dict.fromkeys(COUNTS, 0)
        self.inflight: OrderedDict[int, float] = OrderedDict()
        """Cycle counter -> send time, s, oldest first."""
        self._overdue: OrderedDict[int, float] = OrderedDict()
        self._pending: dict[tuple[int, int], dict[str, float]] = {}
        self._last_sent = -float("inf")
        self.round_trips: deque[float] = deque(maxlen=history)
        """Seconds from a command image's send to its complete status image, newest last."""
        self.late_delay = 0.0
        """The newest late answer's delay after its command, s."""
        self.late_at = -float("inf")
        """When the newest late answer came, s (``perf_counter``)."""

    def sent(self, cycle: int, at: float) -> None:
        """Cycle ``cycle``'s command image went out at ``at``, s."""
        self.inflight[cycle] = at
        self._last_sent = at
        self.counts["sent"] += 1

    def expire(self, now: float) -> int:
        """Count the cycles in flight longer than ``answer_timeout`` as lost; returns how many."""
        expired = 0
        while self.inflight:
            oldest, sent_at = next(iter(self.inflight.items()))
            if now - sent_at <= self.answer_timeout:
                break
            del self.inflight[oldest]
            expired += 1
            self._overdue[oldest] = sent_at  # an answer may still come, late
            if len(self._overdue) > 1024:
                self._overdue.popitem(last=False)
        self.counts["lost"] += expired
        return expired

    def frame(self, frame_id: int, signals: dict[str, float]) -> None:
        """A status frame (not the close) came: keep it for its image's close."""
        self._pending[(int(signals["Seq"]) & 0xF, frame_id)] = signals

    def close(self, close: dict[str, float], now: float) -> Answer | None:
        """The closing frame of an image came at ``now``, s.

        Returns:
            The answer when the image answers a cycle still in flight; None when it came too
            late (counted, with its delay when it was complete) or answers no cycle this host sent.
        """
        # A cycle older than answer_timeout is lost now, even when the cycle thread (which also
        # expires them) has not run since: its answer is late, not timely.
        self.expire(now)
        echo = int(close["Echo"])
        seq = echo & 0xF
        frames = [close]
        missing = 0
        for frame_id in self.status_ids:
            signals = self._pending.get((seq, frame_id))
            if signals is None:
                missing += 1
            else:
                frames.append(signals)
        # Frames of this image, and of older ones that will never close, go; those of the next
        # few images (already on their way when cycles overlap) stay.
        ahead = {(seq + k) & 0xF for k in range(1, 8)}
        self._pending = {key: value for key, value in self._pending.items() if key[0] in ahead}
        sent_at = self.inflight.pop(echo, None)
        if sent_at is None:
            self.counts["late"] += 1
            overdue = self._overdue.pop(echo, None)
            if overdue is not None and not missing:
                self.counts["late_answered"] += 1
                self.late_delay = now - overdue
                self.late_at = now
            return None
        # Older cycles still in flight were skipped by the hand (it answers in order): lost now,
        # rather than after their timeout.
        while self.inflight:
            oldest = next(iter(self.inflight))
            if ((echo - oldest) & 0xFFFF) >= 0x8000:
                break
            del self.inflight[oldest]
            self.counts["lost"] += 1
        if missing:
            self.counts["lost"] += 1
            self.counts["lost_frames"] += missing
        else:
            self.counts["complete"] += 1
            self.round_trips.append(now - sent_at)
            if self._last_sent > sent_at:
                self.counts["after_next_sync"] += 1
        self.counts["hand_missed"] += int(close["MissedTargets"])
        merged: dict[str, float] = {}
        for signals in frames:
            merged.update(signals)
        return Answer(echo, sent_at, merged, not missing)
