"""The virtual hand's firmware on exact hand-clock times: cycles, the 20 ms motor watchdog,
flags, faults, slow data, the first-order plant within the joint limits, and the object placed
``place_after`` seconds after the host's first command image."""

from __future__ import annotations

import numpy as np
import pytest

from backends.shadow_can import (
    Faults,
    FirstOrderPlant,
    HandFirmware,
    MotorFlag,
    ShadowCanCodec,
    SlowId,
    load_protocol,
)
from backends.shadow_can.firmware import PALM, WATCHDOG_S
from handio.errors import ConfigError
from handio.spec import load_hand_spec

SPEC = load_hand_spec()
PROTOCOL = load_protocol()


def _targets(value: float | np.ndarray) -> dict[str, float]:
    values = np.broadcast_to(value, (20,))
    return {f"Motor{m:02d}": float(v) for m, v in enumerate(values)}


def _cycle(fw: HandFirmware, cycle: int, now: float, targets=None, kind: int = 1, drop_ids=()):
    """Send one command image at ``now``; return the decoded status frames by name."""
    out = []
    for frame in fw.codec.encode_command(cycle, kind, targets):
        if frame.arbitration_id in drop_ids:
            continue
        out += fw.on_frame(frame, now)
    return {fw.codec.decode(f)[0].name: fw.codec.decode(f)[1] for f in out}


@pytest.fixture(params=["classic", "fd"])
def firmware(request):
    return HandFirmware(SPEC, bus=request.param, seed=1)


def test_each_sync_gets_a_status_image_closed_by_the_echo(firmware):
    codec: ShadowCanCodec = firmware.codec
    out = []
    for frame in codec.encode_command(4242, 3, _targets(0.1)):
        out += firmware.on_frame(frame, 0.0)
    names = [codec.decode(f)[0].name for f in out if codec.decode(f)[0].name != "Heartbeat"]
    assert names == list(codec.bus.hand_frames)
    assert codec.decode(out[-1])[1]["Echo"] == 4242


@pytest.mark.slow
def test_first_order_plant_reaches_targets_within_limits(firmware):
    goal = np.where(np.arange(20) % 2, 3.2, -3.2)  # outside every limit (3.2 rad: within int16)
    for k in range(400):
        status = _cycle(firmware, k, k * 0.004, _targets(goal))
    q = firmware.plant.positions()
    assert np.all(q >= SPEC.lower - 1e-12) and np.all(q <= SPEC.upper + 1e-12)
    slot_actuator = [SPEC.actuator_index(n) for n in PROTOCOL.motor_map]
    expected = np.empty(20)
    upper, lower = SPEC.actuator_upper[slot_actuator], SPEC.actuator_lower[slot_actuator]
    expected[slot_actuator] = np.where(np.arange(20) % 2, upper, lower)
    np.testing.assert_allclose(SPEC.actuator_positions(q), expected, atol=1e-6)
    assert firmware.stats.demands_outside_limits == 400 * 20
    assert status["CycleStatus" if "CycleStatus" in status else "StatusFD"]["HaltedMask"] == 0


def test_watchdog_halts_each_motor_20_ms_after_its_last_demand(firmware):
    for k in range(10):
        _cycle(firmware, k, k * 0.004, _targets(0.05))
    last = 9 * 0.004
    _cycle(firmware, 10, last + 0.015, None)  # no demand: still inside the 20 ms
    assert not firmware.flags.any()
    # The emulator's thread wakes late (35 ms after); the halt still lands at exactly 20 ms.
    firmware.tick(last + 0.035)
    np.testing.assert_allclose(firmware.halted_at - firmware.last_demand, WATCHDOG_S)
    assert np.all(firmware.flags & MotorFlag.NO_DEMAND)
    status = _cycle(firmware, 11, last + 0.040, None)
    close = status.get("CycleStatus") or status["StatusFD"]
    assert close["HaltedMask"] == 2**20 - 1 and close["DemandAge"] == 40


def test_a_halted_motor_stops_where_the_watchdog_caught_it():
    fw = HandFirmware(SPEC, bus="fd")
    _cycle(fw, 0, 0.0, _targets(0.0))
    _cycle(fw, 1, 0.001, _targets(1.0))  # a big step: the joints are mid-motion at 21 ms
    fw.tick(0.5)
    at_halt = fw.plant.positions()
    expected = HandFirmware(SPEC, bus="fd")
    _cycle(expected, 0, 0.0, _targets(0.0))
    _cycle(expected, 1, 0.001, _targets(1.0))
    expected.plant.advance(0.001 + WATCHDOG_S, expected.goals, np.ones(20, bool))
    np.testing.assert_allclose(at_halt, expected.plant.positions(), atol=1e-12)
    _cycle(fw, 2, 0.6, None)
    np.testing.assert_allclose(fw.plant.positions(), at_halt)
    _cycle(fw, 3, 0.7, _targets(1.0))  # a demand releases it
    assert not (fw.flags & MotorFlag.NO_DEMAND).any()


def test_motors_never_demanded_halt_20_ms_after_boot(firmware):
    firmware.tick(1.0)
    firmware.tick(1.0 + WATCHDOG_S)
    assert np.all(firmware.flags & MotorFlag.NO_DEMAND)


