"""The MCAP recorder, its reader, resampling and CSV export (with the glove emulator)."""

from __future__ import annotations

import csv
import hashlib
import io
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from backends.cyberglove import GloveEmulator
from handio.errors import ConfigError, DeviceTimeout
from handio.interface import TactileInterface
from handio.recording.record import (
    GLOVE_TOPIC,
    McapRecorder,
    export_csv,
    read_glove_mcap,
    read_mcap,
    record,
    resample,
)
from handio.registry import register_backend
from handio.testing import eventually
from handio.types import GloveSample, TactileReading

HANDIO = str(Path(sys.executable).parent / "handio")  # the installed console script


class FakeTactile(TactileInterface):
    """Five fingertips at about 30 Hz; FF touches every other second."""

    @classmethod
    def from_url(cls, url, **overrides):
        return cls()

    def __init__(self):
        self._next = time.monotonic()
        self._mark_open()

    def _read_tactile(self, timeout):
        self._next += 1 / 30
        delay = self._next - time.monotonic()
        if timeout is not None and delay > timeout:
            raise DeviceTimeout("fake tactile: nothing yet")
        time.sleep(max(0.0, delay))
        touch = int(time.time()) % 2
        return {f: TactileReading(level=touch if f == "FF" else 0, pressure=0.5 * touch) for f in ("TH", "FF")}


register_backend("fake-tactile", f"{__name__}:FakeTactile")


def contiguous_tail(sent: list[tuple[int, ...]], recorded: np.ndarray) -> tuple[int, int]:
    """(first, last) index of the recorded rows in the emulator's log, checked contiguous."""
    rows = [tuple(int(v) for v in r) for r in recorded]
    first = sent.index(rows[0])
    assert sent[first : first + len(rows)] == rows, "recorded records are not the sent ones in order"
    return first, first + len(rows) - 1


@pytest.mark.slow
def test_record_in_process_loses_nothing(tmp_path):
    out = tmp_path / "demo.mcap"
    status = io.StringIO()
    with GloveEmulator() as emu:
        summary = record(
            f"cyberglove://{emu.port}?rate=100&timestamp=1&status=1",
            out,
            tactile_urls=["fake-tactile://"],
            duration=2.0,
            status=status,
        )
        sent = [v for _, v in emu.sent]
    rec = read_mcap(out)
    glove = rec.glove
    assert rec.complete and summary.records == len(glove.host_times) >= 190
    assert summary.lost == 0 and summary.errors == 0
    contiguous_tail(sent, glove.values)
    assert np.all(np.diff(glove.host_times) > 0)
    assert np.allclose(np.diff(glove.device_times), 0.01, atol=1e-4)
    assert glove.metadata["raw_bits"] == "8" and glove.columns[0] == "G_ThumbRotate"
    assert "/tactile/0" in rec.topics and rec.topics["/tactile/0"].columns == (
        "FF.level",
        "FF.pressure",
        "TH.level",
        "TH.pressure",
    )
    line = status.getvalue().rsplit("\r", 1)[-1]
    assert "Hz | records" in line and "lost 0" in line and "elapsed" in line


@pytest.mark.slow
def test_read_glove_mcap_uses_the_glove_clock(tmp_path):
    out = tmp_path / "g.mcap"
    with GloveEmulator() as emu:
        record(f"cyberglove://{emu.port}?rate=50&timestamp=1", out, duration=0.5)
    times, raw, names = read_glove_mcap(out)
    assert times[0] == 0 and np.allclose(np.diff(times), 0.02, atol=1e-4)
    assert raw.shape == (len(times), 22) and names[1] == "G_ThumbMPJ"


