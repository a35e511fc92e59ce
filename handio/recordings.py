"""Reading and writing raw data-glove recordings.

The CSV format (one row per frame):

* header ``time,<sensor name>,<sensor name>,...`` with the layout's sensor names in any order
  (missing sensors are an error, extra columns are an error), or
* header ``time`` followed by exactly as many unnamed columns as the layout has sensors
  (any other header text), taken in the layout's wire order;
* ``time`` in seconds, strictly increasing; values are raw glove counts.

Other formats plug in through :data:`RECORDING_READERS`, keyed by file suffix: ``.mcap`` files
written by ``handio record`` (:mod:`handio.record`) are read there too.
"""

from __future__ import annotations

import csv
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from handio.errors import ConfigError
from handio.gloves import GloveLayout


@dataclass(frozen=True)
class GloveRecording:
    """Raw glove frames.

    Attributes:
        times: frame times, s, strictly increasing (frames,).
        raw: raw glove counts, frames x sensors, columns in ``sensor_names`` order.
        sensor_names: sensor names of the columns (the layout's wire order).
        source: where the recording came from (a path, or a description).
    """

    times: np.ndarray
    raw: np.ndarray
    sensor_names: tuple[str, ...]
    source: str = ""


def _read_csv(path: Path, layout: GloveLayout) -> GloveRecording:
    with path.open(newline="", encoding="utf-8") as f:
        rows = list(csv.reader(f))
    if not rows:
        raise ConfigError(f"{path}: empty file, expected a header row 'time,<sensors...>'")
    header = [h.strip() for h in rows[0]]
    if not header or header[0] != "time":
        raise ConfigError(f"{path}: row 1, column 1: expected 'time', got {header[:1]!r}")
    names = header[1:]
    n_sensors = len(layout.sensors)
    if set(names) & set(layout.sensors):
        missing = [s for s in layout.sensors if s not in names]
        extra = [s for s in names if s not in layout.sensors]
        if missing or extra:
            raise ConfigError(
                f"{path}: row 1: columns do not match glove layout {layout.name!r}: "
                f"missing {missing}, unknown {extra}"
            )
        order = [names.index(s) for s in layout.sensors]
    elif len(names) == n_sensors:
        order = list(range(n_sensors))
    else:
        raise ConfigError(
            f"{path}: row 1: {len(names)} value columns, but glove layout {layout.name!r} has "
            f"{n_sensors} sensors (name the columns after the sensors or give exactly {n_sensors})"
        )
    body = [r for r in rows[1:] if any(c.strip() for c in r)]
    if not body:
        raise ConfigError(f"{path}: no data rows after the header")
    data = np.empty((len(body), len(header)))
    for i, row in enumerate(body):
        if len(row) != len(header):
            raise ConfigError(
                f"{path}: row {i + 2}: {len(row)} columns, header has {len(header)}"
            )
        for j, cell in enumerate(row):
            try:
                data[i, j] = float(cell)
            except ValueError:
                raise ConfigError(
                    f"{path}: row {i + 2}, column {header[j]!r}: not a number: {cell!r}"
                ) from None
    bad = np.argwhere(~np.isfinite(data))
    if bad.size:
        i, j = bad[0]
        raise ConfigError(f"{path}: row {i + 2}, column {header[j]!r}: not finite: {data[i, j]!r}")
    times = data[:, 0]
    steps = np.flatnonzero(np.diff(times) <= 0)
    if steps.size:
        i = int(steps[0]) + 1
        raise ConfigError(
            f"{path}: row {i + 2}, column 'time': {times[i]!r} does not increase "
            f"(previous {times[i - 1]!r})"
        )
    raw = data[:, 1:][:, order]
    out_of_range = np.argwhere((raw < 0) | (raw > layout.raw_max))
    if out_of_range.size:
        i, j = out_of_range[0]
        raise ConfigError(
            f"{path}: row {i + 2}, column {layout.sensors[j]!r}: raw value {raw[i, j]!r} outside "
            f"0..{layout.raw_max} for a {layout.raw_bits}-bit glove"
        )
    return GloveRecording(times, raw, tuple(layout.sensors), str(path))


def _read_mcap(path: Path, layout: GloveLayout) -> GloveRecording:
    from handio.record import read_glove_mcap

    times, raw, names = read_glove_mcap(path)
    if tuple(names) != tuple(layout.sensors):
        raise ConfigError(
            f"{path}: recorded sensors {list(names)} are not those of the layout "
            f"({list(layout.sensors)}); pass the glove layout the recording was made with"
        )
    return GloveRecording(times, raw, tuple(names), str(path))


RECORDING_READERS: dict[str, Callable[[Path, GloveLayout], GloveRecording]] = {
    ".csv": _read_csv,
    ".mcap": _read_mcap,
}
"""Reader per file suffix."""


def load_glove_recording(path: str | Path, layout: GloveLayout) -> GloveRecording:
    """Load a raw glove recording, its columns put in the layout's wire order.

    Args:
        path: the recording file (``.csv``; other suffixes per :data:`RECORDING_READERS`).
        layout: the glove layout that says which sensors to expect.

    Raises:
        ConfigError: no such file, an unsupported suffix, or a bad header, row or value (the
            message names the file, row and column).
    """
    path = Path(path)
    reader = RECORDING_READERS.get(path.suffix.lower())
    if reader is None:
        raise ConfigError(
            f"{path}: unsupported recording format {path.suffix!r}; "
            f"supported: {sorted(RECORDING_READERS)}"
        )
    if not path.is_file():
        raise ConfigError(f"recording {str(path)!r} does not exist")
    return reader(path, layout)


def save_glove_recording_csv(path: str | Path, recording: GloveRecording) -> None:
    """Write a recording as CSV (``time`` + named sensor columns), readable by the loader.

    Values that are whole numbers are written without a decimal point, times with 6 decimals
    (microseconds).
    """
    path = Path(path)
    with path.open("w", newline="", encoding="utf-8") as f:
        w = csv.writer(f)
        w.writerow(["time", *recording.sensor_names])
        integral = bool(np.all(recording.raw == np.round(recording.raw)))
        for t, row in zip(recording.times, recording.raw):
            cells = [str(int(x)) for x in row] if integral else [repr(float(x)) for x in row]
            w.writerow([f"{t:.6f}", *cells])
