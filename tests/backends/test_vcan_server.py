"""The socketcand-protocol loopback server: python-can's own socketcand client, several
clients, raw-socket protocol checks, garbage, refused CAN FD lengths, loopback-only binding."""

from __future__ import annotations

import errno
import socket
import time

import can
import pytest
from hypothesis import given
from hypothesis import strategies as st

from backends.vcan import SocketcandServer, format_frame, parse_send
from backends.vcan.server import MAX_COMMAND
from handio.errors import ConfigError, HandInitializationError
from handio.testing import eventually


@pytest.fixture
def server():
    srv = SocketcandServer("127.0.0.1", 0).start()
    yield srv
    srv.stop()


def _bus(srv: SocketcandServer, channel: str = "can0") -> can.BusABC:
    return can.Bus(interface="socketcand", host="127.0.0.1", port=srv.port, channel=channel, tcp_tune=True)


def _raw(srv: SocketcandServer) -> socket.socket:
    sock = socket.create_connection(("127.0.0.1", srv.port), timeout=2)
    assert sock.recv(64) == b"< hi >"
    return sock


def _recv_until(bus: can.BusABC, n: int, timeout: float = 2.0) -> list[can.Message]:
    got, end = [], time.perf_counter() + timeout
    while len(got) < n and time.perf_counter() < end:
        if (msg := bus.recv(0.1)) is not None:
            got.append(msg)
    return got


def test_python_can_clients_share_a_channel(server):
    a, b, c, other = _bus(server), _bus(server), _bus(server), _bus(server, "can1")
    try:
        assert eventually(lambda: server.listening("can0") == 3 and server.listening("can1") == 1)
        sent = [
            can.Message(arbitration_id=0x123, data=b"\x01\x02\xff", is_extended_id=False),
            can.Message(arbitration_id=0x1ABCDEF, data=bytes(range(8)), is_extended_id=True),
            can.Message(arbitration_id=0x010, data=b"", is_extended_id=False),
        ]
        for msg in sent:
            a.send(msg)
        for receiver in (b, c):
            got = _recv_until(receiver, 3)
            assert [(m.arbitration_id, m.is_extended_id, bytes(m.data)) for m in got] == [
                (m.arbitration_id, m.is_extended_id, bytes(m.data)) for m in sent
            ]
        assert a.recv(0.1) is None, "a sender must not hear its own frames"
        assert other.recv(0.1) is None, "channels are separate buses"
    finally:
        for bus in (a, b, c, other):
            bus.shutdown()


def test_frame_order_survives_a_burst(server):
    a, b = _bus(server), _bus(server)
    try:
        assert eventually(lambda: server.listening() == 2)
        for i in range(3000):
            a.send(can.Message(arbitration_id=0x100 + i % 16, data=i.to_bytes(2, "little"), is_extended_id=False))
        got = _recv_until(b, 3000, timeout=10)
        assert [int.from_bytes(m.data, "little") for m in got] == list(range(3000))
    finally:
        a.shutdown()
        b.shutdown()


def test_raw_protocol_and_errors_before_rawmode(server):
    sock = _raw(server)
    sock.sendall(b"< send 123 1 ff >")  # before open
    assert sock.recv(128).startswith(b"< error ")
    sock.sendall(b"< open can0 >")
    assert sock.recv(64) == b"< ok >"
    sock.sendall(b"< echo >")
    assert sock.recv(64) == b"< echo >"
    sock.sendall(b"< frobnicate >")
    assert b"unknown" in sock.recv(128)
    sock.sendall(b"< rawmode >")
    assert sock.recv(64) == b"< ok >"
    sock.close()


def test_garbage_and_fd_lengths_are_refused_not_forwarded(server):
    listener = _bus(server)
    sock = _raw(server)
    try:
        sock.sendall(b"< open can0 >")
        sock.recv(64)
        sock.sendall(b"< rawmode >")
        sock.recv(64)
        assert eventually(lambda: server.listening() == 2)
        before = server.stats.bad_commands
        sock.sendall(
            b"noise < send zz 1 00 > < send 123 2 01 > < send 123 40 "
            + b"00 " * 64
            + b">"
            + b"< send 7FF 1 ab >< "
            + b"x" * (MAX_COMMAND + 10)
        )
        got = _recv_until(listener, 1)
        assert [(m.arbitration_id, bytes(m.data)) for m in got] == [(0x7FF, b"\xab")]
        # The overlong command is the last thing sent: once its sender is dropped, all were judged.
        assert eventually(lambda: server.stats.dropped_clients == 1)
        assert server.stats.bad_commands - before == 5  # noise, bad id, dlc mismatch, FD length, overlong
        assert server.stats.dropped_clients == 1  # the overlong command's sender
        assert listener.recv(0.1) is None
    finally:
        sock.close()
        listener.shutdown()


