"""Host cycle over the Shadow CAN protocol, measured against its schedule, with and without a CPU
load. Prints JSON.

    .venv/bin/python benchmarks/can_cycle.py [--seconds 10] [--config NAME ...] [--load none|busy ...]

Only public API: the driver's :meth:`~backends.shadow_can.ShadowCanHand.link_health` window (a
:class:`handio.health.LinkHealth`), the :class:`~handio.interface.HandInterface` a user script
drives (a new demand every 20 ms, as a 50 Hz policy sends them), and a bus log written by
:func:`handio.canlog.can_log` and read back with ``can.LogReader``, which counts from outside
what went on the bus.

Each run reports, over its measuring window: ``cycles_sent``; ``late_starts`` (cycles that
started more than half a period after their slot), ``skipped`` (slots without a cycle) and
``held`` (ticks held back for a full pipeline of unanswered images);
jitter against the schedule (start minus slot time) p50/p99/max; ``lost`` (cycles whose complete
status image never came within the driver's 50 ms ``answer_timeout``, or came with a frame
missing) and ``late`` (came after it); ``after_next_sync`` (complete and in time, but after the
next cycle's command had gone out: the driver pipelines cycles and uses these, the strict
"answered before the next sync" measure counts them lost, reported as ``lost_strict``); the round
trip p50/p99/max (command out to complete image in); and from the bus log, the command images
sent and those whose echo never came back. The baseline, in the same run: each configuration
idle, and ``sleep-floor``. Each configuration runs once idle and once under a bounded load the
benchmark starts itself: one busy Python process per core for the run's length, killed at its end.

Configurations (``--config``):

* ``sleep-floor``: a cycle thread that does nothing but keep a 1 kHz :class:`Schedule` (no bus,
  no hand): the jitter floor this machine and interpreter give any Python cycle thread.
* ``virtual-fd-inprocess``: CAN FD at 1 kHz on python-can's in-process ``virtual`` bus, the
  virtual hand in a thread of this process (host and firmware under one interpreter lock).
* ``socketcand-classic``: the default configuration across processes: classic CAN at 250 Hz
  through the loopback socketcand server (``handio vcan-server``) with ``handio virtual-hand``
  in its own process (three processes; socketcand carries classic frames only), opened from the
  README's URL.
* ``pair-fd-process``: CAN FD at 1 kHz with the virtual hand in its own process, over a Unix
  ``SOCK_SEQPACKET`` socket pair carrying FD frames (a benchmark-only transport: there is no
  SocketCAN ``vcan`` here, and socketcand has no FD frames).
"""

from __future__ import annotations

import argparse
import json
import os
import select
import signal
import socket
import struct
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

import can
import numpy as np

from backends.shadow_can import (
    HandFirmware,
    ShadowCanCodec,
    ShadowCanHand,
    VirtualHand,
    bus_load,
    load_dbc,
    load_protocol,
)
from backends.shadow_can.schedule import Schedule
from handio.canlog import can_log, read_log
from handio.registry import open_hand
from handio.testing import ReadyProcess

ROOT = Path(__file__).resolve().parents[1]
CONFIGS = ("sleep-floor", "virtual-fd-inprocess", "socketcand-classic", "pair-fd-process")
_HEADER = struct.Struct("<IB")
"""Socket-pair frame header: arbitration id, flags (1 extended, 2 FD, 4 bit-rate switch)."""


class SocketPairBus(can.BusABC):
    """CAN frames (classic or FD) over one end of a Unix ``SOCK_SEQPACKET`` socket pair: one
    datagram per frame, so two processes on this machine share a bus without any network.

    Args:
        sock: this process's end of the pair.
    """

    def __init__(self, sock: socket.socket) -> None:
        self._sock = sock
        super().__init__(channel="pair")

    def send(self, msg: can.Message, timeout: float | None = None) -> None:
        """Send one frame (the pair's buffer absorbs bursts; a full one blocks)."""
        flags = int(msg.is_extended_id) | int(msg.is_fd) << 1 | int(msg.bitrate_switch) << 2
        try:
            self._sock.send(_HEADER.pack(msg.arbitration_id, flags) + bytes(msg.data))
        except OSError as exc:
            raise can.CanOperationError(f"socket pair: {exc}") from exc

    def _recv_internal(self, timeout: float | None) -> tuple[can.Message | None, bool]:
        ready, _, _ = select.select([self._sock], [], [], timeout)
        if not ready:
            return None, False
        try:
            data = self._sock.recv(_HEADER.size + 64)
        except OSError as exc:
            raise can.CanOperationError(f"socket pair: {exc}") from exc
        if not data:
            raise can.CanOperationError("socket pair: the other end closed")
        frame_id, flags = _HEADER.unpack_from(data)
        msg = can.Message(
            timestamp=time.time(),
            arbitration_id=frame_id,
            is_extended_id=bool(flags & 1),
            is_fd=bool(flags & 2),
            bitrate_switch=bool(flags & 4),
            data=data[_HEADER.size :],
        )
        return msg, False

    def shutdown(self) -> None:
        """Close this end."""
        super().shutdown()
        self._sock.close()


