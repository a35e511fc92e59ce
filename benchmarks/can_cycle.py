"""Host cycle over the Shadow CAN protocol: achieved rate, cycle-time and round-trip p50/p99,
lost-cycle rate, and the computed bus load of each configuration. Prints JSON.

    .venv/bin/python benchmarks/can_cycle.py [--seconds 3]

Transports: python-can's in-process ``virtual`` bus (virtual hand in a thread of this process,
so both share one interpreter lock), and the loopback socketcand server with the virtual hand in
its own process (classic frames only, see backends.vcan). The computed bus load is what the
configuration would occupy on a real bus at the requested rate; the virtual transports have no
bit rate, so a load above 100 % still runs there.
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import can
import numpy as np

from backends.shadow_can import HandFirmware, ShadowCanHand, VirtualHand, bus_load, load_dbc, load_protocol, max_rate

HANDIO = str(Path(sys.executable).parent / "handio")  # the installed console script

ROOT = Path(__file__).resolve().parents[1]


def _measure(hand: ShadowCanHand, seconds: float) -> dict:
    goal = (hand.spec.actuator_lower + hand.spec.actuator_upper) / 2
    hand.command(goal)
    time.sleep(0.3)  # settle
    hand.periods.clear()
    hand.round_trips.clear()
    before = hand.link
    began = time.perf_counter()
    while time.perf_counter() - began < seconds:
        hand.command(goal)
        time.sleep(0.02)
    elapsed = time.perf_counter() - began
    after = hand.link
    sent = after.cycles_sent - before.cycles_sent
    lost = after.lost_cycles - before.lost_cycles
    periods = np.array(hand.periods) * 1e3
    trips = np.array(hand.round_trips) * 1e3
    return {
        "achieved_hz": round(sent / elapsed, 1),
        "cycle_time_ms_p50": round(float(np.percentile(periods, 50)), 3),
        "cycle_time_ms_p99": round(float(np.percentile(periods, 99)), 3),
        "round_trip_ms_p50": round(float(np.percentile(trips, 50)), 3) if trips.size else None,
        "round_trip_ms_p99": round(float(np.percentile(trips, 99)), 3) if trips.size else None,
        "lost_cycle_rate": round(lost / max(sent, 1), 4),
    }


def _in_process(bus: str, rate: float, seconds: float) -> dict:
    channel = f"bench-{bus}-{rate}"
    virtual = VirtualHand(can.Bus(interface="virtual", channel=channel), HandFirmware(bus=bus)).start()
    try:
        with ShadowCanHand(interface="virtual", channel=channel, bus_config=bus, rate_hz=rate) as hand:
            return _measure(hand, seconds)
    finally:
        virtual.stop()


def _start(*args: str) -> tuple[subprocess.Popen, str]:
    proc = subprocess.Popen(
        [HANDIO, *args], cwd=ROOT, stdout=subprocess.PIPE,
        text=True, env={**os.environ, "PYTHONUNBUFFERED": "1"},
    )
    return proc, proc.stdout.readline().strip()


def _stop(proc: subprocess.Popen) -> None:
    proc.send_signal(signal.SIGTERM)
    proc.wait(10)
    proc.stdout.close()


def _loopback(rate: float, seconds: float) -> dict:
    server, ready = _start("vcan-server", "--port", "0")
    port = ready.rsplit(":", 1)[1]
    hand_proc, _ = _start("virtual-hand", "--interface", "socketcand", "--port", port, "--bus", "classic")
    try:
        with ShadowCanHand(
            interface="socketcand", channel="can0", bus_config="classic", rate_hz=rate,
            bus_options={"host": "127.0.0.1", "port": int(port), "tcp_tune": True},
        ) as hand:
            return _measure(hand, seconds)
    finally:
        _stop(hand_proc)
        _stop(server)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=3.0, help="measuring time per run")
    args = parser.parse_args()
    db, protocol = load_dbc(), load_protocol()
    loads = {
        name: {
            "per_cycle_us": round(1e6 * (bus_load(db, cfg, 1.0) - bus_load(db, cfg, 0.0)), 1),
            "load_at_hz": {str(r): round(bus_load(db, cfg, r), 4) for r in (250, 500, 1000)},
            "max_rate_hz_at_70pct": round(max_rate(db, cfg), 1),
            "default_rate_hz": cfg.rate_hz,
        }
        for name, cfg in protocol.buses.items()
    }
    runs = []
    for rate in (500.0, 1000.0):
        for bus in ("fd", "classic"):
            runs.append({"transport": "virtual (in-process)", "bus": bus, "rate_hz": rate,
                         "bus_load": loads[bus]["load_at_hz"][str(int(rate))], **_in_process(bus, rate, args.seconds)})
        runs.append({"transport": "socketcand loopback (3 processes)", "bus": "classic", "rate_hz": rate,
                     "bus_load": loads["classic"]["load_at_hz"][str(int(rate))], **_loopback(rate, args.seconds)})
    print(json.dumps({"machine_cpus": os.cpu_count(), "bus_configurations": loads, "runs": runs}, indent=2))


if __name__ == "__main__":
    main()
