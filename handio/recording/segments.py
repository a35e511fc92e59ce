"""Recordings split into MCAP segments that any MCAP tool opens after a crash, and their repair.

**Naming.** A recording asked for as ``demo.mcap`` with a split interval is written as
``demo.000.mcap``, ``demo.001.mcap``, ... (three digits or more, numbered from 0, beside where
``demo.mcap`` would be); ``demo.mcap`` itself is not written. Every segment is a whole MCAP file
of its own: it repeats the schemas and channels, and is closed with its summary and footer
(``Writer.finish()``) when the next begins. A recorder killed with SIGKILL therefore leaves
every segment but the last as a standard file (``mcap``'s ``make_reader`` opens it) and the last
one cut short, but made of whole chunks up to the last ``chunk_interval``, which ``mcap``'s
non-seeking reader reads in file order (``iter_messages(log_time_order=False)``) up to its end.

:func:`segments_of` finds the segments of a name; :func:`handio.recording.read.read_mcap` reads
them as one recording; :func:`repair` rewrites a cut segment with its summary and footer.
"""

from __future__ import annotations

import os
import re
import threading
from collections.abc import Callable
from pathlib import Path
from typing import Any

from handio.errors import ConfigError

SEGMENT_DIGITS = 3
"""Digits of a segment's number: ``demo.000.mcap``; the 1001st is ``demo.1000.mcap``."""


def segment_path(base: str | Path, index: int) -> Path:
    """The file of segment ``index`` of the recording named ``base`` (``demo.mcap``)."""
    base = Path(base)
    return base.with_name(f"{base.stem}.{index:0{SEGMENT_DIGITS}d}{base.suffix or '.mcap'}")


def _found(base: Path) -> dict[int, Path]:
    """Segment number -> file, for the files beside ``base`` named as its segments."""
    suffix = base.suffix or ".mcap"
    digits = r"\.(\d{" + str(SEGMENT_DIGITS) + r",})"
    pattern = re.compile(re.escape(base.stem) + digits + re.escape(suffix))
    try:
        names = os.listdir(base.parent if str(base.parent) else ".")
    except OSError:
        return {}
    return {int(m.group(1)): base.with_name(m.group(0)) for m in map(pattern.fullmatch, names) if m}


def segments_of(base: str | Path) -> list[Path]:
    """The segment files of the recording named ``base``, in order; [] where it has none.

    Raises:
        ConfigError: a segment is missing between the first and the last (its data is gone;
            the message names it).
    """
    base = Path(base)
    found = _found(base)
    if not found:
        return []
    missing = [i for i in range(max(found) + 1) if i not in found]
    if missing:
        raise ConfigError(
            f"{base}: segment {segment_path(base, missing[0])} is missing "
            f"(found {len(found)} of {max(found) + 1} segments)"
        )
    return [found[i] for i in sorted(found)]


def check_new_recording(base: str | Path) -> None:
    """Refuse a split recording's name where an earlier one's files are.

    New segments would replace some of the old ones and be read together with the rest, and a
    plain ``base`` file would be read instead of the segments.

    Raises:
        ConfigError: ``base`` or a segment of it exists (one line, naming the first).
    """
    base = Path(base)
    found = _found(base)
    if found or os.path.lexists(base):
        first = base if os.path.lexists(base) else found[min(found)]
        raise ConfigError(
            f"--out {str(base)!r}: {first} exists (an earlier recording); a split recording needs a "
            "name of its own: choose another --out, or move the old files away"
        )


