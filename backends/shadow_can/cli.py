r"""``handio virtual-hand`` and ``handio vcan-server``: the CAN test bench as its own processes.

:func:`add_parsers` adds them to ``handio`` (entry-point group ``handio.commands``)::

    handio vcan-server --port 29536
    handio virtual-hand --interface socketcand --host 127.0.0.1 --port 29536 --channel can0 \
        --bus classic --drop 0.05

Both print one ``ready ...`` line on stdout once serving (tests wait for it), and stop cleanly on
SIGTERM or SIGINT. With ``--plant mujoco`` the object is placed in the hand ``--place-after``
seconds (default 2.0) after the host's first command image, so that the host's BioTac tare
(about 1.06 s at the classic bus's 250 Hz) sees free fingertips; the ``ready`` line says when.
``--report FILE`` makes the virtual hand write its counters and watchdog times (JSON, hand-clock
seconds) when it stops.
"""

from __future__ import annotations

import argparse
import json
import re
import signal
import sys
import threading
import time
from pathlib import Path
from typing import Any

import can
import numpy as np

from backends.shadow_can.firmware import Faults, FirstOrderPlant, HandFirmware, MujocoPlant, Plant
from backends.shadow_can.protocol import CLASSIC_ONLY, load_protocol
from backends.shadow_can.virtual_hand import VirtualHand
from backends.vcan.server import SocketcandServer
from handio.canlog import BusLog, can_log, open_writer
from handio.canlog import log_path as can_log_path
from handio.cli_args import fraction, non_negative_float, non_negative_int, port, positive_float
from handio.errors import ConfigError
from handio.files import atomic_write, check_output
from handio.spec import load_hand_spec

DEFAULT_PLACE_AFTER_S = 2.0
"""``--plant mujoco``: seconds from the host's first command image to placing the object; twice
the host's default BioTac tare at 250 Hz (1.06 s), so the tare ends with the fingertips free."""


