"""A loopback CAN bus served over the socketcand protocol, 127.0.0.1 only.

For machines without a kernel ``vcan`` module: every client that opens the same channel name is
on one virtual bus, and python-can's own ``socketcand`` interface connects unmodified
(``can.Bus(interface="socketcand", host="127.0.0.1", port=PORT, channel="can0")``), so a host
driver and a hand emulator run in separate processes.

The protocol (socketcand's ASCII framing, what python-can's client sends and expects):

=================================  ===========================================================
client sends                       server answers
=================================  ===========================================================
(connect)                          ``< hi >``
``< open CHANNEL >``               ``< ok >`` (a channel exists once someone opens it; a name is
                                   1 to 16 characters, socketcand's limit)
``< rawmode >``                    ``< ok >``; from now on the client gets every frame another
                                   client sends on its channel as
                                   ``< frame ID SECONDS.USECS HEXDATA >``
``< send ID DLC B0 B1 ... >``      nothing; the frame goes to the channel's other clients
``< echo >``                       ``< echo >``
anything else                      before rawmode ``< error REASON >``; in rawmode nothing (the
                                   client could not parse a reply), the command is counted in
                                   :attr:`ServerStats.bad_commands` and dropped
=================================  ===========================================================

Like a CAN socket, a sender does not receive its own frames. A client gets frames from
:data:`RAWMODE_GRACE_S` after its ``rawmode`` on (see there why). Commands are checked as socketcand
and SocketCAN define them (:func:`parse_send`): an identifier of exactly 8 hex digits is extended
(up to ``1FFFFFFF``), any other length standard (up to ``7FF``); no sign, ``0x`` or ``_``. Only
classic frames (0..8 data bytes) are carried: python-can's client sends no ``fdsend``, so a longer
frame is refused (counted, dropped) rather than silently turned into something else.

Every client's memory is bounded: a command may span :data:`MAX_COMMAND` characters (longer,
and the client is told and dropped), and at most ``max_backlog`` bytes may wait for a client
that does not read. A client whose backlog is full is disconnected, with one warning line on the
``backends.vcan.server`` logger, and counted in :attr:`ServerStats.dropped_clients`: a bus
member that stopped reading is gone, and the server must not grow without bound for it.
"""

from __future__ import annotations

import asyncio
import ipaddress
import logging
import os
import re
import socket
import struct
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass

import can

from handio.errors import ConfigError, HandInitializationError

MAX_COMMAND = 2 * 4095 + 100
"""Characters a command may span (socketcand's receive buffer, ``MAXLEN``: two ISO-TP PDUs of
4095 bytes plus the command); a longer one without its ``>`` is refused and its client dropped."""
MAX_CHANNEL = 16
"""Characters of a bus name in ``< open NAME >`` (socketcand's limit)."""

_log = logging.getLogger(__name__)

_HEX_ID = re.compile(r"[0-9A-Fa-f]{1,8}")
_DLC = re.compile(r"0*[0-8]")  # socketcand reads the DLC as a decimal number (%hhu)
_BYTE = re.compile(r"[0-9A-Fa-f]{1,2}")  # python-can writes bytes unpadded: f"{x:x}"
CAN_SFF_MASK = 0x7FF
"""Largest standard (11-bit) identifier (SocketCAN's ``CAN_SFF_MASK``)."""
CAN_EFF_MASK = 0x1FFFFFFF
"""Largest extended (29-bit) identifier (SocketCAN's ``CAN_EFF_MASK``)."""
RAWMODE_GRACE_S = 0.05
"""Seconds after ``< ok >`` to ``rawmode`` before frames flow to that client. python-can's client
reads the ``< ok >`` with one ``recv`` and compares it whole, so a frame in the same TCP segment
would fail its handshake; the client joins the bus this much later instead."""


@dataclass
class ServerStats:
    """Counters since start.

    Attributes:
        clients: connections accepted.
        frames: frames received from clients.
        delivered: frames written to clients.
        bad_commands: malformed or unknown commands, and refused (FD-length) frames.
        overflow_drops: frames not delivered because a client's backlog was full.
        dropped_clients: clients disconnected for a full backlog or an overlong command.
        peak_backlog: the most bytes that ever waited for one client.
    """

    clients: int = 0
    frames: int = 0
    delivered: int = 0
    bad_commands: int = 0
    overflow_drops: int = 0
    dropped_clients: int = 0
    peak_backlog: int = 0


