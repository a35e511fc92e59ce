"""Teleoperation latency: glove record on the pseudo-terminal -> target frame on the CAN bus. JSON.

    .venv/bin/python benchmarks/teleop_latency.py [--seconds 60] [--rate 120] [--can-rate 250]

The chain, as a lab runs it: the CyberGlove emulator on a pty streaming at ``--rate`` (a thread of
this process) -> the CyberGlove driver -> ``handio.teleop.loop.run_teleop`` (nominal calibration, the
thesis map, the safety filter) -> the shadow-can driver -> the loopback socketcand server
(``handio vcan-server``, its own process) -> the virtual hand (``handio virtual-hand``, its own
process). A second socketcand client in this process listens to the bus and assembles every
command image.

Latency of a glove record = the time the first command image carrying its safe targets was seen
on the bus minus the time the emulator wrote the record to the pty (both ``perf_counter`` in this
process). A record whose targets a later record replaced before the next bus cycle is
``superseded`` (its successor's targets went out instead: nothing was lost, but it has no
latency). ``dropped`` counts records the emulator wrote that teleop never read. Pass: p99 <= 20
ms and no record dropped.
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

import can
import numpy as np

ROOT = Path(__file__).resolve().parents[1]
P99_TARGET_MS = 20.0


def _stop(proc: subprocess.Popen) -> None:
    proc.send_signal(signal.SIGTERM)
    try:
        proc.wait(10)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait(5)
    proc.stdout.close()


def _listen(port: int, out: str) -> None:
    """The listener process: record every frame on the bus with its receive time until SIGTERM.

    A process of its own so that its work does not share this process's interpreter lock with
    teleop; ``time.perf_counter`` is CLOCK_MONOTONIC on Linux, one clock for every process.
    """
    stop = threading.Event()
    signal.signal(signal.SIGTERM, lambda *_: stop.set())
    bus = can.Bus(interface="socketcand", host="127.0.0.1", port=port, channel="can0", tcp_tune=True)
    frames: list[tuple[float, int, str]] = []
    print("ready", flush=True)
    while not stop.is_set():
        msg = bus.recv(0.05)
        if msg is not None:
            frames.append((time.perf_counter(), msg.arbitration_id, bytes(msg.data).hex()))
    bus.shutdown()
    Path(out).write_text(json.dumps(frames))


def _images(frames: list, codec) -> list[tuple[float, np.ndarray]]:
    """The host's command images (closing-frame time, Motor00..19) among the frames seen."""
    images = []
    pending: dict[str, float] = {}
    for t, frame_id, data in frames:
        if frame_id not in codec.host_ids:
            continue
        _, signals = codec.decode(can.Message(arbitration_id=frame_id, data=bytes.fromhex(data), is_extended_id=False))
        pending.update(signals)
        if frame_id == codec.command_close_id:
            if int(pending.get("Demand", 0)) and all(f"Motor{m:02d}" in pending for m in range(20)):
                images.append((t, np.array([pending[f"Motor{m:02d}"] for m in range(20)])))
            pending = {}
    return images


def _percentiles(values: list[float]) -> dict:
    v = np.array(values)
    if not v.size:
        return {"p50": None, "p99": None, "max": None}
    return {
        "p50": round(float(np.percentile(v, 50)), 3),
        "p99": round(float(np.percentile(v, 99)), 3),
        "max": round(float(v.max()), 3),
    }


