"""Split recordings (issue 30, part 5): after SIGKILL every segment but the last opens with
``mcap``'s standard reader, the last one yields its records to its non-seeking reader in file
order, ``--repair`` makes it whole, and handio reads the segments as one recording. Also the
recorder's view of the glove (part 6): a stall is reported and ends in exit 3, the first status
line shows a sane rate, and the emulator stops cleanly on SIGTERM."""

from __future__ import annotations

import io
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest
from mcap.exceptions import EndOfFile
from mcap.reader import NonSeekingReader, make_reader

from backends.cyberglove import GloveEmulator
from handio.errors import ConfigError
from handio.recording.record import McapRecorder, read_glove_mcap, read_mcap, record
from handio.recording.segments import SegmentedRecorder, repair, segment_path, segments_of
from handio.testing import eventually
from handio.types import GloveSample

HANDIO = str(Path(sys.executable).parent / "handio")
RATE = 100


def _standard_count(path: Path) -> int:
    """Messages in a file as ``mcap``'s standard reader sees them (summary and footer needed)."""
    with path.open("rb") as f:
        reader = make_reader(f, validate_crcs=True)
        count = reader.get_summary().statistics.message_count
        assert sum(1 for _ in reader.iter_messages()) == count
        return count


def _file_order(path: Path) -> list[int]:
    """Log times (ns) of the glove messages ``mcap``'s non-seeking reader yields in file order,
    up to where the file is cut."""
    times = []
    with path.open("rb") as f:
        try:
            for _, channel, message in NonSeekingReader(f, validate_crcs=True).iter_messages(log_time_order=False):
                if channel.topic == "/glove/raw":
                    times.append(message.log_time)
        except EndOfFile:
            pass  # the cut end: everything before it was yielded
    return times


@pytest.mark.slow
def test_sigkill_leaves_segments_that_mcap_tools_open_and_repair_closes_the_last(tmp_path):
    out = tmp_path / "demo.mcap"
    with GloveEmulator() as emu:
        url = f"cyberglove://{emu.port}?rate={RATE}&timestamp=1"
        proc = subprocess.Popen(
            [HANDIO, "record", "--glove", url, "--out", str(out), "--split", "1s", "--quiet"],
            stderr=subprocess.PIPE,
        )
        eventually(lambda: len(segments_of(out)) >= 4, timeout=60)  # 3 closed, 1 being written
        eventually(lambda: emu.sent_count % RATE > 40, timeout=5)  # well inside the last one
        os.kill(proc.pid, signal.SIGKILL)
        killed_at = time.time()
        proc.wait(5)
        sent = [v for _, v in emu.sent]
    segments = segments_of(out)
    assert not out.exists() and segments[0] == segment_path(out, 0) == tmp_path / "demo.000.mcap"
    for path in segments[:-1]:
        assert _standard_count(path) >= RATE  # a closed segment: summary and footer
    with pytest.raises(Exception):  # noqa: B017, PT011 - the cut one has no footer
        _standard_count(segments[-1])
    last = _file_order(segments[-1])
    assert last, "the cut segment yields nothing in file order"
    # handio reads all of it as one recording: the records the glove sent, in order, none lost
    # between segments, and at most 0.5 s lost at the end.
    rec = read_mcap(out)
    assert not rec.complete
    rows = [tuple(int(v) for v in r) for r in rec.glove.values]
    first = sent.index(rows[0])
    assert sent[first : first + len(rows)] == rows
    lost_records = len(sent) - (first + len(rows))
    lost_s = killed_at - rec.glove.host_times[-1]
    assert lost_s <= 0.5 and lost_records <= 0.5 * RATE, (lost_s, lost_records)
    assert rec.glove.host_times[-1] == pytest.approx(last[-1] / 1e9)
    # --repair: the cut segment gets its summary and footer, the original kept beside it.
    done = subprocess.run([HANDIO, "record", "--repair", str(out)], capture_output=True, text=True, timeout=60)
    assert done.returncode == 0, done.stderr
    assert _standard_count(segments[-1]) >= len(last)
    assert (segments[-1].with_name(segments[-1].name + ".bak")).is_file()
    again = read_mcap(out)
    assert again.complete and np.array_equal(again.glove.values, rec.glove.values)
    assert read_glove_mcap(out)[1].shape == rec.glove.values.shape  # gist extract's reader


def _segmented(tmp_path, seconds: float = 3.5, split: float = 1.0) -> Path:
    out = tmp_path / "s.mcap"
    rec = SegmentedRecorder(out, split, lambda p: McapRecorder(p))
    glove = rec.add_glove(["a", "b"], raw_bits=8)
    t0 = 1_700_000_000.0
    for i in range(int(seconds * 100)):
        rec.write_glove(glove, GloveSample(time=t0 + i / 100, raw=np.array([i % 256, 7])))
    rec.close()
    return out


def test_segments_are_standalone_files_read_back_as_one(tmp_path):
    out = _segmented(tmp_path)
    segments = segments_of(out)
    assert [p.name for p in segments] == ["s.000.mcap", "s.001.mcap", "s.002.mcap", "s.003.mcap"]
    assert [_standard_count(p) for p in segments] == [100, 100, 100, 50]
    for path in segments:  # JSON Schema encoding: what Foxglove plots without configuration
        with path.open("rb") as f:
            summary = make_reader(f).get_summary()
        assert {s.encoding for s in summary.schemas.values()} == {"jsonschema"}
        assert [c.topic for c in summary.channels.values()] == ["/glove/raw"]
    rec = read_mcap(out)
    assert rec.complete and len(rec.glove.host_times) == 350
    assert np.all(np.diff(rec.glove.host_times) > 0)
    assert repair(out) is None  # whole already: nothing rewritten