class _Client:
    def __init__(self, writer: asyncio.StreamWriter) -> None:
        self.writer = writer
        self.channel: str | None = None
        self.raw = False
        self.raw_from = 0.0
        self.dropped = False


def parse_send(body: str) -> tuple[int, bool, bytes]:
    """Parse the arguments of ``send``: ``ID DLC B0 B1 ...``, as socketcand reads them.

    ``ID`` is hex digits only: exactly 8 make an extended identifier (at most ``1FFFFFFF``), any
    other count up to 8 a standard one (at most ``7FF``). ``DLC`` is decimal, 0..8, and gives
    the number of data bytes that follow, each one or two hex digits. Python's ``int(x, 16)``
    would also take ``-7FF``, ``0x7FF`` and ``1_2_3``; nothing here does.

    Returns:
        (identifier, extended, data).

    Raises:
        ValueError: malformed, an identifier out of range, a DLC that does not match the bytes,
            or more than 8 bytes (the message says which).
    """
    parts = body.split()
    if len(parts) < 2:
        raise ValueError(f"send needs 'ID DLC [bytes]', got {body[:40]!r}")
    id_text, dlc_text, byte_texts = parts[0], parts[1], parts[2:]
    if not _HEX_ID.fullmatch(id_text):
        raise ValueError(f"identifier {id_text[:12]!r} is not 1 to 8 hex digits")
    extended = len(id_text) == 8
    ident = int(id_text, 16)
    if ident > (CAN_EFF_MASK if extended else CAN_SFF_MASK):
        kind = "extended (8 digits)" if extended else "standard"
        raise ValueError(f"identifier {id_text!r} out of range for a {kind} frame")
    if not _DLC.fullmatch(dlc_text):
        raise ValueError(f"DLC {dlc_text[:12]!r} is not 0..8: socketcand carries classic CAN frames only")
    dlc = int(dlc_text)
    bad = next((b for b in byte_texts if not _BYTE.fullmatch(b)), None)
    if bad is not None:
        raise ValueError(f"data byte {bad[:12]!r} is not one or two hex digits")
    if len(byte_texts) != dlc:
        raise ValueError(f"DLC {dlc} but {len(byte_texts)} data bytes")
    return ident, extended, bytes(int(b, 16) for b in byte_texts)


def format_frame(ident: int, extended: bool, data: bytes, timestamp: float) -> str:
    """A frame as socketcand sends it in rawmode."""
    id_text = f"{ident:08X}" if extended else f"{ident:03X}"
    return f"< frame {id_text} {timestamp:.6f} {data.hex().upper()} >"