class SegmentedRecorder:
    """:class:`~handio.recording.record.McapRecorder`'s interface over segments of ``split`` seconds.

    The channel ids it returns are its own and stay valid across segments; every segment
    registers the same channels again (same topics, schemas and metadata), so each one is a
    standalone file. Thread-safe, as the recorder is.

    Args:
        base: the recording's name (``demo.mcap``); segments are ``demo.000.mcap`` ...
        split: seconds of host time per segment (> 0), counted from each segment's first message.
        make: builds one segment's recorder from its path (an ``McapRecorder`` factory).
    """

    def __init__(self, base: str | Path, split: float, make: Callable[[Path], Any]) -> None:
        if not split > 0:
            raise ConfigError(f"split: {split!r} s; must be > 0")
        self.base = Path(base)
        self.split = split
        self._make = make
        self._lock = threading.RLock()
        self._index = 0
        self._current = make(segment_path(self.base, 0))
        self._channels: list[tuple[str, tuple[Any, ...], dict[str, Any]]] = []
        self._ids: list[int] = []  # our id -> the current segment's
        self._segment_start: float | None = None
        self.paths: list[Path] = [segment_path(self.base, 0)]
        self._closed = False

    def _register(self, method: str, *args: Any, **kwargs: Any) -> int:
        with self._lock:
            self._channels.append((method, args, kwargs))
            self._ids.append(getattr(self._current, method)(*args, **kwargs))
            return len(self._ids) - 1

    def add_glove(self, *args: Any, **kwargs: Any) -> int:
        """As :meth:`McapRecorder.add_glove`."""
        return self._register("add_glove", *args, **kwargs)

    def add_tactile(self, *args: Any, **kwargs: Any) -> int:
        """As :meth:`McapRecorder.add_tactile`."""
        return self._register("add_tactile", *args, **kwargs)

    def add_stats(self) -> int:
        """As :meth:`McapRecorder.add_stats`."""
        return self._register("add_stats")

    def _rotate(self) -> None:
        """Close the current segment (summary and footer) and open the next."""
        self._current.close()
        self._index += 1
        path = segment_path(self.base, self._index)
        self._current = self._make(path)
        self.paths.append(path)
        self._ids = [getattr(self._current, m)(*a, **k) for m, a, k in self._channels]

    def _due(self, host_time: float) -> None:
        if self._segment_start is None:
            self._segment_start = host_time
        elif host_time - self._segment_start >= self.split:
            self._rotate()
            self._segment_start = host_time

    def write(self, channel: int, host_time: float, message: dict[str, Any], sequence: int = 0) -> None:
        """As :meth:`McapRecorder.write`; opens the next segment when this one is full."""
        with self._lock:
            self._due(host_time)
            self._current.write(self._ids[channel], host_time, message, sequence)

    def write_glove(self, channel: int, sample: Any) -> None:
        """As :meth:`McapRecorder.write_glove`."""
        with self._lock:
            self._due(sample.time)
            self._current.write_glove(self._ids[channel], sample)

    def write_tactile(self, channel: int, host_time: float, readings: dict[str, Any]) -> None:
        """As :meth:`McapRecorder.write_tactile`."""
        with self._lock:
            self._due(host_time)
            self._current.write_tactile(self._ids[channel], host_time, readings)

    def close(self) -> None:
        """Close the last segment with its summary and footer. Safe to repeat."""
        with self._lock:
            if not self._closed:
                self._closed = True
                self._current.close()


def repair(path: str | Path) -> tuple[Path, int] | None:
    """Rewrite a recording file cut short (a killed recorder) with its summary and footer.

    Every whole record is kept, in file order; the original is kept beside it as
    ``<file>.bak`` and replaced only once the new file is whole on disk.

    Args:
        path: one MCAP file, or the name of a segmented recording (its last segment is the
            one a killed recorder cut).

    Returns:
        ``(file, messages)`` when it was rewritten (``messages`` 0 and ``file`` gone: a segment
        that held nothing, not even its first chunk, was only moved to ``.bak``); None when it
        already had its footer.

    Raises:
        ConfigError: no such file, not MCAP, corrupt, or ``<file>.bak`` already exists.
    """
    from mcap.records import Channel, Message, Schema
    from mcap.writer import CompressionType, Writer

    from handio.config import read_bytes
    from handio.files import atomic_write
    from handio.recording.read import _header_only, _records

    path = Path(path)
    if not path.exists():
        segments = segments_of(path)
        if not segments:
            raise ConfigError(f"{path}: no such recording (neither the file nor {segment_path(path, 0).name} ...)")
        path = segments[-1]
    backup = path.with_name(path.name + ".bak")
    data = read_bytes(path, "recording")
    if _header_only(path):
        # Begun and killed before its first chunk: it holds nothing, and as it is no MCAP tool
        # opens it; moved aside, the recording ends with the whole segment before it.
        _refuse_backup(path, backup)
        os.replace(path, backup)
        return path, 0
    records, complete = _records(path, data)
    if complete:
        return None
    _refuse_backup(path, backup)
    from io import BytesIO

    from mcap.exceptions import EndOfFile

    out = BytesIO()
    writer = Writer(out, compression=CompressionType.ZSTD)
    writer.start(profile="", library="handio")
    schemas: dict[int, int] = {}
    channels: dict[int, int] = {}
    count = 0
    try:
        for record in records:
            if isinstance(record, Schema):
                schemas[record.id] = writer.register_schema(record.name, record.encoding, record.data)
            elif isinstance(record, Channel):
                channels[record.id] = writer.register_channel(
                    record.topic, record.message_encoding, schemas.get(record.schema_id, 0), dict(record.metadata)
                )
            elif isinstance(record, Message) and record.channel_id in channels:
                writer.add_message(
                    channels[record.channel_id], record.log_time, record.data, record.publish_time, record.sequence
                )
                count += 1
    except EndOfFile:
        pass  # the cut: what came before it is whole
    except Exception as exc:  # noqa: BLE001 - zstd, lz4, struct, CRC: corrupt, not cut
        raise ConfigError(f"{path}: corrupt MCAP file, not repaired: {type(exc).__name__}: {exc}") from None
    writer.finish()
    # The original stays whole under .bak (a hard link, or a copy where links are refused)
    # until the repaired file has replaced it in one rename.
    try:
        os.link(path, backup)
    except OSError:
        atomic_write(backup, data)
    atomic_write(path, out.getvalue())
    return path, count


def _refuse_backup(path: Path, backup: Path) -> None:
    if os.path.lexists(backup):
        raise ConfigError(f"{path}: {backup} exists (an earlier repair?); move it away first")
