"""The glove's side of the CyberGlove protocol: commands, queries, records.

As the CyberGlove III User and Programmer Guide, Appendix C, gives them.

:class:`GloveFirmware` is what a CyberGlove's interface unit does with the bytes it is sent
and the records it streams, kept apart from the pseudo-terminal, thread and lifecycle of
:class:`backends.cyberglove.emulator.GloveEmulator`, which is one. It answers through
``_write``/``_send`` (the emulator's pty) and holds the unit's settings, the stream, the
frame counter, the one-shot faults and the fault states.
"""

from __future__ import annotations

import random
import time
from collections import deque
from dataclasses import dataclass

from backends.cyberglove.frames import SENSOR_ORDER_18, FrameSource
from backends.cyberglove.protocol import (
    STOP,
    TICK_HZ,
    UNKNOWN_COMMAND_REPLY,
    TimeCode,
    encode_classic,
    encode_glove3,
)

_GARBAGE_BYTES = [b for b in range(1, 256) if b not in b"SG"]

FAULTS: dict[str, str] = {
    "garbage": "8 random bytes (no NUL, 'S' or 'G') before the record",
    "garbage_burst": "200 such bytes before the record (twice within 2 s: OAI's reader quits)",
    "insert_byte": "one extra byte in the middle of the record (misalignment)",
    "drop_byte": "one byte of the record left out (misalignment)",
    "truncate": "only the first half of the record, the stream goes on",
    "truncate_end": "only the first half of the record, then the stream stops",
    "zero": "a 0 inside the data (8-bit: splits the record; 16-bit: an invalid value)",
    "over_range": "a 16-bit value above 0x0FFF",
    "error_g": "'e g' (glove unplugged) before the NUL",
    "error_s": "'e s' (sampling too fast) before the NUL",
    "noise": "'nS' or 'e1S' before a 16-bit record, as Shadow saw",
    "led_off": "status byte with the LED bit cleared",
}
"""One-shot faults, applied to the next record sent."""

STATES: dict[str, str] = {
    "silence": "glove off: no reply to anything, no stream",
    "unplugged": "every record carries 'e g' and ?G answers 1",
    "led_toggle": "the status LED bit toggles every 10 records",
}
"""Persistent fault states."""


@dataclass
class UnitSettings:
    """The interface unit's settings; Ctrl-R and a replug put them back to these."""

    filter: int = 1
    status: int = 0
    timestamp: int = 0
    led: int = 1
    switch_controls_led: int = 1
    switch: int = 0
    n_send: int = 0  # 0: all sensors
    w1: int = 1152
    w2: int = 1
    mask: bytes = b"\x7f\xff\x7f"
    params: bytes = b"\x00\x00\x00"
    multiplier: int = 4
    usb_divider: int = 1
    usb_enabled: int = 1