@pytest.mark.slow
def test_kill_9_leaves_a_readable_file(tmp_path):
    out = tmp_path / "killed.mcap"
    with GloveEmulator() as emu:
        url = f"cyberglove://{emu.port}?rate=100&timestamp=1"
        proc = subprocess.Popen(
            [
                HANDIO,
                "record",
                "--glove",
                url,
                "--out",
                str(out),
                "--quiet",
            ],
            stderr=subprocess.PIPE,
        )
        # 2.5 s of records streamed (the recorder's start-up takes longer on a loaded machine)
        eventually(lambda: emu.sent_count >= 250, timeout=30.0)
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait(5)
        last_sent = emu.sent_count - 1  # the emulator logs every record it wrote
        sent = [v for _, v in emu.sent]
    rec = read_mcap(out)
    assert not rec.complete
    first, last = contiguous_tail(sent, rec.glove.values)
    assert last_sent - last <= 100, f"lost {last_sent - last} records (> 1 s at 100 Hz)"
    assert len(rec.glove.host_times) >= 150


def _synthetic(tmp_path):
    path = tmp_path / "two_rates.mcap"
    rec = McapRecorder(path)
    glove = rec.add_glove(["a", "b"], raw_bits=8)
    tactile = rec.add_tactile(0)
    t0 = 1_700_000_000.0
    for i in range(101):  # 100 Hz, 1 s; a ramps 0..100
        rec.write_glove(glove, GloveSample(time=t0 + i / 100, raw=np.array([i, 7])))
    for i in range(31):  # 30 Hz; FF level 1 from i = 15
        rec.write_tactile(
            tactile,
            t0 + 0.002 + i / 30,
            {"FF": TactileReading(level=int(i >= 15), pressure=float(i))},
        )
    rec.close()
    return path, t0


def test_resample_onto_one_time_base_keeps_original_stamps(tmp_path):
    path, t0 = _synthetic(tmp_path)
    table = resample(read_mcap(path), rate=20)
    cols = {c: j for j, c in enumerate(table.columns)}
    assert table.t0 == pytest.approx(t0 + 0.002)  # the later start
    assert np.allclose(np.diff(table.times), 0.05)
    base = table.t0 + table.times
    assert np.allclose(table.values[:, cols["/glove/raw/a"]], (base - t0) * 100)  # interpolated
    level = table.values[:, cols["/tactile/0/FF.level"]]
    assert set(level) == {0.0, 1.0}  # held, never 0.5
    src = table.source_times["/tactile/0"]
    assert np.all(src <= base + 1e-9) and np.all(base - src < 1 / 30 + 1e-9)
    held = resample(read_mcap(path), rate=20, method="previous")
    assert np.all(held.values[:, cols["/glove/raw/a"]] == np.floor(held.values[:, cols["/glove/raw/a"]]))


def test_state_streams_are_the_tactile_levels_since_the_first_glove_record(tmp_path):
    """What ``handio gist state REC.mcap`` reads: ``contact.<finger>`` levels on the time axis
    of the glove's frames (s since its first record), as the sensor reported them."""
    path, t0 = _synthetic(tmp_path)
    streams = read_mcap(path).state_streams()
    assert list(streams) == ["contact.FF"]
    ff = streams["contact.FF"]
    assert ff.kind == "level"
    assert np.allclose(ff.times, 0.002 + np.arange(31) / 30, atol=1e-6)  # epoch stamps: 0.2 us steps
    assert ff.values.tolist() == [float(i >= 15) for i in range(31)]