def _cpu_s(pid: int | None) -> float:
    """CPU time (user + system) a process used so far, s: this one's, or ``pid``'s from /proc."""
    if pid is None:
        t = os.times()
        return t.user + t.system
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def _ms(values: tuple[float, float, float] | None) -> list[float] | None:
    return None if values is None else [round(v * 1e3, 3) for v in values]


def _measure(hand: ShadowCanHand, seconds: float, hand_pid: int | None = None) -> dict:
    """A user script's pace: a new demand every 20 ms, as a 50 Hz policy sends them.

    Besides the cycle figures, the CPU time per cycle sent of this process (host driver, and
    the in-process hand where there is one) and of the hand's process: what bounds the rate
    on an idle machine, whatever else runs.
    """
    goal = (hand.spec.actuator_lower + hand.spec.actuator_upper) / 2
    hand.command(goal)
    time.sleep(0.5)  # settle
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "bus.log"  # candump: the cheapest writer; ids tell the direction
        with can_log(path, hand):
            cpu0, hand0 = _cpu_s(None), _cpu_s(hand_pid) if hand_pid else 0.0
            hand.link_health(reset=True)
            began = time.perf_counter()
            while time.perf_counter() - began < seconds:
                hand.command(goal)
                time.sleep(0.02)
            health = hand.link_health()
            cpu1, hand1 = _cpu_s(None), _cpu_s(hand_pid) if hand_pid else 0.0
        logged = _from_log(path, hand.codec)
    n = max(health.cycles_sent, 1)
    figures = {
        "cycles_sent": health.cycles_sent,
        "late_starts": health.late_starts,
        "skipped": health.skipped,
        "held": health.held,
        "lost": health.lost,
        "late": health.late,
        "lost_rate": round(health.untimely / n, 5),
        "after_next_sync": health.after_next_sync,
        "lost_strict": health.untimely + health.after_next_sync,
        "lost_strict_rate": round((health.untimely + health.after_next_sync) / n, 5),
        "link_losses": health.link_losses,
        "jitter_ms_p50_p99_max": _ms(health.jitter_s),
        "round_trip_ms_p50_p99_max": _ms(health.round_trip_s),
        "longest_gap_ms": round(health.longest_gap_s * 1e3, 3),
        **logged,
        "cpu_ms_per_cycle_this_process": round((cpu1 - cpu0) * 1e3 / n, 3),
    }
    if hand_pid:
        figures["cpu_ms_per_cycle_hand_process"] = round((hand1 - hand0) * 1e3 / n, 3)
    return figures


def _from_log(path: Path, codec: ShadowCanCodec) -> dict:
    """What the bus log shows: command images sent (their close frames) and, of those, the ones
    whose echo never came back (the last 0.1 s left out: answers still on their way).
    """
    sent: dict[int, float] = {}
    echoed: set[int] = set()
    for msg in read_log(path):
        if msg.arbitration_id == codec.command_close_id:
            sent[int(codec.decode(msg)[1]["Cycle"])] = msg.timestamp
        elif msg.arbitration_id == codec.status_close_id:
            echoed.add(int(codec.decode(msg)[1]["Echo"]))
    end = max(sent.values(), default=0.0) - 0.1
    judged = [c for c, at in sent.items() if at <= end]
    return {"log_images_sent": len(sent), "log_unanswered": sum(c not in echoed for c in judged)}


def _sleep_floor(seconds: float, rate: float = 1000.0) -> dict:
    """The ``sleep-floor`` configuration: an empty cycle on a :class:`Schedule`, in a thread
    (as the driver's), while the main thread sleeps.
    """
    schedule = Schedule(1.0 / rate, time.perf_counter())
    stop = threading.Event()

    def loop() -> None:
        while not stop.is_set():
            slot = schedule.next_slot(time.perf_counter())
            wait = slot.at - time.perf_counter()
            if wait > 0 and stop.wait(wait):
                break
            schedule.begin(slot, time.perf_counter())

    thread = threading.Thread(target=loop, daemon=True)
    thread.start()
    time.sleep(seconds)
    stop.set()
    thread.join()
    lateness = np.array(schedule.lateness) * 1e3
    return {
        "cycles_sent": schedule.started,
        "late": schedule.late,
        "late_rate": round(schedule.late / max(schedule.started, 1), 5),
        "skipped_slots": schedule.skipped,
        "jitter_ms_p50": round(float(np.percentile(lateness, 50)), 3),
        "jitter_ms_p99": round(float(np.percentile(lateness, 99)), 3),
        "jitter_ms_max": round(float(lateness.max()), 3),
    }