def test_missing_targets_frame_is_reported_and_leaves_those_motors_undemanded():
    fw = HandFirmware(SPEC, bus="classic")
    targets1 = fw.codec.message("Targets1").frame_id
    status = _cycle(fw, 0, 0.0, _targets(0.2), drop_ids=(targets1,))
    assert status["CycleStatus"]["MissedTargets"] == 1
    for k in range(1, 8):
        _cycle(fw, k, 0.004 * k, _targets(0.2), drop_ids=(targets1,))
    halted = status = _cycle(fw, 8, 0.032, _targets(0.2), drop_ids=(targets1,))["CycleStatus"]["HaltedMask"]
    assert halted == 0b1111 << 4  # slots 4..7 ride in Targets1


def test_injected_flags_and_overheating_switch_motors_off():
    fw = HandFirmware(SPEC, bus="classic", faults=Faults(flags={3: int(MotorFlag.HBRIDGE_FAULT)}))
    fw.overheat(7)
    for k in range(25):
        status = _cycle(fw, k, 0.004 * k, _targets(0.1))
        if status["MotorStatus"]["MotorId"] == 7:
            assert status["MotorStatus"]["MotorFlags"] & MotorFlag.OVER_TEMPERATURE
            assert status["MotorStatus"]["MotorTemperature"] == 65.0
    assert status["CycleStatus"]["HaltedMask"] == (1 << 3) | (1 << 7)
    fw.faults.flags.clear()
    assert _cycle(fw, 26, 0.2, _targets(0.1))["CycleStatus"]["HaltedMask"] == 1 << 7


@pytest.mark.slow
def test_silent_and_dropping_hands():
    fw = HandFirmware(SPEC, bus="classic", faults=Faults(silent=True))
    assert _cycle(fw, 0, 0.0, _targets(0.0)) == {}
    assert fw.tick(1.0) == []
    fw = HandFirmware(SPEC, bus="classic", faults=Faults(drop=0.2), seed=3)
    answered = sum("CycleStatus" in _cycle(fw, k, 0.004 * k, _targets(0.0)) for k in range(500))
    assert 300 < answered < 450  # P(sync in) * P(echo out) = 0.64
    assert fw.stats.frames_dropped > 0


def test_heartbeat_every_100_ms():
    fw = HandFirmware(SPEC, bus="fd")
    beats = [t for t in np.arange(0, 1.0, 0.01) if fw.tick(float(t))]
    assert len(beats) == 10


def test_slow_data(firmware):
    request = firmware.codec.message("SlowDataRequest")
    answer = firmware.on_frame(firmware.codec.encode(request, {"ReqMotor": 5, "ReqSlowId": SlowId.GEAR_RATIO}), 0.0)
    decoded = firmware.codec.decode(answer[-1])[1]
    assert (decoded["SlowValue"], decoded["SlowStatus"]) == ((131 << 8) | 128, 0)
    answer = firmware.on_frame(firmware.codec.encode(request, {"ReqMotor": PALM, "ReqSlowId": 99}), 0.0)
    assert firmware.codec.decode(answer[-1])[1]["SlowStatus"] == 1


@pytest.mark.slow
def test_joint_sensors_read_back_through_the_calibration(firmware):
    for k in range(300):
        status = _cycle(firmware, k, 0.004 * k, _targets(0.3))
    raw = {}
    for signals in status.values():
        raw.update({k: v for k, v in signals.items() if k.startswith("JointRaw")})
    angles = firmware.calibration.to_rad(np.array([raw[f"JointRaw{c:02d}"] for c in range(24)]))
    truth = firmware.plant.positions()[[SPEC.joint_index(c) for c in PROTOCOL.sensor_channels]]
    np.testing.assert_allclose(angles, truth, atol=0.01)  # one count of noise and quantisation


class HeldPlant(FirstOrderPlant):
    """A first-order hand whose FF tip presses an object with 3 N."""

    def tip_forces(self) -> dict[str, float]:
        return {"FF": 3.0}


def test_the_object_is_placed_place_after_seconds_after_the_first_command_image():
    fw = HandFirmware(SPEC, HeldPlant(SPEC), bus="fd", seed=2, place_after=0.5)
    fw.tick(0.0)
    assert fw.placed_at is None and not fw.placed(10.0)  # no host yet: still waiting
    rest = fw._biotac["FF"].pdc_rest
    goal = _targets(0.1)

    def ff_pdc(now):
        return _cycle(fw, round(now * 1000), now, goal, kind=1)["TactileFD"]["FF_Other0"]

    assert abs(ff_pdc(1.0) - rest) < 10  # the first command image: the fingertips are free
    assert fw.placed_at == 1.5
    before = fw.plant.positions()
    assert abs(ff_pdc(1.4) - rest) < 10
    np.testing.assert_array_equal(fw.plant.positions(), before)  # the scene stands still
    assert ff_pdc(1.5) - rest > 150  # 3 N at 60 counts/N
    assert ff_pdc(1.6) - rest > 150 and not np.array_equal(fw.plant.positions(), before)
    with pytest.raises(ConfigError, match="place_after=-1"):
        HandFirmware(SPEC, place_after=-1)


def test_mujoco_plant_reports_the_fingertip_forces_of_its_grasp():
    from backends.shadow_can.firmware import MujocoPlant

    plant = MujocoPlant("cylinder")
    try:
        forces = plant.tip_forces()
        assert forces == pytest.approx(dict(plant.hand.observe().contact_forces))
        assert all(forces[f] > 0 for f in ("TH", "FF", "MF", "RF")) and forces["LF"] == 0.0, forces
    finally:
        plant.close()