def test_a_client_that_vanishes_does_not_hurt_the_others(server):
    a, b = _bus(server), _bus(server)
    doomed = _raw(server)
    doomed.sendall(b"< open can0 >< rawmode >")
    assert eventually(lambda: server.listening() == 3)
    doomed.close()
    try:
        a.send(can.Message(arbitration_id=0x42, data=b"\x01", is_extended_id=False))
        assert len(_recv_until(b, 1)) == 1
    finally:
        a.shutdown()
        b.shutdown()


@pytest.mark.parametrize("host", ["0.0.0.0", "192.168.1.2", "example.org"])
def test_binds_loopback_only(host):
    with pytest.raises(ConfigError, match="loopback"):
        SocketcandServer(host, 0)


@given(
    ident=st.integers(0, 0x7FF) | st.integers(0x800, 0x1FFFFFFF),
    data=st.binary(max_size=8),
)
def test_send_and_frame_text_round_trip(ident, data):
    extended = ident > 0x7FF
    id_text = f"{ident:08X}" if extended else f"{ident:03X}"
    body = f"{id_text} {len(data):X} " + " ".join(f"{b:x}" for b in data)
    assert parse_send(body) == (ident, extended, data)
    msg = can.interfaces.socketcand.socketcand.convert_ascii_message_to_can_message(
        format_frame(ident, extended, data, 12.5)
    )
    assert (msg.arbitration_id, msg.is_extended_id, bytes(msg.data), msg.timestamp) == (ident, extended, data, 12.5)


# -- identifiers and commands checked as socketcand and SocketCAN define them -------------------


@pytest.mark.parametrize(
    "body",
    [
        "-7FF 0",
        "-1 0",
        "+12 0",
        "0x7FF 0",
        "0X1 0",
        "1_2_3 0",
        " 12 3 0",  # no sign, prefix, _
        "800 0",
        "1234 0",
        "0FFF 0",  # standard (not 8 digits): at most 7FF
        "20000000 0",
        "123456789 0",
        "FFFFFFFF 0",  # extended: 8 digits, at most 1FFFFFFF
        "123 9",
        "123 -1",
        "123 A",
        "123 0x1 0",  # DLC: decimal 0..8
        "123 1 -1",
        "123 1 0x1",
        "123 1 100",
        "123 1 1_0",
        "123 2 01",  # bytes: 1-2 hex digits, DLC of them
    ],
)
def test_parse_send_refuses_what_socketcand_would_not_carry(body):
    with pytest.raises(ValueError):
        parse_send(body)


@pytest.mark.parametrize(
    ("body", "expected"),
    [
        ("7 0", (0x7, False, b"")),  # socketcand: any length but 8 is standard
        ("0123 1 5", (0x123, False, b"\x05")),
        ("7ff 2 a FF", (0x7FF, False, b"\x0a\xff")),
        ("0000007F 0", (0x7F, True, b"")),  # 8 digits: extended, whatever the value
        ("1FFFFFFF 08 0 1 2 3 4 5 6 7", (0x1FFFFFFF, True, bytes(range(8)))),
    ],
)
def test_parse_send_reads_ids_as_socketcand_does(body, expected):
    assert parse_send(body) == expected


@given(st.text(alphabet="0123456789abcdefABCDEFxX_-+ ", max_size=10))
def test_an_accepted_identifier_is_plain_hex_in_its_range(id_text):
    try:
        ident, extended, _ = parse_send(f"{id_text} 0")
    except ValueError:
        return
    token = id_text.split()[0]
    assert all(c in "0123456789abcdefABCDEF" for c in token) and 1 <= len(token) <= 8
    assert extended == (len(token) == 8)
    assert ident == int(token, 16) <= (0x1FFFFFFF if extended else 0x7FF)