class GloveFirmware:
    """The interface unit's answers; a host class gives it a pty (``_write``) and a clock.

    The attributes below are set by the host's constructor (see
    :class:`~backends.cyberglove.emulator.GloveEmulator`); every method runs under its lock.
    """

    sensors: int
    source: FrameSource
    fps: int
    restart_delay: float
    split_writes: bool
    sent: deque[tuple[int, tuple[int, ...]]]
    sent_count: int
    overflows: int
    _rng: random.Random
    _settings: UnitSettings
    _stream: str | None
    _faults: dict[int, str]
    _states: set[str]
    _frame: int
    _t0: float
    _due: float
    _restart_at: float | None

    def _write(self, data: bytes) -> bool:
        """Write all of ``data`` to the client, or False where it could not."""
        raise NotImplementedError

    def _command(self, buf: bytes) -> int:
        """Handle the command at the start of ``buf``; return the bytes used (0: need more)."""
        c = buf[:1]
        s = self._settings
        if c in (b"\r", b"\n", b"\x00"):
            return 1
        if c == STOP:
            self._stream = None
            self._write(b"\x03\x00")
            return 1
        if c == b"\x12":  # Ctrl-R: firmware restart
            self._stream = None
            self._settings = UnitSettings()
            self._restart_at = time.perf_counter() + self.restart_delay
            return 1
        if c == b"\x09":  # Ctrl-I: reload pots
            self._write(b"\x00")
            return 1
        if c == b"^":
            if len(buf) < 2:
                return 0
            if buf[1:2] == b"c":
                self._stream = None
                self._write(b"\x03\x00")
            else:
                self._write(UNKNOWN_COMMAND_REPLY)
            return 2
        if c == b"G":
            self._emit("G")
            return 1
        if c == b"S":
            self._start_stream("S")
            return 1
        one_byte = {
            b"F": "filter",
            b"U": "status",
            b"D": "timestamp",
            b"L": "led",
            b"J": "switch_controls_led",
            b"W": "switch",
            b"N": "n_send",
        }
        if c in one_byte:
            if len(buf) < 2:
                return 0
            setattr(s, one_byte[c], buf[1])
            self._write(c + b"\x00")
            return 2
        if c == b"T":
            if len(buf) < 5:
                return 0
            s.w1 = int.from_bytes(buf[1:3], "little")
            s.w2 = int.from_bytes(buf[3:5], "little")
            self._write(b"T\x00")
            return 5
        if c in (b"M", b"P"):
            if len(buf) < 4:
                return 0
            if c == b"M":
                s.mask = buf[1:4]
            else:
                s.params = buf[1:4]
            self._write(c + b"\x00")
            return 4
        if c == b"?":
            if len(buf) < 2:
                return 0
            self._query(buf[1:2])
            return 2
        if c == b"1":
            return self._level_one(buf)
        self._write(UNKNOWN_COMMAND_REPLY)
        return 1

    def _query(self, letter: bytes) -> None:
        s = self._settings
        n_send = s.n_send or self.sensors
        answers = {
            b"G": bytes([1 if "unplugged" in self._states else 3]),
            b"S": bytes([self.sensors]),
            b"N": bytes([n_send]),
            b"M": s.mask,
            b"K": b"\x7f\xff\x7f" if self.sensors == 22 else b"\x3f\xbb\x7b",
            b"T": s.w1.to_bytes(2, "little") + s.w2.to_bytes(2, "little"),
            b"F": bytes([s.filter]),
            b"U": bytes([s.status]),
            b"D": bytes([s.timestamp]),
            b"L": bytes([s.led]),
            b"J": bytes([s.switch_controls_led]),
            b"W": bytes([s.switch]),
            b"R": b"\x01",
            b"V": b"2.0",
        }
        if letter == b"i":
            self._write(b"?i handio CyberGlove emulator\x00")
        elif letter in answers:
            self._write(b"?" + letter + answers[letter] + b"\x00")
        else:
            self._write(UNKNOWN_COMMAND_REPLY)

    def _level_one(self, buf: bytes) -> int:
        if len(buf) < 2:
            return 0
        s = self._settings
        sub = buf[1:2]
        if sub == b"E":
            if len(buf) < 9:
                return 0
            fields = buf[2:9].decode("ascii", "replace")
            if fields[0] in "1234" and fields[5] in "123456789":
                s.multiplier = int(fields[0])
                s.usb_enabled = int(fields[2] == "1")
                s.usb_divider = int(fields[5])
                self._write(b"\x00")
            else:
                self._write(UNKNOWN_COMMAND_REPLY)
            return 9
        if sub == b"S":
            self._start_stream("1S")
            return 2
        if sub == b"G":
            self._emit("1G")
            return 2
        if sub in (b"e", b"d", b"m", b"u", b"w", b"s", b"t"):
            if len(buf) < 3:
                return 0
            arg = buf[2]
            if sub in (b"e", b"d") and buf[2:3] == b"u":
                s.usb_enabled = int(sub == b"e")
            elif sub == b"m" and 1 <= arg <= 4:
                s.multiplier = arg
            elif sub == b"u" and 1 <= arg <= 9:
                s.usb_divider = arg
            elif sub == b"t":
                stamp = TimeCode.from_index(self._frame, self.fps, s.multiplier).encode()
                self._write(stamp[:11] + b"\r\n\x00")
                return 3
            self._write(b"\x00")
            return 3
        self._write(UNKNOWN_COMMAND_REPLY)
        return 2

    def _start_stream(self, kind: str) -> None:
        self._stream = kind
        self._due = time.perf_counter()

    # -- records -----------------------------------------------------------------------------
    def _emit(self, kind: str) -> None:
        """Build and write one record (``"S"``, ``"G"``, ``"1S"`` or ``"1G"``), under the lock."""
        s = self._settings
        index = self._frame
        self._frame += 1
        fault = self._faults.pop(index, None)
        if kind in ("1S", "1G"):
            values = self.source.counts(index, 12)
            if fault == "over_range":
                values[5] = 0x1000 + values[5] % 0x100
            if fault == "zero":
                values[5] = 0
            step = s.usb_divider if kind == "1S" else 1
            timecode = TimeCode.from_index(index * step, self.fps, s.multiplier)
            record = encode_glove3(values, timecode)
            if fault == "noise":
                record = self._rng.choice((b"nS", b"e1S")) + record
        else:
            values = self.source.counts(index, 8)
            if self.sensors == 18:
                values = values[list(SENSOR_ORDER_18)]
            if s.n_send:
                values = values[: s.n_send]
            led = s.led
            if "led_toggle" in self._states:
                led = (index // 10) % 2
            if fault == "led_off":
                led = 0
            error = None
            if "unplugged" in self._states or fault == "error_g":
                error = "g"
            elif fault == "error_s":
                error = "s"
            # A streamed record is stamped with its scheduled time, as the glove samples on
            # its own clock; thread jitter here would otherwise look like glove jitter.
            when = self._due if kind == "S" else time.perf_counter()
            ticks = round((when - self._t0) * TICK_HZ) if s.timestamp else None
            status = (0x01 | (s.switch << 1) | (led << 2)) if s.status else None
            record = encode_classic(values, echo=kind.encode(), ticks=ticks, status=status, error=error)
            if fault == "zero":
                record = record[:3] + b"\x00" + record[4:]
        record = self._apply_fault(fault, record)
        whole = fault not in ("truncate", "truncate_end")
        if whole:
            # Logged before the write: a client may have the record before _send returns.
            self.sent.append((index, tuple(int(v) for v in values)))
            self.sent_count += 1
        if not self._send(record) and whole:
            self.sent.pop()
            self.sent_count -= 1
        if fault == "truncate_end":
            self._stream = None

    def _apply_fault(self, fault: str | None, record: bytes) -> bytes:
        mid = len(record) // 2
        if fault == "garbage":
            return self._garbage(8) + record
        if fault == "garbage_burst":
            return self._garbage(200) + record
        if fault == "insert_byte":
            return record[:mid] + bytes([self._rng.choice(range(0x60, 0x7F))]) + record[mid:]
        if fault == "drop_byte":
            return record[:mid] + record[mid + 1 :]
        if fault in ("truncate", "truncate_end"):
            return record[:mid]
        return record

    def _garbage(self, n: int) -> bytes:
        # No NUL or echo byte, so a test can count every garbage byte; NULs inside garbage
        # are covered by the packetizer's byte-string tests.
        return bytes(self._rng.choice(_GARBAGE_BYTES) for _ in range(n))

    def _send(self, record: bytes) -> bool:
        if not self.split_writes or len(record) < 4:
            pieces = [record]
        else:
            cuts = sorted(self._rng.sample(range(1, len(record)), self._rng.randint(0, 2)))
            pieces = [record[a:b] for a, b in zip([0, *cuts], [*cuts, len(record)], strict=True)]
        for piece in pieces:
            if not self._write(piece):
                self.overflows += 1
                return False
        return True
