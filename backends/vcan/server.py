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
``< open CHANNEL >``               ``< ok >`` (a channel exists once someone opens it)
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
:data:`RAWMODE_GRACE_S` after its ``rawmode`` on (see there why). Identifiers of 3 hex digits are
standard, 8 digits extended. Only classic frames (0..8 data bytes) are carried: socketcand's
``send`` has no CAN FD form and python-can's client sends no FD flags, so a longer frame is
refused (counted, dropped) rather than silently turned into something else. A client that stops
reading loses frames once ``max_backlog`` bytes wait for it, as a CAN socket's receive queue
overflows; they are counted in :attr:`ServerStats.overflow_drops`.
"""

from __future__ import annotations

import asyncio
import ipaddress
import socket
import threading
import time
from dataclasses import dataclass

from handio.errors import ConfigError, HandInitializationError

MAX_COMMAND = 256
"""Characters a command may span before it is discarded as garbage."""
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
    """

    clients: int = 0
    frames: int = 0
    delivered: int = 0
    bad_commands: int = 0
    overflow_drops: int = 0


class _Client:
    def __init__(self, writer: asyncio.StreamWriter) -> None:
        self.writer = writer
        self.channel: str | None = None
        self.raw = False
        self.raw_from = 0.0


def parse_send(body: str) -> tuple[int, bool, bytes]:
    """Parse the arguments of ``send``: ``ID DLC B0 B1 ...`` (hex).

    Returns:
        (identifier, extended, data).

    Raises:
        ValueError: malformed, an identifier out of range, a DLC that does not match the bytes,
            or more than 8 bytes (the message says which).
    """
    parts = body.split()
    if len(parts) < 2:
        raise ValueError(f"send needs 'ID DLC [bytes]', got {body!r}")
    ident, dlc = int(parts[0], 16), int(parts[1], 16)
    extended = len(parts[0]) > 3
    if ident > (0x1FFFFFFF if extended else 0x7FF):
        raise ValueError(f"identifier {parts[0]!r} out of range")
    if dlc > 8:
        raise ValueError(f"DLC {dlc} > 8: socketcand carries classic CAN frames only")
    data = bytes(int(b, 16) for b in parts[2:])
    if len(data) != dlc:
        raise ValueError(f"DLC {dlc} but {len(data)} data bytes")
    return ident, extended, data


def format_frame(ident: int, extended: bool, data: bytes, timestamp: float) -> str:
    """A frame as socketcand sends it in rawmode."""
    id_text = f"{ident:08X}" if extended else f"{ident:03X}"
    return f"< frame {id_text} {timestamp:.6f} {data.hex().upper()} >"


