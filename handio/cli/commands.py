"""Where the ``handio`` subcommands come from, and loading only the one that runs.

A subcommand is added by a *registrant*, a function ``add(subparsers)`` that adds one or more
subcommands to the door's argparse subparsers, each setting ``func(args) -> exit code``.
handio's own registrants are listed in :data:`BUILTIN`; a backend (built-in or third-party)
contributes its commands through the entry-point group ``handio.commands``, as it contributes
its hand classes through ``handio.backends`` (:mod:`handio.registry`)::

    [project.entry-points."handio.commands"]
    my-bench = "my_package.cli:add_parsers"     # the name is the subcommand it adds

A registrant's module is imported only when its command runs (or when every command is listed,
``handio --help``), so that ``handio gist extract`` does not pay for python-can, cantools or
MuJoCo. A registrant listed under several names (one function adding two subcommands) is
called once. handio's own names come first: a plugin cannot replace ``handio sim``. A plugin
whose import fails, or that does not add the command it is named for, still shows in the list
and exits 2 with the reason when run, as ``handio hands`` shows an unavailable backend.
"""

from __future__ import annotations

import argparse
import importlib
from collections.abc import Callable
from importlib.metadata import entry_points
from typing import Any

from handio.errors import BackendNotAvailableError

ENTRY_POINT_GROUP = "handio.commands"

BUILTIN: dict[str, str] = {
    "hands": "handio.cli.hands:add_parsers",
    "sim": "handio.cli.sim:add_sim_parser",
    "play": "handio.cli.sim:add_play_parser",
    "demo": "handio.cli.demo:add_parsers",
    "learn": "handio.cli.learn:add_learn_parser",
    "refine": "handio.cli.refine:add_refine_parser",
    "record": "handio.cli.record:add_parsers",
    "export": "handio.cli.record:add_parsers",
    "calibrate": "handio.cli.teleop:add_parsers",
    "teleop": "handio.cli.teleop:add_parsers",
    # The emulator is the backend's, but what it replays (recordings, synthetic demonstrations,
    # calibration poses) comes from handio's wings, so the command lives up here.
    "glove-emulator": "handio.cli.glove_emulator:add_parsers",
    "gist": "handio.cli.commands:add_gist_parsers",
}
"""handio's own subcommands: name -> ``"module:registrant"``, in the order ``--help`` lists them."""

Registrant = Callable[[Any], object]


def add_gist_parsers(subparsers: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """The ``gist`` group: the action-gist tools and the state-gist tools (``state``, ``check``)."""
    from handio.cli.gist import add_gist_parser
    from handio.cli.state import add_state_parsers

    gist = add_gist_parser(subparsers)
    add_state_parsers(next(a for a in gist._actions if isinstance(a, argparse._SubParsersAction)))


def available_commands() -> dict[str, str]:
    """Subcommand -> ``"module:registrant"``: handio's own, then the entry points' (sorted by name)."""
    found = dict(BUILTIN)
    for ep in sorted(entry_points(group=ENTRY_POINT_GROUP), key=lambda e: e.name):
        found.setdefault(ep.name, ep.value)
    return found


def _load(target: str) -> Registrant:
    module, _, name = target.partition(":")
    return getattr(importlib.import_module(module), name)  # type: ignore[no-any-return]


def _unavailable(subparsers: argparse._SubParsersAction, name: str, reason: str) -> None:  # type: ignore[type-arg]
    """A command that cannot be loaded: listed, and exit 2 with ``reason`` when run."""

    def refuse(args: argparse.Namespace) -> int:
        raise BackendNotAvailableError(f"command {name!r}: {reason}")

    # No option prefix: whatever follows (options included) is taken, so the reason is what shows.
    p = subparsers.add_parser(name, help=f"(unavailable: {reason})", add_help=False, prefix_chars="\0")
    p.add_argument("rest", nargs="*", help=argparse.SUPPRESS)
    p.set_defaults(func=refuse)


def add_commands(subparsers: argparse._SubParsersAction, only: str | None = None) -> None:  # type: ignore[type-arg]
    """Add the subcommands to ``subparsers``: only ``only``'s registrant if it names one, else all.

    Args:
        subparsers: the door's subparsers action.
        only: the subcommand about to run (the first word of the command line), or None to
            add every command (``--help``, no command, an unknown one: argparse lists them).
    """
    commands = available_commands()
    wanted = [only] if only in commands else list(commands)
    called: set[str] = set()
    for name in wanted:
        target = commands[name]
        if name in subparsers.choices:
            continue  # added by a registrant called under another name
        if target not in called:
            called.add(target)
            try:
                _load(target)(subparsers)
            except ImportError as exc:  # a plugin's missing dependency: that command only
                _unavailable(subparsers, name, f"{target} cannot be imported ({exc})")
                continue
        if name not in subparsers.choices:
            _unavailable(subparsers, name, f"{target} did not add the command {name!r}")
