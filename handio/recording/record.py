"""Recording raw glove (and tactile) samples into MCAP, and reading them back onto one time base.

**Writing.** :class:`McapRecorder` writes one MCAP file (Foxglove Studio and ``ros2 bag info``
open it) with JSON messages described by JSON schemas:

==================  ==========================  ===============================================
topic               schema                      message
==================  ==========================  ===============================================
``/glove/raw``      ``handio.GloveRaw``         ``host_time`` (s, epoch), ``device_time`` (s,
                                                the glove's clock, or null), ``seq``, ``raw``
                                                (counts, wire order), ``status`` (or null)
``/tactile/N``      ``handio.TactileRaw``       ``host_time`` and per fingertip ``level``,
                                                ``pressure`` and ``raw`` (or null)
``/recorder/stats`` ``handio.RecorderStats``    counters at every chunk boundary
==================  ==========================  ===============================================

The glove channel's metadata holds ``sensor_names`` (JSON list), ``raw_bits`` and ``url``.
Every message's log time is its host receive time, so streams of different devices share one
clock. Chunks are closed and handed to the operating system every ``chunk_interval`` seconds
(default 0.25 s), so a recorder killed with SIGKILL leaves a file whose complete chunks are
readable: it loses at most the last ``chunk_interval`` plus one chunk write. Such a file has no
summary section; :func:`read_mcap` reads it sequentially and reports ``complete=False``.

**Reading** lives in :mod:`handio.recording.read` and is re-exported here: :func:`read_mcap`
gives every topic's streams with their original time stamps; :func:`resample` puts streams of different
rates onto one uniform time base; :func:`export_csv` writes that table;
:func:`read_glove_mcap` is the shape the gist tools read.
"""

from __future__ import annotations

import io
import json
import threading
import time
from collections import deque
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from handio.errors import ConfigError
from handio.recording.read import (
    GLOVE_TOPIC,
    STATS_TOPIC,
    TACTILE_TOPIC,
    McapRecording,
    Resampled,
    Topic,
    export_csv,
    read_glove_mcap,
    read_mcap,
    resample,
)
from handio.types import GloveSample, TactileReading

__all__ = [
    "GLOVE_TOPIC",
    "STATS_TOPIC",
    "TACTILE_TOPIC",
    "McapRecorder",
    "McapRecording",
    "RecordingSummary",
    "Resampled",
    "Topic",
    "export_csv",
    "read_glove_mcap",
    "read_mcap",
    "record",
    "resample",
]

_GLOVE_SCHEMA = {
    "title": "handio.GloveRaw",
    "description": "One raw data-glove record as it came off the wire.",
    "type": "object",
    "properties": {
        "host_time": {"type": "number", "description": "host receive time, s since the epoch"},
        "device_time": {"type": ["number", "null"], "description": "the glove's own clock, s"},
        "seq": {"type": "integer", "description": "records delivered since the glove was opened"},
        "raw": {"type": "array", "items": {"type": "integer"}, "description": "raw counts"},
        "status": {"type": ["integer", "null"], "description": "status byte, if sent"},
    },
    "required": ["host_time", "raw"],
}
_TACTILE_SCHEMA = {
    "title": "handio.TactileRaw",
    "description": "Fingertip tactile readings of one device at one time.",
    "type": "object",
    "properties": {
        "host_time": {"type": "number", "description": "host receive time, s since the epoch"},
        "fingers": {
            "type": "object",
            "additionalProperties": {
                "type": "object",
                "properties": {
                    "level": {"type": "integer", "description": "contact level 0..5"},
                    "pressure": {"type": "number"},
                    "raw": {"type": ["array", "null"], "items": {"type": "number"}},
                },
            },
        },
    },
    "required": ["host_time", "fingers"],
}
_STATS_SCHEMA = {
    "title": "handio.RecorderStats",
    "type": "object",
    "properties": {
        "elapsed": {"type": "number", "description": "s since recording started"},
        "records": {"type": "integer"},
        "lost": {"type": "integer", "description": "glove records dropped or missed"},
        "errors": {"type": "integer", "description": "protocol errors and timeouts"},
    },
}


