"""``handio record`` and ``handio export``: glove recordings in MCAP, and CSV on one time base.

::

    handio record --glove cyberglove:///dev/ttyUSB0?rate=100 --out demo.mcap
    handio record --glove URL --tactile URL --duration 60 --out demo.mcap
    handio record --glove URL --out demo.mcap --split 10s   demo.000.mcap, demo.001.mcap ...
    handio record --repair demo.mcap     give a cut last segment its summary and footer
    handio export demo.mcap --out demo.csv [--rate 20] [--method previous]

``record`` shows a live status line (rate, lost records, errors, elapsed) on stderr and stops
on Ctrl-C, SIGTERM or ``--duration``, closing the file properly; a SIGKILL leaves a file that
loses at most the last ``--chunk-interval`` seconds. With ``--split`` every closed segment is a
whole MCAP file (summary and footer) that any MCAP tool opens even after a SIGKILL; ``export``
and ``gist extract`` read ``demo.mcap`` as all its segments. A glove that sends nothing for more
than a second is reported at once, and the recording ends with exit status 3.
"""

from __future__ import annotations

import argparse
import re
import sys

from handio.cli.gist import writing
from handio.cli.runs import report_failure, status_stream, stop_on_signals
from handio.cli_args import finite_float, positive_float
from handio.errors import ConfigError, HandIOError
from handio.files import check_output
from handio.recording.record import export_csv, read_mcap, record, resample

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
    p.add_argument("--glove", help="glove URL, e.g. cyberglove:///dev/ttyUSB0 (required to record)")
    p.add_argument("--tactile", action="append", default=[], help="tactile URL (repeatable)")
    p.add_argument("--out", help="MCAP file to write (required to record)")
    p.add_argument(
        "--split",
        type=_split_interval,
        metavar="INTERVAL",
        help="write segments of this length (10s, 5m, 1h; at least 1 s): OUT.000.mcap, OUT.001.mcap ...",
    )
    p.add_argument(
        "--repair",
        metavar="RECORDING",
        help="rewrite a recording cut short (its last segment) with summary and footer; "
        "the original is kept as FILE.bak",
    )
    p.add_argument("--duration", type=positive_float(), help="seconds to record (default: until Ctrl-C)")
    p.add_argument(
        "--chunk-interval",
        type=positive_float(60.0),
        default=0.25,
        help="s between chunk flushes, at most 60 (default 0.25)",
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


_UNITS = {"": 1.0, "s": 1.0, "m": 60.0, "min": 60.0, "h": 3600.0}


def _split_interval(text: str) -> float:
    """``--split``: ``10s``, ``2.5m``, ``1h`` or plain seconds; at least 1 s."""
    m = re.fullmatch(r"\s*(\d+(?:\.\d*)?)\s*(s|m|min|h|)\s*", text)
    if not m:
        raise argparse.ArgumentTypeError(f"{text!r}: expected a length such as 10s, 5m or 1h")
    seconds = float(m.group(1)) * _UNITS[m.group(2)]
    if not 1.0 <= seconds <= 86400.0:
        raise argparse.ArgumentTypeError(f"{text!r}: a segment lasts 1 s to 24 h")
    return seconds


def _cmd_repair(args: argparse.Namespace) -> int:
    from handio.recording.segments import repair

    if args.glove or args.out:
        raise ConfigError("--repair rewrites a recording; it takes no --glove or --out")
    done = repair(args.repair)
    if done is None:
        sys.stderr.write(f"{args.repair}: already whole (summary and footer); nothing to do\n")
    elif not done[0].exists():
        sys.stderr.write(f"{done[0]} held no whole chunk (killed as it began); moved to {done[0]}.bak\n")
    else:
        path, count = done
        sys.stderr.write(f"repaired {path}: {count} messages, with summary and footer; the original is {path}.bak\n")
    return 0


def cmd_record(args: argparse.Namespace) -> int:
    """Run ``handio record``; returns the exit status.

    A bad argument raises :class:`ConfigError` (the main CLI prints it, exit 2); a device that
    fails, or a glove that stalled for more than a second, returns 3 after the recording so far
    was closed properly.
    """
    if args.repair:
        return _cmd_repair(args)
    if not args.glove or not args.out:
        raise ConfigError("handio record needs --glove URL and --out FILE (or --repair RECORDING)")
    check_output(args.out, "--out")
    if args.split is not None:
        from handio.recording.segments import check_new_recording, segment_path

        check_output(segment_path(args.out, 0), "--out")
        check_new_recording(args.out)
    with stop_on_signals() as stop:
        try:
            summary = record(
                args.glove,
                args.out,
                tactile_urls=args.tactile,
                duration=args.duration,
                chunk_interval=args.chunk_interval,
                status=status_stream(args),
                stop=stop,
                split=args.split,
                warn=sys.stderr,
            )
        except ConfigError:
            raise
        except HandIOError as exc:
            return report_failure("record", exc)
    where = summary.path if len(summary.files) <= 1 else f"{len(summary.files)} segments {summary.files[0]} ..."
    sys.stderr.write(
        f"wrote {where}: {summary.records} glove records ({summary.rate:.1f} Hz), "
        f"{summary.lost} lost, {summary.errors} errors\n"
    )
    if summary.stalls:
        sys.stderr.write(
            f"handio record: the glove stopped streaming {summary.stalls} time(s) for more than "
            "1 s during the recording (exit status 3)\n"
        )
        return 3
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
    sys.stderr.write(f"wrote {args.out}: {len(table.times)} rows x {len(table.columns)} columns{note}\n")
    return 0
