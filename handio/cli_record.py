"""``handio record`` and ``handio export``: glove recordings in MCAP, and CSV on one time base.

::

    handio record --glove cyberglove:///dev/ttyUSB0?rate=100 --out demo.mcap
    handio record --glove URL --tactile URL --duration 60 --out demo.mcap
    handio export demo.mcap --out demo.csv [--rate 20] [--method previous]

``record`` shows a live status line (rate, lost records, errors, elapsed) on stderr and stops
on Ctrl-C, SIGTERM or ``--duration``, closing the file properly; a SIGKILL leaves a file that
loses at most the last ``--chunk-interval`` seconds.
"""

from __future__ import annotations

import argparse
import signal
import sys
import threading

from handio.cli_args import finite_float, positive_float
from handio.cli_gist import writing
from handio.errors import ConfigError, HandIOError
from handio.files import check_output
from handio.record import export_csv, read_mcap, record, resample

MAX_RATE_HZ = 10_000.0
"""Largest ``export --rate``: ten times the fastest glove or tactile stream handio reads."""


def add_parsers(subparsers: argparse._SubParsersAction) -> None:
    """Add ``record`` and ``export`` to a ``handio`` argparse subparsers object."""
    p = subparsers.add_parser(
        "record",
        help="record a glove (and tactile sensors) into MCAP",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("--glove", required=True, help="glove URL, e.g. cyberglove:///dev/ttyUSB0")
    p.add_argument("--tactile", action="append", default=[], help="tactile URL (repeatable)")
    p.add_argument("--out", required=True, help="MCAP file to write")
    p.add_argument(
        "--duration", type=positive_float(), help="seconds to record (default: until Ctrl-C)"
    )
    p.add_argument(
        "--chunk-interval",
        type=positive_float(60.0),
        default=0.5,
        help="s between chunk flushes, at most 60 (default 0.5)",
    )
    p.add_argument("--quiet", action="store_true", help="no status line")
    p.set_defaults(func=cmd_record)

    p = subparsers.add_parser(
        "export",
        help="resample an MCAP recording onto one time base and write CSV",
        description="Resample every stream of a recording onto one uniform time base (the "
        "glove's rate unless --rate) and write CSV, with each stream's original time stamps.",
    )
    p.add_argument("recording", help="MCAP file written by 'handio record'")
    p.add_argument("--out", required=True, help="CSV file to write")
    p.add_argument(
        "--rate",
        type=finite_float(0.0, MAX_RATE_HZ, low_open=True),
        help=f"time base rate, Hz, at most {MAX_RATE_HZ:g} (default: the glove's)",
    )
    p.add_argument("--method", choices=("linear", "previous"), default="linear")
    p.set_defaults(func=cmd_export)


def cmd_record(args: argparse.Namespace) -> int:
    """Run ``handio record``; returns the exit status.

    A bad argument raises :class:`ConfigError` (the main CLI prints it, exit 2); a device that
    fails returns 3 after the recording so far was closed properly.
    """
    check_output(args.out, "--out")
    stop = threading.Event()

    def on_signal(signum: int, frame: object) -> None:
        stop.set()

    previous = {s: signal.signal(s, on_signal) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        summary = record(
            args.glove,
            args.out,
            tactile_urls=args.tactile,
            duration=args.duration,
            chunk_interval=args.chunk_interval,
            status=None if args.quiet else sys.stderr,
            stop=stop,
        )
    except ConfigError:
        raise
    except HandIOError as exc:
        sys.stderr.write(f"\nhandio record: {exc}\n")
        return 3
    finally:
        for s, handler in previous.items():
            signal.signal(s, handler)
    sys.stderr.write(
        f"wrote {summary.path}: {summary.records} glove records ({summary.rate:.1f} Hz), "
        f"{summary.lost} lost, {summary.errors} errors\n"
    )
    return 0


def cmd_export(args: argparse.Namespace) -> int:
    """Run ``handio export``; returns the exit status.

    Raises:
        ConfigError: the output would overwrite the recording or cannot be written, or the
            recording is bad (the main CLI prints the line, exit 2).
    """
    check_output(args.out, "--out", inputs=[args.recording])
    recording = read_mcap(args.recording)
    table = resample(recording, args.rate, method=args.method)
    with writing("--out", args.out):
        export_csv(table, args.out)
    note = "" if recording.complete else " (file ends early: read up to its last whole chunk)"
    sys.stderr.write(
        f"wrote {args.out}: {len(table.times)} rows x {len(table.columns)} columns{note}\n"
    )
    return 0
