"""CyberGlove wire format: record encoders and the packetizers that cut records from bytes.

Pure code, no I/O: the driver feeds whatever the port returned, the tests feed byte strings.
Facts from the CyberGlove III User and Programmer Guide, Appendix C, and OpenAI's ``cyberglove``
0.2.9 reader; **[inf]** marks a choice the sources leave open.

Classic 8-bit record (``G`` reply or ``S`` stream, CyberGlove guide App. C)::

    echo 'G'/'S' | N sensor bytes (1..255) | [5 timestamp bytes] | [status] | ['e' code] | NUL

A whole record holds no NUL before its end, so :class:`ClassicPacketizer` frames on NUL.

CyberGlove III 16-bit record (``1S`` stream / ``1G``, CyberGlove guide App. C), 61 bytes::

    "HH:MM:SS:FF:nS" (14 ASCII) | 22 x big-endian uint16 (1..4094) | CR LF NUL

:class:`Glove3Packetizer` finds the time code with a regular expression. A time code cannot
occur inside the data: every second data byte is a high byte <= 0x0F, while the time code is
14 consecutive printable bytes.
"""

from __future__ import annotations

import re
import struct
from dataclasses import dataclass

import numpy as np

TICK_HZ = 115200
"""Timestamp and sample-period tick rate, Hz (1 tick = 8.68 us, CyberGlove guide App. C)."""

STOP = b"\x03"
"""Ctrl-C: stop any stream (CyberGlove guide App. C); the glove answers 0x03 NUL."""

UNKNOWN_COMMAND_REPLY = b" e?\r\n\x00"
"""What the glove answers to a command it does not know (CyberGlove guide App. C)."""

ERROR_TEXT = {
    "g": "glove not plugged into the interface unit ('e g')",
    "s": "sampling period too short for the interface unit ('e s')",
}
"""Meaning of the two error codes a record may carry before its NUL (CyberGlove guide App. C)."""

GLOVE3_RECORD_LEN = 61
GLOVE3_SENSORS = 22
GLOVE3_MAX = 0x0FFF
_GLOVE3_VALUES = struct.Struct(">22H")
_GLOVE3_TAIL = b"\r\n\x00"
TIMECODE_RE = re.compile(rb"(\d\d):(\d\d):(\d\d):(\d\d):(\d)S")
"""A CyberGlove III time code ``HH:MM:SS:FF:nS`` (FF frame in second, n sub-sample)."""

_TIMESTAMP_FLAG = 0x80
"""[inf] Bit 7 of the timestamp flag byte is always set, so the flag byte is never NUL even
when no counter byte is zero. Bits 0-3 say "counter byte k is really zero" (CyberGlove guide App. C)."""