def add_parsers(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``virtual-hand`` and ``vcan-server`` subcommands (each sets ``func``)."""
    vh = subparsers.add_parser("virtual-hand", help="emulate the Shadow hand's firmware on a CAN bus")
    vh.add_argument("--interface", default="socketcand", help="python-can interface (default socketcand)")
    vh.add_argument("--channel", default="can0", help="python-can channel (default can0)")
    vh.add_argument("--host", default="127.0.0.1", help="socketcand server address")
    vh.add_argument("--port", type=port(), default=29536, help="socketcand server port")
    vh.add_argument("--bus", default=None, help="bus configuration: classic or fd (default: per interface)")
    vh.add_argument("--hand", default="shadow_e_right", help="hand spec name")
    vh.add_argument("--plant", choices=("first-order", "mujoco"), default="first-order")
    vh.add_argument("--scene", default="cylinder", help="MuJoCo scene for --plant mujoco")
    vh.add_argument("--tau", type=positive_float(), default=0.05, help="first-order time constant, s")
    vh.add_argument(
        "--place-after",
        type=non_negative_float(),
        default=None,
        metavar="SECONDS",
        help="--plant mujoco: place the object in the hand this many seconds after the "
        f"host's first command image, the fingertips free until then for the host's "
        f"BioTac tare (default {DEFAULT_PLACE_AFTER_S}; 0: at once)",
    )
    vh.add_argument("--drop", type=fraction(), default=0.0, help="fraction of frames lost each way")
    vh.add_argument("--delay", type=non_negative_float(), default=0.0, help="s before each status image goes out")
    vh.add_argument(
        "--flag",
        action="append",
        default=[],
        metavar="MOTOR:BITS",
        help="raise FLAGS bits on a motor slot, e.g. 3:0x2000 (H-bridge fault)",
    )
    vh.add_argument("--seed", type=non_negative_int(), default=0)
    vh.add_argument("--report", type=Path, default=None, help="write counters as JSON on exit")
    vh.add_argument(
        "--can-log",
        type=can_log_path,
        default=None,
        metavar="FILE",
        help="log every frame the hand sends and receives (.log candump, .asc, .blf)",
    )
    vh.set_defaults(func=cmd_virtual_hand)

    vs = subparsers.add_parser("vcan-server", help="loopback CAN bus over the socketcand protocol")
    vs.add_argument("--host", default="127.0.0.1", help="loopback address to bind (default 127.0.0.1)")
    vs.add_argument("--port", type=port(), default=29536, help="TCP port (0: pick a free one)")
    vs.add_argument(
        "--can-log",
        type=can_log_path,
        default=None,
        metavar="FILE",
        help="log every frame the server forwards, all channels (.log candump, .asc, .blf)",
    )
    vs.set_defaults(func=cmd_vcan_server)


_FLAG_BITS = re.compile(r"0[xX][0-9A-Fa-f]+|[1-9][0-9]*|0")


def _parse_flags(items: list[str]) -> dict[int, int]:
    flags: dict[int, int] = {}
    for item in items:
        motor, _, bits = item.partition(":")
        # int() would take "-1", "+3" and "1_0": the slot is decimal digits, the bits 0x hex or decimal.
        if not (motor.isascii() and motor.isdigit()) or not _FLAG_BITS.fullmatch(bits):
            raise ConfigError(f"--flag {item!r}: expected MOTOR:BITS, e.g. 3:0x2000")
        m, b = int(motor), int(bits, 0)
        if not 0 <= m < 20:
            raise ConfigError(f"--flag {item!r}: motor slot must be 0..19")
        if b > 0xFFFF:
            raise ConfigError(f"--flag {item!r}: FLAGS is a 16-bit word (at most 0xFFFF)")
        flags[m] = flags.get(m, 0) | b
    return flags


def _until_signal() -> threading.Event:
    stop = threading.Event()
    for sig in (signal.SIGTERM, signal.SIGINT):
        signal.signal(sig, lambda *_: stop.set())
    return stop


def cmd_virtual_hand(args: argparse.Namespace) -> int:
    """Run the virtual hand until SIGTERM/SIGINT."""
    if args.report is not None:  # checked now, not after the run
        check_output(args.report, "--report")
    spec = load_hand_spec(args.hand)
    bus_name = args.bus or ("classic" if args.interface in CLASSIC_ONLY else None)
    config = load_protocol().bus(bus_name)
    place_after = args.place_after
    if args.plant == "mujoco":
        place_after = DEFAULT_PLACE_AFTER_S if place_after is None else place_after
    elif place_after is not None:
        raise ConfigError(f"--place-after {place_after!r}: the {args.plant} plant holds no object to place")
    faults = Faults(drop=args.drop, delay=args.delay, flags=_parse_flags(args.flag))
    plant: Plant = (
        MujocoPlant(args.scene, spec, args.seed) if args.plant == "mujoco" else FirstOrderPlant(spec, args.tau)
    )
    firmware = HandFirmware(spec, plant, bus=bus_name, faults=faults, seed=args.seed, place_after=place_after)
    kwargs: dict[str, Any] = {}  # interface-specific can.Bus options
    if args.interface == "socketcand":
        kwargs.update(host=args.host, port=args.port, tcp_tune=True)
    elif config.fd:
        kwargs["fd"] = True
    bus = can.Bus(interface=args.interface, channel=args.channel, **kwargs)
    with can_log(args.can_log, bus):
        return _run_virtual_hand(args, bus, firmware, bus_name, place_after)


def _run_virtual_hand(
    args: argparse.Namespace, bus: can.BusABC, firmware: HandFirmware, bus_name: str | None, place_after: float | None
) -> int:
    hand = VirtualHand(bus, firmware)
    stop = _until_signal()
    hand.start()
    placement = "" if place_after is None else f" place_after={place_after:g}s"
    print(f"ready virtual-hand {args.interface}:{args.channel} bus={bus_name or 'default'}{placement}", flush=True)
    started = time.perf_counter()
    while not stop.wait(0.1) and hand.exception is None:
        pass
    hand.stop()
    if args.report is not None:
        fw = firmware
        report = {
            "uptime_s": time.perf_counter() - started,
            "stats": vars(fw.stats),
            "last_demand": fw.last_demand.tolist(),
            "halted_at": [None if np.isnan(t) else t for t in fw.halted_at],
            "positions": fw.plant.positions().tolist(),
            "placed_at": fw.placed_at,
            "send_errors": hand.send_errors,
        }
        atomic_write(args.report, json.dumps(report))
    if hand.exception is not None:
        print(f"virtual-hand: stopped on {hand.exception!r}", file=sys.stderr)
        return 1
    return 0


def cmd_vcan_server(args: argparse.Namespace) -> int:
    """Serve the loopback bus until SIGTERM/SIGINT."""
    log = BusLog(open_writer(args.can_log)) if args.can_log is not None else None
    server = SocketcandServer(args.host, args.port, on_frame=None if log is None else log.log)
    stop = _until_signal()
    try:
        server.start()
        print(f"ready vcan-server {server.host}:{server.port}", flush=True)
        stop.wait()
        server.stop()
    finally:
        if log is not None:
            log.stop()
    return 0
