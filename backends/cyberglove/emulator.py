"""A CyberGlove on a pseudo-terminal that answers as the real glove does.

The commands and answers are those of the CyberGlove III User and Programmer Guide, Appendix C.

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

The glove's answers live in :mod:`backends.cyberglove.firmware`, the replayed motion in
:mod:`backends.cyberglove.frames`: the caller hands the emulator its :class:`FrameSource`
(:func:`handio.recording.glove_replay.load_frame_source` makes one from a file or a name).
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
from pathlib import Path

from backends.cyberglove.firmware import FAULTS, STATES, GloveFirmware, UnitSettings
from backends.cyberglove.frames import SENSOR_ORDER_18, FrameSource
from backends.cyberglove.protocol import TICK_HZ
from backends.cyberglove.pty_link import PtyLink
from handio.errors import ConfigError

_log = logging.getLogger(__name__)

__all__ = ["FAULTS", "SENSOR_ORDER_18", "STATES", "FrameSource", "GloveEmulator"]


class GloveEmulator(GloveFirmware):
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
        self._settings = UnitSettings()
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
                self._settings = UnitSettings()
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
