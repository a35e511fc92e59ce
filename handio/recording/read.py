"""Reading the MCAP files of ``handio record`` back, and resampling them onto one time base.

:func:`read_mcap` gives every topic's streams (:class:`gist.sync.Stream`, one per column) with their original
time stamps, and :meth:`McapRecording.state_streams` the tactile ones ``handio gist state``
reads; :func:`resample` puts
streams of different rates onto one uniform time base (the thesis's third synchronisation
solution, §4.2, Fig. 4.6) and keeps, per topic and per base time, the original time stamp of
the sample used; :func:`export_csv` writes that table. :func:`read_glove_mcap` is the shape the
gist tools read. :mod:`handio.recording.record` re-exports all of them.

Every way a file can be bad ends in one :class:`~handio.errors.ConfigError` line naming the
file: not MCAP, a corrupt chunk, no handio streams, a message that is not the recorder's JSON,
a value that is not finite or outside the glove's range, a time that goes back. A file that
merely *ends early* (a recorder killed with SIGKILL) is read up to its last whole record and
reported with ``complete=False``.
"""

from __future__ import annotations

import io
import json
import math
import struct
from collections.abc import Iterator
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import Any

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, TypeAdapter, ValidationError

from gist.sync import Stream, StreamKind
from handio.config import format_validation_error, one_line, read_bytes, short_repr
from handio.errors import ConfigError

GLOVE_TOPIC = "/glove/raw"
TACTILE_TOPIC = "/tactile/{index}"
STATS_TOPIC = "/recorder/stats"

MCAP_MAGIC = b"\x89MCAP0\r\n"
_FOOTER_OPCODE = 0x02
_RAW_MAX = {8: 255, 12: 4094}
"""Largest raw count per bit depth (the ``raw_bits`` channel metadata; see handio.gloves)."""


# -- the messages, as the recorder writes them ------------------------------------------------
class _GloveMessage(BaseModel):
    """One ``/glove/raw`` message (handio.GloveRaw); a missing or bad field is refused."""

    model_config = ConfigDict(extra="ignore", allow_inf_nan=False)

    host_time: float
    device_time: float | None = None
    seq: int = 0
    raw: list[float] = Field(min_length=1)
    status: int | None = None


class _Fingertip(BaseModel):
    model_config = ConfigDict(extra="ignore", allow_inf_nan=False)

    level: int = Field(ge=0, le=5)
    pressure: float
    raw: list[float] | None = None


class _TactileMessage(BaseModel):
    """One ``/tactile/N`` message (handio.TactileRaw)."""

    model_config = ConfigDict(extra="ignore", allow_inf_nan=False)

    host_time: float
    fingers: dict[str, _Fingertip]


_GLOVE_MESSAGES = TypeAdapter(list[_GloveMessage])
_TACTILE_MESSAGES = TypeAdapter(list[_TactileMessage])


@dataclass(frozen=True)
class Topic:
    """One recorded MCAP topic: its time stamps, and one :class:`gist.sync.Stream` per column.

    Every column is a stream of its own, so that each is resampled by the one rule of
    :func:`gist.sync.resample` for what it measures: glove counts (kind ``raw``) and tactile
    pressures (``force``) linearly, tactile contact levels (``level``) held.

    Attributes:
        topic: the MCAP topic.
        host_times: host receive times, s since the epoch (frames,), increasing.
        device_times: the device's own clock, s, NaN where it sent none (frames,).
        columns: the column names, in the recorder's order.
        streams: column name (a glove sensor's name; ``<finger>.level``, ``<finger>.pressure``)
            -> that column's stream, on ``host_times``.
        metadata: the channel's metadata.
    """

    topic: str
    host_times: np.ndarray
    device_times: np.ndarray
    columns: tuple[str, ...]
    streams: dict[str, Stream]
    metadata: dict[str, str] = field(default_factory=dict)

    @cached_property
    def values(self) -> np.ndarray:
        """Frames x columns, float."""
        if not self.streams:
            return np.zeros((len(self.host_times), len(self.columns)))
        return np.column_stack([np.asarray(s.values, dtype=float) for s in self.streams.values()])

    @property
    def rate(self) -> float:
        """Median rate, Hz (0 with fewer than two samples)."""
        if len(self.host_times) < 2:
            return 0.0
        return 1.0 / float(np.median(np.diff(self.host_times)))


