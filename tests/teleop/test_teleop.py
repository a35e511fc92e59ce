"""``handio teleop``: glove emulator -> calibration -> map -> safety filter -> hand.

* on the virtual hand (the Shadow firmware emulated on a CAN bus) a held glove pose ends as the
  mapped pose, clamped into the limits: no demand outside them ever reaches the hand;
* a glove unplugged mid-teleop: the hand holds its last pose (demands go on, unchanged, for the
  hold time), then is released, and the command exits 3 naming the glove;
* the recording holds glove, targets and state on one clock, and ``gist extract`` reads it.
"""

from __future__ import annotations

import contextlib
import io
import itertools
import json
import threading

import can
import numpy as np
import pytest

from backends.cyberglove.calibration import load_calibration
from backends.cyberglove.emulator import FrameSource, GloveEmulator
from backends.cyberglove.handmap import HAND_COLUMNS, load_hand_map
from backends.shadow_can import HandFirmware, VirtualHand
from handio.cli import main
from handio.errors import HandOperationError
from handio.gloves import load_glove_layout
from handio.recording.glove_replay import load_frame_source
from handio.spec import load_hand_spec
from handio.teleop.loop import STATE_TOPIC, TARGETS_TOPIC, open_and_run
from handio.testing import eventually

_channels = itertools.count()
NAMES = load_glove_layout("cyberglove_22").sensors


@pytest.fixture
def virtual_hand():
    """(hand URL, firmware) of a virtual hand on its own in-process virtual CAN bus."""
    channel = f"teleop-test-{next(_channels)}"
    firmware = HandFirmware(bus="fd", seed=0)
    virtual = VirtualHand(can.Bus(interface="virtual", channel=channel), firmware).start()
    yield f"shadow-can://?interface=virtual&channel={channel}&bus=fd&rate=500", firmware
    virtual.stop()


def _pose() -> np.ndarray:
    """A fist-like pose: fingers bent past the hand's limits (the filter must clamp), thumb in."""
    x = np.full(22, 0.5)
    for i, name in enumerate(NAMES):
        if name.endswith(("MPJ", "PIJ", "DIJ")) and not name.startswith("G_Thumb"):
            x[i] = 0.95  # nominal: 0.2..0.8 -> 0..90 deg, so 0.95 -> 112 deg (J0: twice that)
    return x


@pytest.mark.slow
def test_teleop_reproduces_the_mapped_pose_within_the_safety_limits(virtual_hand, tmp_path):
    url, firmware = virtual_hand
    source = FrameSource(_pose()[None, :], "fist")
    spec = load_hand_spec()
    counts = source.counts(0, 8).astype(float)
    rad = load_calibration("nominal").to_radians(counts[None, :], NAMES)[0]
    mapped = load_hand_map().targets(rad, NAMES)
    columns = [spec.actuator_index(c) for c in HAND_COLUMNS]
    lower, upper = spec.actuator_lower[columns], spec.actuator_upper[columns]
    assert np.any(mapped > upper + 0.1), "the pose must ask for more than the hand allows"
    sent: list[np.ndarray] = []
    with GloveEmulator(source=source) as glove:
        summary = open_and_run(
            f"cyberglove://{glove.port}?rate=100",
            url,
            duration=2.5,
            hold_s=0.2,
            record=tmp_path / "fist.mcap",
            on_command=lambda s, t: sent.append(t),
        )
    assert summary.stop_reason == "duration" and summary.commanded == summary.records > 150
    assert np.allclose(summary.last_sent[columns], np.clip(mapped, lower, upper), atol=1e-9)
    assert all(np.all((t >= spec.actuator_lower) & (t <= spec.actuator_upper)) for t in sent)
    assert firmware.stats.demands_outside_limits == 0
    # the hand got there: its goals are the clamped pose, its joints follow
    assert np.allclose(firmware.goals[columns], np.clip(mapped, lower, upper), atol=2e-4)
    last_state = _messages(tmp_path / "fist.mcap")[STATE_TOPIC][-1]
    reached = spec.actuator_positions(np.array(last_state["positions"]))
    assert np.allclose(reached[columns], np.clip(mapped, lower, upper), atol=0.02)


@pytest.mark.slow
def test_glove_unplugged_mid_teleop_holds_the_hand_and_exits_with_a_clear_error(virtual_hand):
    url, firmware = virtual_hand
    stderr = io.StringIO()
    with GloveEmulator() as glove:
        done = threading.Event()

        def unplug() -> None:
            eventually(lambda: glove.sent_count > 150, timeout=20.0)
            done.set()
            glove.vanish()

        threading.Thread(target=unplug, daemon=True).start()
        with contextlib.redirect_stderr(stderr):
            code = main(
                [
                    "teleop",
                    "--glove",
                    f"cyberglove://{glove.port}?rate=100&reconnect=0",
                    "--hand",
                    url,
                    "--hold",
                    "0.5",
                    "--quiet",
                ]
            )
    assert done.is_set()
    assert code == 3
    message = stderr.getvalue().strip().splitlines()[-1]
    assert "glove fault" in message and "vanished" in message and "held for 0.5 s, then released" in message


