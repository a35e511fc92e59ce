"""The driver against the emulator over a real pseudo-terminal, with real pyserial."""

from __future__ import annotations

import json
import re
import subprocess
import sys
import textwrap
import threading
from pathlib import Path

import numpy as np
import pytest

from backends.cyberglove import CyberGlove, FrameSource, GloveEmulator
from handio.errors import (
    ConfigError,
    DeviceTimeout,
    HandInitializationError,
    HandOperationError,
    ProtocolError,
)
from handio.registry import open_glove
from handio.testing import eventually

HANDIO = str(Path(sys.executable).parent / "handio")  # the installed console script


@pytest.fixture
def emulator():
    with GloveEmulator() as emu:
        yield emu


def sent_values(emu: GloveEmulator) -> list[tuple[int, ...]]:
    return [v for _, v in emu.sent]


def raw(sample) -> tuple[int, ...]:
    return tuple(int(v) for v in sample.raw)


# Reads within which an injected fault must show: the records the glove wrote before the fault
# (more on a loaded machine, where the reader lags) come first.
READ_BOUND = 200


@pytest.mark.slow
def test_ii_stream_reads_the_values_sent(emulator):
    with CyberGlove(emulator.port, rate=100, timestamp=True, status=True) as glove:
        samples = [glove.read(1.0) for _ in range(30)]
        assert glove.sensor_names[0] == "G_ThumbRotate" and len(glove.sensor_names) == 22
        assert glove.rate == pytest.approx(100.0)
        stats = glove.stats
    assert [raw(s) for s in samples] == sent_values(emulator)[:30]
    assert [s.seq for s in samples] == list(range(30))
    times = np.array([s.time for s in samples])
    assert np.all(np.diff(times) > 0)
    device = np.diff([s.device_time for s in samples])
    assert np.allclose(device, 0.01, atol=1e-4)  # 100 Hz on the glove's own clock
    assert samples[0].status & 0x85 == 0x85  # bit 7, glove in, LED on
    assert stats.records == 30 and stats.lost == 0 and stats.clocked


def test_ii_poll_mode(emulator):
    with CyberGlove(emulator.port, poll=True) as glove:
        samples = [glove.read(1.0) for _ in range(5)]
    assert emulator.streaming is None
    assert [raw(s) for s in samples] == sent_values(emulator)


def test_18_sensor_glove_is_detected():
    with GloveEmulator(sensors=18) as emu, CyberGlove(emu.port) as glove:
        sample = glove.read(1.0)
        assert len(glove.sensor_names) == 18 and "G_IndexDIJ" not in glove.sensor_names
        assert raw(sample) == sent_values(emu)[0]


def test_sensor_count_mismatch_is_an_init_error():
    with GloveEmulator(sensors=18) as emu:
        with pytest.raises(HandInitializationError, match=r"sensors=22 requested.*\?S = 18"):
            CyberGlove(emu.port, sensors=22)


@pytest.mark.slow
def test_iii_stream_reads_the_values_sent(emulator):
    with CyberGlove(emulator.port, mode="iii", rate=60) as glove:
        samples = [glove.read(1.0) for _ in range(20)]
        assert glove.raw_bits == 12 and glove.rate == 60
        stats = glove.stats
    sent = sent_values(emulator)
    assert [raw(s) for s in samples] == sent[:20]
    assert max(max(v) for v in sent) <= 4094
    assert np.allclose(np.diff([s.device_time for s in samples]), 1 / 60)
    assert stats.lost == 0


def test_iii_rate_must_be_reachable():
    with pytest.raises(ConfigError, match=r"rate=100 .*CyberGlove III rates"):
        CyberGlove("/dev/null", mode="iii", rate=100)


def test_open_glove_by_url(emulator):
    with open_glove(f"cyberglove://{emulator.port}?sensors=22&rate=50&status=1") as glove:
        assert isinstance(glove, CyberGlove) and glove.status and glove.rate == pytest.approx(50)
        glove.read(1.0)


def test_url_option_errors():
    with pytest.raises(ConfigError, match=r"unknown option\(s\) \['sensor'\]"):
        open_glove("cyberglove:///dev/ttyUSB0?sensor=22")
    with pytest.raises(ConfigError, match=r"option sensors='x'"):
        open_glove("cyberglove:///dev/ttyUSB0?sensors=x")


@pytest.mark.slow
def test_garbage_and_misaligned_records_resync_and_count(emulator):
    with CyberGlove(emulator.port, rate=100, timestamp=True, status=True) as glove:
        glove.read(1.0)
        first = emulator.next_record + 10  # past the records written meanwhile (0.1 s at 100 Hz)
        for i, fault in enumerate(("garbage", "insert_byte", "drop_byte", "garbage_burst", "truncate")):
            emulator.inject(fault, at=first + 3 * i)  # good records in between keep the faults apart

        def all_five_resynced() -> bool:
            glove.read(1.0)
            return glove.stats.resyncs >= 5

        assert eventually(all_five_resynced, timeout=5.0)
        samples = [glove.read(1.0) for _ in range(5)]
        stats = glove.stats
    sent = set(sent_values(emulator))
    assert all(raw(s) in sent for s in samples)
    assert stats.garbage_bytes == 208 and stats.resyncs == 5
    assert stats.dropped == 3  # inserted, dropped, truncated
    assert stats.missed == 3  # the glove's clock agrees