def test_a_missing_middle_segment_is_refused_by_name(tmp_path):
    out = _segmented(tmp_path)
    segment_path(out, 1).unlink()
    with pytest.raises(ConfigError, match=r"s\.001\.mcap is missing"):
        read_mcap(out)


@pytest.mark.parametrize("cut", [0, 3, 8, 20, 40])
def test_a_segment_cut_before_its_first_chunk_is_skipped(tmp_path, cut):
    """Killed just after a rotation: the new segment is empty or holds part of its header."""
    out = _segmented(tmp_path, seconds=2.0)
    data = segment_path(out, 1).read_bytes()
    segment_path(out, 2).write_bytes(data[:cut])
    rec = read_mcap(out)
    assert not rec.complete and len(rec.glove.host_times) == 200
    assert repair(out) == (segment_path(out, 2), 0)  # moved aside: it held nothing
    assert segments_of(out)[-1] == segment_path(out, 1) and read_mcap(out).complete


def test_repair_keeps_the_original_and_refuses_to_overwrite_a_backup(tmp_path):
    out = _segmented(tmp_path, seconds=2.5)
    last = segment_path(out, 2)
    data = last.read_bytes()
    last.write_bytes(data[: len(data) // 2 + 200])
    cut = last.read_bytes()
    before = len(read_mcap(out).glove.host_times)
    path, count = repair(out)
    assert path == last and count == before - 200
    assert last.with_name("s.002.mcap.bak").read_bytes() == cut
    assert read_mcap(out).complete and len(read_mcap(out).glove.host_times) == before
    last.write_bytes(cut)
    with pytest.raises(ConfigError, match=r"\.bak exists"):
        repair(last)
    assert last.read_bytes() == cut


@pytest.mark.slow
def test_a_glove_that_stalls_is_reported_and_the_recording_goes_on(tmp_path):
    out = tmp_path / "stall.mcap"
    warn = io.StringIO()
    with GloveEmulator() as emu:

        def stall() -> None:
            eventually(lambda: emu.sent_count > 50, timeout=30)
            emu.set_state("silence")
            eventually(lambda: "sent nothing" in warn.getvalue(), timeout=30)
            emu.set_state("silence", on=False)

        thread = threading.Thread(target=stall, daemon=True)
        thread.start()
        # Polled (G per record): a glove switched off and on again answers again.
        summary = record(f"cyberglove://{emu.port}?poll=1", out, duration=4.0, warn=warn)
        thread.join(5)
    assert summary.stalls == 1, warn.getvalue()
    assert "WARNING: the glove sent nothing for 1." in warn.getvalue()
    assert "streams again" in warn.getvalue()
    times = read_mcap(out).glove.host_times
    assert np.max(np.diff(times)) > 1.0 and times[-1] - times[0] > 2.0  # it came back, recorded


@pytest.mark.slow
def test_the_first_status_line_shows_the_glove_rate(tmp_path):
    status = io.StringIO()
    with GloveEmulator() as emu:
        record(f"cyberglove://{emu.port}?rate=50", tmp_path / "r.mcap", duration=1.5, status=status)
    first = status.getvalue().split("\r")[1]
    rate = float(first.split("glove")[1].split("Hz")[0])
    assert 35 <= rate <= 65, first


@pytest.mark.slow
def test_record_cli_exits_3_after_a_stall(tmp_path):
    out = tmp_path / "cli.mcap"
    with GloveEmulator() as emu:
        proc = subprocess.Popen(
            [
                HANDIO,
                "record",
                "--glove",
                f"cyberglove://{emu.port}?rate=50",
                "--out",
                str(out),
                "--duration",
                "4",
                "--quiet",
            ],
            stderr=subprocess.PIPE,
            text=True,
        )
        eventually(lambda: emu.sent_count > 25, timeout=60)
        emu.set_state("silence")  # switched off for the rest of the 4 s
        _, err = proc.communicate(timeout=60)
    assert proc.returncode == 3, err
    assert "sent nothing for" in err and "exit status 3" in err


@pytest.mark.slow
def test_the_emulator_stops_on_sigterm_with_its_summary_and_removes_its_link(tmp_path):
    link = tmp_path / "glove"
    proc = subprocess.Popen(
        [HANDIO, "glove-emulator", "--stream-at-open", "--link", str(link)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    assert proc.stdout.readline().strip() == str(link)
    assert link.is_symlink()
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=30)
    assert proc.returncode == 0, err
    assert "sent " in err and "records (SIGTERM)" in err
    assert not os.path.lexists(link)


@pytest.mark.slow
def test_a_split_recording_refuses_the_name_of_an_earlier_one(tmp_path):
    """New segments would be read together with the old ones that they did not replace."""
    out = _segmented(tmp_path)
    before = {p.name: p.read_bytes() for p in tmp_path.iterdir()}
    done = subprocess.run(
        [HANDIO, "record", "--glove", "cyberglove:///dev/null", "--out", str(out), "--split", "1s"],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert done.returncode == 2 and "s.000.mcap exists" in done.stderr, done.stderr
    assert {p.name: p.read_bytes() for p in tmp_path.iterdir()} == before
