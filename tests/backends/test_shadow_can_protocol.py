"""The Shadow CAN protocol as data: the DBC, the bus configurations and their loads, the codec
round trips (property tests), and the per-hand joint calibration."""

from __future__ import annotations

import can
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from backends.shadow_can import JointCalibration, ShadowCanCodec, bus_load, load_dbc, load_protocol, max_rate
from backends.shadow_can.protocol import (
    MAX_BUS_LOAD,
    SERIOUS_FLAGS,
    MotorFlag,
    classic_frame_bits,
    cycle_time,
    fd_frame_time,
    flag_names,
)
from handio.errors import ConfigError, ProtocolError

DB = load_dbc()
PROTOCOL = load_protocol()
BUSES = sorted(PROTOCOL.buses)


def test_every_frame_and_signal_is_documented():
    assert DB.messages, "empty DBC"
    for message in DB.messages:
        assert message.comment and len(message.comment) > 30, f"{message.name} has no comment"
        for signal in message.signals:
            assert signal.comment, f"{message.name}.{signal.name} has no comment"
        assert message.length <= (64 if message.is_fd else 8)


def test_the_real_flag_bits():
    assert MotorFlag.NO_DEMAND == 0x0400 and MotorFlag.OVER_TEMPERATURE == 0x8000
    assert MotorFlag.HBRIDGE_FAULT == 0x2000
    assert SERIOUS_FLAGS == 0x0400 | 0x2000 | 0x4000 | 0x8000
    assert flag_names(0x2401) == ("no_demand", "hbridge_fault")


def test_worst_case_frame_lengths():
    # Davis et al. 2007: 8-byte standard frame 135 bits, 0-byte 55 bits.
    assert classic_frame_bits(8) == 135 and classic_frame_bits(0) == 55
    assert classic_frame_bits(8, extended=True) == 160
    assert fd_frame_time(64, 1e6, 5e6) > fd_frame_time(48, 1e6, 5e6) > fd_frame_time(8, 1e6, 5e6)
    with pytest.raises(ValueError):
        fd_frame_time(10, 1e6, 5e6)
    with pytest.raises(ValueError):
        classic_frame_bits(9)


def test_bus_loads_and_the_default_stays_under_70_percent():
    default = PROTOCOL.bus(None)
    assert PROTOCOL.default_bus == "fd"
    assert bus_load(DB, default, default.rate_hz) < MAX_BUS_LOAD
    assert bus_load(DB, default, 1000) == pytest.approx(0.444, abs=0.002)
    classic = PROTOCOL.bus("classic")
    assert cycle_time(DB, classic) * classic.bitrate == pytest.approx(2380)
    assert bus_load(DB, classic, classic.rate_hz) < MAX_BUS_LOAD
    # The point of the issue: a full classic cycle does not fit 1 Mbit/s at 1 kHz.
    assert bus_load(DB, classic, 1000) > 2.0
    for name in BUSES:
        bus = PROTOCOL.bus(name)
        assert bus.rate_hz <= max_rate(DB, bus) and bus_load(DB, bus, max_rate(DB, bus)) == pytest.approx(0.7)


def test_unknown_bus_configuration_is_named():
    with pytest.raises(ConfigError, match="bus='fast'"):
        PROTOCOL.bus("fast")


_motor = st.floats(-3.2768, 3.2767, allow_nan=False)
_targets = st.lists(_motor, min_size=20, max_size=20)


@pytest.mark.parametrize("name", BUSES)
@given(cycle=st.integers(0, 2**20), kind=st.integers(0, 27), targets=_targets)
@settings(max_examples=60, deadline=None)
def test_command_image_round_trip(name, cycle, kind, targets):
    codec = ShadowCanCodec(PROTOCOL.bus(name))
    frames = codec.encode_command(cycle, kind, {f"Motor{m:02d}": v for m, v in enumerate(targets)})
    assert frames[-1].arbitration_id == codec.command_close_id
    merged = {}
    for frame in frames:
        assert frame.is_fd == (name == "fd")
        merged.update(codec.decode(frame)[1])
    assert merged["Cycle"] == cycle & 0xFFFF and merged["TactileType"] == kind and merged["Demand"] == 1
    got = np.array([merged[f"Motor{m:02d}"] for m in range(20)])
    np.testing.assert_allclose(got, targets, atol=0.5e-4 + 1e-9)


@pytest.mark.parametrize("name", BUSES)
def test_a_cycle_without_demand_sends_no_targets_on_classic(name):
    codec = ShadowCanCodec(PROTOCOL.bus(name))
    frames = codec.encode_command(7, 1, None)
    assert len(frames) == 1 and codec.decode(frames[0])[1]["Demand"] == 0