def run(seconds: float, rate: float, can_rate: float) -> dict:
    from backends.cyberglove.calibration import load_calibration
    from backends.cyberglove.emulator import GloveEmulator
    from backends.cyberglove.handmap import load_hand_map
    from backends.shadow_can import ShadowCanHand
    from handio.registry import open_glove
    from handio.teleop.loop import run_teleop
    from handio.testing import ReadyProcess

    load_before = os.getloadavg()[0]
    server = ReadyProcess("vcan-server", "--port", "0", cwd=str(ROOT))
    port = int(server.ready.rsplit(":", 1)[1])
    hand_proc = ReadyProcess(
        "virtual-hand", "--interface", "socketcand", "--port", str(port), "--bus", "classic", cwd=str(ROOT)
    )
    emulator = GloveEmulator()
    written: dict[int, float] = {}
    send = emulator._send

    def stamped_send(record: bytes) -> bool:
        # _emit advanced the frame counter before sending: this record is frame - 1.
        index = emulator._frame - 1
        ok = send(record)
        if ok:
            written[index] = time.perf_counter()
        return ok

    emulator._send = stamped_send  # type: ignore[method-assign]
    commands: list[tuple[int, float, np.ndarray]] = []
    frames_file = Path(tempfile.mkdtemp()) / "frames.json"
    listener = subprocess.Popen(
        [sys.executable, __file__, "--listen", str(port), "--out", str(frames_file)],
        stdout=subprocess.PIPE,
        text=True,
    )
    listener.stdout.readline()
    try:
        hand = ShadowCanHand(
            interface="socketcand",
            channel="can0",
            bus_config="classic",
            rate_hz=can_rate,
            bus_options={"host": "127.0.0.1", "port": port, "tcp_tune": True},
        )
        slot_actuator = np.asarray(hand._slot_actuator)
        codec = hand.codec
        emulator.start()
        glove = open_glove(f"cyberglove://{emulator.port}?rate={rate:g}&sensors=22")
        try:
            summary = run_teleop(
                glove,
                hand,
                load_calibration("nominal"),
                load_hand_map(),
                duration=seconds,
                hold_s=0.2,
                on_command=lambda s, t: commands.append((int(s.seq), time.perf_counter(), t[slot_actuator])),
            )
            stats = glove.stats
        finally:
            glove.close()
        sent_total = emulator.sent_count
    finally:
        emulator.stop()
        _stop(listener)
        hand_proc.stop()
        server.stop()
    images = _images(json.loads(frames_file.read_text()), codec)
    times = np.array([t for t, _ in images])
    latencies, superseded, unmatched = [], 0, 0
    to_command, to_bus = [], []
    for k, (seq, _, motors) in enumerate(commands):
        emitted = written.get(seq)
        if emitted is None:
            unmatched += 1
            continue
        start = int(np.searchsorted(times, emitted))
        next_cmd = commands[k + 1][1] if k + 1 < len(commands) else float("inf")
        found = None
        for i in range(start, len(images)):
            if images[i][0] > next_cmd + 0.1:
                break
            if np.all(np.abs(images[i][1] - motors) <= 1.5e-4):
                found = images[i][0]
                break
        if found is None:
            superseded += 1
        else:
            latencies.append((found - emitted) * 1e3)
            to_command.append((commands[k][1] - emitted) * 1e3)
            to_bus.append((found - commands[k][1]) * 1e3)
    lat = np.array(latencies)
    read = summary.records
    # Records written while teleop ran: every frame index up to the last one teleop read.
    last_seq = commands[-1][0] if commands else -1
    dropped = sum(1 for i in written if i <= last_seq) - len({c[0] for c in commands}) - summary.rejected
    p99 = float(np.percentile(lat, 99)) if lat.size else float("nan")
    return {
        "machine_cpus": os.cpu_count(),
        "load_average_1min": {"before": round(load_before, 2), "after": round(os.getloadavg()[0], 2)},
        "seconds": seconds,
        "glove_rate_hz": rate,
        "achieved_glove_hz": round(summary.rate, 2),
        "can_rate_hz": can_rate,
        "transport": "socketcand loopback (vcan-server and virtual-hand in their own processes)",
        "records_written": sent_total,
        "records_read": read,
        "records_commanded": summary.commanded,
        "dropped": int(dropped),
        "driver_lost": int(stats.lost),
        "superseded": superseded,
        "unmatched": unmatched,
        "bus_images": len(images),
        "latency_ms": {
            "n": int(lat.size),
            "p50": round(float(np.percentile(lat, 50)), 3) if lat.size else None,
            "p99": round(p99, 3) if lat.size else None,
            "max": round(float(lat.max()), 3) if lat.size else None,
        },
        "glove_to_command_ms": _percentiles(to_command),
        "command_to_bus_ms": _percentiles(to_bus),
        "target_p99_ms": P99_TARGET_MS,
        "pass": bool(lat.size and p99 <= P99_TARGET_MS and dropped == 0),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=60.0, help="teleoperation time (default 60)")
    parser.add_argument("--rate", type=float, default=120.0, help="glove rate, Hz (default 120)")
    parser.add_argument("--can-rate", type=float, default=250.0, help="host CAN cycle rate, Hz (default 250)")
    parser.add_argument("--listen", type=int, help=argparse.SUPPRESS)  # the listener process
    parser.add_argument("--out", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.listen:
        _listen(args.listen, args.out)
        return
    print(json.dumps(run(args.seconds, args.rate, args.can_rate), indent=2))


if __name__ == "__main__":
    main()
