"""The socketcand-protocol loopback server: python-can's own socketcand client, several
clients, raw-socket protocol checks, garbage, refused CAN FD lengths, loopback-only binding."""

from __future__ import annotations

import socket
import time

import can
import pytest
from hypothesis import given
from hypothesis import strategies as st

from backends.vcan import SocketcandServer, format_frame, parse_send
from handio.errors import ConfigError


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
        time.sleep(0.05)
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
        time.sleep(0.05)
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
        time.sleep(0.05)
        before = server.stats.bad_commands
        sock.sendall(b"noise < send zz 1 00 > < send 123 2 01 > < send 123 40 " + b"00 " * 64 + b">"
                     + b"< send 7FF 1 ab >< " + b"x" * 300)
        got = _recv_until(listener, 1)
        assert [(m.arbitration_id, bytes(m.data)) for m in got] == [(0x7FF, b"\xab")]
        time.sleep(0.05)
        assert server.stats.bad_commands - before == 5  # noise, bad id, dlc mismatch, FD length, overlong
        assert listener.recv(0.1) is None
    finally:
        sock.close()
        listener.shutdown()


def test_a_client_that_vanishes_does_not_hurt_the_others(server):
    a, b = _bus(server), _bus(server)
    doomed = _raw(server)
    doomed.sendall(b"< open can0 >< rawmode >")
    time.sleep(0.05)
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