def _status_strategy():
    fields = {f"JointRaw{c:02d}": st.integers(0, 4095) for c in range(24)}
    for tip in PROTOCOL.tactile_tips:
        fields.update(
            {
                f"{tip}_Type": st.integers(0, 27),
                f"{tip}_Valid": st.integers(0, 15),
                **{f"{tip}_{w}": st.integers(0, 4095) for w in ("Pac0", "Pac1", "Other0", "Other1")},
            }
        )
    fields.update(
        {
            "MotorId": st.integers(0, 19),
            "MotorFlags": st.integers(0, 0xFFFF),
            "MotorTorque": st.integers(-32768, 32767),
            "MotorTemperature": st.integers(0, 255 * 256).map(lambda v: v / 256),
            "HaltedMask": st.integers(0, 2**20 - 1),
            "DemandAge": st.integers(0, 255),
            "TipsPresent": st.integers(0, 31),
            "MissedTargets": st.integers(0, 255),
        }
    )
    return st.fixed_dictionaries(fields)


@pytest.mark.parametrize("name", BUSES)
@given(cycle=st.integers(0, 2**16 - 1), signals=_status_strategy())
@settings(max_examples=60, deadline=None)
@pytest.mark.slow
def test_status_image_round_trip(name, cycle, signals):
    codec = ShadowCanCodec(PROTOCOL.bus(name))
    frames = codec.encode_status(cycle, signals)
    assert frames[-1].arbitration_id == codec.status_close_id
    merged = {}
    for frame in frames:
        decoded = codec.decode(frame)[1]
        if "Seq" in decoded:
            assert decoded["Seq"] == cycle & 0xF
        merged.update(decoded)
    assert merged["Echo"] == cycle
    for key, value in signals.items():
        assert merged[key] == pytest.approx(value), key


def test_decode_rejects_foreign_and_malformed_frames():
    codec = ShadowCanCodec(PROTOCOL.bus("classic"))
    with pytest.raises(ProtocolError, match="0x7FF"):
        codec.decode(can.Message(arbitration_id=0x7FF, data=bytes(8), is_extended_id=False))
    with pytest.raises(ProtocolError, match=r"3 bytes, expected 8"):
        codec.decode(can.Message(arbitration_id=0x130, data=bytes(3), is_extended_id=False))
    with pytest.raises(ProtocolError, match="Motor00"):
        codec.encode(codec.message("Targets0"), {"Motor00": 9.0, "Motor01": 0, "Motor02": 0, "Motor03": 0})


def test_layouts_are_checked_against_the_dbc():
    fd = PROTOCOL.bus("fd")
    with pytest.raises(ConfigError, match="lacks"):
        ShadowCanCodec(fd.model_copy(update={"host_frames": ("NoSuchFrame",)}))
    with pytest.raises(ConfigError, match="is_fd"):
        ShadowCanCodec(fd.model_copy(update={"host_frames": ("Sync",)}))


# -- calibration --------------------------------------------------------------------------------
CHANNELS = PROTOCOL.sensor_channels


@pytest.mark.parametrize("hand", ["shadow_e_right", "shadow_e_left"])
def test_calibration_tables_cover_the_joint_limits(hand):
    from handio.spec import load_hand_spec

    spec = load_hand_spec(hand)
    cal = JointCalibration.load(hand, CHANNELS)
    idx = [spec.joint_index(c) for c in CHANNELS]
    for limits in (spec.lower[idx], spec.upper[idx]):
        raw = cal.to_raw(limits)
        assert np.all((raw > 0) & (raw < 4095)), "a limit maps outside the ADC range"
        np.testing.assert_allclose(cal.to_rad(raw), limits, atol=2e-3)


RIGHT = JointCalibration.load("shadow_e_right", CHANNELS)


@given(st.lists(st.integers(200, 3900), min_size=24, max_size=24))
def test_calibration_inverts_exactly_on_counts(raw):
    cal = RIGHT
    assert cal.to_raw(cal.to_rad(np.array(raw))).tolist() == raw


def test_calibration_is_piecewise_linear_and_extrapolates():
    points = {"A": [(1000, 0.0), (2000, 90.0), (3000, 100.0)], "B": [(3000, 0.0), (1000, 90.0)]}
    cal = JointCalibration(points, ["A", "B"])
    np.testing.assert_allclose(np.degrees(cal.to_rad(np.array([1500, 2000]))), [45.0, 45.0])
    np.testing.assert_allclose(np.degrees(cal.to_rad(np.array([2500, 3000]))), [95.0, 0.0])
    # Outside the table: along the end segment, not clamped.
    np.testing.assert_allclose(np.degrees(cal.to_rad(np.array([500, 3500]))), [-45.0, -22.5])


def test_bad_calibration_tables_are_named(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("hand: x\njoints:\n  FFJ1: [[1000, 0], [900, 10], [1100, 20]]\n")
    with pytest.raises(ConfigError, match="FFJ1.*monotonic"):
        JointCalibration.load(bad, ["FFJ1"])
    with pytest.raises(ConfigError, match="no table.*MFJ1"):
        JointCalibration({"FFJ1": [(0, 0), (1, 1)]}, ["FFJ1", "MFJ1"])
