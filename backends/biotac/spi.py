"""BioTac SPI words and sampling frames (SynTouch's wire format, BioTac SP Product Manual).

A datum is 16 bits and each byte carries its own odd-parity bit in bit 0: the high byte holds
D11..D5 in bits 7..1, the low byte D4..D0 in bits 7..3 (bits 2..1 zero). Error words have the high
byte 0xA5 and fail the parity check on purpose, so a parity failure is looked up in
:data:`ERROR_WORDS` before it is reported as line noise.

A sampling frame is the fixed channel sequence the host asks for, one 2-byte command per word:
44 words for the original BioTac (E1, PAC, E2, PAC, ..., E19, PAC, PDC, PAC, TAC, PAC, TDC, PAC),
54 for the BioTac SP (PAC, E1, PAC, E2, ..., PAC, E24, PAC, PDC, PAC, TAC, PAC, TDC).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from handio.errors import ProtocolError

PAC, PDC, TAC, TDC = 0, 1, 2, 3
"""Channel numbers of the non-electrode channels."""
HALL = 15
"""Hall-sensor channel of some models."""


def electrode_channel(n: int) -> int:
    """SPI channel of electrode ``n`` (1..24): 17..40.

    Raises:
        ValueError: ``n`` outside 1..24.
    """
    if not 1 <= n <= 24:
        raise ValueError(f"electrode number must be 1..24, got {n!r}")
    return 16 + n


ERROR_WORDS: dict[int, str] = {
    0xA545: "parity error",
    0xA53F: "unknown command",
    0xA52E: "insufficient delay",
    0xA52D: "insufficient sampling delay",
    0xA558: "channel not recognised",
    0xA55F: "nothing to resend",
    0xA552: "read-only",
    0xA557: "write error",
}


def odd_parity_ok(byte: int) -> bool:
    """True if ``byte`` (0..255) has an odd number of set bits."""
    return bin(byte & 0xFF).count("1") % 2 == 1


def _with_parity(seven_bits_shifted: int) -> int:
    """Set bit 0 so that the byte's bit count is odd."""
    return seven_bits_shifted | (0 if odd_parity_ok(seven_bits_shifted) else 1)


def command_byte(channel: int) -> int:
    """The sampling command byte for ``channel``: 0x80 | channel << 1 | P (odd parity).

    Raises:
        ValueError: channel outside 0..63.
    """
    if not 0 <= channel <= 0x3F:
        raise ValueError(f"BioTac channel must be 0..63, got {channel!r}")
    return _with_parity(0x80 | (channel << 1))


def encode_word(value: int) -> bytes:
    """Encode a 12-bit datum (0..4095) as the two bytes a BioTac clocks out.

    Raises:
        ValueError: value outside 0..4095.
    """
    if not 0 <= value <= 0xFFF:
        raise ValueError(f"BioTac datum must be 0..4095, got {value!r}")
    return bytes((_with_parity((value >> 5) << 1), _with_parity((value & 0x1F) << 3)))


class BiotacWordError(ProtocolError):
    """A word failed its parity check, or the BioTac sent an error word.

    Attributes:
        word: the 16-bit word as received.
        reason: ``"parity"`` or the error word's meaning (e.g. ``"channel not recognised"``).
    """

    def __init__(self, word: int, reason: str) -> None:
        super().__init__(f"BioTac word 0x{word:04X}: {reason}")
        self.word = word
        self.reason = reason


def decode_word(data: bytes | Sequence[int]) -> int:
    """Decode two received bytes into the 12-bit datum.

    Raises:
        BiotacWordError: an error word, or a byte with even parity.
        ValueError: not exactly two bytes.
    """
    if len(data) != 2:
        raise ValueError(f"a BioTac word is 2 bytes, got {len(data)}")
    hi, lo = data[0], data[1]
    word = (hi << 8) | lo
    if word in ERROR_WORDS:
        raise BiotacWordError(word, ERROR_WORDS[word])
    if not (odd_parity_ok(hi) and odd_parity_ok(lo)):
        raise BiotacWordError(word, "parity")
    return (hi >> 1) * 32 + (lo >> 3)