def _topic(
    topic: str,
    host: np.ndarray,
    device: np.ndarray,
    columns: dict[str, tuple[np.ndarray, StreamKind]],
    metadata: dict[str, str],
) -> Topic:
    """A :class:`Topic` of ``columns`` (name -> (values, kind)); a topic without records has no
    streams (a stream holds at least one sample), only its column names.
    """
    sensor = metadata.get("url", "").split(":", 1)[0] or topic
    streams = {name: Stream(host, v, sensor, kind) for name, (v, kind) in columns.items()} if len(host) else {}
    return Topic(topic, host, device, tuple(columns), streams, metadata)


@dataclass(frozen=True)
class McapRecording:
    """What :func:`read_mcap` found.

    Attributes:
        path: the file.
        topics: topic -> its streams (the recorder statistics are not read).
        complete: False when the file ends early (a killed recorder): its data was read up to
            the last whole record.
    """

    path: Path
    topics: dict[str, Topic]
    complete: bool

    @property
    def glove(self) -> Topic:
        """The glove stream.

        Raises:
            ConfigError: the file has none.
        """
        if GLOVE_TOPIC not in self.topics:
            raise ConfigError(one_line(f"{self.path}: no {GLOVE_TOPIC!r} stream; streams: {sorted(self.topics)}"))
        return self.topics[GLOVE_TOPIC]

    def state_streams(self) -> dict[str, Stream]:
        """The recorded state signals for :func:`gist.sync.synchronise` (``handio gist state``).

        Every tactile topic's contact levels, as ``contact.<finger>`` (kind ``level``; a
        second tactile topic's as ``tactile<N>.<finger>``), in s since the first glove record
        (host time): the origin of :func:`read_glove_mcap`'s times, so that they line up with
        the frame times of an action gist extracted from the same file (where the glove sends
        its own clock, the two differ by that clock's drift from the host's).

        Raises:
            ConfigError: the file has no glove stream, or its glove stream no records.
        """
        glove = self.glove
        if len(glove.host_times) == 0:
            raise ConfigError(f"{self.path}: the glove stream holds no records")
        t0 = float(glove.host_times[0])
        out: dict[str, Stream] = {}
        for topic in self.topics.values():
            for column, stream in topic.streams.items():
                if stream.kind != "level":
                    continue
                finger = column.split(".", 1)[0]
                name = f"contact.{finger}"
                if name in out:
                    name = f"tactile{topic.topic.rsplit('/', 1)[-1]}.{finger}"
                out[name] = Stream(stream.times - t0, stream.values, stream.sensor, "level")
        return out


def _whole_records(data: bytes) -> tuple[int, bool]:
    """How many bytes of ``data`` hold whole MCAP records, and whether a footer is among them.

    MCAP frames every top-level record as opcode (1 byte), length (8 bytes), body; a file cut
    short ends inside one record, which is where a killed recorder's data ends.
    """
    pos = len(MCAP_MAGIC)
    while pos + 9 <= len(data):
        opcode = data[pos]
        (length,) = struct.unpack_from("<Q", data, pos + 1)
        end = pos + 9 + length
        if end > len(data):
            break
        pos = end
        if opcode == _FOOTER_OPCODE:
            return pos, True
    return pos, False


def _records(path: Path, data: bytes) -> tuple[Iterator[Any], bool]:
    from mcap.stream_reader import StreamReader

    if not data.startswith(MCAP_MAGIC):
        raise ConfigError(f"{path}: not an MCAP file (it begins {short_repr(data[:8])}, not MCAP's magic bytes)")
    whole, complete = _whole_records(data)
    # The whole records only, closed by the end magic where a footer was found: what the
    # reader then cannot parse is corruption, not a file that ends early.
    body = data[:whole] + (MCAP_MAGIC if complete else b"")
    reader = StreamReader(io.BytesIO(body), validate_crcs=True)
    return iter(reader.records), complete


