"""The CyberGlove driver: a :class:`~handio.interface.GloveInterface` over pyserial.

See the package docstring (:mod:`backends.cyberglove`) for the URL options and the fault
table; the samples, counters and the glove's clock are in :mod:`backends.cyberglove.records`.
The driver is synchronous, as python-can's buses are: :meth:`CyberGlove.read` reads the port
until the packetizer completes a record or the timeout passes; records the caller has not
read yet wait in the kernel's serial buffer, so a caller that keeps up on average loses
nothing.
"""

from __future__ import annotations

import time
from collections import deque
from dataclasses import replace
from typing import Any

from backends.cyberglove.options import III_RATES, CyberGloveOptions
from backends.cyberglove.protocol import (
    ERROR_TEXT,
    STOP,
    TICK_HZ,
    UNKNOWN_COMMAND_REPLY,
    ClassicPacketizer,
    Glove3Packetizer,
    Record,
    period_command,
    period_words,
)
from backends.cyberglove.records import CyberGloveSample, DeviceClock, GloveStats
from handio.errors import (
    ConfigError,
    DeviceTimeout,
    HandInitializationError,
    HandOperationError,
    ProtocolError,
)
from handio.interface import GloveInterface
from handio.registry import BackendURL, check_options
from handio.types import GloveSample

_READ_SLICE = 0.02
"""Seconds one port read may block; reads loop on it until their own deadline."""

_QUIET = 0.1
"""Seconds without a byte that mean a stopped stream has drained."""


