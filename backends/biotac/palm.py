"""The Shadow palm's view of a BioTac (Shadow's sr_robot_lib biotac.cpp and its tactile EtherCAT protocol header).

Each host cycle the palm returns, per fingertip, the two newest PAC samples (``pac0``, ``pac1``,
so PAC streams at twice the cycle rate) and up to two further values (``other0``, ``other1``)
selected by the cycle's *tactile data type*: PDC(1) gives PDC+TAC, TDC(3) gives TDC+E1, and
electrode type ``3+n`` gives En+En+1. The host rotates through the types, so the slow channels
refresh every 11 cycles (19 electrodes) or 14 cycles (24). Four valid bits say which of the four
words are real.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass

import numpy as np

from backends.biotac.spi import BiotacValues
from handio.errors import ProtocolError

TYPE_PDC, TYPE_TAC, TYPE_TDC = 1, 2, 3
"""Tactile data types of the non-electrode channels; electrode ``n`` is type ``3 + n``."""

VALID_PAC0, VALID_PAC1, VALID_OTHER0, VALID_OTHER1 = 0x1, 0x2, 0x4, 0x8
"""Bits of the per-tip valid nibble."""


def rotation(electrodes: int = 19) -> tuple[int, ...]:
    """The request types the host cycles through: PDC, TDC, E2, E4, ... (each fetches a pair).

    Raises:
        ValueError: electrodes not 19 or 24.
    """
    if electrodes not in (19, 24):
        raise ValueError(f"electrodes must be 19 or 24, got {electrodes!r}")
    return (TYPE_PDC, TYPE_TDC) + tuple(3 + n for n in range(2, electrodes + 1, 2))


def pair(tactile_type: int, electrodes: int = 19) -> tuple[str, str | None]:
    """Names of the two values a request type returns, e.g. ``("TDC", "E1")``.

    Raises:
        ProtocolError: the type is not one the palm answers for this sensor.
    """
    if tactile_type == TYPE_PDC:
        return "PDC", "TAC"
    if tactile_type == TYPE_TAC:
        return "TAC", None
    if tactile_type == TYPE_TDC:
        return "TDC", "E1"
    n = tactile_type - 3
    if 2 <= n <= electrodes:
        return f"E{n}", (f"E{n + 1}" if n + 1 <= electrodes else None)
    raise ProtocolError(f"tactile type {tactile_type!r} is not answered for {electrodes} electrodes")


@dataclass(frozen=True)
class PalmWords:
    """One fingertip's words in one cycle, as the palm sends them."""

    tactile_type: int
    valid: int
    pac0: int
    pac1: int
    other0: int
    other1: int


def palm_words(values: BiotacValues, tactile_type: int, pac: tuple[int, int]) -> PalmWords:
    """What the palm sends for one tip: two PAC samples and the pair ``tactile_type`` selects.

    Args:
        values: the tip's current slow values (``pac`` is ignored).
        tactile_type: the cycle's request type (0: none).
        pac: the two PAC samples of the cycle.
    """
    valid = VALID_PAC0 | VALID_PAC1
    other = [0, 0]
    if tactile_type:
        scalar = {"PDC": values.pdc, "TAC": values.tac, "TDC": values.tdc}
        for k, name in enumerate(pair(tactile_type, len(values.electrodes))):
            if name is not None:
                other[k] = int(scalar[name] if name in scalar else values.electrodes[int(name[1:]) - 1])
                valid |= VALID_OTHER0 << k
    return PalmWords(tactile_type, valid, int(pac[0]), int(pac[1]), other[0], other[1])


def pair_columns(tactile_type: int, electrodes: int = 19) -> tuple[int, tuple[int | None, int | None]]:
    """The valid nibble and the columns of ``other0``/``other1`` for a request type, indexing a
    channel row ``[PDC, TAC, TDC, E1, ..., En]`` (what :meth:`BiotacBank.sample
    <backends.biotac.model.BiotacBank.sample>` returns): :func:`palm_words` for every tip at once.

    Raises:
        ProtocolError: the type is not one the palm answers for this sensor.
    """
    valid = VALID_PAC0 | VALID_PAC1
    columns: list[int | None] = [None, None]
    if tactile_type:
        scalar = {"PDC": 0, "TAC": 1, "TDC": 2}
        for k, name in enumerate(pair(tactile_type, electrodes)):
            if name is not None:
                columns[k] = scalar[name] if name in scalar else 2 + int(name[1:])
                valid |= VALID_OTHER0 << k
    return valid, (columns[0], columns[1])


class PalmTipAssembler:
    """Rebuilds a full :class:`BiotacValues` from the palm's per-cycle words of one tip.

    Args:
        electrodes: 19 or 24.
        pac_history: PAC samples kept (2 per cycle).
    """

    def __init__(self, electrodes: int = 19, pac_history: int = 44) -> None:
        self.electrodes = electrodes
        self._pac: deque[int] = deque(maxlen=pac_history)
        self._scalar = {"PDC": 0, "TAC": 0, "TDC": 0}
        self._elec = np.zeros(electrodes, dtype=int)
        self._seen: set[str] = set()
        self.bad_words = 0

    @property
    def complete(self) -> bool:
        """True once every slow channel was received at least once (a full rotation)."""
        return len(self._seen) == 3 + self.electrodes

    def feed(self, words: PalmWords) -> None:
        """Take one cycle's words; words without their valid bit keep the old value."""
        if words.valid & VALID_PAC0:
            self._pac.append(words.pac0)
        if words.valid & VALID_PAC1:
            self._pac.append(words.pac1)
        if not words.tactile_type:
            return
        try:
            names = pair(words.tactile_type, self.electrodes)
        except ProtocolError:
            self.bad_words += 1
            return
        for k, (name, value) in enumerate(zip(names, (words.other0, words.other1))):
            if name is None or not words.valid & (VALID_OTHER0 << k):
                continue
            self._seen.add(name)
            if name in self._scalar:
                self._scalar[name] = value
            else:
                self._elec[int(name[1:]) - 1] = value

    def values(self) -> BiotacValues:
        """The newest value of every channel."""
        return BiotacValues(
            pac=np.array(self._pac, dtype=int),
            pdc=self._scalar["PDC"],
            tac=self._scalar["TAC"],
            tdc=self._scalar["TDC"],
            electrodes=self._elec.copy(),
            bad_words=self.bad_words,
        )
