"""What the CyberGlove driver makes of records: samples, counters, and the glove's own clock.

:class:`DeviceClock` turns the glove's timestamp counter (CyberGlove II, ``timestamp=1``) or
time code (CyberGlove III) into seconds, unwrapping the 32-bit counter, and tells from the
steps between records how many never arrived (the CyberGlove III User and Programmer Guide, Appendix C).
"""

from __future__ import annotations

from dataclasses import dataclass

from backends.cyberglove.protocol import TICK_HZ, Record
from handio.types import GloveSample


@dataclass(frozen=True)
class CyberGloveSample(GloveSample):
    """A :class:`~handio.types.GloveSample` with what a CyberGlove adds.

    Attributes:
        time: host receive time, s since the epoch (``time.time()``), strictly increasing:
            records completed by one port read are spaced 1 us apart.
        device_time: the glove's own clock, s: the timestamp counter (``timestamp=1``,
            unwrapped across its 10.36 h wrap) or the CyberGlove III time code; else None.
        seq: records delivered since open, from 0.
    """

    device_time: float | None = None
    seq: int = 0


@dataclass(frozen=True)
class GloveStats:
    """Counters since open.

    Attributes:
        records: records delivered to the caller.
        dropped: malformed or truncated records thrown away.
        missed: records the glove's clock says never reached the caller, dropped ones
            included (needs ``timestamp=1`` and a known period in II mode; always counted in
            III mode).
        garbage_bytes: bytes skipped while resynchronising.
        resyncs: times the stream had to be resynchronised.
        errors: records carrying ``e g`` / ``e s``.
        reconnects: times the port was reopened after it vanished.
    """

    records: int = 0
    dropped: int = 0
    missed: int = 0
    garbage_bytes: int = 0
    resyncs: int = 0
    errors: int = 0
    reconnects: int = 0

    clocked: bool = False
    """True when ``missed`` is counted (the glove sends its clock)."""

    @property
    def lost(self) -> int:
        """Records lost: ``missed`` where the glove's clock tells, else ``dropped``."""
        return self.missed if self.clocked else self.dropped


@dataclass
class DeviceClock:
    """The glove's clock across the records of one stream.

    Args:
        fps: CyberGlove III base frame rate of the time codes.
        multiplier: CyberGlove III frame-rate multiplier.
        divider: CyberGlove III USB divider (records sent every ``divider`` frames).
    """

    fps: int
    multiplier: int = 4
    divider: int = 1
    _last_index: int | None = None
    _last_ticks: int | None = None
    _tick_base: int = 0

    def restart(self) -> None:
        """Forget the last record (a reopened port: the next step is no gap)."""
        self._last_index = None
        self._last_ticks = None

    def time_of(self, record: Record, period: int) -> tuple[float | None, int]:
        """``(device time, s, or None without a clock; records missed before this one)``.

        Args:
            record: the next record of the stream.
            period: CyberGlove II ticks between records, 0 where unknown (or polled): then
                missed records are not counted.
        """
        if record.timecode is not None:
            index = record.timecode.index(self.fps, self.multiplier)
            gap = 0
            if self._last_index is not None:
                gap = max(0, (index - self._last_index) // self.divider - 1)
            self._last_index = index
            return index / (self.fps * self.multiplier), gap
        if record.ticks is None:
            return None, 0
        gap = 0
        if self._last_ticks is not None:
            step = record.ticks - self._last_ticks
            if step < 0:
                self._tick_base += 1 << 32  # the 32-bit counter wrapped (every 10.36 h)
                step += 1 << 32
            if period:
                gap = max(0, round(step / period) - 1)
        self._last_ticks = record.ticks
        return (self._tick_base + record.ticks) / TICK_HZ, gap
