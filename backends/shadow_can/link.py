"""The link's vocabulary: the URL options, what a failed bus call means, the link's status.

Kept apart from :mod:`backends.shadow_can.driver` (the threads that run the link) so that the
driver file holds one idea.
"""

from __future__ import annotations

import errno
import logging
from dataclasses import dataclass

from pydantic import Field

from handio.registry import URLOptions


class ShadowCanOptions(URLOptions):
    """``shadow-can://?...`` options with their bounds (the constructor's rate and timeout meet them too)."""

    interface: str = Field(default="virtual", min_length=1, description="python-can interface")
    channel: str = Field(default="hand0", min_length=1, description="python-can channel")
    bus: str | None = Field(default=None, description="bus configuration: classic or fd")
    rate: float | None = Field(default=None, ge=1.0, le=10_000.0, description="host cycle rate, Hz")
    hand: str = Field(default="shadow_e_right", min_length=1, description="hand spec name")
    calibration: str | None = Field(default=None, min_length=1, description="calibration table name")
    answer_timeout: float = Field(default=0.05, ge=1e-4, le=10.0, description="s")
    pipeline: int = Field(default=4, ge=1, le=64, description="most command images in flight")
    # Passed to can.Bus (interface-specific):
    host: str | None = Field(default=None, min_length=1)
    port: int | None = Field(default=None, ge=1, le=65535)
    tcp_tune: bool | None = None
    bitrate: int | None = Field(default=None, gt=0, le=10_000_000, description="bit/s")
    data_bitrate: int | None = Field(default=None, gt=0, le=10_000_000, description="bit/s")
    receive_own_messages: bool | None = None


_BUS_OPTIONS = ("host", "port", "tcp_tune", "bitrate", "data_bitrate", "receive_own_messages")
"""URL options passed through to ``can.Bus`` (interface-specific)."""


class _SplitSegmentFilter(logging.Filter):
    """python-can's socketcand client warns whenever a TCP segment ends inside a frame, which is
    normal TCP behaviour and would print thousands of lines a second at 1 kHz.
    """

    def filter(self, record: logging.LogRecord) -> bool:
        message = record.getMessage()
        # "Failed to receive" comes with a raw traceback; the driver names the cause itself.
        return "incomplete message" not in message and "Failed to receive" not in message


logging.getLogger("can.interfaces.socketcand.socketcand").addFilter(_SplitSegmentFilter())

_INFO_FLAGS = frozenset({"no_demand", "eeprom_writing", "gauge_rezero"})
"""Motor flags that are no fault: the watchdog's own (counted as halts) and housekeeping."""
_CAN_ERR_BUSOFF = 0x40
"""SocketCAN error class bit of a bus-off error frame (linux/can/error.h)."""
_FATAL_ERRNO = {errno.ENETDOWN: "bus down", errno.ENODEV: "bus gone", errno.ENXIO: "bus gone"}


def _fatal_cause(exc: BaseException) -> str | None:
    """The cause a bus exception names when the link cannot recover by itself, else None.

    python-can wraps socket errors in ``CanError`` (``__cause__`` holds the ``OSError``).
    """
    root: BaseException | None = exc
    while root is not None and not isinstance(root, OSError):
        root = root.__cause__
    if isinstance(root, BrokenPipeError):
        return "server gone: broken pipe"
    if isinstance(root, ConnectionResetError):
        return "server gone: connection reset by peer"
    if isinstance(root, ConnectionError):
        return f"server gone: {root.strerror or root}"
    if isinstance(root, OSError) and root.errno in _FATAL_ERRNO:
        return f"{_FATAL_ERRNO[root.errno]}: {root.strerror or root}"
    if "bus-off" in str(exc).lower() or "bus off" in str(exc).lower():
        return "bus-off"
    return None


@dataclass(frozen=True)
class LinkStatus:
    """What the host knows about the link to the hand.

    Attributes:
        cycles_sent: command images sent.
        cycles_complete: status images that came back complete.
        lost_cycles: cycles whose complete status image never came (missing echo, or a frame
            of the image missing).
        lost_frames: status frames missing from images whose echo did come.
        late_echoes: echoes that came after their cycle was already counted lost.
        hand_missed_targets: Targets frames the hand reported missing from its command images.
        bus_errors: exceptions from the bus (send or receive).
        protocol_errors: frames that did not decode, or ids this configuration does not use.
        timeouts: times the link was lost (nothing for ``answer_timeout``).
        comm_lost: the link is lost now.
        answer_age: seconds since the last complete status image (inf: none yet).
        hand_state: the hand's last heartbeat state (0 boot, 4 stopped, 5 operational; None:
            no heartbeat yet).
        skipped_slots: schedule slots that passed without a cycle (the cycle thread woke up
            after a later slot had begun: a stall on this machine).
    """

    cycles_sent: int
    cycles_complete: int
    lost_cycles: int
    lost_frames: int
    late_echoes: int
    hand_missed_targets: int
    bus_errors: int
    protocol_errors: int
    timeouts: int
    comm_lost: bool
    answer_age: float
    hand_state: int | None
    skipped_slots: int = 0

    @property
    def errors(self) -> int:
        """Bus errors, protocol errors and link timeouts together (``HandState.errors``)."""
        return self.bus_errors + self.protocol_errors + self.timeouts
