"""A CyberGlove on a pseudo-terminal that answers as the real glove does (PROTOCOLS.md §C1).

:class:`GloveEmulator` opens a pty, keeps its slave end open in raw mode (so nothing is
echoed back and a client may come and go) and runs one thread that answers commands and
streams records at the configured period, on absolute deadlines. Clients open
:attr:`GloveEmulator.port` like any serial port. It is **not** streaming at open unless
``stream_at_open`` is set (the OpenAI reader checks for an already running stream).

Commands answered (binary forms): ``G``, ``S``, 0x03 and ``^c`` (stop: 0x03 NUL), Ctrl-R
(NUL after ``restart_delay`` s, settings reset), Ctrl-I (NUL); setters
``F U D L J W N`` (1 byte) ``T`` (2 x 2 bytes) ``M P`` (3 bytes) -> letter NUL; queries
``?G ?S ?N ?M ?K ?T ?F ?U ?D ?L ?J ?W ?R ?V ?i``; CyberGlove III ``1E``+7 chars, ``1e``/``1d``
+ destination, ``1m``/``1u``/``1w``/``1s`` + byte (-> NUL), ``1S`` (16-bit stream at
30 fps x multiplier / USB divider) and ``1G``. CR, LF and NUL alone are ignored; anything else
gets `` e?`` CR LF NUL.

Faults (:data:`FAULTS`): one-shot faults apply to the next record sent (:meth:`inject`);
states hold until cleared (:meth:`set_state`); :meth:`vanish` closes the pty, optionally
bringing a new one back under the same ``link`` path, as udev does for a replugged glove.
"""

from __future__ import annotations

import errno
import itertools
import logging
import os
import random
import select
import threading
import time
import tty
from collections import deque
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from backends.cyberglove.protocol import (
    STOP,
    TICK_HZ,
    UNKNOWN_COMMAND_REPLY,
    TimeCode,
    encode_classic,
    encode_glove3,
)
from backends.cyberglove.pty_link import PtyLink
from handio.errors import ConfigError

SENSOR_ORDER_18 = (0, 1, 2, 3, 4, 5, 7, 8, 10, 11, 12, 14, 15, 16, 18, 19, 20, 21)
"""Indices into the 22-order of the sensors an 18-sensor glove sends (§A6: no DIPs)."""

_log = logging.getLogger(__name__)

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


