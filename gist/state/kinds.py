"""Every meta criterion in one discriminated union (the ``kind`` field picks the class in YAML/JSON)."""

from __future__ import annotations

from collections.abc import Iterable
from typing import Annotated

from pydantic import Field

from gist.action import FINGERS
from gist.state.contacts import Contact, ContactChange, ContactForce, FingertipsHolding, ForcesWithin
from gist.state.criteria import OrientationKept, PositionKept, PositionVaries, PositionWithin, Rotation, TiltWithin

Criterion = Annotated[
    PositionKept
    | OrientationKept
    | PositionWithin
    | PositionVaries
    | Rotation
    | TiltWithin
    | Contact
    | ContactForce
    | ContactChange
    | FingertipsHolding
    | ForcesWithin,
    Field(discriminator="kind"),
]
"""Any meta criterion; the ``kind`` field selects the class in YAML/JSON."""


def describe_signals(names: Iterable[str]) -> str:
    """Signal names for a message, each per-finger family written once: ``force.<finger>``."""
    out: list[str] = []
    for name in sorted(names):
        prefix, _, last = name.rpartition(".")
        short = f"{prefix}.<finger>" if prefix and last in FINGERS else name
        if short not in out:
            out.append(short)
    return ", ".join(out)
