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
(default 0.5 s), so a recorder killed with SIGKILL leaves a file whose complete chunks are
readable: it loses at most the last ``chunk_interval`` plus one chunk write. Such a file has no
summary section; :func:`read_mcap` reads it sequentially and reports ``complete=False``.

**Reading.** :func:`read_mcap` gives every stream with its original time stamps;
:func:`resample` puts streams of different rates onto one uniform time base (the thesis's
third synchronisation solution, THESIS_GUIDE §2) and keeps, per stream and per base time, the
original time stamp of the sample used; :func:`export_csv` writes that table.
:func:`read_glove_mcap` is the shape the gist tools read.
"""

from __future__ import annotations

import csv
import io
import json
import threading
import time
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from handio.errors import ConfigError
from handio.types import GloveSample, TactileReading

GLOVE_TOPIC = "/glove/raw"
TACTILE_TOPIC = "/tactile/{index}"
STATS_TOPIC = "/recorder/stats"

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

    def __init__(
        self, path: str | Path, *, chunk_interval: float = 0.5, compression: str = "zstd"
    ) -> None:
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

    def add_glove(
        self,
        sensor_names: Iterable[str],
        *,
        raw_bits: int = 8,
        url: str = "",
        topic: str = GLOVE_TOPIC,
    ) -> int:
        """Register the glove channel; returns its id."""
        with self._lock:
            return self._writer.register_channel(
                topic=topic,
                message_encoding="json",
                schema_id=self._schema(_GLOVE_SCHEMA),
                metadata={
                    "sensor_names": json.dumps(list(sensor_names)),
                    "raw_bits": str(raw_bits),
                    "url": url,
                },
            )

    def add_tactile(self, index: int, *, url: str = "") -> int:
        """Register tactile channel ``/tactile/<index>``; returns its id."""
        with self._lock:
            return self._writer.register_channel(
                topic=TACTILE_TOPIC.format(index=index),
                message_encoding="json",
                schema_id=self._schema(_TACTILE_SCHEMA),
                metadata={"url": url},
            )

    def add_stats(self) -> int:
        """Register the recorder statistics channel; returns its id."""
        with self._lock:
            return self._writer.register_channel(
                topic=STATS_TOPIC, message_encoding="json", schema_id=self._schema(_STATS_SCHEMA)
            )

    def write(
        self, channel: int, host_time: float, message: dict[str, Any], sequence: int = 0
    ) -> None:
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

    def write_tactile(
        self, channel: int, host_time: float, readings: dict[str, TactileReading]
    ) -> None:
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


# -- reading ----------------------------------------------------------------------------------
@dataclass(frozen=True)
class Stream:
    """One recorded stream with its original time stamps.

    Attributes:
        topic: the MCAP topic.
        host_times: host receive times, s since the epoch (frames,).
        values: frames x columns.
        columns: column names (sensor names; ``<finger>.level``/``<finger>.pressure``).
        device_times: the device's own clock, s, NaN where it sent none (frames,).
        discrete: per column, True where values are levels (resampled by holding).
        metadata: the channel's metadata.
    """

    topic: str
    host_times: np.ndarray
    values: np.ndarray
    columns: tuple[str, ...]
    device_times: np.ndarray
    discrete: tuple[bool, ...]
    metadata: dict[str, str] = field(default_factory=dict)

    @property
    def rate(self) -> float:
        """Median rate, Hz (0 with fewer than two samples)."""
        if len(self.host_times) < 2:
            return 0.0
        return float(1.0 / np.median(np.diff(self.host_times)))


@dataclass(frozen=True)
class McapRecording:
    """What :func:`read_mcap` found.

    Attributes:
        path: the file.
        streams: topic -> stream (the recorder statistics are not a stream).
        complete: False when the file ends early (a killed recorder): its data was read up to
            the last whole chunk.
    """

    path: Path
    streams: dict[str, Stream]
    complete: bool

    @property
    def glove(self) -> Stream:
        """The glove stream.

        Raises:
            ConfigError: the file has none.
        """
        if GLOVE_TOPIC not in self.streams:
            raise ConfigError(
                f"{self.path}: no {GLOVE_TOPIC!r} stream; topics: {sorted(self.streams)}"
            )
        return self.streams[GLOVE_TOPIC]


def read_mcap(path: str | Path) -> McapRecording:
    """Read every glove and tactile stream of a recorder file, tolerating a truncated end.

    Raises:
        ConfigError: no such file, not an MCAP file, or a message that is not the recorder's
            JSON (the message names the topic).
    """
    from mcap.exceptions import EndOfFile, InvalidMagic, McapError
    from mcap.records import Channel, Footer, Message
    from mcap.stream_reader import StreamReader

    path = Path(path)
    if not path.is_file():
        raise ConfigError(f"recording {str(path)!r} does not exist")
    channels: dict[int, Channel] = {}
    messages: dict[int, list[dict[str, Any]]] = {}
    complete = False
    with path.open("rb") as f:
        try:
            for record in StreamReader(f).records:
                if isinstance(record, Channel):
                    channels[record.id] = record
                elif isinstance(record, Message):
                    try:
                        messages.setdefault(record.channel_id, []).append(json.loads(record.data))
                    except ValueError as exc:
                        topic = (
                            channels[record.channel_id].topic
                            if record.channel_id in channels
                            else "?"
                        )
                        raise ConfigError(
                            f"{path}: topic {topic!r}: message is not JSON ({exc})"
                        ) from exc
                elif isinstance(record, Footer):
                    complete = True
        except InvalidMagic as exc:
            raise ConfigError(f"{path}: not an MCAP file ({exc})") from exc
        except (EndOfFile, McapError, EOFError, ValueError):
            pass  # a killed writer: everything before the last whole record is kept
    streams: dict[str, Stream] = {}
    for cid, msgs in messages.items():
        channel = channels.get(cid)
        if channel is None or channel.topic == STATS_TOPIC:
            continue
        if channel.topic.startswith("/glove"):
            streams[channel.topic] = _glove_stream(channel, msgs, path)
        elif channel.topic.startswith("/tactile"):
            streams[channel.topic] = _tactile_stream(channel, msgs)
    return McapRecording(path, streams, complete)


def _glove_stream(channel: Any, msgs: list[dict[str, Any]], path: Path) -> Stream:
    names = tuple(json.loads(channel.metadata.get("sensor_names", "[]")))
    raw = np.array([m["raw"] for m in msgs], dtype=float)
    if names and raw.shape[1] != len(names):
        raise ConfigError(
            f"{path}: topic {channel.topic!r}: {raw.shape[1]} values per record, metadata "
            f"names {len(names)} sensors"
        )
    names = names or tuple(f"sensor{i}" for i in range(raw.shape[1]))
    device = np.array(
        [np.nan if m.get("device_time") is None else m["device_time"] for m in msgs], dtype=float
    )
    return Stream(
        topic=channel.topic,
        host_times=np.array([m["host_time"] for m in msgs], dtype=float),
        values=raw,
        columns=names,
        device_times=device,
        discrete=(False,) * len(names),
        metadata=dict(channel.metadata),
    )


def _tactile_stream(channel: Any, msgs: list[dict[str, Any]]) -> Stream:
    fingers = sorted({f for m in msgs for f in m["fingers"]})
    columns: list[str] = []
    discrete: list[bool] = []
    for finger in fingers:
        columns += [f"{finger}.level", f"{finger}.pressure"]
        discrete += [True, False]
    values = np.full((len(msgs), len(columns)), np.nan)
    for i, m in enumerate(msgs):
        for j, finger in enumerate(fingers):
            if finger in m["fingers"]:
                values[i, 2 * j] = m["fingers"][finger]["level"]
                values[i, 2 * j + 1] = m["fingers"][finger]["pressure"]
    return Stream(
        topic=channel.topic,
        host_times=np.array([m["host_time"] for m in msgs], dtype=float),
        values=values,
        columns=tuple(columns),
        device_times=np.full(len(msgs), np.nan),
        discrete=tuple(discrete),
        metadata=dict(channel.metadata),
    )


def read_glove_mcap(path: str | Path) -> tuple[np.ndarray, np.ndarray, tuple[str, ...]]:
    """The glove stream of a recorder file, as the gist tools want it.

    Returns:
        ``(times, raw, sensor_names)``: times in s since the first glove record, raw counts
        frames x sensors in wire order, and the sensor names. Times are the glove's own clock
        where every record has it and it strictly increases (exact spacing, while host
        stamps bunch up when several records arrive in one read), else the strictly
        increasing host receive times.

    Raises:
        ConfigError: no such file, not MCAP, or no glove records.
    """
    glove = read_mcap(path).glove
    if len(glove.host_times) == 0:
        raise ConfigError(f"{path}: the glove stream holds no records")
    times = glove.device_times
    if np.any(np.isnan(times)) or np.any(np.diff(times) <= 0):
        times = glove.host_times
    return times - times[0], glove.values, glove.columns


@dataclass(frozen=True)
class Resampled:
    """Streams on one uniform time base.

    Attributes:
        times: the base, s since ``t0`` (uniform).
        t0: the base's origin, s since the epoch.
        columns: ``<topic>/<column>`` names of ``values``.
        values: len(times) x len(columns).
        source_times: topic -> original host time (s since the epoch) of the sample each base
            time took (the latest at or before it), len(times).
        device_times: topic -> that sample's device time (NaN where none), len(times).
    """

    times: np.ndarray
    t0: float
    columns: tuple[str, ...]
    values: np.ndarray
    source_times: dict[str, np.ndarray]
    device_times: dict[str, np.ndarray]


def resample(
    recording: McapRecording,
    rate: float | None = None,
    *,
    topics: Iterable[str] | None = None,
    method: str = "linear",
) -> Resampled:
    """Put streams onto one uniform time base, keeping each sample's original time stamp.

    The base runs over the interval every chosen stream covers (latest first sample to
    earliest last sample). Continuous columns are interpolated (``method="linear"``) or held
    (``"previous"``); level columns (tactile contact levels) are always held, since a level
    halfway between two is not a level.

    Args:
        recording: what :func:`read_mcap` returned.
        rate: base rate, Hz; None takes the glove's median rate (or the fastest stream's).
        topics: the streams to include; None: all.
        method: ``"linear"`` or ``"previous"``.

    Raises:
        ConfigError: an unknown topic or method, a bad rate, or streams that do not overlap.
    """
    if method not in ("linear", "previous"):
        raise ConfigError(f"method: {method!r}; expected 'linear' or 'previous'")
    chosen = list(recording.streams) if topics is None else list(topics)
    for topic in chosen:
        if topic not in recording.streams:
            raise ConfigError(f"topics: {topic!r} not in {sorted(recording.streams)}")
    streams = [recording.streams[t] for t in chosen if len(recording.streams[t].host_times)]
    if not streams:
        raise ConfigError(f"{recording.path}: no samples to resample")
    if rate is None:
        by_topic = {s.topic: s for s in streams}
        glove = by_topic.get(GLOVE_TOPIC)
        rate = glove.rate if glove is not None else max(s.rate for s in streams)
    if not rate or not np.isfinite(rate) or rate <= 0:
        raise ConfigError(f"rate: {rate!r} Hz; must be > 0 (give one explicitly)")
    start = max(float(s.host_times[0]) for s in streams)
    end = min(float(s.host_times[-1]) for s in streams)
    if end < start:
        raise ConfigError(f"{recording.path}: streams {chosen} do not overlap in time")
    base = start + np.arange(int(np.floor((end - start) * rate + 1e-9)) + 1) / rate
    columns: list[str] = []
    blocks: list[np.ndarray] = []
    source: dict[str, np.ndarray] = {}
    device: dict[str, np.ndarray] = {}
    for s in streams:
        idx = np.clip(
            np.searchsorted(s.host_times, base, side="right") - 1, 0, len(s.host_times) - 1
        )
        source[s.topic] = s.host_times[idx]
        device[s.topic] = s.device_times[idx]
        block = np.empty((len(base), len(s.columns)))
        for j, held in enumerate(s.discrete):
            if held or method == "previous":
                block[:, j] = s.values[idx, j]
            else:
                block[:, j] = np.interp(base, s.host_times, s.values[:, j])
        blocks.append(block)
        columns += [f"{s.topic}/{c}" for c in s.columns]
    return Resampled(
        times=base - start,
        t0=start,
        columns=tuple(columns),
        values=np.hstack(blocks),
        source_times=source,
        device_times=device,
    )


def export_csv(resampled: Resampled, path: str | Path) -> None:
    """Write a resampled table as CSV.

    Columns: ``time`` (s since the base origin), every ``<topic>/<column>``, then per topic
    ``<topic>/source_time`` (original host time, s since the epoch, 6 decimals) and
    ``<topic>/device_time`` (empty where none).
    """
    topics = list(resampled.source_times)
    header = ["time", *resampled.columns]
    header += [f"{t}/source_time" for t in topics] + [f"{t}/device_time" for t in topics]
    with Path(path).open("w", newline="", encoding="utf-8") as f:
        w = csv.writer(f)
        w.writerow(header)
        for i, t in enumerate(resampled.times):
            row = [f"{t:.6f}", *(f"{v:.6g}" for v in resampled.values[i])]
            row += [f"{resampled.source_times[k][i]:.6f}" for k in topics]
            row += [
                "" if np.isnan(d) else f"{d:.6f}"
                for d in (resampled.device_times[k][i] for k in topics)
            ]
            w.writerow(row)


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
    """

    path: Path
    records: int
    lost: int
    errors: int
    tactile: int
    elapsed: float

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


