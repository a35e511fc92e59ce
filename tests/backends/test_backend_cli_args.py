"""The backends' commands (``virtual-hand``, ``vcan-server``, ``glove-emulator``) refuse bad
numbers at the door, with one usage error naming the option and the value (issue 29, item 11),
and a vcan server whose port is taken says so in one line at once (item 5)."""

from __future__ import annotations

import argparse
import socket
import subprocess
import sys
from pathlib import Path

import pytest

from backends.shadow_can.cli import _parse_flags
from handio.cli import build_parser, main
from handio.cli.glove_emulator import _parse_faults
from handio.errors import ConfigError

HANDIO = str(Path(sys.executable).parent / "handio")  # the installed console script


@pytest.mark.parametrize(
    ("argv", "words"),
    [
        (["vcan-server", "--port", "70000"], "argument --port: must be <= 65535: '70000'"),
        (["vcan-server", "--port", "-1"], "argument --port: must be >= 0: '-1'"),
        (["vcan-server", "--port", "http"], "argument --port: not an integer: 'http'"),
        (["virtual-hand", "--port", "65536"], "argument --port: must be <= 65535"),
        (["virtual-hand", "--tau", "-1"], "argument --tau: must be > 0: '-1'"),
        (["virtual-hand", "--tau", "0"], "argument --tau: must be > 0: '0'"),
        (["virtual-hand", "--tau", "nan"], "argument --tau: must be a finite number: 'nan'"),
        (["virtual-hand", "--drop", "1.5"], "argument --drop: must be <= 1: '1.5'"),
        (["virtual-hand", "--drop", "-0.1"], "argument --drop: must be >= 0: '-0.1'"),
        (["virtual-hand", "--delay", "-1"], "argument --delay: must be >= 0: '-1'"),
        (["virtual-hand", "--delay", "inf"], "argument --delay: must be a finite number: 'inf'"),
        (["virtual-hand", "--place-after", "-2"], "argument --place-after: must be >= 0: '-2'"),
        (["virtual-hand", "--seed", "-1"], "argument --seed: must be >= 0: '-1'"),
        (["glove-emulator", "--duration", "0"], "argument --duration: must be > 0: '0'"),
        (["glove-emulator", "--duration", "-5"], "argument --duration: must be > 0: '-5'"),
        (["glove-emulator", "--duration", "nan"], "argument --duration: must be a finite number: 'nan'"),
        (["glove-emulator", "--seed", "-3"], "argument --seed: must be >= 0: '-3'"),
    ],
)
def test_bad_numbers_are_refused_before_anything_starts(capsys, argv, words):
    with pytest.raises(SystemExit) as info:
        build_parser().parse_args(argv)
    assert info.value.code == 2
    assert f"handio {argv[0]}: error: {words}" in capsys.readouterr().err


@pytest.mark.parametrize("item", ["3:-1", "-1:0x2000", "+3:0x2000", "3:1_0", "3:0x10000", "3:010", "3:", "20:1"])
def test_virtual_hand_flags_are_digits_in_range(item):
    with pytest.raises(ConfigError, match="--flag"):
        _parse_flags([item])


def test_virtual_hand_flags_that_are_fine():
    assert _parse_flags(["3:0x2000", "3:0x8000", "0:1024", "19:0"]) == {3: 0xA000, 0: 1024, 19: 0}


@pytest.mark.parametrize("item", ["garbage@-5", "garbage@+5", "garbage@1_0", "garbage@x"])
def test_glove_emulator_fault_records_are_record_numbers(item):
    with pytest.raises(ConfigError, match="is not a record number"):
        _parse_faults([item])


def test_virtual_hand_report_path_is_checked_before_the_run(tmp_path, capsys):
    report = tmp_path / "no_such_folder" / "report.json"
    assert main(["virtual-hand", "--report", str(report)]) == 2  # no bus needed to say so
    assert "--report" in capsys.readouterr().err and not report.exists()


@pytest.mark.slow
def test_a_vcan_server_port_in_use_is_one_line_at_once():
    taken = socket.socket()
    taken.bind(("127.0.0.1", 0))
    taken.listen()
    port = taken.getsockname()[1]
    try:
        # A server that waits on its thread instead of failing at once runs into the timeout.
        done = subprocess.run([HANDIO, "vcan-server", "--port", str(port)], capture_output=True, text=True, timeout=30)
        assert done.returncode != 0 and done.stdout == ""
        assert done.stderr.strip().splitlines() == [
            f"handio: error: vcan server: cannot listen on 127.0.0.1:{port}: Address already in use"
        ]
    finally:
        taken.close()


def test_the_parser_types_are_the_shared_ones():
    # One mechanism: the options use handio.cli_args, whose names argparse shows in messages.
    sub = next(a for a in build_parser()._actions if isinstance(a, argparse._SubParsersAction))
    for command, option in [("vcan-server", "--port"), ("virtual-hand", "--tau"), ("glove-emulator", "--duration")]:
        action = next(a for a in sub.choices[command]._actions if option in a.option_strings)
        assert action.type.__module__ == "handio.cli_args"
