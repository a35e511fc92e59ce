"""Streams of a recording onto one uniform time base, and that table as CSV.

:func:`resample` puts streams of different rates onto one uniform time base (the thesis's
third synchronisation solution, §4.2, Fig. 4.6) and keeps, per topic and per base time, the
original time stamp of the latest sample at or before it; :func:`export_csv` writes that table.
Each column is resampled by :func:`gist.sync.resample`, the one rule ``handio gist state`` uses
too: contact levels held, everything else interpolated (or held, ``method="previous"``).
:mod:`handio.recording.read` and :mod:`handio.recording.record` re-export both.
"""

from __future__ import annotations

import csv
import io
from collections.abc import Iterable
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from gist.sync import latest_index
from gist.sync import resample as resample_stream
from handio.config import one_line
from handio.errors import ConfigError
from handio.files import atomic_write

if TYPE_CHECKING:
    from pathlib import Path

    from handio.recording.read import McapRecording

GLOVE_TOPIC = "/glove/raw"  # handio.recording.read.GLOVE_TOPIC; imported from there it would be circular
MAX_ROWS = 10_000_000
"""Most rows :func:`resample` makes (a 100 Hz glove over 27 hours): a mistyped rate is refused
before it fills the memory."""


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
    halfway between two is not a level (:func:`gist.sync.resample`).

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
    chosen = list(recording.topics) if topics is None else list(topics)
    for topic in chosen:
        if topic not in recording.topics:
            raise ConfigError(f"topics: {topic!r} not in {sorted(recording.topics)}")
    streams = [recording.topics[t] for t in chosen if len(recording.topics[t].host_times)]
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
        raise ConfigError(one_line(f"{recording.path}: streams {chosen} do not overlap in time"))
    rows = int(np.floor((end - start) * rate + 1e-9)) + 1
    if rows > MAX_ROWS:
        raise ConfigError(
            f"rate: {rate!r} Hz over {end - start:.1f} s gives {rows} rows, more than {MAX_ROWS}; choose a lower rate"
        )
    base = start + np.arange(rows) / rate
    columns: list[str] = []
    blocks: list[np.ndarray] = []
    source: dict[str, np.ndarray] = {}
    device: dict[str, np.ndarray] = {}
    for s in streams:
        idx = latest_index(s.host_times, base)
        source[s.topic] = s.host_times[idx]
        device[s.topic] = s.device_times[idx]
        for name, stream in s.streams.items():
            blocks.append(resample_stream(stream, base, hold=method == "previous").astype(float))
            columns.append(f"{s.topic}/{name}")
    return Resampled(
        times=base - start,
        t0=start,
        columns=tuple(columns),
        values=np.column_stack(blocks),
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
    buf = io.StringIO(newline="")
    w = csv.writer(buf)
    w.writerow(header)
    for i, t in enumerate(resampled.times):
        row = [f"{t:.6f}", *(f"{v:.6g}" for v in resampled.values[i])]
        row += [f"{resampled.source_times[k][i]:.6f}" for k in topics]
        row += ["" if np.isnan(d) else f"{d:.6f}" for d in (resampled.device_times[k][i] for k in topics)]
        w.writerow(row)
    atomic_write(path, buf.getvalue())
