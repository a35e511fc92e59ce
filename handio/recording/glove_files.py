"""Reading and writing raw data-glove recordings.

The CSV format (one row per frame):

* header ``time,<sensor name>,<sensor name>,...`` with the layout's sensor names in any order
  (missing sensors are an error, extra columns are an error), or
* header ``time`` followed by exactly as many unnamed columns as the layout has sensors
  (any other header text), taken in the layout's wire order;
* ``time`` in seconds, strictly increasing; values are raw glove counts.

Other formats plug in through :data:`RECORDING_READERS`, keyed by file suffix: ``.mcap`` files
written by ``handio record`` (:mod:`handio.recording.record`) are read there too.
"""

from __future__ import annotations

import csv
import io
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from handio.config import read_bytes, short_repr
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
    # One door for the file system (a folder, a missing or unreadable file: one line); the
    # bytes are parsed in place by the vectorised reader (parse_glove_csv, at the end of this
    # module), which accepts a spreadsheet's byte-order mark.
    return parse_glove_csv(read_bytes(path, "recording"), layout, str(path))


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
    from handio.recording.record import read_glove_mcap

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
            f"{path}: unsupported recording format {path.suffix!r}; supported: {sorted(RECORDING_READERS)}"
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


# ---------------------------------------------------------------------------------------------
# Vectorised CSV reading: the rules of the reader above, without a Python loop per row.

_POW10 = 10.0 ** np.arange(16)
_CSV_CHUNK_BYTES = 1 << 21
"""Bytes parsed at a time: bounds the temporary arrays (about 10 bytes each per input byte)."""


def _parse_numbers(chunk: bytes, n_cols: int) -> np.ndarray | None:
    """Parse CSV rows of plain decimal numbers (``-12``, ``3.25``, ``+.5``) with array
    operations; ``None`` where anything else occurs (exponents, ``nan``, a wrong column
    count, empty cells), for the row-by-row parser to explain.

    Each digit's place value comes from how many digits follow it in its cell; a cell's
    value is the sum of its digits times their place values, divided by ten to the number of
    digits after its point: exact integer arithmetic below 2**53, then one correctly rounded
    division, the same double as ``float(cell)``.
    """
    for junk in (b"\r", b" ", b"\t"):  # bytes.find runs at memory speed; most files have none
        if junk in chunk:
            chunk = chunk.replace(junk, b"")
    while b"\n\n" in chunk:
        chunk = chunk.replace(b"\n\n", b"\n")
    chunk = chunk.lstrip(b"\n")
    if not chunk:
        return np.zeros((0, n_cols))
    if not chunk.endswith(b"\n"):
        chunk += b"\n"
    n_rows, n_commas = chunk.count(b"\n"), chunk.count(b",")
    n_fields = n_rows + n_commas
    if n_commas != n_rows * (n_cols - 1):
        return None
    b = np.frombuffer(chunk, dtype=np.uint8)
    code = b - np.uint8(48)  # digits 0..9; wraps above 9 for every byte below '0'
    digit = code <= 9
    n_dots, n_minus, n_plus = chunk.count(b"."), chunk.count(b"-"), chunk.count(b"+")
    n_digits = int(np.count_nonzero(digit))
    if n_digits + n_dots + n_minus + n_plus + n_fields != b.size:
        return None  # some other character: an exponent, nan, a letter
    ends = np.flatnonzero((code == np.uint8(10 - 48 + 256)) | (code == np.uint8(44 - 48 + 256)))
    kinds = (b[ends] == 10).reshape(n_rows, n_cols)
    if not kinds[:, -1].all() or kinds[:, :-1].any():
        return None  # a row with the commas in the wrong places
    dig_cum = np.cumsum(digit, dtype=np.int32)
    nd = np.diff(dig_cum[ends], prepend=0)
    if nd.min() == 0 or nd.max() > 15:
        return None
    first = np.cumsum(nd) - nd
    di = np.flatnonzero(digit)
    place = np.repeat(first + nd - 1, nd) - np.arange(n_digits)
    value = np.add.reduceat(code[di] * _POW10[place], first)
    starts = np.r_[0, ends[:-1] + 1]
    if n_dots:
        at = np.flatnonzero(b == 46)
        f = np.searchsorted(ends, at)
        if np.unique(f).size != f.size:
            return None  # two points in a cell
        value[f] /= _POW10[dig_cum[ends[f]] - dig_cum[at]]
    if n_minus or n_plus:
        at = np.flatnonzero((b == 45) | (b == 43))
        f = np.searchsorted(ends, at)
        if not np.array_equal(at, starts[f]):
            return None  # a sign that is not a cell's first character
        value[f[b[at] == 45]] *= -1.0
    return value.reshape(n_rows, n_cols)


def _not_utf8(source: str, data: bytes, offset: int) -> ConfigError:
    # worded as handio.config.read_text words it, for every other text file
    return ConfigError(f"{source}: not UTF-8 text (byte {offset}: {data[offset : offset + 1]!r})")


