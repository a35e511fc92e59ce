"""State recordings: a demonstration's tracker, camera and tactile-array streams (``.npz``).

``handio gist state REC`` reads them (Chapter 4: the state gist is extracted from these sensors
beside the glove's action gist); :func:`save_state_recording` writes one atomically, and
:func:`load_state_recording` reads it through the checked ``.npz`` door
(:mod:`handio.recording.npz_files`).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from gist.sync import Stream
from handio.config import one_line
from handio.errors import ConfigError
from handio.files import atomic_write
from handio.recording.npz_files import STATE_FORMAT, array, finite_times, npz_bytes, open_npz, state_header


@dataclass(frozen=True)
class StateRecording:
    """A demonstration's state sensors.

    Attributes:
        streams: signal name -> stream (trackers, camera tracks, ...).
        tactile_times: tactile array sample times, s (empty without arrays).
        tactile: finger -> (N, cells) raw fingertip array values, NaN for lost frames.
        tactile_sensor: the arrays' sensor name.
        meta: free metadata.
    """

    streams: dict[str, Stream]
    tactile_times: np.ndarray = field(default_factory=lambda: np.zeros(0))
    tactile: dict[str, np.ndarray] = field(default_factory=dict)
    tactile_sensor: str = "tekscan"
    meta: dict[str, Any] = field(default_factory=dict)


def save_state_recording(path: str | Path, recording: StateRecording) -> Path:
    """Write a state recording (``.npz``)."""
    path = Path(path)
    arrays: dict[str, np.ndarray] = {}
    for k, s in enumerate(recording.streams.values()):
        arrays[f"stream{k}.times"], arrays[f"stream{k}.values"] = s.times, np.asarray(s.values)
    for f, frames in recording.tactile.items():
        arrays[f"tactile.{f}"] = frames
    arrays["tactile.times"] = recording.tactile_times
    header = {
        "format": STATE_FORMAT,
        "streams": [{"name": n, "sensor": s.sensor, "kind": s.kind} for n, s in recording.streams.items()],
        "tactile": sorted(recording.tactile),
        "tactile_sensor": recording.tactile_sensor,
        "meta": recording.meta,
    }
    atomic_write(path, npz_bytes(arrays, header))
    return path


def load_state_recording(path: str | Path) -> StateRecording:
    """Read a state recording written by :func:`save_state_recording`.

    Raises:
        ConfigError: no such file, not a state recording, or a stream with bad times.
    """
    path = Path(path)
    data, header = open_npz(path, STATE_FORMAT, "state recording")
    h = state_header(header, path)
    streams = {}
    for k, entry in enumerate(h.streams):
        key = f"stream{k}.times"
        times = finite_times(array(data, key, path, (None,)), key, path)
        values = data.get(f"stream{k}.values")
        if values is None or values.ndim not in (1, 2) or len(values) != len(times):
            raise ConfigError(
                f"{path}: stream {entry.name!r}: array 'stream{k}.values' is missing or not one row per time"
            )
        try:
            streams[entry.name] = Stream(times, values, entry.sensor, entry.kind)
        except ValueError as exc:
            raise ConfigError(one_line(f"{path}: stream {entry.name!r}: {exc}")) from None
    tactile_times = finite_times(array(data, "tactile.times", path, (None,)), "tactile.times", path)
    tactile = {f: array(data, f"tactile.{f}", path, (len(tactile_times), None)) for f in h.tactile}
    if tactile and np.any(np.diff(tactile_times) <= 0):
        raise ConfigError(f"{path}: tactile.times does not increase")
    return StateRecording(streams, tactile_times, tactile, h.tactile_sensor, h.meta)
