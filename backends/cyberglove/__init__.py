"""CyberGlove II/III backend: driver, packetizers, pty emulator, calibration, glove-to-hand map.

Open it by URL (``handio.open_glove``)::

    cyberglove:///dev/ttyUSB0?sensors=22                  CyberGlove II, S stream
    cyberglove:///dev/ttyUSB0?rate=100&timestamp=1&status=1
    cyberglove:///dev/ttyUSB0?poll=1                      one G per read
    cyberglove:///dev/ttyUSB0?mode=iii&rate=120           CyberGlove III 16-bit stream
    cyberglove://socket://glovehost:7000                  any pyserial URL as the port

=======================  ======================================================================
module                   what it holds
=======================  ======================================================================
``protocol``             record encoders, :class:`ClassicPacketizer`, :class:`Glove3Packetizer`
``driver``               :class:`CyberGlove` (the ``GloveInterface``)
``options``              the ``cyberglove://`` URL options and the CyberGlove III's rates
``records``              :class:`CyberGloveSample`, :class:`GloveStats`, the glove's clock
``emulator``             :class:`GloveEmulator` on a pty, with its fault names
``firmware``             the glove's answers to commands, and the records it streams
``frames``               :class:`FrameSource`: the motion an emulator replays
``calibration``          :class:`GloveCalibration`: raw counts -> rad (Shadow's YAML format)
``handmap``              :class:`GloveToHandMap`: 22 x 20 matrix from the §6.3.1 rules
``cli``                  ``handio glove-emulator``
=======================  ======================================================================

Fault handling (what :meth:`CyberGlove.read` does; counters in :attr:`CyberGlove.stats`):

=================================  ===========================================================
fault                              behaviour
=================================  ===========================================================
garbage between records            skipped, the next record is kept; ``garbage_bytes`` and
                                   ``resyncs`` count it
byte inserted or dropped inside    the record is dropped (``dropped``); the stream resyncs at
a record                           the next NUL (II) or time code (III)
record truncated mid-stream        dropped (``dropped``), the record after it is kept
record truncated at stream end     ``read`` raises ``DeviceTimeout`` after its timeout; the
                                   partial bytes are then dropped and counted
0 inside an 8-bit record, 16-bit   the record is dropped (``dropped``)
value > 0x0FFF, status bit 7 clear
records the glove sent but that    counted in ``missed`` from the glove's clock (II with
never arrived                      ``timestamp=1``; III always)
``e g`` / ``e s`` in a record      that record is dropped, ``errors`` counts it and ``read``
                                   raises ``ProtocolError`` naming the cause; the glove stays
                                   open and the next ``read`` goes on (records that arrived
                                   before it are returned first)
port vanishes (EIO, unplugged)     closed, then reopened ``reconnect`` times (default 3,
                                   ``reconnect_interval`` 0.5 s apart) with the full set-up;
                                   success counts in ``reconnects`` and reading goes on; else
                                   ``HandOperationError`` naming the port and the attempts
no device at open                  ``HandInitializationError`` naming the port
glove silent (switched off)        at open: ``HandInitializationError`` "no answer to '?G'";
                                   while streaming: ``DeviceTimeout`` per read
``?G`` != 3 (glove unplugged       ``HandInitializationError`` at open
from its interface unit)
``?S`` differs from ``sensors=``   ``HandInitializationError`` naming both counts; without
                                   ``sensors=`` the glove's count is taken
stream already running at open     stopped with 0x03 and drained before set-up
LED/switch bits in the status      passed through in ``GloveSample.status``; not filtered
=================================  ===========================================================

A vanished port can block one ``read`` for up to ``reconnect`` x (``reconnect_interval`` +
set-up time), longer than its ``timeout``: reconnection is the documented exception to it.
"""

from __future__ import annotations

from backends.cyberglove.calibration import GloveCalibration, load_calibration
from backends.cyberglove.driver import CyberGlove, CyberGloveSample, GloveStats
from backends.cyberglove.frames import FrameSource
from backends.cyberglove.handmap import HAND_COLUMNS, GloveToHandMap, load_hand_map
from backends.cyberglove.protocol import ClassicPacketizer, Glove3Packetizer, Record, TimeCode

_EMULATOR_NAMES = ("FAULTS", "STATES", "GloveEmulator")


def __getattr__(name: str) -> object:
    # The emulator needs POSIX ptys (termios); importing it lazily keeps the driver usable on
    # Windows.
    if name in _EMULATOR_NAMES:
        from backends.cyberglove import emulator

        return getattr(emulator, name)
    raise AttributeError(f"module 'backends.cyberglove' has no attribute {name!r}")


__all__ = [
    "FAULTS",
    "HAND_COLUMNS",
    "STATES",
    "ClassicPacketizer",
    "CyberGlove",
    "CyberGloveSample",
    "FrameSource",
    "Glove3Packetizer",
    "GloveCalibration",
    "GloveEmulator",
    "GloveStats",
    "GloveToHandMap",
    "Record",
    "TimeCode",
    "load_calibration",
    "load_hand_map",
]