def test_a_fault_at_a_record_written_or_taken_is_refused(emulator):
    with CyberGlove(emulator.port, rate=100) as glove:
        glove.read(1.0)
        with pytest.raises(ValueError, match=r"at: record 0 is already written \(next is \d+\)"):
            emulator.inject("garbage", at=0)
        emulator.inject("noise", at=1000)
        with pytest.raises(ValueError, match=r"at: record 1000 already takes fault 'noise'"):
            emulator.inject("garbage", count=2, at=999)


@pytest.mark.slow
def test_split_writes_lose_nothing():
    with GloveEmulator(split_writes=True) as emu, CyberGlove(emu.port, rate=100) as glove:
        samples = [glove.read(1.0) for _ in range(40)]
        assert glove.stats.garbage_bytes == glove.stats.dropped == 0
    assert [raw(s) for s in samples] == sent_values(emu)[:40]


@pytest.mark.slow
def test_truncated_record_at_stream_end_times_out_and_counts(emulator):
    with CyberGlove(emulator.port, rate=100) as glove:
        glove.read(1.0)
        emulator.inject("truncate_end")
        with pytest.raises(DeviceTimeout, match="no record within 0.3 s"):
            for _ in range(READ_BOUND):
                glove.read(0.3)
        assert glove.stats.dropped == 1


def test_error_g_raises_protocol_error_and_glove_goes_on(emulator):
    with CyberGlove(emulator.port, rate=100, status=True) as glove:
        glove.read(1.0)
        emulator.inject("error_g")
        with pytest.raises(ProtocolError, match="glove not plugged into the interface unit"):
            for _ in range(READ_BOUND):
                glove.read(1.0)
        emulator.inject("error_s")
        with pytest.raises(ProtocolError, match="sampling period too short"):
            for _ in range(READ_BOUND):
                glove.read(1.0)
        glove.read(1.0)
        assert glove.stats.errors == 2


def test_iii_faults(emulator):
    with CyberGlove(emulator.port, mode="iii") as glove:
        glove.read(1.0)
        for fault in ("noise", "over_range", "zero", "truncate", "insert_byte"):
            emulator.inject(fault)
        samples = []

        def all_four_dropped() -> bool:
            samples.append(glove.read(1.0))
            return glove.stats.dropped >= 4

        assert eventually(all_four_dropped, timeout=5.0)
        samples += [glove.read(1.0) for _ in range(5)]
        stats = glove.stats
    assert all(raw(s) in set(sent_values(emulator)) for s in samples)
    assert stats.dropped == 4 and stats.missed == 4


@pytest.mark.slow
def test_vanished_port_reconnects_when_it_comes_back(tmp_path):
    with GloveEmulator(link=tmp_path / "glove") as emu:
        with CyberGlove(emu.port, rate=100, reconnect_interval=0.2) as glove:
            glove.read(1.0)
            emu.vanish(replug_after=0.3)
            samples = [glove.read(1.0) for _ in range(5)]
            assert glove.stats.reconnects == 1
        assert raw(samples[-1]) in set(sent_values(emu))


def test_vanished_port_ends_in_a_clear_error(emulator):
    glove = CyberGlove(emulator.port, rate=100, reconnect=2, reconnect_interval=0.1)
    glove.read(1.0)
    emulator.vanish()
    errors: list[Exception] = []

    def read_until_the_error() -> None:
        try:
            for _ in range(10):
                glove.read(1.0)
        except Exception as exc:
            errors.append(exc)

    threading.Thread(target=read_until_the_error, daemon=True).start()
    # Two 0.1 s attempts, not ten 1 s read timeouts: the error comes well before the reads run out.
    assert eventually(lambda: bool(errors), timeout=5.0), "no error within 5 s of the port vanishing"
    assert isinstance(errors[0], HandOperationError), errors[0]
    assert re.search(r"port vanished .*2 reconnect attempt\(s\)", str(errors[0])), errors[0]
    glove.close()
    with pytest.raises(HandOperationError, match="after close"):
        glove.read(0.1)


def test_no_device_at_open():
    with pytest.raises(HandInitializationError, match="cannot open port '/nonexistent/tty'"):
        CyberGlove("/nonexistent/tty")


@pytest.mark.slow
def test_silent_glove_at_open(emulator):
    emulator.set_state("silence")
    with pytest.raises(HandInitializationError, match=r"no answer to '\?G'.*switched on"):
        CyberGlove(emulator.port, init_timeout=0.3)