def read_mcap(path: str | Path) -> McapRecording:
    """Read every glove and tactile stream of a recorder file, tolerating a truncated end.

    ``path`` is one MCAP file or, where no such file exists, the name of a recording split
    into segments (``demo.mcap`` -> ``demo.000.mcap``, ``demo.001.mcap`` ...; see
    :mod:`handio.recording.segments`), read as one recording: its streams run on through the
    segments, and ``complete`` is False where any segment (normally the last, after a
    SIGKILL) ends early.

    Channels other than handio's (``/glove...`` and ``/tactile...`` with JSON messages) are
    skipped, so a file that also holds other topics is read.

    Raises:
        ConfigError: no such file, not an MCAP file, a corrupt record or chunk, no handio
            streams, a message that is not the recorder's JSON or has a bad field, a value not
            finite or outside the glove's range, or a host time that goes back (the message
            names the topic and the message's index); for a segmented recording also a
            segment missing between the first and the last.
    """
    from handio.recording.segments import segments_of

    path = Path(path)
    files = [path]
    if not path.exists():
        files = segments_of(path) or [path]  # no segments either: read_bytes says "does not exist"
    channels: dict[str, Any] = {}
    messages: dict[str, list[Any]] = {}
    complete = True
    for i, file in enumerate(files):
        if i and i == len(files) - 1 and _header_only(file):
            complete = False  # killed before the last segment's first chunk: nothing in it
            continue
        file_channels, file_messages, file_complete = _read_file(file)
        complete = complete and file_complete
        for topic, channel in file_channels.items():
            channels.setdefault(topic, channel)  # the first segment's metadata
            messages.setdefault(topic, []).extend(file_messages.get(topic, []))
    topics: dict[str, Topic] = {}
    for topic, channel in channels.items():
        msgs = messages.get(topic, [])
        if topic.startswith("/glove"):
            topics[topic] = _glove_topic(channel, msgs, path)
        else:
            topics[topic] = _tactile_topic(channel, msgs, path)
    return McapRecording(path, topics, complete)


def _header_only(path: Path) -> bool:
    """Whether a file holds no whole record after MCAP's header: a segment just begun, cut
    anywhere from before its magic bytes to before its first chunk.
    """
    data = read_bytes(path, "recording")
    start = len(MCAP_MAGIC)
    if len(data) < start + 9:
        return MCAP_MAGIC.startswith(data[:start])
    if not data.startswith(MCAP_MAGIC):
        return False
    (header_length,) = struct.unpack_from("<Q", data, start + 1)
    whole, _ = _whole_records(data)
    return whole <= start + 9 + header_length


