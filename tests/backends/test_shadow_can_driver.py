"""The host driver against the virtual hand on python-can's in-process virtual bus: the
conformance suite, lost cycles, timeouts, garbage on the bus, the limp watchdog, tactile."""

from __future__ import annotations

import itertools
import re
import time

import can
import numpy as np
import pytest
from link_faults import error_after

from backends.biotac import BiotacTactile
from backends.shadow_can import Faults, FirstOrderPlant, HandFirmware, ShadowCanHand, SlowId, VirtualHand
from backends.shadow_can.firmware import PALM
from handio.errors import ConfigError, DeviceTimeout, HandInitializationError, HandOperationError
from handio.registry import open_hand
from handio.safety import SafetyConfig
from handio.spec import load_hand_spec
from handio.testing import check_hand, eventually
from handio.types import WatchdogState

_channels = itertools.count()


@pytest.fixture
def rig():
    """make(bus, faults, **hand options) -> (hand, virtual hand, channel); all closed after."""
    opened: list = []

    def make(bus: str = "classic", faults: Faults | None = None, *, plant=None, place_after=None, **options):
        channel = f"shadow-test-{next(_channels)}"
        firmware = HandFirmware(plant=plant, bus=bus, faults=faults, seed=0, place_after=place_after)
        virtual = VirtualHand(can.Bus(interface="virtual", channel=channel), firmware).start()
        opened.append(virtual)
        hand = ShadowCanHand(interface="virtual", channel=channel, bus_config=bus, **options)
        opened.append(hand)
        return hand, virtual, channel

    yield make
    for thing in reversed(opened):
        (thing.close if isinstance(thing, ShadowCanHand) else thing.stop)()


@pytest.mark.parametrize("bus", ["classic", "fd"])
@pytest.mark.slow
def test_conformance(rig, bus):
    channel = f"shadow-test-{next(_channels)}"
    virtual = VirtualHand(can.Bus(interface="virtual", channel=channel), HandFirmware(bus=bus)).start()
    try:
        check_hand(lambda: ShadowCanHand(interface="virtual", channel=channel, bus_config=bus))
    finally:
        virtual.stop()


@pytest.mark.slow
def test_targets_reach_the_hand_and_the_state_follows(rig):
    hand, virtual, _ = rig("fd", rate_hz=500)
    goal = (hand.spec.actuator_lower + hand.spec.actuator_upper) / 2

    def near_goal() -> bool:
        hand.command(goal)
        return np.allclose(hand.spec.actuator_positions(hand.read().positions), goal, atol=0.01)

    assert eventually(near_goal, timeout=5.0)
    state = hand.read()
    assert state.watchdog is WatchdogState.ACTIVE and not any("halted" in f for f in state.flags)
    assert hand.slow_data(PALM, SlowId.DEMANDS_OUTSIDE_LIMITS) == 0
    assert set(state.tactile) == set(hand.spec.finger_names)


@pytest.mark.slow
def test_dropped_frames_are_lost_cycles_and_targets_stay_in_limits(rig):
    hand, _, channel = rig("classic", Faults(drop=0.05), answer_timeout=0.05)
    sniffer = can.Bus(interface="virtual", channel=channel)
    try:
        huge = np.where(np.arange(20) % 2, 1e3, -1e3)
        end = time.perf_counter() + 1.0
        while time.perf_counter() < end:
            hand.command(huge)
            time.sleep(0.01)
        link = hand.link
        assert link.lost_cycles > 0.1 * link.cycles_sent  # P(lost) = 1 - 0.95**13 ~ 0.49
        assert link.hand_missed_targets > 0
        assert hand.read().lost_cycles >= link.lost_cycles
        seen = 0
        while (msg := sniffer.recv(0)) is not None:
            if msg.arbitration_id in hand.codec.target_ids:
                signals = hand.codec.decode(msg)[1]
                for name, value in signals.items():
                    a = hand.spec.actuator_index(hand.protocol.motor_map[int(name[5:])])
                    assert hand.spec.actuator_lower[a] - 1e-4 <= value <= hand.spec.actuator_upper[a] + 1e-4
                    seen += 1
        assert seen > 1000
    finally:
        sniffer.shutdown()


