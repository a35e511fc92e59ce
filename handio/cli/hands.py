"""``handio hands``: the hand specs shipped and the backends found (entry-point group ``handio.backends``)."""

from __future__ import annotations

import argparse

from handio.config import builtin_config_dir
from handio.errors import HandIOError
from handio.registry import available_backends, backend_class
from handio.spec import load_hand_spec


def cmd_hands(args: argparse.Namespace) -> int:
    """List the hand specs and whether each backend's class imports; returns 0."""
    print("hand specs (configs/hands):")
    for path in sorted((builtin_config_dir() / "hands").glob("*.yaml")):
        spec = load_hand_spec(path.stem)
        print(f"  {spec.name:18s} {spec.side:5s} {spec.n_joints} joints, {spec.n_actuators} actuators")
    print("backends (entry-point group handio.backends):")
    for scheme, target in available_backends().items():
        try:
            backend_class(scheme)
            status = "ok"
        except HandIOError as exc:
            status = f"unavailable: {exc}"
        print(f"  {scheme + '://':14s} {target:36s} {status}")
    return 0


def add_parsers(subparsers: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Add ``hands``."""
    p = subparsers.add_parser("hands", help="list hand specs and backends found")
    p.set_defaults(func=cmd_hands)