def _run(config: str, seconds: float) -> dict:
    if config == "sleep-floor":
        return _sleep_floor(seconds)
    if config == "virtual-fd-inprocess":
        channel = f"bench-{time.monotonic_ns()}"
        virtual = VirtualHand(can.Bus(interface="virtual", channel=channel), HandFirmware(bus="fd")).start()
        try:
            with ShadowCanHand(
                interface="virtual", channel=channel, bus_config="fd", rate_hz=1000.0, connect_timeout=10
            ) as hand:
                return _measure(hand, seconds)
        finally:
            virtual.stop()
    if config == "socketcand-classic":
        server = ReadyProcess("vcan-server", "--port", "0", cwd=str(ROOT))
        port = server.ready.rsplit(":", 1)[1]
        hand_proc = ReadyProcess(
            "virtual-hand", "--interface", "socketcand", "--port", port, "--bus", "classic", cwd=str(ROOT)
        )
        try:
            url = f"shadow-can://?interface=socketcand&host=127.0.0.1&port={port}&channel=can0"
            with open_hand(url) as hand:
                assert isinstance(hand, ShadowCanHand)
                return _measure(hand, seconds, hand_proc.proc.pid)
        finally:
            hand_proc.stop()
            server.stop()
    ours, theirs = socket.socketpair(socket.AF_UNIX, socket.SOCK_SEQPACKET)
    hand_proc = subprocess.Popen(
        [sys.executable, __file__, "--serve-hand", str(theirs.fileno())],
        cwd=ROOT,
        pass_fds=[theirs.fileno()],
        stdout=subprocess.PIPE,
        text=True,
    )
    assert hand_proc.stdout is not None
    hand_proc.stdout.readline()  # "ready": its imports can take seconds on a loaded machine
    theirs.close()
    try:
        with ShadowCanHand(SocketPairBus(ours), bus_config="fd", rate_hz=1000.0, connect_timeout=10) as hand:
            return _measure(hand, seconds, hand_proc.pid)
    finally:
        hand_proc.terminate()
        hand_proc.wait(10)
        hand_proc.stdout.close()


def _serve_hand(fd: int) -> None:
    """The ``pair-fd-process`` virtual hand: FD firmware on the inherited socket-pair end."""
    if "HANDIO_BENCH_SWITCH_INTERVAL" in os.environ:
        sys.setswitchinterval(float(os.environ["HANDIO_BENCH_SWITCH_INTERVAL"]))
    signal.signal(signal.SIGTERM, lambda *_: sys.exit(0))
    bus = SocketPairBus(socket.socket(fileno=fd))
    firmware = HandFirmware(bus="fd")
    print("ready", flush=True)
    try:
        VirtualHand(bus, firmware).run()
    finally:
        bus.shutdown()


def _with_load(load: bool, run):
    """Run ``run()`` with one busy process per core (killed at the end) when ``load``."""
    busy = [subprocess.Popen([sys.executable, "-c", "while True: pass"]) for _ in range(os.cpu_count() or 2) if load]
    try:
        return run()
    finally:
        for proc in busy:
            proc.kill()
            proc.wait()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=10.0, help="measuring time per run, s (figures: 60)")
    parser.add_argument("--config", choices=CONFIGS, action="append", help="configurations (default: all)")
    parser.add_argument("--load", choices=("none", "busy"), action="append", help="CPU loads (default: both)")
    parser.add_argument(
        "--switch-interval",
        type=float,
        default=None,
        metavar="SECONDS",
        help="sys.setswitchinterval in every benchmark process (default: Python's 0.005 s)",
    )
    parser.add_argument("--serve-hand", type=int, default=None, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.switch_interval is not None:
        # How long a thread that wants the interpreter lock waits before the holder must let go:
        # the floor of a waiting cycle thread's wake-up latency while another thread computes.
        sys.setswitchinterval(args.switch_interval)
        os.environ["HANDIO_BENCH_SWITCH_INTERVAL"] = str(args.switch_interval)
    if args.serve_hand is not None:
        _serve_hand(args.serve_hand)
        return
    db, protocol = load_dbc(), load_protocol()
    runs = []
    for config in args.config or CONFIGS:
        for load in args.load or ("none", "busy"):
            bus = "classic" if config == "socketcand-classic" else "fd"
            cfg = protocol.bus(bus)
            rate = 250.0 if bus == "classic" else 1000.0
            before = os.getloadavg()[0]
            try:
                figures = _with_load(load == "busy", lambda c=config: _run(c, args.seconds))
            except Exception as exc:  # noqa: BLE001 - a failed run is a figure too
                figures = {"error": f"{type(exc).__name__}: {exc}"}
            runs.append(
                {
                    "config": config,
                    "load": load,
                    "rate_hz": rate,
                    "bus": None if config == "sleep-floor" else bus,
                    "seconds": args.seconds,
                    **figures,
                    "bus_load": None if config == "sleep-floor" else round(bus_load(db, cfg, rate), 4),
                    "loadavg_1min_before_after": [round(before, 2), round(os.getloadavg()[0], 2)],
                }
            )
            print(json.dumps(runs[-1]), file=sys.stderr, flush=True)
    print(
        json.dumps(
            {
                "machine_cpus": os.cpu_count(),
                "python": sys.version.split()[0],
                "switch_interval_s": sys.getswitchinterval(),
                "runs": runs,
            },
            indent=2,
        )
    )


if __name__ == "__main__":
    main()
