"""SynTouch BioTac fingertips: SPI word decoder, the Shadow palm's view, a TactileInterface.

* :mod:`backends.biotac.spi`: the 16-bit SPI word with odd parity per byte, error words, the 44-
  and 54-word sampling frames, and the :class:`~backends.biotac.spi.SpiTransport` hook for a
  standalone adapter.
* :mod:`backends.biotac.palm`: what the Shadow palm sends per cycle (PAC pairs and the rotating
  PDC/TAC/TDC/electrode pair) and how to reassemble full readings from it.
* :mod:`backends.biotac.tactile`: baseline taring, contact levels 0..5, and
  :class:`~backends.biotac.tactile.BiotacTactile`.
* :mod:`backends.biotac.model`: a signal model for emulators.
"""

from backends.biotac.model import BiotacBank, BiotacModel, EmulatedSpi
from backends.biotac.palm import PalmTipAssembler, PalmWords, pair_columns, palm_words, rotation
from backends.biotac.spi import (
    ERROR_WORDS,
    BiotacValues,
    BiotacWordError,
    SpiTransport,
    decode_frame,
    decode_word,
    encode_word,
    sampling_frame,
)
from backends.biotac.tactile import BiotacContact, BiotacSource, BiotacTactile, SpiBiotacSource

__all__ = [
    "ERROR_WORDS",
    "BiotacContact",
    "BiotacBank",
    "BiotacModel",
    "BiotacSource",
    "BiotacTactile",
    "BiotacValues",
    "BiotacWordError",
    "EmulatedSpi",
    "PalmTipAssembler",
    "PalmWords",
    "SpiBiotacSource",
    "SpiTransport",
    "decode_frame",
    "decode_word",
    "encode_word",
    "pair_columns",
    "palm_words",
    "rotation",
    "sampling_frame",
]