def _ns(seconds: float) -> int:
    return int(round(seconds * 1e9))


class McapRecorder:
    """An MCAP file of raw samples, written in time-bounded chunks.

    Thread-safe: a tactile reader thread and the glove loop may write at once.

    Args:
        path: the file to write (replaced if it exists).
        chunk_interval: seconds between chunk flushes; bounds what a killed recorder loses.
        compression: ``"zstd"``, ``"lz4"`` or ``"none"``.

    Raises:
        ConfigError: a bad ``chunk_interval`` or ``compression``.
    """

    def __init__(self, path: str | Path, *, chunk_interval: float = 0.25, compression: str = "zstd") -> None:
        from mcap.writer import CompressionType, Writer

        kinds = {
            "zstd": CompressionType.ZSTD,
            "lz4": CompressionType.LZ4,
            "none": CompressionType.NONE,
        }
        if compression not in kinds:
            raise ConfigError(f"compression: {compression!r}; expected one of {sorted(kinds)}")
        if not chunk_interval > 0:
            raise ConfigError(f"chunk_interval: {chunk_interval!r} s; must be > 0")
        self.path = Path(path)
        self.chunk_interval = chunk_interval
        # One user-space buffer, emptied into the OS by every Writer.flush(): once a chunk is
        # there, a SIGKILL cannot lose it.
        self._file = io.BufferedWriter(io.FileIO(self.path, "w"))
        # Chunks close on time (flush), never on size: a size limit no write can reach.
        self._writer = Writer(self._file, chunk_size=1 << 40, compression=kinds[compression])
        self._writer.start(profile="", library="handio")
        self._lock = threading.Lock()
        self._schemas: dict[str, int] = {}
        self._last_flush = time.monotonic()
        self._closed = False

    def _schema(self, schema: dict[str, Any]) -> int:
        name = schema["title"]
        if name not in self._schemas:
            self._schemas[name] = self._writer.register_schema(
                name=name, encoding="jsonschema", data=json.dumps(schema).encode()
            )
        return self._schemas[name]

    def add_channel(self, topic: str, schema: dict[str, Any], **metadata: str) -> int:
        """Register a JSON channel on ``topic`` whose messages follow ``schema``; returns its id.

        Args:
            topic: the channel's topic.
            schema: its JSON schema (registered once per ``title``).
            **metadata: the channel's metadata (strings).
        """
        with self._lock:
            return self._writer.register_channel(
                topic=topic, message_encoding="json", schema_id=self._schema(schema), metadata=metadata
            )

    def add_glove(
        self,
        sensor_names: Iterable[str],
        *,
        raw_bits: int = 8,
        url: str = "",
        topic: str = GLOVE_TOPIC,
    ) -> int:
        """Register the glove channel; returns its id."""
        return self.add_channel(
            topic, _GLOVE_SCHEMA, sensor_names=json.dumps(list(sensor_names)), raw_bits=str(raw_bits), url=url
        )

    def add_tactile(self, index: int, *, url: str = "") -> int:
        """Register tactile channel ``/tactile/<index>``; returns its id."""
        return self.add_channel(TACTILE_TOPIC.format(index=index), _TACTILE_SCHEMA, url=url)

    def add_stats(self) -> int:
        """Register the recorder statistics channel; returns its id."""
        return self.add_channel(STATS_TOPIC, _STATS_SCHEMA)

    def write(self, channel: int, host_time: float, message: dict[str, Any], sequence: int = 0) -> None:
        """Add one message stamped ``host_time`` (s since the epoch); flush a due chunk."""
        data = json.dumps(message, separators=(",", ":")).encode()
        stamp = _ns(host_time)
        with self._lock:
            self._writer.add_message(
                channel_id=channel, log_time=stamp, publish_time=stamp, data=data, sequence=sequence
            )
            now = time.monotonic()
            if now - self._last_flush >= self.chunk_interval:
                self._writer.flush()
                self._last_flush = now

    def write_glove(self, channel: int, sample: GloveSample) -> None:
        """Add one glove sample (its ``device_time``/``seq`` where the backend gives them)."""
        seq = int(getattr(sample, "seq", 0))
        device_time = getattr(sample, "device_time", None)
        self.write(
            channel,
            sample.time,
            {
                "host_time": sample.time,
                "device_time": device_time,
                "seq": seq,
                "raw": [int(v) for v in sample.raw],
                "status": sample.status,
            },
            sequence=seq % (1 << 32),
        )

    def write_tactile(self, channel: int, host_time: float, readings: dict[str, TactileReading]) -> None:
        """Add one set of fingertip readings."""
        fingers = {
            name: {
                "level": int(r.level),
                "pressure": float(r.pressure),
                "raw": None if r.raw is None else [float(v) for v in np.asarray(r.raw).ravel()],
            }
            for name, r in readings.items()
        }
        self.write(channel, host_time, {"host_time": host_time, "fingers": fingers})

    def close(self) -> None:
        """Write the summary and close the file. Safe to repeat."""
        with self._lock:
            if self._closed:
                return
            self._closed = True
            self._writer.finish()
            self._file.close()