class SocketcandServer:
    """The loopback server. Start it in a thread (:meth:`start`) or in the foreground
    (:meth:`serve_forever`).

    Args:
        host: address to bind; must be a loopback address (this bus never leaves the machine).
        port: TCP port 0..65535, 0 to pick a free one (read :attr:`port` after start).
        max_backlog: bytes that may wait for one client; past that the client is dropped.
        on_frame: called on the server's thread with every frame a client sends (as a
            :class:`can.Message` stamped with the server's receive time, its ``channel`` the
            bus name), before it is forwarded: ``vcan-server --can-log`` writes them.

    Raises:
        ConfigError: ``host`` is not a loopback address, a port outside 0..65535, or a
            ``max_backlog`` below 1.
    """

    def __init__(
        self,
        host: str = "127.0.0.1",
        port: int = 0,
        *,
        max_backlog: int = 1 << 20,
        on_frame: Callable[[can.Message], None] | None = None,
    ) -> None:
        try:
            loopback = ipaddress.ip_address(host).is_loopback
        except ValueError:
            loopback = False
        if not loopback:
            raise ConfigError(f"host={host!r}: the vcan server binds loopback addresses only (127.0.0.1)")
        # Checked here, not by the event loop: a bad port there is an OverflowError inside the
        # server thread, a traceback and a 5 s wait instead of one line.
        if isinstance(port, bool) or not isinstance(port, int) or not 0 <= port <= 65535:
            raise ConfigError(f"port={port!r}: a TCP port is an integer 0..65535 (0: pick a free one)")
        if isinstance(max_backlog, bool) or not isinstance(max_backlog, int) or max_backlog < 1:
            raise ConfigError(f"max_backlog={max_backlog!r}: bytes, an integer >= 1")
        self.host = host
        self.port = port
        self.max_backlog = max_backlog
        self.on_frame = on_frame
        self.stats = ServerStats()
        self._channels: dict[str, list[_Client]] = {}
        self._tasks: dict[asyncio.Task[None], _Client] = {}  # every connection's handler
        self._loop: asyncio.AbstractEventLoop | None = None
        self._server: asyncio.base_events.Server | None = None
        self._thread: threading.Thread | None = None
        self._ready = threading.Event()
        self._error: HandInitializationError | None = None

    def listening(self, channel: str = "can0") -> int:
        """Clients on bus ``channel`` that frames reach now: in rawmode, past its grace
        (:data:`RAWMODE_GRACE_S`). A test waits on this before it sends, instead of sleeping.
        """
        now = time.monotonic()
        # A copy at once: the server's thread may add or remove clients meanwhile.
        clients = list(self._channels.get(channel, ()))
        return sum(1 for c in clients if c.raw and now >= c.raw_from and not c.dropped)

    # -- lifecycle -------------------------------------------------------------------------
    def start(self, timeout: float = 5.0) -> SocketcandServer:
        """Serve from a daemon thread; returns once listening.

        Raises:
            HandInitializationError: the port could not be bound (in use, not permitted).
        """
        self._thread = threading.Thread(target=self._serve, name="vcan-server", daemon=True)
        self._thread.start()
        if not self._ready.wait(timeout):
            raise HandInitializationError(f"vcan server on {self.host}:{self.port}: not listening after {timeout:g} s")
        if self._error is not None:
            raise self._error
        return self

    def serve_forever(self) -> None:
        """Serve in the calling thread until :meth:`stop`.

        Raises:
            HandInitializationError: the port could not be bound.
        """
        self._serve()
        if self._error is not None:
            raise self._error

    def _serve(self) -> None:
        loop = asyncio.new_event_loop()
        self._loop = loop
        try:
            self._server = loop.run_until_complete(asyncio.start_server(self._handle, self.host, self.port))
        except (OSError, OverflowError, ValueError) as exc:
            # asyncio words a bind failure "error while attempting to bind on address ...":
            # the errno's own text says it in fewer words.
            reason = os.strerror(exc.errno) if isinstance(exc, OSError) and exc.errno else str(exc)
            self._error = HandInitializationError(f"vcan server: cannot listen on {self.host}:{self.port}: {reason}")
            self._ready.set()
            loop.close()
            return
        self.port = self._server.sockets[0].getsockname()[1]
        self._ready.set()
        try:
            loop.run_until_complete(self._server.serve_forever())
        except asyncio.CancelledError:
            pass
        finally:
            loop.run_until_complete(self._close_all())
            loop.close()

    def stop(self, timeout: float = 2.0) -> None:
        """Close every connection and stop serving. Safe to repeat."""
        loop, server = self._loop, self._server
        if loop is not None and server is not None and not loop.is_closed():
            loop.call_soon_threadsafe(server.close)
        if self._thread is not None:
            self._thread.join(timeout)

    async def _close_all(self) -> None:
        # Closing a connection ends its handler's read; the handlers are waited for here, not
        # left to the loop's close (which prints "Task was destroyed but it is pending!"), and
        # not cancelled (Python 3.11's start_server callback then raises CancelledError).
        for client in self._tasks.values():
            client.writer.close()
        self._channels.clear()
        if self._tasks:
            await asyncio.wait(list(self._tasks), timeout=1.0)

    # -- connections -----------------------------------------------------------------------
    async def _handle(self, reader: asyncio.StreamReader, writer: asyncio.StreamWriter) -> None:
        sock = writer.get_extra_info("socket")
        if sock is not None:
            # One frame per TCP segment, now: Nagle's delay would dominate a 1 ms cycle.
            sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        self.stats.clients += 1
        client = _Client(writer)
        task = asyncio.current_task()
        if task is not None:
            self._tasks[task] = client
        self._send(client, b"< hi >")
        buffer = ""
        try:
            while not client.dropped:
                chunk = await reader.read(4096)
                if not chunk:
                    break
                buffer += chunk.decode("ascii", errors="replace")
                buffer = self._consume(client, buffer)
        except (ConnectionError, asyncio.IncompleteReadError):
            pass
        finally:
            self._leave(client)
            writer.close()
            if task is not None:
                self._tasks.pop(task, None)

    def _leave(self, client: _Client) -> None:
        if client.channel is not None and client in self._channels.get(client.channel, ()):
            self._channels[client.channel].remove(client)

    def _drop(self, client: _Client, reason: str) -> None:
        """Disconnect a client at once (its unsent backlog is discarded), and say so."""
        if client.dropped:
            return
        client.dropped = True
        self.stats.dropped_clients += 1
        self._leave(client)
        peer = client.writer.get_extra_info("peername")
        where = f"{peer[0]}:{peer[1]}" if isinstance(peer, tuple) else "?"
        _log.warning("vcan server: dropped client %s (channel %s): %s", where, client.channel, reason)
        sock = client.writer.get_extra_info("socket")
        if sock is not None:
            # Linger 0: the close is a reset, so the client learns at once that data was lost
            # (a plain close would look like an orderly end after its last frame).
            sock.setsockopt(socket.SOL_SOCKET, socket.SO_LINGER, struct.pack("ii", 1, 0))
        client.writer.transport.abort()

    def _send(self, client: _Client, data: bytes) -> bool:
        """Queue ``data`` for a client, or drop the client if its backlog would pass the bound.

        Returns:
            Whether the data was queued.
        """
        transport = client.writer.transport
        if client.dropped or transport.is_closing():
            return False
        backlog = transport.get_write_buffer_size()
        if backlog + len(data) > self.max_backlog:
            self._drop(client, f"{backlog} bytes wait unread (limit {self.max_backlog})")
            return False
        client.writer.write(data)
        self.stats.peak_backlog = max(self.stats.peak_backlog, transport.get_write_buffer_size())
        return True

    def _consume(self, client: _Client, buffer: str) -> str:
        """Handle every complete ``< ... >`` command in ``buffer``; return what is left."""
        pos = 0  # an index, not re-slicing: a chunk may hold thousands of tiny commands
        while not client.dropped:
            start = buffer.find("<", pos)
            if start < 0:
                if buffer[pos:].strip():
                    self.stats.bad_commands += 1
                return ""
            if buffer[pos:start].strip():
                self.stats.bad_commands += 1  # stray text between commands
            end = buffer.find(">", start)
            if end < 0:
                if len(buffer) - start > MAX_COMMAND:
                    self._refuse(client, f"command longer than {MAX_COMMAND} characters without '>'")
                    self._drop(client, f"a command longer than {MAX_COMMAND} characters")
                    return ""
                return buffer[start:]
            self._command(client, buffer[start + 1 : end].strip())
            pos = end + 1
        return ""

    def _command(self, client: _Client, text: str) -> None:
        verb, _, body = text.partition(" ")
        body = body.strip()
        if verb == "send" and client.channel is not None:
            try:
                ident, extended, data = parse_send(body)
            except ValueError as exc:
                self._refuse(client, f"bad send: {exc}")
                return
            self.stats.frames += 1
            stamp = time.time()
            if self.on_frame is not None:
                self.on_frame(
                    can.Message(
                        timestamp=stamp,
                        arbitration_id=ident,
                        is_extended_id=extended,
                        data=data,
                        channel=client.channel,
                        is_rx=True,
                    )
                )
            self._forward(client, format_frame(ident, extended, data, stamp).encode("ascii"))
        elif verb == "open" and body and client.channel is None:
            if len(body) > MAX_CHANNEL or not body.isprintable() or " " in body:
                self._refuse(client, f"bus name {body[:40]!r}: 1 to {MAX_CHANNEL} characters, no spaces")
                return
            client.channel = body
            self._channels.setdefault(client.channel, []).append(client)
            self._send(client, b"< ok >")
        elif verb == "rawmode" and client.channel is not None:
            client.raw = True
            client.raw_from = time.monotonic() + RAWMODE_GRACE_S
            self._send(client, b"< ok >")
        elif verb == "echo":
            self._send(client, b"< echo >")
        else:
            self._refuse(client, f"unknown or out-of-order command {text[:40]!r}")

    def _refuse(self, client: _Client, reason: str) -> None:
        self.stats.bad_commands += 1
        # In rawmode python-can's client reads '< error ... >' as an error frame and would fail
        # to parse a reason, so a bad command there is only counted.
        if not client.raw:
            self._send(client, f"< error {reason.replace('>', ')')} >".encode("ascii", "replace"))

    def _forward(self, sender: _Client, line: bytes) -> None:
        now = time.monotonic()
        for client in list(self._channels.get(sender.channel or "", ())):
            if client is sender or not client.raw or now < client.raw_from:
                continue
            if client.writer.transport.is_closing():
                continue  # gone; its connection handler removes it
            if self._send(client, line):
                self.stats.delivered += 1
            else:
                self.stats.overflow_drops += 1
