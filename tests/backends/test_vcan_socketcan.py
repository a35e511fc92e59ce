"""The same host driver and virtual hand on a kernel SocketCAN ``vcan0`` (a lab machine).

Skipped where there is no ``vcan0`` (``sudo modprobe vcan && sudo ip link add vcan0 type vcan
&& sudo ip link set vcan0 mtu 72 up`` creates one; mtu 72 allows CAN FD).
"""

from __future__ import annotations

from pathlib import Path

import can
import numpy as np
import pytest

from backends.shadow_can import HandFirmware, ShadowCanHand, VirtualHand
from handio.testing import check_hand, eventually

pytestmark = pytest.mark.skipif(not Path("/sys/class/net/vcan0").exists(), reason="no SocketCAN vcan0 on this machine")


def _fd_capable() -> bool:
    return int(Path("/sys/class/net/vcan0/mtu").read_text()) >= 72


@pytest.mark.parametrize("bus", ["classic", "fd"])
def test_driver_and_virtual_hand_on_vcan0(bus):
    if bus == "fd" and not _fd_capable():
        pytest.skip("vcan0 mtu < 72: no CAN FD")
    virtual = VirtualHand(
        can.Bus(interface="socketcan", channel="vcan0", fd=bus == "fd"), HandFirmware(bus=bus)
    ).start()
    try:
        check_hand(lambda: ShadowCanHand(interface="socketcan", channel="vcan0", bus_config=bus))
        with ShadowCanHand(interface="socketcan", channel="vcan0", bus_config=bus) as hand:
            goal = (hand.spec.actuator_lower + hand.spec.actuator_upper) / 2

            def near_goal() -> bool:
                hand.command(goal)
                return np.allclose(hand.spec.actuator_positions(hand.read().positions), goal, atol=0.01)

            assert eventually(near_goal, timeout=5.0)
    finally:
        virtual.stop()