@pytest.mark.slow
def test_hold_then_release_after_a_glove_fault(virtual_hand):
    url, firmware = virtual_hand
    sent: list[np.ndarray] = []
    unplugged_at: list[float] = []
    with GloveEmulator() as glove:

        def on_command(sample, targets):
            sent.append(targets)
            if len(sent) == 100:
                unplugged_at.append(firmware.last_demand.max())
                glove.vanish()

        with pytest.raises(HandOperationError, match=r"glove fault after 10[0-9] records: .*vanished.*held for 0.5 s"):
            open_and_run(f"cyberglove://{glove.port}?rate=100&reconnect=0", url, hold_s=0.5, on_command=on_command)
    spec = load_hand_spec()
    # held: the hand's goals are the last targets sent, and demands went on for the hold time
    assert np.allclose(firmware.goals, np.clip(sent[-1], spec.actuator_lower, spec.actuator_upper), atol=2e-4)
    assert firmware.last_demand.min() > unplugged_at[0] + 0.4


def _messages(path) -> dict[str, list[dict]]:
    from mcap.reader import make_reader

    out: dict[str, list[dict]] = {}
    with open(path, "rb") as f:
        for _, channel, message in make_reader(f).iter_messages():
            body = json.loads(message.data)
            assert message.log_time == round(body["host_time"] * 1e9)
            out.setdefault(channel.topic, []).append(body)
    return out


@pytest.mark.slow
def test_recording_has_three_streams_on_one_clock_and_gist_extract_reads_it(tmp_path):
    path = tmp_path / "demo.mcap"
    with GloveEmulator(source=load_frame_source("synth:screw_cap")) as glove:
        open_and_run(f"cyberglove://{glove.port}?rate=100", "mujoco://screw_cap", duration=3.0, hold_s=0.1, record=path)
    topics = _messages(path)
    glove_msgs, targets, states = topics["/glove/raw"], topics[TARGETS_TOPIC], topics[STATE_TOPIC]
    assert len(glove_msgs) == len(targets) == len(states) > 250
    # one clock: every target is stamped after the glove record it came from, which it names
    glove_times = {m["seq"]: m["host_time"] for m in glove_msgs}
    for t, s in zip(targets, states, strict=True):
        assert glove_times[t["glove_seq"]] == t["glove_time"] <= t["host_time"] == s["host_time"]
        assert t["host_time"] - t["glove_time"] < 1.0
    assert len(targets[0]["sent"]) == 20 and len(states[0]["positions"]) == 24
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        assert main(["gist", "extract", str(path)]) == 0
    assert out.getvalue().startswith("TH:")


@pytest.mark.slow
def test_link_fault_stops_teleop_and_names_the_hand():
    channel = f"teleop-test-{next(_channels)}"
    virtual = VirtualHand(can.Bus(interface="virtual", channel=channel), HandFirmware(bus="fd", seed=0)).start()
    url = f"shadow-can://?interface=virtual&channel={channel}&bus=fd&rate=500"
    try:
        with GloveEmulator() as glove:

            def on_command(sample, targets):
                if sample.seq == 50:
                    virtual.stop()  # the hand goes silent

            with pytest.raises(
                HandOperationError, match=r"link fault .*hand link: shadow-can: no answer.*own watchdog"
            ):
                open_and_run(f"cyberglove://{glove.port}?rate=100", url, hold_s=0.5, on_command=on_command)
    finally:
        virtual.stop()


@pytest.mark.slow
def test_ctrl_c_stops_teleop_cleanly_after_the_hold(tmp_path):
    import os
    import signal
    import subprocess
    import sys
    from pathlib import Path

    handio = str(Path(sys.executable).parent / "handio")
    with GloveEmulator() as glove:
        proc = subprocess.Popen(
            [handio, "teleop", "--glove", f"cyberglove://{glove.port}?rate=100", "--hand", "fake://", "--hold", "0.2"],
            stderr=subprocess.PIPE,
            text=True,
            env={**os.environ, "PYTHONUNBUFFERED": "1"},
        )
        assert eventually(lambda: glove.sent_count > 100, timeout=30.0)
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=30)
    assert proc.returncode == 0, err
    assert "teleop " in err and " Hz | latency p50" in err  # the status line
    assert "stopped: interrupted; hand held 0.2 s, then released" in err


def test_bad_input_exits_2_and_a_missing_glove_exits_3(tmp_path):
    stderr = io.StringIO()
    with contextlib.redirect_stderr(stderr):
        assert (
            main(
                [
                    "teleop",
                    "--glove",
                    "cyberglove:///dev/nonexistent",
                    "--hand",
                    "fake://",
                    "--cal",
                    str(tmp_path / "no.yaml"),
                ]
            )
            == 2
        )
        assert main(["teleop", "--glove", "cyberglove:///dev/nonexistent", "--hand", "fake://"]) == 3
    lines = stderr.getvalue().strip().splitlines()
    assert "no.yaml" in lines[0] and "/dev/nonexistent" in lines[-1]
