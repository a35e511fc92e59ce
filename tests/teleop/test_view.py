"""``--view`` says plainly that there is no display (exit 3) and ``--video`` renders a trial to
MP4 offscreen (skipped where neither EGL nor OSMesa gives a GL context)."""

from __future__ import annotations

import contextlib
import io
import os
import subprocess
import sys
from pathlib import Path

import pytest

from handio.cli import main
from handio.config import config_path
from handio.teleop.view import NoOffscreenGLError, render_video

PLAN = config_path("trials", "screw_cap_turn.yaml")


def _run(argv: list[str]) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(argv)
    return code, out.getvalue(), err.getvalue()


def test_sim_view_without_a_display_says_so_and_exits_3(monkeypatch):
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    code, out, err = _run(["sim", "screw_cap", "--play", str(PLAN), "--view"])
    assert code == 3 and out == ""
    assert err.strip().splitlines() == [err.strip()]  # one line
    assert "no display" in err and "--video" in err


def test_teleop_view_without_a_display_fails_before_opening_anything(monkeypatch):
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    code, _, err = _run(["teleop", "--glove", "cyberglove:///dev/nonexistent", "--hand", "mujoco://cylinder", "--view"])
    assert code == 3 and "no display" in err and "nonexistent" not in err


@pytest.mark.slow
def test_video_renders_a_trial_offscreen(tmp_path):
    pytest.importorskip("imageio_ffmpeg")
    plan = tmp_path / "short.yaml"
    plan.write_text(Path(PLAN).read_text().replace("frames: 100", "frames: 20"))
    out = tmp_path / "trial.mp4"
    try:
        info = render_video("mujoco://screw_cap", plan, out, width=160, height=120, fps=20)
    except NoOffscreenGLError as exc:
        pytest.skip(str(exc))
    import imageio.v2 as imageio

    frames = imageio.mimread(out)
    assert info["frames"] == len(frames) >= 19 and frames[0].shape == (120, 160, 3)
    assert frames[-1].std() > 5  # a picture, not a blank frame


HANDIO = str(Path(sys.executable).parent / "handio")  # the installed console script


@pytest.fixture(scope="module")
def xvfb():
    """The environment of a virtual X display (skipped where Xvfb is not installed).

    The viewers run in child processes: Xlib ends a process whose display goes away, so this
    one never connects to it.
    """
    import shutil

    from handio.testing import eventually

    if shutil.which("Xvfb") is None:
        pytest.skip("Xvfb is not installed")
    display = f":{90 + os.getpid() % 100}"
    proc = subprocess.Popen(["Xvfb", display, "-screen", "0", "800x600x24"], stderr=subprocess.DEVNULL)
    socket = f"/tmp/.X11-unix/X{display[1:]}"
    eventually(lambda: os.path.exists(socket), timeout=10.0)  # a display that never comes fails the viewer test
    yield {**os.environ, "DISPLAY": display, "HANDIO_VIEW_STAY": "0"}  # close once the trial ends
    proc.terminate()
    proc.wait(5)


@pytest.mark.slow
def test_sim_view_plays_the_trial_in_real_time_in_the_viewer(xvfb):
    import time

    began = time.monotonic()
    proc = subprocess.run(
        [HANDIO, "sim", "screw_cap", "--play", str(PLAN), "--view"],
        env=xvfb,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 0 and "object: twisted" in proc.stdout, proc.stderr
    assert time.monotonic() - began >= 4.5  # the 5 s trial kept its own clock, paced to the wall


@pytest.mark.slow
def test_teleop_view_mirrors_a_hand_that_is_not_simulated(xvfb):
    from backends.cyberglove.emulator import GloveEmulator

    with GloveEmulator() as glove:
        proc = subprocess.run(
            [
                HANDIO,
                "teleop",
                "--glove",
                f"cyberglove://{glove.port}?rate=100",
                "--hand",
                "fake://",
                "--duration",
                "2",
                "--hold",
                "0.1",
                "--view",
                "--quiet",
            ],
            env=xvfb,
            capture_output=True,
            text=True,
            timeout=120,
        )
    assert proc.returncode == 0, proc.stderr
    assert "stopped: duration" in proc.stderr