def parse_glove_csv(text: str | bytes, layout: GloveLayout, source: str = "<csv>") -> GloveRecording:
    """Parse the text of a CSV recording (the format of this module's docstring).

    The same rules as the file reader: a header ``time,...`` naming the layout's sensors in
    any order (or exactly as many unnamed columns), finite values, time strictly increasing,
    raw values within the glove's range, blank lines skipped, a UTF-8 byte-order mark
    accepted. The body is parsed in chunks of about 2 MB with array operations
    (:func:`_parse_numbers`); only a chunk that holds something else (an exponent, ``nan``,
    a bad row) goes through the row-by-row parser, which names the row and column.

    Args:
        text: the file's text, or its UTF-8 bytes (read as bytes, a file is not held twice).
        layout: the glove layout that says which sensors to expect.
        source: the file name, for messages.

    Raises:
        ConfigError: a bad header, row or value (file, row and column named).
    """
    data_bytes = text if isinstance(text, bytes) else text.encode("utf-8")
    del text
    data_bytes = data_bytes.removeprefix(b"\xef\xbb\xbf")
    if b"\x00" in data_bytes:
        raise ConfigError(f"{source}: a NUL byte at byte {data_bytes.index(0)}: not a CSV text file")
    head_end = data_bytes.find(b"\n")
    try:
        head_line = (data_bytes if head_end < 0 else data_bytes[:head_end]).decode("utf-8")
    except UnicodeDecodeError as exc:
        raise _not_utf8(source, data_bytes, exc.start) from None
    header = [h.strip() for h in next(csv.reader([head_line]), [])] if head_line.strip() else []
    if not header:
        raise ConfigError(f"{source}: empty file, expected a header row 'time,<sensors...>'")
    if header[0] != "time":
        raise ConfigError(f"{source}: row 1, column 1: expected 'time', got {short_repr(header[:1])}")
    names = header[1:]
    n_sensors = len(layout.sensors)
    repeated = sorted({n for n in names if names.count(n) > 1 and n})
    if repeated:
        raise ConfigError(f"{source}: row 1: column(s) {short_repr(repeated)} given more than once")
    if set(names) & set(layout.sensors):
        missing = [s for s in layout.sensors if s not in names]
        extra = [s for s in names if s not in layout.sensors]
        if missing or extra:
            raise ConfigError(
                f"{source}: row 1: columns do not match glove layout {layout.name!r}: "
                f"missing {short_repr(missing)}, unknown {short_repr(extra)}"
            )
        order = [names.index(s) for s in layout.sensors]
    elif len(names) == n_sensors:
        order = list(range(n_sensors))
    else:
        raise ConfigError(
            f"{source}: row 1: {len(names)} value columns, but glove layout {layout.name!r} has "
            f"{n_sensors} sensors (name the columns after the sensors or give exactly {n_sensors})"
        )
    # The body is parsed in place (slicing a bytes object would copy it); the output arrays
    # are allocated once (rows <= newlines + 1) and filled chunk by chunk, the raw columns
    # straight into the layout's order: no list of blocks, no copies.
    body, start = data_bytes, (len(data_bytes) if head_end < 0 else head_end + 1)
    rows_max = body.count(b"\n", start) + 1
    times = np.empty(rows_max)
    raw = np.empty((rows_max, n_sensors))
    cols = np.asarray(order) + 1
    pos, n = start, 0
    while pos < len(body):
        end = body.find(b"\n", pos + _CSV_CHUNK_BYTES)
        end = len(body) if end < 0 else end + 1
        chunk = body[pos:end]
        block = _parse_numbers(chunk, len(header))
        if block is None:
            try:
                block = _parse_rows(chunk.decode("utf-8"), header, source, n + 2)
            except UnicodeDecodeError as exc:
                raise _not_utf8(source, body, pos + exc.start) from None
        times[n : n + block.shape[0]] = block[:, 0]
        raw[n : n + block.shape[0]] = block[:, cols]
        n += block.shape[0]
        pos = end
    del body, data_bytes
    if n == 0:
        raise ConfigError(f"{source}: no data rows after the header")
    times, raw = times[:n], raw[:n]
    steps = np.flatnonzero(np.diff(times) <= 0)
    if steps.size:
        i = int(steps[0]) + 1
        raise ConfigError(
            f"{source}: row {i + 2}, column 'time': {times[i]!r} does not increase (previous {times[i - 1]!r})"
        )
    out_of_range = np.argwhere((raw < 0) | (raw > layout.raw_max))
    if out_of_range.size:
        i, j = out_of_range[0]
        raise ConfigError(
            f"{source}: row {i + 2}, column {layout.sensors[j]!r}: raw value {raw[i, j]!r} outside "
            f"0..{layout.raw_max} for a {layout.raw_bits}-bit glove"
        )
    return GloveRecording(times, raw, tuple(layout.sensors), source)


def _parse_rows(text: str, header: list[str], source: str, row0: int) -> np.ndarray:
    """Row-by-row parse of one chunk (the exact reader's rules and messages); ``row0`` is the
    file row number of the chunk's first non-blank row.
    """
    body = [r for r in csv.reader(text.splitlines()) if any(c.strip() for c in r)]
    data = np.empty((len(body), len(header)))
    for i, row in enumerate(body):
        if len(row) != len(header):
            raise ConfigError(f"{source}: row {i + row0}: {len(row)} columns, header has {len(header)}")
        for j, cell in enumerate(row):
            try:
                data[i, j] = float(cell)
            except ValueError:
                raise ConfigError(f"{source}: row {i + row0}, column {header[j]!r}: not a number: {cell!r}") from None
    bad = np.argwhere(~np.isfinite(data))
    if bad.size:
        i, j = bad[0]
        raise ConfigError(f"{source}: row {i + row0}, column {header[j]!r}: not finite: {data[i, j]!r}")
    return data