# -- the recording loop -----------------------------------------------------------------------
@dataclass(frozen=True)
class RecordingSummary:
    """What one recording did.

    Attributes:
        path: the MCAP file.
        records: glove records written.
        lost: glove records dropped or missed, as the backend counts them (``stats.lost``;
            0 for a backend without statistics).
        errors: glove protocol errors (``e g``, ``e s``) and read timeouts.
        tactile: tactile readings written, all devices.
        elapsed: s from the first read to the end.
        stalls: times the glove sent nothing for more than ``STALL_S`` while recording.
        files: the files written (the segments of a split recording, else ``[path]``).
    """

    path: Path
    records: int
    lost: int
    errors: int
    tactile: int
    elapsed: float
    stalls: int = 0
    files: tuple[Path, ...] = ()

    @property
    def rate(self) -> float:
        """Mean glove rate, Hz."""
        return self.records / self.elapsed if self.elapsed > 0 else 0.0


def _status_line(rate: float, summary: RecordingSummary) -> str:
    line = (
        f"glove {rate:6.1f} Hz | records {summary.records} | lost {summary.lost} | "
        f"errors {summary.errors} | elapsed {summary.elapsed:7.1f} s"
    )
    if summary.tactile:
        line += f" | tactile {summary.tactile}"
    return line


STALL_S = 1.0
"""Seconds without a glove record after which :func:`record` reports the glove as stalled."""


def _window_rate(times: deque[float], now: float) -> float | None:
    """Records per second over the last second of receive times; None before 0.2 s of them.

    Counted from the first record in the window (not from the start of recording): one record
    right after the start is not a rate of thousands.
    """
    if len(times) < 2 or now - times[0] < 0.2:
        return None
    return (len(times) - 1) / (now - times[0])