def test_bad_ids_get_an_error_and_are_not_forwarded(server):
    listener = _bus(server)
    sock = _raw(server)
    try:
        sock.sendall(b"< open can0 >")
        assert sock.recv(64) == b"< ok >"
        assert eventually(lambda: server.listening() == 1)  # the listener, past its rawmode grace
        for bad in (b"-7FF", b"-1", b"0x7FF", b"1_2_3"):
            sock.sendall(b"< send " + bad + b" 0 >")
            reply = sock.recv(256)
            assert reply.startswith(b"< error bad send") and bad in reply, reply
        sock.sendall(b"< send 7FF 1 ab >")
        got = _recv_until(listener, 1)
        assert [(m.arbitration_id, m.is_extended_id, bytes(m.data)) for m in got] == [(0x7FF, False, b"\xab")]
        assert listener.recv(0.1) is None
    finally:
        sock.close()
        listener.shutdown()


# -- bounded memory per client ----------------------------------------------------------------


def _reset_by_server(sock: socket.socket) -> bool:
    """Whether the server reset this connection (its pending data unread: no draining needed).

    Reading ``SO_ERROR`` clears it: ask once and keep the answer.
    """
    return sock.getsockopt(socket.SOL_SOCKET, socket.SO_ERROR) == errno.ECONNRESET


def _unread_client(srv: SocketcandServer) -> socket.socket:
    sock = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)  # before connect: a small window
    sock.settimeout(10)
    sock.connect(("127.0.0.1", srv.port))
    return sock


@pytest.mark.slow
def test_a_client_that_sends_bad_commands_and_never_reads_is_dropped(caplog):
    # "<>" costs 2 bytes and earns a 45-byte error reply: the reply backlog is what grew.
    srv = SocketcandServer("127.0.0.1", 0, max_backlog=64 << 10).start()
    other = _bus(srv)
    sock = _unread_client(srv)
    try:
        with caplog.at_level("WARNING", logger="backends.vcan.server"):
            sock.sendall(b"<>" * (512 << 10))  # 1 MiB in, 23 MiB of replies nobody reads
            assert eventually(lambda: _reset_by_server(sock), timeout=30), "a client that never reads was kept"
            assert srv.stats.dropped_clients == 1
            assert eventually(lambda: any("dropped client" in r.getMessage() for r in caplog.records))
        assert srv.stats.peak_backlog <= srv.max_backlog
        drops = [r.getMessage() for r in caplog.records if "dropped client" in r.getMessage()]
        assert len(drops) == 1 and "\n" not in drops[0] and "limit 65536" in drops[0]
        sender = _bus(srv)  # the bus still serves everyone else
        sender.send(can.Message(arbitration_id=0x42, data=b"\x01", is_extended_id=False))
        assert len(_recv_until(other, 1)) == 1
        sender.shutdown()
    finally:
        sock.close()
        other.shutdown()
        srv.stop()


@pytest.mark.slow
def test_a_rawmode_client_that_never_reads_frames_is_dropped():
    srv = SocketcandServer("127.0.0.1", 0, max_backlog=64 << 10).start()
    sleeper = _unread_client(srv)
    sleeper.sendall(b"< open can0 >< rawmode >")
    sender = socket.create_connection(("127.0.0.1", srv.port), timeout=10)
    try:
        sender.sendall(b"< open can0 >< rawmode >")
        assert eventually(lambda: srv.listening() == 2)  # the sleeper too, past its rawmode grace
        frames = b"< send 1FFFFFFF 8 ff ff ff ff ff ff ff ff >" * 1000
        reset, deadline = False, time.perf_counter() + 20
        while not reset and time.perf_counter() < deadline:
            sender.sendall(frames)  # nothing comes back to a sender: it need not read
            reset = _reset_by_server(sleeper)
        assert reset, "a client that reads no frames was kept"
        assert srv.stats.dropped_clients == 1
        assert srv.stats.peak_backlog <= srv.max_backlog
    finally:
        sleeper.close()
        sender.close()
        srv.stop()


# -- ports checked before any thread starts ----------------------------------------------------


@pytest.mark.parametrize("port", [-1, 70000, 65536, True, "29536", 1.5])
def test_a_bad_port_is_refused_at_construction(port):
    with pytest.raises(ConfigError, match="0..65535"):
        SocketcandServer("127.0.0.1", port)


def test_a_port_in_use_is_one_line_at_once():
    taken = socket.socket()
    taken.bind(("127.0.0.1", 0))
    taken.listen()
    try:
        started = time.perf_counter()
        with pytest.raises(HandInitializationError) as info:
            SocketcandServer("127.0.0.1", taken.getsockname()[1]).start()
        assert time.perf_counter() - started < 2.0
        message = str(info.value)
        assert "\n" not in message and "in use" in message and str(taken.getsockname()[1]) in message
    finally:
        taken.close()