def _read_file(path: Path) -> tuple[dict[str, Any], dict[str, list[Any]], bool]:
    """One MCAP file's handio channels and JSON messages by topic, and whether it is whole."""
    from mcap.exceptions import EndOfFile
    from mcap.records import Channel, Message

    data = read_bytes(path, "recording")
    records, complete = _records(path, data)
    channels: dict[int, Channel] = {}
    messages: dict[int, list[Any]] = {}
    try:
        for record in records:
            if isinstance(record, Channel):
                channels[record.id] = record
            elif isinstance(record, Message):
                channel = channels.get(record.channel_id)
                if channel is None or not _is_handio(channel):
                    continue
                try:
                    messages.setdefault(record.channel_id, []).append(json.loads(record.data))
                except ValueError as exc:
                    raise ConfigError(
                        one_line(f"{path}: topic {channel.topic!r}: a message is not JSON ({exc})")
                    ) from None
    except EndOfFile:
        if complete:
            raise ConfigError(f"{path}: corrupt MCAP file: a record ends before its length") from None
    except ConfigError:
        raise
    except Exception as exc:  # noqa: BLE001 - zstd, lz4, struct, CRC, UTF-8: all mean corrupt
        raise ConfigError(one_line(f"{path}: corrupt MCAP file: {type(exc).__name__}: {exc}")) from None
    handio = {cid: c for cid, c in channels.items() if _is_handio(c)}
    if not channels and not complete:
        raise ConfigError(
            f"{path}: the file ends at byte {len(data)}, before its first whole chunk: "
            "nothing was recorded in it (a recorder stopped at once?)"
        )
    if not handio:
        topics = sorted({c.topic for c in channels.values()})
        raise ConfigError(
            one_line(
                f"{path}: no handio streams ({GLOVE_TOPIC!r}, '/tactile/N' with JSON messages); "
                f"the file's topics: {short_repr(topics, 120)}"
            )
        )
    by_topic = {c.topic: c for c in handio.values()}
    msgs_by_topic: dict[str, list[Any]] = {}
    for cid, c in handio.items():
        msgs_by_topic.setdefault(c.topic, []).extend(messages.get(cid, []))
    return by_topic, msgs_by_topic, complete


def _is_handio(channel: Any) -> bool:
    return channel.message_encoding == "json" and channel.topic.startswith(("/glove", "/tactile"))


def _validated(adapter: TypeAdapter[Any], msgs: list[Any], topic: str, path: Path) -> list[Any]:
    try:
        return adapter.validate_python(msgs)  # type: ignore[no-any-return]
    except ValidationError as exc:
        raise ConfigError(one_line(f"{path}: topic {topic!r}: message {format_validation_error(exc)}")) from None


def _check_times(host: np.ndarray, topic: str, path: Path) -> None:
    # A stream's times increase (gist.sync.Stream); the recorder stamps every record apart.
    back = np.flatnonzero(np.diff(host) <= 0)
    if back.size:
        i = int(back[0]) + 1
        how = "goes back" if host[i] < host[i - 1] else "repeats"
        raise ConfigError(
            f"{path}: topic {topic!r}: message {i}: host_time {float(host[i])!r} s {how} "
            f"(previous {float(host[i - 1])!r})"
        )


def _regular_glove(msgs: list[Any], width: int) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
    """``(host, raw, device)`` arrays of glove messages that are all as the recorder writes
    them (numbers where numbers belong, finite, ``width`` values each); None otherwise.

    The common case in bulk, at numpy speed; :class:`_GloveMessage` then only reads the
    files that have something wrong, to say what.
    """
    try:
        host = np.array([m["host_time"] for m in msgs])
        raw = np.array([m["raw"] for m in msgs])
        device_list = [m.get("device_time") for m in msgs]
    except (KeyError, TypeError, AttributeError, ValueError):
        return None
    if not msgs or host.dtype.kind not in "iuf" or raw.dtype.kind not in "iuf" or raw.ndim != 2:
        return None
    if (width and raw.shape[1] != width) or raw.shape[1] == 0:
        return None
    if not all(d is None or (type(d) in (int, float) and math.isfinite(d)) for d in device_list):
        return None
    device = np.array([np.nan if d is None else d for d in device_list], dtype=float)
    raw = raw.astype(float)
    host = host.astype(float)
    if not (np.all(np.isfinite(raw)) and np.all(np.isfinite(host))):
        return None
    return host, raw, device