class SocketcandServer:
    """The loopback server. Start it in a thread (:meth:`start`) or in the foreground
    (:meth:`serve_forever`).

    Args:
        host: address to bind; must be a loopback address (this bus never leaves the machine).
        port: TCP port, 0 to pick a free one (read :attr:`port` after start).
        max_backlog: bytes that may wait for one client before its frames are dropped.

    Raises:
        ConfigError: ``host`` is not a loopback address.
    """

    def __init__(self, host: str = "127.0.0.1", port: int = 0, *, max_backlog: int = 1 << 20) -> None:
        try:
            loopback = ipaddress.ip_address(host).is_loopback
        except ValueError:
            loopback = False
        if not loopback:
            raise ConfigError(f"host={host!r}: the vcan server binds loopback addresses only (127.0.0.1)")
        self.host = host
        self.port = port
        self.max_backlog = max_backlog
        self.stats = ServerStats()
        self._channels: dict[str, list[_Client]] = {}
        self._loop: asyncio.AbstractEventLoop | None = None
        self._server: asyncio.base_events.Server | None = None
        self._thread: threading.Thread | None = None
        self._ready = threading.Event()
        self._error: BaseException | None = None

    # -- lifecycle -------------------------------------------------------------------------
    def start(self, timeout: float = 5.0) -> SocketcandServer:
        """Serve from a daemon thread; returns once listening.

        Raises:
            HandInitializationError: the port could not be bound.
        """
        self._thread = threading.Thread(target=self.serve_forever, name="vcan-server", daemon=True)
        self._thread.start()
        if not self._ready.wait(timeout) or self._error is not None:
            raise HandInitializationError(f"vcan server on {self.host}:{self.port}: {self._error}")
        return self

    def serve_forever(self) -> None:
        """Serve in the calling thread until :meth:`stop`."""
        loop = asyncio.new_event_loop()
        self._loop = loop
        try:
            self._server = loop.run_until_complete(
                asyncio.start_server(self._handle, self.host, self.port)
            )
        except OSError as exc:
            self._error = exc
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
        for clients in self._channels.values():
            for client in clients:
                client.writer.close()
        self._channels.clear()

    # -- connections -----------------------------------------------------------------------
    async def _handle(self, reader: asyncio.StreamReader, writer: asyncio.StreamWriter) -> None:
        sock = writer.get_extra_info("socket")
        if sock is not None:
            # One frame per TCP segment, now: Nagle's delay would dominate a 1 ms cycle.
            sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        self.stats.clients += 1
        client = _Client(writer)
        writer.write(b"< hi >")
        buffer = ""
        try:
            while True:
                chunk = await reader.read(4096)
                if not chunk:
                    break
                buffer += chunk.decode("ascii", errors="replace")
                buffer = self._consume(client, buffer)
        except (ConnectionError, asyncio.IncompleteReadError):
            pass
        finally:
            if client.channel is not None:
                self._channels[client.channel].remove(client)
            writer.close()

    def _consume(self, client: _Client, buffer: str) -> str:
        """Handle every complete ``< ... >`` command in ``buffer``; return what is left."""
        while True:
            start = buffer.find("<")
            if start < 0:
                if buffer.strip():
                    self.stats.bad_commands += 1
                return ""
            if buffer[:start].strip():
                self.stats.bad_commands += 1  # stray text between commands
            end = buffer.find(">", start)
            if end < 0:
                if len(buffer) - start > MAX_COMMAND:
                    self.stats.bad_commands += 1
                    return ""
                return buffer[start:]
            self._command(client, buffer[start + 1 : end].strip())
            buffer = buffer[end + 1 :]

    def _command(self, client: _Client, text: str) -> None:
        verb, _, body = text.partition(" ")
        if verb == "send" and client.channel is not None:
            try:
                ident, extended, data = parse_send(body)
            except ValueError as exc:
                self._refuse(client, f"bad send: {exc}")
                return
            self.stats.frames += 1
            self._forward(client, format_frame(ident, extended, data, time.time()).encode("ascii"))
        elif verb == "open" and body and client.channel is None:
            client.channel = body.strip()
            self._channels.setdefault(client.channel, []).append(client)
            client.writer.write(b"< ok >")
        elif verb == "rawmode" and client.channel is not None:
            client.raw = True
            client.raw_from = time.monotonic() + RAWMODE_GRACE_S
            client.writer.write(b"< ok >")
        elif verb == "echo":
            client.writer.write(b"< echo >")
        else:
            self._refuse(client, f"unknown or out-of-order command {text[:40]!r}")

    def _refuse(self, client: _Client, reason: str) -> None:
        self.stats.bad_commands += 1
        if not client.raw:
            client.writer.write(f"< error {reason.replace('>', ')')} >".encode("ascii", "replace"))

    def _forward(self, sender: _Client, line: bytes) -> None:
        now = time.monotonic()
        for client in self._channels.get(sender.channel or "", ()):
            if client is sender or not client.raw or now < client.raw_from:
                continue
            transport = client.writer.transport
            if transport.is_closing():
                continue
            if transport.get_write_buffer_size() > self.max_backlog:
                self.stats.overflow_drops += 1
                continue
            client.writer.write(line)
            self.stats.delivered += 1
