"""``handio glove-emulator``: a CyberGlove on a pseudo-terminal, for drivers and recorders.

::

    handio glove-emulator                          22 sensors, prints the pty path
    handio glove-emulator --source synth:screw_cap --link /tmp/glove
    handio glove-emulator --source demo.csv --stream-at-open --fault garbage@200
    handio glove-emulator --glove3 --stream-at-open --fault noise@50 --fault vanish@500

Runs until Ctrl-C, SIGTERM (or ``--duration``); each prints the summary line and removes the
``--link`` it made.
"""

from __future__ import annotations

import argparse
import signal
import sys
import threading
import time

from backends.cyberglove.emulator import FAULTS, STATES, GloveEmulator
from handio.cli_args import non_negative_int, positive_float
from handio.errors import ConfigError

_EXTRA_FAULTS = {"vanish": "close the pty for good", "replug": "close the pty, back after 1 s"}


def add_parsers(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``glove-emulator`` subcommand to a ``handio`` argparse subparsers object."""
    faults = {**FAULTS, **_EXTRA_FAULTS}
    p = subparsers.add_parser(
        "glove-emulator",
        help="a CyberGlove on a pseudo-terminal",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog="faults (NAME@RECORD): "
        + "; ".join(f"{k}: {v}" for k, v in faults.items())
        + ". states (--state): "
        + "; ".join(f"{k}: {v}" for k, v in STATES.items()),
    )
    p.add_argument("--sensors", type=int, choices=(18, 22), default=22)
    p.add_argument(
        "--source",
        default="ramp",
        help="ramp (default), synth:SCENARIO[:SEED] (gist.synth), poses[:SEED[:DEAD,...]] (the "
        "calibration poses of handio calibrate, for rate=100), or a recording .csv",
    )
    p.add_argument("--stream-at-open", action="store_true", help="stream before anyone opens")
    p.add_argument("--glove3", action="store_true", help="with --stream-at-open: 16-bit 1S stream")
    p.add_argument(
        "--link",
        help="keep a symlink to the pty here (survives replug); the path must be absent or a symlink",
    )
    p.add_argument("--split-writes", action="store_true", help="write records in random pieces")
    p.add_argument(
        "--fault",
        action="append",
        default=[],
        metavar="NAME@RECORD",
        help="inject a fault into record RECORD, counted from 0 (repeatable)",
    )
    p.add_argument("--state", action="append", default=[], choices=sorted(STATES))
    p.add_argument("--duration", type=positive_float(), help="stop after this many seconds")
    p.add_argument("--seed", type=non_negative_int(), default=0)
    p.set_defaults(func=cmd_glove_emulator)


def _parse_faults(items: list[str]) -> list[tuple[int, str]]:
    known = {**FAULTS, **_EXTRA_FAULTS}
    out = []
    for item in items:
        name, _, at = item.partition("@")
        if name not in known:
            raise ConfigError(f"--fault {item!r}: unknown fault {name!r}; known: {sorted(known)}")
        if at and not (at.isascii() and at.isdigit()):  # int() would take "-5", "+5", "1_0"
            raise ConfigError(f"--fault {item!r}: RECORD {at!r} is not a record number (0, 1, 2 ...)")
        out.append((int(at or 0), name))
    return sorted(out)


def cmd_glove_emulator(args: argparse.Namespace) -> int:
    """Run the emulator until Ctrl-C, SIGTERM or ``--duration``; returns the exit status."""
    schedule = _parse_faults(args.fault)
    if any(name == "replug" for _, name in schedule) and not args.link:
        raise ConfigError("--fault replug@N needs --link: a new pty gets a new name")
    # The CLI, not the backend, reads what the emulator replays (a file, a synthetic demo).
    from handio.recording.glove_replay import load_frame_source

    emulator = GloveEmulator(
        sensors=args.sensors,
        source=load_frame_source(args.source),
        stream_at_open=args.stream_at_open,
        glove3=args.glove3,
        link=args.link,
        split_writes=args.split_writes,
        seed=args.seed,
    )
    for state in args.state:
        emulator.set_state(state)
    for at, name in schedule:  # before the glove starts: a stream at open writes at once
        if name in FAULTS:
            try:
                emulator.inject(name, at=at)
            except ValueError as exc:
                raise ConfigError(f"--fault {name}@{at}: {exc}") from None
    unplugs = [(at, name) for at, name in schedule if name not in FAULTS]
    end = None if args.duration is None else time.monotonic() + args.duration
    # SIGTERM (a service manager, a test's terminate()) ends the run as Ctrl-C does: through
    # the with-block, so the pty closes, the link is removed and the summary is printed.
    stop = threading.Event()
    previous = signal.signal(signal.SIGTERM, lambda *_: stop.set())
    try:
        return _serve(emulator, args, unplugs, end, stop)
    finally:
        signal.signal(signal.SIGTERM, previous)


def _serve(
    emulator: GloveEmulator,
    args: argparse.Namespace,
    unplugs: list[tuple[int, str]],
    end: float | None,
    stop: threading.Event,
) -> int:
    with emulator:
        sys.stdout.write(f"{emulator.port}\n")
        sys.stdout.flush()
        sys.stderr.write(
            f"CyberGlove emulator ({args.sensors} sensors, source {emulator.source.name}) on "
            f"{emulator.port}; Ctrl-C stops\n"
        )
        try:
            while not stop.is_set() and (end is None or time.monotonic() < end):
                while unplugs and emulator.next_record >= unplugs[0][0]:
                    _, name = unplugs.pop(0)
                    emulator.vanish(replug_after=1.0 if name == "replug" else None)
                time.sleep(0.005)
        except KeyboardInterrupt:
            pass
        why = "SIGTERM" if stop.is_set() else "stopped"
        sys.stderr.write(f"sent {emulator.sent_count} records ({why})\n")
    return 0