@dataclass(frozen=True)
class FrameSource:
    """What the emulated hand does: normalised sensor values, replayed in a loop.

    Attributes:
        frames: values in [0, 1], frames x 22 (the 22-sensor wire order, §A6). A glove sends
            ``1 + round(x * 254)`` in 8-bit records and ``1 + round(x * 4093)`` in 16-bit ones,
            so a recording's own counts come back exactly in its own bit depth.
        name: where the frames came from, for messages.
    """

    frames: np.ndarray
    name: str = "ramp"

    def counts(self, index: int, bits: int) -> np.ndarray:
        """Frame ``index`` (modulo the length) as 22 raw counts of ``bits`` (8 or 12)."""
        x = self.frames[index % len(self.frames)]
        span = 254 if bits == 8 else 4093
        return (1 + np.rint(np.clip(x, 0.0, 1.0) * span)).astype(np.int64)

    @classmethod
    def ramp(cls, n_frames: int = 1000) -> FrameSource:
        """Slow distinct sinusoids per sensor; consecutive frames differ (for matching)."""
        t = np.arange(n_frames)[:, None]
        s = np.arange(22)[None, :]
        x = 0.5 + 0.45 * np.sin(2 * np.pi * (t / n_frames) * (1 + s % 5) + s)
        return cls(x, "ramp")

    @classmethod
    def from_counts(
        cls, raw: np.ndarray, sensor_names: tuple[str, ...] | list[str], raw_bits: int, name: str
    ) -> FrameSource:
        """Frames from raw counts with named columns (a recording or a synthetic demo).

        Sensors absent from ``sensor_names`` (the DIPs of an 18-sensor recording) stay at
        mid-range.

        Raises:
            ValueError: a column name that is not a 22-sensor CyberGlove name.
        """
        from handio.gloves import load_glove_layout

        order = load_glove_layout("cyberglove_22").sensors
        span = 254 if raw_bits == 8 else 4093
        frames = np.full((len(raw), 22), 0.5)
        for j, name_j in enumerate(sensor_names):
            if name_j not in order:
                raise ValueError(f"sensor_names[{j}]: {name_j!r} is not a CyberGlove sensor name")
            frames[:, order.index(name_j)] = (np.asarray(raw[:, j], dtype=float) - 1) / span
        return cls(frames, name)

    @classmethod
    def load(cls, spec: str) -> FrameSource:
        """A source by name: ``ramp``, ``synth:SCENARIO[:SEED]``, ``poses[:SEED[:DEAD,...]]``
        (the calibration sequence of ``handio calibrate`` at its default timing and 100 Hz, with
        gains and offsets drawn from SEED, and the named sensors dead) or a recording path.

        A recording is read with :func:`handio.recording.glove_files.load_glove_recording` using the
        22-sensor layout, or the 18-sensor one when the file has 18 value columns.

        Raises:
            ConfigError: a bad recording file.
            ValueError: an unknown synthetic scenario.
        """
        if spec == "ramp":
            return cls.ramp()
        if spec == "poses" or spec.startswith("poses:"):
            from handio.teleop.calibrate import emulated_poses

            parts = spec.split(":")
            seed = int(parts[1]) if len(parts) > 1 and parts[1] else 0
            dead = tuple(n for n in parts[2].split(",") if n) if len(parts) > 2 else ()
            return emulated_poses(seed=seed, dead=dead).source
        if spec.startswith("synth:"):
            from gist.synth import generate

            parts = spec.split(":")
            seed = int(parts[2]) if len(parts) > 2 else 0
            demo = generate(parts[1], seed=seed)[0]
            return cls.from_counts(demo.raw, demo.sensor_names, demo.raw_bits, spec)
        from handio.errors import ConfigError
        from handio.gloves import load_glove_layout
        from handio.recording.glove_files import load_glove_recording

        last: ConfigError | None = None
        for layout_name in ("cyberglove_22", "cyberglove_18", "cyberglove3_22"):
            layout = load_glove_layout(layout_name)
            try:
                rec = load_glove_recording(spec, layout)
            except ConfigError as exc:
                last = exc
                continue
            return cls.from_counts(rec.raw, rec.sensor_names, layout.raw_bits, spec)
        assert last is not None
        raise last


@dataclass
class _Settings:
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


