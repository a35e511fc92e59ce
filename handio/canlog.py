"""CAN bus logs in the formats a lab's tools read, written by python-can's own writers.

``--can-log FILE`` on ``handio play``, ``handio virtual-hand`` and ``handio vcan-server`` logs
every frame that process sends and receives; the file's suffix picks python-can's writer
(:class:`can.Logger`): ``.log`` candump's format (``can-utils``: ``canplayer -I bus.log``),
``.asc`` Vector ASCII (CANalyzer, CANoe), ``.blf`` Vector binary; also ``.csv``, ``.trc``
(PEAK) and ``.txt``. :func:`read_log` reads any of them back (:class:`can.LogReader`), and
:func:`replay` sends a log onto a bus in its own timing (python-can's
``python -m can.player`` does the same from a shell).

How a bus is tapped: :func:`can_log` wraps the ``send`` and ``recv`` of one :class:`can.BusABC`
*instance* (the class and other buses are untouched), so every frame the program itself sends
or receives is logged, whichever thread does it, with nothing changed in the code that owns
the bus. A frame is logged when it was sent (transmit, ``is_rx=False``, stamped with the host
clock) or received (the interface's own time stamp). Frames of other bus members that this
program never reads are not in its log; log on the bus server (``vcan-server --can-log``) for
the whole bus.
"""

from __future__ import annotations

import contextlib
import copy
import threading
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from handio.errors import ConfigError

SUFFIXES = (".log", ".asc", ".blf", ".csv", ".trc", ".txt")
"""File suffixes ``--can-log`` takes (python-can writers that need no extra package)."""


def open_writer(path: str | Path) -> Any:
    """python-can's writer for ``path``, chosen by its suffix (see :data:`SUFFIXES`).

    Raises:
        ConfigError: an unknown suffix, or a file that cannot be written (one line).
    """
    import can

    from handio.files import check_output

    path = Path(path)
    if path.suffix.lower() not in SUFFIXES:
        raise ConfigError(
            f"--can-log {str(path)!r}: unknown log format {path.suffix!r}; expected one of {', '.join(SUFFIXES)}"
        )
    check_output(path, "--can-log")
    try:
        return can.Logger(str(path))
    except (OSError, ValueError) as exc:
        raise ConfigError(f"--can-log {str(path)!r}: {exc}") from None


def log_path(text: str) -> Path:
    """Check a ``--can-log`` argument (argparse ``type=``): a known suffix, a writable file,
    checked before any hardware is opened.

    Raises:
        argparse.ArgumentTypeError: with the one-line reason.
    """
    import argparse

    from handio.files import check_output

    path = Path(text)
    try:
        if path.suffix.lower() not in SUFFIXES:
            raise ConfigError(f"unknown log format {path.suffix!r}; expected one of {', '.join(SUFFIXES)}")
        check_output(path, "--can-log")
    except ConfigError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None
    return path


class BusLog:
    """A python-can writer fed from several threads, one frame at a time.

    Args:
        writer: a python-can writer (a :class:`can.Listener`).
    """

    def __init__(self, writer: Any) -> None:
        self.writer = writer
        self.frames = 0
        self._lock = threading.Lock()
        self._stopped = False

    def log(self, msg: Any) -> None:
        """Write one :class:`can.Message` (ignored after :meth:`stop`)."""
        with self._lock:
            if not self._stopped:
                self.writer.on_message_received(msg)
                self.frames += 1

    def log_sent(self, msg: Any, channel: Any = None) -> None:
        """Write a frame this program sent: a copy stamped now, marked as transmitted, on
        ``channel`` where the frame names none.
        """
        out = copy.copy(msg)
        out.timestamp = time.time()
        out.is_rx = False
        if out.channel is None:
            out.channel = channel
        self.log(out)

    def stop(self) -> None:
        """Flush and close the file. Safe to repeat."""
        with self._lock:
            if not self._stopped:
                self._stopped = True
                self.writer.stop()


