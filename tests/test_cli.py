"""The console script as a user runs it: from another directory, on the installed package."""

import json
import re
import subprocess
import sys
from pathlib import Path

import pytest

from gist.idle import IDLE

HANDIO = Path(sys.executable).parent / "handio"


def run(*args, cwd, timeout=120):
    return subprocess.run([str(HANDIO), *args], cwd=cwd, capture_output=True, text=True, timeout=timeout)


COMMANDS = {
    "hands",
    "sim",
    "play",
    "demo",
    "learn",
    "refine",
    "record",
    "export",
    "calibrate",
    "teleop",
    "gist",
    "glove-emulator",
    "virtual-hand",
    "vcan-server",
}
"""Every documented command (README's command table, handio/cli/__init__.py)."""


def listed_commands(help_text: str) -> dict[str, str]:
    """The command list of ``handio --help``: name -> its help line (the words after the name)."""
    section = help_text.split("positional arguments:")[1].split("options:")[0]
    found: dict[str, str] = {}
    name = None
    for line in section.splitlines()[2:]:  # after the 'COMMAND' line
        m = re.match(r"^    (\S+)(?:\s+(.*))?$", line)
        if m:
            name = m.group(1)
            found[name] = m.group(2) or ""
        elif name and line.strip():  # a help line wrapped below its name
            found[name] = (found[name] + " " + line.strip()).strip()
    return found


@pytest.mark.slow
def test_help_lists_every_command_with_its_help(tmp_path):
    result = run("--help", cwd=tmp_path)
    assert result.returncode == 0
    listed = listed_commands(result.stdout)
    assert set(listed) == COMMANDS
    assert all(len(words) > 10 for words in listed.values()), listed
    assert "unavailable" not in result.stdout


@pytest.mark.parametrize("command", sorted(COMMANDS))
def test_every_command_explains_itself(command):
    """``handio COMMAND --help`` exits 0 with the command's own usage line."""
    from handio.cli import main

    with pytest.raises(SystemExit) as info:
        main([command, "--help"])
    assert info.value.code == 0


@pytest.mark.slow
def test_demo_runs_headless_from_another_directory_and_turns_the_cap(tmp_path):
    result = run("demo", "--quick", "--out", "out", cwd=tmp_path, timeout=300)
    assert result.returncode == 0, result.stderr
    rotation = float(re.search(r"object: twisted ([-+\d.]+) deg about its axis", result.stdout).group(1))
    assert abs(rotation) >= 45.0
    assert "TH:" in result.stdout and "max level" in result.stdout
    assert (tmp_path / "out" / "screw_cap_trial.png").stat().st_size > 10_000
    assert "Most popular gist" in result.stdout
    for algo in ("pso", "pso-local", "cma"):  # the three learners, each with a replayable plan
        header = (tmp_path / "out" / "learn" / algo / "best_plan.yaml").read_text().splitlines()[0]
        assert header.startswith(f"# Learned by handio learn cylinder_rotation ({algo}): S_t "), header
    assert (tmp_path / "out" / "learn" / "learning_curves.png").exists()