class CyberGlove(GloveInterface):
    """A CyberGlove II (classic 8-bit protocol) or III (16-bit ``1S`` stream) on a serial port.

    Args:
        port: a device path or any pyserial URL (``socket://host:port``, ``loop://``).
        mode: ``"ii"`` classic records (CyberGlove I/II, and III in its main level) or
            ``"iii"`` the CyberGlove III 16-bit stream with time codes.
        sensors: 18 or 22; None takes what the glove reports (``?S``). III mode: always 22.
        poll: II mode: send ``G`` per read instead of streaming with ``S``.
        timestamp: II mode: ask for the 5-byte timestamp (``D 1``); gives ``device_time``
            and counts missed records.
        status: II mode: ask for the status byte (``U 1``).
        rate: records per second. II: sets the sample period (``T``); None keeps the
            glove's. III: one of 30 x multiplier / divider (120, 90, 60, 40, 30, ...);
            None = 120 Hz as OpenAI's reader sets it.
        fps: III base frame rate of the time codes (30 without JamSync).
        baudrate: 115200 for every CyberGlove.
        layout: glove layout name or path for ``sensor_names``; None picks
            ``cyberglove_18``, ``cyberglove_22`` or ``cyberglove3_22``.
        reconnect: attempts to reopen a vanished port before giving up.
        reconnect_interval: seconds between those attempts.
        init_timeout: seconds to wait for each answer while setting up.
        configure: False sends nothing at open (the glove is already set up and
            streaming as the other options say).

    Raises:
        ConfigError: a bad option value (the message names the option).
        HandInitializationError: the port does not open, the glove does not answer, is
            unplugged (``?G`` != 3) or has another sensor count than ``sensors``.
    """

    def __init__(
        self,
        port: str,
        *,
        mode: str = "ii",
        sensors: int | None = None,
        poll: bool = False,
        timestamp: bool = False,
        status: bool = False,
        rate: float | None = None,
        fps: int = 30,
        baudrate: int = 115200,
        layout: str | None = None,
        reconnect: int = 3,
        reconnect_interval: float = 0.5,
        init_timeout: float = 1.0,
        configure: bool = True,
    ) -> None:
        import serial  # optional dependency, checked at construction (STYLE §3 item 5)

        self._serial_module = serial
        check_options(
            CyberGloveOptions,
            {
                "rate": rate,
                "fps": fps,
                "baud": baudrate,
                "reconnect": reconnect,
                "reconnect_interval": reconnect_interval,
                "init_timeout": init_timeout,
            },
            "cyberglove",
        )
        if mode not in ("ii", "iii"):
            raise ConfigError(f"cyberglove: mode={mode!r}; expected 'ii' or 'iii'")
        if sensors not in (None, 18, 22):
            raise ConfigError(f"cyberglove: sensors={sensors!r}; a CyberGlove has 18 or 22")
        if mode == "iii" and sensors == 18:
            sensors = 22  # an 18-sensor CyberGlove III still sends 22 values (CyberGlove guide App. C)
        if reconnect < 0 or reconnect_interval < 0 or init_timeout <= 0:
            raise ConfigError(
                f"cyberglove: reconnect={reconnect!r}, reconnect_interval={reconnect_interval!r}"
                f" and init_timeout={init_timeout!r} must be >= 0 (init_timeout > 0)"
            )
        self.port_name = port
        self.mode = mode
        self.poll = poll and mode == "ii"
        self.timestamp = timestamp and mode == "ii"
        self.status = status and mode == "ii"
        self.baudrate = baudrate
        self.fps = fps
        self.reconnect = reconnect
        self.reconnect_interval = reconnect_interval
        self.init_timeout = init_timeout
        self.configure = configure
        self._requested_sensors = sensors
        self._layout_name = layout
        self._multiplier, self._divider = 4, 1
        self._w: tuple[int, int] | None = None
        if rate is not None:
            if mode == "iii":
                key = round(float(rate), 3)
                if key not in III_RATES:
                    rates = sorted(III_RATES, reverse=True)
                    raise ConfigError(
                        f"cyberglove: rate={rate!r} is not 30 x multiplier / divider; CyberGlove III rates: {rates}"
                    )
                self._multiplier, self._divider = III_RATES[key]
            else:
                try:
                    self._w = period_words(float(rate))
                except ValueError as exc:
                    raise ConfigError(f"cyberglove: {exc}") from None
        self._stats = GloveStats()
        self._pending: deque[CyberGloveSample] = deque()
        self._last_time = 0.0
        self._clock = DeviceClock(fps, self._multiplier, self._divider)
        self._seq = 0
        # A pyserial port (serial.SerialBase) while open, else None; pyserial has no type hints.
        self._serial: Any = None
        self.n_sensors = sensors or 22
        self._open_and_start()
        self.sensor_names = self._load_sensor_names()
        self._mark_open()

    @classmethod
    def from_url(cls, url: BackendURL, **overrides: object) -> CyberGlove:
        """Open from ``cyberglove:///dev/ttyUSB0?sensors=22&mode=ii&rate=100``.

        The target may itself be a pyserial URL (``cyberglove://socket://host:7000``) or go
        in ``port=``. Options: ``mode sensors poll timestamp status rate fps baud layout
        reconnect reconnect_interval init_timeout configure``, as the constructor's
        arguments (``baud`` = ``baudrate``); keyword ``overrides`` win.

        Raises:
            ConfigError: no port, an unknown option ("did you mean"), or a value of the wrong
                type or out of its bounds (:class:`CyberGloveOptions`).
            HandInitializationError: as the constructor.
        """
        parsed = url.options(CyberGloveOptions)
        port = parsed.port or url.target
        if not port:
            raise ConfigError(f"{url.text}: no serial port; e.g. 'cyberglove:///dev/ttyUSB0'")
        kwargs: dict[str, object] = {
            "mode": parsed.mode.lower(),
            "sensors": parsed.sensors or None,
            "poll": parsed.poll,
            "timestamp": parsed.timestamp,
            "status": parsed.status,
            "rate": parsed.rate,
            "fps": parsed.fps,
            "baudrate": parsed.baud,
            "layout": parsed.layout,
            "reconnect": parsed.reconnect,
            "reconnect_interval": parsed.reconnect_interval,
            "init_timeout": parsed.init_timeout,
            "configure": parsed.configure,
        }
        kwargs.update(overrides)
        return cls(port, **kwargs)  # type: ignore[arg-type]

    # -- public extras -----------------------------------------------------------------------
    @property
    def stats(self) -> GloveStats:
        """Counters since open (a snapshot)."""
        return self._current_stats()

    @property
    def raw_bits(self) -> int:
        """Bits per raw value: 8 (classic records) or 12 (CyberGlove III)."""
        return 12 if self.mode == "iii" else 8

    @property
    def rate(self) -> float | None:
        """The configured record rate, Hz (None when unknown or "fastest")."""
        if self.mode == "iii":
            return self.fps * self._multiplier / self._divider
        if self._w is None or self._w[0] * self._w[1] == 0:
            return None
        return TICK_HZ / (self._w[0] * self._w[1])

    # -- GloveInterface hooks ----------------------------------------------------------------
    def _read_sample(self, timeout: float | None) -> GloveSample:
        deadline = None if timeout is None else time.monotonic() + timeout
        if self.poll:
            self._send(b"G")
        while not self._pending:
            chunk = self._read_chunk()
            if chunk:
                self._accept(self._packetizer.feed(chunk))
            elif deadline is not None and time.monotonic() >= deadline:
                # Nothing more came for a whole timeout: what is held is a truncated record.
                self._packetizer.flush()
                raise DeviceTimeout(
                    f"cyberglove {self.port_name!r}: no record within {timeout} s "
                    f"({'after G' if self.poll else 'streaming'}, mode {self.mode})"
                )
        return self._pending.popleft()

    def _close(self) -> None:
        if self._serial is None:
            return
        try:
            if not self.poll:
                self._serial.write(STOP)
                self._serial.flush()
        except (self._serial_module.SerialException, OSError):
            pass  # the port is gone; closing it is all that is left to do
        finally:
            self._serial.close()
            self._serial = None

    # -- opening and set-up ------------------------------------------------------------------
    def _load_sensor_names(self) -> tuple[str, ...]:
        from handio.gloves import load_glove_layout

        name = self._layout_name or ("cyberglove3_22" if self.mode == "iii" else f"cyberglove_{self.n_sensors}")
        layout = load_glove_layout(name)
        if len(layout.sensors) != self.n_sensors:
            raise ConfigError(
                f"cyberglove: layout {name!r} has {len(layout.sensors)} sensors, the glove sends {self.n_sensors}"
            )
        return tuple(layout.sensors)

    def _open_and_start(self) -> None:
        serial = self._serial_module
        try:
            self._serial = serial.serial_for_url(
                self.port_name, baudrate=self.baudrate, timeout=_READ_SLICE, write_timeout=1.0
            )
        except (serial.SerialException, OSError, ValueError) as exc:
            raise HandInitializationError(
                f"cyberglove: cannot open port {self.port_name!r} ({exc}); is the glove plugged "
                "in and is the path (or pyserial URL) right?"
            ) from exc
        try:
            if self.configure:
                self._stop_and_drain()
                if self.mode == "ii":
                    self._configure_ii()
                else:
                    self._configure_iii()
            self._packetizer = self._make_packetizer()
            if self.configure and not self.poll:
                self._send(b"1S" if self.mode == "iii" else b"S")
                if self.mode == "iii":
                    self._await_first_record()
        except (serial.SerialException, OSError) as exc:
            self._serial.close()
            raise HandInitializationError(f"cyberglove {self.port_name!r}: port failed during set-up ({exc})") from exc
        except HandInitializationError:
            self._serial.close()
            raise

    def _await_first_record(self) -> None:
        """III mode has no query that proves a glove is there; its first record does."""
        deadline = time.monotonic() + self.init_timeout
        while not self._pending:
            if time.monotonic() > deadline:
                raise HandInitializationError(
                    f"cyberglove {self.port_name!r}: no 16-bit record within "
                    f"{self.init_timeout} s after '1S'; is it a CyberGlove III, switched on?"
                )
            chunk = self._serial.read(max(1, self._serial.in_waiting))
            self._accept(self._packetizer.feed(chunk))

    def _make_packetizer(self) -> ClassicPacketizer | Glove3Packetizer:
        if self.mode == "iii":
            return Glove3Packetizer()
        return ClassicPacketizer(self.n_sensors, timestamp=self.timestamp, status=self.status)

    def _stop_and_drain(self) -> None:
        """Stop a stream left running (by us or anyone) and throw away what it sent."""
        self._send(STOP)
        start = time.monotonic()
        last_byte = start
        while time.monotonic() - last_byte < _QUIET:
            if self._serial.read(max(1, self._serial.in_waiting)):
                last_byte = time.monotonic()
            if time.monotonic() - start > 2.0:
                raise HandInitializationError(
                    f"cyberglove {self.port_name!r}: bytes keep coming after the stop command "
                    "(0x03); is this a CyberGlove at 115200 baud?"
                )

    def _configure_ii(self) -> None:
        plugged = self._query(b"?G")
        if plugged[:1] != b"\x03":
            raise HandInitializationError(
                f"cyberglove {self.port_name!r}: ?G = {plugged[:1].hex() or 'nothing'}, "
                "expected 03: "
                "the glove is not plugged into its interface unit (or not initialised)"
            )
        glove_sensors = self._query(b"?S")[0]
        if self._requested_sensors and glove_sensors != self._requested_sensors:
            raise HandInitializationError(
                f"cyberglove {self.port_name!r}: sensors={self._requested_sensors} requested, "
                f"the glove reports ?S = {glove_sensors}; fix the URL's sensors= option"
            )
        if glove_sensors not in (18, 22):
            raise HandInitializationError(f"cyberglove {self.port_name!r}: ?S = {glove_sensors}, expected 18 or 22")
        self.n_sensors = glove_sensors
        self._set(b"U" + bytes([int(self.status)]))
        self._set(b"D" + bytes([int(self.timestamp)]))
        if self._w is not None:
            self._set(period_command(*self._w))
        period = self._query(b"?T", size=4)
        self._w = (int.from_bytes(period[0:2], "little"), int.from_bytes(period[2:4], "little"))

    def _configure_iii(self) -> None:
        # 1E fields: multiplier, SD off, USB on, Wi-Fi off, SD/USB/Wi-Fi dividers (CyberGlove guide App. C).
        self._send(f"1E{self._multiplier}010{1}{self._divider}1".encode("ascii"))
        try:
            self._reply(b"", what="1E")
        except DeviceTimeout:
            pass  # some firmware does not answer 1E; the first record proves the set-up

    def _send(self, data: bytes) -> None:
        self._serial.write(data)
        self._serial.flush()

    def _reply(self, prefix: bytes, *, what: str, size: int | None = None) -> bytes:
        """Read one answer: ``prefix``, ``size`` value bytes (None: up to the NUL), NUL.

        Returns the value bytes. A binary value may hold a NUL (``?T``), hence ``size``.
        """
        buf = bytearray()
        full = None if size is None else len(prefix) + size + 1
        deadline = time.monotonic() + self.init_timeout
        while time.monotonic() < deadline:
            buf += self._serial.read(1 if full is None else max(1, full - len(buf)))
            done = buf.endswith(b"\x00") and (full is None or len(buf) >= full)
            if done or buf.endswith(UNKNOWN_COMMAND_REPLY):
                if buf == UNKNOWN_COMMAND_REPLY or buf.endswith(UNKNOWN_COMMAND_REPLY):
                    raise HandInitializationError(f"cyberglove {self.port_name!r}: the glove rejected {what!r} ('e?')")
                if not buf.startswith(prefix):
                    raise HandInitializationError(
                        f"cyberglove {self.port_name!r}: answer to {what!r} was {bytes(buf)!r}, "
                        f"expected it to start with {prefix!r}"
                    )
                return bytes(buf[len(prefix) : -1])
        raise DeviceTimeout(f"cyberglove {self.port_name!r}: no answer to {what!r} within {self.init_timeout} s")

    def _query(self, command: bytes, size: int | None = None) -> bytes:
        self._send(command)
        try:
            return self._reply(command, what=command.decode("ascii"), size=size)
        except DeviceTimeout as exc:
            raise HandInitializationError(f"{exc}; is the glove switched on?") from exc

    def _set(self, command: bytes) -> None:
        self._send(command)
        try:
            self._reply(command[:1], what=command[:1].decode("ascii"))
        except DeviceTimeout as exc:
            raise HandInitializationError(f"{exc}; is the glove switched on?") from exc

    # -- reading -----------------------------------------------------------------------------
    def _read_chunk(self) -> bytes:
        """Whatever the port has (blocking up to one slice); reconnects a vanished port."""
        serial = self._serial_module
        try:
            if self._serial is None:
                raise serial.SerialException("port closed after a failed reconnect")
            return self._serial.read(max(1, self._serial.in_waiting))
        except (serial.SerialException, OSError) as exc:
            self._reconnect(exc)
            return b""

    def _reconnect(self, cause: BaseException) -> None:
        serial = self._serial_module
        if self._serial is not None:
            try:
                self._serial.close()
            except (serial.SerialException, OSError):
                pass  # already gone
            self._serial = None
        self._packetizer.flush()
        last: BaseException = cause
        for _ in range(self.reconnect):
            time.sleep(self.reconnect_interval)
            counts = self._current_stats()
            try:
                self._open_and_start()
            except HandInitializationError as exc:
                last = exc
                continue
            self._stats = replace(counts, reconnects=counts.reconnects + 1)
            self._clock.restart()
            return
        raise HandOperationError(
            f"cyberglove {self.port_name!r}: the port vanished ({cause}); {self.reconnect} "
            f"reconnect attempt(s) {self.reconnect_interval} s apart failed (last: {last}). "
            "Check the USB cable and the glove's power, then open the glove again."
        )

    def _current_stats(self) -> GloveStats:
        period = self._w[0] * self._w[1] if self._w else 0
        clocked = self.mode == "iii" or (self.timestamp and not self.poll and period > 0)
        p = self._packetizer.stats if hasattr(self, "_packetizer") else None
        if p is None:
            return replace(self._stats, clocked=clocked)
        # The packetizer restarts its counts when the port is reopened; fold them in then.
        return replace(
            self._stats,
            clocked=clocked,
            dropped=self._stats.dropped + p.dropped,
            garbage_bytes=self._stats.garbage_bytes + p.garbage_bytes,
            resyncs=self._stats.resyncs + p.resyncs,
        )

    def _accept(self, records: list[Record]) -> None:
        now = time.time()
        error: Record | None = None
        for record in records:
            if record.error is not None:
                self._stats = replace(self._stats, errors=self._stats.errors + 1)
                error = error or record
                continue
            now = max(now, self._last_time + 1e-6)
            self._last_time = now
            sample = CyberGloveSample(
                time=now,
                raw=record.values,
                status=record.status,
                device_time=self._device_time(record),
                seq=self._seq,
            )
            self._seq += 1
            self._stats = replace(self._stats, records=self._stats.records + 1)
            self._pending.append(sample)
        if error is not None:
            assert error.error is not None
            raise ProtocolError(
                f"cyberglove {self.port_name!r}: {ERROR_TEXT[error.error]}; the record was "
                "dropped and the glove stays open (read again once it is fixed)"
            )

    def _device_time(self, record: Record) -> float | None:
        period = self._w[0] * self._w[1] if self._w and not self.poll else 0
        device_time, gap = self._clock.time_of(record, period)
        if gap:
            self._stats = replace(self._stats, missed=self._stats.missed + gap)
        return device_time


__all__ = ["CyberGlove", "CyberGloveOptions", "CyberGloveSample", "GloveStats"]
