"""``handio calibrate`` on the glove emulator playing the poses: the fit recovers the emulator's
gains and offsets, a dead sensor is reported, a saturated one is flagged."""

from __future__ import annotations

import contextlib
import io

import numpy as np
import pytest

from backends.cyberglove.calibration import GloveCalibration, fit_line
from backends.cyberglove.emulator import GloveEmulator
from handio.cli import main
from handio.gloves import load_glove_layout
from handio.teleop.calibrate import emulated_poses, fit_calibration, load_poses

SETTLE, HOLD = 0.2, 0.3
DEAD = "G_RingPIJ"


@pytest.fixture(scope="module")
def calibrated(tmp_path_factory):
    """(truth, written calibration, stdout, stderr, exit status) of one CLI run on the emulator."""
    truth = emulated_poses(seed=3, dead=(DEAD,), settle_s=SETTLE, hold_s=HOLD)
    out = tmp_path_factory.mktemp("cal") / "cal.yaml"
    stdout, stderr = io.StringIO(), io.StringIO()
    with (
        GloveEmulator(source=truth.source) as glove,
        contextlib.redirect_stdout(stdout),
        contextlib.redirect_stderr(stderr),
    ):
        code = main(
            [
                "calibrate",
                "--glove",
                f"cyberglove://{glove.port}?rate=100",
                "--out",
                str(out),
                "--settle",
                str(SETTLE),
                "--hold",
                str(HOLD),
            ]
        )
    return truth, out, stdout.getvalue(), stderr.getvalue(), code


@pytest.mark.slow
def test_fit_recovers_the_emulators_gains_and_offsets_within_2_percent(calibrated):
    truth, out, report, _, code = calibrated
    assert code == 0
    cal = GloveCalibration.load(out)
    poses = load_poses()
    for name in load_glove_layout("cyberglove_22").sensors:
        if name == DEAD:
            continue
        s = cal.sensors[name]
        # The two written points lie on the fitted line x = offset + gain * degrees.
        gain = (s.raw[1] - s.raw[0]) / (s.degrees[1] - s.degrees[0])
        offset = s.raw[0] - gain * s.degrees[0]
        assert gain == pytest.approx(truth.gains[name], rel=0.02), name
        assert offset == pytest.approx(truth.offsets[name], rel=0.02), name
        # and it reads each pose back as the angle the pose gives it
        for pose in poses:
            x = np.array([truth.offsets[name] + truth.gains[name] * pose.angle(name)])
            assert np.degrees(s.radians(x))[0] == pytest.approx(pose.angle(name), abs=1.0)
    assert "ok" in report


@pytest.mark.slow
def test_dead_sensor_is_reported_and_keeps_the_fallback_entry(calibrated):
    _, out, report, _, _ = calibrated
    assert f"WARNING: {DEAD}: DID NOT MOVE" in report
    assert [line for line in report.splitlines() if line.startswith(DEAD)][0].endswith("DEAD")
    nominal = GloveCalibration.load("configs/gloves/calibration/nominal.yaml")
    assert np.array_equal(GloveCalibration.load(out).sensors[DEAD].raw, nominal.sensors[DEAD].raw)
    assert f"{DEAD}: DID NOT MOVE" in out.read_text()  # the file says so too


@pytest.mark.slow
def test_prompts_and_progress_are_shown(calibrated):
    _, _, _, live, _ = calibrated
    assert "pose 2/8 'fist'" in live and "[####################] 100%" in live and "raw " in live


def test_saturated_and_unfittable_sensors_are_flagged():
    poses = load_poses()
    names = ("G_IndexMPJ", "G_PalmArch")
    held = []
    for pose in poses:
        index = 10 + 2.0 * pose.angle("G_IndexMPJ")  # 0 deg -> 10, 90 deg -> 190: off the rails
        held.append(np.array([[index, 100.0], [index, 101.0]] * 20))
    result = fit_calibration(held, poses, names)
    q = {x.name: x for x in result.quality}
    assert q["G_IndexMPJ"].fit is not None and q["G_IndexMPJ"].saturated == ()
    assert q["G_PalmArch"].dead  # one count of wobble is no motion
    held[1][:, 0] = 255  # the fist at the rail
    result = fit_calibration(held, poses, names)
    assert result.quality[0].saturated == ("fist",) and "saturated in fist" in result.warnings[0]


def test_fit_line_needs_two_angles():
    assert fit_line(np.array([10.0, 10.0]), np.array([0.2, 0.3])) is None
    fit = fit_line(np.array([0.0, 90.0]), np.array([0.2, 0.8]))
    assert fit is not None and fit.gain == pytest.approx(0.6 / 90) and fit.rms == pytest.approx(0.0, abs=1e-9)


def test_the_emulator_cli_source_plays_the_poses_with_a_dead_sensor():
    from handio.recording.glove_replay import load_frame_source

    source = load_frame_source("poses:1:G_RingPIJ")
    names = load_glove_layout("cyberglove_22").sensors
    assert source.frames.shape == (8 * (150 + 200), 22)  # 1.5 s + 2 s per pose at 100 Hz
    assert np.ptp(source.frames[:, names.index("G_RingPIJ")]) == 0
    assert np.ptp(source.frames[:, names.index("G_IndexMPJ")]) > 0.3