def _glove_topic(channel: Any, msgs: list[Any], path: Path) -> Topic:
    topic = channel.topic
    try:
        names = tuple(json.loads(channel.metadata.get("sensor_names", "[]")))
        if not all(isinstance(n, str) for n in names):
            raise ValueError("not a list of names")
        bits = int(channel.metadata.get("raw_bits", "8"))
        raw_max = _RAW_MAX[bits]
    except (ValueError, TypeError, KeyError) as exc:
        raise ConfigError(
            one_line(f"{path}: topic {topic!r}: bad channel metadata {short_repr(dict(channel.metadata))} ({exc})")
        ) from None
    fast = _regular_glove(msgs, len(names))
    if fast is not None:
        host, raw, device = fast
        width = raw.shape[1]
    else:
        # Something is irregular: the message model says exactly what, and where.
        parsed = _validated(_GLOVE_MESSAGES, msgs, topic, path)
        width = len(names) or (len(parsed[0].raw) if parsed else 0)
        for i, m in enumerate(parsed):
            if len(m.raw) != width:
                raise ConfigError(
                    f"{path}: topic {topic!r}: message {i}: {len(m.raw)} values, "
                    f"{'metadata names' if names else 'the first message has'} {width} sensors"
                )
        raw = np.array([m.raw for m in parsed], dtype=float).reshape(len(parsed), width)
        host = np.array([m.host_time for m in parsed], dtype=float)
        device = np.array([np.nan if m.device_time is None else m.device_time for m in parsed], dtype=float)
    out = np.argwhere((raw < 0) | (raw > raw_max))
    if out.size:
        i, j = out[0]
        raise ConfigError(
            f"{path}: topic {topic!r}: message {i}, sensor {j}: raw value {float(raw[i, j])!r} outside "
            f"0..{raw_max} for a {bits}-bit glove"
        )
    _check_times(host, topic, path)
    names = names or tuple(f"sensor{i}" for i in range(width))
    columns: dict[str, tuple[np.ndarray, StreamKind]] = {n: (raw[:, j], "raw") for j, n in enumerate(names)}
    return _topic(topic, host, device, columns, dict(channel.metadata))


def _tactile_topic(channel: Any, msgs: list[Any], path: Path) -> Topic:
    parsed = _validated(_TACTILE_MESSAGES, msgs, channel.topic, path)
    fingers = sorted({f for m in parsed for f in m.fingers})
    levels = np.full((len(parsed), len(fingers)), np.nan)
    pressures = np.full((len(parsed), len(fingers)), np.nan)
    for i, m in enumerate(parsed):
        for j, finger in enumerate(fingers):
            if finger in m.fingers:
                levels[i, j] = m.fingers[finger].level
                pressures[i, j] = m.fingers[finger].pressure
    host = np.array([m.host_time for m in parsed], dtype=float)
    _check_times(host, channel.topic, path)
    columns: dict[str, tuple[np.ndarray, StreamKind]] = {}
    for j, finger in enumerate(fingers):
        columns[f"{finger}.level"] = (levels[:, j], "level")
        columns[f"{finger}.pressure"] = (pressures[:, j], "force")
    return _topic(channel.topic, host, np.full(len(parsed), np.nan), columns, dict(channel.metadata))


def read_glove_mcap(path: str | Path) -> tuple[np.ndarray, np.ndarray, tuple[str, ...]]:
    """The glove stream of a recorder file, as the gist tools want it.

    Returns:
        ``(times, raw, sensor_names)``: times in s since the first glove record, raw counts
        frames x sensors in wire order, and the sensor names. Times are the glove's own clock
        where every record has it and it strictly increases (exact spacing, while host
        stamps bunch up when several records arrive in one read), else the host receive times.

    Raises:
        ConfigError: as :func:`read_mcap`, or no glove records.
    """
    glove = read_mcap(path).glove
    if len(glove.host_times) == 0:
        raise ConfigError(f"{path}: the glove stream holds no records")
    times = glove.device_times
    if np.any(np.isnan(times)) or np.any(np.diff(times) <= 0):
        times = glove.host_times
    return times - times[0], glove.values, glove.columns


# Resampling lives in its own module; re-exported here, where it always was.
from handio.recording.resample import MAX_ROWS, Resampled, export_csv, resample  # noqa: E402

__all__ = [
    "GLOVE_TOPIC",
    "MAX_ROWS",
    "STATS_TOPIC",
    "TACTILE_TOPIC",
    "McapRecording",
    "Resampled",
    "Topic",
    "export_csv",
    "read_glove_mcap",
    "read_mcap",
    "resample",
]