def _bus_of(target: Any) -> Any:
    import can

    if isinstance(target, can.BusABC):
        return target
    bus = getattr(target, "bus", None)
    if isinstance(bus, can.BusABC):
        return bus
    raise ConfigError(f"--can-log: {type(target).__name__} has no CAN bus to log (a shadow-can:// hand has one)")


@contextlib.contextmanager
def tap(bus: Any, log: BusLog) -> Iterator[BusLog]:
    """Log every frame ``bus`` sends or receives while the context is open."""
    send, recv = bus.send, bus.recv
    # One channel name for both directions (a sent frame names none; some interfaces do not
    # name received ones either), so a tool that filters by channel sees one bus.
    channel = getattr(bus, "channel", None)

    def logged_send(msg: Any, timeout: float | None = None) -> None:
        send(msg, timeout)
        log.log_sent(msg, channel)

    def logged_recv(timeout: float | None = None) -> Any:
        msg = recv(timeout)
        if msg is not None:
            if msg.channel is None and channel is not None:
                shown = copy.copy(msg)
                shown.channel = channel
                log.log(shown)
            else:
                log.log(msg)
        return msg

    bus.send, bus.recv = logged_send, logged_recv
    try:
        yield log
    finally:
        # The instance attributes go; the class's methods show through again.
        for name in ("send", "recv"):
            bus.__dict__.pop(name, None)


@contextlib.contextmanager
def can_log(path: str | Path | None, target: Any) -> Iterator[BusLog | None]:
    """Log ``target``'s bus to ``path`` while the context is open; nothing when ``path`` is None.

    Args:
        path: the log file (its suffix picks the format), or None.
        target: a :class:`can.BusABC`, or an object with one as ``.bus`` (the shadow-can hand).

    Raises:
        ConfigError: an unknown format, an unwritable file, or a target without a CAN bus.
    """
    if path is None:
        yield None
        return
    bus = _bus_of(target)
    log = BusLog(open_writer(path))
    # A driver that sends some frames around bus.send (the shadow-can hand writes a socketcand
    # command image in one piece) names a hook for them.
    observers = getattr(target, "sent_observers", None)
    channel = getattr(bus, "channel", None)

    def sent(msg: Any) -> None:
        log.log_sent(msg, channel)

    if isinstance(observers, list):
        observers.append(sent)
    try:
        with tap(bus, log):
            yield log
    finally:
        if isinstance(observers, list):
            observers.remove(sent)
        log.stop()


def read_log(path: str | Path) -> Iterator[Any]:
    """The frames of a log file, in file order (:class:`can.LogReader`, by suffix).

    Raises:
        ConfigError: no such file or an unknown format.
    """
    import can

    path = Path(path)
    if not path.is_file():
        raise ConfigError(f"{path}: no such CAN log")
    try:
        reader = can.LogReader(str(path))
    except ValueError as exc:
        raise ConfigError(f"{path}: {exc}") from None
    with reader:
        yield from reader


def replay(path: str | Path, bus: Any, *, realtime: bool = True, transmitted_only: bool = True) -> int:
    """Send the frames of a log onto ``bus``; returns how many were sent.

    Args:
        path: a log :func:`read_log` reads.
        bus: the bus to send on (a virtual hand listens there, or a decoder).
        realtime: keep the log's spacing between frames (:class:`can.MessageSync`); False: at once.
        transmitted_only: send only the frames the logging program sent (``is_rx`` False;
            a candump ``.log`` marks none, so all of its frames count), not those it received.
    """
    import can

    frames = read_log(path)
    sync = can.MessageSync(frames, timestamps=True) if realtime else frames
    sent = 0
    for msg in sync:
        if transmitted_only and msg.is_rx and path_has_direction(path):
            continue
        bus.send(msg)
        sent += 1
    return sent


def path_has_direction(path: str | Path) -> bool:
    """Whether a log format records a frame's direction (candump's ``.log`` does not)."""
    return Path(path).suffix.lower() in (".asc", ".blf", ".trc")
