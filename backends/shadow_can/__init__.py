"""Shadow Dexterous Hand over CAN: host driver, virtual hand firmware, protocol codec.

* :class:`ShadowCanHand` (``shadow-can://?interface=...&channel=...``): the host driver.
* :class:`HandFirmware`, :class:`VirtualHand`: the hand's firmware emulated on a bus
  (``handio virtual-hand``).
* :mod:`backends.shadow_can.protocol`: the DBC-backed codec, bus configurations, bus loads.
* :mod:`backends.shadow_can.calibration`: per-hand piecewise-linear joint calibration.
"""

from backends.shadow_can.calibration import JointCalibration
from backends.shadow_can.driver import LinkStatus, ShadowCanHand
from backends.shadow_can.firmware import Faults, FirstOrderPlant, HandFirmware, SlowId
from backends.shadow_can.protocol import (
    SERIOUS_FLAGS,
    BusConfig,
    MotorFlag,
    ProtocolConfig,
    ShadowCanCodec,
    bus_load,
    load_dbc,
    load_protocol,
    max_rate,
)
from backends.shadow_can.virtual_hand import VirtualHand

__all__ = [
    "SERIOUS_FLAGS",
    "BusConfig",
    "Faults",
    "FirstOrderPlant",
    "HandFirmware",
    "JointCalibration",
    "LinkStatus",
    "MotorFlag",
    "ProtocolConfig",
    "ShadowCanCodec",
    "ShadowCanHand",
    "SlowId",
    "VirtualHand",
    "bus_load",
    "load_dbc",
    "load_protocol",
    "max_rate",
]