def record(
    glove_url: str,
    out: str | Path,
    *,
    tactile_urls: Iterable[str] = (),
    duration: float | None = None,
    chunk_interval: float = 0.5,
    status: Any = None,
    status_interval: float = 0.5,
    stop: threading.Event | None = None,
    read_timeout: float = 0.5,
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
    recorder = McapRecorder(out, chunk_interval=chunk_interval)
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
        recent: list[float] = []
        records = errors = 0
        next_status = start
        next_stats = start + 1.0

        def summary_now() -> RecordingSummary:
            stats = getattr(glove, "stats", None)
            lost = int(stats.lost) if stats is not None else 0
            return RecordingSummary(
                Path(out), records, lost, errors, tactile_count[0], time.monotonic() - start
            )

        while not stop.is_set() and (duration is None or time.monotonic() - start < duration):
            try:
                sample = glove.read(timeout=read_timeout)
            except (DeviceTimeout, ProtocolError):
                errors += 1
                continue
            recorder.write_glove(glove_channel, sample)
            records += 1
            now = time.monotonic()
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
            if status is not None and now >= next_status:
                recent = [t for t in recent if now - t <= 1.0]
                status.write(
                    "\r" + _status_line(len(recent) / min(1.0, now - start or 1.0), summary_now())
                )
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