@pytest.mark.slow
def test_export_csv_and_cli(tmp_path):
    path, _ = _synthetic(tmp_path)
    out = tmp_path / "t.csv"
    export_csv(resample(read_mcap(path), rate=10), out)
    rows = list(csv.reader(out.open()))
    assert rows[0][:3] == ["time", "/glove/raw/a", "/glove/raw/b"]
    assert "/tactile/0/source_time" in rows[0] and len(rows) == 1 + 10
    cli = tmp_path / "cli.csv"
    proc = subprocess.run(
        [HANDIO, "export", str(path), "--out", str(cli)],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert proc.returncode == 0, proc.stderr
    assert len(list(csv.reader(cli.open()))) == 1 + 100  # default: the glove's 100 Hz over 0.998 s


def test_reader_errors(tmp_path):
    with pytest.raises(ConfigError, match="does not exist"):
        read_mcap(tmp_path / "nope.mcap")
    bad = tmp_path / "bad.mcap"
    bad.write_bytes(b"not an mcap file at all")
    with pytest.raises(ConfigError, match="not an MCAP file"):
        read_mcap(bad)
    path, _ = _synthetic(tmp_path)
    with pytest.raises(ConfigError, match="topics: '/nope'"):
        resample(read_mcap(path), topics=["/nope"])
    assert GLOVE_TOPIC in read_mcap(path).topics


# -- bad recordings: one ConfigError line each, never a traceback --------------------------------
def _glove_file(path, messages, names=("a", "b"), raw_bits=8):
    """An MCAP file whose glove channel holds ``messages`` (dicts or raw JSON bytes) as given."""
    rec = McapRecorder(path)
    channel = rec.add_glove(list(names), raw_bits=raw_bits)
    for i, m in enumerate(messages):
        data = m if isinstance(m, bytes) else json.dumps(m).encode()
        rec._writer.add_message(channel_id=channel, log_time=i, publish_time=i, data=data)
    rec.close()
    return path


def _glove(t, raw):
    return {"host_time": t, "device_time": None, "seq": 0, "raw": raw, "status": None}


@pytest.mark.parametrize(
    "messages, match",
    [
        ([_glove(1.0, [1, 2]), {"host_time": 1.01, "seq": 1}], r"message 1\.raw: Field required"),
        ([_glove(1.0, [1, 2]), _glove(1.01, [1e308, 2])], r"raw value 1e\+308 outside 0\.\.255"),
        ([_glove(1.0, [1, 2]), _glove(0.5, [1, 2])], r"host_time 0\.5 s goes back \(previous 1\.0\)"),
        ([b'{"host_time": 1.0, "raw": [NaN, 2]}'], r"finite number"),
        ([b'{"host_time": Infinity, "raw": [1, 2]}'], r"finite number"),
        ([b'{"host_time": 1.0, "device_time": NaN, "raw": [1, 2]}'], r"device_time: Input should be a finite"),
        ([_glove(1.0, [1, 2]), _glove(1.01, [])], r"message 1\.raw: List should have at least 1 item"),
        ([_glove(1.0, [1, 2, 3])], r"3 values, metadata names 2 sensors"),
        ([_glove(1.0, [-1, 2])], r"outside 0\.\.255"),
        ([b"\x00\x01 not json"], r"not JSON"),
        ([b"[1, 2]"], r"message 0: Input should be"),
    ],
)
def test_a_bad_glove_message_is_refused_with_topic_and_index(tmp_path, messages, match):
    path = _glove_file(tmp_path / "bad.mcap", messages)
    with pytest.raises(ConfigError, match=match) as err:
        read_mcap(path)
    assert "bad.mcap" in str(err.value) and len(str(err.value)) < 300


def test_the_gist_reader_refuses_what_the_csv_reader_refuses(tmp_path):
    from handio.gloves import load_glove_layout
    from handio.recording.glove_files import load_glove_recording

    layout = load_glove_layout("cyberglove_22")
    names = layout.sensors
    good = [_glove(1.0 + i / 100, [100] * 22) for i in range(3)]
    path = _glove_file(tmp_path / "ok.mcap", good, names=names)
    assert load_glove_recording(path, layout).raw.shape == (3, 22)
    huge = [*good[:2], _glove(1.02, [1e308] + [100] * 21)]
    with pytest.raises(ConfigError, match="outside 0..255"):
        load_glove_recording(_glove_file(tmp_path / "huge.mcap", huge, names=names), layout)
    back = [*good[:2], _glove(0.9, [100] * 22)]
    with pytest.raises(ConfigError, match="goes back"):
        load_glove_recording(_glove_file(tmp_path / "back.mcap", back, names=names), layout)


def test_every_truncation_of_a_recording_reads_or_fails_with_one_line(tmp_path):
    path, _ = _synthetic(tmp_path)
    data = path.read_bytes()
    whole = len(read_mcap(path).glove.host_times)
    cut = tmp_path / "cut.mcap"
    for n in range(0, len(data), max(1, len(data) // 150)):
        cut.write_bytes(data[:n])
        try:
            rec = read_mcap(cut)
        except ConfigError as exc:
            assert "cut.mcap" in str(exc) and len(str(exc)) < 300
            continue
        assert not rec.complete and len(rec.glove.host_times) <= whole


def test_foreign_and_corrupt_files(tmp_path):
    from mcap.writer import CompressionType, Writer

    (tmp_path / "d.mcap").mkdir()
    with pytest.raises(ConfigError, match="is a folder"):
        read_mcap(tmp_path / "d.mcap")
    (tmp_path / "e.mcap").write_bytes(b"")
    with pytest.raises(ConfigError, match="not an MCAP file"):
        read_mcap(tmp_path / "e.mcap")
    other = tmp_path / "other.mcap"
    with other.open("wb") as f:
        w = Writer(f, compression=CompressionType.NONE)
        w.start()
        schema = w.register_schema(name="x", encoding="ros2msg", data=b"int32 a")
        channel = w.register_channel(topic="/camera/info", message_encoding="cdr", schema_id=schema)
        w.add_message(channel_id=channel, log_time=1, publish_time=1, data=b"\x00\x01\x00\x00")
        w.finish()
    with pytest.raises(ConfigError, match=r"no handio streams .* topics: \['/camera/info'\]"):
        read_mcap(other)
    path, _ = _synthetic(tmp_path)
    data = bytearray(path.read_bytes())
    data[400:440] = bytes(40)  # inside the first chunk's compressed bytes
    bad = tmp_path / "corrupt.mcap"
    bad.write_bytes(bytes(data))
    with pytest.raises(ConfigError, match="corrupt MCAP file"):
        read_mcap(bad)


def test_export_refuses_to_overwrite_its_recording_and_bad_rates(tmp_path):
    from handio.cli import main

    path, _ = _synthetic(tmp_path)
    before = hashlib.sha256(path.read_bytes()).hexdigest()
    assert main(["export", str(path), "--out", str(path)]) == 2
    assert hashlib.sha256(path.read_bytes()).hexdigest() == before
    for rate in ("1e9", "0", "-1", "nan", "inf"):
        with pytest.raises(SystemExit) as exc:
            main(["export", str(path), "--out", str(tmp_path / "x.csv"), "--rate", rate])
        assert exc.value.code == 2
    with pytest.raises(ConfigError, match="choose a lower rate"):
        resample(read_mcap(path), rate=1e9)
    for option, value in (("--duration", "-5"), ("--duration", "nan"), ("--chunk-interval", "0")):
        with pytest.raises(SystemExit):
            main(["record", "--glove", "cyberglove:///nope", "--out", str(tmp_path / "r.mcap"), option, value])
    assert main(["export", str(path), "--out", str(tmp_path / "missing" / "x.csv")]) == 2


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(flips=st.lists(st.tuples(st.integers(0, 10**6), st.integers(0, 255)), min_size=1, max_size=4))
def test_any_damaged_byte_reads_or_fails_with_one_line(tmp_path, flips):
    path = tmp_path / "flipped.mcap"
    if not (tmp_path / "two_rates.mcap").exists():
        _synthetic(tmp_path)
    data = bytearray((tmp_path / "two_rates.mcap").read_bytes())
    for where, value in flips:
        data[where % len(data)] = value
    path.write_bytes(bytes(data))
    try:
        read_mcap(path)
    except ConfigError as exc:
        assert len(str(exc)) < 300 and "\n" not in str(exc)