def test_glove_unplugged_from_interface_unit(emulator):
    emulator.set_state("unplugged")
    with pytest.raises(HandInitializationError, match=r"\?G = 01, expected 03"):
        CyberGlove(emulator.port)


def test_stream_already_running_and_leftovers_at_open():
    with GloveEmulator(stream_at_open=True) as emu:
        assert eventually(lambda: emu.sent_count >= 10)  # records pile up in the pty before the driver opens it
        with CyberGlove(emu.port, rate=100) as glove:
            first = glove.read(1.0)
            assert glove.stats.garbage_bytes == 0 and glove.stats.dropped == 0
        assert raw(first) in set(sent_values(emu))


def test_silence_while_streaming_is_a_timeout(emulator):
    with CyberGlove(emulator.port, rate=100) as glove:
        glove.read(1.0)
        emulator.set_state("silence")
        with pytest.raises(DeviceTimeout):
            for _ in range(5):
                glove.read(0.2)


@pytest.mark.slow
def test_led_toggle_is_passed_through():
    with GloveEmulator() as emu, CyberGlove(emu.port, rate=100, status=True) as glove:
        emu.set_state("led_toggle")
        leds = {glove.read(1.0).status & 0x04 for _ in range(30)}
    assert leds == {0, 4}


def test_emulator_replays_a_synthetic_demo():
    from gist.synth import generate

    demo = generate("screw_cap", seed=1)[0]
    source = FrameSource.from_counts(demo.raw, demo.sensor_names, demo.raw_bits, "screw_cap")
    with GloveEmulator(source=source) as emu, CyberGlove(emu.port, rate=100) as glove:
        samples = [glove.read(1.0) for _ in range(10)]
    assert np.array_equal(np.array([s.raw for s in samples]), demo.raw[:10].astype(int))


def test_emulator_unknown_command_and_queries(emulator):
    import serial

    with serial.Serial(emulator.port, 115200, timeout=0.5) as port:
        port.write(b"Z")
        assert port.read(6) == b" e?\r\n\x00"
        port.write(b"?i")
        assert b"CyberGlove" in port.read_until(b"\x00")
        port.write(b"\r\n?S")
        assert port.read(4) == b"?S\x16\x00"
        port.write(b"L\x00")
        assert port.read(2) == b"L\x00"
        port.write(b"^c")
        assert port.read(2) == b"\x03\x00"


@pytest.mark.slow
def test_emulator_cli_serves_a_glove(tmp_path):
    link = tmp_path / "glove"
    proc = subprocess.Popen(
        [HANDIO, "glove-emulator", "--link", str(link), "--duration", "5", "--fault", "garbage@5"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        assert proc.stdout.readline().strip() == str(link)
        with CyberGlove(str(link), rate=100) as glove:
            [glove.read(1.0) for _ in range(10)]
            assert glove.stats.garbage_bytes == 8
    finally:
        proc.terminate()
        proc.wait(5)


@pytest.mark.slow
def test_emulator_cli_refuses_two_faults_on_one_record():
    done = subprocess.run(
        [HANDIO, "glove-emulator", "--duration", "1", "--fault", "noise@5", "--fault", "garbage@5"],
        capture_output=True,
        text=True,
        timeout=30,
    )
    assert done.returncode != 0
    assert "--fault noise@5: at: record 5 already takes fault 'garbage'" in done.stderr


OAI_CLIENT = textwrap.dedent(
    """
    import contextlib, io, json, sys
    import serial
    import cyberglove.driver as oai

    port, n = sys.argv[1], int(sys.argv[2])

    def find_port(timeout=None):
        # The Serial the original builds, on our port instead of an FTDI search.
        return serial.Serial(port, timeout=timeout, write_timeout=None,
                             inter_byte_timeout=None, baudrate=115200, exclusive=True)

    oai.find_port = find_port
    with contextlib.redirect_stdout(io.StringIO()):
        glove = oai.CyberGlove()
        packets = [list(glove.read(timeout=5)) for _ in range(n)]
    sys.stdout.write(json.dumps(packets) + "\\n")
    """
)


@pytest.mark.slow
@pytest.mark.parametrize("stream_at_open", [False, True])
def test_openai_reader_decodes_the_iii_stream(tmp_path, stream_at_open):
    pytest.importorskip("cyberglove.driver")
    script = tmp_path / "oai_client.py"
    script.write_text(OAI_CLIENT)
    with GloveEmulator(stream_at_open=stream_at_open, glove3=True) as emu:
        proc = subprocess.run(
            [sys.executable, str(script), emu.port, "20"],
            capture_output=True,
            text=True,
            timeout=30,
        )
        assert proc.returncode == 0, proc.stderr
        assert emu.streaming == "1S"
        sent = sent_values(emu)
    packets = [tuple(p) for p in json.loads(proc.stdout.strip().splitlines()[-1])]
    positions = [sent.index(p) for p in packets]  # every packet is a record sent, in order
    assert positions == sorted(positions) and len(set(positions)) == 20
