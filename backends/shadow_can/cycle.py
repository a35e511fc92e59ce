"""The host's cycle thread, paced by a :class:`~backends.shadow_can.schedule.Schedule`, and the
socketcand details of what it sends.

The thread runs one cycle per slot on absolute times (``perf_counter``), so a late cycle does not
shift the ones after it; when it wakes up after later slots have begun (a stall), it skips them and
runs the newest begun one rather than sending missed cycles back to back (see
:mod:`backends.shadow_can.schedule`). The cycle itself, what goes on the bus, is the driver's.
"""

from __future__ import annotations

import socket
import threading
import time
from collections.abc import Callable

import can
from can.interfaces.socketcand.socketcand import convert_can_message_to_ascii_message

from backends.shadow_can.link import _fatal_cause
from backends.shadow_can.schedule import Schedule


class CycleThread:
    """Calls ``tick(now)`` once per slot of a ``rate_hz`` schedule, in a daemon thread.

    Args:
        rate_hz: cycle rate, Hz.
        tick: the cycle, called with its start time, s (``perf_counter``).
        stop: set to end the thread.
        running: checked before each cycle; False ends the thread (the link is gone).
        name: the thread's name.
    """

    def __init__(
        self,
        rate_hz: float,
        tick: Callable[[float], None],
        stop: threading.Event,
        running: Callable[[], bool],
        name: str = "ShadowCanHand-cycle",
    ) -> None:
        self.schedule = Schedule(1.0 / rate_hz, time.perf_counter())
        """The slots, with the late and skipped counts and each cycle's lateness."""
        self._tick = tick
        self._stop = stop
        self._running = running
        self.thread = threading.Thread(target=self._run, name=name, daemon=True)

    def start(self) -> None:
        """Start the thread; slot 0 is the moment the schedule was made."""
        self.thread.start()

    def _run(self) -> None:
        schedule = self.schedule
        while not self._stop.is_set() and self._running():
            slot = schedule.next_slot(time.perf_counter())
            wait = slot.at - time.perf_counter()
            if wait > 0 and self._stop.wait(wait):
                break
            now = time.perf_counter()
            schedule.begin(slot, now)
            self._tick(now)


def socketcand_socket(bus: can.BusABC) -> socket.socket | None:
    """Socketcand's TCP socket (python-can keeps it private), or None on other interfaces."""
    sock = getattr(bus, "_SocketCanDaemonBus__socket", None)
    return sock if isinstance(sock, socket.socket) else None


def image_text(frames: list[can.Message]) -> bytes:
    """A whole command image as one socketcand write.

    python-can writes every frame on its own (one segment each with TCP_NODELAY); one write costs
    one system call instead of six and reaches the hand as one piece, so the hand sees the image
    complete at once.
    """
    return "".join(convert_can_message_to_ascii_message(frame) for frame in frames).encode("ascii")


def socket_closed(sock: socket.socket | None, stopping: bool) -> str | None:
    """The cause when socketcand's server closed or reset the connection, else None.

    python-can's socketcand client returns None from ``recv`` at once, forever, at EOF: it cannot
    tell the end of the connection from a timeout, so the reader peeks here.
    """
    if sock is None:
        return None
    try:
        data = sock.recv(1, socket.MSG_PEEK | socket.MSG_DONTWAIT)
    except BlockingIOError:
        return None
    except OSError as exc:
        return _fatal_cause(exc) or (None if stopping else f"server gone: {exc}")
    return "server gone: the server closed the connection" if data == b"" else None