def record(
    glove_url: str,
    out: str | Path,
    *,
    tactile_urls: Iterable[str] = (),
    duration: float | None = None,
    chunk_interval: float = 0.25,
    status: Any = None,
    status_interval: float = 0.5,
    stop: threading.Event | None = None,
    read_timeout: float = 0.5,
    split: float | None = None,
    warn: Any = None,
) -> RecordingSummary:
    r"""Record a glove (and tactile devices) into an MCAP file until ``duration`` or ``stop``.

    Args:
        glove_url: a glove backend URL (``cyberglove:///dev/ttyUSB0?rate=100``).
        out: the MCAP file to write.
        tactile_urls: tactile backend URLs, each read by its own thread.
        duration: seconds to record; None: until ``stop`` is set.
        chunk_interval: seconds between chunk flushes (bounds the loss of a killed recorder).
        status: a text stream for the live status line (``\\r``-updated), or None.
        status_interval: seconds between status updates.
        stop: an event that ends the recording (a signal handler sets it).
        read_timeout: seconds one glove read waits before it counts as a timeout.
        split: seconds per segment: write ``out`` as segments ``<stem>.000.mcap`` ... (see
            :mod:`handio.recording.segments`), each closed whole when the next begins; None:
            one file.
        warn: a text stream for warnings (the glove stalled, and back), or None: ``status``.

    Raises:
        HandIOError: the glove or a tactile device failed to open or failed for good (for
            example its port vanished and did not come back); the file is closed properly
            first and keeps what was recorded.
    """
    from handio.errors import DeviceTimeout, HandIOError, ProtocolError
    from handio.registry import open_glove, open_tactile

    stop = stop or threading.Event()
    urls = list(tactile_urls)
    glove = open_glove(glove_url)
    tactiles = []
    recorder: Any
    if split is None:
        recorder = McapRecorder(out, chunk_interval=chunk_interval)
    else:
        from handio.recording.segments import SegmentedRecorder

        recorder = SegmentedRecorder(out, split, lambda path: McapRecorder(path, chunk_interval=chunk_interval))
    warn = status if warn is None else warn
    failure: list[BaseException] = []
    tactile_count = [0]
    threads: list[threading.Thread] = []
    try:
        for url in urls:
            tactiles.append(open_tactile(url))
        glove_channel = recorder.add_glove(
            glove.sensor_names, raw_bits=int(getattr(glove, "raw_bits", 8)), url=glove_url
        )
        stats_channel = recorder.add_stats()

        def read_tactile(index: int, device: Any, channel: int) -> None:
            while not stop.is_set():
                try:
                    readings = device.read_tactile(timeout=read_timeout)
                except DeviceTimeout:
                    continue
                except HandIOError as exc:
                    failure.append(exc)
                    stop.set()
                    return
                recorder.write_tactile(channel, time.time(), readings)
                tactile_count[0] += 1

        for i, (url, device) in enumerate(zip(urls, tactiles, strict=True)):
            channel = recorder.add_tactile(i, url=url)
            thread = threading.Thread(
                target=read_tactile,
                args=(i, device, channel),
                name=f"record-tactile-{i}",
                daemon=True,
            )
            threads.append(thread)
            thread.start()

        start = time.monotonic()
        recent: deque[float] = deque()  # receive times of the last second's records
        records = errors = stalls = 0
        next_status = start + status_interval
        next_stats = start + 1.0
        last_record = start
        stalled = False

        def summary_now() -> RecordingSummary:
            stats = getattr(glove, "stats", None)
            lost = int(stats.lost) if stats is not None else 0
            files = tuple(getattr(recorder, "paths", [Path(out)]))
            return RecordingSummary(
                Path(out),
                records,
                lost,
                errors,
                tactile_count[0],
                time.monotonic() - start,
                stalls,
                files,
            )

        def say(line: str) -> None:
            if warn is not None:
                warn.write(f"\n{line}\n")
                warn.flush()

        while not stop.is_set() and (duration is None or time.monotonic() - start < duration):
            try:
                sample = glove.read(timeout=min(read_timeout, STALL_S / 2))
            except (DeviceTimeout, ProtocolError):
                errors += 1
                quiet = time.monotonic() - last_record
                if not stalled and quiet > STALL_S:
                    stalled = True
                    stalls += 1
                    say(
                        f"handio record: WARNING: the glove sent nothing for {quiet:.1f} s "
                        f"(after {records} records); still recording, waiting for it"
                    )
                continue
            recorder.write_glove(glove_channel, sample)
            records += 1
            now = time.monotonic()
            if stalled:
                stalled = False
                say(f"handio record: the glove streams again after {now - last_record:.1f} s")
            last_record = now
            recent.append(now)
            if now >= next_stats:
                s = summary_now()
                recorder.write(
                    stats_channel,
                    time.time(),
                    {
                        "elapsed": s.elapsed,
                        "records": s.records,
                        "lost": s.lost,
                        "errors": s.errors,
                    },
                )
                next_stats = now + 1.0
            while now - recent[0] > 1.0:
                recent.popleft()
            rate = _window_rate(recent, now)
            if status is not None and now >= next_status and rate is not None:
                status.write("\r" + _status_line(rate, summary_now()))
                status.flush()
                next_status = now + status_interval
        result = summary_now()
        if status is not None:
            status.write("\r" + _status_line(result.rate, result) + "\n")
            status.flush()
    finally:
        stop.set()
        for thread in threads:
            thread.join(timeout=2 * read_timeout + 1.0)
        recorder.close()
        glove.close()
        for device in tactiles:
            device.close()
    if failure:
        raise failure[0]
    return result