@pytest.mark.slow
def test_sim_plays_a_parameter_file_and_plots(tmp_path):
    plan = tmp_path / "open.yaml"
    plan.write_text("frames: 20\nrate_hz: 20\nmotions:\n  - {finger: FF, start: 0.0, delta: {FFJ3: -0.3}}\n")
    result = run("sim", "cylinder", "--play", str(plan), "--plot", "trial.png", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert "frames streamed: 20" in result.stdout
    assert (tmp_path / "trial.png").exists()


@pytest.mark.slow
def test_a_bad_parameter_file_is_a_clear_error(tmp_path):
    plan = tmp_path / "bad.yaml"
    plan.write_text("frames: -3\nmotions:\n  - {finger: XX, start: 0.0}\n")
    result = run("sim", "cylinder", "--play", str(plan), cwd=tmp_path)
    assert result.returncode == 2
    assert "frames" in result.stderr and "-3" in result.stderr
    assert "motions.0.finger" in result.stderr and "'XX'" in result.stderr
    assert "Traceback" not in result.stderr


@pytest.mark.slow
def test_unknown_scene_names_the_choices(tmp_path):
    plan = tmp_path / "p.yaml"
    plan.write_text("motions:\n  - {finger: FF, start: 0.0}\n")
    result = run("sim", "moon", "--play", str(plan), cwd=tmp_path)
    assert result.returncode == 2
    assert "moon" in result.stderr and "cylinder" in result.stderr


@pytest.mark.slow
@pytest.mark.parametrize("backend", ["mujoco", "fake", "shadow-can", "cyberglove"])
def test_hands_lists_the_built_in_backends_as_usable(tmp_path, backend):
    result = run("hands", cwd=tmp_path)
    assert result.returncode == 0
    line = next(ln for ln in result.stdout.splitlines() if ln.strip().startswith(f"{backend}://"))
    assert line.rstrip().endswith("ok"), line


def _start(args, cwd):
    """Start a handio service and return (process, its 'ready ...' line)."""
    proc = subprocess.Popen([str(HANDIO), *args], cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    line = proc.stdout.readline()
    assert line.startswith("ready"), (line, proc.poll())
    return proc, line


@pytest.mark.slow
def test_play_drives_the_virtual_hand_in_other_processes(tmp_path):
    """The lab path: loopback CAN server, the hand's firmware and the host, three processes."""
    server, ready = _start(["vcan-server", "--port", "0"], tmp_path)
    procs = [server]
    try:
        port = ready.split(":")[-1].strip()
        hand, _ = _start(
            ["virtual-hand", "--interface", "socketcand", "--host", "127.0.0.1", "--port", port, "--channel", "can0"],
            tmp_path,
        )
        procs.append(hand)
        plan = tmp_path / "p.yaml"
        plan.write_text("frames: 10\nrate_hz: 20\nmotions:\n  - {finger: FF, start: 0.0, delta: {FFJ3: 0.4}}\n")
        # This checks the session across three processes, not the link's timeliness: a generous
        # answer timeout, and any loss allowed (on a loaded 2-core machine a few cycles of 125 come
        # late). The loss limit itself is tested by test_link_health's README-URL test and
        # test_play_exits_3_when_the_hand_is_killed_mid_trial.
        url = f"shadow-can://?interface=socketcand&host=127.0.0.1&port={port}&channel=can0&answer_timeout=0.5"
        result = run("play", str(plan), "--hand", url, "--max-lost", "100%", cwd=tmp_path)
        assert result.returncode == 0, result.stderr
        assert "frames streamed: 10" in result.stdout
        assert "cycles sent" in result.stdout  # the link's health table was printed
    finally:
        for proc in reversed(procs):
            proc.terminate()
            proc.wait(timeout=10)


@pytest.mark.slow
def test_a_recording_from_the_glove_goes_straight_into_the_gist_tools(tmp_path):
    """record (MCAP, through a real pty) -> handio gist extract, the demonstration path."""
    from backends.cyberglove.emulator import GloveEmulator
    from handio.recording.glove_replay import load_frame_source
    from handio.recording.record import record

    out = tmp_path / "demo.mcap"
    with GloveEmulator(source=load_frame_source("synth:screw_cap")) as emu:
        record(f"cyberglove://{emu.port}?rate=100&timestamp=1", out, duration=2.0, status=None)
    result = run("gist", "extract", str(out), "--glove", "cyberglove_22", "--json", "gist.json", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    gist = json.loads((tmp_path / "gist.json").read_text())
    assert gist["n_frames"] >= 150  # about 2 s at 100 Hz: every record reached the gist
    assert set(gist["motions"]) == {"TH", "FF", "MF", "RF", "LF"}
    for finger, motions in gist["motions"].items():  # each finger's motions tile the recording
        assert motions[0]["start"] == 0 and motions[-1]["end"] == gist["n_frames"] - 1, finger
        assert all(b["start"] == a["end"] + 1 for a, b in zip(motions, motions[1:])), finger
    # the demonstration moves: the thumb and the first finger each make a kinetic (not idle) motion
    for finger in ("TH", "FF"):
        assert any(m["label"] != IDLE for m in gist["motions"][finger]), gist["motions"][finger]
