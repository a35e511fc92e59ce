"""Absolute cycle slots for the host's cycle thread: when to send next, and how late it was.

Slot ``k`` is at ``origin + k * period``. A cycle runs in its slot, however late, but a cycle
never runs twice to catch up: when the thread wakes up after one or more later slots have
already begun (a stall: another process had the CPU, the interpreter lock was held), the slots
in between are *skipped* and the newest begun slot runs. Sending the missed cycles back to
back instead would put several command images on the bus within microseconds, each answered
with stale positions, and would make the schedule's statistics look punctual when they are not.

A cycle is *late* when it starts more than half a period after its slot. ``lateness`` keeps
each started cycle's start minus its slot time (the jitter against the schedule, not the time
between starts).
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass

from handio.errors import ConfigError


@dataclass(frozen=True)
class Slot:
    """One cycle's place in the schedule.

    Attributes:
        index: slot number since the origin.
        at: the slot's time, s (on the schedule's clock).
    """

    index: int
    at: float


class Schedule:
    """Cycle slots on absolute times, with the count of late and skipped ones.

    Args:
        period: seconds between slots.
        origin: time of slot 0, s (the clock the caller uses, e.g. ``time.perf_counter()``).
        history: started cycles whose lateness is kept.

    Raises:
        ConfigError: a period that is not a positive finite number.
    """

    def __init__(self, period: float, origin: float, history: int = 100_000) -> None:
        if not (math.isfinite(period) and period > 0):
            raise ConfigError(f"Schedule period={period!r}: must be a positive number of seconds")
        self.period = float(period)
        self.origin = float(origin)
        self._index = 0
        self.started = 0
        """Cycles started."""
        self.late = 0
        """Cycles that started more than half a period after their slot."""
        self.skipped = 0
        """Slots that passed without a cycle (the thread woke up after the next slot began)."""
        self.lateness: deque[float] = deque(maxlen=history)
        """Start minus slot time of each started cycle, s, newest last."""

    def slot(self, index: int) -> Slot:
        """Slot ``index``."""
        return Slot(index, self.origin + index * self.period)

    def next_slot(self, now: float) -> Slot:
        """The slot to run next, seen at time ``now``, s: the one after the last started, or,
        when a later slot has already begun, the newest begun one (those before it count as
        skipped). Wait until its ``at`` if that is still ahead.
        """
        following = self.slot(self._index + 1)
        if now >= following.at:
            newest = math.floor((now - self.origin) / self.period)
            self.skipped += newest - self._index
            self._index = newest
        return self.slot(self._index)

    def begin(self, slot: Slot, now: float) -> float:
        """Record that ``slot``'s cycle starts at ``now``, s; returns its lateness, s.

        Raises:
            ConfigError: the slot is not the one :meth:`next_slot` gave (it already ran).
        """
        if slot.index != self._index:
            raise ConfigError(f"Schedule.begin: slot {slot.index} is not the next one ({self._index})")
        lateness = now - slot.at
        self.started += 1
        if lateness > self.period / 2:
            self.late += 1
        self.lateness.append(lateness)
        self._index = slot.index + 1
        return lateness
