r"""``handio calibrate`` and ``handio teleop``: calibrate a glove, then drive a hand with it.

::

    handio calibrate --glove cyberglove:///dev/ttyUSB0?rate=100 --out cal.yaml
    handio teleop --glove cyberglove:///dev/ttyUSB0?rate=120 --hand mujoco://cylinder \\
        --cal cal.yaml --view
    handio teleop --glove URL --hand 'shadow-can://?interface=socketcan&channel=can0' \\
        --cal cal.yaml --record demo.mcap

Exit status: 0 done, 2 bad input (a file, a URL, an option), 3 a device fault (the glove or
the hand did not open, a glove unplugged or a hand link lost during teleop, no display for
``--view``), 130 interrupted before teleop began. Ctrl-C during teleop is the normal stop (0).
"""

from __future__ import annotations

import argparse
import sys

from handio.cli.runs import report_failure, status_stream, stop_on_signals
from handio.cli_args import non_negative_float, positive_float
from handio.errors import HandIOError


def add_parsers(subparsers: argparse._SubParsersAction) -> None:
    """Add ``calibrate`` and ``teleop`` to a ``handio`` argparse subparsers object."""
    p = subparsers.add_parser(
        "calibrate",
        help="guided glove calibration: poses, fit, quality report",
        description="Guide the wearer through named poses (flat hand, fist, thumb across the palm, "
        "fingers spread, wrist extremes), each reached during --settle seconds and held for --hold "
        "seconds while live readings and a progress bar show; fit a gain and an offset per sensor "
        "and write Shadow's calibration YAML, with a per-sensor quality report (range, noise, "
        "saturation, dead sensors).",
    )
    p.add_argument("--glove", required=True, metavar="URL", help="glove URL, e.g. cyberglove:///dev/ttyUSB0?rate=100")
    p.add_argument("--out", required=True, metavar="YAML", help="calibration file to write")
    p.add_argument("--poses", metavar="YAML", help="pose sequence (default configs/gloves/calibration/poses.yaml)")
    p.add_argument(
        "--settle", type=non_negative_float(), default=1.5, metavar="S", help="s to reach each pose (default 1.5)"
    )
    p.add_argument("--hold", type=positive_float(), default=2.0, metavar="S", help="s each pose is held (default 2.0)")
    p.add_argument("--fallback", default="nominal", help="calibration kept for sensors that cannot be fitted")
    p.add_argument("--quiet", action="store_true", help="no prompts or live readings (the report still prints)")
    p.set_defaults(func=cmd_calibrate)

    p = subparsers.add_parser(
        "teleop",
        help="drive a hand with a glove, live (calibration, map, safety filter)",
        description="Glove records -> calibration -> glove-to-hand map -> safety filter -> hand, at "
        "the glove's rate, on any hand backend, with a status line. Stops safely (hold, then "
        "release) on Ctrl-C, --duration, a glove fault or a hand link fault.",
        epilog="exit status: 0 done, 2 bad input, 3 a device fault (named on stderr)",
    )
    p.add_argument("--glove", required=True, metavar="URL", help="glove URL")
    p.add_argument("--hand", required=True, metavar="URL", help="hand URL: mujoco://SCENE, shadow-can://...")
    p.add_argument("--cal", metavar="YAML", help="glove calibration (default: nominal)")
    p.add_argument(
        "--map",
        metavar="MAP",
        help="glove-to-hand map: rules .yaml or name (default glove_to_shadow), or a Shadow-format .txt matrix",
    )
    p.add_argument("--record", metavar="MCAP", help="record glove, hand targets and hand state here")
    p.add_argument("--duration", type=positive_float(), metavar="S", help="stop after this many seconds")
    p.add_argument(
        "--hold",
        type=non_negative_float(),
        default=1.0,
        metavar="S",
        help="s the last pose is held before the hand is released (default 1.0)",
    )
    p.add_argument(
        "--glove-timeout",
        type=positive_float(),
        default=0.5,
        metavar="S",
        help="s without a glove record that count as a glove fault (default 0.5)",
    )
    p.add_argument("--quiet", action="store_true", help="no status line")
    from handio.teleop.view import add_view_options

    add_view_options(p, video=False)
    p.set_defaults(func=cmd_teleop)


def cmd_calibrate(args: argparse.Namespace) -> int:
    """Run ``handio calibrate``; returns the exit status."""
    from handio.teleop.calibrate import format_report, run_calibrate

    try:
        result = run_calibrate(
            args.glove,
            args.out,
            poses_path=args.poses,
            settle_s=args.settle,
            hold_s=args.hold,
            fallback=args.fallback,
            status=status_stream(args),
        )
    except HandIOError as exc:
        return report_failure("calibrate", exc)
    print(format_report(result))
    print(f"calibration: {args.out}" + (f" ({len(result.warnings)} warning(s))" if result.warnings else ""))
    return 0


def cmd_teleop(args: argparse.Namespace) -> int:
    """Run ``handio teleop``; returns the exit status."""
    from handio.teleop.loop import open_and_run

    with stop_on_signals() as stop:
        try:
            summary = open_and_run(
                args.glove,
                args.hand,
                cal=args.cal,
                map_name=args.map,
                duration=args.duration,
                stop=stop,
                record=args.record,
                status=status_stream(args),
                glove_timeout=args.glove_timeout,
                hold_s=args.hold,
                view=args.view,
            )
        except HandIOError as exc:
            return report_failure("teleop", exc)
    lat = sorted(summary.latency_ms)
    p99 = lat[min(len(lat) - 1, int(0.99 * len(lat)))] if lat else float("nan")
    sys.stderr.write(
        f"teleop: {summary.records} glove records ({summary.rate:.1f} Hz), {summary.commanded} sent, "
        f"{summary.rejected} rejected, {summary.limited} target values limited, p99 latency {p99:.2f} ms; "
        f"stopped: {summary.stop_reason}; hand held {args.hold:g} s, then released\n"
    )
    if args.record:
        sys.stderr.write(f"recording: {args.record}\n")
    return 0
