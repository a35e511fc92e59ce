"""``handio.cli.main``: which error gives which exit code, one line, and --debug."""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
from pathlib import Path

import pytest
from hypothesis import given
from hypothesis import strategies as st

from handio import cli
from handio.cli import hands
from handio.errors import (
    BackendNotAvailableError,
    ConfigError,
    DeviceTimeout,
    HandInitializationError,
    HandIOError,
    HandOperationError,
    ProtocolError,
    SafetyViolation,
)

HANDIO = Path(sys.executable).parent / "handio"


@pytest.fixture
def raising(monkeypatch: pytest.MonkeyPatch):
    """``handio hands`` made to raise the given exception."""

    def install(exc: BaseException) -> None:
        def boom(args: argparse.Namespace) -> int:
            raise exc

        monkeypatch.setattr(hands, "cmd_hands", boom)

    return install


@pytest.mark.parametrize(
    ("exc", "code"),
    [
        (ConfigError("plan.yaml: frames: -3"), 2),
        (BackendNotAvailableError("no backend 'x'"), 2),
        (HandIOError("something handio refused"), 2),
        (HandInitializationError("could not open can0"), 3),
        (HandOperationError("the hand stopped answering"), 3),
        (ProtocolError("bad frame"), 3),
        (SafetyViolation("target beyond a limit"), 3),
        (DeviceTimeout("no answer within 2 s"), 3),
    ],
)
def test_handio_errors_map_to_their_exit_code_on_one_line(raising, capsys, exc, code) -> None:
    raising(exc)
    assert cli.main(["hands"]) == code
    err = capsys.readouterr().err
    assert err == f"handio: error: {exc}\n"


def test_a_message_over_many_lines_and_megabytes_is_one_short_line(raising, capsys) -> None:
    """A loader quoting a huge value (an alias bomb's expansion) cannot flood the terminal."""
    raising(ConfigError("laughs.yaml: motions: " + "['lol', 'lol',\n 'lol']" * 1_000_000))
    assert cli.main(["hands"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and len(err) <= cli.MAX_MESSAGE + 1
    assert err.startswith("handio: error: laughs.yaml: motions: ['lol', 'lol', 'lol']")
    assert err.rstrip().endswith("...")


@given(st.text(max_size=2000))
def test_one_line_is_always_one_line_within_the_limit(text: str) -> None:
    out = cli.one_line(text)
    assert "\n" not in out and "\r" not in out and len(out) <= cli.MAX_MESSAGE
    if len(" ".join(text.split())) <= cli.MAX_MESSAGE:
        assert out == " ".join(text.split())  # a short message is kept whole


def test_debug_prints_the_traceback_as_well(raising, capsys) -> None:
    raising(ConfigError("plan.yaml: frames: -3"))
    assert cli.main(["--debug", "hands"]) == 2
    err = capsys.readouterr().err
    assert "Traceback" in err and err.endswith("handio: error: plan.yaml: frames: -3\n")


def test_a_bug_shows_its_traceback_and_asks_for_a_report(raising, capsys) -> None:
    """Any exception that is not handio's is a bug: exit 70, never mistaken for a failed job (1)."""
    raising(ZeroDivisionError("division by zero"))
    assert cli.main(["hands"]) == 70
    err = capsys.readouterr().err
    assert "Traceback" in err and "ZeroDivisionError" in err
    last = err.splitlines()[-1]
    assert last.startswith("handio: internal error (ZeroDivisionError): this is a bug in handio")
    assert "report" in last


def test_ctrl_c_exits_130_without_a_traceback(raising, capsys) -> None:
    raising(KeyboardInterrupt())
    assert cli.main(["hands"]) == 130
    assert "Traceback" not in capsys.readouterr().err


def test_an_argparse_error_is_one_line_naming_option_and_value(capsys) -> None:
    with pytest.raises(SystemExit) as info:
        cli.main(["sim", "cylinder", "--play", "p.yaml", "--seed", "-1"])
    assert info.value.code == 2
    err = capsys.readouterr().err
    assert err == "handio sim: error: argument --seed: must be >= 0: '-1' (see 'handio sim --help')\n"


@pytest.mark.slow
def test_the_console_script_exits_2_on_a_bad_plan_without_a_traceback(tmp_path: Path) -> None:
    """End to end, in another process: the installed script, a missing folder for --plot."""
    plan = tmp_path / "p.yaml"
    plan.write_text("frames: 5\nmotions:\n  - {finger: FF, start: 0.0}\n", encoding="utf-8")
    done = subprocess.run(
        [str(HANDIO), "sim", "cylinder", "--play", str(plan), "--plot", "no/such/t.png"],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 2
    assert done.stderr == "handio: error: --plot 'no/such/t.png': the folder 'no/such' does not exist\n"


@pytest.mark.slow
@pytest.mark.parametrize("unbuffered", ["1", ""])
def test_a_closed_pipe_on_stdout_is_not_reported_as_a_bug(tmp_path: Path, unbuffered: str) -> None:
    """``handio hands | head -1``: the reader leaves early; no traceback, exit 141 as for SIGPIPE.

    Buffered (a pipe's default), the write fails only at the last flush; unbuffered, at once.
    """
    env = {**os.environ, "PYTHONUNBUFFERED": unbuffered}
    proc = subprocess.Popen(
        [str(HANDIO), "hands"], cwd=tmp_path, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE
    )
    assert proc.stdout is not None and proc.stderr is not None
    proc.stdout.close()  # before handio writes its first line
    err = proc.stderr.read().decode()
    assert proc.wait(timeout=120) == 141
    assert "Traceback" not in err and "Exception ignored" not in err and "internal error" not in err