@dataclass(frozen=True)
class TimeCode:
    """A CyberGlove III time code.

    Attributes:
        hours, minutes, seconds: wall time of the glove's clock.
        frame: frame within the second (0 .. fps-1).
        sub: sub-sample within the frame (0 .. multiplier-1).
    """

    hours: int
    minutes: int
    seconds: int
    frame: int
    sub: int

    def index(self, fps: int, multiplier: int) -> int:
        """Sub-frame count since 00:00:00:00:0 (one unit = 1 / (fps x multiplier) s)."""
        whole = (self.hours * 60 + self.minutes) * 60 + self.seconds
        return (whole * fps + self.frame) * multiplier + self.sub

    @classmethod
    def from_index(cls, index: int, fps: int, multiplier: int) -> TimeCode:
        """The time code of sub-frame ``index`` (wraps after 100 hours)."""
        sub = index % multiplier
        frames = index // multiplier
        whole = frames // fps
        return cls((whole // 3600) % 100, (whole // 60) % 60, whole % 60, frames % fps, sub)

    def encode(self) -> bytes:
        """The 14 ASCII bytes ``HH:MM:SS:FF:nS``."""
        text = f"{self.hours:02d}:{self.minutes:02d}:{self.seconds:02d}:{self.frame:02d}:{self.sub:d}S"
        return text.encode("ascii")


@dataclass(frozen=True)
class Record:
    """One decoded glove record, before it becomes a :class:`~handio.types.GloveSample`.

    Attributes:
        values: sensor counts in wire order (8-bit 1..255 or 12-bit 1..4094).
        echo: the record's first byte (``b"S"`` or ``b"G"``); ``b""`` for a 16-bit record.
        ticks: the 32-bit timestamp counter (1 / 115200 s) when the glove sends one.
        status: the status byte when the glove sends one (bit 0 glove in, bit 1 wrist switch,
            bit 2 LED, bit 7 always set).
        error: ``"g"`` or ``"s"`` when the record carries an error code (see
            :data:`ERROR_TEXT`), else None.
        timecode: the CyberGlove III time code, else None.
    """

    values: np.ndarray
    echo: bytes = b""
    ticks: int | None = None
    status: int | None = None
    error: str | None = None
    timecode: TimeCode | None = None


@dataclass
class PacketizerStats:
    """What a packetizer threw away, counted since it was made.

    Attributes:
        records: records delivered (error records included).
        dropped: record-shaped frames rejected: truncated, overlong, a 0 or an out-of-range
            value inside, or a bad separator.
        garbage_bytes: bytes skipped while resynchronising that did not look like a record
            (for the 16-bit stream: every skipped byte, a dropped record's included).
        resyncs: times the packetizer had to skip bytes to find the next record.
    """

    records: int = 0
    dropped: int = 0
    garbage_bytes: int = 0
    resyncs: int = 0


# -- encoders ---------------------------------------------------------------------------------
def encode_timestamp(ticks: int) -> bytes:
    """The 5 timestamp bytes of a classic record (flag byte, counter LSB first, no NUL).

    Args:
        ticks: counter value, 1 / 115200 s per tick; taken modulo 2**32.
    """
    counter = bytearray((ticks % (1 << 32)).to_bytes(4, "little"))
    flags = _TIMESTAMP_FLAG
    for k in range(4):
        if counter[k] == 0:
            flags |= 1 << k
            counter[k] = 1  # any non-zero byte; the flag says it stands for 0
    return bytes([flags]) + bytes(counter)


def decode_timestamp(raw: bytes) -> int:
    """Inverse of :func:`encode_timestamp`: the counter value in ticks."""
    flags = raw[0]
    counter = bytearray(raw[1:5])
    for k in range(4):
        if flags & (1 << k):
            counter[k] = 0
    return int.from_bytes(counter, "little")


def encode_classic(
    values: np.ndarray | list[int],
    *,
    echo: bytes = b"S",
    ticks: int | None = None,
    status: int | None = None,
    error: str | None = None,
) -> bytes:
    """One classic 8-bit record, NUL included.

    Args:
        values: sensor counts, 1..255 each.
        echo: ``b"S"`` (stream) or ``b"G"`` (poll reply).
        ticks: append a timestamp with this counter value.
        status: append this status byte (bit 7 is forced on, as the glove does).
        error: append the error code ``"g"`` or ``"s"``.

    Raises:
        ValueError: a value outside 1..255 (0 would end the record early).
    """
    vals = np.asarray(values, dtype=np.int64)
    bad = np.flatnonzero((vals < 1) | (vals > 255))
    if bad.size:
        i = int(bad[0])
        raise ValueError(f"values[{i}]: {int(vals[i])} outside 1..255 for an 8-bit record")
    out = bytearray(echo) + bytes(vals.astype(np.uint8))
    if ticks is not None:
        out += encode_timestamp(ticks)
    if status is not None:
        out.append(0x80 | (status & 0x7F))
    if error is not None:
        out += b"e" + error.encode("ascii")
    out.append(0)
    return bytes(out)


def encode_glove3(values: np.ndarray | list[int], timecode: TimeCode) -> bytes:
    """One CyberGlove III 61-byte record.

    Args:
        values: 22 sensor counts; the glove sends 1..4094, but any 0..65535 is encoded so that
            tests can build faulty records.
        timecode: the record's time code.

    Raises:
        ValueError: not 22 values.
    """
    vals = [int(v) for v in values]
    if len(vals) != GLOVE3_SENSORS:
        raise ValueError(f"values: a 16-bit record holds 22 values, got {len(vals)}")
    return timecode.encode() + _GLOVE3_VALUES.pack(*vals) + _GLOVE3_TAIL


def period_command(w1: int, w2: int) -> bytes:
    """The binary ``T`` command: sample period = w1 x w2 / 115200 s (CyberGlove guide App. C).

    [inf] The two words are sent LSB first, as the ``M`` mask bytes are.
    """
    return b"T" + w1.to_bytes(2, "little") + w2.to_bytes(2, "little")


def period_words(rate_hz: float) -> tuple[int, int]:
    """The (w1, w2) pair for a sample rate, as VISTA's table gives them (100 Hz -> 1152, 1).

    Raises:
        ValueError: a rate below 1 Hz or above 1000 Hz.
    """
    if not 1.0 <= rate_hz <= 1000.0:
        raise ValueError(f"rate: {rate_hz!r} Hz outside 1..1000 Hz")
    ticks = round(TICK_HZ / rate_hz)
    w2 = 1
    while ticks // w2 > 0xFFFF:
        w2 += 1
    return round(ticks / w2), w2


# -- packetizers ------------------------------------------------------------------------------
class _Packetizer:
    """What both packetizers share: the bytes held, the counters, and ``feed`` around ``_cut``."""

    def __init__(self) -> None:
        self.stats = PacketizerStats()
        self._buffer = bytearray()

    @property
    def pending(self) -> int:
        """Bytes held that do not yet make a whole record."""
        return len(self._buffer)

    def feed(self, data: bytes) -> list[Record]:
        """Add bytes; return the records they completed, in order."""
        self._buffer += data
        out = self._cut()
        self.stats.records += len(out)
        return out

    def _cut(self) -> list[Record]:
        """Take the whole records off the front of the buffer (each format its own way)."""
        raise NotImplementedError


class ClassicPacketizer(_Packetizer):
    """Cuts classic 8-bit records from a byte stream by their NUL terminator.

    Each NUL-terminated frame is classified:

    * exactly the record length and starting with an echo byte: a record;
    * that plus ``e g``/``e s`` before the NUL: an error record (``Record.error`` set);
    * longer, with a record at its tail: the record is kept, the prefix skipped (a resync);
      the prefix counts as a dropped record when it starts with an echo byte (a truncated
      record ran into this one), else as garbage bytes;
    * anything else: a dropped record if it starts with an echo byte, else garbage.

    A record whose status byte lacks bit 7 is misaligned and dropped. Limitation: an inserted
    byte inside a record whose first sensor byte equals the echo byte is taken as a record
    (about 1 in 255 such faults); the status bit check catches most of those when enabled.

    Args:
        n_sensors: sensor bytes per record (18 or 22, fewer with ``N`` or a mask).
        timestamp: records carry 5 timestamp bytes (``D 1``).
        status: records carry a status byte (``U 1``).
        echoes: first bytes that start a record.
    """

    def __init__(
        self,
        n_sensors: int,
        *,
        timestamp: bool = False,
        status: bool = False,
        echoes: bytes = b"SG",
    ) -> None:
        self.n_sensors = n_sensors
        self.timestamp = timestamp
        self.status = status
        self.echoes = echoes
        self.length = 1 + n_sensors + (5 if timestamp else 0) + (1 if status else 0)
        super().__init__()

    def _cut(self) -> list[Record]:
        out: list[Record] = []
        while True:
            end = self._buffer.find(0)
            if end < 0:
                break
            frame = bytes(self._buffer[:end])
            del self._buffer[: end + 1]
            record = self._frame(frame)
            if record is not None:
                out.append(record)
        # A stream with no NUL at all is garbage; bound the memory it can take.
        limit = 4 * (self.length + 2)
        if len(self._buffer) > limit:
            self._reject(bytes(self._buffer[:-limit]))
            del self._buffer[:-limit]
        return out

    def flush(self) -> int:
        """Discard held bytes (a record truncated at stream end); return how many."""
        n = len(self._buffer)
        if n:
            self._reject(bytes(self._buffer))
            self._buffer.clear()
        return n

    def _reject(self, frame: bytes) -> None:
        if frame[:1] and frame[0] in self.echoes:
            self.stats.dropped += 1
        else:
            self.stats.garbage_bytes += max(len(frame), 1)  # an empty frame is a stray NUL
        self.stats.resyncs += 1

    def _frame(self, frame: bytes) -> Record | None:
        n = self.length
        if len(frame) == n + 2 and frame[0] in self.echoes and frame[-2:-1] == b"e":
            code = chr(frame[-1])
            if code in ERROR_TEXT:
                return self._decode(frame[:n], error=code)
        if len(frame) == n and frame[0] in self.echoes:
            record = self._decode(frame)
            if record is None:
                self._reject(frame)
            return record
        if len(frame) > n and frame[-n] in self.echoes:
            record = self._decode(frame[-n:])
            if record is not None:
                self._reject(frame[:-n])
                return record
        self._reject(frame)
        return None

    def _decode(self, frame: bytes, error: str | None = None) -> Record | None:
        i = 1 + self.n_sensors
        values = np.frombuffer(frame[1:i], dtype=np.uint8).astype(np.int64)
        ticks = None
        if self.timestamp:
            ticks = decode_timestamp(frame[i : i + 5])
            i += 5
        status = None
        if self.status:
            status = frame[i]
            if not status & 0x80:
                return None
        return Record(values, echo=frame[:1], ticks=ticks, status=status, error=error)


class Glove3Packetizer(_Packetizer):
    """Cuts CyberGlove III 61-byte records from a byte stream by their time code.

    A candidate starts at a time code; it is a record when its 61 bytes end in CR LF NUL, no
    other time code starts inside it (else it was truncated), and every value is 1..0x0FFF.
    A rejected candidate counts as dropped and the search resumes one byte after its start.
    Bytes before a time code (leftovers at open, ``nS``/``e1S`` noise between records) are
    skipped and counted as garbage.
    """

    def _cut(self) -> list[Record]:
        out: list[Record] = []
        while True:
            match = TIMECODE_RE.search(self._buffer)
            if match is None:
                # Keep a possible partial time code at the end; skip the rest.
                self._skip(max(0, len(self._buffer) - 13))
                break
            if match.start():
                self._skip(match.start())
                # Groups of a match on a bytearray read the buffer lazily: match again.
                match = TIMECODE_RE.match(self._buffer)
                assert match is not None
            if len(self._buffer) < GLOVE3_RECORD_LEN:
                break
            record = self._candidate(match)
            if record is None:
                self.stats.dropped += 1
                self._skip(1)
                continue
            del self._buffer[:GLOVE3_RECORD_LEN]
            out.append(record)
        return out

    def flush(self) -> int:
        """Discard held bytes (a record truncated at stream end); return how many."""
        n = len(self._buffer)
        if n:
            if TIMECODE_RE.match(self._buffer):
                self.stats.dropped += 1
            self._skip(n)
        return n

    def _skip(self, n: int) -> None:
        if n > 0:
            del self._buffer[:n]
            self.stats.garbage_bytes += n
            self.stats.resyncs += 1

    def _candidate(self, match: re.Match[bytes]) -> Record | None:
        buf = self._buffer
        if buf[GLOVE3_RECORD_LEN - 3 : GLOVE3_RECORD_LEN] != _GLOVE3_TAIL:
            return None
        if TIMECODE_RE.search(buf, 1, GLOVE3_RECORD_LEN):
            return None
        values = np.array(_GLOVE3_VALUES.unpack_from(buf, 14), dtype=np.int64)
        if np.any(values == 0) or np.any(values > GLOVE3_MAX):
            return None
        h, m, s, f, n = (int(g) for g in match.groups())
        return Record(values, timecode=TimeCode(h, m, s, f, n))
