"""What the long-running commands (``record``, ``calibrate``, ``teleop``) share around their job.

A run stops cleanly on SIGINT or SIGTERM (:func:`stop_on_signals`), writes its status line to
stderr unless ``--quiet`` (:func:`status_stream`), and ends a device fault with one line after
that status line and exit status 3 (:func:`report_failure`; 2 for bad input).
"""

from __future__ import annotations

import argparse
import signal
import sys
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from typing import TextIO

from handio.errors import ConfigError, HandIOError


@contextmanager
def stop_on_signals() -> Iterator[threading.Event]:
    """An event set by SIGINT or SIGTERM while the block runs; the previous handlers come back after it."""
    stop = threading.Event()

    def on_signal(signum: int, frame: object) -> None:
        stop.set()

    previous = {s: signal.signal(s, on_signal) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield stop
    finally:
        for s, handler in previous.items():
            signal.signal(s, handler)


def status_stream(args: argparse.Namespace) -> TextIO | None:
    """Where the status line goes: stderr, or nowhere with ``--quiet``."""
    return None if args.quiet else sys.stderr


def report_failure(command: str, exc: HandIOError) -> int:
    """Write ``handio COMMAND: why`` on a line of its own (the status line may be unfinished); the exit status.

    Returns:
        2 for bad input (:class:`ConfigError`), 3 for a device or link fault.
    """
    sys.stderr.write(f"\nhandio {command}: {exc}\n")
    return 2 if isinstance(exc, ConfigError) else 3
