"""Bus logs in the formats a lab's tools read: written by play, virtual-hand and vcan-server."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import can
import pytest

from backends.shadow_can import load_dbc
from handio.canlog import can_log, read_log, replay

HANDIO = Path(sys.executable).parent / "handio"


def _start(args, cwd):
    """Start a handio service and return (process, its 'ready ...' line)."""
    proc = subprocess.Popen([str(HANDIO), *args], cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    line = proc.stdout.readline()
    assert line.startswith("ready"), (line, proc.poll(), proc.stderr.read() if proc.poll() else "")
    return proc, line


def _decoded(path: Path) -> tuple[list[can.Message], set[str]]:
    """The frames of a log (python-can's reader), each decoded by the hand's DBC."""
    db = load_dbc()
    frames = list(can.LogReader(str(path)))
    names = set()
    for msg in frames:
        message = db.get_message_by_frame_id(msg.arbitration_id)
        message.decode(msg.data)  # raises on a frame the DBC does not describe
        names.add(message.name)
    return frames, names


@pytest.mark.slow
def test_play_virtual_hand_and_server_write_logs_that_python_can_and_cantools_read(tmp_path):
    """Three processes, each logging: play (candump .log), the hand (.asc), the server (.blf)."""
    server, ready = _start(["vcan-server", "--port", "0", "--can-log", "server.blf"], tmp_path)
    procs = [server]
    try:
        port = ready.split(":")[-1].strip()
        hand, _ = _start(
            [
                "virtual-hand",
                "--interface",
                "socketcand",
                "--host",
                "127.0.0.1",
                "--port",
                port,
                "--channel",
                "can0",
                "--can-log",
                "hand.asc",
            ],
            tmp_path,
        )
        procs.append(hand)
        plan = tmp_path / "p.yaml"
        plan.write_text("frames: 10\nrate_hz: 20\nmotions:\n  - {finger: FF, start: 0.0, delta: {FFJ3: 0.4}}\n")
        url = f"shadow-can://?interface=socketcand&host=127.0.0.1&port={port}&channel=can0&answer_timeout=0.5"
        result = subprocess.run(
            # The log is the subject here, not the link's timeliness on a loaded machine.
            [
                str(HANDIO),
                "play",
                str(plan),
                "--hand",
                url,
                "--can-log",
                "bus.log",
                "--max-lost",
                "100%",
                "--allow-halts",
            ],
            cwd=tmp_path,
            capture_output=True,
            text=True,
            timeout=120,
        )
        assert result.returncode == 0, result.stderr
    finally:
        for proc in reversed(procs):
            proc.terminate()
            proc.wait(timeout=10)
    assert all(p.returncode == 0 for p in procs), [p.stderr.read() for p in procs]
    text = (tmp_path / "bus.log").read_text()
    assert text.startswith("(") and " can0 " in text.splitlines()[0]  # candump -L format
    host, host_names = _decoded(tmp_path / "bus.log")
    # What the host sent (targets) and what it received from the hand (sensors), both logged.
    assert any(n.startswith("Targets") for n in host_names), host_names
    assert any(n.startswith("JointSensors") for n in host_names), host_names
    assert all(b.timestamp >= a.timestamp - 0.05 for a, b in zip(host, host[1:], strict=False))
    hand_frames, hand_names = _decoded(tmp_path / "hand.asc")
    assert {"Sync", "JointSensors0"} <= hand_names
    assert any(not m.is_rx for m in hand_frames) and any(m.is_rx for m in hand_frames)
    bus_frames, bus_names = _decoded(tmp_path / "server.blf")
    assert host_names <= bus_names  # the server sees every frame of the bus
    assert len(bus_frames) >= len(host)


def test_a_log_replays_into_a_decoder_bus(tmp_path):
    """can_log on an in-process bus; the log sent again onto a bus a decoder listens on."""
    db = load_dbc()
    targets = db.get_message_by_name("Targets0")
    host = can.Bus(interface="virtual", channel="replay-test")
    hand = can.Bus(interface="virtual", channel="replay-test")
    first = targets.signals[0].name
    zeros = dict.fromkeys((s.name for s in targets.signals), 0)
    frames = [
        can.Message(arbitration_id=targets.frame_id, data=targets.encode(zeros | {first: i % 4}), is_extended_id=False)
        for i in range(20)
    ]
    try:
        with can_log(tmp_path / "host.asc", host) as log:
            for msg in frames:
                host.send(msg)
            echo = hand.recv(1.0)
            hand.send(can.Message(arbitration_id=0x100, data=bytes(8), is_extended_id=False))
            assert host.recv(1.0) is not None
        assert log.frames == 21 and echo is not None
        logged = list(read_log(tmp_path / "host.asc"))
        assert [m.data for m in logged if not m.is_rx] == [m.data for m in frames]
        while hand.recv(0) is not None:
            pass
        assert replay(tmp_path / "host.asc", host, realtime=False) == 20  # the sent frames only
        got = [hand.recv(1.0) for _ in frames]
        assert [db.decode_message(m.arbitration_id, m.data) for m in got] == [
            db.decode_message(f.arbitration_id, f.data) for f in frames
        ]
        assert "send" not in vars(host) and "recv" not in vars(host)  # the bus is itself again
    finally:
        host.shutdown()
        hand.shutdown()


@pytest.mark.slow
@pytest.mark.parametrize("name", ["bus.xyz", "missing/bus.log"])
def test_a_bad_log_file_is_refused_before_anything_opens(tmp_path, name):
    result = subprocess.run(
        [str(HANDIO), "vcan-server", "--port", "0", "--can-log", name],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert result.returncode == 2 and "--can-log" in result.stderr
    assert "ready" not in result.stdout
