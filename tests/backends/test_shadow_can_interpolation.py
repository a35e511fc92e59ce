"""The virtual hand's motor firmware interpolates between host demands at its own rate: a host
cycling at 100 Hz (or irregularly) gives a setpoint without steps and a joint trajectory whose
velocity is continuous at the firmware's 1 kHz, instead of a kink at every host cycle."""

from __future__ import annotations

import numpy as np
import pytest

from backends.shadow_can import FirstOrderPlant, HandFirmware
from backends.shadow_can.plants import DemandRamp
from handio.errors import ConfigError
from handio.spec import load_hand_spec

SPEC = load_hand_spec()
TAU = 0.05
CONTROL_HZ = 1000.0
ACTUATOR, JOINT = SPEC.actuator_index("rh_THJ4"), SPEC.joint_index("rh_THJ4")
"""A single-joint actuator whose limits (0..1.22 rad) hold the whole test trajectory."""


class RecordingPlant(FirstOrderPlant):
    """A first-order plant that keeps every instant it was advanced to, with its setpoint."""

    def __init__(self) -> None:
        super().__init__(SPEC, tau=TAU)
        self.times: list[float] = []
        self.setpoints: list[np.ndarray] = []
        self.trajectory: list[np.ndarray] = []

    def advance(self, now: float, goals: np.ndarray, enabled: np.ndarray) -> None:
        super().advance(now, goals, enabled)
        self.times.append(now)
        self.setpoints.append(goals.copy())
        self.trajectory.append(self.positions())


def _drive(host_times: np.ndarray, target, control_hz: float | None) -> RecordingPlant:
    """Send one FD command image at each host time with every motor at ``target(t)``."""
    plant = RecordingPlant()
    fw = HandFirmware(SPEC, plant, bus="fd", seed=0, control_hz=control_hz)
    for k, t in enumerate(host_times):
        targets = {f"Motor{m:02d}": float(target(t)) for m in range(20)}
        for frame in fw.codec.encode_command(k, 1, targets):
            fw.on_frame(frame, float(t))
    return plant


def _sine(t: float) -> float:
    return 0.4 + 0.3 * np.sin(2 * np.pi * 1.0 * t)


def _after(plant: RecordingPlant, t0: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Times, setpoints and positions of THJ4 from ``t0`` on, deduplicated."""
    t = np.array(plant.times)
    keep = np.concatenate([[True], np.diff(t) > 1e-9]) & (t >= t0)
    sp = np.array(plant.setpoints)[keep, ACTUATOR]
    q = np.array(plant.trajectory)[keep, JOINT]
    return t[keep], sp, q


HOST_T = 0.010  # 100 Hz: ten firmware periods per host cycle
STEP = 0.3 * 2 * np.pi * 1.0 * HOST_T  # the largest change between two host demands, rad


def test_the_plant_is_stepped_at_the_firmware_rate_between_host_cycles():
    plant = _drive(np.arange(0, 0.5, HOST_T), _sine, CONTROL_HZ)
    t, _, _ = _after(plant, 0.05)
    assert np.allclose(np.diff(t), 1 / CONTROL_HZ, atol=1e-9)


def test_the_setpoint_has_no_steps_between_host_demands():
    plant = _drive(np.arange(0, 1.0, HOST_T), _sine, CONTROL_HZ)
    _, sp, _ = _after(plant, 0.05)
    # A host step spread over the ten firmware periods of one host period (1 % for round-off).
    assert np.max(np.abs(np.diff(sp))) <= STEP / (HOST_T * CONTROL_HZ) * 1.01


def _velocity_jumps(plant: RecordingPlant) -> float:
    t, _, q = _after(plant, 0.05)
    v = np.diff(q) / np.diff(t)
    return float(np.max(np.abs(np.diff(v))))


def test_joint_velocity_is_continuous_at_the_firmware_rate():
    """A first-order joint on a continuous piecewise-linear setpoint of slope at most
    ``STEP / HOST_T`` changes its velocity by at most ``2 * slope * dt / tau`` per firmware
    period; a stepped setpoint kinks it by about ``STEP / tau`` at every host cycle.
    """
    bound = 2 * (STEP / HOST_T) * (1 / CONTROL_HZ) / TAU
    assert _velocity_jumps(_drive(np.arange(0, 1.0, HOST_T), _sine, CONTROL_HZ)) <= bound
    # The check tells the two apart: without interpolation the same host gives the kinks.
    stepped = HandFirmware(SPEC, RecordingPlant(), bus="fd", control_hz=None)
    assert stepped.control_period is None
    assert _velocity_jumps(_drive(np.arange(0, 1.0, HOST_T), _sine, None)) > 3 * bound


def test_an_irregular_host_still_gives_a_setpoint_without_steps():
    """Host periods between 2 and 15 ms (a host that skips slots): each ramp lasts the gap the
    motor saw (two firmware periods at least), so no demand change lands in one firmware period;
    the stepped firmware puts each whole change into one.
    """
    times = np.cumsum(np.random.default_rng(5).uniform(0.002, 0.015, 150))
    largest = float(np.max(np.abs(np.diff([_sine(t) for t in times]))))
    _, sp, _ = _after(_drive(times, _sine, CONTROL_HZ), times[1])
    assert np.max(np.abs(np.diff(sp))) <= 0.6 * largest
    _, stepped, _ = _after(_drive(times, _sine, None), times[1])
    assert np.max(np.abs(np.diff(stepped))) == pytest.approx(largest, abs=2e-4)  # 1e-4 rad encoding


def test_the_setpoint_reaches_each_demand_one_host_period_after_it():
    ramp = DemandRamp(np.zeros(2), longest=0.02)
    ramp.demand(np.array([0, 1]), np.array([1.0, -1.0]), now=1.0, since=np.array([0.99, 0.0]))
    assert ramp.setpoint(1.0) == pytest.approx([0.0, 0.0])
    assert ramp.setpoint(1.005) == pytest.approx([0.5, -0.25])  # 10 ms ramp; 20 ms at most
    assert ramp.setpoint(1.01)[0] == pytest.approx(1.0)
    assert ramp.setpoint(1.03) == pytest.approx([1.0, -1.0])
    assert ramp.ramp_end() == pytest.approx(1.02)


@pytest.mark.parametrize("rate", [0.0, -5.0, float("inf"), float("nan")])
def test_control_rate_must_be_a_positive_rate(rate):
    with pytest.raises(ConfigError, match="control_hz"):
        HandFirmware(SPEC, control_hz=rate)
