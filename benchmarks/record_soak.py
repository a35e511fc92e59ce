"""Soak test of ``handio record`` on the glove emulator; prints one JSON object.

    python benchmarks/record_soak.py [--duration 60] [--rate 100] [--kill-after 20]

Part 1 records ``--duration`` s at ``--rate`` Hz through a pseudo-terminal in a subprocess
(``handio record``) and checks that the recorded records are exactly the
emulator's, in order, with no gap on the glove's own clock. Part 2 starts another recorder,
SIGKILLs it after ``--kill-after`` s and counts what the file lost against what the emulator
had sent when the kill happened.
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from backends.cyberglove import GloveEmulator
from handio.recording.record import read_mcap

HANDIO = str(Path(sys.executable).parent / "handio")  # the installed console script


def _locate(sent: list[tuple[int, ...]], values: np.ndarray) -> tuple[int, int, bool]:
    rows = [tuple(int(v) for v in r) for r in values]
    first = sent.index(rows[0])
    return first, first + len(rows) - 1, sent[first : first + len(rows)] == rows


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--duration", type=float, default=60.0)
    ap.add_argument("--rate", type=float, default=100.0)
    ap.add_argument("--kill-after", type=float, default=20.0)
    args = ap.parse_args()
    tmp = Path(tempfile.mkdtemp())
    # A long ramp, so that records are unique over the whole run and can be located.
    from backends.cyberglove import FrameSource

    result: dict[str, object] = {"rate_hz": args.rate}
    with GloveEmulator(source=FrameSource.ramp(100_000)) as emu:
        url = f"cyberglove://{emu.port}?rate={args.rate:g}&timestamp=1"
        out = tmp / "soak.mcap"
        t = time.monotonic()
        proc = subprocess.run(
            [HANDIO, "record", "--glove", url, "--out", str(out), "--duration", str(args.duration), "--quiet"],
            capture_output=True,
            text=True,
        )
        wall = time.monotonic() - t
        sent = [v for _, v in emu.sent]
        rec = read_mcap(out)
        g = rec.glove
        first, last, contiguous = _locate(sent, g.values)
        steps = np.diff(g.device_times)
        result["record"] = {
            "returncode": proc.returncode,
            "summary": proc.stderr.strip().splitlines()[-1] if proc.stderr.strip() else "",
            "wall_s": round(wall, 2),
            "complete_file": rec.complete,
            "records": len(g.host_times),
            "span_s": round(float(g.host_times[-1] - g.host_times[0]), 3),
            "contiguous_with_emulator": contiguous,
            "gaps_on_glove_clock": int(np.sum(np.round(steps * args.rate) > 1)),
            "sent_before_first": first,
            "sent_after_last": len(sent) - 1 - last,
            "max_host_gap_ms": round(float(np.max(np.diff(g.host_times))) * 1e3, 2),
            "file_bytes": out.stat().st_size,
        }
        emu.sent.clear()
        emu.sent_count = 0
        killed = tmp / "killed.mcap"
        proc = subprocess.Popen(
            [
                HANDIO,
                "record",
                "--glove",
                url,
                "--out",
                str(killed),
                "--quiet",
            ]
        )
        time.sleep(args.kill_after)
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait()
        sent = [v for _, v in emu.sent]
        n_sent = len(sent)
        rec = read_mcap(killed)
        first, last, contiguous = _locate(sent, rec.glove.values)
        result["kill_9"] = {
            "after_s": args.kill_after,
            "complete_file": rec.complete,
            "records_in_file": len(rec.glove.host_times),
            "contiguous_with_emulator": contiguous,
            "sent_before_kill_not_in_file": n_sent - 1 - last,
            "lost_s": round((n_sent - 1 - last) / args.rate, 3),
        }
    print(json.dumps(result, indent=2))


if __name__ == "__main__":
    main()