def test_a_silent_hand_times_out_within_answer_timeout_and_a_cycle(rig):
    hand, virtual, _ = rig("fd")
    hand.command(np.zeros(20))
    before = hand.link.timeouts  # a loaded machine may already have had a short outage
    exc, took = error_after(hand, lambda: setattr(virtual.firmware.faults, "silent", True))
    assert isinstance(exc, DeviceTimeout) and re.search("no answer from the hand|hand silent", str(exc))
    # answer_timeout plus a cycle (<= 100 ms by default), plus what a loaded machine adds to a
    # thread's wake-up: measured on the hand's clock from its last answered cycle.
    assert took <= hand.answer_timeout + 1.0 / hand.rate_hz + 0.15, took
    # read() times out on the answer's age; the cycle thread flags the link at its next cycle
    assert eventually(lambda: hand.link.comm_lost) and hand.link.timeouts == before + 1
    assert "comm_lost" in hand.last_state.flags
    # While the link is lost a read fails at once, naming the cause, rather than waiting.
    with pytest.raises(DeviceTimeout, match="no answer from the hand: hand silent for"):
        hand.read(timeout=1.0)
    virtual.firmware.faults.silent = False
    assert eventually(lambda: not hand.link.comm_lost)
    hand.read(timeout=1.0)


def test_garbage_on_the_bus_is_counted_not_fatal(rig):
    hand, _, channel = rig("classic")
    noise = can.Bus(interface="virtual", channel=channel)
    try:
        for ident, data in ((0x7AB, b"\x01"), (0x130, b"\x00\x01"), (0x100, bytes(3))):
            noise.send(can.Message(arbitration_id=ident, data=data, is_extended_id=False))
        noise.send(can.Message(arbitration_id=0x1ABCDE, data=bytes(8), is_extended_id=True))
        eventually(lambda: hand.link.protocol_errors >= 4)
        assert hand.link.protocol_errors == 4
        assert hand.read().errors == 4
    finally:
        noise.shutdown()


@pytest.mark.slow
def test_limp_watchdog_lets_the_hand_halt_its_motors(rig):
    hand, virtual, _ = rig("fd", safety=SafetyConfig(watchdog_timeout=0.1, watchdog_action="limp"))
    hand.command(np.zeros(20))
    # no more commands: the host watchdog (0.1 s), then the motors' own 20 ms
    assert eventually(lambda: hand.read().watchdog is WatchdogState.LIMP)
    assert eventually(lambda: sum(f.endswith(":halted") for f in hand.read().flags) == 20)
    np.testing.assert_allclose(virtual.firmware.halted_at - virtual.firmware.last_demand, 0.020)
    hand.command(np.zeros(20))
    assert eventually(lambda: not any(f.endswith(":halted") for f in hand.read().flags))


@pytest.mark.slow
def test_biotac_tactile_over_the_hands_frames(rig):
    hand, virtual, _ = rig("fd", rate_hz=500, tare_samples=5)
    tactile = BiotacTactile(hand, tare_samples=5)
    hand.wait_tared(2.5)  # every tip's words have come round: the values are complete
    for _ in range(10):
        readings = tactile.read_tactile()
    assert {r.level for r in readings.values()} == {0}
    assert set(readings) == set(hand.protocol.tactile_tips)
    assert all(2500 < r.raw[1] < 2800 for r in readings.values())  # PDC at rest
    tactile.close()


class HeldPlant(FirstOrderPlant):
    """A first-order hand whose FF and TH tips press an object with 4 N."""

    def tip_forces(self) -> dict[str, float]:
        return {"FF": 4.0, "TH": 4.0}


@pytest.mark.slow
def test_tare_with_free_fingertips_then_levels_once_the_object_is_placed(rig):
    # 5 fresh PDC samples: 6 rotations of 11 cycles = 0.13 s at 500 Hz; the object comes at 3 s,
    # a margin that holds on a loaded machine.
    hand, virtual, _ = rig("fd", rate_hz=500, tare_samples=5, plant=HeldPlant(load_hand_spec()), place_after=3.0)
    assert "FF:taring" in hand.read().flags
    hand.wait_tared(2.5)
    state = hand.read()
    assert hand.tared and not any(f.endswith(":taring") for f in state.flags)
    assert {r.level for r in state.tactile.values()} == {0}
    assert not virtual.firmware.placed(time.perf_counter())
    assert eventually(lambda: virtual.firmware.placed(time.perf_counter()), timeout=5.0)

    def pressed() -> bool:  # the status rotations have carried the held object's PDC
        tactile = hand.read().tactile
        return tactile["FF"].level >= 3 and tactile["TH"].level >= 3

    assert eventually(pressed) and hand.read().tactile["MF"].level == 0
    hand.tare()  # re-taring now, with the object held, puts it in the baseline
    assert not hand.tared
    hand.wait_tared(2.5)
    assert {r.level for r in hand.read().tactile.values()} == {0}