class GloveEmulator:
    """A CyberGlove II (8-bit) or III (16-bit) on a pseudo-terminal.

    Args:
        sensors: 18 or 22 (the 8-bit records; a CyberGlove III always sends 22 values).
        source: the motion to replay (default :meth:`FrameSource.ramp`).
        stream_at_open: start an ``S`` stream (or ``1S`` when ``glove3``) before anyone opens.
        glove3: stream 16-bit records when ``stream_at_open``; the command set is the same
            either way (a CyberGlove III also speaks the classic protocol).
        link: a path kept as a symlink to the current pty slave (survives :meth:`vanish`
            with ``replug_after``); None uses the slave's own name. It must be absent or a
            symlink, and is removed at the end only while it is still the link made here.
        split_writes: write each record in 1-3 random pieces, to exercise partial reads.
        restart_delay: seconds before Ctrl-R answers (the manual: about 1.75 s).
        fps: CyberGlove III base frame rate (30 unless JamSync sets another).
        max_rate: fastest stream rate, Hz, used when the sample period is 0 ("fastest").
        seed: seeds garbage bytes and write splitting.
        log_size: how many sent records :attr:`sent` keeps.

    Raises:
        ConfigError: ``link`` exists and is not a symlink.
    """

    def __init__(
        self,
        *,
        sensors: int = 22,
        source: FrameSource | None = None,
        stream_at_open: bool = False,
        glove3: bool = False,
        link: str | Path | None = None,
        split_writes: bool = False,
        restart_delay: float = 1.75,
        fps: int = 30,
        max_rate: float = 150.0,
        seed: int = 0,
        log_size: int = 200_000,
    ) -> None:
        if sensors not in (18, 22):
            raise ValueError(f"sensors: {sensors!r}; a CyberGlove has 18 or 22")
        self.sensors = sensors
        self.source = source or FrameSource.ramp()
        self.link = Path(link) if link is not None else None
        # Refused here, before any pty: a path that is a file or folder is not ours to replace.
        self._link = PtyLink(self.link) if self.link is not None else None
        self.split_writes = split_writes
        self.restart_delay = restart_delay
        self.fps = fps
        self.max_rate = max_rate
        self.sent: deque[tuple[int, tuple[int, ...]]] = deque(maxlen=log_size)
        """(frame index, values) of every record sent, newest last."""
        self.sent_count = 0
        """Records written whole to the pty."""
        self.overflows = 0
        """Records not written because nobody read the pty and its buffer was full."""
        self._rng = random.Random(seed)
        self._settings = _Settings()
        self._stream: str | None = None  # "S", "1S" or None
        self._initial_stream = ("1S" if glove3 else "S") if stream_at_open else None
        self._faults: dict[int, str] = {}  # frame index -> one-shot fault (inject)
        self._states: set[str] = set()
        self._lock = threading.Lock()
        self._frame = 0
        self._t0 = time.perf_counter()
        self._due = 0.0
        self._restart_at: float | None = None
        self._replug_at: float | None = None
        self._rx = bytearray()
        self._master = -1
        self._slave = -1
        self._slave_name = ""
        self._running = False
        self._thread: threading.Thread | None = None

    # -- lifecycle ---------------------------------------------------------------------------
    def start(self) -> GloveEmulator:
        """Open the pty and start answering. Returns self."""
        self._open_pty()
        self._stream = self._initial_stream
        self._due = time.perf_counter()
        self._running = True
        self._thread = threading.Thread(target=self._run, name="glove-emulator", daemon=True)
        self._thread.start()
        return self

    def stop(self) -> None:
        """Stop the thread and close the pty. Safe to repeat."""
        self._running = False
        if self._thread is not None:
            self._thread.join(timeout=2.0)
            self._thread = None
        self._close_pty()
        if self._link is not None:
            self._link.remove()

    def __enter__(self) -> GloveEmulator:
        return self.start()

    def __exit__(self, *exc: object) -> None:
        self.stop()

    @property
    def port(self) -> str:
        """The path a client opens: ``link`` if given, else the pty slave's name."""
        return str(self.link) if self.link is not None else self._slave_name

    @property
    def streaming(self) -> str | None:
        """``"S"``, ``"1S"`` or None."""
        return self._stream

    # -- faults ------------------------------------------------------------------------------
    @property
    def next_record(self) -> int:
        """The frame index of the next record the glove writes (``sent`` logs the index)."""
        return self._frame

    def inject(self, fault: str, count: int = 1, *, at: int | None = None) -> None:
        """Apply a one-shot fault (:data:`FAULTS`) to each of the next ``count`` records that
        have none yet, or to the ``count`` records from frame index ``at`` on.

        ``at`` places a fault on a record whatever the reader's lag: records written before the
        reader caught up would otherwise take the "next" fault.

        Raises:
            ValueError: an unknown fault name (the message lists the known ones), or an ``at``
                record already written or already given a fault.
        """
        if fault not in FAULTS:
            raise ValueError(f"fault: unknown {fault!r}; known: {sorted(FAULTS)}")
        with self._lock:
            if at is None:
                free = (i for i in itertools.count(self._frame) if i not in self._faults)
                records = list(itertools.islice(free, count))
            else:
                if at < self._frame:
                    raise ValueError(f"at: record {at} is already written (next is {self._frame})")
                records = list(range(at, at + count))
                taken = [i for i in records if i in self._faults]
                if taken:
                    raise ValueError(f"at: record {taken[0]} already takes fault {self._faults[taken[0]]!r}")
            self._faults.update(dict.fromkeys(records, fault))

    def set_state(self, state: str, on: bool = True) -> None:
        """Switch a persistent fault state (:data:`STATES`) on or off.

        Raises:
            ValueError: an unknown state name.
        """
        if state not in STATES:
            raise ValueError(f"state: unknown {state!r}; known: {sorted(STATES)}")
        with self._lock:
            (self._states.add if on else self._states.discard)(state)
            if state == "silence" and on:
                self._stream = None  # a glove switched off stops streaming too

    def vanish(self, replug_after: float | None = None) -> None:
        """Close the pty as if the USB cable were pulled.

        Args:
            replug_after: seconds after which a new pty appears under ``link`` (requires
                ``link``), with the settings a power-up gives and no stream; None: gone.

        Raises:
            ValueError: ``replug_after`` without ``link``.
        """
        if replug_after is not None and self.link is None:
            raise ValueError("replug_after needs a link path: a new pty gets a new name")
        with self._lock:
            self._close_pty()
            if self._link is not None:
                self._link.remove()
            self._replug_at = None if replug_after is None else time.perf_counter() + replug_after

    # -- pty ---------------------------------------------------------------------------------
    def _open_pty(self) -> None:
        master, slave = os.openpty()
        # Raw mode before any client: the default line discipline would echo our own output
        # back to us as commands and translate CR/LF.
        tty.setraw(slave)
        os.set_blocking(master, False)
        self._master, self._slave = master, slave
        self._slave_name = os.ttyname(slave)
        if self._link is not None:
            try:
                self._link.place(self._slave_name)
            except ConfigError:
                self._close_pty()
                raise

    def _close_pty(self) -> None:
        for fd in (self._master, self._slave):
            if fd >= 0:
                os.close(fd)
        self._master = self._slave = -1
        self._stream = None
        self._rx.clear()

    # -- main loop ---------------------------------------------------------------------------
    def _run(self) -> None:
        while self._running:
            with self._lock:
                master = self._master
            now = time.perf_counter()
            if master < 0:
                self._maybe_replug(now)
                time.sleep(0.01)
                continue
            wait = 0.05
            if self._stream is not None:
                wait = max(0.0, min(wait, self._due - now))
            if self._restart_at is not None:
                wait = max(0.0, min(wait, self._restart_at - now))
            try:
                readable, _, _ = select.select([master], [], [], wait)
            except (OSError, ValueError):
                continue  # closed by vanish() between the lock and select
            with self._lock:
                if self._master < 0:
                    continue
                if readable:
                    self._receive()
                now = time.perf_counter()
                if self._restart_at is not None and now >= self._restart_at:
                    self._restart_at = None
                    self._write(b"\x00")
                if self._stream is not None and now >= self._due:
                    self._emit(self._stream)
                    self._due += self._period()
                    if now - self._due > 0.5:
                        self._due = now  # we were starved; do not burst to catch up

    def _maybe_replug(self, now: float) -> None:
        with self._lock:
            if self._replug_at is not None and now >= self._replug_at:
                self._replug_at = None
                self._settings = _Settings()
                try:
                    self._open_pty()
                except ConfigError as exc:  # the link path became a file meanwhile: stay unplugged
                    _log.warning("glove emulator: no replug: %s", exc)

    def _period(self) -> float:
        s = self._settings
        if self._stream == "1S":
            return s.usb_divider / (self.fps * s.multiplier)
        ticks = s.w1 * s.w2
        return ticks / TICK_HZ if ticks else 1.0 / self.max_rate

    def _write(self, data: bytes) -> bool:
        """Write all of ``data`` or, if the pty stays full for 50 ms, nothing more."""
        view = memoryview(data)
        deadline = time.perf_counter() + 0.05
        while view:
            try:
                n = os.write(self._master, view)
                view = view[n:]
            except BlockingIOError:
                if time.perf_counter() > deadline:
                    return False
                select.select([], [self._master], [], 0.005)
            except OSError as exc:
                if exc.errno in (errno.EIO, errno.EBADF):
                    return False
                raise
        return True

    # -- commands ----------------------------------------------------------------------------
    def _receive(self) -> None:
        try:
            data = os.read(self._master, 4096)
        except BlockingIOError:
            return
        except OSError as exc:
            if exc.errno == errno.EIO:
                return
            raise
        if "silence" in self._states or self._restart_at is not None:
            return
        self._rx += data
        while self._rx:
            used = self._command(bytes(self._rx))
            if used == 0:
                break  # an incomplete command: wait for the rest
            del self._rx[:used]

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
            self._settings = _Settings()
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
