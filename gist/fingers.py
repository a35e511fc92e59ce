"""The one finger vocabulary: the five fingers of a human hand and of the Shadow hand.

Every layer names fingers with these codes, in this order (thesis §3.3.1, Fig. 3.3): the
action gist's motions, the glove layouts' channels, the state criteria, the fingertip tactile
sensors and the recordings. The Shadow hand's wrist (``WR``) is a hand part, not a finger.
"""

from __future__ import annotations

from typing import Literal, get_args

FingerName = Literal["TH", "FF", "MF", "RF", "LF"]
"""Thumb, first (index), middle, ring and little finger."""

FINGERS: tuple[str, ...] = get_args(FingerName)
"""The finger codes in thesis order: thumb, first (index), middle, ring, little (typed as
``str``: the keys of the per-finger dicts built from it are plain names)."""