def sampling_frame(electrodes: int = 19) -> tuple[int, ...]:
    """The default channel sequence of one sampling frame.

    Args:
        electrodes: 19 (original BioTac, 44 words) or 24 (BioTac SP, 54 words).

    Raises:
        ValueError: another electrode count.
    """
    if electrodes == 19:
        seq: list[int] = []
        for n in range(1, 20):
            seq += [electrode_channel(n), PAC]
        return tuple(seq + [PDC, PAC, TAC, PAC, TDC, PAC])
    if electrodes == 24:
        seq = []
        for n in range(1, 25):
            seq += [PAC, electrode_channel(n)]
        return tuple(seq + [PAC, PDC, PAC, TAC, PAC, TDC])
    raise ValueError(f"electrodes must be 19 (BioTac) or 24 (BioTac SP), got {electrodes!r}")


@dataclass(frozen=True)
class BiotacValues:
    """One BioTac's newest values, raw 12-bit counts.

    Attributes:
        pac: PAC samples, oldest first (22 per SPI frame, 2 per Shadow palm cycle).
        pdc: static pressure.
        tac: dynamic temperature.
        tdc: absolute temperature.
        electrodes: impedance electrodes E1..En (19 or 24).
        bad_words: words of the source frame that failed parity or were error words (their
            channel keeps its previous value).
    """

    pac: np.ndarray
    pdc: int
    tac: int
    tdc: int
    electrodes: np.ndarray
    bad_words: int = 0

    def as_raw(self) -> np.ndarray:
        """``[pac_last, pdc, tac, tdc, E1..En]`` as one float array (for TactileReading.raw)."""
        pac_last = float(self.pac[-1]) if len(self.pac) else float("nan")
        return np.concatenate(([pac_last, self.pdc, self.tac, self.tdc], self.electrodes)).astype(float)


def decode_frame(words: Sequence[bytes], electrodes: int = 19, previous: BiotacValues | None = None) -> BiotacValues:
    """Decode one sampling frame (the words of one BioTac, in :func:`sampling_frame` order).

    A bad word (parity failure or error word) is skipped and its channel keeps the value from
    ``previous`` (or 0 without one), as SynTouch's and UPenn's drivers do; the count of bad words
    is kept in the result so that a dead sensor (all words 0x0000 or 0xFFFF) is visible.

    Raises:
        ProtocolError: the frame has the wrong number of words.
    """
    channels = sampling_frame(electrodes)
    if len(words) != len(channels):
        raise ProtocolError(
            f"BioTac frame: expected {len(channels)} words for {electrodes} electrodes, got {len(words)}"
        )
    pac: list[int] = []
    scalar = {
        PDC: previous.pdc if previous else 0,
        TAC: previous.tac if previous else 0,
        TDC: previous.tdc if previous else 0,
    }
    elec = previous.electrodes.copy() if previous is not None else np.zeros(electrodes, dtype=int)
    last_pac = int(previous.pac[-1]) if previous is not None and len(previous.pac) else 0
    bad = 0
    for channel, raw in zip(channels, words):
        try:
            value = decode_word(raw)
        except BiotacWordError:
            bad += 1
            if channel == PAC:
                pac.append(last_pac)
            continue
        if channel == PAC:
            pac.append(value)
            last_pac = value
        elif channel in scalar:
            scalar[channel] = value
        else:
            elec[channel - 17] = value
    return BiotacValues(
        pac=np.array(pac, dtype=int),
        pdc=scalar[PDC],
        tac=scalar[TAC],
        tdc=scalar[TDC],
        electrodes=elec,
        bad_words=bad,
    )


class SpiTransport(Protocol):
    """What a standalone SPI adapter (e.g. a Cheetah) must offer to read BioTacs.

    The transaction follows SynTouch's: send a 2-byte command to every selected BioTac at
    once, wait at least 50 us, then clock out each BioTac's 2-byte datum in turn.
    """

    @property
    def n_sensors(self) -> int:
        """BioTacs on the adapter's select lines."""
        ...

    def transfer(self, command: bytes) -> list[bytes]:
        """Send ``command`` (2 bytes) to all BioTacs; return each one's 2-byte answer."""
        ...


def read_frame(transport: SpiTransport, electrodes: int = 19) -> list[list[bytes]]:
    """Run one sampling frame over ``transport``.

    Returns:
        Per BioTac, the received words in :func:`sampling_frame` order (decode each with
        :func:`decode_frame`).
    """
    per_sensor: list[list[bytes]] = [[] for _ in range(transport.n_sensors)]
    for channel in sampling_frame(electrodes):
        answers = transport.transfer(bytes((command_byte(channel), 0x00)))
        for words, answer in zip(per_sensor, answers):
            words.append(answer)
    return per_sensor