@pytest.mark.slow
def test_wait_tared_times_out_naming_the_tips(rig):
    hand, _, _ = rig("fd", rate_hz=500, tare_samples=1000)
    with pytest.raises(DeviceTimeout, match=r"tare not complete within timeout=0.1 s .*FF \d+/1000"):
        hand.wait_tared(0.1)


def test_no_hand_on_the_bus_fails_at_open():
    with pytest.raises(HandInitializationError, match="did not answer"):
        ShadowCanHand(interface="virtual", channel="nobody-here", connect_timeout=0.2)


@pytest.mark.slow
def test_url_options(rig):
    _, _, channel = rig("fd")
    with open_hand(f"shadow-can://?interface=virtual&channel={channel}&rate=200") as hand:
        assert hand.rate_hz == 200 and hand.bus_config.fd
        hand.read()
    with pytest.raises(ConfigError, match="unknown option.*chanel"):
        open_hand("shadow-can://?chanel=can0")
    with pytest.raises(ConfigError, match="CAN FD.*socketcand.*bus=classic"):
        open_hand("shadow-can://?interface=socketcand&host=127.0.0.1&port=1&bus=fd")
    with pytest.raises(ConfigError, match="rate"):
        open_hand("shadow-can://?rate=fast")


def test_calls_after_close_raise(rig):
    hand, _, _ = rig("classic")
    hand.close()
    with pytest.raises(HandOperationError):
        hand.slow_data(0, 1)


@pytest.mark.slow
def test_cycles_are_pipelined_when_the_round_trip_exceeds_a_period(rig):
    # Answers 25 ms late at 100 Hz: two and a half periods in flight. Every slot still sends its
    # image (none held back for the previous answer: the driver before issue 30's pipelining
    # sent one slot in two here) and the answers, matched by sequence, count as answered.
    hand, _, _ = rig("classic", Faults(delay=0.025), rate_hz=100, answer_timeout=0.1, pipeline=16)
    hand.command(np.zeros(20))
    hand.link_health(reset=True)
    began = time.perf_counter()
    assert eventually(lambda: hand.link_health().cycles_sent >= 150, timeout=20.0)
    health = hand.link_health()
    slots = (time.perf_counter() - began) * hand.rate_hz
    assert health.cycles_sent + health.skipped >= 0.9 * slots - 2, health
    answered = health.cycles_sent - health.lost - health.late
    # Counted, not timed: the answers came after the next sync had gone out, and count as
    # answered (how many the in-thread hand skips depends on the machine's load).
    assert answered > 0 and health.after_next_sync >= 0.8 * answered, health
    assert health.round_trip_s is not None and health.round_trip_s[0] >= 0.025


@pytest.mark.slow
def test_a_full_pipeline_holds_ticks_back_but_keeps_the_demand_inside_the_motor_watchdog(rig):
    # One image in flight at most, answers 15 ms late at 500 Hz: most ticks are held back, yet an
    # image goes out at least every 10 ms, so no motor's 20 ms watchdog halts it (counted by the
    # hand's own halts, not timed here).
    hand, virtual, _ = rig("fd", Faults(delay=0.015), rate_hz=500, pipeline=1, answer_timeout=0.1)
    hand.command(np.zeros(20))
    hand.link_health(reset=True)
    assert eventually(lambda: hand.link_health().cycles_sent >= 60, timeout=20.0)
    health = hand.link_health()
    assert health.held > health.cycles_sent and health.watchdog_halts == 0, health
    assert "held" in health.table()
    assert not any(f.endswith(":halted") for f in hand.read(1.0).flags)
