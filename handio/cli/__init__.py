"""The ``handio`` command line: the door.

The door assembles the parser, runs the subcommand and maps handio's error tree to exit codes;
the commands live in their own modules (:mod:`handio.cli.sim`, :mod:`handio.cli.gist`, ...) and
in the backends, registered in :mod:`handio.cli.commands` and the ``handio.commands``
entry-point group. Only the module of the command that runs is imported.

::

    handio hands                         hand specs and backends found
    handio sim SCENE|URL --play FILE     stream a parameter file on a MuJoCo scene (or any hand)
    handio play FILE --hand URL          stream a parameter file to any hand
    handio demo                          the main job on the embedded default
    handio gist ...                      gist tools (extract, rank, segment, synth, state, check)
    handio learn TASK ...                gist-guided babbling learning (PSO, LSRS, CMA-ES)
    handio refine PARAMS --hand URL      refine on a hand with better/worse/equal answers
    handio record --glove URL --out F    record a data-glove into MCAP
    handio glove-emulator                a CyberGlove on a pseudo-terminal
    handio virtual-hand                  the Shadow hand's firmware, emulated on a CAN bus
    handio vcan-server                   a loopback CAN server speaking socketcand

Exit codes (README, "Errors and exit codes"): 0 ok; 1 the job ran and failed; 2 bad input
(a file, option or URL that handio refuses, one line on stderr); 3 hardware or link fault;
70 a bug in handio (the traceback is printed; please report it); 130 interrupted; 141 stdout's
reader went away (``handio hands | head -1``).
``handio --debug COMMAND ...`` (or ``HANDIO_DEBUG=1``) prints the traceback of any error.
"""

from __future__ import annotations

import argparse
import os
import sys
import traceback
from typing import NoReturn

from gist.optional import MissingDependency
from handio.cli.commands import add_commands
from handio.config import one_line as config_one_line
from handio.errors import (
    BackendNotAvailableError,
    ConfigError,
    DeviceTimeout,
    HandInitializationError,
    HandIOError,
    HandOperationError,
)

EXIT_OK, EXIT_FAILED, EXIT_BAD_INPUT, EXIT_FAULT, EXIT_BUG, EXIT_INTERRUPTED = 0, 1, 2, 3, 70, 130
"""The exit codes (module docstring); 70 is sysexits' EX_SOFTWARE, so that a script can tell
a bug in handio from a job that ran and failed (1)."""
EXIT_BROKEN_PIPE = 141
"""stdout's reader closed early: what a shell reports for a writer killed by SIGPIPE (128 + 13)."""

MAX_MESSAGE = 300
"""Longest error line, characters: a message quoting a huge value (a YAML alias bomb, a long
array) is cut, so that the one line stays readable in a terminal and a log."""


def one_line(text: str, limit: int = MAX_MESSAGE) -> str:
    """``text`` on one line of at most ``limit`` characters (:func:`handio.config.one_line`)."""
    return config_one_line(text, limit)


def exit_code(exc: BaseException) -> int:
    """The exit code for an error reaching :func:`main` (module docstring)."""
    if isinstance(exc, (ConfigError, BackendNotAvailableError, MissingDependency)):
        return EXIT_BAD_INPUT
    if isinstance(exc, (HandInitializationError, HandOperationError, DeviceTimeout)):
        return EXIT_FAULT
    if isinstance(exc, HandIOError):
        return EXIT_BAD_INPUT
    return EXIT_BUG


class ArgumentParser(argparse.ArgumentParser):
    """argparse with one-line errors: ``handio sim: error: argument --seed: ... (see --help)``.

    argparse prints the usage (several lines for a long command) above its error; the usage is
    what ``--help`` is for, and a bad option should read as every other bad input does. The
    subparsers inherit the class (``add_subparsers`` uses the parser's own type).
    """

    def error(self, message: str) -> NoReturn:
        """Print one line naming the option and the value, and exit 2."""
        self.exit(EXIT_BAD_INPUT, one_line(f"{self.prog}: error: {message} (see '{self.prog} --help')") + "\n")


def command_word(argv: list[str]) -> str | None:
    """The subcommand a command line runs: its first word that is not an option (``--debug``)."""
    return next((word for word in argv if not word.startswith("-")), None)


def build_parser(command: str | None = None) -> argparse.ArgumentParser:
    """The argument parser of the ``handio`` command.

    Args:
        command: the subcommand about to run: only its module is imported
            (:mod:`handio.cli.commands`); None adds every command.
    """
    parser = ArgumentParser(
        prog="handio",
        description="In-hand manipulation learning from human demonstration, on simulated "
        "and real Shadow hands (one typed hand interface; MuJoCo, CAN, CyberGlove backends).",
    )
    parser.add_argument(
        "--debug", action="store_true", help="print the traceback of an error (also: environment HANDIO_DEBUG=1)"
    )
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    add_commands(sub, command)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``handio`` console script; returns the exit code.

    handio's own errors print one line, ``handio: error: ...`` (at most :data:`MAX_MESSAGE`
    characters), and exit 2 for bad input or 3 for a hardware or link fault; any other
    exception is a bug in handio and prints its traceback with a request to report it (70).
    ``--debug`` prints the traceback of handio's errors too.
    """
    argv = sys.argv[1:] if argv is None else argv
    args = build_parser(command_word(argv)).parse_args(argv)
    debug = args.debug or os.environ.get("HANDIO_DEBUG", "") not in ("", "0")
    try:
        code = int(args.func(args) or 0)
        sys.stdout.flush()  # a closed pipe shows here, not in the interpreter's last flush
        return code
    except KeyboardInterrupt:
        print("handio: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except BrokenPipeError:
        # The reader of stdout went away (`handio hands | head -1`): not an error of the job.
        # Point stdout at /dev/null so that the interpreter's last flush does not fail again.
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return EXIT_BROKEN_PIPE
    except (HandIOError, MissingDependency) as exc:
        if debug:
            traceback.print_exc()
        print(one_line(f"handio: error: {exc}"), file=sys.stderr)
        return exit_code(exc)
    except Exception as exc:  # a bug: every bad input should have been a HandIOError
        traceback.print_exc()
        print(
            one_line(
                f"handio: internal error ({type(exc).__name__}): this is a bug in handio; please "
                "report it with the command line and the traceback above"
            ),
            file=sys.stderr,
        )
        return EXIT_BUG


if __name__ == "__main__":
    sys.exit(main())
