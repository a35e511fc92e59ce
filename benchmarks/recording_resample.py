"""Reading and resampling an MCAP recording; prints one JSON object.

    python benchmarks/recording_resample.py [--minutes 10] [--repeat 3]

Writes a recording of ``--minutes`` of a 22-sensor glove at 100 Hz and five fingertips at
30 Hz with :class:`handio.recording.record.McapRecorder` (no devices), then times, best of
``--repeat``: :func:`~handio.recording.read.read_mcap`, :func:`~handio.recording.resample.resample`
onto the glove's rate, and :func:`~handio.recording.resample.export_csv`. It uses only the
recorder's and reader's public functions, so the same script times any revision: run it on
two checkouts for a before/after pair, and report the machine with the figures.
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
from pathlib import Path

import numpy as np

from handio.recording.record import McapRecorder, export_csv, read_mcap, resample
from handio.types import GloveSample, TactileReading

FINGERS = ("TH", "FF", "MF", "RF", "LF")


def _write(path: Path, minutes: float) -> tuple[int, int]:
    rng = np.random.default_rng(0)
    rec = McapRecorder(path)
    glove = rec.add_glove([f"s{i}" for i in range(22)], url="cyberglove://emulated")
    tactile = rec.add_tactile(0, url="biotac://emulated")
    t0 = 1.7e9
    n_glove = int(minutes * 60 * 100)
    n_tactile = int(minutes * 60 * 30)
    raw = rng.integers(1, 256, size=(n_glove, 22))
    for i in range(n_glove):
        rec.write_glove(glove, GloveSample(time=t0 + i / 100, raw=raw[i], status=None))
    for i in range(n_tactile):
        level = int((i // 90) % 2)
        readings = {f: TactileReading(level=level if f == "FF" else 0, pressure=float(level)) for f in FINGERS}
        rec.write_tactile(tactile, t0 + 0.003 + i / 30, readings)
    rec.close()
    return n_glove, n_tactile


def _best(fn, repeat: int) -> tuple[float, object]:
    best, out = float("inf"), None
    for _ in range(repeat):
        t = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t)
    return best, out


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--minutes", type=float, default=10.0)
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "bench.mcap"
        n_glove, n_tactile = _write(path, args.minutes)
        read_s, rec = _best(lambda: read_mcap(path), args.repeat)
        resample_s, table = _best(lambda: resample(rec, 100.0), args.repeat)
        csv_s, _ = _best(lambda: export_csv(table, Path(folder) / "t.csv"), 1)
        print(
            json.dumps(
                {
                    "glove_records": n_glove,
                    "tactile_records": n_tactile,
                    "read_mcap_s": round(read_s, 3),
                    "resample_s": round(resample_s, 3),
                    "export_csv_s": round(csv_s, 3),
                    "rows": int(len(table.times)),  # type: ignore[attr-defined]
                    "columns": len(table.columns),  # type: ignore[attr-defined]
                }
            )
        )


if __name__ == "__main__":
    main()
