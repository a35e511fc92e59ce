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
import io
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from handio.config import read_text, short_repr
from handio.errors import ConfigError
from handio.files import atomic_write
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
    # read_text: one line for a folder, a missing or unreadable file and non-UTF-8 bytes, and
    # a spreadsheet's byte-order mark is dropped so the first column is 'time', not '\ufefftime'.
    text = read_text(path, "recording")
    if "\x00" in text:
        raise ConfigError(f"{path}: a NUL byte at character {text.index(chr(0))}: not a CSV text file")
    try:
        rows = list(csv.reader(io.StringIO(text, newline="")))
    except csv.Error as exc:
        raise ConfigError(f"{path}: not valid CSV: {exc}") from None
    if not rows:
        raise ConfigError(f"{path}: empty file, expected a header row 'time,<sensors...>'")
    header = [h.strip() for h in rows[0]]
    if not header or header[0] != "time":
        raise ConfigError(f"{path}: row 1, column 1: expected 'time', got {short_repr(header[:1])}")
    names = header[1:]
    n_sensors = len(layout.sensors)
    repeated = sorted({n for n in names if names.count(n) > 1 and n})
    if repeated:
        raise ConfigError(f"{path}: row 1: column(s) {short_repr(repeated)} given more than once")
    if set(names) & set(layout.sensors):
        missing = [s for s in layout.sensors if s not in names]
        extra = [s for s in names if s not in layout.sensors]
        if missing or extra:
            raise ConfigError(
                f"{path}: row 1: columns do not match glove layout {layout.name!r}: "
                f"missing {short_repr(missing)}, unknown {short_repr(extra)}"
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
                    f"{path}: row {i + 2}, column {short_repr(header[j])}: not a number: {short_repr(cell)}"
                ) from None
    bad = np.argwhere(~np.isfinite(data))
    if bad.size:
        i, j = bad[0]
        raise ConfigError(f"{path}: row {i + 2}, column {header[j]!r}: not finite: {float(data[i, j])!r}")
    times = data[:, 0]
    steps = np.flatnonzero(np.diff(times) <= 0)
    if steps.size:
        i = int(steps[0]) + 1
        raise ConfigError(
            f"{path}: row {i + 2}, column 'time': {float(times[i])!r} does not increase "
            f"(previous {float(times[i - 1])!r})"
        )
    raw = data[:, 1:][:, order]
    out_of_range = np.argwhere((raw < 0) | (raw > layout.raw_max))
    if out_of_range.size:
        i, j = out_of_range[0]
        raise ConfigError(
            f"{path}: row {i + 2}, column {layout.sensors[j]!r}: raw value {float(raw[i, j])!r} outside "
            f"0..{layout.raw_max} for a {layout.raw_bits}-bit glove"
        )
    return GloveRecording(times, raw, tuple(layout.sensors), str(path))


def check_glove_values(
    path: Path, times: np.ndarray, raw: np.ndarray, layout: GloveLayout, *, strict: bool = True
) -> None:
    """Refuse what the CSV reader refuses, for a recording read from another format.

    Args:
        path: the file, for the message.
        times: frame times, s (frames,).
        raw: raw counts, frames x sensors in the layout's wire order.
        layout: the glove layout (its bit depth bounds the values).
        strict: times must strictly increase; False refuses only a time that goes back (host
            receive stamps of records that arrived in one read may be equal).

    Raises:
        ConfigError: a time or value that is not finite, a time that does not increase, or a
            value outside the glove's range (the message names the frame and the sensor).
    """
    bad = np.flatnonzero(~np.isfinite(times))
    if bad.size:
        raise ConfigError(f"{path}: frame {int(bad[0])}: time not finite: {times[bad[0]]!r}")
    steps = np.flatnonzero(np.diff(times) <= 0 if strict else np.diff(times) < 0)
    if steps.size:
        i = int(steps[0]) + 1
        raise ConfigError(
            f"{path}: frame {i}: time {float(times[i])!r} s does not increase (previous {float(times[i - 1])!r})"
        )
    bad2 = np.argwhere(~np.isfinite(raw) | (raw < 0) | (raw > layout.raw_max))
    if bad2.size:
        i, j = bad2[0]
        raise ConfigError(
            f"{path}: frame {i}, sensor {layout.sensors[j]!r}: raw value {float(raw[i, j])!r} outside "
            f"0..{layout.raw_max} for a {layout.raw_bits}-bit glove"
        )


def _read_mcap(path: Path, layout: GloveLayout) -> GloveRecording:
    from handio.record import read_glove_mcap

    times, raw, names = read_glove_mcap(path)
    if tuple(names) != tuple(layout.sensors):
        raise ConfigError(
            f"{path}: recorded sensors {list(names)} are not those of the layout "
            f"({list(layout.sensors)}); pass the glove layout the recording was made with"
        )
    check_glove_values(path, times, raw, layout, strict=False)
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
    return reader(path, layout)


def save_glove_recording_csv(path: str | Path, recording: GloveRecording) -> None:
    """Write a recording as CSV (``time`` + named sensor columns), readable by the loader.

    Values that are whole numbers are written without a decimal point, times with 6 decimals
    (microseconds).
    """
    buf = io.StringIO(newline="")
    w = csv.writer(buf)
    w.writerow(["time", *recording.sensor_names])
    integral = bool(np.all(recording.raw == np.round(recording.raw)))
    for t, row in zip(recording.times, recording.raw):
        cells = [str(int(x)) for x in row] if integral else [repr(float(x)) for x in row]
        w.writerow([f"{t:.6f}", *cells])
    atomic_write(path, buf.getvalue())
